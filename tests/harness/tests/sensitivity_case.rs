//! The shipped sensitivity study (`tests/harness/cases/sensitivity.json`): its depth variant
//! names the 25 m database with that database's own reference point, and one short job of every
//! variant runs through `aqwa-harness run` (the command a study runs per job) with a berth of its
//! own: no two variants give the same conventional record.
//!
//! The plugin modes are not run here (the conventional berth is what the variants change, and
//! `model_test_case.rs` covers a database of a case's own in the plugin modes).

use aqwa_harness::case::Mode;
use aqwa_harness::study::{Job, Study};
use std::path::Path;

mod common;

#[test]
fn every_sensitivity_variant_runs_with_a_berth_of_its_own() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = Study::from_file(&dir.join("cases/sensitivity.json")).unwrap();
    // the 25 m database with its meta.json reference point and depth
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("data/lng_h25/meta.json")).unwrap())
            .unwrap();
    let deep = study.variant_case(Some("depth25")).hydro.clone().unwrap();
    assert!(deep.wamit.as_ref().unwrap().ends_with("data/lng_h25/lng"));
    assert_eq!(deep.water_depth_m, meta["water_depth_m"].as_f64());
    assert_eq!(deep.cog_m.map(|c| c[2]), meta["cog_z_above_wl_m"].as_f64());
    assert_eq!(deep.draft_m, meta["T"].as_f64());

    let per_variant = study.grid.h4.len() * study.grid.tp.len() * study.grid.heading.len();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sensitivity_case");
    let _ = std::fs::remove_dir_all(&out);
    let mut sway = Vec::new();
    for (k, v) in study.grid.variants.iter().enumerate() {
        // the higher sea at the longer period, 200 s of it, conventional only
        let mut case = study.job_case(&Job {
            condition: k * per_variant + per_variant - 1,
            seed: 1,
        });
        case.duration = 200.0;
        case.transient = 50.0;
        case.modes = vec![Mode::Conventional];
        let s = common::run_job(&v.name, &case, &out.join(&v.name));
        let db = &s["run_info"]["hydro_database"];
        let depth = db["water_depth_m"].as_f64().unwrap();
        assert_eq!(
            depth,
            if v.name == "depth25" { 25.0 } else { 15.0 },
            "{}",
            v.name
        );
        let std = s["sea_states"][0]["modes"]["conventional"]["sway"]["std"]
            .as_f64()
            .unwrap();
        assert!(std > 1e-3 && std < 1.0, "{}: sway std {std}", v.name);
        sway.push((v.name.clone(), std));
    }
    for (i, a) in sway.iter().enumerate() {
        for b in &sway[..i] {
            assert_ne!(a.1, b.1, "{} and {} gave the same record", a.0, b.0);
        }
    }
}
