//! Every failure class through the real cdylib: the exact ERRORFLAG code, zeroed FORCE and
//! ADDMASS, and the log line naming the cause. Also the benign answers (MODE 99 uninitialised,
//! absurd motions) and re-initialisation.

mod abi_support;

use abi_support::*;
use std::path::{Path, PathBuf};

const COGS: [[f32; 3]; 1] = [LNG_COG];

/// A small valid configuration in `dir` (constant controller, logs in `dir`).
fn write_config(dir: &Path, extra_top: &str, extra_platform: &str) -> PathBuf {
    let text = format!(
        r##"{{ {extra_top} "controller": {{"mode": "constant"}}, "log": {{"dir": "{}"}},
  "platforms": [{{"name": "#1", "pad_centre": [50, 25, 3], "pad_normal": [0, 1, 0] {extra_platform} }}] }}"##,
        dir.display()
    );
    let p = dir.join("fuzzymoor.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn fallback_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("fuzzymoor-fallback-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    set_env("FUZZYMOOR_LOG_DIR", &d);
    d
}

fn fallback_last(d: &Path) -> String {
    last_line(&d.join("fuzzymoor-fallback.log"))
}

fn mode0(cfg: &Path) -> Call {
    set_env("FUZZYMOOR_CONFIG", cfg);
    let mut c = Call::new(0, &COGS);
    c.run();
    c
}

fn finish() {
    let mut c = Call::new(99, &COGS);
    assert_eq!(c.run(), 0);
}

#[test]
fn null_errorflag_does_nothing_and_null_args_are_reported() {
    let _g = serial();
    let fb = fallback_dir();
    let f = user_force();
    let mut c = Call::new(1, &COGS);
    // SAFETY: ERRORFLAG NULL: the routine must return without touching anything.
    unsafe {
        f(
            &c.mode,
            c.i_control.as_ptr(),
            c.r_control.as_ptr(),
            &c.nstruc,
            &c.time,
            &c.timestep,
            &c.stage,
            c.position.as_ptr(),
            c.velocity.as_ptr(),
            c.cog.as_ptr(),
            c.force.as_mut_ptr(),
            c.addmass.as_mut_ptr(),
            std::ptr::null_mut(),
        );
    }
    assert!(
        c.force.iter().all(|x| *x == GARBAGE),
        "nothing written without ERRORFLAG"
    );
    // NULL MODE with valid sizes: code 301, outputs zeroed.
    let mut e = -7;
    // SAFETY: MODE is NULL on purpose; the rest is valid.
    unsafe {
        f(
            std::ptr::null(),
            c.i_control.as_ptr(),
            c.r_control.as_ptr(),
            &c.nstruc,
            &c.time,
            &c.timestep,
            &c.stage,
            c.position.as_ptr(),
            c.velocity.as_ptr(),
            c.cog.as_ptr(),
            c.force.as_mut_ptr(),
            c.addmass.as_mut_ptr(),
            &mut e,
        );
    }
    assert_eq!(e, 301);
    assert!(c.outputs_zero());
    assert!(
        fallback_last(&fb).contains("ERROR E301: argument MODE is a NULL"),
        "{}",
        fallback_last(&fb)
    );
    // NULL POSITION at MODE 0: 301 after zeroing.
    c.mode = 0;
    c.force.fill(GARBAGE);
    // SAFETY: POSITION NULL on purpose.
    unsafe {
        f(
            &c.mode,
            c.i_control.as_ptr(),
            c.r_control.as_ptr(),
            &c.nstruc,
            &c.time,
            &c.timestep,
            &c.stage,
            std::ptr::null(),
            c.velocity.as_ptr(),
            c.cog.as_ptr(),
            c.force.as_mut_ptr(),
            c.addmass.as_mut_ptr(),
            &mut e,
        );
    }
    assert_eq!(e, 301);
    assert!(c.outputs_zero());
    assert!(
        fallback_last(&fb).contains("E301: argument POSITION"),
        "{}",
        fallback_last(&fb)
    );
    // NULL FORCE: cannot zero, still reports.
    // SAFETY: FORCE NULL on purpose.
    unsafe {
        f(
            &c.mode,
            c.i_control.as_ptr(),
            c.r_control.as_ptr(),
            &c.nstruc,
            &c.time,
            &c.timestep,
            &c.stage,
            c.position.as_ptr(),
            c.velocity.as_ptr(),
            c.cog.as_ptr(),
            std::ptr::null_mut(),
            c.addmass.as_mut_ptr(),
            &mut e,
        );
    }
    assert_eq!(e, 301);
    assert!(fallback_last(&fb).contains("E301: argument FORCE"));
}

