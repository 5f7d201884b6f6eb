//! The claim-by-claim reproduction report of the seed paper: `docs/paper-reproduction.md`,
//! rendered by `aqwa-harness study-report MANIFEST.json` from the committed `study.json` files a
//! manifest names, never by hand, so CI can re-render it and fail when it differs.
//!
//! The manifest (paths relative to it):
//! `{"report": "../paper-reproduction.md", "paper": "paper/study.json", "model_test":
//! "model_test/study.json", "wind_current": [{"name", "description", "study"}], "sensitivity":
//! [{"name", "description", "study"}]}`; only `report` and `paper` are required.
//!
//! Each claim of the paper ("Research on a Ship Mooring Motion Suppression Method
//! Based on an Intelligent Active Anti-Roll Platform", sections 4.3 and 5) gets the table that
//! tests it and a verdict by a rule stated in the report: it holds, holds only for some
//! conditions (listed), or does not hold. Reductions are `100 × (1 − active/reference)` in %,
//! positive when the platforms move the ship less.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Deserialize;

use super::aggregate::{ConditionResult, StudyResult};
use super::stats::Reduction;
use crate::report::DOF;

/// The reading of "about 10 %": a condition agrees when its 95 % interval overlaps 10 ± 5 %.
pub const ABOUT_TEN: (f64, f64) = (0.05, 0.15);

/// One named study of the manifest (a wind/current case or a sensitivity variant).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedStudy {
    /// Short name for the tables.
    pub name: String,
    /// What differs from the paper berth, and its source.
    pub description: String,
    /// The `study.json` (relative to the manifest).
    pub study: PathBuf,
}

/// The manifest file: which committed studies the report reads, and where it goes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The report file to write (relative to the manifest).
    pub report: PathBuf,
    /// The paper's sea-state study.
    pub paper: PathBuf,
    /// The rebuilt λ = 60 model test (active against vented).
    #[serde(default)]
    pub model_test: Option<PathBuf>,
    /// Studies of the paper berth with wind and current.
    #[serde(default)]
    pub wind_current: Vec<NamedStudy>,
    /// The sensitivity variants.
    #[serde(default)]
    pub sensitivity: Vec<NamedStudy>,
}

/// A study read for the report, with its path as the report links it.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    /// The name in the tables (the manifest's, or the study's own).
    pub name: String,
    /// The description (empty for the main studies).
    pub description: String,
    /// Path of the study's folder relative to the report's folder, `/`-separated.
    pub link: String,
    /// The study.
    pub result: StudyResult,
}

/// Everything the report is rendered from.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The manifest file as given.
    pub manifest_path: PathBuf,
    /// The report file (resolved against the manifest's folder).
    pub report_path: PathBuf,
    /// The paper's sea-state study.
    pub paper: LoadedStudy,
    /// The model test, when run.
    pub model_test: Option<LoadedStudy>,
    /// Wind and current studies.
    pub wind_current: Vec<LoadedStudy>,
    /// Sensitivity variants.
    pub sensitivity: Vec<LoadedStudy>,
}

/// Whether `text` is a reproduction manifest rather than a `study.json` (it names a `paper`
/// study and has no `conditions`).
pub fn is_manifest(text: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| {
            v.as_object()
                .map(|o| o.contains_key("paper") && !o.contains_key("conditions"))
        })
        .unwrap_or(false)
}

impl Reproduction {
    /// Reads the manifest at `path` and every study it names.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let m: Manifest = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a reproduction manifest", path.display()))?;
        let base = path.parent().unwrap_or(Path::new(""));
        let report_path = tidy(&base.join(&m.report));
        let report_dir = report_path.parent().unwrap_or(Path::new("")).to_path_buf();
        let load =
            |name: Option<&str>, description: &str, rel: &Path| -> anyhow::Result<LoadedStudy> {
                let file = base.join(rel);
                let text = std::fs::read_to_string(&file).with_context(|| {
                    format!("{}: cannot read {}", path.display(), file.display())
                })?;
                let result: StudyResult = serde_json::from_str(&text)
                    .with_context(|| format!("{}: not a study.json", file.display()))?;
                Ok(LoadedStudy {
                    name: name.map_or_else(|| result.study.clone(), str::to_string),
                    description: description.to_string(),
                    link: relative_link(&report_dir, file.parent().unwrap_or(Path::new(""))),
                    result,
                })
            };
        let named = |v: &[NamedStudy]| -> anyhow::Result<Vec<LoadedStudy>> {
            v.iter()
                .map(|n| load(Some(&n.name), &n.description, &n.study))
                .collect()
        };
        Ok(Self {
            manifest_path: path.to_path_buf(),
            report_path,
            paper: load(None, "", &m.paper)?,
            model_test: m
                .model_test
                .as_deref()
                .map(|p| load(None, "", p))
                .transpose()?,
            wind_current: named(&m.wind_current)?,
            sensitivity: named(&m.sensitivity)?,
        })
    }
}

