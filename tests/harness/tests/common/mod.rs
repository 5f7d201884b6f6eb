//! What several integration tests share: one job of a case through `aqwa-harness run`, the
//! command a study runs per job.

use aqwa_harness::case::Case;
use std::path::Path;
use std::process::Command;

/// Writes `case` to `dir/case.json`, runs `aqwa-harness run` on it into `dir/run`, checks that
/// it succeeded (the failure names `label` and shows the output), and returns its
/// `summary.json`.
pub fn run_job(label: &str, case: &Case, dir: &Path) -> serde_json::Value {
    std::fs::create_dir_all(dir).unwrap();
    let case_file = dir.join("case.json");
    std::fs::write(&case_file, serde_json::to_string_pretty(case).unwrap()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .args(["run", case_file.to_str().unwrap(), "--out"])
        .arg(dir.join("run"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{label}: stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(dir.join("run/summary.json")).unwrap()).unwrap()
}
