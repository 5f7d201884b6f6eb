//! Moorings coupled to the Cummins solver, against analytic oracles (code-design.md §7.12): the
//! free-decay period on the free-mode restraint and on the conventional lines equals
//! 2π·√((M + A(ω_n)) / k) with k the linearised stiffness of the moorings and A(ω_n) the database
//! added mass at that period (solved by fixed-point iteration).

use aqwa_harness::case::Case;
use aqwa_harness::moorings::{MooringSystem, WeakRestraint};
use aqwa_harness::run::Model;
use aqwa_harness::solver::{SimConfig, Simulation};
use aqwa_harness::waves::WaveInput;
use nalgebra::Vector6;

/// Mean interval between successive maxima of `x` (sampled at `dt`), each located by a parabola
/// through the three samples around it; independent of the equilibrium offset.
fn mean_period(x: &[f64], dt: f64) -> f64 {
    let peaks: Vec<f64> = x
        .windows(3)
        .enumerate()
        .filter(|(_, w)| w[1] > w[0] && w[1] >= w[2])
        .map(|(i, w)| {
            let denom = w[0] - 2.0 * w[1] + w[2];
            let off = if denom != 0.0 {
                0.5 * (w[0] - w[2]) / denom
            } else {
                0.0
            };
            (i as f64 + 1.0 + off) * dt
        })
        .collect();
    assert!(
        peaks.len() >= 3,
        "need ≥ 2 full cycles, got {} maxima",
        peaks.len()
    );
    (peaks[peaks.len() - 1] - peaks[0]) / (peaks.len() - 1) as f64
}

/// Free decay in `dof` from `x0` (m) with `moor`; returns the measured period (s).
fn decay(
    model: &Model,
    moor: &mut MooringSystem,
    dof: usize,
    x0: f64,
    duration: f64,
) -> (f64, Vec<f64>) {
    let mut init = Vector6::zeros();
    init[dof] = x0;
    let cfg = SimConfig {
        duration,
        cog_fra: model.ship.cog,
        initial_displacement: init,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(&model.ship, &model.db, &WaveInput::Calm, cfg).unwrap();
    let mut x = Vec::new();
    sim.run(moor, &mut |s| x.push(s.position[dof])).unwrap();
    (mean_period(&x, 0.1), x)
}

/// 2π√((M_ii + A_ii(ω))/k) with ω consistent with the period.
fn predicted_period(model: &Model, dof: usize, k: f64) -> f64 {
    let m = model.ship.mass_matrix[(dof, dof)];
    let mut w = (k / (m + model.horizontal_inertia()[0] - model.ship.mass_matrix[(0, 0)])).sqrt();
    for _ in 0..50 {
        w = (k / (m + model.db.added_mass_at(w)[(dof, dof)])).sqrt();
    }
    2.0 * std::f64::consts::PI / w
}

#[test]
fn free_restraint_gives_its_design_period() {
    let model = Model::lng_default().unwrap();
    let case = Case::default_case();
    let mut origin = Vector6::zeros();
    origin.fixed_rows_mut::<3>(0).copy_from(&model.ship.cog);
    let period = case.moorings.restraint.period;
    // Sized as run_mode sizes it: on the inertia the Cummins model shows at 2π/200 s.
    let inertia = model.horizontal_inertia_at(
        2.0 * std::f64::consts::PI / period,
        case.dt,
        case.kernel_length,
    );
    // At 200 s the shallow-water sway added mass is far above A∞ (hence not sizing on A∞).
    assert!(inertia[1] > 1.3 * model.horizontal_inertia()[1]);
    let r = WeakRestraint::new(&case.moorings.restraint, inertia, origin).unwrap();
    let mut moor = MooringSystem {
        restraint: Some(r),
        ..MooringSystem::default()
    };
    // Tolerances: the 200 s is the undamped design period. Sway in 15 m of water also has strong
    // radiation damping at 200 s (measured log decrement ≈ 1.0 per cycle without the restraint's
    // damping, ζ ≈ 0.16; ≈ 1.34 with it, ζ ≈ 0.21) and a frequency-dependent added mass, which
    // lengthen the observed sway period to ≈ 215 s (+7.5 %); surge and yaw stay within 5 %.
    for (dof, x0, tol) in [(0, 0.5, 0.05), (1, 0.5, 0.10), (5, 0.01, 0.05)] {
        let (t, _) = decay(&model, &mut moor, dof, x0, 4.2 * period);
        assert!(
            (t - period).abs() < tol * period,
            "DOF {dof}: free-mode period {t:.1} s, designed {period} s"
        );
    }
}

#[test]
fn conventional_surge_period_matches_the_line_stiffness() {
    let model = Model::lng_default().unwrap();
    let mut case = Case::default_case();
    // Without panel friction: Coulomb friction (μ·R ≈ 0.15 × 0.9 MN at the pretension equilibrium)
    // is as large as the line force at a few cm of surge and would make the decay non-linear.
    let mut fenders = case.moorings.fenders();
    for f in &mut fenders {
        f.friction = 0.0;
    }
    case.moorings.fenders = Some(fenders);
    let mut origin = Vector6::zeros();
    origin.fixed_rows_mut::<3>(0).copy_from(&model.ship.cog);
    let mut moor = MooringSystem::new(
        &case.moorings.lines(),
        &case.moorings.fenders(),
        &model.ship.cog,
        &origin,
    )
    .unwrap();
    // Linearised surge stiffness by central differences (±2 cm).
    let h = 0.02;
    let (mut a, mut b) = (origin, origin);
    a[0] += h;
    b[0] -= h;
    let z = Vector6::zeros();
    let k = -(moor.load(&a, &z)[0] - moor.load(&b, &z)[0]) / (2.0 * h);
    // hydro-model.md §3.2 estimates k_surge ≈ 3 MN/m for this layout.
    assert!(k > 1.0e6 && k < 6.0e6, "k_surge = {k:.3e} N/m");
    let t_pred = predicted_period(&model, 0, k);
    let (t, x) = decay(&model, &mut moor, 0, 0.05, 6.0 * t_pred);
    assert!(
        (t - t_pred).abs() < 0.03 * t_pred,
        "surge period {t:.2} s vs {t_pred:.2} s"
    );

    // With the default μ = 0.15 the fender friction dissipates: over the second period the surge
    // swing is a fraction of the frictionless one.
    let defaults = Case::default_case();
    let mut rubbing = MooringSystem::new(
        &defaults.moorings.lines(),
        &defaults.moorings.fenders(),
        &model.ship.cog,
        &origin,
    )
    .unwrap();
    let mut init = Vector6::zeros();
    init[0] = 0.05;
    let cfg = SimConfig {
        duration: 2.0 * t_pred,
        cog_fra: model.ship.cog,
        initial_displacement: init,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(&model.ship, &model.db, &WaveInput::Calm, cfg).unwrap();
    let mut y = Vec::new();
    sim.run(&mut rubbing, &mut |s| y.push(s.position[0]))
        .unwrap();
    let swing = |v: &[f64]| {
        let tail = &v[v.len() / 2..];
        let hi = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        hi - tail.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (free_swing, rub_swing) = (swing(&x[..y.len()]), swing(&y));
    assert!(
        rub_swing < 0.5 * free_swing,
        "friction: {rub_swing:.4} m vs {free_swing:.4} m"
    );
}
