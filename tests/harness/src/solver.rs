//! Cummins-equation time-domain solver with AQWA's two-stage predictor–corrector call pattern
//! (hydro-model.md §1.1, §1.4):
//!
//! `(M + A∞ + A_ext) ẍ + ∫₀ᵗ K(t−τ) ẋ(τ) dτ + C x = F_wave(t) − B_visc ẋ + F_ext`.
//!
//! Step (Heun type, §1.4): a₁ = a(t, xₙ, vₙ) [external force STAGE 1 at (t, xₙ)];
//! x̃ = xₙ + Δt vₙ + ½Δt² a₁, ṽ = vₙ + Δt a₁; a₂ = a(t+Δt, x̃, ṽ) [STAGE 2 with TIME = t and the
//! predicted state]; vₙ₊₁ = vₙ + ½Δt (a₁ + a₂), xₙ₊₁ = xₙ + ½Δt (vₙ + vₙ₊₁).
//!
//! Radiation memory: trapezoidal convolution over a ring buffer of committed velocities. The
//! history part (all terms but the newest) is computed once per step and reused by stage 2 of
//! that step and stage 1 of the next, so each stage adds only ½Δt K(0) ẋ. Only the DOF pairs
//! that couple for a port–starboard symmetric hull are convolved, unless the database shows
//! cross-group damping. With two threads or more ([`crate::threads`]) a second thread computes
//! each step's history while the main thread makes the STAGE 1 call (same sums, same bits).
//!
//! Positions are the COG in the fixed reference axes (FRA, m) and small Euler angles (rad);
//! the hydrodynamic model is linear about the equilibrium position `SimConfig::cog_fra`.

use crate::hydro::{HydroDb, HydroError, RetardationKernel, ShipModel};
use crate::waves::{WaveInput, WaveLoads};
use nalgebra::{Matrix6, Vector3, Vector6};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// AQWA's STAGE argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// STAGE 1: the state at TIME.
    Predictor,
    /// STAGE 2: the predicted state at TIME + TIMESTEP, with TIME unchanged.
    Corrector,
}

/// What an external force sees at one call (AQWA semantics).
#[derive(Debug, Clone, Copy)]
pub struct ForceRequest<'a> {
    /// AQWA TIME (s): t of the step for both stages.
    pub time: f64,
    /// Time step (s).
    pub timestep: f64,
    /// Stage of the call.
    pub stage: Stage,
    /// Step index n (t = n·Δt).
    pub step: u64,
    /// COG position in FRA (m) and Euler angles RX, RY, RZ (rad).
    pub position: &'a Vector6<f64>,
    /// COG velocity in FRA (m/s) and angular velocity (rad/s).
    pub velocity: &'a Vector6<f64>,
}

/// Force/moment at the COG in FRA (N, N·m) and extra added mass (kg, kg·m, kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalLoad {
    /// Force and moment at the COG, fixed-axis directions (N, N·m).
    pub force: Vector6<f64>,
    /// Added mass to add to the structure's at this stage.
    pub added_mass: Matrix6<f64>,
}

impl ExternalLoad {
    /// No force, no added mass.
    pub fn zero() -> Self {
        Self {
            force: Vector6::zeros(),
            added_mass: Matrix6::zeros(),
        }
    }
}

/// Anything that pushes on the ship: the AQWA plugin host, mooring lines, fenders, restraints.
pub trait ExternalForce {
    /// MODE 0: called once before the first step with the initial state; `cog` = COG in
    /// definition axes (m). The default does nothing (a force with no start-up work).
    fn start(
        &mut self,
        time: f64,
        timestep: f64,
        position: &Vector6<f64>,
        velocity: &Vector6<f64>,
        cog: &Vector3<f64>,
    ) -> anyhow::Result<()> {
        let _ = (time, timestep, position, velocity, cog);
        Ok(())
    }
    /// MODE 1: STAGE 1 at (t, xₜ), then STAGE 2 with time = t and the predicted state at t+Δt.
    fn load(&mut self, req: &ForceRequest) -> anyhow::Result<ExternalLoad>;
    /// MODE 99. The default does nothing.
    fn finish(&mut self) -> anyhow::Result<()> {
        Ok(())
    }
}

/// An external force that is always zero (free-floating ship).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoExternalForce;

impl ExternalForce for NoExternalForce {
    fn load(&mut self, _: &ForceRequest) -> anyhow::Result<ExternalLoad> {
        Ok(ExternalLoad::zero())
    }
}

