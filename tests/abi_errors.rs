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

/// A fresh folder for the test's logs, named by `FUZZYMOOR_LOG_DIR`: the run logs and the
/// fallback log both go there (never into the source tree).
fn log_dir(name: &str) -> PathBuf {
    let d = temp_dir(name);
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
    let fb = log_dir("errors-null");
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
    let fb = log_dir("errors-nstruc");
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
fn a_missing_fallback_log_folder_is_created() {
    let _g = serial();
    let d = temp_dir("errors-fallback-folder").join("not").join("yet");
    assert!(!d.exists());
    set_env("FUZZYMOOR_LOG_DIR", &d);
    finish(); // whatever state: back to uninitialised
    let mut c = Call::new(1, &COGS);
    assert_eq!(c.run(), 304);
    assert!(fallback_last(&d).contains("ERROR E304: MODE 1 called before MODE 0"));
}

#[test]
fn mode1_before_mode0_unknown_mode_and_mode99_benign() {
    let _g = serial();
    let fb = log_dir("errors-order");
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
    let fb = log_dir("errors-config");
    let d = fb.clone();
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
    assert!(fallback_last(&fb).contains("E303: R_CONTROL(5) is not finite (NaN)"));
    // Log folder that cannot be created (a path below a regular file): not an error while a
    // fallback folder works; the logs go to the configuration's folder (`d`).
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        &format!("\"dir\": \"{}\"", d.display()),
        &format!("\"dir\": \"{}/sub\"", blocker.display()),
    );
    std::fs::write(&cfg, text).unwrap();
    {
        // FUZZYMOOR_LOG_DIR would replace log.dir: unset it; the fallback log then goes to
        // the working directory, a temporary one here.
        let cwd = d.join("cwd");
        std::fs::create_dir_all(&cwd).unwrap();
        let _cwd = CwdGuard::enter(&cwd);
        remove_env("FUZZYMOOR_LOG_DIR");
        let c = mode0(&cfg);
        assert_eq!(c.errorflag, 0, "{}", fallback_last(&cwd));
        let ev = std::fs::read_to_string(newest(&d, ".events.log").unwrap()).unwrap();
        assert!(
            ev.contains(&format!(
                "WARNING log folder unusable ({}/sub: ",
                blocker.display()
            )),
            "{ev}"
        );
        finish();
    }
    set_env("FUZZYMOOR_LOG_DIR", &d);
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
    let fb = log_dir("errors-fis");
    let d = fb.clone();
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
    let d = log_dir("errors-mode1");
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
        last_line(&ev).contains("ERROR E303: POSITION(2,1) is not finite (NaN)"),
        "{}",
        last_line(&ev)
    );
    let mut m = Call::new(1, &COGS);
    m.velocity[5] = f32::INFINITY;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: VELOCITY(6,1) is not finite (inf)"));
    let mut m = Call::new(1, &COGS);
    m.time = f32::NAN;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: TIME is not finite (NaN)"));
    let mut m = Call::new(1, &COGS);
    m.cog[2] = f32::NEG_INFINITY;
    assert_eq!(m.run(), 303);
    assert!(last_line(&ev).contains("E303: COG(3,1)"));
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
    let d = log_dir("errors-panic");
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
    assert!(l.contains("src/aqwa/selftest.rs"), "location recorded: {l}");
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
    let d = log_dir("errors-reinit");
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

/// Argument names in the order of the signature.
const ARGS: [&str; 13] = [
    "MODE",
    "I_CONTROL",
    "R_CONTROL",
    "NSTRUC",
    "TIME",
    "TIMESTEP",
    "STAGE",
    "POSITION",
    "VELOCITY",
    "COG",
    "FORCE",
    "ADDMASS",
    "ERRORFLAG",
];