#[test]
fn nstruc_out_of_range() {
    let _g = serial();
    let fb = fallback_dir();
    for n in [0, -3, 101] {
        let mut c = Call::new(0, &COGS);
        c.nstruc = n;
        assert_eq!(c.run(), 302, "NSTRUC = {n}");
        assert!(
            c.force.iter().all(|x| *x == GARBAGE),
            "outputs cannot be sized: untouched"
        );
        let l = fallback_last(&fb);
        assert!(
            l.contains(&format!("ERROR E302: NSTRUC = {n} is not in 1..=100")),
            "{l}"
        );
    }
}

#[test]
fn mode1_before_mode0_unknown_mode_and_mode99_benign() {
    let _g = serial();
    let fb = fallback_dir();
    finish(); // whatever state: back to uninitialised
    let mut c = Call::new(1, &COGS);
    assert_eq!(c.run(), 304);
    assert!(c.outputs_zero());
    assert!(fallback_last(&fb).contains("ERROR E304: MODE 1 called before MODE 0"));
    let mut c = Call::new(7, &COGS);
    assert_eq!(c.run(), 306);
    assert!(c.outputs_zero());
    assert!(fallback_last(&fb).contains("ERROR E306: unknown MODE 7"));
    let mut c = Call::new(99, &COGS);
    assert_eq!(c.run(), 0, "MODE 99 without MODE 0 is benign");
    assert!(c.outputs_zero());
}

/// MODE 0 with configuration `cfg` fails with `code` and a fallback-log line containing
/// `needle`; the following MODE 1 answers 305 with zeroed outputs.
fn mode0_fails(fb: &Path, cfg: &Path, code: i32, needle: &str) {
    let c = mode0(cfg);
    assert_eq!(c.errorflag, code, "{}", fallback_last(fb));
    assert!(c.outputs_zero());
    let l = fallback_last(fb);
    assert!(
        l.contains(&format!("ERROR E{code}: ")) && l.contains(needle),
        "{l}"
    );
    let mut m1 = Call::new(1, &COGS);
    assert_eq!(m1.run(), 305);
    assert!(m1.outputs_zero());
    assert!(fallback_last(fb).contains(&format!(
        "E305: MODE 1 called after MODE 0 failed with code {code}"
    )));
}

