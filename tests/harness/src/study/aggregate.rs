//! From the jobs' `summary.json` to `study.json`: the per-job statistics a study keeps, and their
//! means, confidence intervals and reductions per condition.
//!
//! `study.json` = `{"study", "duration", "dt", "transient", "grid", "modes", "moving_threshold",
//! "run_info", "conditions": [{"h4", "tp", "heading", "seeds", "modes": {MODE: {DOF: {METRIC:
//! {"mean", "ci95"}, "bands": {BAND: {"std": {"mean", "ci95"}}}}}}, "reduction": {"active_vs_conventional" |
//! "active_vs_passive": {METRIC: {"mean", "ci95", "dofs"}, "bands": {BAND: {…}}}}, "extremes":
//! {MODE: {…}}}]}` with METRIC in `std`, `range`, `max_abs`, `significant` (summary.json's
//! meanings, m or deg) and BAND in `slow`, `resonant`, `wave`. Maps are sorted by key and lists
//! are in grid order, so the file depends only on the jobs' results.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};

use super::stats::{self, Reduction, SeedMean};
use super::{Grid, Job, Study};
use crate::report::DOF;
use crate::report::run_info::HashedFile;

/// The motion metrics of a study, as in summary.json.
pub const METRICS: [&str; 4] = ["std", "range", "max_abs", "significant"];
/// The frequency bands of summary.json's `bands`.
pub const BANDS: [&str; 3] = ["slow", "resonant", "wave"];
/// The comparisons of `reduction`: (key, mode, reference mode).
pub const COMPARISONS: [(&str, &str, &str); 3] = [
    ("active_vs_conventional", "active", "conventional"),
    ("active_vs_passive", "active", "passive"),
    ("active_vs_vented", "active", "vented"),
];

/// What a study keeps of one DOF of one mode of one job.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DofStats {
    /// `std`, `range`, `max_abs`, `significant` ([`METRICS`] order; m or deg).
    pub metrics: [f64; 4],
    /// Band std: slow, resonant, wave ([`BANDS`] order).
    pub bands: [f64; 3],
}

/// What a study keeps of one mode of one job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeStats {
    /// Per DOF, in summary.json's DOF order (surge … yaw).
    pub dofs: Vec<DofStats>,
    /// Smallest hull–quay gap (m; negative = penetration into the quay face).
    pub min_quay_gap: f64,
    /// Largest total quay contact force (N).
    pub max_quay_contact_force: f64,
    /// Number of quay contacts.
    pub quay_contact_events: u64,
    /// Steps with a platform pad released, summed over the units (plugin modes; 0 otherwise).
    pub pad_detached_steps: u64,
    /// Largest pad holding utilisation over the units (fraction; `null` without platforms).
    pub max_util_holding: Option<f64>,
    /// Largest leg stroke utilisation over the units (fraction; `null` without platforms).
    pub max_util_stroke: Option<f64>,
}

/// The statistics of one job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobStats {
    /// Index of the condition.
    pub condition: usize,
    /// Wave seed.
    pub seed: u64,
    /// Per mode.
    pub modes: BTreeMap<String, ModeStats>,
}

// The parts of summary.json a study reads.
#[derive(Deserialize)]
struct SummaryFile {
    sea_states: Vec<SummarySea>,
}

#[derive(Deserialize)]
struct SummarySea {
    h4: f64,
    tp: f64,
    heading: f64,
    seed: u64,
    modes: BTreeMap<String, BTreeMap<String, SummaryStats>>,
    #[serde(default)]
    quay: BTreeMap<String, SummaryQuay>,
    #[serde(default)]
    platforms: BTreeMap<String, Vec<SummaryPlatform>>,
}

#[derive(Deserialize)]
struct SummaryStats {
    std: f64,
    range: f64,
    max_abs: f64,
    significant: f64,
    bands: SummaryBands,
}

#[derive(Deserialize)]
struct SummaryBands {
    slow: SummaryBand,
    resonant: SummaryBand,
    wave: SummaryBand,
}

#[derive(Deserialize)]
struct SummaryBand {
    std: f64,
}

#[derive(Deserialize)]
struct SummaryQuay {
    min_gap: f64,
    max_contact_force: f64,
    contact_events: u64,
}

