//! Time-domain checks of the Cummins solver against frequency-domain oracles computed from the
//! same database: free-decay periods and damping, regular-wave steady state vs RAO, waves.

use aqwa_harness::hydro::{HydroDb, RetardationKernel, ShipModel, ShipParams};
use aqwa_harness::solver::{
    ExternalForce, ExternalLoad, ForceRequest, InfiniteAddedMass, NoExternalForce, SimConfig,
    Simulation, Stage, StepRecord,
};
use aqwa_harness::waves::{SeaState, WaveInput, WaveLoads};
use nalgebra::{Matrix6, Vector6};

fn run(ship: &ShipModel, db: &HydroDb, waves: &WaveInput, cfg: SimConfig) -> Vec<StepRecord> {
    let mut sim = Simulation::new(ship, db, waves, cfg).unwrap();
    let mut out = Vec::with_capacity(sim.steps());
    sim.run(&mut NoExternalForce, &mut |r| out.push(*r))
        .unwrap();
    out
}

fn decay(
    ship: &ShipModel,
    db: &HydroDb,
    dof: usize,
    x0: f64,
    duration: f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut init = Vector6::zeros();
    init[dof] = x0;
    let cfg = SimConfig {
        duration,
        kernel_length: 120.0,
        initial_displacement: init,
        ..SimConfig::default()
    };
    let rec = run(ship, db, &WaveInput::Calm, cfg);
    (
        rec.iter().map(|r| r.time).collect(),
        rec.iter().map(|r| r.position[dof]).collect(),
    )
}

/// Times of the zero crossings (linear interpolation).
fn zero_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut z = Vec::new();
    for i in 1..y.len() {
        if (y[i - 1] > 0.0) != (y[i] > 0.0) {
            z.push(t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i]));
        }
    }
    z
}

/// Extremes (|y| local maxima) with parabolic refinement: (time, |value|).
fn peaks(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut p = Vec::new();
    for i in 1..y.len() - 1 {
        let (a, b, c) = (y[i - 1].abs(), y[i].abs(), y[i + 1].abs());
        if b > a && b >= c && (y[i - 1] * y[i] > 0.0) && (y[i + 1] * y[i] > 0.0) {
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            p.push((t[i] + d * (t[1] - t[0]), b - 0.25 * (a - c) * d));
        }
    }
    p
}

#[test]
fn free_decay_periods_match_frequency_domain() {
    // Oracle: the decay curve of the same DOF computed in the frequency domain from the
    // database's A(ω), B(ω) (step response of 1/(−ω²(M+A) + iωB + C), free DOFs eliminated;
    // below the first database frequency, 0.12 rad/s, the kernel-implied values);
    // its period against the time-domain one, ±3 %.
    let db = HydroDb::lng_default().unwrap();
    let ship = ShipModel::lng_default(&db).unwrap();
    let ainf = db.added_mass_ogilvie();
    let kernel = RetardationKernel::from_db(&db, 0.1, 120.0);
    for (dof, x0, name) in [
        (2, 0.5, "heave"),
        (3, 2f64.to_radians(), "roll"),
        (4, 0.2f64.to_radians(), "pitch"),
    ] {
        let fd = ship.mode(&db, dof);
        let (t, y) = decay(&ship, &db, dof, x0, 60.0);
        let yf = ship.decay_response(&db, dof, &ainf, &kernel, x0, &t);
        let (z, zf) = (zero_crossings(&t, &y), zero_crossings(&t, &yf));
        if std::env::var_os("HYDRO_DEBUG").is_some() {
            for k in (0..t.len()).step_by(20) {
                eprintln!("{name} {:.1} {:.5} {:.5}", t[k], y[k] / x0, yf[k] / x0);
            }
        }
        assert!(z.len() >= 2 && zf.len() >= 2, "{name}: too few crossings");
        // period from the first half-cycle (the crossings after it are of a tiny, heavily damped
        // residual for heave and pitch and not well conditioned)
        let (td, tf) = (2.0 * (z[1] - z[0]), 2.0 * (zf[1] - zf[0]));
        // and the whole curve within 2.5 % of x0
        let dev = y
            .iter()
            .zip(&yf)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / x0;
        assert!(dev < 0.025, "{name}: decay curves differ by {dev} x0");
        eprintln!(
            "{name}: time domain {td:.3} s, FD decay {tf:.3} s, FD natural {:.3} s (ζ {:.3})",
            fd.period, fd.damping_ratio
        );
        assert!((td / tf - 1.0).abs() < 0.03, "{name}: {td} vs {tf}");
        // the FD curve itself starts at x0 (consistency of the oracle)
        assert!(
            (yf[0] / x0 - 1.0).abs() < 0.02,
            "{name}: oracle x(0) = {}",
            yf[0]
        );
    }
    // lightly damped roll: the period also equals the FD damped natural period (14.92 s tuned)
    let roll = ship.mode(&db, 3);
    let (t, y) = decay(&ship, &db, 3, 2f64.to_radians(), 60.0);
    let z = zero_crossings(&t, &y);
    assert!(
        ((z[2] - z[0]) / roll.damped_period - 1.0).abs() < 0.03,
        "roll period {}",
        z[2] - z[0]
    );
}

