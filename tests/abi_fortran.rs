//! Builds `tests/fortran/aqwa_caller.f90` with gfortran — USER_FORCE declared as AQWA does
//! (all by reference, INTEGER/REAL KIND=4, column-major, no VALUE) — links it to the built
//! cdylib and runs the whole MODE 0/1/99 sequence, plus a broken configuration (ERRORFLAG ≠ 0,
//! no crash). Under CI=true a missing gfortran fails the test; otherwise it skips loudly.

mod abi_support;

use abi_support::*;
use std::process::Command;

#[test]
fn fortran_caller_runs_the_aqwa_sequence() {
    let _g = serial();
    let found = Command::new("gfortran")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "gfortran is required under CI=true (ci/test.sh installs it)"
        );
        eprintln!("\n*** SKIPPED: gfortran not found; install it to run this test ***\n");
        return;
    }
    let d = temp_dir("fortran");
    let lib = library_path();
    let libdir = lib.parent().unwrap();
    let exe = d.join("aqwa_caller");
    let out = Command::new("gfortran")
        .args(["-Wall", "-Wextra", "-Werror", "-O1", "-std=f2008"])
        .arg(format!("-J{}", d.display()))
        .arg(repo().join("tests/fortran/aqwa_caller.f90"))
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", libdir.display()))
        .arg(format!("-Wl,-rpath,{}", libdir.display()))
        .arg("-luser_force64")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gfortran failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // Good configuration: the berth's two platforms on structure 2 of 2.
    let cfg = lng_berth_config(&d, "lng_berth.json");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("\"structure\": 1", "\"structure\": 2");
    std::fs::write(&cfg, text).unwrap();
    let run = Command::new(&exe)
        .arg("good")
        .env("FUZZYMOOR_CONFIG", &cfg)
        .env("FUZZYMOOR_LOG_DIR", &d)
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{so}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(so.contains("all checks passed"), "{so}");

    // Broken configuration: ERRORFLAG 103 at MODE 0, 305 at MODE 1, no crash.
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{ \"platforms\": [ }").unwrap();
    let run = Command::new(&exe)
        .arg("bad")
        .env("FUZZYMOOR_CONFIG", &bad)
        .env("FUZZYMOOR_LOG_DIR", &d)
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{so}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        so.contains("MODE 0 ERRORFLAG = 103") && so.contains("all checks passed"),
        "{so}"
    );
    let fb = std::fs::read_to_string(d.join("fuzzymoor-fallback.log")).unwrap();
    assert!(
        fb.contains("ERROR E103: ") && fb.contains("bad.json:1:"),
        "{fb}"
    );
}