/// Which A∞ the solver uses.
///
/// The default is [`InfiniteAddedMass::Ogilvie`]: the value consistent (Kramers–Kronig) with
/// the B(ω) the kernel is built from, so the time-domain model reproduces the database A(ω) in
/// the wave band. For the built-in database the direct BEM heave A∞ is 10 % below it (the
/// damping above ~1.4 rad/s is spoilt by the coarse mesh/lid in 15 m of water), which would
/// shift the heave period by 5 %.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InfiniteAddedMass {
    /// The BEM value (WAMIT PER = 0 rows / AQWA HF block); Ogilvie if absent.
    Direct,
    /// Ogilvie's relation averaged over 0.3 rad/s … 0.7 ω_max ([`HydroDb::added_mass_ogilvie`]).
    #[default]
    Ogilvie,
}

/// Run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Time step (s); AQWA's 0.1 s in the seed paper (§4.2).
    pub dt: f64,
    /// Record length (s); the number of steps is round(duration/dt).
    pub duration: f64,
    /// Retardation kernel length (s), ≥ 60 s recommended (hydro-model.md §1.2).
    pub kernel_length: f64,
    /// Equilibrium COG position in FRA (m).
    pub cog_fra: Vector3<f64>,
    /// Initial displacement from equilibrium (m, rad).
    pub initial_displacement: Vector6<f64>,
    /// Initial velocity (m/s, rad/s).
    pub initial_velocity: Vector6<f64>,
    /// A∞ choice.
    pub infinite_added_mass: InfiniteAddedMass,
}

impl Default for SimConfig {
    /// Δt 0.1 s, 3 h, kernel 120 s, COG at the origin, at rest, Ogilvie A∞.
    fn default() -> Self {
        Self {
            dt: 0.1,
            duration: 10_800.0,
            kernel_length: 120.0,
            cog_fra: Vector3::zeros(),
            initial_displacement: Vector6::zeros(),
            initial_velocity: Vector6::zeros(),
            infinite_added_mass: InfiniteAddedMass::Ogilvie,
        }
    }
}

/// One committed step as seen by the observer: the state at `time` = n·Δt (the start of step
/// n), the wave elevation there and the external load returned by STAGE 1 at that state.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord {
    /// Step index n.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// COG position in FRA (m) and Euler angles (rad).
    pub position: Vector6<f64>,
    /// COG velocity (m/s) and angular velocity (rad/s).
    pub velocity: Vector6<f64>,
    /// Wave elevation at the COG's horizontal position (m).
    pub wave_elevation: f64,
    /// Wave force at the COG (first order + slow drift) (N, N·m).
    pub wave_force: Vector6<f64>,
    /// External load of STAGE 1.
    pub external: ExternalLoad,
}

/// Timing of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunStats {
    /// Steps integrated.
    pub steps: u64,
    /// Wall time inside the external force (all MODE calls) (s).
    pub external_seconds: f64,
    /// Wall time of the hydrodynamics during the run (s).
    pub hydro_seconds: f64,
    /// Wall time of the set-up: kernel and wave-load precomputation (s).
    pub precompute_seconds: f64,
}

/// A ready-to-run Cummins model.
#[derive(Debug, Clone)]
pub struct Simulation {
    cfg: SimConfig,
    steps: usize,
    mass: Matrix6<f64>,
    mass_inv: Matrix6<f64>,
    stiffness: Matrix6<f64>,
    damping: Matrix6<f64>,
    k0_half: Matrix6<f64>,
    memory: Memory,
    waves: WaveLoads,
    precompute_seconds: f64,
}

