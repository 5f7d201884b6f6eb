//! Prints a summary of the built-in hydrodynamic database and the tuned ship model:
//! `cargo run -p aqwa-harness --example hydro_info`.

use aqwa_harness::hydro::{DOF_NAMES, HydroDb, RetardationKernel, ShipModel};

fn main() -> anyhow::Result<()> {
    let db = HydroDb::lng_default()?;
    let ship = ShipModel::lng_default(&db)?;
    println!("database: {}", db.source);
    println!(
        "depth {} m, {} frequencies {:.3}..{:.3} rad/s, headings {:?}",
        db.depth,
        db.omega.len(),
        db.omega[0],
        db.omega.last().unwrap(),
        db.headings
    );
    let direct = db.added_mass_inf.expect("A_inf present");
    let ogilvie = aqwa_harness::hydro::HydroDb {
        added_mass_inf: None,
        ..db.clone()
    }
    .added_mass_infinite();
    let k = RetardationKernel::from_db(&db, 0.1, 120.0);
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>12}",
        "dof", "Ainf direct", "Ainf Ogilvie", "K(0)", "C_ii"
    );
    for i in 0..6 {
        println!(
            "{:>6} {:12.4e} {:12.4e} {:12.4e} {:12.4e}",
            DOF_NAMES[i],
            direct[(i, i)],
            ogilvie[(i, i)],
            k.samples[0][(i, i)],
            ship.stiffness[(i, i)]
        );
    }
    println!(
        "GM {:.3} m, kxx {:.2} m, COG z above WL {:.3} m, B44 visc {:.4e}",
        ship.gm,
        ship.radii_of_gyration.x,
        ship.cog.z,
        ship.viscous_damping[(3, 3)]
    );
    for j in [2, 3, 4] {
        let m = ship.mode(&db, j);
        println!(
            "{:>6}: T_n {:.3} s, zeta {:.4}, T_d {:.3} s, I_eff {:.4e}",
            DOF_NAMES[j], m.period, m.damping_ratio, m.damped_period, m.inertia
        );
    }
    for w in [0.3, 0.6, 0.9] {
        let r = ship.rao(&db, w, 90.0, &nalgebra::Matrix6::zeros())?;
        let d = db.drift_at(w, 90.0)?;
        println!(
            "w {w}: |RAO| sway {:.3} heave {:.3} roll {:.3} deg/m; drift Fy {:.4e} N/m2",
            r[1].norm(),
            r[2].norm(),
            r[3].norm().to_degrees(),
            d[1]
        );
    }
    Ok(())
}
