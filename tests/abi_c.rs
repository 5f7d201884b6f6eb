//! Compiles `tests/c/abi_smoke.c` with `gcc -Wall -Wextra -Werror -Iinclude`, links it to the
//! built cdylib and runs it: catches any drift between `include/user_force.h` and the Rust
//! signature. Also checks that the header mirrors the error-code table of
//! `src/mooring/error.rs`.

mod abi_support;

use abi_support::*;
use std::process::Command;

fn compiler_or_skip(name: &str) -> bool {
    let found = Command::new(name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{name} is required under CI=true (ci/test.sh installs it)"
        );
        eprintln!("\n*** SKIPPED: {name} not found; install it to run this test ***\n");
    }
    found
}

#[test]
fn header_mirrors_the_error_code_table() {
    let h = std::fs::read_to_string(repo().join("include/user_force.h")).unwrap();
    for (code, name, _) in user_force64::mooring::error::codes::TABLE {
        assert!(
            h.contains(&format!("#define {name} {code}\n")),
            "header lacks {name} {code}"
        );
    }
    let defines = h.lines().filter(|l| l.starts_with("#define UF_")).count();
    assert_eq!(
        defines,
        user_force64::mooring::error::codes::TABLE.len(),
        "no extra codes"
    );
}

#[test]
fn c_program_calls_user_force_through_the_header() {
    let _g = serial();
    if !compiler_or_skip("gcc") {
        return;
    }
    let d = temp_dir("c-smoke");
    let lib = library_path();
    let libdir = lib.parent().unwrap();
    let exe = d.join("abi_smoke");
    let out = Command::new("gcc")
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O1",
        ])
        .arg(format!("-I{}", repo().join("include").display()))
        .arg(repo().join("tests/c/abi_smoke.c"))
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", libdir.display()))
        .arg(format!("-Wl,-rpath,{}", libdir.display()))
        .args(["-luser_force64", "-lm"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gcc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cfg = lng_berth_config(&d, "lng_berth.json");
    let run = Command::new(&exe)
        .env("FUZZYMOOR_CONFIG", &cfg)
        .env("FUZZYMOOR_LOG_DIR", &d)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "C caller failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains(" passed, 0 failed"), "{stdout}");
}
