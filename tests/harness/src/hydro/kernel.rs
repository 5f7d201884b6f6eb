//! Retardation (memory) kernel of the Cummins equation,
//! `K(t) = (2/π) ∫₀^ωmax B(ω) w(ω) cos ωt dω` (hydro-model.md §1.1), computed from damping,
//! never from added mass.
//!
//! B(ω) is linear between the database frequencies, goes linearly to 0 at ω = 0, and is
//! multiplied by a cosine taper `w` over the last 15 % of the band (hydro-model.md §1.2) to avoid
//! Gibbs ripple. The integral of the piecewise-linear, resampled integrand is evaluated exactly
//! per segment, so the result is accurate at long times too.

use super::HydroDb;
use nalgebra::Matrix6;

/// Fraction of the frequency band over which B(ω) is tapered to zero (hydro-model.md §1.2).
pub const TAPER_FRACTION: f64 = 0.15;

/// DOF pairs that can couple for a port–starboard symmetric hull: the symmetric group
/// (surge, heave, pitch) and the antisymmetric group (sway, roll, yaw).
pub const SYMMETRIC_GROUPS: [[usize; 3]; 2] = [[0, 2, 4], [1, 3, 5]];

/// Sampled retardation kernel, `samples[k] = K(k·dt)` (N·s/m, N·s, N·m·s/rad).
#[derive(Debug, Clone)]
pub struct RetardationKernel {
    /// Sample interval (s).
    pub dt: f64,
    /// K(k·dt) for k = 0 … N−1, N = length/dt + 1.
    pub samples: Vec<Matrix6<f64>>,
}

/// Taper weight at ω in a band ending at `omega_max`.
pub fn taper(omega: f64, omega_max: f64) -> f64 {
    let start = omega_max * (1.0 - TAPER_FRACTION);
    if omega <= start {
        1.0
    } else if omega >= omega_max {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * (omega - start) / (omega_max - start)).cos())
    }
}

/// ∫_a^b f(ω) cos(ωt) dω for f linear from fa to fb, exact.
fn lin_cos_integral(a: f64, b: f64, fa: f64, fb: f64, t: f64) -> f64 {
    let h = b - a;
    if t * h < 1e-4 {
        // short segment relative to the oscillation: Simpson on the smooth integrand
        let m = 0.5 * (a + b);
        return h / 6.0
            * (fa * (a * t).cos() + 4.0 * 0.5 * (fa + fb) * (m * t).cos() + fb * (b * t).cos());
    }
    let s = (fb - fa) / h;
    (fb * (b * t).sin() - fa * (a * t).sin()) / t + s * ((b * t).cos() - (a * t).cos()) / (t * t)
}

impl RetardationKernel {
    /// Kernel of `db` sampled every `dt` seconds up to `length` seconds (inclusive).
    pub fn from_db(db: &HydroDb, dt: f64, length: f64) -> Self {
        let wmax = *db.omega.last().expect("validated database has frequencies");
        // resample the tapered damping on a fine grid that contains the database frequencies
        let mut grid = vec![0.0];
        let fine = 0.005_f64;
        let mut prev = 0.0;
        for &w in &db.omega {
            let n = ((w - prev) / fine).ceil().max(1.0) as usize;
            for k in 1..=n {
                grid.push(prev + (w - prev) * k as f64 / n as f64);
            }
            prev = w;
        }
        let vals: Vec<Matrix6<f64>> = grid
            .iter()
            .map(|&w| db.damping_at(w) * taper(w, wmax))
            .collect();
        let n = (length / dt).round() as usize + 1;
        let mut samples = vec![Matrix6::zeros(); n];
        let pairs: Vec<(usize, usize)> = SYMMETRIC_GROUPS
            .iter()
            .flat_map(|g| g.iter().flat_map(move |&i| g.iter().map(move |&j| (i, j))))
            .collect();
        let slopes: Vec<Matrix6<f64>> = (0..grid.len() - 1)
            .map(|q| (vals[q + 1] - vals[q]) / (grid[q + 1] - grid[q]))
            .collect();
        let (mut c, mut sn) = (vec![0.0; grid.len()], vec![0.0; grid.len()]);
        for (k, s) in samples.iter_mut().enumerate() {
            let t = k as f64 * dt;
            if k == 0 {
                for &(i, j) in &pairs {
                    let mut acc = 0.0;
                    for q in 0..grid.len() - 1 {
                        acc += lin_cos_integral(
                            grid[q],
                            grid[q + 1],
                            vals[q][(i, j)],
                            vals[q + 1][(i, j)],
                            0.0,
                        );
                    }
                    s[(i, j)] = acc * 2.0 / std::f64::consts::PI;
                }
                continue;
            }
            for (q, &w) in grid.iter().enumerate() {
                (sn[q], c[q]) = (w * t).sin_cos();
            }
            for &(i, j) in &pairs {
                // sum over segments of (fb sb - fa sa)/t + slope (cb - ca)/t^2; the first term
                // telescopes to f(ωmax) sin(ωmax t)/t - f(0)·0, and f(ωmax) = 0 (taper)
                let last = grid.len() - 1;
                let mut acc = vals[last][(i, j)] * sn[last] / t - vals[0][(i, j)] * sn[0] / t;
                let mut acc2 = 0.0;
                for q in 0..last {
                    acc2 += slopes[q][(i, j)] * (c[q + 1] - c[q]);
                }
                acc += acc2 / (t * t);
                s[(i, j)] = acc * 2.0 / std::f64::consts::PI;
            }
        }
        Self { dt, samples }
    }

    /// Kernel length (s).
    pub fn length(&self) -> f64 {
        (self.samples.len() - 1) as f64 * self.dt
    }

    /// Back-transform `B(ω) = ∫₀^T K(t) cos ωt dt` (trapezoid), the inverse of the forward
    /// transform; used to check the kernel.
    pub fn damping_from_kernel(&self, omega: f64) -> Matrix6<f64> {
        let n = self.samples.len();
        let mut acc = Matrix6::zeros();
        for (k, s) in self.samples.iter().enumerate() {
            let w = if k == 0 || k + 1 == n { 0.5 } else { 1.0 };
            acc += s * (w * (omega * k as f64 * self.dt).cos());
        }
        acc * self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_segment_integral_matches_quadrature() {
        let (a, b, fa, fb, t) = (0.3, 0.7, 2.0, -1.0, 13.0);
        let n = 200_000;
        let h = (b - a) / n as f64;
        let mut q = 0.0;
        for i in 0..n {
            let w = a + (i as f64 + 0.5) * h;
            let f = fa + (fb - fa) * (w - a) / (b - a);
            q += f * (w * t).cos() * h;
        }
        assert!((lin_cos_integral(a, b, fa, fb, t) - q).abs() < 1e-9);
        assert!((lin_cos_integral(a, b, fa, fb, 0.0) - 0.5 * (fa + fb) * (b - a)).abs() < 1e-12);
    }

    #[test]
    fn taper_shape() {
        assert_eq!(taper(0.5, 1.0), 1.0);
        assert_eq!(taper(1.0, 1.0), 0.0);
        assert!((taper(0.925, 1.0) - 0.5).abs() < 1e-12);
    }
}