#[derive(Deserialize)]
struct SummaryPlatform {
    detached_steps: u64,
    max_util_holding: f64,
    max_util_stroke: f64,
}

/// Reads the statistics of `job` from its `summary.json` (one sea state).
pub fn read_job(summary: &Path, job: &Job) -> anyhow::Result<JobStats> {
    let text = std::fs::read_to_string(summary)
        .with_context(|| format!("cannot read {}", summary.display()))?;
    let f: SummaryFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: not an aqwa-harness summary", summary.display()))?;
    let [sea] = f.sea_states.as_slice() else {
        bail!("{}: expected one sea state", summary.display());
    };
    if sea.seed != job.seed {
        bail!(
            "{}: seed {} where the job has {}",
            summary.display(),
            sea.seed,
            job.seed
        );
    }
    let _ = (sea.h4, sea.tp, sea.heading);
    let mut modes = BTreeMap::new();
    for (mode, dofs) in &sea.modes {
        let mut v = Vec::new();
        for d in DOF {
            let s = dofs
                .get(d)
                .with_context(|| format!("{}: {mode} has no {d}", summary.display()))?;
            v.push(DofStats {
                metrics: [s.std, s.range, s.max_abs, s.significant],
                bands: [s.bands.slow.std, s.bands.resonant.std, s.bands.wave.std],
            });
        }
        let quay = sea
            .quay
            .get(mode)
            .with_context(|| format!("{}: no quay summary for {mode}", summary.display()))?;
        let platforms = sea
            .platforms
            .get(mode)
            .map(Vec::as_slice)
            .unwrap_or_default();
        let max = |f: fn(&SummaryPlatform) -> f64| platforms.iter().map(f).reduce(f64::max);
        modes.insert(
            mode.clone(),
            ModeStats {
                dofs: v,
                min_quay_gap: quay.min_gap,
                max_quay_contact_force: quay.max_contact_force,
                quay_contact_events: quay.contact_events,
                pad_detached_steps: platforms.iter().map(|p| p.detached_steps).sum(),
                max_util_holding: max(|p| p.max_util_holding),
                max_util_stroke: max(|p| p.max_util_stroke),
            },
        );
    }
    Ok(JobStats {
        condition: job.condition,
        seed: job.seed,
        modes,
    })
}

/// `{"std": {"mean", "ci95"}}` of one band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandMean {
    /// The band's std over seeds.
    pub std: SeedMean,
}

/// The seed statistics of one DOF of one mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DofResult {
    /// Standard deviation (m or deg).
    pub std: SeedMean,
    /// max − min (m or deg).
    pub range: SeedMean,
    /// max |x| from the berth position (m or deg).
    pub max_abs: SeedMean,
    /// 2 × std (m or deg).
    pub significant: SeedMean,
    /// std per frequency band.
    pub bands: BTreeMap<String, BandMean>,
}

impl DofResult {
    /// The metric named `m` ([`METRICS`]).
    pub fn metric(&self, m: &str) -> Option<&SeedMean> {
        match m {
            "std" => Some(&self.std),
            "range" => Some(&self.range),
            "max_abs" => Some(&self.max_abs),
            "significant" => Some(&self.significant),
            _ => None,
        }
    }
}

/// The reductions of one comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReductionSet {
    /// Of `std`.
    pub std: Reduction,
    /// Of `range`.
    pub range: Reduction,
    /// Of `max_abs`.
    pub max_abs: Reduction,
    /// Of `significant`.
    pub significant: Reduction,
    /// Of each band's std (moving DOFs: those whose conventional band std mean is over the
    /// threshold).
    pub bands: BTreeMap<String, Reduction>,
}

impl ReductionSet {
    /// The reduction of metric `m` ([`METRICS`]).
    pub fn metric(&self, m: &str) -> Option<&Reduction> {
        match m {
            "std" => Some(&self.std),
            "range" => Some(&self.range),
            "max_abs" => Some(&self.max_abs),
            "significant" => Some(&self.significant),
            _ => None,
        }
    }
}