#[test]
fn configuration_failures() {
    let _g = serial();
    let fb = fallback_dir();
    let d = temp_dir("errors-config");
    mode0_fails(
        &fb,
        &d.join("absent.json"),
        102,
        "absent.json: cannot read configuration",
    );
    let bad = d.join("bad.json");
    std::fs::write(
        &bad,
        "{\n  \"platforms\": [\n    {\"name\": \"#1\",, }\n  ]\n}\n",
    )
    .unwrap();
    mode0_fails(&fb, &bad, 103, "bad.json:3:");
    let cfg = write_config(&d, "", ", \"bogus_key\": 1");
    mode0_fails(&fb, &cfg, 103, "unknown field `bogus_key`");
    let cfg = write_config(&d, "", ", \"stroke_limit\": -0.5");
    mode0_fails(
        &fb,
        &cfg,
        104,
        "platforms[0].stroke_limit: must be a finite number > 0",
    );
    let cfg = write_config(&d, "", ", \"structure\": 2");
    mode0_fails(&fb, &cfg, 106, "structure 2 is not in 1..=1 (NSTRUC)");
    let cfg = write_config(&d, "", "");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("[50, 25, 3]", "[5e4, 25, 3]");
    std::fs::write(&cfg, text).unwrap();
    mode0_fails(&fb, &cfg, 104, "wrong structure or units");
    // Override out of range.
    let cfg = write_config(&d, "", "");
    set_env("FUZZYMOOR_CONFIG", &cfg);
    let mut c = Call::new(0, &COGS);
    c.i_control[0] = 9;
    assert_eq!(c.run(), 105);
    assert!(c.outputs_zero());
    assert!(
        fallback_last(&fb)
            .contains("E105: I_CONTROL(1) = 9: expected 0 (config), 1 (fis) or 2 (constant)")
    );
    let mut c = Call::new(0, &COGS);
    c.r_control[1] = 1.5;
    assert_eq!(c.run(), 105);
    assert!(fallback_last(&fb).contains("E105: R_CONTROL(2) = 1.5: level must be in (0, 1]"));
    // Non-finite R_CONTROL.
    let mut c = Call::new(0, &COGS);
    c.r_control[4] = f32::NAN;
    assert_eq!(c.run(), 303);
    assert!(fallback_last(&fb).contains("E303: R_CONTROL(5, structure 1) is not finite (NaN)"));
    // Log folder that cannot be created (a path below a regular file).
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        &format!("\"dir\": \"{}\"", d.display()),
        &format!("\"dir\": \"{}/sub\"", blocker.display()),
    );
    std::fs::write(&cfg, text).unwrap();
    mode0_fails(&fb, &cfg, 401, "log file error");
    // Timestep at MODE 0.
    let cfg = write_config(&d, "", "");
    set_env("FUZZYMOOR_CONFIG", &cfg);
    let mut c = Call::new(0, &COGS);
    c.timestep = 0.0;
    assert_eq!(c.run(), 309);
    assert!(fallback_last(&fb).contains("E309: TIMESTEP = 0 s is not > 0"));
}

#[test]
fn fis_failures() {
    let _g = serial();
    let fb = fallback_dir();
    let d = temp_dir("errors-fis");
    let cfg = d.join("fuzzymoor.json");
    let base = format!(
        r##"{{"controller": {{"mode": "fis", "fis": "c.fis"}}, "log": {{"dir": "{}"}},
  "platforms": [{{"name": "#1", "pad_centre": [50, 25, 3], "pad_normal": [0, 1, 0]}}]}}"##,
        d.display()
    );
    std::fs::write(&cfg, &base).unwrap();
    mode0_fails(&fb, &cfg, 201, "c.fis");
    std::fs::write(
        d.join("c.fis"),
        "[System]\nName='x'\nType='mamdani'\nNumInputs=zwei\n",
    )
    .unwrap();
    mode0_fails(&fb, &cfg, 201, "c.fis:4");
    std::fs::write(
        d.join("c.fis"),
        constant_fis(0.3, 0.6).replace("Name='Damp'", "Name='Daempfung'"),
    )
    .unwrap();
    mode0_fails(&fb, &cfg, 202, "no output named 'Damp'");
    // And a good FIS works (relative path resolved from the configuration's folder).
    std::fs::write(d.join("c.fis"), constant_fis(0.3, 0.6)).unwrap();
    let c = mode0(&cfg);
    assert_eq!(c.errorflag, 0, "{}", fallback_last(&fb));
    finish();
}

