//! The harness runs `fuzzymoor validate`'s checks on every plugin configuration, with the case's
//! IUFC/RUFC, before the first mode: an invalid configuration stops the run with every problem,
//! before any simulation; a configuration with warnings only runs; the command line prints the
//! messages and exits 1.

use std::path::{Path, PathBuf};
use std::process::Command;

use aqwa_harness::case::{Case, Mode};
use aqwa_harness::plugin_adapter::Invalid;
use aqwa_harness::run::{RunOptions, run_case};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scratch folder with `fis/`'s two-unit berth (`lng_berth.json` and its controller) and a copy
/// of it edited by `edit`, written as `name`.
fn berth(dir: &str, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aqwa-validate-{dir}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let fis = root().join("fis");
    std::fs::copy(
        fis.join("active_mooring_5x5.fis"),
        d.join("active_mooring_5x5.fis"),
    )
    .unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fis.join("lng_berth.json")).unwrap())
            .unwrap();
    edit(&mut v);
    let p = d.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

fn active_case(config: &Path) -> Case {
    let mut case = Case::default_case();
    case.plugin.active_config = Some(config.to_path_buf());
    case
}

fn short(modes: Vec<Mode>) -> RunOptions {
    RunOptions {
        duration: Some(1.0),
        transient: Some(0.0),
        modes: Some(modes),
        sea_state: Some(0),
        no_files: true,
        ..RunOptions::default()
    }
}

#[test]
fn an_invalid_configuration_stops_the_run_with_every_problem() {
    // Two independent problems: a controller that does not exist, a negative stroke limit.
    let cfg = berth("bad", "bad.json", |v| {
        v["controller"]["fis"] = "nope.fis".into();
        v["platforms"][0]["stroke_limit"] = (-1.0).into();
    });
    let e = match run_case(&active_case(&cfg), &short(vec![Mode::Active])) {
        Ok(_) => panic!("an invalid configuration ran"),
        Err(e) => e,
    };
    let invalid = e
        .downcast_ref::<Invalid>()
        .unwrap_or_else(|| panic!("not a validation error: {e:#}"));
    assert_eq!(invalid.config, cfg);
    let all = invalid.problems.join("\n");
    assert!(invalid.problems.len() >= 2, "{all}");
    assert!(all.contains("nope.fis"), "{all}");
    assert!(all.contains("stroke_limit"), "{all}");
    let shown = e.to_string();
    assert!(
        shown.contains(&cfg.display().to_string()) && shown.contains("error: "),
        "{shown}"
    );
    // The free mode before it did not run either: the check comes before the first mode.
    let e = run_case(&active_case(&cfg), &short(vec![Mode::Free, Mode::Active]))
        .err()
        .expect("refused");
    assert!(e.downcast_ref::<Invalid>().is_some(), "{e:#}");
    let _ = std::fs::remove_dir_all(cfg.parent().unwrap());
}

#[test]
fn the_cases_iufc_and_rufc_are_checked_before_the_first_mode() {
    // The shipped berth is valid; the case's IUFC/RUFC are not: I_CONTROL(1) names no
    // controller mode and R_CONTROL(2) is a damp level above 1.
    let cfg = berth("controls", "berth.json", |_| {});
    let mut case = active_case(&cfg);
    case.plugin.i_control = vec![7];
    case.plugin.r_control = vec![0.0, 2.0];
    let e = run_case(&case, &short(vec![Mode::Free, Mode::Active]))
        .err()
        .expect("refused");
    let invalid = e
        .downcast_ref::<Invalid>()
        .unwrap_or_else(|| panic!("not a validation error: {e:#}"));
    let all = invalid.problems.join("\n");
    assert!(all.contains("I_CONTROL(1)"), "{all}");
    assert!(all.contains("R_CONTROL(2)"), "{all}");
    // Valid overrides (the constant controller at levels 0.5) pass the same check and run.
    case.plugin.i_control = vec![2];
    case.plugin.r_control = vec![0.0, 0.5, 0.5];
    let r = run_case(&case, &short(vec![Mode::Active])).expect("runs");
    assert_eq!(r.records[0][0].time.len(), (1.0 / case.dt).round() as usize);
    let _ = std::fs::remove_dir_all(cfg.parent().unwrap());
}

#[test]
fn warnings_only_let_the_run_go_on() {
    // A constant controller whose (unused) .fis is missing: `fuzzymoor validate` warns only.
    let cfg = berth("warn", "warn.json", |v| {
        v["controller"]["mode"] = "constant".into();
        v["controller"]["damp_level"] = 0.5.into();
        v["controller"]["resilience_level"] = 0.5.into();
        v["controller"]["fis"] = "missing.fis".into();
    });
    let case = active_case(&cfg);
    let v = aqwa_harness::plugin_adapter::validate(
        &cfg,
        cfg.parent().unwrap(),
        &aqwa_harness::locate::default_plugin().unwrap(),
        &aqwa_harness::plugin_adapter::Controls {
            i_control: [0; 100],
            r_control: [0.0; 100],
        },
    )
    .expect("valid with warnings");
    assert!(
        v.warnings.iter().any(|w| w.contains("missing.fis")),
        "{:?}",
        v.warnings
    );
    let r = run_case(&case, &short(vec![Mode::Active])).expect("runs");
    // one record per step: 1 s at the case's time step
    assert_eq!(r.records[0][0].time.len(), (1.0 / case.dt).round() as usize);
    let _ = std::fs::remove_dir_all(cfg.parent().unwrap());
}

#[test]
fn the_command_line_prints_the_problems_and_exits_1() {
    let cfg = berth("cli", "bad.json", |v| {
        v["platforms"][1]["leg_capacity"] = (-5.0).into();
    });
    let case = cfg.with_file_name("case.json");
    std::fs::write(
        &case,
        serde_json::json!({"plugin": {"active_config": "bad.json"}, "modes": ["active"]})
            .to_string(),
    )
    .unwrap();
    let out = cfg.with_file_name("out");
    let o = Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .args([
            "run",
            case.to_str().unwrap(),
            "--duration",
            "1",
            "--transient",
            "0",
        ])
        .args(["--sea-state", "0", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("bad.json is invalid") && err.contains("leg_capacity"),
        "{err}"
    );
    assert!(!out.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(cfg.parent().unwrap());
}