/// The worst of one mode over the seeds of a condition: the acceptance figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extremes {
    /// Largest penetration of the hull into the quay face over the seeds (m; negative = the
    /// smallest clearance, no contact).
    pub max_quay_penetration: f64,
    /// Largest total quay contact force (N).
    pub max_quay_contact_force: f64,
    /// Quay contacts, summed over the seeds.
    pub quay_contact_events: u64,
    /// Steps with a pad released, summed over the seeds and units.
    pub pad_detached_steps: u64,
    /// Largest pad holding utilisation (fraction; `null` without platforms).
    pub max_util_holding: Option<f64>,
    /// Largest leg stroke utilisation (fraction; `null` without platforms).
    pub max_util_stroke: Option<f64>,
}

/// One condition of `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionResult {
    /// The case variant of a grid with variants.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// H4% (m).
    pub h4: f64,
    /// Tp (s).
    pub tp: f64,
    /// Heading (deg).
    pub heading: f64,
    /// The wind of a grid with a wind axis (speed m/s at 10 m, direction deg as `heading`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::environment::WindCase>,
    /// The current of a grid with a current axis (speed m/s, direction deg as `heading`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<crate::environment::CurrentCase>,
    /// The seeds averaged over.
    pub seeds: Vec<u64>,
    /// Per mode, per DOF, the seed statistics.
    pub modes: BTreeMap<String, BTreeMap<String, DofResult>>,
    /// Per comparison present (both its modes ran), the mean reductions.
    pub reduction: BTreeMap<String, ReductionSet>,
    /// Per mode, the worst quay and pad figures.
    pub extremes: BTreeMap<String, Extremes>,
}

/// `run_info` of `study.json`: what produced it. Excluded from the identity of two runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRunInfo {
    /// `aqwa-harness` version.
    pub harness_version: String,
    /// Git commit of the build, when known.
    pub git_commit: Option<String>,
    /// The command line.
    pub command_line: Option<Vec<String>>,
    /// The study file and its SHA-256 (`null` for a merge).
    pub study_file: Option<HashedFile>,
    /// `--jobs` (`null` for a merge).
    pub jobs: Option<usize>,
    /// The shard folders a merge read (empty for a run).
    pub merged_from: Vec<String>,
    /// Wall time of the command (s).
    pub wall_seconds: f64,
}

/// The content of `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResult {
    /// The study's (case) name.
    pub study: String,
    /// Simulated duration per job and mode (s).
    pub duration: f64,
    /// Time step (s).
    pub dt: f64,
    /// Start transient skipped by the statistics (s).
    pub transient: f64,
    /// The grid.
    pub grid: Grid,
    /// The modes run, in run order.
    pub modes: Vec<String>,
    /// The moving-DOF threshold on the conventional std mean (m or deg).
    pub moving_threshold: f64,
    /// Provenance.
    pub run_info: StudyRunInfo,
    /// Per condition, in grid order.
    pub conditions: Vec<ConditionResult>,
}

/// Builds `study.json` from the jobs' statistics (every job of the study, any order).
pub fn study_result(
    study: &Study,
    jobs: &[JobStats],
    run_info: StudyRunInfo,
) -> anyhow::Result<StudyResult> {
    let modes: Vec<String> = study.case.modes.iter().map(|m| m.to_string()).collect();
    let mut conditions = Vec::new();
    for (ci, c) in study.conditions().iter().enumerate() {
        let mut seeds = Vec::new();
        for &seed in &study.grid.seeds {
            let j = jobs
                .iter()
                .find(|j| j.condition == ci && j.seed == seed)
                .with_context(|| format!("no result for {} seed {seed}", c.label()))?;
            seeds.push(j);
        }
        conditions.push(condition_result(c, &study.grid.seeds, &seeds, &modes)?);
    }
    Ok(StudyResult {
        study: study.case.name.clone(),
        duration: study.case.duration,
        dt: study.case.dt,
        transient: study.case.transient,
        grid: study.grid.clone(),
        modes,
        moving_threshold: stats::MOVING_THRESHOLD,
        run_info,
        conditions,
    })
}

/// `[seed][dof]` table of `mode`'s values picked by `f`.
fn table(jobs: &[&JobStats], mode: &str, f: &dyn Fn(&DofStats) -> f64) -> Vec<Vec<f64>> {
    jobs.iter()
        .map(|j| j.modes[mode].dofs.iter().map(f).collect())
        .collect()
}

/// Column means of a `[seed][dof]` table.
fn column_means(t: &[Vec<f64>]) -> Vec<f64> {
    (0..DOF.len())
        .map(|d| t.iter().map(|row| row[d]).sum::<f64>() / t.len() as f64)
        .collect()
}

