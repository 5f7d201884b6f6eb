//! Waves: JONSWAP spectrum, seeded component synthesis and the precomputed wave-load series
//! (first-order excitation + Newman slow drift) on the solver's step grid.
//!
//! * Spectrum: DNV-RP-C205 / ISO 19901-1 JONSWAP (hydro-model.md §1.5) with γ stated explicitly.
//! * Wave height: Hs = H4% / 1.27 (Rayleigh; hydro-model.md §1.5), used as Hm0 of the spectrum.
//! * Components: equal bins of width Δω ≤ 0.003 rad/s (slow drift needs the surge/sway natural
//!   frequencies resolved, hydro-model.md §1.5), one frequency drawn uniformly inside each bin and
//!   a uniform phase, both from a ChaCha8 generator seeded with `seed` (portable, reproducible).
//! * First order: `F_j(t) = Σ a_i |X_j(ω_i)| cos(ω_i t + ε_i + arg X_j)`.
//! * Slow drift, Newman's approximation in its O(N) complex-envelope form (hydro-model.md §1.5):
//!   `F_d(t) = |Σ_{T>0} a_i √T_i e^{i(ω_i t+ε_i)}|² − |Σ_{T<0} a_i √(−T_i) e^{i(ω_i t+ε_i)}|²`
//!   with T_i the mean-drift coefficient D_d(ω_i, β) (Fx, Fy, Mz).
//!
//! The series are evaluated with rotating phasors `z_i ← z_i e^{iω_i Δt}` (re-anchored exactly
//! every 256 steps), not with one `cos()` per component per step.

use crate::hydro::{HydroDb, HydroError};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// H4% / H1/3 for Rayleigh-distributed heights: √(ln 25) / 1.416 = 1.27 (hydro-model.md §1.5).
pub const H4_OVER_HS: f64 = 1.27;
/// Largest component spacing allowed (rad/s), hydro-model.md §1.5.
pub const MAX_D_OMEGA: f64 = 0.003;

/// Significant wave height (m) from the 4 % exceedance height H4% (m).
pub fn hs_from_h4(h4: f64) -> f64 {
    h4 / H4_OVER_HS
}

/// JONSWAP spectral density S(ω) (m²·s/rad) for significant height `hs` (m), peak period `tp`
/// (s) and peak enhancement `gamma` (DNV-RP-C205 form, σ = 0.07 / 0.09).
pub fn jonswap(omega: f64, hs: f64, tp: f64, gamma: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let wp = 2.0 * std::f64::consts::PI / tp;
    let sigma = if omega <= wp { 0.07 } else { 0.09 };
    let alpha = 1.0 - 0.287 * gamma.ln();
    let pm =
        5.0 / 16.0 * hs * hs * wp.powi(4) * omega.powi(-5) * (-1.25 * (omega / wp).powi(-4)).exp();
    let r = (-(omega - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    alpha * pm * gamma.powf(r)
}

/// An irregular, long-crested sea state.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaState {
    /// Significant wave height Hs (m).
    pub hs: f64,
    /// Peak period Tp (s).
    pub tp: f64,
    /// JONSWAP peak enhancement factor γ (stated explicitly; 3.3 = mean JONSWAP).
    pub gamma: f64,
    /// Heading the waves travel to (deg; 90 = beam sea from starboard toward port, +y).
    pub heading_deg: f64,
    /// RNG seed for frequencies and phases.
    pub seed: u64,
    /// Requested component spacing (rad/s), at most [`MAX_D_OMEGA`].
    pub d_omega: f64,
    /// Lowest and highest component frequency (rad/s); clipped to the database range.
    pub omega_range: (f64, f64),
    /// Include the first-order excitation.
    pub first_order: bool,
    /// Include Newman slow drift (and its mean).
    pub slow_drift: bool,
}

impl SeaState {
    /// Sea state from H4% (m), Tp (s), γ, heading (deg) and seed, with Δω = 0.003 rad/s, the
    /// band 0.12–1.6 rad/s, first order and slow drift on.
    pub fn from_h4(h4: f64, tp: f64, gamma: f64, heading_deg: f64, seed: u64) -> Self {
        Self {
            hs: hs_from_h4(h4),
            tp,
            gamma,
            heading_deg,
            seed,
            d_omega: MAX_D_OMEGA,
            omega_range: (0.12, 1.6),
            first_order: true,
            slow_drift: true,
        }
    }

    /// Wave components inside `[lo, hi]` (rad/s).
    pub fn components_in(&self, lo: f64, hi: f64) -> Result<WaveComponents, HydroError> {
        let bad = |m: String| Err(HydroError::new("sea state", 0, m));
        if !(self.hs >= 0.0 && self.tp > 0.0 && self.gamma >= 1.0 && self.d_omega > 0.0) {
            return bad(format!(
                "invalid sea state Hs {} Tp {} γ {} Δω {}",
                self.hs, self.tp, self.gamma, self.d_omega
            ));
        }
        if self.d_omega > MAX_D_OMEGA * (1.0 + 1e-12) {
            return bad(format!(
                "Δω {} rad/s exceeds {MAX_D_OMEGA} rad/s",
                self.d_omega
            ));
        }
        if !(hi > lo && lo > 0.0) {
            return bad(format!("empty frequency band {lo}…{hi} rad/s"));
        }
        let n = ((hi - lo) / self.d_omega).ceil() as usize;
        let dw = (hi - lo) / n as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut uniform = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let mut c = WaveComponents {
            omega: Vec::with_capacity(n),
            amplitude: Vec::with_capacity(n),
            phase: Vec::with_capacity(n),
        };
        for i in 0..n {
            let w = lo + (i as f64 + uniform()) * dw;
            let eps = 2.0 * std::f64::consts::PI * uniform();
            c.omega.push(w);
            c.amplitude
                .push((2.0 * jonswap(w, self.hs, self.tp, self.gamma) * dw).sqrt());
            c.phase.push(eps);
        }
        Ok(c)
    }
}

/// Discrete wave components: η(t) = Σ a_i cos(ω_i t + ε_i) at the reference point.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveComponents {
    /// Frequencies (rad/s).
    pub omega: Vec<f64>,
    /// Amplitudes (m).
    pub amplitude: Vec<f64>,
    /// Phases (rad).
    pub phase: Vec<f64>,
}

