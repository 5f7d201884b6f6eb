//! The host against our real cdylib (`libuser_force64.so`, built by `cargo build --workspace` or
//! `cargo test --workspace`): AQWA's call count and stage bookkeeping, seen both from the host and from the plugin's own diagnostic log of the raw
//! arguments it received (I_CONTROL(3) = 1, plugin README), and run-to-run reproducibility.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use aqwa_harness::case::{Case, Mode};
use aqwa_harness::host::PluginHost;
use aqwa_harness::report::plugin_log;
use aqwa_harness::run::{Model, run_mode};
use aqwa_harness::solver::{SimConfig, Simulation};
use aqwa_harness::waves::{SeaState, WaveInput};
use nalgebra::Vector6;

fn plugin() -> &'static Path {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        aqwa_harness::locate::default_plugin()
            .expect("our plugin, built by cargo build --workspace")
    })
}

fn model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| Model::lng_default().expect("default database"))
}

fn out_dir(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("host_plugin_{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn call_count_and_stages_with_the_real_plugin() {
    let m = model();
    let case = Case::default_case();
    let n_steps = 150u64; // 15 s
    let cfg = SimConfig {
        dt: case.dt,
        duration: n_steps as f64 * case.dt,
        kernel_length: case.kernel_length,
        cog_fra: m.ship.cog,
        ..SimConfig::default()
    };
    let wave = WaveInput::Irregular(SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 3));
    let mut sim = Simulation::new(&m.ship, &m.db, &wave, cfg).unwrap();
    let config = case.plugin.active_config.clone().unwrap();
    let mut host = PluginHost::open(plugin()).unwrap();
    host.env
        .push(("FUZZYMOOR_CONFIG".into(), config.display().to_string()));
    host.i_control[2] = 1; // I_CONTROL(3) = 1: diagnostic log of every call's raw arguments
    host.record_calls = true;
    let mut committed = Vec::new();
    let stats = sim
        .run(&mut host, &mut |s| committed.push((s.time, s.position)))
        .unwrap();
    assert_eq!(stats.steps, n_steps);
    let c = host.counts();
    assert_eq!(
        (c.mode0, c.stage1, c.stage2, c.mode99),
        (1, n_steps, n_steps, 1)
    );
    assert_eq!(c.total(), 2 * n_steps + 2);

    // Host side: (MODE 0), then (1,1,t_n) (1,2,t_n) with t_n = n·dt, then (MODE 99).
    let calls = host.calls().to_vec();
    assert_eq!(calls.first().unwrap().mode, 0);
    assert_eq!(calls.last().unwrap().mode, 99);
    for (n, pair) in calls[1..calls.len() - 1].chunks(2).enumerate() {
        let t = (n as f64 * case.dt) as f32;
        assert_eq!((pair[0].mode, pair[0].stage, pair[0].time), (1, 1, t));
        assert_eq!(
            (pair[1].mode, pair[1].stage, pair[1].time),
            (1, 2, t),
            "STAGE 2 keeps TIME = t"
        );
        // STAGE 1 carries the committed state at t_n.
        let p = committed[n].1;
        assert_eq!(pair[0].position, std::array::from_fn(|i| p[i] as f32));
    }
    // STAGE 2's state is the prediction for t + dt: close to, but not the same as, the state
    // committed there (sway moves in beam seas).
    let (s2, next) = (calls[2 * 100 + 2].position, committed[101].1);
    assert_ne!(s2[1], next[1] as f32);
    assert!((f64::from(s2[1]) - next[1]).abs() < 1e-3);

    // Plugin side: the raw arguments it logged are exactly what the host passed.
    let dir = out_dir("diag");
    let (log_dir, prefix) = plugin_log::log_location(&config).unwrap();
    let files = plugin_log::collect(&log_dir, &prefix, &dir, "diag").unwrap();
    drop(host);
    let diag = files
        .iter()
        .find(|p| p.to_string_lossy().ends_with(".diag.csv"))
        .expect("the plugin wrote a diagnostic log");
    let text = std::fs::read_to_string(diag).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let logged: Vec<_> = calls
        .iter()
        .filter(|c| rows.iter().any(|r| r[0] == c.mode.to_string()))
        .collect();
    let mode1: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == "1").collect();
    assert_eq!(mode1.len() as u64, 2 * n_steps, "every MODE 1 call logged");
    let host_mode1: Vec<_> = logged.iter().filter(|c| c.mode == 1).collect();
    for (r, h) in mode1.iter().zip(&host_mode1) {
        assert_eq!(r[1].parse::<i32>().unwrap(), h.stage);
        assert_eq!(r[2].parse::<f32>().unwrap().to_bits(), h.time.to_bits());
        assert_eq!(r[3].parse::<f32>().unwrap(), case.dt as f32);
        assert_eq!(r[4], "1", "NSTRUC");
        assert_eq!(r[5], "0", "ERRORFLAG passed in as 0");
        for k in 0..6 {
            assert_eq!(
                r[6 + k].parse::<f32>().unwrap().to_bits(),
                h.position[k].to_bits()
            );
        }
    }
}

