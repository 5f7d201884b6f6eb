//! Log files and ADDMASS through the real cdylib: CSV header/rows agree and rows appear only
//! on committed STAGE 1 steps with the configured decimation (and the I_CONTROL(2) override),
//! diagnostic mode records every call's raw arguments, ADDMASS carries the moving mass.

mod abi_support;

use abi_support::*;

fn run_dir(name: &str, mutate: impl Fn(&mut serde_json::Value)) -> std::path::PathBuf {
    let d = temp_dir(name);
    set_env("FUZZYMOOR_LOG_DIR", &d);
    let p = lng_berth_config(&d, "lng_berth.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    mutate(&mut v);
    std::fs::write(&p, v.to_string()).unwrap();
    set_env("FUZZYMOOR_CONFIG", &p);
    d
}

fn sequence(ic: [i32; 100], steps: usize) -> Vec<Call> {
    let cogs = [LNG_COG];
    let mut c = Call::new(0, &cogs);
    c.i_control = ic;
    assert_eq!(c.run(), 0);
    let mut calls = Vec::new();
    for n in 0..steps {
        for stage in [1, 2] {
            let mut m = Call::new(1, &cogs);
            m.time = n as f32 * 0.1;
            m.stage = stage;
            m.position[1] = -0.2 * (0.3 * n as f32).sin();
            m.velocity[1] = -0.06 * (0.3 * n as f32).cos();
            assert_eq!(m.run(), 0);
            calls.push(m);
        }
    }
    let mut e = Call::new(99, &cogs);
    assert_eq!(e.run(), 0);
    calls
}

#[test]
fn csv_rows_follow_committed_steps_and_decimation() {
    let _g = serial();
    let d = run_dir("logs-csv", |v| v["log"]["decimation"] = 3.into());
    sequence([0; 100], 30);
    let csv = std::fs::read_to_string(newest(&d, ".csv").unwrap()).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "step");
    assert!(header.contains(&"u2_leg_force6_N") && header.contains(&"u1_stroke1_m"));
    assert_eq!(lines.len(), 1 + 10, "steps 0, 3, …, 27");
    for (i, l) in lines[1..].iter().enumerate() {
        let cols: Vec<&str> = l.split(',').collect();
        assert_eq!(cols.len(), header.len(), "row {i}");
        assert_eq!(cols[0], (3 * i).to_string());
        assert!(
            cols[2..]
                .iter()
                .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite)),
            "{l}"
        );
    }
    // I_CONTROL(2) overrides the decimation; I_CONTROL(4) = 2 switches the CSV off.
    let d = run_dir("logs-csv2", |_| {});
    let mut ic = [0; 100];
    ic[1] = 10;
    sequence(ic, 30);
    let csv = std::fs::read_to_string(newest(&d, ".csv").unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3);
    let d = run_dir("logs-csv3", |_| {});
    ic[3] = 2;
    sequence(ic, 5);
    assert!(newest(&d, ".csv").is_none());
}

#[test]
fn diagnostic_mode_logs_every_raw_call() {
    let _g = serial();
    let d = run_dir("logs-diag", |v| v["log"]["diagnostic"] = true.into());
    let calls = sequence([0; 100], 4);
    let diag = std::fs::read_to_string(newest(&d, ".diag.csv").unwrap()).unwrap();
    let rows: Vec<&str> = diag.lines().skip(1).collect();
    assert_eq!(
        rows.len(),
        1 + calls.len() + 1,
        "MODE 0 + every MODE 1 call + MODE 99"
    );
    assert!(
        rows[0].starts_with("0,1,0,0.1,1,-7,"),
        "MODE 0: {}",
        rows[0]
    );
    assert!(
        rows[rows.len() - 1].starts_with("99,1,0,0.1,1,-7,"),
        "{}",
        rows[rows.len() - 1]
    );
    let last = rows[rows.len() - 2];
    let c = calls.last().unwrap();
    let expect = format!(
        "1,2,{},{},1,-7,{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        c.time,
        c.timestep,
        c.position[0],
        c.position[1],
        c.position[2],
        c.position[3],
        c.position[4],
        c.position[5],
        c.velocity[0],
        c.velocity[1],
        c.velocity[2],
        c.velocity[3],
        c.velocity[4],
        c.velocity[5],
        c.cog[0],
        c.cog[1],
        c.cog[2]
    );
    assert_eq!(last, expect);
    // A call rejected for its values (STAGE 3) is still recorded raw, before validation.
    let d = run_dir("logs-diag2", |v| v["log"]["diagnostic"] = true.into());
    let _ = d;
    let mut c = Call::new(0, &[LNG_COG]);
    assert_eq!(c.run(), 0);
    let mut m = Call::new(1, &[LNG_COG]);
    m.stage = 3;
    m.time = f32::NAN;
    assert_eq!(m.run(), 308);
    let diag = std::fs::read_to_string(newest(&d, ".diag.csv").unwrap()).unwrap();
    assert!(
        diag.lines()
            .last()
            .unwrap()
            .starts_with("1,3,NaN,0.1,1,-7,"),
        "{diag}"
    );
    let mut e = Call::new(99, &[LNG_COG]);
    assert_eq!(e.run(), 0);
}