impl Simulation {
    /// Builds the kernel and the wave-load series for `ship` on `db`.
    pub fn new(
        ship: &ShipModel,
        db: &HydroDb,
        waves: &WaveInput,
        cfg: SimConfig,
    ) -> Result<Simulation, HydroError> {
        let t0 = Instant::now();
        let bad = |m: String| Err(HydroError::new("simulation config", 0, m));
        if !(cfg.dt > 0.0 && cfg.duration >= 0.0 && cfg.kernel_length >= 2.0 * cfg.dt) {
            return bad(format!(
                "invalid dt {} / duration {} / kernel length {}",
                cfg.dt, cfg.duration, cfg.kernel_length
            ));
        }
        let steps = (cfg.duration / cfg.dt).round() as usize;
        let ainf = match cfg.infinite_added_mass {
            InfiniteAddedMass::Direct => db
                .added_mass_inf
                .unwrap_or_else(|| db.added_mass_infinite()),
            InfiniteAddedMass::Ogilvie => db.added_mass_ogilvie(),
        };
        let mass = ship.mass_matrix + ainf;
        let Some(mass_inv) = mass.try_inverse() else {
            return bad("M + A∞ is singular".into());
        };
        let kernel = RetardationKernel::from_db(db, cfg.dt, cfg.kernel_length);
        let nk = kernel.samples.len();
        let hist_len = nk - 1;
        // coupling pattern: symmetric groups unless the damping says otherwise
        let bmax: Vec<f64> = (0..6)
            .map(|i| {
                db.damping
                    .iter()
                    .map(|b| b[(i, i)].abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let group = |i: usize| if [0, 2, 4].contains(&i) { 0 } else { 1 };
        let cross = db.damping.iter().any(|b| {
            (0..6).any(|i| {
                (0..6).any(|j| {
                    group(i) != group(j) && b[(i, j)].abs() > 1e-3 * (bmax[i] * bmax[j]).sqrt()
                })
            })
        });
        let mut pairs = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                if !cross && group(i) != group(j) {
                    continue;
                }
                // history terms k = 1 … nk−1, weight ½ at the far end (trapezoid), reversed so
                // index 0 multiplies the oldest velocity
                let mut v: Vec<f64> = (1..nk)
                    .rev()
                    .map(|k| {
                        kernel.samples[k][(i, j)] * cfg.dt * if k == nk - 1 { 0.5 } else { 1.0 }
                    })
                    .collect();
                if v.iter().all(|x| *x == 0.0) {
                    continue;
                }
                v.shrink_to_fit();
                pairs.push((i, j, v));
            }
        }
        let k0_half = kernel.samples[0] * (0.5 * cfg.dt);
        let waves = WaveLoads::compute(db, waves, cfg.dt, steps + 1)?;
        let ring = std::array::from_fn(|_| vec![0.0; 2 * hist_len]);
        Ok(Simulation {
            steps,
            mass,
            mass_inv,
            stiffness: ship.stiffness,
            damping: ship.viscous_damping,
            k0_half,
            memory: Memory {
                pairs,
                hist_len,
                ring,
                ring_pos: 0,
            },
            waves,
            precompute_seconds: t0.elapsed().as_secs_f64(),
            cfg,
        })
    }

    /// Number of steps of the record.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The same simulation at its start, for another run: a clone of the precomputed kernel and
    /// wave loads with `precompute_seconds` of set-up time reported (0 when the set-up was paid
    /// for by an earlier run).
    pub fn fresh(&self, precompute_seconds: f64) -> Simulation {
        Simulation {
            precompute_seconds,
            ..self.clone()
        }
    }

    /// Wall time of the set-up, kernel and wave loads (s).
    pub fn precompute_seconds(&self) -> f64 {
        self.precompute_seconds
    }

    /// The precomputed wave loads.
    pub fn wave_loads(&self) -> &WaveLoads {
        &self.waves
    }

    fn acceleration(
        &self,
        x_rel: &Vector6<f64>,
        v: &Vector6<f64>,
        hist: &Vector6<f64>,
        k: usize,
        ext: &ExternalLoad,
    ) -> Vector6<f64> {
        let fw = Vector6::from_column_slice(&self.waves.force[k]);
        let f =
            fw - hist - self.k0_half * v - self.stiffness * x_rel - self.damping * v + ext.force;
        if ext.added_mass.iter().all(|a| *a == 0.0) {
            self.mass_inv * f
        } else {
            let m = self.mass + ext.added_mass;
            m.lu().solve(&f).unwrap_or_else(|| self.mass_inv * f)
        }
    }

    /// Runs the whole record: `start()`, then per step STAGE 1 / STAGE 2, then `finish()`.
    /// `observer` sees every committed step (after the corrector). With two threads or more
    /// ([`crate::threads`]) each step's radiation-memory history is computed beside the STAGE 1
    /// call ([`Self::run_with_history_thread`]).
    pub fn run(
        &mut self,
        ext: &mut dyn ExternalForce,
        observer: &mut dyn FnMut(&StepRecord),
    ) -> anyhow::Result<RunStats> {
        let beside = crate::threads::available() >= 2;
        self.run_with_history_thread(ext, observer, beside)
    }

    /// [`Self::run`], with the radiation-memory history computed on a second thread while the
    /// main thread makes each STAGE 1 call (`beside`), or in line. The same numbers either way.
    pub fn run_with_history_thread(
        &mut self,
        ext: &mut dyn ExternalForce,
        observer: &mut dyn FnMut(&StepRecord),
        beside: bool,
    ) -> anyhow::Result<RunStats> {
        let dt = self.cfg.dt;
        let mut eq = Vector6::zeros();
        eq.fixed_rows_mut::<3>(0).copy_from(&self.cfg.cog_fra);
        let mut x = self.cfg.initial_displacement;
        let mut v = self.cfg.initial_velocity;
        let mut stats = RunStats {
            precompute_seconds: self.precompute_seconds,
            ..Default::default()
        };
        let run_start = Instant::now();
        let mut ext_time = 0.0;
        let pos0 = eq + x;
        let te = Instant::now();
        ext.start(0.0, dt, &pos0, &v, &self.cfg.cog_fra)?;
        ext_time += te.elapsed().as_secs_f64();
        // history for stage 1 of step 0: no past velocities
        let mut hist = Vector6::zeros();
        let mut memory = std::mem::take(&mut self.memory);
        let this = &*self;
        let mut steps = |history: &mut History<'_>| -> anyhow::Result<()> {
            for n in 0..this.steps {
                let t = n as f64 * dt;
                let pos = eq + x;
                // history at t_{n+1}: commit v_n (computed beside the STAGE 1 call when a second
                // thread serves it)
                history.post(n, &v);
                // One stage's call, timed.
                let mut call = |stage, position: &Vector6<f64>, velocity: &Vector6<f64>| {
                    let te = Instant::now();
                    let load = ext.load(&ForceRequest {
                        time: t,
                        timestep: dt,
                        stage,
                        step: n as u64,
                        position,
                        velocity,
                    });
                    ext_time += te.elapsed().as_secs_f64();
                    load
                };
                let load1 = call(Stage::Predictor, &pos, &v)?;
                let a1 = this.acceleration(&x, &v, &hist, n, &load1);
                let xp = x + v * dt + a1 * (0.5 * dt * dt);
                let vp = v + a1 * dt;
                let hist_next = history.take(n)?;
                let posp = eq + xp;
                let load2 = call(Stage::Corrector, &posp, &vp)?;
                let a2 = this.acceleration(&xp, &vp, &hist_next, n + 1, &load2);
                let v_new = v + (a1 + a2) * (0.5 * dt);
                let x_new = x + (v + v_new) * (0.5 * dt);
                observer(&StepRecord {
                    step: n as u64,
                    time: t,
                    position: pos,
                    velocity: v,
                    wave_elevation: this.waves.elevation[n],
                    wave_force: Vector6::from_column_slice(&this.waves.force[n]),
                    external: load1,
                });
                if !(x_new.iter().all(|q| q.is_finite()) && v_new.iter().all(|q| q.is_finite())) {
                    anyhow::bail!("motion became non-finite at t = {t} s (step {n})");
                }
                x = x_new;
                v = v_new;
                hist = hist_next;
                stats.steps += 1;
            }
            Ok(())
        };
        let result = if beside && self.steps > 0 {
            let exchange = Exchange::default();
            std::thread::scope(|scope| {
                let server = scope.spawn(|| exchange.serve(&mut memory));
                let _stop = StopOnDrop(&exchange);
                steps(&mut History::Beside {
                    exchange: &exchange,
                    server: &server,
                })
            })
        } else {
            steps(&mut History::Inline {
                memory: &mut memory,
                next: Vector6::zeros(),
            })
        };
        self.memory = memory;
        result?;
        let te = Instant::now();
        ext.finish()?;
        ext_time += te.elapsed().as_secs_f64();
        stats.external_seconds = ext_time;
        stats.hydro_seconds = run_start.elapsed().as_secs_f64() - ext_time;
        Ok(stats)
    }
}

