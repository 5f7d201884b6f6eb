//! Prints Ogilvie's A∞ estimate A(ω) + (1/ω)∫K(t) sin ωt dt per frequency for the diagonal
//! terms of the built-in database (a consistency check of A(ω), B(ω) and A∞):
//! `cargo run -p aqwa-harness --example hydro_ogilvie`.

use aqwa_harness::hydro::{HydroDb, RetardationKernel};

fn main() -> anyhow::Result<()> {
    let db = HydroDb::lng_default()?;
    let k = RetardationKernel::from_db(&db, 0.1, 200.0);
    let ainf = db.added_mass_inf.expect("A_inf");
    println!(
        "A_inf direct diag: {:?}",
        (0..6)
            .map(|i| format!("{:.3e}", ainf[(i, i)]))
            .collect::<Vec<_>>()
    );
    for (n, &w) in db.omega.iter().enumerate() {
        let mut s = nalgebra::Matrix6::<f64>::zeros();
        for (m, km) in k.samples.iter().enumerate() {
            let wt = if m == 0 || m + 1 == k.samples.len() {
                0.5
            } else {
                1.0
            };
            s += km * ((w * m as f64 * k.dt).sin() * wt * k.dt);
        }
        let og = db.added_mass[n] + s / w;
        let line: Vec<String> = (0..6).map(|i| format!("{:.3e}", og[(i, i)])).collect();
        println!("{w:.3} {}", line.join(" "));
    }
    Ok(())
}
