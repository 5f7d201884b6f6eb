//! The built-in database: hydrostatics, kernel round trip, and the cross-check against the
//! independent Capytaine run in `../shared/hydro-reference/` (a different hull form).

use aqwa_harness::hydro::kernel::taper;
use aqwa_harness::hydro::wamit::{self, WamitOptions};
use aqwa_harness::hydro::{HydroDb, RetardationKernel, ShipModel, ShipParams};
use nalgebra::Vector3;
use std::path::PathBuf;

fn meta() -> serde_json::Value {
    serde_json::from_str(include_str!("../data/lng_h15/meta.json")).unwrap()
}

/// `../shared` (or `FUZZYMOOR_SHARED`); `None` = missing, which fails under `CI=true`.
fn shared() -> Option<PathBuf> {
    let p = std::env::var_os("FUZZYMOOR_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if p.join("hydro-reference").is_dir() {
        return Some(p);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "shared reference data missing at {}",
        p.display()
    );
    eprintln!("skipping: no shared reference data at {}", p.display());
    None
}

#[test]
fn hydrostatics_match_waterplane_and_tuned_gm() {
    let db = HydroDb::lng_default().unwrap();
    let m = meta();
    let awp = m["waterplane_area_m2"].as_f64().unwrap();
    // C33 = ρ g A_wp (hydro-model.md §5.4 check 1): the mesh integral of the same panels, so a
    // tight 0.5 % (centroid quadrature), and 1.30e8 N/m ± 2 % from hydro-model.md §2.1 for a
    // ship-like LNG hull (ours has a 1.9 % larger waterplane: fuller ends).
    let c33 = db.stiffness[(2, 2)];
    assert!(
        (c33 / (db.rho * db.g * awp) - 1.0).abs() < 0.005,
        "C33 {c33} vs ρgA_wp"
    );
    assert!((c33 / 1.30e8 - 1.0).abs() < 0.02, "C33 {c33}");
    // buoyancy = weight: mesh displacement vs Table 1 (146,871.2 t) within 0.5 %
    let disp = m["mesh_displacement_t"].as_f64().unwrap();
    assert!(
        (disp / 146_871.2 - 1.0).abs() < 0.005,
        "displacement {disp} t"
    );
    let ship = ShipModel::lng_default(&db).unwrap();
    let c44 = ship.stiffness[(3, 3)];
    assert!(
        (c44 - 1.468712e8 * db.g * ship.gm).abs() < 1e-6 * c44,
        "C44 = Δ g GM"
    );
    // GM for 14.92 s with k_xx = 0.35 B at h = 15 m: hydro-model.md §2.1 gives 8.9 m for the
    // reference hull; ours must be in the same range (roll added inertia ≈ 0.6 I44)
    assert!(ship.gm > 8.0 && ship.gm < 10.0, "GM {}", ship.gm);
    let roll = ship.mode(&db, 3);
    assert!(
        (roll.period - 14.92).abs() < 1e-6,
        "tuned roll period {}",
        roll.period
    );
    // viscous roll damping is 5 % of the critical value of the effective roll inertia
    let crit = 2.0 * (c44 * roll.inertia).sqrt();
    assert!((ship.viscous_damping[(3, 3)] / crit - 0.05).abs() < 1e-12);
    // setting GM explicitly overrides the tuning
    let fixed = ShipModel::new(
        &db,
        &ShipParams {
            gm: Some(5.3),
            ..ShipParams::lng()
        },
    )
    .unwrap();
    assert!((fixed.gm - 5.3).abs() < 1e-12);
    assert!(
        fixed.mode(&db, 3).period > 17.0,
        "GM 5.3 m gives a longer roll period (§5.1: 19.4 s)"
    );
}

#[test]
fn kernel_round_trip_and_decay() {
    let db = HydroDb::lng_default().unwrap();
    let k = RetardationKernel::from_db(&db, 0.1, 120.0);
    assert_eq!(k.samples.len(), 1201);
    let wmax = *db.omega.last().unwrap();
    for i in 0..6 {
        let k0 = k.samples[0][(i, i)];
        // K(0) = (2/π) ∫ B w dω (trapezoid on the database grid, B → 0 at ω = 0)
        let mut int = 0.0;
        let mut prev = (0.0, 0.0);
        for (n, &w) in db.omega.iter().enumerate() {
            let b = db.damping[n][(i, i)] * taper(w, wmax);
            int += 0.5 * (b + prev.1) * (w - prev.0);
            prev = (w, b);
        }
        let expect = 2.0 / std::f64::consts::PI * int;
        assert!(
            (k0 / expect - 1.0).abs() < 2e-3,
            "dof {i}: K(0) {k0} vs {expect}"
        );
        // B(ω) back from K(t) within 3 % of the largest B_ii in the band where no taper acts
        let bmax = db
            .damping
            .iter()
            .map(|b| b[(i, i)].abs())
            .fold(0.0, f64::max);
        for w in [0.3, 0.5, 0.8, 1.1] {
            let back = k.damping_from_kernel(w)[(i, i)];
            let direct = db.damping_at(w)[(i, i)];
            assert!(
                (back - direct).abs() < 0.03 * bmax,
                "dof {i} ω {w}: {back} vs {direct}"
            );
        }
        // the kernel has decayed well before 60 s (hydro-model.md §1.2: T_K ≥ 60 s)
        let late = k.samples[600..]
            .iter()
            .map(|m| m[(i, i)].abs())
            .fold(0.0, f64::max);
        assert!(
            late < 0.02 * k0.abs(),
            "dof {i}: |K| after 60 s {late} vs K(0) {k0}"
        );
    }
    // symmetry pattern: no coupling between the symmetric and antisymmetric groups
    for s in &k.samples {
        assert_eq!(s[(0, 1)], 0.0);
        assert_eq!(s[(3, 2)], 0.0);
    }
}