#[test]
fn addmass_carries_the_moving_platform_mass() {
    let _g = serial();
    let _d = run_dir("logs-addmass", |v| v["add_mass"] = true.into());
    let cogs = [LNG_COG];
    let mut c = Call::new(0, &cogs);
    assert_eq!(c.run(), 0);
    let mut m = Call::new(1, &cogs);
    assert_eq!(m.run(), 0);
    let a = |i: usize, j: usize| f64::from(m.addmass[j * 6 + i]);
    // Two units of 10 t each (fis/lng_berth.json or fis/lng_berth_2units_vacuum.json), pads at x = ±50, y = 25, z = 3, COG
    // (0, 0, 5.96): translational mass 20 t, yaw inertia Σ m (x² + y²).
    assert_eq!(a(0, 0), 2.0e4);
    assert_eq!(a(1, 1), 2.0e4);
    for i in 0..6 {
        for j in 0..6 {
            assert!((a(i, j) - a(j, i)).abs() <= 1e-6 * a(5, 5), "symmetric");
        }
    }
    let izz = 2.0 * 1.0e4 * (50.0f64 * 50.0 + 25.0 * 25.0);
    assert!((a(5, 5) - izz).abs() < 1e-6 * izz, "{} vs {izz}", a(5, 5));
    // Moment about z from a surge acceleration: M_z = −m·r_y·a_x summed: −2·1e4·25.
    assert!((a(5, 0) + 2.0 * 1.0e4 * 25.0).abs() < 1e-3);
    let mut e = Call::new(99, &cogs);
    assert_eq!(e.run(), 0);
    // I_CONTROL(5) = 2 switches it off again.
    let mut c = Call::new(0, &cogs);
    c.i_control[4] = 2;
    assert_eq!(c.run(), 0);
    let mut m = Call::new(1, &cogs);
    assert_eq!(m.run(), 0);
    assert!(m.addmass.iter().all(|x| *x == 0.0));
    let mut e = Call::new(99, &cogs);
    assert_eq!(e.run(), 0);
}

#[test]
fn configuration_found_beside_the_library() {
    let _g = serial();
    user_force(); // load the library first
    let d = temp_dir("logs-beside-lib");
    set_env("FUZZYMOOR_LOG_DIR", &d);
    let cfg_src = lng_berth_config(&d, "lng_berth.json");
    let beside = loaded_library_dir().join("fuzzymoor.json");
    std::fs::copy(&cfg_src, &beside).unwrap();
    // SAFETY: tests are serialised by `serial()`.
    unsafe { std::env::remove_var("FUZZYMOOR_CONFIG") };
    let cwd_cfg = std::env::current_dir().unwrap().join("fuzzymoor.json");
    assert!(
        !cwd_cfg.exists(),
        "a stray {} would take precedence",
        cwd_cfg.display()
    );
    let mut c = Call::new(0, &[LNG_COG]);
    assert_eq!(c.run(), 0);
    let ev = std::fs::read_to_string(newest(&d, ".events.log").unwrap()).unwrap();
    assert!(
        ev.contains(&format!(
            "configuration {} (found: beside the plugin library)",
            beside.display()
        )),
        "{ev}"
    );
    let mut e = Call::new(99, &[LNG_COG]);
    assert_eq!(e.run(), 0);
    std::fs::remove_file(&beside).unwrap();
    // Nothing anywhere now: 101 listing the searched places.
    let fb = d.join("fuzzymoor-fallback.log");
    let mut c = Call::new(0, &[LNG_COG]);
    assert_eq!(c.run(), 101);
    let l = last_line(&fb);
    assert!(
        l.contains("E101: no configuration file found (searched: ")
            && l.contains(&beside.display().to_string()),
        "{l}"
    );
}