/// `path` without `.` and without the `..` that follow a named folder (`docs/studies/../x.md` →
/// `docs/x.md`), lexically: the path printed in messages is the one a user would type.
fn tidy(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// `to` relative to `from` (both relative to the same folder, or both absolute), `/`-separated.
fn relative_link(from: &Path, to: &Path) -> String {
    let norm = |p: &Path| -> Vec<String> {
        tidy(p)
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect()
    };
    let (f, t) = (norm(from), norm(to));
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".into(); f.len() - common];
    parts.extend(t[common..].iter().cloned());
    if parts.is_empty() {
        ".".into()
    } else {
        parts.join("/")
    }
}

/// The outcome of one claim.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Every tested case agrees.
    Holds,
    /// Some cases agree: these.
    HoldsOnlyFor(Vec<String>),
    /// No case agrees.
    DoesNotHold,
    /// Nothing tests it (why).
    NotTested(String),
}

impl Verdict {
    /// The verdict over cases `(label, agrees)`.
    pub fn over(cases: &[(String, bool)]) -> Self {
        if cases.is_empty() {
            return Self::NotTested("no condition tests it".into());
        }
        let yes: Vec<String> = cases.iter().filter(|c| c.1).map(|c| c.0.clone()).collect();
        if yes.len() == cases.len() {
            Self::Holds
        } else if yes.is_empty() {
            Self::DoesNotHold
        } else {
            Self::HoldsOnlyFor(yes)
        }
    }

    /// The verdict as a Markdown sentence.
    pub fn sentence(&self) -> String {
        match self {
            Self::Holds => "**Holds** in every condition tested.".into(),
            Self::HoldsOnlyFor(v) => format!("**Holds only for** {}.", v.join("; ")),
            Self::DoesNotHold => "**Does not hold** in any condition tested.".into(),
            Self::NotTested(why) => format!("**Not tested:** {why}."),
        }
    }
}

/// A reduction (fraction) and its 95 % half-width, when known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Fraction (0.1 = 10 % smaller than the reference).
    pub mean: f64,
    /// 95 % half-width (fraction), when there are seeds to estimate it from.
    pub ci95: Option<f64>,
}

impl Estimate {
    fn of(r: &Reduction) -> Option<Self> {
        r.mean.map(|mean| Self { mean, ci95: r.ci95 })
    }

    fn pct(&self) -> String {
        match self.ci95 {
            Some(c) => format!("{:+.1} ± {:.1}", 100.0 * self.mean, 100.0 * c),
            None => format!("{:+.1}", 100.0 * self.mean),
        }
    }

    fn lo(&self) -> f64 {
        self.mean - self.ci95.unwrap_or(0.0)
    }

    fn hi(&self) -> f64 {
        self.mean + self.ci95.unwrap_or(0.0)
    }

    /// `self − other` with the half-widths combined as independent (conservative under the
    /// common random numbers every mode of a job shares).
    fn minus(&self, other: &Self) -> Self {
        let ci95 = match (self.ci95, other.ci95) {
            (Some(a), Some(b)) => Some(a.hypot(b)),
            _ => None,
        };
        Self {
            mean: self.mean - other.mean,
            ci95,
        }
    }
}

/// Outcome of comparing two estimates: larger, smaller or not distinguishable at 95 %.
fn compare(d: &Estimate) -> &'static str {
    if d.lo() > 0.0 {
        "larger"
    } else if d.hi() < 0.0 {
        "smaller"
    } else {
        "not distinguishable"
    }
}