/// The radiation memory: the committed velocities of the last kernel length and the kernel
/// rows that weigh them.
#[derive(Debug, Clone, Default)]
struct Memory {
    /// (i, j, reversed weighted kernel K_ij[k]·w_k·Δt for k = L … 1)
    pairs: Vec<(usize, usize, Vec<f64>)>,
    hist_len: usize,
    /// Per DOF, the velocities twice over (each window is one contiguous slice).
    ring: [Vec<f64>; 6],
    ring_pos: usize,
}

impl Memory {
    /// Pushes a committed velocity into the history ring.
    fn push(&mut self, v: &Vector6<f64>) {
        let l = self.hist_len;
        let p = self.ring_pos;
        for d in 0..6 {
            self.ring[d][p] = v[d];
            self.ring[d][p + l] = v[d];
        }
        self.ring_pos = (p + 1) % l;
    }

    /// Convolution history Σ_{k≥1} w_k K_k v_{n+1−k} Δt for the velocities pushed so far.
    fn history(&self) -> Vector6<f64> {
        let l = self.hist_len;
        let start = self.ring_pos; // oldest sample
        let mut h = Vector6::zeros();
        for (i, j, kr) in &self.pairs {
            h[*i] += crate::waves::dot2(kr, &self.ring[*j][start..start + l]);
        }
        h
    }
}