/// Calls USER_FORCE with argument `null` (0-based, signature order) replaced by NULL; outputs
/// pre-filled with garbage. Returns ERRORFLAG.
fn run_with_null(c: &mut Call, null: usize) -> i32 {
    c.force.fill(GARBAGE);
    c.addmass.fill(GARBAGE);
    c.errorflag = -7;
    fn pick<T>(k: usize, null: usize, p: *const T) -> *const T {
        if k == null { std::ptr::null() } else { p }
    }
    fn pick_mut<T>(k: usize, null: usize, p: *mut T) -> *mut T {
        if k == null { std::ptr::null_mut() } else { p }
    }
    let f = user_force();
    // SAFETY: every non-NULL pointer has the size AQWA documents for NSTRUC.
    unsafe {
        f(
            pick(0, null, &c.mode),
            pick(1, null, c.i_control.as_ptr()),
            pick(2, null, c.r_control.as_ptr()),
            pick(3, null, &c.nstruc),
            pick(4, null, &c.time),
            pick(5, null, &c.timestep),
            pick(6, null, &c.stage),
            pick(7, null, c.position.as_ptr()),
            pick(8, null, c.velocity.as_ptr()),
            pick(9, null, c.cog.as_ptr()),
            pick_mut(10, null, c.force.as_mut_ptr()),
            pick_mut(11, null, c.addmass.as_mut_ptr()),
            pick_mut(12, null, &mut c.errorflag),
        );
    }
    c.errorflag
}

#[test]
fn null_pointer_for_each_argument_at_mode0_and_mode1() {
    let _g = serial();
    let d = log_dir("errors-null-each");
    let cfg = write_config(&d, "", "");
    for mode in [0, 1] {
        for (k, name) in ARGS.iter().enumerate().take(12) {
            if mode == 1 {
                // A live run, so the error goes to its event log.
                assert_eq!(mode0(&cfg).errorflag, 0);
            }
            let mut c = Call::new(mode, &COGS);
            let code = run_with_null(&mut c, k);
            assert_eq!(code, 301, "MODE {mode}, NULL {name}");
            let force_zero = c.force.iter().all(|x| *x == 0.0);
            let addmass_zero = c.addmass.iter().all(|x| *x == 0.0);
            let untouched = |v: &[f32]| v.iter().all(|x| *x == GARBAGE);
            match *name {
                // Without NSTRUC the outputs cannot be sized: left untouched (documented).
                "NSTRUC" => assert!(untouched(&c.force) && untouched(&c.addmass)),
                "FORCE" => assert!(addmass_zero, "ADDMASS still zeroed"),
                "ADDMASS" => assert!(force_zero, "FORCE still zeroed"),
                _ => assert!(force_zero && addmass_zero, "MODE {mode}, NULL {name}"),
            }
            let line = if mode == 0 {
                fallback_last(&d)
            } else {
                last_line(&newest(&d, ".events.log").unwrap())
            };
            assert!(
                line.contains(&format!(
                    "ERROR E301: argument {name} is a NULL or misaligned pointer"
                )),
                "MODE {mode}, NULL {name}: {line}"
            );
            // (A NULL MODE is not known to be a MODE 0: the state does not change.)
            if mode == 0 && k > 0 {
                let mut m = Call::new(1, &COGS);
                assert_eq!(m.run(), 305, "MODE 1 after the failed MODE 0 (NULL {name})");
                assert!(m.outputs_zero());
            }
        }
    }
    // NULL ERRORFLAG at MODE 1 of a live run: nothing is written, nothing changes.
    assert_eq!(mode0(&cfg).errorflag, 0);
    let mut c = Call::new(1, &COGS);
    assert_eq!(run_with_null(&mut c, 12), -7);
    assert!(c.force.iter().chain(&c.addmass).all(|x| *x == GARBAGE));
    // MODE 99 needs only MODE and ERRORFLAG: with every other pointer NULL it still closes
    // the run (benign, code 0).
    let mut c = Call::new(99, &COGS);
    c.errorflag = -7;
    let f = user_force();
    let n = std::ptr::null::<f32>();
    // SAFETY: MODE and ERRORFLAG valid, all else NULL on purpose.
    unsafe {
        f(
            &c.mode,
            std::ptr::null(),
            n,
            std::ptr::null(),
            n,
            n,
            std::ptr::null(),
            n,
            n,
            n,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            &mut c.errorflag,
        );
    }
    assert_eq!(c.errorflag, 0);
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 304, "the run was closed by MODE 99");
}