/// What waves act on the ship.
#[derive(Debug, Clone, PartialEq)]
pub enum WaveInput {
    /// Still water.
    Calm,
    /// One regular wave `η = amplitude·cos(ωt + phase)` with optional mean drift.
    Regular {
        /// Amplitude (m).
        amplitude: f64,
        /// Frequency (rad/s).
        omega: f64,
        /// Heading the waves travel to (deg).
        heading_deg: f64,
        /// Phase (rad).
        phase: f64,
        /// Include the mean drift force amplitude²·D(ω).
        drift: bool,
    },
    /// Irregular JONSWAP sea.
    Irregular(SeaState),
}

/// Wave loads sampled on the step grid `t_k = k·dt`, k = 0 … n.
#[derive(Debug, Clone)]
pub struct WaveLoads {
    /// Sample interval (s).
    pub dt: f64,
    /// Total wave force at the COG (N, N·m), first order + slow drift, per sample.
    pub force: Vec<[f64; 6]>,
    /// Wave elevation at the COG's horizontal position (m), per sample.
    pub elevation: Vec<f64>,
    /// Expected mean drift force (Fx N, Fy N, Mz N·m) = Σ a_i² D(ω_i).
    pub mean_drift: [f64; 3],
    /// Number of wave components used.
    pub components: usize,
}

/// Re-anchoring interval of the rotating phasors (steps).
const REANCHOR: usize = 256;

/// Threads for the wave-load synthesis: the run's ([`crate::threads`]), at most 4.
fn synthesis_threads() -> usize {
    crate::threads::available().min(4)
}

/// The one-step rotation of each component's phasor, `(cos ωΔt, sin ωΔt)` per component.
fn step_rotations(omega: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    omega
        .iter()
        .map(|w| {
            let (s, c) = (w * dt).sin_cos();
            (c, s)
        })
        .unzip()
}

/// Everything the per-step synthesis reads: the components, their one-step rotations, and the
/// coefficient arrays of the forces.
struct Synthesis<'a> {
    comps: &'a WaveComponents,
    dt: f64,
    rr: &'a [f64],
    ri: &'a [f64],
    cr: &'a [Vec<f64>],
    ci: &'a [Vec<f64>],
    pos: &'a [Vec<f64>],
    neg: &'a [Vec<f64>],
    active: &'a [usize],
    drift_active: &'a [usize],
}

