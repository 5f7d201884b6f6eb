//! Statistics over seeds: the mean and its Student-t 95 % confidence half-width, the moving-DOF
//! rule and the per-condition mean reduction.
//!
//! * `ci95` = `t(0.975, n − 1) · s / √n` with `s` the sample standard deviation (n − 1) over the
//!   `n` seeds; `None` with one seed (no spread to estimate). The t quantile comes from `statrs`
//!   (its inverse of the regularised incomplete beta function), exact for any number of seeds,
//!   where a table would stop at some count.
//! * A DOF **moves** in a condition when the conventional mode's `std`, averaged over the seeds,
//!   is ≥ [`MOVING_THRESHOLD`] (0.01 m for translations, 0.01° for rotations).
//! * The **mean reduction** of a metric is the mean over the moving DOFs of `1 − value/reference`,
//!   taken on the seed means; its `ci95` comes from the same reduction computed seed by seed.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Moving-DOF threshold on the conventional mode's mean `std` (m for surge, sway, heave; deg for
/// roll, pitch, yaw): the comparison table's noise floor, 0.5 % of the PIANC gas-tanker limits.
pub const MOVING_THRESHOLD: f64 = crate::report::NOISE_FLOOR;

/// A mean over seeds and its 95 % confidence half-width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedMean {
    /// Mean over the seeds (the unit of the metric).
    pub mean: f64,
    /// Student-t 95 % confidence half-width of the mean; `null` with one seed.
    pub ci95: Option<f64>,
}

/// The two-sided 95 % quantile `t(0.975, df)` of Student's t distribution with `df ≥ 1` degrees
/// of freedom (12.706 for 1, 2.776 for 4, → 1.960).
pub fn t975(df: u64) -> f64 {
    StudentsT::new(0.0, 1.0, df as f64)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(f64::NAN)
}

/// The mean of `x` over seeds and its Student-t 95 % half-width (`None` for fewer than two values
/// or a non-finite spread). `x` must not be empty.
pub fn seed_mean(x: &[f64]) -> SeedMean {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let ci95 = (n >= 2)
        .then(|| {
            let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
            t975(n as u64 - 1) * (var / n as f64).sqrt()
        })
        .filter(|c| c.is_finite());
    SeedMean { mean, ci95 }
}

/// The indices of the DOFs that move: those whose reference `std` seed mean is ≥
/// [`MOVING_THRESHOLD`].
pub fn moving_dofs(reference_std_means: &[f64]) -> Vec<usize> {
    reference_std_means
        .iter()
        .enumerate()
        .filter(|(_, s)| **s >= MOVING_THRESHOLD)
        .map(|(d, _)| d)
        .collect()
}

/// A mean reduction over the moving DOFs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reduction {
    /// Mean over the moving DOFs of `1 − value/reference` on the seed means (fraction; 0.1 =
    /// 10 % smaller than the reference); `null` when no DOF moves.
    pub mean: Option<f64>,
    /// Student-t 95 % half-width from the per-seed reductions; `null` with one seed or no moving
    /// DOF.
    pub ci95: Option<f64>,
    /// The moving DOFs it averages over.
    pub dofs: Vec<String>,
}