#[test]
fn non_finite_value_in_every_real_input_at_mode0_and_mode1() {
    let _g = serial();
    let d = log_dir("errors-nan-each");
    let cfg = write_config(&d, "", "");
    // Two structures (the platform is on structure 1), so per-structure indices are checked.
    let cogs = [LNG_COG, [1.0, -2.0, 3.0]];
    let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
    let mut cases: Vec<(&str, usize, usize)> = vec![("TIME", 0, 0), ("TIMESTEP", 0, 0)];
    for s in 1..=2 {
        for k in 1..=6 {
            cases.push(("POSITION", k, s));
            cases.push(("VELOCITY", k, s));
        }
        for k in 1..=3 {
            cases.push(("COG", k, s));
        }
    }
    for k in [1, 37, 100] {
        cases.push(("R_CONTROL", k, 0));
    }
    let mut count = 0;
    for mode in [0, 1] {
        set_env("FUZZYMOOR_CONFIG", &cfg);
        let mut good = Call::new(0, &cogs);
        assert_eq!(good.run(), 0);
        for (i, (arg, k, s)) in cases.iter().enumerate() {
            let v = bad[i % 3];
            let mut c = Call::new(mode, &cogs);
            match *arg {
                "TIME" => c.time = v,
                "TIMESTEP" => c.timestep = v,
                "POSITION" => c.position[(s - 1) * 6 + k - 1] = v,
                "VELOCITY" => c.velocity[(s - 1) * 6 + k - 1] = v,
                "COG" => c.cog[(s - 1) * 3 + k - 1] = v,
                _ => c.r_control[k - 1] = v,
            }
            let code = c.run();
            if mode == 1 && *arg == "R_CONTROL" {
                // R_CONTROL is read only at MODE 0 (documented): ignored at MODE 1.
                assert_eq!(code, 0, "R_CONTROL({k}) at MODE 1");
                continue;
            }
            let name = match (k, s) {
                (0, _) => arg.to_string(),
                (k, 0) => format!("{arg}({k})"),
                (k, s) => format!("{arg}({k},{s})"),
            };
            assert_eq!(code, 303, "MODE {mode}: {name} = {v}");
            assert!(c.outputs_zero(), "MODE {mode}: {name}");
            let line = if mode == 0 {
                fallback_last(&d)
            } else {
                last_line(&newest(&d, ".events.log").unwrap())
            };
            assert!(
                line.contains(&format!("ERROR E303: {name} is not finite ({v})")),
                "MODE {mode}: {line}"
            );
            count += 1;
            if mode == 0 {
                // Restore a live run for the next case.
                let mut good = Call::new(0, &cogs);
                assert_eq!(good.run(), 0);
            }
        }
        // A good call still works after the rejected ones.
        let mut m = Call::new(1, &cogs);
        assert_eq!(m.run(), 0);
    }
    assert_eq!(count, 2 * (2 + 2 * 15) + 3);
    finish_n(2);
}

fn finish_n(n: usize) {
    let mut c = Call::new(99, &vec![LNG_COG; n]);
    assert_eq!(c.run(), 0);
}