/// Damping ratio from successive peaks of a decay record (log decrement, peaks one period apart).
fn log_decrement_ratio(t: &[f64], y: &[f64], skip: usize, count: usize) -> f64 {
    let p = peaks(t, y);
    let p = &p[skip..skip + 2 * count + 1];
    // peaks alternate in sign: same-sign peaks are one period apart
    let delta = (p[0].1 / p[2 * count].1).ln() / count as f64;
    delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt()
}

#[test]
fn roll_log_decrement_equals_input_viscous_damping() {
    // Oracle: radiation damping is the same in both runs, so the difference of the measured
    // damping ratios is the viscous part alone (linear model: ratios add).
    let db = HydroDb::lng_default().unwrap();
    let with = ShipModel::new(
        &db,
        &ShipParams {
            roll_damping_fraction: 0.05,
            ..ShipParams::lng()
        },
    )
    .unwrap();
    let without = ShipModel::new(
        &db,
        &ShipParams {
            roll_damping_fraction: 0.0,
            ..ShipParams::lng()
        },
    )
    .unwrap();
    assert!((with.gm - without.gm).abs() < 1e-9);
    let x0 = 2f64.to_radians();
    let (t, a) = decay(&with, &db, 3, x0, 140.0);
    let (_, b) = decay(&without, &db, 3, x0, 140.0);
    let (za, zb) = (
        log_decrement_ratio(&t, &a, 2, 3),
        log_decrement_ratio(&t, &b, 2, 3),
    );
    eprintln!(
        "roll ζ with 5 % viscous {za:.4}, radiation only {zb:.4}, difference {:.4}",
        za - zb
    );
    assert!(zb > 0.0 && zb < 0.05, "radiation-only roll damping {zb}");
    assert!(
        (za - zb - 0.05).abs() < 0.005,
        "viscous roll damping measured {}",
        za - zb
    );
}

/// Least-squares fit y ≈ c0 + c1 t + A cos ωt + B sin ωt; returns the amplitude √(A²+B²).
fn harmonic_amplitude(t: &[f64], y: &[f64], w: f64) -> f64 {
    let mut ata = nalgebra::Matrix4::<f64>::zeros();
    let mut aty = nalgebra::Vector4::<f64>::zeros();
    for (&ti, &yi) in t.iter().zip(y) {
        let row = nalgebra::Vector4::new(1.0, ti, (w * ti).cos(), (w * ti).sin());
        ata += row * row.transpose();
        aty += row * yi;
    }
    let c = ata.lu().solve(&aty).unwrap();
    c[2].hypot(c[3])
}

#[test]
fn regular_wave_steady_state_equals_rao() {
    let db = HydroDb::lng_default().unwrap();
    let ship = ShipModel::lng_default(&db).unwrap();
    let w = 0.6;
    let rao = ship.rao(&db, w, 90.0, &Matrix6::zeros()).unwrap();
    let waves = WaveInput::Regular {
        amplitude: 1.0,
        omega: w,
        heading_deg: 90.0,
        phase: 0.0,
        drift: false,
    };
    // 5 kernel lengths of 120 s before the fit window (hydro-model.md §5.4 check 4)
    let cfg = SimConfig {
        duration: 700.0,
        ..SimConfig::default()
    };
    assert_eq!(cfg.infinite_added_mass, InfiniteAddedMass::Ogilvie);
    let rec = run(&ship, &db, &waves, cfg);
    let tail: Vec<&StepRecord> = rec.iter().filter(|r| r.time >= 600.0).collect();
    let t: Vec<f64> = tail.iter().map(|r| r.time).collect();
    for (dof, name) in [(1, "sway"), (2, "heave"), (3, "roll")] {
        let y: Vec<f64> = tail.iter().map(|r| r.position[dof]).collect();
        let amp = harmonic_amplitude(&t, &y, w);
        let fd = rao[dof].norm();
        eprintln!(
            "{name}: time domain {amp:.5}, RAO {fd:.5} ({:+.2} %)",
            100.0 * (amp / fd - 1.0)
        );
        assert!((amp / fd - 1.0).abs() < 0.02, "{name}: {amp} vs RAO {fd}");
    }
    let eta: Vec<f64> = tail.iter().map(|r| r.wave_elevation).collect();
    assert!((harmonic_amplitude(&t, &eta, w) - 1.0).abs() < 1e-6);
}