/// The mean reduction of `value` against `reference` over the DOFs `moving`. Both are
/// `[seed][dof]` tables of one metric with the same seeds in the same order; `names` gives the
/// DOF names.
pub fn reduction(
    value: &[Vec<f64>],
    reference: &[Vec<f64>],
    moving: &[usize],
    names: &[&str],
) -> Reduction {
    let dofs = moving.iter().map(|&d| names[d].to_string()).collect();
    if moving.is_empty() || value.is_empty() {
        return Reduction {
            mean: None,
            ci95: None,
            dofs,
        };
    }
    let column_mean =
        |t: &[Vec<f64>], d: usize| t.iter().map(|row| row[d]).sum::<f64>() / t.len() as f64;
    let over_dofs = |ratio: &dyn Fn(usize) -> f64| {
        moving.iter().map(|&d| 1.0 - ratio(d)).sum::<f64>() / moving.len() as f64
    };
    let mean = over_dofs(&|d| column_mean(value, d) / column_mean(reference, d));
    let per_seed: Vec<f64> = value
        .iter()
        .zip(reference)
        .map(|(v, r)| over_dofs(&|d| v[d] / r[d]))
        .collect();
    let ci95 = if per_seed.iter().all(|r| r.is_finite()) {
        seed_mean(&per_seed).ci95
    } else {
        None
    };
    Reduction {
        mean: Some(mean),
        ci95,
        dofs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Two-sided 95 % values of Student's t (e.g. Abramowitz & Stegun, Table 26.10).
        for (df, t) in [
            (1, 12.706_204_736),
            (2, 4.302_652_730),
            (4, 2.776_445_105),
            (9, 2.262_157_163),
            (30, 2.042_272_456),
        ] {
            assert!((t975(df) - t).abs() < 1e-6, "df {df}: {}", t975(df));
        }
        assert!((t975(100_000) - 1.959_963_985).abs() < 1e-4);
    }

    #[test]
    fn seed_mean_and_ci95_by_hand() {
        // x = 1, 2, 3, 4, 5: mean 3, s = √2.5, ci = 2.776445105 · √2.5 / √5 = 1.963243161.
        let m = seed_mean(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(m.mean, 3.0);
        assert!((m.ci95.unwrap() - 1.963_243_161).abs() < 1e-8, "{m:?}");
        // Two seeds: t(0.975, 1) · |a − b| / 2.
        let m = seed_mean(&[0.2, 0.4]);
        assert!((m.mean - 0.3).abs() < 1e-15);
        assert!(
            (m.ci95.unwrap() - 12.706_204_736 * 0.1).abs() < 1e-8,
            "{m:?}"
        );
        assert_eq!(seed_mean(&[0.7]).ci95, None);
        assert_eq!(seed_mean(&[0.7]).mean, 0.7);
    }

    #[test]
    fn moving_dofs_use_the_threshold() {
        assert_eq!(
            moving_dofs(&[0.0099, 0.01, 0.5, 0.0, 0.02, 1e-6]),
            vec![1, 2, 4]
        );
        assert!(moving_dofs(&[0.0; 6]).is_empty());
    }

    #[test]
    fn reduction_on_seed_means_with_a_ci_from_per_seed_reductions() {
        let names = ["a", "b", "c"];
        // Two seeds, DOFs a and b move. Seed means: reference a 1.0, b 0.5; value a 0.9, b 0.5.
        let reference = vec![vec![1.2, 0.4, 9.0], vec![0.8, 0.6, 9.0]];
        let value = vec![vec![1.0, 0.4, 1.0], vec![0.8, 0.6, 1.0]];
        let r = reduction(&value, &reference, &[0, 1], &names);
        // (1 − 0.9/1.0 + 1 − 0.5/0.5) / 2 = 0.05.
        assert!((r.mean.unwrap() - 0.05).abs() < 1e-15, "{r:?}");
        // Per seed: (1 − 1/1.2 + 0)/2 = 1/12, and 0; ci = t(1) · (1/12)/2.
        let want = 12.706_204_736 * (1.0 / 12.0) / 2.0;
        assert!((r.ci95.unwrap() - want).abs() < 1e-8, "{r:?}");
        assert_eq!(r.dofs, ["a", "b"]);
        // No moving DOF: no number.
        let r = reduction(&value, &reference, &[], &names);
        assert_eq!((r.mean, r.ci95, r.dofs.len()), (None, None, 0));
        // One seed: a mean, no interval.
        let r = reduction(&value[..1], &reference[..1], &[0], &names);
        assert!((r.mean.unwrap() - (1.0 - 1.0 / 1.2)).abs() < 1e-15);
        assert_eq!(r.ci95, None);
    }
}
