//! The command line exactly as scripts use it:
//! `aqwa-harness run [CASE.json] [--out DIR] [--duration SECONDS] [--modes LIST] [--sea-state INDEX] [--plugin PATH]`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn harness(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .args(args)
        .output()
        .expect("run aqwa-harness")
}

fn tmp(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("host_cli_{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn runs_selected_modes_and_sea_state() {
    let out = tmp("run");
    let o = harness(&[
        "run",
        "--modes",
        "free,conventional",
        "--sea-state",
        "1",
        "--duration",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("h4-1.8m") && stdout.contains("conventional"),
        "{stdout}"
    );
    assert!(!stdout.contains("h4-0.8m"), "only sea state 1 runs");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let seas = v["sea_states"].as_array().unwrap();
    assert_eq!(seas.len(), 1);
    let modes: Vec<&String> = seas[0]["modes"].as_object().unwrap().keys().collect();
    assert_eq!(modes, ["conventional", "free"]);
    let csv = std::fs::read_to_string(out.join("h4-1.8m_free.csv")).unwrap();
    assert_eq!(csv.lines().count(), 51);
    assert!(out.join("h4-1.8m_motions.svg").exists());
}

#[test]
fn case_file_is_read_and_its_errors_name_the_line() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/example.json");
    let out = tmp("case");
    let o = harness(&[
        "run",
        example.to_str().unwrap(),
        "--modes",
        "conventional",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let s = &v["sea_states"][0];
    assert_eq!(s["name"], "h4-1.2m-tp10-135deg");
    assert_eq!(s["heading"].as_f64(), Some(135.0));
    assert_eq!(
        s["moorings"]["conventional"]["fenders"]
            .as_object()
            .unwrap()
            .len(),
        2
    );

    let bad = tmp("bad");
    std::fs::create_dir_all(&bad).unwrap();
    let f = bad.join("case.json");
    std::fs::write(
        &f,
        "{\n  \"dt\": 0.1,\n  \"sea_states\": [{\"name\": \"a\", \"h4\": 1.0}]\n}\n",
    )
    .unwrap();
    let o = harness(&["run", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("{}:3:", f.display())) && err.contains("tp"),
        "{err}"
    );
}

#[test]
fn bad_arguments_are_clear_errors() {
    let o = harness(&["run", "--modes", "free,actve"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown mode \"actve\""));
    let o = harness(&[
        "run",
        "--modes",
        "free",
        "--sea-state",
        "5",
        "--out",
        tmp("ss").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--sea-state 5: the case has 2 sea states")
    );
    let o = harness(&[
        "run",
        "--modes",
        "active",
        "--duration",
        "1",
        "--plugin",
        "/nonexistent/lib.so",
        "--out",
        tmp("pl").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("cannot load USER_FORCE library /nonexistent/lib.so")
    );
    let o = harness(&["run", "--duration", "-3", "--modes", "free"]);
    assert!(!o.status.success());
}