#[test]
fn same_seed_is_bit_identical_and_seed_matters() {
    let db = HydroDb::lng_default().unwrap();
    let ship = ShipModel::lng_default(&db).unwrap();
    let sea = SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 42);
    let cfg = SimConfig {
        duration: 120.0,
        kernel_length: 60.0,
        ..SimConfig::default()
    };
    let a = run(&ship, &db, &WaveInput::Irregular(sea.clone()), cfg.clone());
    let b = run(&ship, &db, &WaveInput::Irregular(sea.clone()), cfg.clone());
    assert_eq!(a.len(), 1200);
    assert!(a.iter().zip(&b).all(|(x, y)| x.position == y.position
        && x.velocity == y.velocity
        && x.wave_elevation == y.wave_elevation));
    let c = run(
        &ship,
        &db,
        &WaveInput::Irregular(SeaState { seed: 43, ..sea }),
        cfg,
    );
    assert!(a.iter().zip(&c).any(|(x, y)| x.position != y.position));
}

#[test]
fn irregular_sea_statistics_and_mean_drift() {
    let db = HydroDb::lng_default().unwrap();
    let sea = SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 1);
    let n = 108_000;
    let loads = WaveLoads::compute(&db, &WaveInput::Irregular(sea.clone()), 0.1, n).unwrap();
    assert!(loads.components >= ((1.6 - 0.12) / 0.003) as usize);
    // Hm0 of the synthesised elevation: 4σ within 3 % of Hs (3-h record; spectral energy outside
    // 0.12–1.6 rad/s is < 0.5 % for Tp 9 s)
    let mean = loads.elevation.iter().sum::<f64>() / n as f64;
    let var = loads
        .elevation
        .iter()
        .map(|e| (e - mean).powi(2))
        .sum::<f64>()
        / n as f64;
    let hm0 = 4.0 * var.sqrt();
    assert!(
        (hm0 / sea.hs - 1.0).abs() < 0.03,
        "Hm0 {hm0} vs Hs {}",
        sea.hs
    );
    // time-averaged Newman force equals the spectral mean Σ a² D (cross terms average out)
    let fy: f64 = loads.force.iter().map(|f| f[1]).sum::<f64>() / (n + 1) as f64;
    let first: f64 = {
        let no_drift = SeaState {
            slow_drift: false,
            ..sea
        };
        let l = WaveLoads::compute(&db, &WaveInput::Irregular(no_drift), 0.1, n).unwrap();
        l.force.iter().map(|f| f[1]).sum::<f64>() / (n + 1) as f64
    };
    let drift_mean = fy - first;
    eprintln!(
        "mean beam-sea drift {:.1} kN (spectral {:.1} kN)",
        drift_mean / 1e3,
        loads.mean_drift[1] / 1e3
    );
    assert!((drift_mean / loads.mean_drift[1] - 1.0).abs() < 0.03);
    // hydro-model.md §5.3: ≈ 365–390 kN for the reference hull at Hs 1.42 m; our fuller-ended
    // hull reflects more: accept 300–600 kN
    assert!(
        loads.mean_drift[1] > 3.0e5 && loads.mean_drift[1] < 6.0e5,
        "{}",
        loads.mean_drift[1]
    );
}

/// Records the call sequence and pushes with a constant heave force and extra added mass.
struct Recorder {
    calls: Vec<(f64, Stage, u64, Vector6<f64>)>,
    started: bool,
    finished: bool,
    force: f64,
}

impl ExternalForce for Recorder {
    fn start(
        &mut self,
        time: f64,
        _: f64,
        _: &Vector6<f64>,
        _: &Vector6<f64>,
        _: &nalgebra::Vector3<f64>,
    ) -> anyhow::Result<()> {
        assert_eq!(time, 0.0);
        self.started = true;
        Ok(())
    }
    fn load(&mut self, req: &ForceRequest) -> anyhow::Result<ExternalLoad> {
        self.calls
            .push((req.time, req.stage, req.step, *req.position));
        let mut l = ExternalLoad::zero();
        l.force[2] = self.force;
        l.added_mass[(2, 2)] = 1.0e8;
        Ok(l)
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        self.finished = true;
        Ok(())
    }
}