/// Where a step's history comes from: computed in line, or by a second thread while the main
/// thread makes the STAGE 1 call. The same pushes and sums either way, so the same bits.
enum History<'a> {
    Inline {
        memory: &'a mut Memory,
        next: Vector6<f64>,
    },
    Beside {
        exchange: &'a Exchange,
        server: &'a std::thread::ScopedJoinHandle<'a, ()>,
    },
}

impl History<'_> {
    /// Commits step `n`'s velocity `v`; [`Self::take`] then gives the history at t_{n+1}.
    fn post(&mut self, n: usize, v: &Vector6<f64>) {
        match self {
            History::Inline { memory, next } => {
                memory.push(v);
                *next = memory.history();
            }
            History::Beside { exchange, .. } => exchange.post(n, v),
        }
    }

    /// The history at t_{n+1} (after [`Self::post`] of step `n`).
    fn take(&mut self, n: usize) -> anyhow::Result<Vector6<f64>> {
        match self {
            History::Inline { next, .. } => Ok(*next),
            History::Beside { exchange, server } => exchange.wait(n, server),
        }
    }
}

/// The hand-over between the main thread and the history thread: a velocity posted for step
/// n, its history returned (sequence numbers n + 1; each side writes its data, then publishes
/// the number with release ordering, and the other reads the number with acquire ordering,
/// then the data). The threads spin, then yield, while they wait: a step takes microseconds.
#[derive(Default)]
struct Exchange {
    /// Step + 1 whose velocity is in `velocity` (`STOP`: end).
    posted: AtomicU64,
    velocity: [AtomicU64; 6],
    /// Step + 1 whose history is in `history`.
    done: AtomicU64,
    history: [AtomicU64; 6],
}

/// [`Exchange::posted`]: no more steps.
const STOP: u64 = u64::MAX;

/// Tells the history thread to end when the run ends, however it ends.
struct StopOnDrop<'a>(&'a Exchange);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.posted.store(STOP, Ordering::Release);
    }
}

/// Waits a little: a spin for the first few thousand calls of a wait, then a yield.
fn pause(spins: &mut u32) {
    if *spins < 4096 {
        std::hint::spin_loop();
        *spins += 1;
    } else {
        std::thread::yield_now();
    }
}

impl Exchange {
    fn post(&self, n: usize, v: &Vector6<f64>) {
        for (slot, x) in self.velocity.iter().zip(v.iter()) {
            slot.store(x.to_bits(), Ordering::Relaxed);
        }
        self.posted.store(n as u64 + 1, Ordering::Release);
    }

    fn wait(
        &self,
        n: usize,
        server: &std::thread::ScopedJoinHandle<'_, ()>,
    ) -> anyhow::Result<Vector6<f64>> {
        let mut spins = 0;
        while self.done.load(Ordering::Acquire) != n as u64 + 1 {
            if server.is_finished() {
                anyhow::bail!("the radiation-memory thread stopped at step {n}");
            }
            pause(&mut spins);
        }
        Ok(Vector6::from_fn(|d, _| {
            f64::from_bits(self.history[d].load(Ordering::Relaxed))
        }))
    }

    /// The history thread: pushes each posted velocity and returns the history, until `STOP`.
    fn serve(&self, memory: &mut Memory) {
        let mut last = 0;
        loop {
            let mut spins = 0;
            let posted = loop {
                let p = self.posted.load(Ordering::Acquire);
                if p != last {
                    break p;
                }
                pause(&mut spins);
            };
            if posted == STOP {
                return;
            }
            let v =
                Vector6::from_fn(|d, _| f64::from_bits(self.velocity[d].load(Ordering::Relaxed)));
            memory.push(&v);
            let h = memory.history();
            for (slot, x) in self.history.iter().zip(h.iter()) {
                slot.store(x.to_bits(), Ordering::Relaxed);
            }
            self.done.store(posted, Ordering::Release);
            last = posted;
        }
    }
}