/// A condition as the tables name it, `H4% 0.8 m, Tp 9 s, 90°`: the sea state, then the wind
/// and current of a study with those axes (directions in the sea state's `heading`
/// convention), after the variant of a study with variants.
fn label(c: &ConditionResult) -> String {
    let mut l = c
        .variant
        .as_ref()
        .map_or_else(String::new, |v| format!("{v}: "));
    l += &format!("H4% {} m, Tp {} s, {}°", c.h4, c.tp, c.heading);
    if let Some(w) = &c.wind {
        l += &format!(", wind {}", w.describe());
    }
    if let Some(k) = &c.current {
        l += &format!(", current {}", k.describe());
    }
    l
}

/// The reduction of `metric` (`std`, `range`, `max_abs`), active against `reference`, mean over
/// the moving DOFs, as the study stored it.
fn condition_reduction(c: &ConditionResult, reference: &str, metric: &str) -> Option<Estimate> {
    c.reduction
        .get(&format!("active_vs_{reference}"))
        .and_then(|r| r.metric(metric))
        .and_then(Estimate::of)
}

/// The reduction of one DOF's `metric`, `mode` against `reference`, from the seed means. Its
/// half-width propagates the two means' half-widths as independent, which overstates it under
/// common random numbers; `None` when the reference does not move or a mode is missing.
fn dof_reduction(
    c: &ConditionResult,
    mode: &str,
    reference: &str,
    dof: &str,
    metric: &str,
) -> Option<Estimate> {
    let a = c.modes.get(mode)?.get(dof)?.metric(metric)?;
    let r = c.modes.get(reference)?.get(dof)?.metric(metric)?;
    if r.mean <= 0.0 || a.mean < 0.0 {
        return None;
    }
    let ratio = a.mean / r.mean;
    let ci95 = match (a.ci95, r.ci95) {
        (Some(ca), Some(cr)) if a.mean > 0.0 => Some(ratio * (ca / a.mean).hypot(cr / r.mean)),
        _ => None,
    };
    Some(Estimate {
        mean: 1.0 - ratio,
        ci95,
    })
}

/// The DOFs whose reference `std` seed mean reaches the study's moving threshold.
fn moving(c: &ConditionResult, reference: &str, threshold: f64) -> Vec<&'static str> {
    DOF.into_iter()
        .filter(|d| {
            c.modes
                .get(reference)
                .and_then(|m| m.get(*d))
                .is_some_and(|r| r.std.mean >= threshold)
        })
        .collect()
}

fn cell(e: Option<Estimate>) -> String {
    e.map_or_else(|| "n/a".into(), |e| e.pct())
}

/// The report's Markdown.
pub fn markdown(r: &Reproduction) -> String {
    let mut o = String::new();
    let manifest = r
        .manifest_path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    let _ = writeln!(o, "# Reproducing the seed paper's claims\n");
    let _ = writeln!(
        o,
        "Rendered by `aqwa-harness study-report` from `{manifest}` and the committed \
         `study.json` files it names; do not edit by hand (the tests re-render it and fail when it \
         differs). The paper is *Research on a Ship Mooring Motion Suppression Method \
         Based on an Intelligent Active Anti-Roll Platform*; its claims are quoted from its \
         section 4.3 (simulations) and section 5 (model tests).\n"
    );
    studies_table(&mut o, r);
    rules(&mut o);
    claim_about_ten(&mut o, &r.paper);
    claim_wave_height(&mut o, &r.paper);
    claim_beam_seas(&mut o, &r.paper);
    claim_roll(&mut o, &r.paper);
    claim_model_test(&mut o, r.model_test.as_ref());
    bands(&mut o, &r.paper);
    named_studies(
        &mut o,
        "Wind and current",
        "Does the result survive wind and current? The same reductions on the paper berth with \
         the wind and current each study names.",
        &r.wind_current,
    );
    named_studies(
        &mut o,
        "Sensitivities",
        "Does the result survive the choices the paper does not state? One row per variant and \
         condition.",
        &r.sensitivity,
    );
    o
}

