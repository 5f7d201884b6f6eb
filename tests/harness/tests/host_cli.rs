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

/// A third-party library: a C `USER_FORCE` holding the ship with a linear sway/surge/yaw
/// spring-damper about its MODE 0 position (state kept between calls, as real DLLs do).
const SPRING_C: &str = r#"
#include <stdint.h>
static float x0[6];
void USER_FORCE(const int32_t *mode, const int32_t *ic, const float *rc, const int32_t *nstruc,
                const float *time, const float *dt, const int32_t *stage, const float *pos,
                const float *vel, const float *cog, float *force, float *addmass, int32_t *err) {
  (void)ic; (void)rc; (void)time; (void)dt; (void)stage; (void)cog;
  *err = 0;
  for (int k = 0; k < 6 * *nstruc; ++k) force[k] = 0.0f;
  for (int k = 0; k < 36 * *nstruc; ++k) addmass[k] = 0.0f;
  if (*mode == 0) { for (int k = 0; k < 6; ++k) x0[k] = pos[k]; return; }
  if (*mode != 1) return;
  force[0] = -2.0e6f * (pos[0] - x0[0]) - 1.0e6f * vel[0];
  force[1] = -4.0e6f * (pos[1] - x0[1]) - 2.0e6f * vel[1];
  force[5] = -4.0e10f * (pos[5] - x0[5]) - 1.0e10f * vel[5];
}
"#;

#[test]
fn drives_another_users_library_given_by_path() {
    let dir = tmp("spring");
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("spring.c");
    std::fs::write(&src, SPRING_C).unwrap();
    let lib = dir.join("libspring.so");
    let st = Command::new("cc")
        .args([
            "-shared", "-fPIC", "-O1", "-Wall", "-Wextra", "-Werror", "-o",
        ])
        .arg(&lib)
        .arg(&src)
        .status()
        .expect("cc must be installed (ci/test.sh installs gcc)");
    assert!(st.success());
    let out = dir.join("out");
    // No fuzzymoor configuration for a foreign library.
    let case = dir.join("case.json");
    std::fs::write(
        &case,
        r#"{"plugin": {"active_config": null, "passive_config": null}}"#,
    )
    .unwrap();
    let o = harness(&[
        "run",
        case.to_str().unwrap(),
        "--modes",
        "passive,active",
        "--sea-state",
        "1",
        "--duration",
        "20",
        "--plugin",
        lib.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let s = &v["sea_states"][0];
    assert_eq!(
        s["run"]["active"]["plugin_calls"].as_u64(),
        Some(2 * 200 + 2)
    );
    assert!(
        s["platforms"].get("active").is_none(),
        "no fuzzymoor step log from a foreign DLL"
    );
    let sway = s["modes"]["active"]["sway"]["significant"]
        .as_f64()
        .unwrap();
    assert!(sway > 0.0 && sway < 1.0, "sway {sway}");
}