/// `./fuzzymoor.json` in the working directory (AQWA runs in the `.DAT`'s folder), with
/// relative paths resolved from the configuration's folder and, without
/// `FUZZYMOOR_LOG_DIR`, the logs beside the configuration (`log.dir` = ".").
#[test]
fn configuration_found_in_the_working_directory() {
    let _g = serial();
    let d = temp_dir("logs-cwd");
    std::fs::create_dir_all(d.join("controllers")).unwrap();
    std::fs::copy(
        repo().join("fis/active_mooring_5x5.fis"),
        d.join("controllers/c.fis"),
    )
    .unwrap();
    let text = std::fs::read_to_string(repo().join("fis/lng_berth.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["controller"]["fis"] = "controllers/c.fis".into();
    std::fs::write(d.join("fuzzymoor.json"), v.to_string()).unwrap();
    remove_env("FUZZYMOOR_CONFIG");
    remove_env("FUZZYMOOR_LOG_DIR");
    let cwd = CwdGuard::enter(&d);
    let wd = std::env::current_dir().unwrap();
    let mut c = Call::new(0, &[LNG_COG]);
    assert_eq!(c.run(), 0);
    let mut e = Call::new(99, &[LNG_COG]);
    assert_eq!(e.run(), 0);
    drop(cwd);
    let ev = std::fs::read_to_string(newest(&d, ".events.log").expect("logs beside the config"))
        .unwrap();
    for needle in [
        format!(
            "configuration {} (found: working directory)",
            wd.join("fuzzymoor.json").display()
        ),
        format!("controller: FIS {}", wd.join("controllers/c.fis").display()),
        format!("log folder {} (log.dir of the configuration)", wd.display()),
    ] {
        assert!(ev.contains(&needle), "{needle}\n{ev}");
    }
}

#[test]
fn newlines_in_platform_names_cannot_forge_event_lines() {
    let _g = serial();
    let forged = "2026-01-01T00:00:00Z t=0 INFO SUMMARY unit=1 name=\"#1\" steps=999999";
    let d = run_dir("logs-inject", |v| {
        for (i, p) in v["platforms"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .enumerate()
        {
            p["name"] = serde_json::Value::String(format!("#{}\n{forged}\r\n", i + 1));
        }
    });
    sequence([0; 100], 5);
    let ev = std::fs::read_to_string(newest(&d, ".events.log").unwrap()).unwrap();
    let platforms = ev.lines().filter(|l| l.contains("unit u")).count();
    assert!(platforms >= 2, "{ev}");
    for l in ev.lines() {
        assert!(
            l.len() > 21
                && l.as_bytes()[4] == b'-'
                && l[..20].ends_with('Z')
                && !l.starts_with(forged),
            "every line is one event with its own time stamp: {l:?}"
        );
    }
    // The message of an event: what follows "<UTC> t=<TIME> <LEVEL> ".
    let summaries: Vec<&str> = ev
        .lines()
        .filter(|l| {
            l.splitn(4, ' ')
                .nth(3)
                .unwrap_or("")
                .starts_with("SUMMARY ")
        })
        .collect();
    assert_eq!(summaries.len(), platforms, "{ev}");
    assert!(
        summaries
            .iter()
            .all(|l| l.contains(" steps=5 ") && l.contains(r"\n")),
        "{ev}"
    );
}