fn studies_table(o: &mut String, r: &Reproduction) {
    let _ = writeln!(o, "## The studies\n");
    let _ = writeln!(
        o,
        "| study | folder | conditions | seeds | record | modes |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|");
    let all = std::iter::once(&r.paper)
        .chain(r.model_test.iter())
        .chain(&r.wind_current)
        .chain(&r.sensitivity);
    for s in all {
        let seeds = s.result.grid.seeds.len();
        let _ = writeln!(
            o,
            "| {} | [{}]({}/report.md) | {} | {} | {} s | {} |",
            s.name,
            s.link,
            s.link,
            s.result.conditions.len(),
            seeds,
            s.result.duration,
            s.result.modes.join(", ")
        );
    }
    let _ = writeln!(o);
}

fn rules(o: &mut String) {
    let (lo, hi) = ABOUT_TEN;
    let _ = writeln!(o, "## How the verdicts are read\n");
    let _ = writeln!(
        o,
        "- A reduction is the mean over the DOFs that move (conventional std at least the study's \
         threshold) of `1 − active/conventional` on the seed means, with its Student-t 95 % \
         half-width over the seeds."
    );
    let _ = writeln!(
        o,
        "- \"About 10 %\": a condition agrees when its 95 % interval overlaps {:.0}–{:.0} %.",
        100.0 * lo,
        100.0 * hi
    );
    let _ = writeln!(
        o,
        "- \"Larger than\": the difference of two reductions is larger than zero by more than \
         the two half-widths combined as independent (conservative: every mode of a job sees the \
         same waves)."
    );
    let _ = writeln!(
        o,
        "- A claim **holds** when every condition tested agrees, **holds only for** the \
         conditions listed when some do, and **does not hold** when none does.\n"
    );
}

fn claim_about_ten(o: &mut String, s: &LoadedStudy) {
    let _ = writeln!(o, "## Claim 1: \"about 10 %\" average reduction\n");
    let _ = writeln!(
        o,
        "> the range of motion under intelligent mooring control was reduced, the average \
         amplitude of each operating condition was about 10% (section 4.3)\n"
    );
    let metrics = [("range", "range"), ("std", "std"), ("max |x|", "max_abs")];
    let _ = writeln!(
        o,
        "Active against conventional, per condition (%):\n\n| condition | range | std | max \\|x\\| |\n|---|---|---|---|"
    );
    for c in &s.result.conditions {
        let cells: Vec<String> = metrics
            .iter()
            .map(|(_, m)| cell(condition_reduction(c, "conventional", m)))
            .collect();
        let _ = writeln!(o, "| {} | {} |", label(c), cells.join(" | "));
    }
    let _ = writeln!(o);
    for (name, m) in metrics {
        let cases: Vec<(String, bool)> = s
            .result
            .conditions
            .iter()
            .filter_map(|c| {
                condition_reduction(c, "conventional", m)
                    .map(|e| (label(c), e.hi() >= ABOUT_TEN.0 && e.lo() <= ABOUT_TEN.1))
            })
            .collect();
        let mean_over = |beam: bool| {
            let v: Vec<f64> = s
                .result
                .conditions
                .iter()
                .filter(|c| !beam || c.heading == 90.0)
                .filter_map(|c| condition_reduction(c, "conventional", m).map(|e| e.mean))
                .collect();
            (!v.is_empty()).then(|| 100.0 * v.iter().sum::<f64>() / v.len() as f64)
        };
        let avg = |x: Option<f64>| x.map_or_else(|| "n/a".into(), |x| format!("{x:+.1} %"));
        let _ = writeln!(
            o,
            "- **{name}**: mean over all conditions {}, over beam seas {}. {}",
            avg(mean_over(false)),
            avg(mean_over(true)),
            Verdict::over(&cases).sentence()
        );
    }
    let _ = writeln!(
        o,
        "\n![Reduction against Tp]({0}/reduction_vs_tp.svg)\n",
        s.link
    );
}

