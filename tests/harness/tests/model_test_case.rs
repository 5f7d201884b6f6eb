//! The shipped λ = 60 model-test study (`tests/harness/cases/model_test.json`) loads, names the
//! ballast database, and one short job of it runs in both of its modes (vented and active) through
//! `aqwa-harness run`, the command a study runs per job.
//!
//! The plugin modes need our plugin built beside the binary (`cargo build --workspace`, or the
//! `deps/` copy `cargo test --workspace` builds).

use aqwa_harness::case::Mode;
use aqwa_harness::study::{Job, Study};
use std::path::Path;

mod common;

#[test]
fn the_model_test_study_loads_and_a_short_job_runs_in_both_modes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = Study::from_file(&dir.join("cases/model_test.json")).unwrap();
    assert_eq!(study.case.modes, vec![Mode::Vented, Mode::Active]);
    // Hs 1.44 and 1.98 m (the model's 2.4 and 3.3 cm × λ = 60) as H4% = 1.27 Hs
    let hs: Vec<f64> = study
        .grid
        .h4
        .iter()
        .map(|&h4| aqwa_harness::waves::hs_from_h4(h4))
        .collect();
    assert!(
        (hs[0] - 1.44).abs() < 1e-9 && (hs[1] - 1.98).abs() < 1e-9,
        "{hs:?}"
    );
    // the ballast database, with the mass of its mesh (meta.json)
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("data/lng_ballast_h15/meta.json")).unwrap(),
    )
    .unwrap();
    let hydro = study
        .case
        .hydro
        .as_ref()
        .expect("model_test.json names a database");
    assert!(
        hydro
            .wamit
            .as_ref()
            .unwrap()
            .ends_with("data/lng_ballast_h15/lng")
    );
    assert_eq!(hydro.draft_m, meta["T"].as_f64());
    assert_eq!(hydro.cog_m.map(|c| c[2]), meta["cog_z_above_wl_m"].as_f64());
    let mass = study.case.vessel.mass_kg.unwrap();
    let mesh_mass = meta["mesh_displacement_t"].as_f64().unwrap() * 1000.0;
    assert!(
        (mass - mesh_mass).abs() < 1e-6 * mesh_mass,
        "{mass} vs {mesh_mass}"
    );

    // one job (the higher sea), 200 s of it
    let mut case = study.job_case(&Job {
        condition: 1,
        seed: study.grid.seeds[0],
    });
    case.duration = 200.0;
    case.transient = 50.0;
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("model_test_case");
    let _ = std::fs::remove_dir_all(&out);
    let s = common::run_job("model test", &case, &out);
    let db = &s["run_info"]["hydro_database"];
    assert_eq!(db["kind"], "wamit", "{db}");
    assert!((db["mass_kg"].as_f64().unwrap() - mass).abs() < 1e-6 * mass);
    let modes = &s["sea_states"][0]["modes"];
    let sway = |m: &str| modes[m]["sway"]["std"].as_f64().unwrap();
    for m in ["vented", "active"] {
        // the beam sea moves the ship in sway; the units keep it well within their 1 m stroke
        assert!(sway(m) > 1e-3 && sway(m) < 1.0, "{m}: sway std {}", sway(m));
    }
    // the two modes differ by the platforms' coefficients only, so their records differ
    assert_ne!(sway("vented"), sway("active"));
}