impl Synthesis<'_> {
    /// Fills `force` and `elevation` (samples 0 …) in blocks of whole re-anchoring intervals,
    /// one block per thread. Each block starts on a re-anchoring step, where the phasors are
    /// set from the clock, so every sample is computed exactly as in one pass from 0: the
    /// result does not depend on `threads`.
    fn fill_parallel(&self, force: &mut [[f64; 6]], elevation: &mut [f64], threads: usize) {
        let intervals = force.len().div_ceil(REANCHOR);
        let per = intervals.div_ceil(threads.max(1)).max(1) * REANCHOR;
        std::thread::scope(|scope| {
            for (b, (f, e)) in force
                .chunks_mut(per)
                .zip(elevation.chunks_mut(per))
                .enumerate()
            {
                scope.spawn(move || self.fill(b * per, f, e));
            }
        });
    }

    /// Samples `k0 …` into `force` and `elevation`; `k0` is a multiple of [`REANCHOR`].
    fn fill(&self, k0: usize, force: &mut [[f64; 6]], elevation: &mut [f64]) {
        let comps = self.comps;
        let m = comps.omega.len();
        let (rr, ri) = (self.rr, self.ri);
        let mut zr = vec![0.0; m];
        let mut zi = vec![0.0; m];
        let amp = &comps.amplitude;
        for (j, (f, elev)) in force.iter_mut().zip(elevation.iter_mut()).enumerate() {
            let k = k0 + j;
            if k.is_multiple_of(REANCHOR) {
                let t = k as f64 * self.dt;
                for i in 0..m {
                    let (s, c) = (comps.omega[i] * t + comps.phase[i]).sin_cos();
                    zr[i] = c;
                    zi[i] = s;
                }
            } else {
                for i in 0..m {
                    let (a, b) = (zr[i], zi[i]);
                    zr[i] = a * rr[i] - b * ri[i];
                    zi[i] = a * ri[i] + b * rr[i];
                }
            }
            for &d in self.active {
                f[d] = dot2(&self.cr[d], &zr) - dot2(&self.ci[d], &zi);
            }
            for &d in self.drift_active {
                let (pr, pi) = (dot2(&self.pos[d], &zr), dot2(&self.pos[d], &zi));
                let (nr, ni) = (dot2(&self.neg[d], &zr), dot2(&self.neg[d], &zi));
                let slot = [0, 1, 5][d];
                f[slot] += pr * pr + pi * pi - nr * nr - ni * ni;
            }
            *elev = dot2(amp, &zr);
        }
    }
}