#[test]
fn mode1_input_failures_are_logged_in_the_run_log() {
    let _g = serial();
    let _fb = fallback_dir();
    let d = temp_dir("errors-mode1");
    let cfg = write_config(&d, "", "");
    let c = mode0(&cfg);
    assert_eq!(c.errorflag, 0);
    assert!(c.outputs_zero(), "MODE 0 writes zeros");
    let ev = newest(&d, ".events.log").expect("run event log");
    let text = std::fs::read_to_string(&ev).unwrap();
    assert!(
        text.contains(&format!(
            "configuration {} (found: environment variable FUZZYMOOR_CONFIG)",
            cfg.display()
        )),
        "{text}"
    );

    let mut m = Call::new(1, &COGS);
    m.position[1] = f32::NAN;
    assert_eq!(m.run(), 303);
    assert!(m.outputs_zero());
    assert!(
        last_line(&ev).contains("ERROR E303: POSITION(2, structure 1) is not finite (NaN)"),
        "{}",
        last_line(&ev)
    );
    let mut m = Call::new(1, &COGS);
    m.velocity[5] = f32::INFINITY;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: VELOCITY(6, structure 1) is not finite (inf)"));
    let mut m = Call::new(1, &COGS);
    m.time = f32::NAN;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: TIME(1, structure 1) is not finite (NaN)"));
    let mut m = Call::new(1, &COGS);
    m.cog[2] = f32::NEG_INFINITY;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: COG(3, structure 1)"));
    let mut m = Call::new(1, &COGS);
    m.stage = 3;
    assert_eq!(m.run(), 308);
    assert!(m.outputs_zero());
    assert!(last_line(&ev).contains("E308: STAGE = 3 at MODE 1 (expected 1 or 2)"));
    let mut m = Call::new(1, &COGS);
    m.timestep = -0.1;
    assert_eq!(m.run(), 309);
    assert!(last_line(&ev).contains("E309: TIMESTEP = -0.1 s is not > 0"));
    let mut m = Call::new(1, &[LNG_COG, LNG_COG]);
    assert_eq!(m.run(), 307);
    assert!(m.outputs_zero());
    assert!(last_line(&ev).contains("E307: NSTRUC = 2 differs from 1 given at MODE 0"));
    // A good call still works afterwards.
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 0);
    finish();
    assert!(
        last_line(&ev).contains("MODE 99: 1 committed steps"),
        "{}",
        last_line(&ev)
    );
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 304, "MODE 1 after MODE 99");
}

#[test]
fn panic_is_caught_logged_and_zeroed_then_mode0_recovers() {
    let _g = serial();
    let _fb = fallback_dir();
    let d = temp_dir("errors-panic");
    let cfg = write_config(&d, "", "");
    set_env("FUZZYMOOR_CONFIG", &cfg);
    let mut c = Call::new(0, &COGS);
    c.i_control[99] = 999;
    assert_eq!(c.run(), 0);
    let ev = newest(&d, ".events.log").unwrap();
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 900);
    assert!(m.outputs_zero());
    let l = last_line(&ev);
    assert!(
        l.contains("ERROR E900: internal panic caught in USER_FORCE")
            && l.contains("panic self-test"),
        "{l}"
    );
    assert!(l.contains("src/mooring/mod.rs"), "location recorded: {l}");
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 305, "state dropped after a panic");
    let c = mode0(&cfg);
    assert_eq!(c.errorflag, 0, "a new MODE 0 recovers");
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 0);
    finish();
}

#[test]
fn mode0_twice_reinitialises_and_absurd_motion_stays_finite() {
    let _g = serial();
    let _fb = fallback_dir();
    let d = temp_dir("errors-reinit");
    let cfg = write_config(&d, "\"ramp_time\": 0,", "");
    let logs = || {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.to_string_lossy().ends_with(".events.log"))
            .collect();
        v.sort();
        v
    };
    assert_eq!(mode0(&cfg).errorflag, 0);
    let before = logs();
    assert_eq!(before.len(), 1);
    let first = before[0].clone();
    assert_eq!(mode0(&cfg).errorflag, 0);
    let after = logs();
    assert_eq!(after.len(), 2, "each run gets its own log files");
    let second = after.into_iter().find(|p| *p != first).unwrap();
    assert!(
        std::fs::read_to_string(&first)
            .unwrap()
            .contains("re-initialised")
    );
    // A sane small offset gives a restoring force...
    let mut m = Call::new(1, &COGS);
    m.position[1] = -0.1;
    assert_eq!(m.run(), 0);
    assert!(
        m.force[1] > 0.0,
        "pulls back toward the quay: {:?}",
        m.force
    );
    // ...an absurd one releases the pad: finite zero force, code 0, logged.
    for (i, x) in [(0usize, 1.0e6f32), (1, -3.0e7), (5, 1.0e3)] {
        let mut m = Call::new(1, &COGS);
        m.time = 0.1 * (i as f32 + 1.0);
        m.position[i] = x;
        assert_eq!(m.run(), 0);
        assert!(
            m.force.iter().all(|f| f.is_finite() && f.abs() < 1.0e6),
            "{:?}",
            m.force
        );
    }
    let text = std::fs::read_to_string(&second).unwrap();
    assert!(
        text.contains("ALARM platform '#1': pad RELEASED by "),
        "{text}"
    );
    finish();
}