fn claim_wave_height(o: &mut String, s: &LoadedStudy) {
    let _ = writeln!(o, "## Claim 2: larger at H4% 0.8 m than at 1.8 m\n");
    let _ = writeln!(
        o,
        "> with increases in wave height, the improvement effect gradually decreased ... more \
         significant when H4% = 0.8 m than when H4% = 1.8 m (section 4.3)\n"
    );
    let h = &s.result.grid.h4;
    let (Some(&low), Some(&high)) = (
        h.iter().min_by(|a, b| a.total_cmp(b)),
        h.iter().max_by(|a, b| a.total_cmp(b)),
    ) else {
        return;
    };
    let _ = writeln!(
        o,
        "Range reduction, active against conventional (%):\n\n| Tp | heading | H4% {low} m | H4% {high} m | difference | outcome |\n|---|---|---|---|---|---|"
    );
    let mut cases = Vec::new();
    for c in s.result.conditions.iter().filter(|c| c.h4 == low) {
        let Some(d) = s
            .result
            .conditions
            .iter()
            .find(|d| d.h4 == high && d.tp == c.tp && d.heading == c.heading)
        else {
            continue;
        };
        let (a, b) = (
            condition_reduction(c, "conventional", "range"),
            condition_reduction(d, "conventional", "range"),
        );
        let (Some(a), Some(b)) = (a, b) else { continue };
        let diff = a.minus(&b);
        let outcome = compare(&diff);
        cases.push((
            format!("Tp {} s, {}°", c.tp, c.heading),
            outcome == "larger",
        ));
        let _ = writeln!(
            o,
            "| {} s | {}° | {} | {} | {} | {} |",
            c.tp,
            c.heading,
            a.pct(),
            b.pct(),
            diff.pct(),
            outcome
        );
    }
    let _ = writeln!(o, "\n{}\n", Verdict::over(&cases).sentence());
    let _ = writeln!(
        o,
        "![Reduction against H4%]({}/reduction_vs_h4.svg)\n",
        s.link
    );
}

fn claim_beam_seas(o: &mut String, s: &LoadedStudy) {
    let _ = writeln!(o, "## Claim 3: beam seas more obvious\n");
    let _ = writeln!(
        o,
        "> the effect of transverse wave was relatively more obvious (section 4.3)\n"
    );
    let _ = writeln!(
        o,
        "Range reduction, active against conventional (%); the outcome compares beam seas with \
         each oblique heading:\n\n| H4% | Tp | 90° | oblique | outcome |\n|---|---|---|---|---|"
    );
    let mut cases = Vec::new();
    for c in s.result.conditions.iter().filter(|c| c.heading == 90.0) {
        let Some(beam) = condition_reduction(c, "conventional", "range") else {
            continue;
        };
        let oblique: Vec<(f64, Estimate)> = s
            .result
            .conditions
            .iter()
            .filter(|d| d.h4 == c.h4 && d.tp == c.tp && d.heading != 90.0)
            .filter_map(|d| condition_reduction(d, "conventional", "range").map(|e| (d.heading, e)))
            .collect();
        if oblique.is_empty() {
            continue;
        }
        let outcomes: Vec<&str> = oblique
            .iter()
            .map(|(_, e)| compare(&beam.minus(e)))
            .collect();
        let all_larger = outcomes.iter().all(|x| *x == "larger");
        cases.push((format!("H4% {} m, Tp {} s", c.h4, c.tp), all_larger));
        let obl: Vec<String> = oblique
            .iter()
            .map(|(h, e)| format!("{h}°: {}", e.pct()))
            .collect();
        let out: Vec<String> = oblique
            .iter()
            .zip(&outcomes)
            .map(|((h, _), x)| match *x {
                "not distinguishable" => format!("not distinguishable from {h}°"),
                x => format!("{x} than {h}°"),
            })
            .collect();
        let _ = writeln!(
            o,
            "| {} m | {} s | {} | {} | {} |",
            c.h4,
            c.tp,
            beam.pct(),
            obl.join("; "),
            out.join("; ")
        );
    }
    let _ = writeln!(o, "\n{}\n", Verdict::over(&cases).sentence());
}

