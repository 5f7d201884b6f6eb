//! `aqwa-harness study`, `study-merge` and `study-report` as scripts use them: a tiny grid (two
//! conditions × two seeds, short records) run with `--jobs 1`, `--jobs 2` and in two shards.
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
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("study_cli_{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two conditions (Tp 9 and 11 s, H4% 1.8 m beam seas) × seeds 3 and 7, 120 s records.
fn tiny_study(dir: &Path) -> PathBuf {
    let p = dir.join("tiny_study.json");
    std::fs::write(
        &p,
        r#"{
  "name": "tiny",
  "duration": 120,
  "transient": 20,
  "modes": ["conventional", "passive", "active"],
  "plugin": {"log_decimation": 10},
  "grid": {"h4": [1.8], "tp": [9, 11], "heading": [90], "seeds": [3, 7]}
}
"#,
    )
    .unwrap();
    p
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}\nstdout: {}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// study.json without `run_info` (the part that may differ between runs of one study).
fn without_run_info(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("study.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["run_info"].is_object(), "{text}");
    v.as_object_mut().unwrap().remove("run_info");
    let rest = serde_json::to_string_pretty(&v).unwrap();
    // Nothing else holds a timing or a path.
    for word in ["seconds", "wall", "elapsed", "/"] {
        assert!(!rest.contains(word), "{word} in {rest}");
    }
    rest
}

#[test]
fn jobs_1_and_2_and_shards_give_the_same_study() {
    let d = tmp("same");
    let study = tiny_study(&d);
    let run = |args: &[&str]| {
        let mut a = vec!["study", study.to_str().unwrap()];
        a.extend_from_slice(args);
        let o = harness(&a);
        ok(&o);
        o
    };
    let (one, two) = (d.join("jobs1"), d.join("jobs2"));
    run(&["--jobs", "1", "--out", one.to_str().unwrap()]);
    run(&["--jobs", "2", "--out", two.to_str().unwrap()]);
    let reference = without_run_info(&one);
    assert_eq!(reference, without_run_info(&two));
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert_eq!(read(&one.join("report.md")), read(&two.join("report.md")));
    for svg in [
        "reduction_vs_tp.svg",
        "reduction_vs_h4.svg",
        "reduction_by_band.svg",
    ] {
        assert_eq!(read(&one.join(svg)), read(&two.join(svg)), "{svg}");
    }

    // The schema.
    let v: serde_json::Value = serde_json::from_str(&read(&one.join("study.json"))).unwrap();
    let conditions = v["conditions"].as_array().unwrap();
    assert_eq!(conditions.len(), 2);
    let c = &conditions[1];
    assert_eq!(
        (c["h4"].as_f64(), c["tp"].as_f64()),
        (Some(1.8), Some(11.0))
    );
    assert_eq!(c["heading"].as_f64(), Some(90.0));
    assert_eq!(c["seeds"], serde_json::json!([3, 7]));
    for mode in ["conventional", "passive", "active"] {
        for dof in ["surge", "sway", "heave", "roll", "pitch", "yaw"] {
            for metric in ["std", "range", "max_abs", "significant"] {
                let m = &c["modes"][mode][dof][metric];
                assert!(m["mean"].as_f64().unwrap() >= 0.0, "{mode} {dof} {metric}");
                assert!(m["ci95"].as_f64().unwrap() >= 0.0, "{mode} {dof} {metric}");
            }
        }
    }
    for key in ["active_vs_conventional", "active_vs_passive"] {
        for metric in ["std", "range", "max_abs", "significant"] {
            let r = &c["reduction"][key][metric];
            assert!(r["mean"].as_f64().is_some(), "{key} {metric}: {r}");
            assert!(r["ci95"].as_f64().is_some(), "{key} {metric}: {r}");
            assert!(!r["dofs"].as_array().unwrap().is_empty(), "{key} {metric}");
        }
    }
    // The mean of a metric is the mean of the jobs' summary.json values, every mode of a job saw
    // the job's own seed, and a job's files are in its own folder.
    let job = |seed: u64| {
        let p = one.join(format!(
            "runs/h4-1.8m_tp-11s_heading-90deg/seed-{seed}/summary.json"
        ));
        let s: serde_json::Value = serde_json::from_str(&read(&p)).unwrap();
        assert_eq!(s["sea_states"][0]["seed"].as_u64(), Some(seed));
        s["sea_states"][0]["modes"]["active"]["sway"]["std"]
            .as_f64()
            .unwrap()
    };
    let mean = (job(3) + job(7)) / 2.0;
    assert_eq!(
        c["modes"]["active"]["sway"]["std"]["mean"].as_f64(),
        Some(mean)
    );
    // --no-series: no time series in the jobs' folders.
    let job_dir = one.join("runs/h4-1.8m_tp-11s_heading-90deg/seed-3");
    assert!(
        !job_dir
            .join("h4-1.8m_tp-11s_heading-90deg_seed-3_active.csv")
            .exists()
    );
    assert!(job_dir.join("case.json").is_file());

    // --resume reuses every finished job (its summary.json is not rewritten) and gives the same
    // study; a job whose case.json changed runs again.
    let summary = job_dir.join("summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let other = one.join("runs/h4-1.8m_tp-9s_heading-90deg/seed-7");
    let case = read(&other.join("case.json"));
    std::fs::write(
        other.join("case.json"),
        case.replace("\"seed\": 7", "\"seed\": 8"),
    )
    .unwrap();
    run(&["--resume", "--out", one.to_str().unwrap()]);
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        before
    );
    assert_eq!(read(&other.join("case.json")), case);
    assert_eq!(reference, without_run_info(&one));

    // Two shards, merged in either order.
    let (s1, s2, merged) = (d.join("s1"), d.join("s2"), d.join("merged"));
    run(&[
        "--shard",
        "1/2",
        "--jobs",
        "2",
        "--out",
        s1.to_str().unwrap(),
    ]);
    run(&["--shard", "2/2", "--out", s2.to_str().unwrap()]);
    assert!(!s1.join("study.json").exists() && s1.join("jobs.json").is_file());
    let o = harness(&[
        "study-merge",
        s2.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    ok(&o);
    assert_eq!(reference, without_run_info(&merged));
    assert_eq!(
        read(&one.join("report.md")),
        read(&merged.join("report.md"))
    );
    // A missing shard is an error naming a job.
    let o = harness(&[
        "study-merge",
        s1.to_str().unwrap(),
        "--out",
        d.join("m1").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("is in none of the folders"), "{err}");

    // study-report: re-rendering agrees; a hand-edited report is caught.
    let o = harness(&[
        "study-report",
        one.join("study.json").to_str().unwrap(),
        "--check",
    ]);
    ok(&o);
    std::fs::write(one.join("report.md"), "edited\n").unwrap();
    let o = harness(&[
        "study-report",
        one.join("study.json").to_str().unwrap(),
        "--check",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("report.md"));
    let o = harness(&["study-report", one.join("study.json").to_str().unwrap()]);
    ok(&o);
    assert_eq!(read(&one.join("report.md")), read(&two.join("report.md")));
}

#[test]
fn bad_arguments_and_study_files_are_usage_errors() {
    let d = tmp("bad");
    let study = tiny_study(&d);
    for args in [
        vec!["study", study.to_str().unwrap(), "--shard", "3/2"],
        vec!["study", study.to_str().unwrap(), "--jobs", "0"],
    ] {
        let o = harness(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
    let bad = d.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"sea_states": [], "grid": {"h4": [1], "tp": [9], "heading": [90], "seeds": [1]}}"#,
    )
    .unwrap();
    let o = harness(&[
        "study",
        bad.to_str().unwrap(),
        "--out",
        d.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.json") && err.contains("sea_states"),
        "{err}"
    );
}

#[test]
fn the_committed_study_reports_are_their_rerenders() {
    for name in ["paper", "paper_wind_current", "model_test", "sensitivity"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/studies")
            .join(name);
        let study = dir.join("study.json");
        let o = harness(&["study-report", study.to_str().unwrap(), "--check"]);
        ok(&o);
    }
}

/// Every committed study's plots show data: the model test has no conventional mode, and its
/// plots show active against vented instead (a line and its points per series); a study with
/// variants has a column of panels per variant.
#[test]
fn the_committed_study_plots_show_their_reference() {
    for (name, reference) in [
        ("paper", "conventional"),
        ("paper_wind_current", "conventional"),
        ("model_test", "vented"),
        ("sensitivity", "conventional"),
    ] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/studies")
            .join(name);
        let study: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap())
                .unwrap();
        let variants: Vec<String> = study["grid"]["variants"]
            .as_array()
            .map(|v| {
                v.iter()
                    .map(|v| v["name"].as_str().unwrap().to_string())
                    .collect()
            })
            .unwrap_or_default();
        for plot in [
            "reduction_vs_tp.svg",
            "reduction_vs_h4.svg",
            "reduction_by_band.svg",
        ] {
            let svg = std::fs::read_to_string(dir.join(plot)).unwrap();
            for v in &variants {
                assert!(
                    svg.contains(&format!(", {v}, heading")),
                    "{name}/{plot}: {v}"
                );
            }
            assert!(
                svg.contains(&format!("active vs {reference}")),
                "{name}/{plot}: not titled against {reference}"
            );
            assert!(svg.contains("<circle"), "{name}/{plot}: no data points");
        }
        let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
        assert!(
            report.contains(&format!("Active against {reference}, mean reduction")),
            "{name}: report.md"
        );
    }
}

#[test]
fn the_committed_paper_reproduction_report_is_its_rerender() {
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/studies/reproduction.json");
    let o = harness(&["study-report", manifest.to_str().unwrap(), "--check"]);
    ok(&o);
}

#[test]
fn a_stale_reproduction_report_fails_the_check() {
    let d = tmp("stale_reproduction");
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/studies/paper/study.json");
    std::fs::write(
        d.join("m.json"),
        format!(
            r#"{{"report": "r.md", "paper": {}}}"#,
            serde_json::to_string(paper.to_str().unwrap()).unwrap()
        ),
    )
    .unwrap();
    let m = d.join("m.json");
    ok(&harness(&["study-report", m.to_str().unwrap()]));
    let text = std::fs::read_to_string(d.join("r.md")).unwrap();
    assert!(
        text.contains("## Claim 1") && text.contains("Holds only for"),
        "{text}"
    );
    ok(&harness(&["study-report", m.to_str().unwrap(), "--check"]));
    std::fs::write(d.join("r.md"), text.replace("Claim 1", "Claim one")).unwrap();
    let o = harness(&["study-report", m.to_str().unwrap(), "--check"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("differs from a fresh render"));
}