#[test]
fn reader_round_trip_from_disk_matches_embedded() {
    let m = meta();
    let opts = WamitOptions {
        rho: 1025.0,
        g: 9.81,
        length: 1.0,
        depth: 15.0,
        reference_point: Vector3::new(0.0, 0.0, m["cog_z_above_wl_m"].as_f64().unwrap()),
    };
    let disk = wamit::read(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/lng_h15/lng"),
        &opts,
    )
    .unwrap();
    let emb = HydroDb::lng_default().unwrap();
    assert_eq!(disk.omega, emb.omega);
    assert_eq!(disk.added_mass_inf, emb.added_mass_inf);
    assert_eq!(disk.excitation, emb.excitation);
    assert!(disk.drift.is_some());
}

#[test]
fn database_agrees_with_shared_reference() {
    let Some(shared) = shared() else { return };
    let refdir = shared.join("hydro-reference");
    let post: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(refdir.join("ship_50x12_h15_ship_h15_post.json")).unwrap(),
    )
    .unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(refdir.join("ship_50x12_h15.json")).unwrap())
            .unwrap();
    let kg_ref = run["KG"].as_f64().unwrap();
    let ours = HydroDb::lng_default().unwrap();
    // refer our coefficients to the reference's COG (KG 17.96 m vs our 15.38 m) so that only
    // the hull-form difference remains
    let ours = ours.shifted_reference(Vector3::new(0.0, 0.0, kg_ref - 12.0));
    let reference = wamit::read(
        &refdir.join("wamit_ship_h15/ship"),
        &WamitOptions {
            rho: 1025.0,
            g: 9.81,
            length: 1.0,
            depth: 15.0,
            reference_point: Vector3::new(0.0, 0.0, kg_ref - 12.0),
        },
    )
    .unwrap();
    let ainf_ref: Vec<f64> = post["Ainf_direct_diag"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // Tolerances: both are Capytaine 3.0 runs of a Cb 0.82 290×50×12 m hull at h = 15 m, but
    // our hull has a 192 m parallel mid-body with parabolic ends and sections 1−|z/T|¹⁰,
    // the reference a generalised Wigley hull (1−|2x/L|⁸)(1−|z/T|¹²): our waterplane is
    // 1.9 % larger and the bilges are rounder. Added masses depend mostly on the section area
    // and bottom area (equal Cb, equal B and T): ±10 %, surge ±15 % (end shapes); K(0) ±10–15 %,
    // roll ±30 % because roll radiation damping about the COG is a small difference of large
    // sway and sway–roll terms and depends on the bilge shape.
    let ainf = ours.added_mass_inf.unwrap();
    let ainf_tol = [0.15, 0.10, 0.10, 0.10, 0.10, 0.10];
    for i in 0..6 {
        let rel = ainf[(i, i)] / ainf_ref[i] - 1.0;
        eprintln!(
            "A∞[{i}{i}] ours {:.4e} ref {:.4e} ({:+.1} %)",
            ainf[(i, i)],
            ainf_ref[i],
            100.0 * rel
        );
        assert!(rel.abs() < ainf_tol[i], "A∞ dof {i}: {rel}");
    }
    let names = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"];
    let k0_tol = [0.15, 0.10, 0.10, 0.30, 0.15, 0.10];
    let k = RetardationKernel::from_db(&ours, 0.1, 120.0);
    for i in 0..6 {
        let kref = post["kernel_decay_s"][names[i]]["K0"].as_f64().unwrap();
        let rel = k.samples[0][(i, i)] / kref - 1.0;
        eprintln!(
            "K(0)[{i}{i}] ours {:.4e} ref {kref:.4e} ({:+.1} %)",
            k.samples[0][(i, i)],
            100.0 * rel
        );
        assert!(rel.abs() < k0_tol[i], "K(0) dof {i}: {rel}");
    }
    // B(ω) and A(ω) of heave in the wave band (0.3–1.0 rad/s): ±10 % (vertical-plane, see above)
    for w in [0.3, 0.5, 0.7, 0.9] {
        let (a, b) = (ours.added_mass_at(w)[(2, 2)], ours.damping_at(w)[(2, 2)]);
        let (ar, br) = (
            reference.added_mass_at(w)[(2, 2)],
            reference.damping_at(w)[(2, 2)],
        );
        assert!(
            (a / ar - 1.0).abs() < 0.10 && (b / br - 1.0).abs() < 0.10,
            "heave ω {w}: A {a}/{ar} B {b}/{br}"
        );
        let (x, xr) = (
            ours.excitation_at(w, 90.0).unwrap(),
            reference.excitation_at(w, 90.0).unwrap(),
        );
        for d in [1, 2] {
            assert!(
                (x[d].norm() / xr[d].norm() - 1.0).abs() < 0.10,
                "|X{d}| ω {w}"
            );
        }
    }
    // natural periods with the reference's ship assumptions (GM 5.3 m, k_xx 0.35 B, KG of the
    // reference): heave and pitch ±5 % (hull difference above, A33 within ~3 % in the band)
    let ship = ShipModel::new(
        &ours,
        &ShipParams {
            gm: Some(5.3),
            ..ShipParams::lng()
        },
    )
    .unwrap();
    for (j, key) in [(2, "T_heave"), (4, "T_pitch")] {
        let t = ship.mode(&ours, j).period;
        let tr = post[key].as_f64().unwrap();
        eprintln!("{key}: ours {t:.2} s, reference {tr:.2} s");
        assert!((t / tr - 1.0).abs() < 0.05, "{key}: {t} vs {tr}");
    }
    // GM needed for 14.92 s: reference 8.87 m; ours (at our own COG) within ±10 %
    let gm_ref = post["GM_for_14.92s_kxx0.35B"].as_f64().unwrap();
    let own = HydroDb::lng_default().unwrap();
    let gm = ShipModel::lng_default(&own).unwrap().gm;
    assert!((gm / gm_ref - 1.0).abs() < 0.10, "GM {gm} vs {gm_ref}");
}