impl WaveLoads {
    /// Computes `n + 1` samples (t = 0 … n·dt) of the wave loads of `input` on the body of `db`.
    pub fn compute(
        db: &HydroDb,
        input: &WaveInput,
        dt: f64,
        n: usize,
    ) -> Result<WaveLoads, HydroError> {
        let (comps, beta, first, drift) = match input {
            WaveInput::Calm => {
                return Ok(WaveLoads {
                    dt,
                    force: vec![[0.0; 6]; n + 1],
                    elevation: vec![0.0; n + 1],
                    mean_drift: [0.0; 3],
                    components: 0,
                });
            }
            WaveInput::Regular {
                amplitude,
                omega,
                heading_deg,
                phase,
                drift,
            } => (
                WaveComponents {
                    omega: vec![*omega],
                    amplitude: vec![*amplitude],
                    phase: vec![*phase],
                },
                *heading_deg,
                true,
                *drift,
            ),
            WaveInput::Irregular(s) => {
                let lo = s.omega_range.0.max(db.omega[0]);
                let hi = s.omega_range.1.min(*db.omega.last().expect("validated"));
                (
                    s.components_in(lo, hi)?,
                    s.heading_deg,
                    s.first_order,
                    s.slow_drift,
                )
            }
        };
        let m = comps.omega.len();
        // coefficient arrays (structure of arrays)
        let mut cr = vec![vec![0.0; m]; 6];
        let mut ci = vec![vec![0.0; m]; 6];
        let mut pos = vec![vec![0.0; m]; 3];
        let mut neg = vec![vec![0.0; m]; 3];
        let mut mean_drift = [0.0; 3];
        for i in 0..m {
            let (w, a) = (comps.omega[i], comps.amplitude[i]);
            if first {
                let x = db.excitation_at(w, beta)?;
                for d in 0..6 {
                    cr[d][i] = a * x[d].re;
                    ci[d][i] = a * x[d].im;
                }
            }
            if drift {
                let t = db.drift_at(w, beta)?;
                for d in 0..3 {
                    mean_drift[d] += a * a * t[d];
                    if t[d] >= 0.0 {
                        pos[d][i] = a * t[d].sqrt();
                    } else {
                        neg[d][i] = a * (-t[d]).sqrt();
                    }
                }
            }
        }
        let active: Vec<usize> = (0..6)
            .filter(|&d| cr[d].iter().chain(&ci[d]).any(|v| *v != 0.0))
            .collect();
        let drift_active: Vec<usize> = (0..3)
            .filter(|&d| pos[d].iter().chain(&neg[d]).any(|v| *v != 0.0))
            .collect();
        let (rr, ri) = step_rotations(&comps.omega, dt);
        let synth = Synthesis {
            comps: &comps,
            dt,
            rr: &rr,
            ri: &ri,
            cr: &cr,
            ci: &ci,
            pos: &pos,
            neg: &neg,
            active: &active,
            drift_active: &drift_active,
        };
        let mut force = vec![[0.0; 6]; n + 1];
        let mut elevation = vec![0.0; n + 1];
        synth.fill_parallel(&mut force, &mut elevation, synthesis_threads());
        Ok(WaveLoads {
            dt,
            force,
            elevation,
            mean_drift,
            components: m,
        })
    }
}

/// Dot product with independent partial sums (vectorises): eight lanes, then
/// `(acc0 + acc4) + (acc1 + acc5) + (acc2 + acc6) + (acc3 + acc7)`, then the remainder in order.
/// On an x86-64 with AVX the same sums run in 4-wide registers ([`dot2_avx`]: the same
/// multiplications and additions in the same order), so the result is the same bit for bit.
#[inline]
pub(crate) fn dot2(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        return unsafe { dot2_avx(a, b) };
    }
    dot2_portable(a, b)
}

/// [`dot2_portable`] in AVX registers: lanes 0–3 of the eight partial sums in one 4-wide
/// register, lanes 4–7 in another, each lane still `acc[l] += a[8c + l] · b[8c + l]` (a
/// multiplication, then an addition: no fused multiply-add), combined and finished as there.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn dot2_avx(a: &[f64], b: &[f64]) -> f64 {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        // SAFETY: `x` and `y` hold 8 elements each; the loads are unaligned ones.
        unsafe {
            let (x0, y0) = (_mm256_loadu_pd(x.as_ptr()), _mm256_loadu_pd(y.as_ptr()));
            let (x1, y1) = (
                _mm256_loadu_pd(x[4..].as_ptr()),
                _mm256_loadu_pd(y[4..].as_ptr()),
            );
            lo = _mm256_add_pd(lo, _mm256_mul_pd(x0, y0));
            hi = _mm256_add_pd(hi, _mm256_mul_pd(x1, y1));
        }
    }
    let mut acc = [0.0f64; 8];
    // SAFETY: `acc` holds 8 elements.
    unsafe {
        _mm256_storeu_pd(acc.as_mut_ptr(), lo);
        _mm256_storeu_pd(acc[4..].as_mut_ptr(), hi);
    }
    let whole = n / 8 * 8;
    let mut s = (acc[0] + acc[4]) + (acc[1] + acc[5]) + (acc[2] + acc[6]) + (acc[3] + acc[7]);
    for (x, y) in a[whole..].iter().zip(&b[whole..]) {
        s += x * y;
    }
    s
}

