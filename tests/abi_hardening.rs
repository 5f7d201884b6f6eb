//! Hardening through the real cdylib: absurd geometry and a huge POSITION are refused at MODE 0
//! with a configuration error naming the field and the platform; a TIME restart within one run
//! warns once (stderr and event log); an unusable log folder falls back to another folder and
//! says why (stderr and event log); STAGE 1 calls from several threads share one run and are
//! committed in arrival order.
//!
//! The stderr checks run their scenario in a child process (this test binary re-executed on
//! one `#[ignore]`d test): the plugin's own `std` writes to the process's file descriptor 2,
//! which the test harness does not capture.

mod abi_support;

use abi_support::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc;

const COGS: [[f32; 3]; 1] = [LNG_COG];

/// The shipped passive berth (constant levels), logs in `dir`, after `mutate`.
fn berth(dir: &Path, mutate: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let p = lng_berth_config(dir, "lng_berth_passive.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    mutate(&mut v);
    std::fs::write(&p, v.to_string()).unwrap();
    set_env("FUZZYMOOR_CONFIG", &p);
    p
}

fn fallback_last(d: &Path) -> String {
    last_line(&d.join("fuzzymoor-fallback.log"))
}

/// MODE 0 fails with 104 naming `needles`; MODE 1 then answers 305 (never a 402 per step).
fn mode0_refused(d: &Path, c: &mut Call, needles: &[&str]) {
    assert_eq!(c.run(), 104, "{}", fallback_last(d));
    assert!(c.outputs_zero());
    let l = fallback_last(d);
    for n in needles {
        assert!(l.contains("ERROR E104: ") && l.contains(n), "{n}: {l}");
    }
    let mut m1 = Call::new(1, &COGS);
    assert_eq!(m1.run(), 305, "{}", fallback_last(d));
}

#[test]
fn absurd_geometry_is_a_configuration_error_at_mode0() {
    let _g = serial();
    let d = temp_dir("hard-geometry");
    set_env("FUZZYMOOR_LOG_DIR", &d);
    berth(&d, |v| v["platforms"][1]["height"] = 1e300.into());
    mode0_refused(
        &d,
        &mut Call::new(0, &COGS),
        &[
            "platforms[1].height: 1e300 m is above 1000 m",
            "(platform '#2')",
        ],
    );
    berth(&d, |v| {
        v["platforms"][0]["pad_normal"] = serde_json::json!([1e300, 1e300, 0.0]);
    });
    mode0_refused(
        &d,
        &mut Call::new(0, &COGS),
        &[
            "platforms[0].pad_normal: its length overflows",
            "(platform '#1')",
        ],
    );
    let mut e = Call::new(99, &COGS);
    assert_eq!(e.run(), 0);
}

#[test]
fn a_huge_position_cannot_hide_a_pad_far_from_the_cog() {
    let _g = serial();
    let d = temp_dir("hard-position");
    set_env("FUZZYMOOR_LOG_DIR", &d);
    // A pad 50 km from the COG: at POSITION X = 1e30 m, `point − position` cancels to 25 m.
    berth(&d, |v| {
        v["platforms"][0]["pad_centre"] = serde_json::json!([5e4, 25.0, 3.0]);
    });
    let mut c = Call::new(0, &COGS);
    c.position[0] = 1e30;
    mode0_refused(
        &d,
        &mut c,
        &[
            "platforms[0].pad_centre: pad is 50000.0 m from the COG of structure 1",
            "(platform '#1')",
        ],
    );
    // The same POSITION with the shipped pads stretches every leg to 1e30 m.
    berth(&d, |_| {});
    let mut c = Call::new(0, &COGS);
    c.position[0] = 1e30;
    mode0_refused(
        &d,
        &mut c,
        &[
            "platforms[0].leg 1: leg length",
            "at the balance pose is above 1000 m",
        ],
    );
    let mut c = Call::new(0, &COGS);
    assert_eq!(c.run(), 0, "{}", fallback_last(&d));
    let mut e = Call::new(99, &COGS);
    assert_eq!(e.run(), 0);
}

/// This test binary re-run on the ignored test `name` alone; returns its stderr.
fn child_stderr(name: &str) -> String {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            name,
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{stdout}\n{stderr}"
    );
    stderr
}