fn claim_roll(o: &mut String, s: &LoadedStudy) {
    let _ = writeln!(o, "## Claim 4: roll most obvious\n");
    let _ = writeln!(
        o,
        "> roll was more obvious in the overall performance of each movement (section 4.3)\n"
    );
    let _ = writeln!(
        o,
        "Range reduction per moving DOF, active against conventional (%; the half-width \
         propagates the two seed means' as independent, which overstates it):\n\n| condition | reductions of the moving DOFs | largest |\n|---|---|---|"
    );
    let mut cases = Vec::new();
    for c in &s.result.conditions {
        let dofs = moving(c, "conventional", s.result.moving_threshold);
        let v: Vec<(&str, Estimate)> = dofs
            .iter()
            .filter_map(|d| dof_reduction(c, "active", "conventional", d, "range").map(|e| (*d, e)))
            .collect();
        let Some(best) = v.iter().max_by(|a, b| a.1.mean.total_cmp(&b.1.mean)) else {
            continue;
        };
        if !dofs.contains(&"roll") {
            continue;
        }
        cases.push((label(c), best.0 == "roll"));
        let cells: Vec<String> = v.iter().map(|(d, e)| format!("{d} {}", e.pct())).collect();
        let _ = writeln!(o, "| {} | {} | {} |", label(c), cells.join("; "), best.0);
    }
    let _ = writeln!(
        o,
        "\nOver the conditions where roll moves: {}\n",
        Verdict::over(&cases).sentence()
    );
}

