//! The MODE 99 `SUMMARY` lines through the real cdylib (issue #3 logs; `Plugin::finish` defines
//! the format): per platform, the running extremes and counts committed on STAGE 1 equal those of
//! a decimation-1 per-step CSV of the same run, and do not depend on the CSV's decimation or on
//! the CSV being written at all.

mod abi_support;

use abi_support::*;
use std::collections::BTreeMap;

use user_force64::mooring::log::push_sci;

const STEPS: usize = 150;
const DT: f32 = 0.1;

/// Sway with a growing amplitude plus some yaw: the pads warn, go critical, release and re-attach.
fn state(t: f64) -> ([f32; 6], [f32; 6]) {
    growing_sway(t, 5.0, 0.1, 0.3, 0.003)
}

/// One run's event log (wall-clock stamps dropped) and CSV (if written).
struct Run {
    events: Vec<String>,
    csv: Option<String>,
}

/// Runs the plain AQWA sequence (MODE 0, STAGE 1 + STAGE 2 per step, MODE 99) with the given
/// I_CONTROL(2) (CSV decimation) and I_CONTROL(4) (CSV on/off).
fn run(name: &str, decimation: i32, csv: i32) -> Run {
    let d = temp_dir(name);
    set_env("FUZZYMOOR_LOG_DIR", &d);
    let p = lng_berth_config(&d, "lng_berth.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    v["ramp_time"] = 2.0.into();
    for pl in v["platforms"].as_array_mut().unwrap() {
        pl["pad"]["reattach_delay"] = 1.0.into();
    }
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    set_env("FUZZYMOOR_CONFIG", &p);
    let cogs = [LNG_COG];
    let mut c = Call::new(0, &cogs);
    c.i_control[1] = decimation;
    c.i_control[3] = csv;
    let (p0, v0) = state(0.0);
    c.position.copy_from_slice(&p0);
    c.velocity.copy_from_slice(&v0);
    c.timestep = DT;
    assert_eq!(
        c.run(),
        0,
        "{}",
        last_line(&d.join("fuzzymoor-fallback.log"))
    );
    for n in 0..STEPS {
        let t = n as f32 * DT;
        let (p, v) = state(f64::from(t));
        let (pp, vp) = state(f64::from(t) + f64::from(DT));
        let mut s = Call::new(1, &cogs);
        s.time = t;
        s.timestep = DT;
        s.stage = 1;
        s.position.copy_from_slice(&p);
        s.velocity.copy_from_slice(&v);
        assert_eq!(s.run(), 0);
        s.stage = 2;
        s.position.copy_from_slice(&pp);
        s.velocity.copy_from_slice(&vp);
        assert_eq!(s.run(), 0);
    }
    let mut e = Call::new(99, &cogs);
    e.time = STEPS as f32 * DT;
    assert_eq!(e.run(), 0);
    let events = std::fs::read_to_string(newest(&d, ".events.log").unwrap())
        .unwrap()
        .lines()
        .map(|l| l.split_once(' ').map_or("", |x| x.1).to_string())
        .collect();
    let csv = newest(&d, ".csv").map(|p| std::fs::read_to_string(p).unwrap());
    let _ = std::fs::remove_dir_all(&d);
    Run { events, csv }
}

/// The `key=value` fields of each `SUMMARY` line, in unit order.
fn summaries(events: &[String]) -> Vec<BTreeMap<String, String>> {
    events
        .iter()
        .filter_map(|l| l.split_once(" INFO SUMMARY ").map(|x| x.1))
        .map(|rest| {
            rest.split(' ')
                .map(|kv| {
                    let (k, v) = kv.split_once('=').expect("key=value");
                    (k.to_string(), v.to_string())
                })
                .collect()
        })
        .collect()
}

fn sci(x: f64) -> String {
    let mut v = Vec::new();
    push_sci(&mut v, x);
    String::from_utf8(v).unwrap()
}

#[test]
fn summary_lines_equal_the_extremes_of_a_decimation_1_csv() {
    let _g = serial();
    let r = run("summary-dec1", 1, 1);
    let s = summaries(&r.events);
    assert_eq!(s.len(), 2, "one SUMMARY line per platform: {:#?}", r.events);
    // The MODE 99 totals line stays the last line; the SUMMARY lines come just before it.
    let last = r.events.last().unwrap();
    assert!(
        last.contains(&format!("MODE 99: {STEPS} committed steps")),
        "{last}"
    );
    let csv = r.csv.expect("CSV on");
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), STEPS);
    let cols = |pred: &dyn Fn(&str) -> bool| -> Vec<usize> {
        head.iter()
            .enumerate()
            .filter(|(_, c)| pred(c))
            .map(|(i, _)| i)
            .collect()
    };
    let max_abs = |idx: &[usize]| {
        rows.iter()
            .flat_map(|r| idx.iter().map(|&i| r[i].abs()))
            .fold(0.0, f64::max)
    };
    let mut exercised = [0u64; 4];
    for (k, u) in s.iter().enumerate() {
        let unit = k + 1;
        let p = format!("u{unit}_");
        assert_eq!(u["unit"], unit.to_string());
        let name = format!("#{unit}");
        assert_eq!(u["name"], format!("\"{name}\""));
        assert_eq!(u["steps"], STEPS.to_string());
        let f = |key: &str| -> f64 { u[key].parse().unwrap() };
        let n = |key: &str| -> u64 { u[key].parse().unwrap() };
        // The CSV holds 7 significant digits (log.rs push_sci, a monotone rounding): the
        // summary's full-precision extreme, rounded the same way, must be the CSV's extreme.
        let strokes = cols(&|c| c.starts_with(&format!("{p}stroke")) && c.ends_with("_m"));
        let forces = cols(&|c| c.starts_with(&format!("{p}leg_force")) && c.ends_with("_N"));
        assert_eq!((strokes.len(), forces.len()), (6, 6), "default hexapod");
        for (key, idx) in [
            ("max_abs_stroke_m", strokes),
            ("max_abs_leg_force_N", forces),
            ("max_util_stroke", cols(&|c| c == format!("{p}util_stroke"))),
            (
                "max_util_leg_force",
                cols(&|c| c == format!("{p}util_leg_force")),
            ),
            (
                "max_util_holding",
                cols(&|c| c == format!("{p}util_holding")),
            ),
        ] {
            assert!(!idx.is_empty(), "{key}");
            assert_eq!(sci(f(key)), sci(max_abs(&idx)), "unit {unit} {key}");
        }
        let alarms = cols(&|c| c.starts_with(&format!("{p}alarm_")));
        assert_eq!(alarms.len(), 3);
        let mut per_level = [0u64; 4];
        for r in &rows {
            let level = alarms.iter().map(|&i| r[i] as usize).max().unwrap();
            per_level[level] += 1;
        }
        assert_eq!(n("alarm_steps_warning"), per_level[1], "unit {unit}");
        assert_eq!(n("alarm_steps_critical"), per_level[2], "unit {unit}");
        assert_eq!(n("alarm_steps_limit"), per_level[3], "unit {unit}");
        assert_eq!(n("alarm_steps"), per_level[1] + per_level[2] + per_level[3]);
        let att = cols(&|c| c == format!("{p}attached"))[0];
        let detached = rows.iter().filter(|r| r[att] == 0.0).count() as u64;
        assert_eq!(n("detached_steps"), detached, "unit {unit}");
        let count = |what: &str| {
            r.events
                .iter()
                .filter(|l| l.contains(&format!("platform '{name}': pad {what}")))
                .count() as u64
        };
        assert_eq!(n("releases"), count("RELEASED"), "unit {unit}");
        assert_eq!(n("reattachments"), count("re-attached"), "unit {unit}");
        for (e, v) in exercised.iter_mut().zip([
            per_level[1],
            per_level[3],
            n("releases"),
            n("reattachments"),
        ]) {
            *e += v;
        }
    }
    assert!(
        exercised.iter().all(|&x| x > 0),
        "the run warns, hits a limit, releases and re-attaches: {exercised:?}"
    );
}

#[test]
fn summary_does_not_depend_on_the_csv() {
    let _g = serial();
    let base = summaries(&run("summary-base", 1, 1).events);
    let thinned = run("summary-dec7", 7, 1);
    assert_eq!(
        thinned.csv.as_deref().map(|c| c.lines().count()),
        Some(1 + STEPS.div_ceil(7)),
        "header + every 7th step"
    );
    assert_eq!(summaries(&thinned.events), base, "decimation 7");
    let off = run("summary-off", 0, 2);
    assert!(off.csv.is_none(), "I_CONTROL(4) = 2 turns the CSV off");
    assert_eq!(summaries(&off.events), base, "CSV off");
    assert_eq!(base.len(), 2);
}