/// The eight-lane dot product of [`dot2`].
#[inline(always)]
fn dot2_portable(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[4]) + (acc[1] + acc[5]) + (acc[2] + acc[6]) + (acc[3] + acc[7]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jonswap_integrates_to_hs() {
        for gamma in [1.0, 3.3, 5.0] {
            let (hs, tp) = (1.42, 9.0);
            let dw = 1e-4;
            let m0: f64 = (1..60000)
                .map(|i| jonswap(i as f64 * dw, hs, tp, gamma) * dw)
                .sum();
            let hm0 = 4.0 * m0.sqrt();
            // DNV-RP-C205: the normalising factor 1 − 0.287 ln γ is accurate to ~1 %
            assert!((hm0 / hs - 1.0).abs() < 0.01, "γ {gamma}: Hm0 {hm0}");
        }
    }

    #[test]
    fn h4_conversion() {
        assert!((hs_from_h4(0.8) - 0.63).abs() < 0.005);
        assert!((hs_from_h4(1.8) - 1.42).abs() < 0.005);
    }

    #[test]
    fn components_are_seeded_and_jittered_in_bins() {
        let s = SeaState::from_h4(1.8, 9.0, 3.3, 90.0, 7);
        let a = s.components_in(0.2, 1.6).unwrap();
        let b = s.components_in(0.2, 1.6).unwrap();
        assert_eq!(a, b);
        let c = SeaState {
            seed: 8,
            ..s.clone()
        }
        .components_in(0.2, 1.6)
        .unwrap();
        assert_ne!(a.phase, c.phase);
        let dw = (1.6 - 0.2) / a.omega.len() as f64;
        assert!(dw <= MAX_D_OMEGA);
        for (i, w) in a.omega.iter().enumerate() {
            assert!(*w >= 0.2 + i as f64 * dw && *w <= 0.2 + (i + 1) as f64 * dw);
        }
        let too_coarse = SeaState { d_omega: 0.01, ..s };
        assert!(too_coarse.components_in(0.2, 1.6).is_err());
    }

    #[test]
    fn the_synthesis_does_not_depend_on_the_thread_count() {
        let m = 37;
        let v = |seed: f64| -> Vec<f64> {
            (0..m).map(|i| ((i as f64 + seed) * 0.7318).sin()).collect()
        };
        let comps = WaveComponents {
            omega: (0..m).map(|i| 0.2 + 0.03 * i as f64).collect(),
            amplitude: v(0.5),
            phase: v(1.5),
        };
        let dt = 0.1;
        let (rr, ri) = step_rotations(&comps.omega, dt);
        let rows =
            |s: f64, k: usize| -> Vec<Vec<f64>> { (0..k).map(|d| v(s + d as f64)).collect() };
        let (cr, ci, pos, neg) = (rows(2.0, 6), rows(9.0, 6), rows(17.0, 3), rows(23.0, 3));
        let synth = Synthesis {
            comps: &comps,
            dt,
            rr: &rr,
            ri: &ri,
            cr: &cr,
            ci: &ci,
            pos: &pos,
            neg: &neg,
            active: &[0, 1, 2, 3, 4, 5],
            drift_active: &[0, 1, 2],
        };
        let run = |threads: usize, n: usize| {
            let mut f = vec![[0.0; 6]; n];
            let mut e = vec![0.0; n];
            synth.fill_parallel(&mut f, &mut e, threads);
            (f, e)
        };
        for n in [1, 255, 256, 257, 3 * 256 + 5, 5000] {
            let one = run(1, n);
            for threads in [2, 3, 7] {
                assert!(run(threads, n) == one, "{threads} threads, {n} samples");
            }
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx_dot_is_the_portable_dot_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx") {
            eprintln!("skipping: no AVX on this CPU (dot2 runs the portable sums)");
            return;
        }
        let v = |k: usize, seed: f64| -> Vec<f64> {
            (0..k)
                .map(|i| ((i as f64 + seed) * 0.7318).sin() * 10f64.powi((i % 7) as i32 - 3))
                .collect()
        };
        for k in [0, 1, 7, 8, 9, 15, 16, 37, 494, 1199, 1200] {
            let (a, b) = (v(k, 0.3), v(k + 2, 5.1));
            // SAFETY: AVX checked above.
            let avx = unsafe { dot2_avx(&a, &b) };
            assert_eq!(avx.to_bits(), dot2_portable(&a, &b).to_bits(), "k = {k}");
        }
    }

    #[test]
    fn dot_matches_naive() {
        let a: Vec<f64> = (0..37).map(|i| i as f64 * 0.5).collect();
        let b: Vec<f64> = (0..37).map(|i| 1.0 / (i as f64 + 1.0)).collect();
        let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot2(&a, &b) - naive).abs() < 1e-12);
    }
}