/// One condition's statistics from its jobs (one per seed, in seed order).
pub fn condition_result(
    c: &super::Condition,
    seeds: &[u64],
    jobs: &[&JobStats],
    modes: &[String],
) -> anyhow::Result<ConditionResult> {
    for j in jobs {
        for m in modes {
            if !j.modes.contains_key(m) {
                bail!("{} seed {}: mode {m} is missing", c.label(), j.seed);
            }
        }
    }
    let column = |mode: &str, d: usize, f: &dyn Fn(&DofStats) -> f64| -> Vec<f64> {
        jobs.iter().map(|j| f(&j.modes[mode].dofs[d])).collect()
    };
    let mut out_modes = BTreeMap::new();
    for m in modes {
        let mut dofs = BTreeMap::new();
        for (d, name) in DOF.iter().enumerate() {
            let metric = |k: usize| stats::seed_mean(&column(m, d, &|s| s.metrics[k]));
            let bands = BANDS
                .iter()
                .enumerate()
                .map(|(b, band)| {
                    let std = stats::seed_mean(&column(m, d, &|s| s.bands[b]));
                    (band.to_string(), BandMean { std })
                })
                .collect();
            dofs.insert(
                name.to_string(),
                DofResult {
                    std: metric(0),
                    range: metric(1),
                    max_abs: metric(2),
                    significant: metric(3),
                    bands,
                },
            );
        }
        out_modes.insert(m.clone(), dofs);
    }
    let mut reduction = BTreeMap::new();
    for (key, mode, reference) in COMPARISONS {
        if !(modes.iter().any(|m| m == mode) && modes.iter().any(|m| m == reference)) {
            continue;
        }
        // The moving DOFs: by the conventional mode when it ran, else by the reference.
        let mover = if modes.iter().any(|m| m == "conventional") {
            "conventional"
        } else {
            reference
        };
        let moving = stats::moving_dofs(&column_means(&table(jobs, mover, &|s| s.metrics[0])));
        let metric = |k: usize| {
            stats::reduction(
                &table(jobs, mode, &|s| s.metrics[k]),
                &table(jobs, reference, &|s| s.metrics[k]),
                &moving,
                &DOF,
            )
        };
        let bands = BANDS
            .iter()
            .enumerate()
            .map(|(b, band)| {
                let moving =
                    stats::moving_dofs(&column_means(&table(jobs, mover, &|s| s.bands[b])));
                let r = stats::reduction(
                    &table(jobs, mode, &|s| s.bands[b]),
                    &table(jobs, reference, &|s| s.bands[b]),
                    &moving,
                    &DOF,
                );
                (band.to_string(), r)
            })
            .collect();
        reduction.insert(
            key.to_string(),
            ReductionSet {
                std: metric(0),
                range: metric(1),
                max_abs: metric(2),
                significant: metric(3),
                bands,
            },
        );
    }
    let extremes = modes
        .iter()
        .map(|m| {
            let all: Vec<&ModeStats> = jobs.iter().map(|j| &j.modes[m]).collect();
            let max_opt =
                |f: fn(&ModeStats) -> Option<f64>| all.iter().filter_map(|s| f(s)).reduce(f64::max);
            let e = Extremes {
                max_quay_penetration: all
                    .iter()
                    .map(|s| -s.min_quay_gap)
                    .fold(f64::NEG_INFINITY, f64::max),
                max_quay_contact_force: all
                    .iter()
                    .map(|s| s.max_quay_contact_force)
                    .fold(0.0, f64::max),
                quay_contact_events: all.iter().map(|s| s.quay_contact_events).sum(),
                pad_detached_steps: all.iter().map(|s| s.pad_detached_steps).sum(),
                max_util_holding: max_opt(|s| s.max_util_holding),
                max_util_stroke: max_opt(|s| s.max_util_stroke),
            };
            (m.clone(), e)
        })
        .collect();
    Ok(ConditionResult {
        variant: c.variant.clone(),
        h4: c.h4,
        tp: c.tp,
        heading: c.heading,
        wind: c.wind,
        current: c.current,
        seeds: seeds.to_vec(),
        modes: out_modes,
        reduction,
        extremes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Condition;

    /// A job whose DOF d has std `scale · base[d]`, range, max_abs and significant 4, 3 and 2 times
    /// that, and band std 0.5, 0.08 and 0 times that.
    fn job(seed: u64, modes: &[(&str, f64)], base: [f64; 6]) -> JobStats {
        let modes = modes
            .iter()
            .map(|(m, scale)| {
                let dofs = base
                    .iter()
                    .map(|b| DofStats {
                        metrics: [scale * b, 4.0 * scale * b, 3.0 * scale * b, 2.0 * scale * b],
                        bands: [0.5 * scale * b, 0.08 * scale * b, 0.0],
                    })
                    .collect();
                let s = ModeStats {
                    dofs,
                    min_quay_gap: 0.5 - seed as f64,
                    max_quay_contact_force: 10.0 * seed as f64,
                    quay_contact_events: seed,
                    pad_detached_steps: 0,
                    max_util_holding: (*m != "conventional").then_some(0.1 * seed as f64),
                    max_util_stroke: None,
                };
                (m.to_string(), s)
            })
            .collect();
        JobStats {
            condition: 0,
            seed,
            modes,
        }
    }

    #[test]
    fn a_synthetic_condition_by_hand() {
        let c = Condition::sea(0.8, 9.0, 90.0);
        // Conventional std: surge 0.005 (not moving), sway 0.2, heave 0.001, roll 0.1, pitch,
        // yaw 0.
        let base = [0.005, 0.2, 0.001, 0.1, 0.0, 0.0];
        // Active at 0.9 and 0.7 of conventional in seeds 1 and 2; passive at 1.0.
        let j1 = job(
            1,
            &[("conventional", 1.0), ("passive", 1.0), ("active", 0.9)],
            base,
        );
        let j2 = job(
            2,
            &[("conventional", 1.0), ("passive", 1.0), ("active", 0.7)],
            base,
        );
        let modes: Vec<String> = ["conventional", "passive", "active"]
            .map(String::from)
            .into();
        let r = condition_result(&c, &[1, 2], &[&j1, &j2], &modes).unwrap();
        let sway = &r.modes["active"]["sway"];
        assert!((sway.std.mean - 0.16).abs() < 1e-15);
        // ci95 = t(0.975, 1) · s/√2 with s = √2 · 0.02 → t · 0.02.
        assert!((sway.std.ci95.unwrap() - 12.706_204_736 * 0.02).abs() < 1e-8);
        assert!((sway.range.mean - 0.64).abs() < 1e-15);
        assert!((sway.bands["slow"].std.mean - 0.08).abs() < 1e-15);
        let red = &r.reduction["active_vs_conventional"];
        assert_eq!(red.std.dofs, ["sway", "roll"]);
        // 1 − 0.8 on both moving DOFs, every metric.
        for m in METRICS {
            let x = red.metric(m).unwrap();
            assert!((x.mean.unwrap() - 0.2).abs() < 1e-12, "{m}: {x:?}");
            // Per seed 0.1 and 0.3: t(1) · 0.1.
            assert!(
                (x.ci95.unwrap() - 12.706_204_736 * 0.1).abs() < 1e-8,
                "{m}: {x:?}"
            );
        }
        // Bands: slow moves on sway (0.1) and roll (0.05); resonant on sway only (0.016);
        // wave on none.
        assert_eq!(red.bands["slow"].dofs, ["sway", "roll"]);
        assert_eq!(red.bands["resonant"].dofs, ["sway"]);
        assert_eq!(red.bands["wave"].mean, None);
        let vp = &r.reduction["active_vs_passive"];
        assert!((vp.std.mean.unwrap() - 0.2).abs() < 1e-12);
        let e = &r.extremes["active"];
        assert_eq!((e.max_quay_penetration, e.quay_contact_events), (1.5, 3));
        assert_eq!(
            (e.max_quay_contact_force, e.max_util_holding),
            (20.0, Some(0.2))
        );
        assert_eq!(r.extremes["conventional"].max_util_holding, None);
        // Without passive: no active_vs_passive entry.
        let modes: Vec<String> = ["conventional", "active"].map(String::from).into();
        let r = condition_result(&c, &[1, 2], &[&j1, &j2], &modes).unwrap();
        assert!(!r.reduction.contains_key("active_vs_passive"));
        assert!(r.reduction.contains_key("active_vs_conventional"));
    }
}