fn active_case() -> Case {
    let mut c = Case::default_case();
    c.modes = vec![Mode::Conventional, Mode::Active];
    c
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_is_not() {
    let m = model();
    let case = active_case();
    let sea = case.sea_states[1].clone();
    let mut other = sea.clone();
    other.seed += 1;
    for mode in [Mode::Conventional, Mode::Active] {
        let run = |s: &aqwa_harness::case::SeaState| {
            run_mode(m, &case, s, mode, 20.0, Some(plugin()), None, &mut |_| {}).unwrap()
        };
        let (a, b, c) = (run(&sea), run(&sea), run(&other));
        let bits = |r: &aqwa_harness::report::ModeRecord| -> Vec<u64> {
            r.motion
                .iter()
                .flatten()
                .chain(r.velocity.iter().flatten())
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(a.time.len(), 200);
        assert_eq!(
            bits(&a),
            bits(&b),
            "{mode}: same seed must give bit-identical motions"
        );
        assert_ne!(
            bits(&a),
            bits(&c),
            "{mode}: another seed must change the motions"
        );
        let tensions = |r: &aqwa_harness::report::ModeRecord| -> Vec<u64> {
            r.tensions.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert_eq!(tensions(&a), tensions(&b));
    }
}

#[test]
fn passive_and_active_differ_and_use_their_configs() {
    let m = model();
    let case = active_case();
    let sea = case.sea_states[1].clone();
    let dir = out_dir("modes");
    let p = run_mode(
        m,
        &case,
        &sea,
        Mode::Passive,
        30.0,
        Some(plugin()),
        Some(&dir),
        &mut |_| {},
    )
    .unwrap();
    let a = run_mode(
        m,
        &case,
        &sea,
        Mode::Active,
        30.0,
        Some(plugin()),
        Some(&dir),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!((p.plugin_calls, a.plugin_calls), (602, 602));
    // Each mode's log came from its own configuration (log prefixes differ) and was moved out.
    assert!(
        p.plugin_files
            .iter()
            .any(|f| f == &format!("{}_passive_plugin.csv", sea.file_stem()))
    );
    assert!(
        a.plugin_files
            .iter()
            .any(|f| f == &format!("{}_active_plugin.csv", sea.file_stem()))
    );
    // The default berth: the seed paper's two units (fis/lng_berth*.json).
    assert_eq!(p.platforms.len(), 2);
    assert!(
        p.platforms
            .iter()
            .all(|u| u.rows == 300 && u.max_abs_stroke > 0.0)
    );
    // The fuzzy controller changes the platform forces, so the motions differ.
    let sway =
        |r: &aqwa_harness::report::ModeRecord| r.motion.iter().map(|x| x[1]).collect::<Vec<_>>();
    assert_ne!(sway(&p), sway(&a));
}

/// STAGE 2 is a prediction: repeating it, or sending a different STAGE 2 first, must not change the
/// plugin's answer nor its later behaviour (state commits only on a new STAGE 1 TIME).
#[test]
fn repeated_and_out_of_order_stage2_calls_are_idempotent() {
    let case = Case::default_case();
    let config = case.plugin.active_config.clone().unwrap();
    let cog = model().ship.cog;
    let mut p0 = Vector6::zeros();
    p0.fixed_rows_mut::<3>(0).copy_from(&cog);
    // A sway/roll oscillation, its velocity, and a predicted state 0.1 s ahead.
    let state = |t: f64| {
        let mut p = p0;
        p[1] += 0.3 * (0.5 * t).sin();
        p[3] += 0.01 * (0.4 * t).sin();
        let mut v = Vector6::zeros();
        v[1] = 0.15 * (0.5 * t).cos();
        v[3] = 0.004 * (0.4 * t).cos();
        (p, v)
    };
    let run = |extra: bool| -> Vec<Vector6<f64>> {
        let mut host = PluginHost::open(plugin()).unwrap();
        host.env
            .push(("FUZZYMOOR_CONFIG".into(), config.display().to_string()));
        host.strict_sequence = false;
        let (x0, v0) = state(0.0);
        host.start_raw(0.0, 0.1, &x0, &v0, &cog).unwrap();
        let mut forces = Vec::new();
        for n in 0..300 {
            let t = n as f64 * 0.1;
            let (x, v) = state(t);
            let (xp, vp) = state(t + 0.1);
            forces.push(host.step_raw(t, 1, &x, &v).unwrap().force);
            if extra {
                // A wild STAGE 2 first, then the real one twice.
                let mut wild = xp;
                wild[1] += 0.5;
                host.step_raw(t, 2, &wild, &(vp * 3.0)).unwrap();
                let a = host.step_raw(t, 2, &xp, &vp).unwrap().force;
                let b = host.step_raw(t, 2, &xp, &vp).unwrap().force;
                assert_eq!(a, b, "repeated STAGE 2 at t = {t}");
                forces.push(a);
            } else {
                forces.push(host.step_raw(t, 2, &xp, &vp).unwrap().force);
            }
        }
        host.finish_raw(29.9, &x0, &v0).unwrap();
        let (dir, prefix) = plugin_log::log_location(&config).unwrap();
        assert!(
            plugin_log::discard(&dir, &prefix) >= 1,
            "the plugin logged the run"
        );
        forces
    };
    let (plain, extra) = (run(false), run(true));
    assert!(plain.iter().any(|f| f[1].abs() > 1e3), "the platforms push");
    assert_eq!(
        plain, extra,
        "extra STAGE 2 calls changed the plugin's forces"
    );
}

/// ERRORFLAG from the real plugin stops the run with its number, as AQWA does: a bad IUFC/RUFC
/// override at MODE 0 (with the plugin's own cause from its fallback log: `run_mode` runs no
/// checks before the mode), and the plugin's panic self-test (I_CONTROL(100) = 999 → code 900) at
/// MODE 1.
#[test]
fn plugin_error_numbers_stop_the_run() {
    let m = model();
    let mut case = active_case();
    let sea = case.sea_states[0].clone();
    // R_CONTROL(2), the constant damp level, must be in (0, 1].
    case.plugin.r_control = vec![0.0, 5.0];
    let e = run_mode(
        m,
        &case,
        &sea,
        Mode::Active,
        5.0,
        Some(plugin()),
        None,
        &mut |_| {},
    )
    .unwrap_err();
    let host = e
        .downcast_ref::<aqwa_harness::host::HostError>()
        .expect("a host error");
    assert!(
        matches!(host, aqwa_harness::host::HostError::Plugin { mode: 0, number, .. } if (101..=199).contains(number)),
        "{e:#}"
    );
    let msg = format!("{e:#}");
    let cause = msg
        .lines()
        .find(|l| l.contains("cause, from the plugin's log"))
        .unwrap_or_else(|| panic!("no cause line: {msg}"));
    assert!(
        cause.contains("ERROR E1") && cause.contains("R_CONTROL(2)"),
        "{cause}"
    );
    case.plugin.r_control.clear();
    case.plugin.i_control = vec![0; 100];
    case.plugin.i_control[99] = 999;
    let e = run_mode(
        m,
        &case,
        &sea,
        Mode::Active,
        5.0,
        Some(plugin()),
        None,
        &mut |_| {},
    )
    .unwrap_err();
    let msg = format!("{e:#}");
    assert!(
        msg.contains("USER_FORCE DLL ERROR NUMBER 900 (MODE 1, STAGE 1, TIME 0 s)"),
        "{msg}"
    );
}

/// The plugin's logs never land beside its configuration (for the shipped berth that is source
/// tree): the harness points `FUZZYMOOR_LOG_DIR` at the output folder, or at a temporary folder that
/// it empties of that run's files when none are kept.
#[test]
fn plugin_logs_go_to_the_output_folder_not_the_config_folder() {
    let m = model();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cfg_dir = out_dir("logdir_cfg");
    let out = out_dir("logdir_out");
    let mut case = active_case();
    for (mode, src) in [
        ("passive", aqwa_harness::case::DEFAULT_PASSIVE_CONFIG),
        ("active", aqwa_harness::case::DEFAULT_ACTIVE_CONFIG),
    ] {
        let text = std::fs::read_to_string(root.join("fis").join(src)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        // The FIS stays where it is; the copy's log.dir is "." = the copy's folder.
        let fis = root.join("fis/active_mooring_5x5.fis");
        v["controller"]["fis"] = serde_json::Value::from(fis.display().to_string());
        assert_eq!(v["log"]["dir"], ".");
        let dst = cfg_dir.join(format!("{mode}.json"));
        std::fs::write(&dst, v.to_string()).unwrap();
        if mode == "passive" {
            case.plugin.passive_config = Some(dst);
        } else {
            case.plugin.active_config = Some(dst);
        }
    }
    let sea = case.sea_states[0].clone();
    for mode in [Mode::Passive, Mode::Active] {
        for keep in [None, Some(out.as_path())] {
            let r = run_mode(m, &case, &sea, mode, 5.0, Some(plugin()), keep, &mut |_| {}).unwrap();
            assert_eq!(r.plugin_calls, 102);
            let mut names: Vec<String> = std::fs::read_dir(&cfg_dir)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            assert_eq!(
                names,
                ["active.json", "passive.json"],
                "{mode}, out {keep:?}"
            );
        }
    }
    let stem = sea.file_stem();
    for mode in ["passive", "active"] {
        for ext in ["csv", "events.log"] {
            let f = out.join(format!("{stem}_{mode}_plugin.{ext}"));
            assert!(f.is_file(), "{} missing", f.display());
        }
    }
}

/// The platform statistics come from the plugin's MODE 99 `SUMMARY` lines, which cover every step:
/// thinning the step CSV (`plugin.log_decimation` → I_CONTROL(2)) changes the CSV, not the
/// statistics nor the motions; and they agree with the CSV fallback of a decimation-1 run to the
/// CSV's 7 significant digits.
#[test]
fn platform_statistics_come_from_the_summary_lines_whatever_the_csv_decimation() {
    let m = model();
    let mut case = active_case();
    let sea = case.sea_states[1].clone();
    let stem = format!("{}_active", sea.file_stem());
    let run = |case: &Case, dir: &Path| {
        run_mode(
            m,
            case,
            &sea,
            Mode::Active,
            20.0,
            Some(plugin()),
            Some(dir),
            &mut |_| {},
        )
        .unwrap()
    };
    let d1 = out_dir("dec1");
    let full = run(&case, &d1);
    case.plugin.log_decimation = Some(10);
    let d10 = out_dir("dec10");
    let thin = run(&case, &d10);
    let rows = |d: &Path| {
        std::fs::read_to_string(d.join(format!("{stem}_plugin.csv")))
            .unwrap()
            .lines()
            .count()
    };
    assert_eq!((rows(&d1), rows(&d10)), (1 + 200, 1 + 20), "header + rows");
    assert_eq!(full.motion, thin.motion, "the CSV does not feed back");
    assert_eq!(full.platforms.len(), 2, "the default berth: two units");
    assert_eq!(thin.platforms, full.platforms);
    assert!(
        full.platforms
            .iter()
            .all(|u| u.rows == 200 && u.max_abs_stroke > 0.0 && u.max_abs_leg_force > 0.0)
    );
    let events = std::fs::read_to_string(d10.join(format!("{stem}_plugin.events.log"))).unwrap();
    assert_eq!(events.matches(plugin_log::SUMMARY_TAG).count(), 2);
    let csv = plugin_log::summarise(&d1.join(format!("{stem}_plugin.csv"))).unwrap();
    assert_eq!(csv.len(), 2);
    for (c, s) in csv.iter().zip(&full.platforms) {
        assert_eq!(
            (c.unit, c.alarm_steps, c.max_alarm, c.detached_steps, c.rows),
            (s.unit, s.alarm_steps, s.max_alarm, s.detached_steps, s.rows)
        );
        // The CSV rounds to 7 significant digits (plugin log.rs `push_sci`): ≤ 5e-7 relative.
        for (a, b) in [
            (c.max_abs_stroke, s.max_abs_stroke),
            (c.max_abs_leg_force, s.max_abs_leg_force),
            (c.max_util_stroke, s.max_util_stroke),
            (c.max_util_leg_force, s.max_util_leg_force),
            (c.max_util_holding, s.max_util_holding),
        ] {
            assert!(
                (a - b).abs() <= 5e-7 * b.abs(),
                "unit {}: {a} vs {b}",
                s.unit
            );
        }
    }
}