#[test]
fn mode1_with_bad_nstruc_unknown_mode_and_after_failed_reinit() {
    let _g = serial();
    let d = log_dir("errors-mode1-order");
    let cfg = write_config(&d, "", "");
    assert_eq!(mode0(&cfg).errorflag, 0);
    let ev = newest(&d, ".events.log").unwrap();
    for n in [0, -1, 101, i32::MAX] {
        let mut m = Call::new(1, &COGS);
        m.nstruc = n;
        assert_eq!(m.run(), 302, "NSTRUC = {n} at MODE 1");
        assert!(
            m.force.iter().all(|x| *x == GARBAGE),
            "outputs cannot be sized: untouched"
        );
        assert!(
            last_line(&ev).contains(&format!("ERROR E302: NSTRUC = {n} is not in 1..=100")),
            "{}",
            last_line(&ev)
        );
    }
    for mode in [-1, 2, 98, 100] {
        let mut m = Call::new(mode, &COGS);
        assert_eq!(m.run(), 306, "MODE {mode}");
        assert!(m.outputs_zero());
        assert!(
            last_line(&ev).contains(&format!(
                "ERROR E306: unknown MODE {mode} (expected 0, 1 or 99)"
            )),
            "{}",
            last_line(&ev)
        );
    }
    // An unknown MODE does not end the run (documented): MODE 1 still works.
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 0);
    // A second MODE 0 that fails drops the run: MODE 1 then answers 305.
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{").unwrap();
    assert_eq!(mode0(&bad).errorflag, 103);
    let mut m = Call::new(1, &COGS);
    assert_eq!(m.run(), 305);
    assert!(m.outputs_zero());
    assert!(fallback_last(&d).contains("E305: MODE 1 called after MODE 0 failed with code 103"));
    assert!(
        std::fs::read_to_string(&ev)
            .unwrap()
            .contains("a new MODE 0 arrived: this run's state is dropped"),
        "the old run was closed"
    );
}

#[test]
fn absurd_motions_keep_forces_finite_and_within_capacity() {
    let _g = serial();
    let d = log_dir("errors-absurd");
    let cfg = lng_berth_config(&d, "lng_berth.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cfg).unwrap()).unwrap();
    v["ramp_time"] = 0.into();
    std::fs::write(&cfg, v.to_string()).unwrap();
    let cap: f64 = v["platforms"][0]["leg_capacity"].as_f64().unwrap();
    // Σ over 2 platforms × 6 legs of the leg capacity bounds |F|; |M| ≤ that × the largest
    // lever from the COG to a pad joint (pads at x = ±50, y = 25, z = 3; joint circle 1.2 m).
    let f_max = 12.0 * cap;
    let lever = (51.2f64.powi(2) + 26.2f64.powi(2) + 5.96f64.powi(2)).sqrt();
    let m_max = f_max * lever;
    let cases: [(usize, bool, f32); 10] = [
        (0, false, 1.0e6),
        (1, false, -3.0e7),
        (2, false, 1.0e9),
        (3, false, 30.0),
        (5, false, -1.0e3),
        (0, true, 1.0e6),
        (1, true, -1.0e8),
        (2, true, 3.0e7),
        (4, true, 1.0e4),
        (5, true, -1.0e5),
    ];
    for (i, (k, velocity, x)) in cases.into_iter().enumerate() {
        // Each case in a fresh run (the pads start attached).
        assert_eq!(mode0(&cfg).errorflag, 0);
        for stage in [1, 2] {
            let mut m = Call::new(1, &[LNG_COG]);
            m.time = 0.1;
            m.stage = stage;
            if velocity {
                m.velocity[k] = x;
            } else {
                m.position[k] += x;
            }
            assert_eq!(m.run(), 0, "case {i}, STAGE {stage}");
            let f = m.force.iter().map(|x| f64::from(*x)).collect::<Vec<_>>();
            assert!(f.iter().all(|x| x.is_finite()), "case {i}: {f:?}");
            let fn_ = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            let mn = (f[3] * f[3] + f[4] * f[4] + f[5] * f[5]).sqrt();
            assert!(
                fn_ <= f_max * (1.0 + 1e-6) && mn <= m_max * (1.0 + 1e-6),
                "case {i}: {f:?}"
            );
        }
    }
    finish();
    // The CSV of the last run: every leg force within the capacity.
    let csv = std::fs::read_to_string(newest(&d, ".csv").unwrap()).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for row in csv.lines().skip(1) {
        for (h, x) in header.iter().zip(row.split(',')) {
            if h.contains("leg_force") && h.ends_with("_N") && !h.contains("util") {
                let x: f64 = x.parse().unwrap();
                assert!(x.abs() <= cap * (1.0 + 1e-6), "{h} = {x}");
            }
        }
    }
    let ev = std::fs::read_to_string(newest(&d, ".events.log").unwrap()).unwrap();
    assert!(ev.contains("pad RELEASED by"), "{ev}");
}
