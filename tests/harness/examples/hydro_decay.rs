//! Free-decay record of one DOF of the built-in ship in calm water, printed as `t value`:
//! `cargo run -p aqwa-harness --example hydro_decay -- DOF X0 [SECONDS]` (DOF 0–5, X0 in m or rad).

use aqwa_harness::hydro::{HydroDb, ShipModel};
use aqwa_harness::solver::{NoExternalForce, SimConfig, Simulation};
use aqwa_harness::waves::WaveInput;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let dof: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(2);
    let x0: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0.5);
    let dur: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(100.0);
    anyhow::ensure!(dof < 6, "DOF must be 0..=5");
    let db = HydroDb::lng_default()?;
    let ship = ShipModel::lng_default(&db)?;
    let mut cfg = SimConfig {
        duration: dur,
        ..SimConfig::default()
    };
    cfg.initial_displacement[dof] = x0;
    let mut sim = Simulation::new(&ship, &db, &WaveInput::Calm, cfg)?;
    sim.run(&mut NoExternalForce, &mut |r| {
        if r.step % 10 == 0 {
            println!("{:.1} {:.6}", r.time, r.position[dof]);
        }
    })?;
    Ok(())
}