fn claim_model_test(o: &mut String, m: Option<&LoadedStudy>) {
    let _ = writeln!(o, "## Claim 5: the model tests, \"max and std smaller\"\n");
    let _ = writeln!(
        o,
        "> whether from the maximum of the six degrees of freedom or its standard deviation — the \
         value of the intelligent automatic mooring system during operation was smaller ... \
         Relative to the angle, the horizontal displacement was improved more obviously, and the \
         most significant reduction in the movement amplitude appeared in rolling (section 5)\n"
    );
    let Some(m) = m else {
        let _ = writeln!(
            o,
            "{}\n",
            Verdict::NotTested("the model-test study is not in the manifest".into()).sentence()
        );
        return;
    };
    let reference = "vented";
    if !m.result.modes.iter().any(|x| x == reference) {
        let _ = writeln!(
            o,
            "{}\n",
            Verdict::NotTested(format!("{} has no {reference} mode", m.name)).sentence()
        );
        return;
    }
    let _ = writeln!(
        o,
        "The rebuilt test ([{0}]({0}/report.md)): active (\"SVPD on\") against vented (attached, \
         passive at the minimum coefficients; \"SVPD off\"), reductions per DOF (%):\n\n| condition | DOF | max \\|x\\| | std |\n|---|---|---|---|",
        m.link
    );
    let (mut smaller, mut horizontal, mut roll_most) = (Vec::new(), Vec::new(), Vec::new());
    for c in &m.result.conditions {
        let mut all = true;
        let mut by_dof = Vec::new();
        for d in DOF {
            let mx = dof_reduction(c, "active", reference, d, "max_abs");
            let sd = dof_reduction(c, "active", reference, d, "std");
            all &= mx.is_some_and(|e| e.mean > 0.0) && sd.is_some_and(|e| e.mean > 0.0);
            if let Some(sd) = sd {
                by_dof.push((d, sd.mean));
            }
            let _ = writeln!(o, "| {} | {d} | {} | {} |", label(c), cell(mx), cell(sd));
        }
        smaller.push((label(c), all));
        let moving_dofs = moving(c, reference, m.result.moving_threshold);
        let mean_of = |names: &[&str]| {
            let v: Vec<f64> = by_dof
                .iter()
                .filter(|(d, _)| names.contains(d) && moving_dofs.contains(d))
                .map(|(_, x)| *x)
                .collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        if let (Some(h), Some(a)) = (
            mean_of(&["surge", "sway"]),
            mean_of(&["roll", "pitch", "yaw"]),
        ) {
            horizontal.push((label(c), h > a));
        }
        if let Some(best) = by_dof
            .iter()
            .filter(|(d, _)| moving_dofs.contains(d))
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            roll_most.push((
                format!("{} (largest: {})", label(c), best.0),
                best.0 == "roll",
            ));
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "- Max and std of all six DOF smaller with the system on: {}",
        Verdict::over(&smaller).sentence()
    );
    let _ = writeln!(
        o,
        "- Horizontal displacement (surge, sway) improved more than the angles (roll, pitch, yaw), \
         mean std reduction over the moving DOFs: {}",
        Verdict::over(&horizontal).sentence()
    );
    let _ = writeln!(
        o,
        "- The largest std reduction in roll: {}\n",
        Verdict::over(&roll_most).sentence()
    );
}

fn bands(o: &mut String, s: &LoadedStudy) {
    let _ = writeln!(o, "## Why: slow drift against wave frequency\n");
    let _ = writeln!(
        o,
        "The platforms set a stiffness and a damping; first-order wave-frequency motion is set by \
         the ship's inertia and the wave force, so they act mainly on the slow drift (below \
         0.3 rad/s) and on roll resonance. The std reduction per band, active against \
         conventional (%), and the share of the conventional sway variance in the slow band:\n"
    );
    let _ = writeln!(
        o,
        "| condition | slow | resonant | wave | sway slow share |\n|---|---|---|---|---|"
    );
    let mut same_sign = Vec::new();
    let (mut wave_min, mut wave_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in &s.result.conditions {
        let band = |b: &str| {
            c.reduction
                .get("active_vs_conventional")
                .and_then(|r| r.bands.get(b))
                .and_then(Estimate::of)
        };
        let share = c
            .modes
            .get("conventional")
            .and_then(|m| m.get("sway"))
            .and_then(|d| {
                let slow = d.bands.get("slow")?.std.mean;
                (d.std.mean > 0.0).then(|| (slow / d.std.mean).powi(2))
            });
        if let Some(w) = band("wave") {
            wave_min = wave_min.min(w.mean);
            wave_max = wave_max.max(w.mean);
        }
        if let (Some(slow), Some(total)) =
            (band("slow"), condition_reduction(c, "conventional", "std"))
        {
            same_sign.push((label(c), (slow.mean > 0.0) == (total.mean > 0.0)));
        }
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            label(c),
            cell(band("slow")),
            cell(band("resonant")),
            cell(band("wave")),
            share.map_or_else(|| "n/a".into(), |x| format!("{:.0} %", 100.0 * x))
        );
    }
    if wave_min.is_finite() {
        let _ = writeln!(
            o,
            "\nThe wave-frequency band changes by {:+.1} to {:+.1} % over the conditions. The sign \
             of the total std reduction follows the slow band's in {} of the {} conditions with \
             both figures: the slow drift decides the result. Where the platforms restrain it \
             more than the lines do, the ship moves less; where they restrain it less, more.",
            100.0 * wave_min,
            100.0 * wave_max,
            same_sign.iter().filter(|c| c.1).count(),
            same_sign.len()
        );
    }
    let _ = writeln!(
        o,
        "\n![Band reduction against Tp]({}/reduction_by_band.svg)\n",
        s.link
    );
}

fn named_studies(o: &mut String, title: &str, intro: &str, v: &[LoadedStudy]) {
    let _ = writeln!(o, "## {title}\n");
    if v.is_empty() {
        let _ = writeln!(
            o,
            "{}\n",
            Verdict::NotTested("no study of this kind is in the manifest".into()).sentence()
        );
        return;
    }
    let _ = writeln!(
        o,
        "{intro}\n\n| study | what differs | condition | range vs conventional | std vs conventional | std vs passive |\n|---|---|---|---|---|---|"
    );
    for s in v {
        for c in &s.result.conditions {
            let differs = c
                .variant
                .as_ref()
                .and_then(|n| s.result.grid.variants.iter().find(|v| &v.name == n))
                .map_or(s.description.as_str(), |v| v.description.as_str());
            let _ = writeln!(
                o,
                "| [{}]({}/report.md) | {} | {} | {} | {} | {} |",
                s.name,
                s.link,
                differs,
                label(c),
                cell(condition_reduction(c, "conventional", "range")),
                cell(condition_reduction(c, "conventional", "std")),
                cell(condition_reduction(c, "passive", "std"))
            );
        }
    }
    let _ = writeln!(o);
    for s in v {
        variant_spread(o, s);
    }
}

/// For a study with variants, one line per variant: the lowest and highest std reduction
/// against conventional over its conditions, and in how many of them it agrees with "about
/// 10 %" (the rule of claim 1).
fn variant_spread(o: &mut String, s: &LoadedStudy) {
    let variants = &s.result.grid.variants;
    if variants.is_empty() {
        return;
    }
    let _ = writeln!(
        o,
        "Std reduction against conventional per variant of {}, lowest … highest over its \
         conditions, and the conditions whose 95 % interval overlaps {:.0}–{:.0} %:\n",
        s.name,
        100.0 * ABOUT_TEN.0,
        100.0 * ABOUT_TEN.1
    );
    for v in variants {
        let est: Vec<Estimate> = s
            .result
            .conditions
            .iter()
            .filter(|c| c.variant.as_deref() == Some(v.name.as_str()))
            .filter_map(|c| condition_reduction(c, "conventional", "std"))
            .collect();
        let (lo, hi) = est
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
                (a.min(e.mean), b.max(e.mean))
            });
        let agree = est
            .iter()
            .filter(|e| e.hi() >= ABOUT_TEN.0 && e.lo() <= ABOUT_TEN.1)
            .count();
        if est.is_empty() {
            let _ = writeln!(o, "- `{}`: no condition with a reduction.", v.name);
        } else {
            let _ = writeln!(
                o,
                "- `{}`: {:+.1} … {:+.1} %; about 10 % in {} of {}.",
                v.name,
                100.0 * lo,
                100.0 * hi,
                agree,
                est.len()
            );
        }
    }
    let _ = writeln!(o);
}

