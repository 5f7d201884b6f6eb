//! The command line exactly as scripts use it:
//! `aqwa-harness run [CASE.json] [--out DIR] [--duration SECONDS] [--transient SECONDS]
//! [--modes LIST] [--sea-state INDEX] [--plugin PATH]`.
//!
//! The plugin modes need our plugin built beside the binary (`cargo build --workspace`, or the
//! `deps/` copy `cargo test --workspace` builds).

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
        "--transient",
        "0",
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

/// `--threads 1` and `--threads 2` (wave synthesis in one or two blocks, the radiation memory
/// in line or on a second thread) write the same time series, byte for byte.
#[test]
fn the_number_of_threads_changes_no_result() {
    let series = |threads: &str| {
        let out = tmp(&format!("threads{threads}"));
        let o = harness(&[
            "run",
            "--modes",
            "free,active",
            "--sea-state",
            "1",
            "--duration",
            "120",
            "--transient",
            "0",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        ["h4-1.8m_free.csv", "h4-1.8m_active.csv"]
            .map(|f| std::fs::read_to_string(out.join(f)).unwrap())
    };
    let (one, two) = (series("1"), series("2"));
    assert_eq!(one[0].lines().count(), 1201);
    assert!(one == two, "--threads 1 and 2 differ");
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
        "--transient",
        "0",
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
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown mode \"actve\""));
    let o = harness(&[
        "run",
        "--modes",
        "active",
        "--duration",
        "1",
        "--transient",
        "0",
        "--plugin",
        "/nonexistent/lib.so",
        "--out",
        tmp("pl").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("cannot load USER_FORCE library /nonexistent/lib.so")
    );
}

/// Values clap cannot know are wrong until the case is read exit 2 like every usage error, with
/// clap's usage line, and run nothing.
#[test]
fn bad_values_are_usage_errors_with_status_2() {
    let out = tmp("usage");
    for (args, says) in [
        (
            &["--sea-state", "5"][..],
            "--sea-state 5: the case has 2 sea states",
        ),
        (&["--sea-state", "-1"], "invalid digit"),
        (&["--duration", "0"], "must be > 0"),
        (&["--duration", "-3"], "must be > 0"),
        (&["--duration", "nan"], "not a finite number"),
        (&["--duration", "abc"], "not a number of seconds"),
        (&["--transient", "-1"], "must be ≥ 0"),
        (&["--threads", "0"], "--threads"),
        // The default transient is 300 s: a 40 s record would be all start-up.
        (&["--duration", "40"], "must exceed transient = 300 s"),
        (
            &["--duration", "40", "--transient", "39.95"],
            "by at least 2 dt",
        ),
    ] {
        let mut a = vec!["run", "--modes", "free", "--out", out.to_str().unwrap()];
        a.extend_from_slice(args);
        let o = harness(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(
            err.contains("Usage:") || err.contains("--help"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.join("summary.json").exists(), "{args:?} ran");
    }
}

/// `aqwa-harness run | head`: stdout closed before the table is printed. No panic, status 0 (the
/// run's files are complete).
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let out = tmp("pipe");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .args([
            "run",
            "--modes",
            "free",
            "--duration",
            "3",
            "--transient",
            "0",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the reading end at once: every write to stdout gets EPIPE.
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(out.join("summary.json").is_file());
}

/// The plugin's own cause of an error is printed with it. An I_CONTROL override out of range
/// in a valid configuration is stopped by the checks before the run, which name the entry and
/// the ERRORFLAG MODE 0 would return (the plugin's MODE 0 cause from its fallback log, when the
/// checks are not run: tests/host_plugin.rs). At MODE 1 the cause comes from the run's event log.
#[test]
fn a_plugin_error_prints_the_plugins_own_cause() {
    let dir = tmp("cause");
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fis/lng_berth_6units.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&shipped).unwrap()).unwrap();
    // its controller beside it, by absolute path: the copy is valid as it stands
    v["controller"]["fis"] = shipped
        .with_file_name("active_mooring_5x5.fis")
        .display()
        .to_string()
        .into();
    std::fs::write(dir.join("berth.json"), v.to_string()).unwrap();
    // I_CONTROL(1) (controller mode) = 9: out of range (1 = fis, 2 = constant)
    std::fs::write(
        dir.join("case.json"),
        r#"{"modes": ["active"], "plugin": {"active_config": "berth.json", "i_control": [9]}}"#,
    )
    .unwrap();
    let out = dir.join("out");
    let case = dir.join("case.json");
    let o = harness(&[
        "run",
        case.to_str().unwrap(),
        "--duration",
        "1",
        "--transient",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("MODE 0 would fail"), "{err}");
    let line = err
        .lines()
        .find(|l| l.contains("I_CONTROL(1)"))
        .unwrap_or_else(|| panic!("no I_CONTROL(1) line: {err}"));
    assert!(
        line.contains("= 9") && line.contains("ERRORFLAG 105"),
        "{line}"
    );
    // Stopped before any mode: the plugin never ran a MODE 1.
    assert!(!err.contains("USER_FORCE DLL ERROR NUMBER"), "{err}");

    // At MODE 1 the cause comes from the run's event log (the plugin's panic self-test,
    // I_CONTROL(100) = 999).
    let mut ic = vec![0; 100];
    ic[99] = 999;
    std::fs::write(
        &case,
        serde_json::json!({"modes": ["active"], "plugin": {"i_control": ic}}).to_string(),
    )
    .unwrap();
    let o = harness(&[
        "run",
        case.to_str().unwrap(),
        "--duration",
        "1",
        "--transient",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("USER_FORCE DLL ERROR NUMBER 900"), "{err}");
    let cause = err
        .lines()
        .find(|l| l.contains("cause, from the plugin's log"))
        .unwrap_or_else(|| panic!("no cause line: {err}"));
    assert!(
        cause.contains("h4-0.8m_active_plugin.events.log") && cause.contains("ERROR E900"),
        "{cause}"
    );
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

/// Compiles [`SPRING_C`] into `dir/libspring.so`.
fn spring_library(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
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
    lib
}

#[test]
fn drives_another_users_library_given_by_path() {
    let dir = tmp("spring");
    let lib = spring_library(&dir);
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
        "--transient",
        "0",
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

/// `--plugin name.so` is the file in the current directory (dlopen alone would search the system's
/// library path for a bare name), and a case's relative paths are from the case file's folder
/// whatever the current directory.
#[test]
fn plugin_in_the_current_directory_and_case_paths_from_the_case_folder() {
    let dir = tmp("cwd");
    spring_library(&dir);
    let case_dir = dir.join("cases");
    std::fs::create_dir_all(&case_dir).unwrap();
    std::fs::write(
        case_dir.join("case.json"),
        r#"{"plugin": {"active_config": null, "passive_config": null}}"#,
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .current_dir(&dir)
        .args([
            "run",
            "cases/case.json",
            "--modes",
            "active",
            "--duration",
            "2",
            "--transient",
            "0",
            "--plugin",
            "libspring.so",
            "--out",
            "out",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    let lib = dir.join("libspring.so").canonicalize().unwrap();
    assert_eq!(
        v["run_info"]["plugin"]["path"].as_str(),
        Some(lib.to_str().unwrap())
    );

    // The shipped two-unit case, run from an unrelated folder: its berth files are found.
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/two_units.json");
    let o = Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .current_dir(&dir)
        .args([
            "run",
            shipped.to_str().unwrap(),
            "--modes",
            "passive",
            "--duration",
            "1",
            "--transient",
            "0",
            "--out",
            "out2",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out2/summary.json")).unwrap())
            .unwrap();
    let cfg = v["run_info"]["modes"]["passive"]["config"]["path"]
        .as_str()
        .unwrap();
    assert!(
        cfg.ends_with("fis/lng_berth_2units_vacuum_passive.json"),
        "{cfg}"
    );
    assert!(Path::new(cfg).is_file());
}

/// summary.json's `run_info`: version, commit, command line, case file, plugin, configurations and
/// `.fis` files per mode, each with its SHA-256, and the seeds.
#[test]
fn summary_records_what_produced_the_run() {
    use aqwa_harness::report::run_info::sha256_hex;
    let dir = tmp("info");
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("case.json");
    std::fs::write(&case, r#"{"modes": ["passive", "active"], "transient": 0}"#).unwrap();
    let out = dir.join("out");
    let o = harness(&[
        "run",
        case.to_str().unwrap(),
        "--sea-state",
        "1",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let info = &v["run_info"];
    let hashed = |f: &serde_json::Value| {
        let p = f["path"].as_str().unwrap();
        assert_eq!(
            f["sha256"].as_str().unwrap(),
            sha256_hex(&std::fs::read(p).unwrap()),
            "{p}"
        );
        PathBuf::from(p)
    };
    assert_eq!(info["harness_version"], env!("CARGO_PKG_VERSION"));
    let commit = info["git_commit"]
        .as_str()
        .expect("built in a git checkout");
    // `<sha>-dirty` when tracked files differed from the commit at build time.
    let commit = commit.strip_suffix("-dirty").unwrap_or(commit);
    assert!(
        commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit()),
        "{commit}"
    );
    let cl: Vec<&str> = info["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(&cl[1..4], ["run", case.to_str().unwrap(), "--sea-state"]);
    assert_eq!(hashed(&info["case_file"]), case);
    let lib = hashed(&info["plugin"]);
    assert!(lib.ends_with("libuser_force64.so"), "{}", lib.display());
    for (mode, config, fis) in [
        ("passive", "lng_berth_passive.json", None),
        ("active", "lng_berth.json", Some("active_mooring_5x5.fis")),
    ] {
        let m = &info["modes"][mode];
        assert!(hashed(&m["config"]).ends_with(config), "{mode}");
        let files: Vec<PathBuf> = m["fis"].as_array().unwrap().iter().map(hashed).collect();
        match fis {
            Some(f) => assert!(files.len() == 1 && files[0].ends_with(f), "{files:?}"),
            // The passive berth runs constant levels: it loads no .fis.
            None => assert!(files.is_empty(), "{files:?}"),
        }
    }
    assert_eq!(info["seeds"], serde_json::json!({"h4-1.8m": 1}));
}

/// A run removes the files an earlier run wrote (its manifest) and nothing else, so no stale CSV
/// sits beside a new summary.json.
#[test]
fn stale_outputs_of_an_earlier_run_are_removed_and_nothing_else() {
    let out = tmp("stale");
    let run = |sea: &str| {
        let o = harness(&[
            "run",
            "--modes",
            "free",
            "--sea-state",
            sea,
            "--duration",
            "1",
            "--transient",
            "0",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run("0");
    assert!(out.join("h4-0.8m_free.csv").is_file());
    std::fs::write(out.join("my_notes.txt"), "mine").unwrap();
    std::fs::write(out.join("h4-0.8m_free.csv.bak"), "mine").unwrap();
    run("1");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "aqwa-harness-outputs.txt",
            "h4-0.8m_free.csv.bak",
            "h4-1.8m_free.csv",
            "h4-1.8m_motions.svg",
            "my_notes.txt",
            "summary.json"
        ]
    );
}

/// A packaged harness (`<pkg>/bin/aqwa-harness`, `<pkg>/bin/libuser_force64.so`, `<pkg>/fis/`)
/// uses the plugin beside it and the `fis/` beside its folder, not the source tree's; without a
/// plugin beside it, the error names the build command, and no cargo runs.
#[test]
fn a_packaged_harness_uses_its_own_plugin_and_fis_folder() {
    let pkg = tmp("pkg");
    let bin = pkg.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(pkg.join("fis")).unwrap();
    let exe = bin.join("aqwa-harness");
    std::fs::copy(env!("CARGO_BIN_EXE_aqwa-harness"), &exe).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for e in std::fs::read_dir(root.join("fis")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json" || x == "fis") {
            std::fs::copy(&p, pkg.join("fis").join(p.file_name().unwrap())).unwrap();
        }
    }
    let run = || {
        Command::new(&exe)
            .args([
                "run",
                "--modes",
                "active",
                "--duration",
                "1",
                "--transient",
                "0",
                "--out",
                pkg.join("out").to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("is not built")
            && err.contains("`cargo build")
            && err.contains("--workspace`"),
        "{err}"
    );
    assert!(
        !err.contains("Compiling") && !err.contains("Finished"),
        "{err}"
    );
    let lib = aqwa_harness::locate::default_plugin().expect("our plugin built");
    std::fs::copy(&lib, bin.join("libuser_force64.so")).unwrap();
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.is_empty(), "nothing but the table: {err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(pkg.join("out/summary.json")).unwrap())
            .unwrap();
    let info = &v["run_info"];
    let pkg = pkg.canonicalize().unwrap();
    assert_eq!(
        info["plugin"]["path"].as_str(),
        Some(pkg.join("bin/libuser_force64.so").to_str().unwrap())
    );
    assert_eq!(
        info["modes"]["active"]["config"]["path"].as_str(),
        Some(pkg.join("fis/lng_berth.json").to_str().unwrap())
    );

    // A library older than a source its dep-info names is stale: the run stops and says how to
    // rebuild it.
    let src = pkg.join("abi.rs");
    std::fs::write(&src, "// newer than the library").unwrap();
    let lib = bin.join("libuser_force64.so");
    std::fs::write(
        bin.join("user_force64.d"),
        format!("{}: {}\n", lib.display(), src.display()),
    )
    .unwrap();
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    std::fs::File::options()
        .write(true)
        .open(&lib)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("is older than its source {}", src.display()))
            && err.contains("rebuild it with `cargo build"),
        "{err}"
    );
}