#[test]
fn stage_bookkeeping_and_external_load() {
    let db = HydroDb::lng_default().unwrap();
    let ship = ShipModel::lng_default(&db).unwrap();
    let cfg = SimConfig {
        duration: 300.0,
        kernel_length: 60.0,
        cog_fra: nalgebra::Vector3::new(1.0, 2.0, 3.0),
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(&ship, &db, &WaveInput::Calm, cfg).unwrap();
    let force = 1.0e6;
    let mut rec = Recorder {
        calls: Vec::new(),
        started: false,
        finished: false,
        force,
    };
    let mut records = Vec::new();
    sim.run(&mut rec, &mut |r| records.push(*r)).unwrap();
    assert!(rec.started && rec.finished);
    assert_eq!(rec.calls.len(), 2 * 3000);
    for (n, pair) in rec.calls.chunks(2).enumerate() {
        let t = n as f64 * 0.1;
        assert_eq!((pair[0].1, pair[1].1), (Stage::Predictor, Stage::Corrector));
        assert!(pair[0].0 == t && pair[1].0 == t, "STAGE 2 keeps TIME = t");
        assert_eq!((pair[0].2, pair[1].2), (n as u64, n as u64));
        assert_eq!(
            records[n].position, pair[0].3,
            "observer sees the stage-1 state"
        );
    }
    // positions are reported in FRA around the equilibrium COG
    assert_eq!(records[0].position[0], 1.0);
    // static heave offset under a constant force = F / C33 (heave is heavily damped)
    let z = records.last().unwrap().position[2] - 3.0;
    let expect = force / ship.stiffness[(2, 2)];
    assert!(
        (z / expect - 1.0).abs() < 0.01,
        "heave offset {z} vs {expect}"
    );
}

fn lng() -> (ShipModel, HydroDb) {
    let db = HydroDb::lng_default().unwrap();
    let ship = ShipModel::lng_default(&db).unwrap();
    (ship, db)
}

/// A spring to the berth that fails at a given step (to check a failed run ends cleanly).
struct Spring {
    k: f64,
    fail_at: Option<u64>,
}

impl ExternalForce for Spring {
    fn load(&mut self, req: &ForceRequest) -> anyhow::Result<ExternalLoad> {
        if self.fail_at == Some(req.step) {
            anyhow::bail!("spring broke at step {}", req.step);
        }
        let mut load = ExternalLoad::zero();
        load.force[1] = -self.k * req.position[1];
        load.force[3] = -self.k * 10.0 * req.position[3];
        Ok(load)
    }
}

#[test]
fn history_on_a_second_thread_gives_the_same_record_bit_for_bit() {
    let (ship, db) = lng();
    let waves = WaveInput::Irregular(SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 3));
    let cfg = SimConfig {
        duration: 400.0,
        ..SimConfig::default()
    };
    let records = |beside: bool| {
        let mut sim = Simulation::new(&ship, &db, &waves, cfg.clone()).unwrap();
        let mut out = Vec::new();
        let mut spring = Spring {
            k: 2e6,
            fail_at: None,
        };
        sim.run_with_history_thread(&mut spring, &mut |r| out.push(*r), beside)
            .unwrap();
        out
    };
    let (inline, beside) = (records(false), records(true));
    assert_eq!(inline.len(), 4000);
    assert!(inline.iter().any(|r| r.position[1] != 0.0));
    for (a, b) in inline.iter().zip(&beside) {
        let bits = |r: &StepRecord| -> Vec<u64> {
            r.position
                .iter()
                .chain(r.velocity.iter())
                .chain(r.external.force.iter())
                .map(|x| x.to_bits())
                .collect()
        };
        assert_eq!(bits(a), bits(b), "step {}", a.step);
    }
}

#[test]
fn a_failing_external_force_ends_a_run_with_the_history_thread() {
    let (ship, db) = lng();
    let cfg = SimConfig {
        duration: 100.0,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(&ship, &db, &WaveInput::Calm, cfg).unwrap();
    let mut spring = Spring {
        k: 2e6,
        fail_at: Some(500),
    };
    let mut steps = 0;
    let e = sim
        .run_with_history_thread(&mut spring, &mut |_| steps += 1, true)
        .unwrap_err();
    assert!(e.to_string().contains("spring broke at step 500"), "{e}");
    assert_eq!(steps, 500);
}