/// The 25 m database (`data/lng_h25`) against the default 15 m one and the deep-water
/// reference: the same hull in deeper water has less heave added mass at the lowest frequency
/// and less roll added inertia, so the GM that keeps the 14.92 s roll period is lower; and at
/// h/T = 2.08 it is most of the way to deep water, so the drop is close to the reference's own
/// 15 m → deep-water drop (its generalised-Wigley hull, GM 8.87 → 7.25 m; measured 0.818
/// here against 0.817 there).
#[test]
fn the_25_m_database_lies_between_15_m_and_deep_water() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/lng_h25");
    let m25: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("meta.json")).unwrap()).unwrap();
    assert_eq!(m25["water_depth_m"].as_f64(), Some(25.0));
    let opts = WamitOptions {
        rho: 1025.0,
        g: 9.81,
        length: 1.0,
        depth: 25.0,
        reference_point: Vector3::new(0.0, 0.0, m25["cog_z_above_wl_m"].as_f64().unwrap()),
    };
    let deep = wamit::read(&dir.join("lng"), &opts).unwrap();
    let shallow = HydroDb::lng_default().unwrap();
    assert_eq!(deep.omega, shallow.omega);
    let a33 = |db: &HydroDb| db.added_mass[0][(2, 2)];
    assert!(
        a33(&deep) < 0.8 * a33(&shallow),
        "A33 at {} rad/s: {} (25 m) vs {} (15 m)",
        deep.omega[0],
        a33(&deep),
        a33(&shallow)
    );
    let gm25 = ShipModel::new(&deep, &ShipParams::lng()).unwrap().gm;
    let gm15 = ShipModel::lng_default(&shallow).unwrap().gm;
    assert!(gm25 < gm15, "GM {gm25} (25 m) vs {gm15} (15 m)");
    let Some(shared) = shared() else { return };
    let post = |f: &str| -> f64 {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(shared.join("hydro-reference").join(f)).unwrap(),
        )
        .unwrap();
        v["GM_for_14.92s_kxx0.35B"].as_f64().unwrap()
    };
    let ratio_ref =
        post("ship_50x12_hinf_ship_deep_post.json") / post("ship_50x12_h15_ship_h15_post.json");
    let ratio = gm25 / gm15;
    eprintln!("GM 25 m / 15 m: ours {ratio:.3}; reference deep / 15 m {ratio_ref:.3}");
    // a different hull form: within ±10 %, as the 15 m GM check above
    assert!(
        (ratio / ratio_ref - 1.0).abs() < 0.10,
        "{ratio} vs {ratio_ref}"
    );
}