/// The folder the child scenario `name` works in (the same path in parent and child).
fn scenario_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("fuzzymoor-{name}-scenario"))
}

#[test]
#[ignore = "a scenario run by time_restart_warns_once in a child process"]
fn scenario_time_restart() {
    let _g = serial();
    let d = scenario_dir("restart");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    set_env("FUZZYMOOR_LOG_DIR", &d);
    berth(&d, |_| {});
    assert_eq!(Call::new(0, &COGS).run(), 0);
    // 0, 0.1, ..., 1.0 s, then TIME restarts at 0 and runs to 0.5 s.
    for t in (0..=10).chain(0..=5) {
        for stage in [1, 2] {
            let mut m = Call::new(1, &COGS);
            m.time = t as f32 * 0.1;
            m.stage = stage;
            assert_eq!(m.run(), 0, "{}", fallback_last(&d));
        }
    }
    assert_eq!(Call::new(99, &COGS).run(), 0);
}

#[test]
fn time_restart_warns_once() {
    let _g = serial();
    let stderr = child_stderr("scenario_time_restart");
    let d = scenario_dir("restart");
    let warning = "TIME went back from 1 s to 0 s within one run";
    assert_eq!(stderr.matches(warning).count(), 1, "{stderr}");
    let events = std::fs::read_to_string(newest(&d, ".events.log").unwrap()).unwrap();
    let lines: Vec<&str> = events.lines().filter(|l| l.contains(warning)).collect();
    assert_eq!(lines.len(), 1, "{events}");
    assert!(lines[0].contains(" t=0 WARNING "), "{}", lines[0]);
    assert!(events.contains("MODE 99: 11 committed steps"), "{events}");
    let csv = std::fs::read_to_string(newest(&d, ".csv").unwrap()).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 11,
        "the restarted steps log no rows"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
#[ignore = "a scenario run by an_unusable_log_folder_falls_back in a child process"]
fn scenario_unusable_log_folder() {
    let _g = serial();
    let d = scenario_dir("logfolder");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    // log.dir names a regular file; FUZZYMOOR_LOG_DIR would override it.
    remove_env("FUZZYMOOR_LOG_DIR");
    let blocker = d.join("not-a-folder");
    std::fs::write(&blocker, "x").unwrap();
    berth(&d, |v| {
        v["log"]["dir"] = blocker.to_string_lossy().as_ref().into()
    });
    let _cwd = CwdGuard::enter(&d);
    assert_eq!(Call::new(0, &COGS).run(), 0, "{}", fallback_last(&d));
    assert_eq!(Call::new(99, &COGS).run(), 0);
    // FUZZYMOOR_LOG_DIR below a regular file: the configuration's log.dir is not tried (it
    // is overridden); the configuration's folder is.
    berth(&d, |_| {});
    set_env("FUZZYMOOR_LOG_DIR", &blocker.join("sub"));
    assert_eq!(Call::new(0, &COGS).run(), 0, "{}", fallback_last(&d));
    assert_eq!(Call::new(99, &COGS).run(), 0);
    remove_env("FUZZYMOOR_LOG_DIR");
}

#[test]
fn an_unusable_log_folder_falls_back() {
    let _g = serial();
    let stderr = child_stderr("scenario_unusable_log_folder");
    let d = scenario_dir("logfolder");
    let blocker = d.join("not-a-folder");
    let first = format!(
        "log folder unusable ({}: log file error: is a regular file, not a folder); this run's \
logs are in {} instead",
        blocker.display(),
        d.display()
    );
    let second = format!(
        "log folder unusable ({}: log file error: ",
        blocker.join("sub").display()
    );
    assert_eq!(stderr.matches(&first).count(), 1, "{stderr}");
    assert_eq!(stderr.matches(&second).count(), 1, "{stderr}");
    let mut logs: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".events.log"))
        .collect();
    logs.sort();
    assert_eq!(logs.len(), 2, "both runs log in the configuration's folder");
    let all: String = logs
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    assert!(all.contains(&format!("WARNING {first}")), "{all}");
    assert!(
        all.contains("(a fallback: log.dir of the configuration is unusable)")
            && all.contains("(a fallback: the folder of FUZZYMOOR_LOG_DIR is unusable)"),
        "{all}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The `time_s` column of every row of the newest CSV in `d`.
fn csv_times(d: &Path) -> Vec<f32> {
    let csv = std::fs::read_to_string(newest(d, ".csv").unwrap()).unwrap();
    csv.lines()
        .skip(1)
        .enumerate()
        .map(|(i, l)| {
            let mut cols = l.split(',');
            assert_eq!(
                cols.next(),
                Some(i.to_string().as_str()),
                "steps count up: {l}"
            );
            cols.next().unwrap().parse().unwrap()
        })
        .collect()
}

/// One STAGE 1 and one STAGE 2 call at `time` (s); returns the two ERRORFLAGs.
fn step(time: f32) -> [i32; 2] {
    [1, 2].map(|stage| {
        let mut m = Call::new(1, &COGS);
        m.time = time;
        m.stage = stage;
        m.position[1] = 0.05 * time.sin();
        m.run()
    })
}

#[test]
fn stage1_calls_from_several_threads_share_one_run_in_arrival_order() {
    let _g = serial();
    let d = temp_dir("hard-threads");
    set_env("FUZZYMOOR_LOG_DIR", &d);
    berth(&d, |_| {});
    // Two threads take turns, passing a token: MODE 0 on one, steps on both. The call at
    // 0.25 s arrives after the one at 0.3 s, so it re-evaluates that step and commits nothing.
    let order: [(usize, f32); 7] = [
        (0, f32::NAN),
        (1, 0.1),
        (0, 0.2),
        (1, 0.3),
        (0, 0.25),
        (0, 0.4),
        (1, 0.5),
    ];
    let (to_main, from_threads) = mpsc::channel::<i32>();
    let mut turns = Vec::new();
    let handles: Vec<_> = (0..2)
        .map(|who| {
            let (tx, rx) = mpsc::channel::<f32>();
            turns.push(tx);
            let back = to_main.clone();
            std::thread::spawn(move || {
                for time in rx {
                    let code = if time.is_nan() {
                        Call::new(0, &COGS).run()
                    } else {
                        let [a, b] = step(time);
                        a.max(b)
                    };
                    back.send(code + 1000 * who).unwrap();
                }
            })
        })
        .collect();
    for (who, time) in order {
        turns[who].send(time).unwrap();
        let answer = from_threads.recv().unwrap();
        assert_eq!(answer, 1000 * i32::try_from(who).unwrap(), "t={time}");
    }
    drop(turns);
    for h in handles {
        h.join().unwrap();
    }
    assert_eq!(Call::new(99, &COGS).run(), 0);
    assert_eq!(csv_times(&d), [0.1, 0.2, 0.3, 0.4, 0.5]);

    // Four threads racing: each STAGE 1 takes the next time from a shared counter before the
    // call, so calls may arrive out of time order. Those arriving after a later time are
    // re-evaluations: the committed times increase strictly, and the last issued time (which
    // nothing later can overtake) is committed last.
    berth(&d, |_| {});
    assert_eq!(Call::new(0, &COGS).run(), 0);
    let next = AtomicU32::new(1);
    let per_thread = 100;
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..per_thread {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    assert_eq!(step(k as f32 * 0.1), [0, 0]);
                }
            });
        }
    });
    assert_eq!(Call::new(99, &COGS).run(), 0);
    let times = csv_times(&d);
    assert!(times.windows(2).all(|w| w[1] > w[0] + 0.05), "{times:?}");
    assert_eq!(times.last().copied(), Some(4.0 * per_thread as f32 * 0.1));
    assert!(times.len() <= 4 * per_thread);
}
