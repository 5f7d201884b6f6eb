//! Hydrodynamics cost of one 3-hour sea state (108,000 steps × 2 stages, kernel 120 s at
//! 0.1 s, Δω = 0.003 rad/s, first order + Newman drift) with a zero external force:
//! `cargo run --release -p aqwa-harness --example hydro_perf`.

use aqwa_harness::hydro::{HydroDb, ShipModel};
use aqwa_harness::solver::{NoExternalForce, SimConfig, Simulation};
use aqwa_harness::waves::{SeaState, WaveInput};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let t0 = Instant::now();
    let db = HydroDb::lng_default()?;
    let ship = ShipModel::lng_default(&db)?;
    let t_db = t0.elapsed().as_secs_f64();
    let sea = SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 1);
    let cfg = SimConfig::default();
    let mut sim = Simulation::new(&ship, &db, &WaveInput::Irregular(sea), cfg)?;
    let comps = sim.wave_loads().components;
    let mut max_sway = 0.0f64;
    let stats = sim.run(&mut NoExternalForce, &mut |r| {
        max_sway = max_sway.max(r.position[1].abs())
    })?;
    let total = t0.elapsed().as_secs_f64();
    println!("steps {} (x2 stages), wave components {comps}", stats.steps);
    println!("database + ship model  {t_db:.3} s");
    println!("kernel + wave precompute {:.3} s", stats.precompute_seconds);
    println!("time stepping (hydro)  {:.3} s", stats.hydro_seconds);
    println!("external force calls   {:.3} s", stats.external_seconds);
    println!("total wall             {total:.3} s   (max |sway| {max_sway:.2} m, free floating)");
    Ok(())
}