/// Writes the report, or with `check` compares it with the file; returns whether the file was
/// up to date (always true when writing).
pub fn write_or_check(r: &Reproduction, check: bool) -> anyhow::Result<bool> {
    let text = markdown(r);
    if check {
        let old = std::fs::read_to_string(&r.report_path).ok();
        return Ok(old.as_deref() == Some(text.as_str()));
    }
    std::fs::write(&r.report_path, text)
        .with_context(|| format!("cannot write {}", r.report_path.display()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_paths_are_tidied_lexically() {
        assert_eq!(
            tidy(Path::new("docs/studies/../paper-reproduction.md")),
            Path::new("docs/paper-reproduction.md")
        );
        assert_eq!(tidy(Path::new("./a/./b")), Path::new("a/b"));
        assert_eq!(tidy(Path::new("../x/../y")), Path::new("../y"));
    }

    #[test]
    fn links_are_relative_to_the_report_folder() {
        assert_eq!(
            relative_link(
                Path::new("docs/studies/.."),
                Path::new("docs/studies/paper")
            ),
            "studies/paper"
        );
        assert_eq!(relative_link(Path::new("a/b"), Path::new("a/c")), "../c");
        assert_eq!(relative_link(Path::new("a"), Path::new("a")), ".");
    }

    #[test]
    fn verdicts_count_the_agreeing_cases() {
        let c = |v: &[bool]| -> Vec<(String, bool)> {
            v.iter()
                .enumerate()
                .map(|(i, b)| (format!("c{i}"), *b))
                .collect()
        };
        assert_eq!(Verdict::over(&c(&[true, true])), Verdict::Holds);
        assert_eq!(Verdict::over(&c(&[false, false])), Verdict::DoesNotHold);
        assert_eq!(
            Verdict::over(&c(&[false, true])),
            Verdict::HoldsOnlyFor(vec!["c1".into()])
        );
        assert!(matches!(Verdict::over(&[]), Verdict::NotTested(_)));
    }

    #[test]
    fn differences_are_larger_only_beyond_both_half_widths() {
        let e = |mean, ci| Estimate {
            mean,
            ci95: Some(ci),
        };
        // 0.10 ± 0.03 against 0.05 ± 0.04: difference 0.05 ± 0.05 → not distinguishable.
        assert_eq!(
            compare(&e(0.10, 0.03).minus(&e(0.05, 0.04))),
            "not distinguishable"
        );
        assert_eq!(compare(&e(0.10, 0.01).minus(&e(0.05, 0.01))), "larger");
        assert_eq!(compare(&e(0.01, 0.01).minus(&e(0.05, 0.01))), "smaller");
    }

    #[test]
    fn a_manifest_is_told_from_a_study() {
        assert!(is_manifest(
            r#"{"report": "r.md", "paper": "p/study.json"}"#
        ));
        assert!(!is_manifest(r#"{"study": "x", "conditions": []}"#));
        assert!(!is_manifest("not json"));
    }
}
