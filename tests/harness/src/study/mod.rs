//! Studies: a grid of sea states (H4%, Tp, heading) × seeds, every mode of a case run in each, and
//! the statistics over seeds (`study.json`, `report.md`).
//!
//! * **The study file** is a case file without `sea_states`, plus
//!   `"grid": {"h4": [m], "tp": [s], "heading": [deg], "seeds": [..], "gamma": 3.3}` (`gamma`
//!   optional, the JONSWAP peak enhancement of every condition), and optionally `"wind": [{..}]`
//!   and `"current": [{..}]` lists ([`WindCase`], [`CurrentCase`]) as further axes.
//! * **Variants.** `"grid": {"variants": [{"name", "description", "case": {..}}]}` runs the whole
//!   grid once per variant of the case: each `case` is a JSON merge patch (RFC 7386) of the study
//!   file's case fields, e.g. `{"moorings": {"pattern": {"head": 2, "breast": 2, "spring": 1}}}`
//!   ([`Variant`]).
//! * **A condition** is one (variant, H4%, Tp, heading, wind, current), each axis the grid has,
//!   in grid order (variant outermost, current innermost).
//!   **A job** is one (condition, seed): one `aqwa-harness run` of a one-sea-state case with every
//!   mode of the study. The wave seed of a job is the grid's seed itself, so every mode of a job
//!   sees the same waves (common random numbers) and a job's result depends on its condition and
//!   seed only, never on the order, the worker or the shard it ran in.
//! * **One process per job.** The plugin library holds one global run per process, and two
//!   `dlopen`s of one file share it, so jobs never share a process: each job is a child process of
//!   this program (`std::env::current_exe`) running `run JOB/case.json --out JOB --no-series`,
//!   `--jobs N` of them at a time; the study reads each job's `summary.json`.
//! * **Shards.** `--shard I/N` runs jobs `I − 1, I − 1 + N, …` of the job list (round robin, so
//!   every shard gets a mix of conditions) and writes only `jobs.json`; [`merge`] joins the shards'
//!   `jobs.json` into the same `study.json` an unsharded run writes.

pub mod aggregate;
pub mod render;
pub mod reproduction;
pub mod stats;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};

use crate::case::{Case, CaseError, SeaState};
use crate::environment::{CurrentCase, WindCase};
use crate::report::run_info::HashedFile;
use aggregate::JobStats;

/// The file every study folder (sharded or not) holds: the study definition and the per-job
/// statistics read from the jobs' `summary.json`.
pub const JOBS_FILE: &str = "jobs.json";
/// The study result.
pub const STUDY_FILE: &str = "study.json";
/// The rendered report.
pub const REPORT_FILE: &str = "report.md";
/// The folder of the per-job runs.
pub const RUNS_DIR: &str = "runs";

/// The sea states and seeds of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// H4% values (m), each ≥ 0.
    pub h4: Vec<f64>,
    /// Peak periods Tp (s), each > 0.
    pub tp: Vec<f64>,
    /// Wave headings (deg, AQWA convention; 90 = beam seas toward the quay).
    pub heading: Vec<f64>,
    /// Wave seeds; each is the seed of its jobs' component phases.
    pub seeds: Vec<u64>,
    /// JONSWAP peak enhancement γ of every condition (≥ 1).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Winds to run (an axis inside heading); empty = the case's `wind` (or none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wind: Vec<WindCase>,
    /// Currents to run (the innermost axis); empty = the case's `current` (or none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub current: Vec<CurrentCase>,
    /// Variants of the case to run (the outermost axis); empty = the case as given.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub variants: Vec<Variant>,
}

/// One variant of a study's case: a name, what it changes and why (with its source), and the
/// change itself as a JSON merge patch (RFC 7386) of the study file's case fields: objects merge
/// key by key, any other value replaces, `null` removes (back to the default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Short name, also the start of its conditions' folder names (letters, digits, `-`, `_`).
    pub name: String,
    /// What differs from the study's case, and its source.
    pub description: String,
    /// The merge patch of the case fields.
    pub case: serde_json::Map<String, serde_json::Value>,
}

/// Case fields every variant shares: the statistics of a study compare its conditions record
/// for record, so these come from the study file alone.
const SHARED_FIELDS: [&str; 6] = ["name", "duration", "dt", "transient", "modes", "sea_states"];

impl Variant {
    /// Checks the name and that the patch leaves the shared fields alone.
    fn validate(&self) -> Result<(), String> {
        let ok = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
        if self.name.is_empty() || !self.name.chars().all(ok) {
            return Err(format!(
                "grid.variants: name {:?} must be non-empty letters, digits, '-' or '_'",
                self.name
            ));
        }
        if let Some(k) = SHARED_FIELDS.iter().find(|k| self.case.contains_key(**k)) {
            return Err(format!(
                "grid.variants[{}]: {k} is shared by every variant; set it in the study's case fields",
                self.name
            ));
        }
        Ok(())
    }
}

/// Applies the JSON merge patch `patch` to `target` (RFC 7386, section 2).
fn merge_patch(target: &mut serde_json::Value, patch: &serde_json::Value) {
    let serde_json::Value::Object(fields) = patch else {
        *target = patch.clone();
        return;
    };
    if !target.is_object() {
        *target = serde_json::Value::Object(serde_json::Map::new());
    }
    if let serde_json::Value::Object(t) = target {
        for (k, v) in fields {
            if v.is_null() {
                t.remove(k);
            } else {
                merge_patch(t.entry(k.clone()).or_insert(serde_json::Value::Null), v);
            }
        }
    }
}

fn default_gamma() -> f64 {
    3.3
}

/// A grid list to check: its name, values, the range test and the range in words.
type RangeCheck<'a> = (&'a str, &'a [f64], fn(f64) -> bool, &'a str);

impl Grid {
    /// Checks the lists: non-empty, no repeats, values in range.
    pub fn validate(&self) -> Result<(), String> {
        let lists: [RangeCheck<'_>; 3] = [
            ("h4", &self.h4, |v| v >= 0.0, "≥ 0 m"),
            ("tp", &self.tp, |v| v > 0.0, "> 0 s"),
            ("heading", &self.heading, |_| true, "finite"),
        ];
        for (name, values, ok, need) in lists {
            if values.is_empty() {
                return Err(format!("grid.{name} is empty"));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite() || !ok(**v)) {
                return Err(format!("grid.{name}: {v} is out of range (need {need})"));
            }
            for (i, v) in values.iter().enumerate() {
                if values[..i].contains(v) {
                    return Err(format!("grid.{name}: {v} is given twice"));
                }
            }
        }
        if self.seeds.is_empty() {
            return Err("grid.seeds is empty".into());
        }
        for (i, s) in self.seeds.iter().enumerate() {
            if self.seeds[..i].contains(s) {
                return Err(format!("grid.seeds: {s} is given twice"));
            }
        }
        if !(self.gamma.is_finite() && self.gamma >= 1.0) {
            return Err(format!("grid.gamma = {}: must be ≥ 1", self.gamma));
        }
        for (i, w) in self.wind.iter().enumerate() {
            w.validate().map_err(|m| format!("grid.{m}"))?;
            if self.wind[..i].contains(w) {
                return Err(format!("grid.wind: {} is given twice", w.label()));
            }
        }
        for (i, c) in self.current.iter().enumerate() {
            c.validate().map_err(|m| format!("grid.{m}"))?;
            if self.current[..i].contains(c) {
                return Err(format!("grid.current: {} is given twice", c.label()));
            }
        }
        for (i, v) in self.variants.iter().enumerate() {
            v.validate()?;
            if self.variants[..i].iter().any(|o| o.name == v.name) {
                return Err(format!("grid.variants: {:?} is given twice", v.name));
            }
        }
        Ok(())
    }
}

/// One sea state of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// The case variant of a grid with variants (`null` = the case as given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// H4% (m).
    pub h4: f64,
    /// Tp (s).
    pub tp: f64,
    /// Heading (deg).
    pub heading: f64,
    /// The wind of a grid with a wind axis (`null` = the case's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindCase>,
    /// The current of a grid with a current axis (`null` = the case's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<CurrentCase>,
}

impl Condition {
    /// A sea-state condition without a wind or current axis.
    pub fn sea(h4: f64, tp: f64, heading: f64) -> Self {
        Self {
            variant: None,
            h4,
            tp,
            heading,
            wind: None,
            current: None,
        }
    }

    /// The condition's folder name under `runs/`: `h4-0.8m_tp-9s_heading-90deg`, after
    /// `variant-NAME_` and followed by `_wind-15ms-270deg` and `_current-0.5ms-270deg` on a grid
    /// with those axes.
    pub fn label(&self) -> String {
        let mut l = self
            .variant
            .as_ref()
            .map_or_else(String::new, |v| format!("variant-{v}_"));
        l += &format!(
            "h4-{}m_tp-{}s_heading-{}deg",
            self.h4, self.tp, self.heading
        );
        if let Some(w) = &self.wind {
            l += &format!("_{}", w.label());
        }
        if let Some(c) = &self.current {
            l += &format!("_{}", c.label());
        }
        l
    }
}

/// One (condition, seed) job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    /// Index into [`Study::conditions`].
    pub condition: usize,
    /// The wave seed.
    pub seed: u64,
}

/// The definition of a study: the case every job runs (its `sea_states` replaced by the job's
/// one) and the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// The case fields of the study file (relative paths resolved from its folder).
    pub case: Case,
    /// The grid.
    pub grid: Grid,
    /// The case of each of `grid.variants`, in order: the study's case fields with the variant's
    /// patch applied, read as a case file in the study file's folder.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub variant_cases: Vec<Case>,
}

/// `--shard I/N`: the I-th (1-based) of N slices of the job list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based slice number, 1 ≤ index ≤ count.
    pub index: usize,
    /// Number of slices, ≥ 1.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s:?}: expected I/N with 1 ≤ I ≤ N (e.g. 2/8)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// True when job number `j` (0-based, in [`Study::jobs`] order) belongs to this shard.
    pub fn holds(&self, j: usize) -> bool {
        j % self.count == self.index - 1
    }
}

impl Study {
    /// Reads a study file; errors name the file (and the line for JSON syntax errors).
    pub fn from_file(path: &Path) -> Result<Self, CaseError> {
        let err = |line: usize, column: usize, message: String| CaseError {
            file: path.to_path_buf(),
            line,
            column,
            message,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| err(0, 0, format!("cannot read: {e}")))?;
        let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            let m = e.to_string();
            let m = m.split(" at line ").next().unwrap_or_default().to_string();
            err(e.line(), e.column(), m)
        })?;
        let serde_json::Value::Object(mut fields) = value else {
            return Err(err(0, 0, "a study file is a JSON object".into()));
        };
        if fields.contains_key("sea_states") {
            return Err(err(
                0,
                0,
                "sea_states: a study takes its sea states from \"grid\" (h4, tp, heading, seeds); \
remove sea_states"
                    .into(),
            ));
        }
        let grid = fields.remove("grid").ok_or_else(|| {
            err(
                0,
                0,
                "missing \"grid\": {\"h4\", \"tp\", \"heading\", \"seeds\"}".into(),
            )
        })?;
        let grid: Grid =
            serde_json::from_value(grid).map_err(|e| err(0, 0, format!("grid: {e}")))?;
        grid.validate().map_err(|m| err(0, 0, m))?;
        let mut variant_cases = Vec::with_capacity(grid.variants.len());
        for v in &grid.variants {
            let mut value = serde_json::Value::Object(fields.clone());
            merge_patch(&mut value, &serde_json::Value::Object(v.case.clone()));
            let case = Case::from_value_at(value, path).map_err(|e| CaseError {
                message: format!("grid.variants[{}]: {}", v.name, e.message),
                ..e
            })?;
            variant_cases.push(case);
        }
        let case = Case::from_value_at(serde_json::Value::Object(fields), path)?;
        for c in std::iter::once(&case).chain(&variant_cases) {
            for (axis, given) in [
                ("wind", !grid.wind.is_empty() && c.wind.is_some()),
                ("current", !grid.current.is_empty() && c.current.is_some()),
            ] {
                if given {
                    return Err(err(
                        0,
                        0,
                        format!(
                            "{axis} is given both in the case fields and as grid.{axis}: keep one"
                        ),
                    ));
                }
            }
        }
        Ok(Self {
            case,
            grid,
            variant_cases,
        })
    }

    /// The conditions, variant outermost, then H4%, Tp, heading, wind and current, each in grid
    /// order.
    pub fn conditions(&self) -> Vec<Condition> {
        let g = &self.grid;
        let variants: Vec<Option<String>> = if g.variants.is_empty() {
            vec![None]
        } else {
            g.variants.iter().map(|v| Some(v.name.clone())).collect()
        };
        let winds: Vec<Option<WindCase>> = if g.wind.is_empty() {
            vec![None]
        } else {
            g.wind.iter().copied().map(Some).collect()
        };
        let currents: Vec<Option<CurrentCase>> = if g.current.is_empty() {
            vec![None]
        } else {
            g.current.iter().copied().map(Some).collect()
        };
        let mut v = Vec::new();
        for variant in &variants {
            for &h4 in &g.h4 {
                for &tp in &g.tp {
                    for &heading in &g.heading {
                        for &wind in &winds {
                            for &current in &currents {
                                v.push(Condition {
                                    variant: variant.clone(),
                                    wind,
                                    current,
                                    ..Condition::sea(h4, tp, heading)
                                });
                            }
                        }
                    }
                }
            }
        }
        v
    }

    /// Every job, condition-major, seeds in grid order.
    pub fn jobs(&self) -> Vec<Job> {
        let n = self.conditions().len();
        (0..n)
            .flat_map(|condition| {
                self.grid
                    .seeds
                    .iter()
                    .map(move |&seed| Job { condition, seed })
            })
            .collect()
    }

    /// The case one job runs: the study's case with the job's one sea state.
    pub fn job_case(&self, job: &Job) -> Case {
        let c = self.conditions().swap_remove(job.condition);
        let mut case = self.variant_case(c.variant.as_deref()).clone();
        case.sea_states = vec![SeaState {
            name: format!("{}_seed-{}", c.label(), job.seed),
            h4: c.h4,
            tp: c.tp,
            gamma: self.grid.gamma,
            heading: c.heading,
            seed: job.seed,
        }];
        if c.wind.is_some() {
            case.wind = c.wind;
        }
        if c.current.is_some() {
            case.current = c.current;
        }
        case.source = None;
        case
    }

    /// The case of the variant named `name` (`None`, or a name not in the grid: the study's own).
    pub fn variant_case(&self, name: Option<&str>) -> &Case {
        name.and_then(|n| self.grid.variants.iter().position(|v| v.name == n))
            .and_then(|i| self.variant_cases.get(i))
            .unwrap_or(&self.case)
    }

    /// The job's folder under `out`: `runs/<condition>/seed-<seed>`.
    pub fn job_dir(&self, out: &Path, job: &Job) -> PathBuf {
        out.join(RUNS_DIR)
            .join(self.conditions()[job.condition].label())
            .join(format!("seed-{}", job.seed))
    }
}

/// How to run a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Child processes at once (≥ 1).
    pub jobs: usize,
    /// Only this slice of the jobs.
    pub shard: Option<Shard>,
    /// The `aqwa-harness` executable each job runs (normally `std::env::current_exe()`).
    pub program: PathBuf,
    /// Show progress (only when stderr is a terminal).
    pub progress: bool,
    /// The command line, recorded in `run_info`.
    pub command_line: Option<Vec<String>>,
    /// The study file, recorded with its SHA-256 in `run_info`.
    pub source: Option<PathBuf>,
    /// Reuse a job's `summary.json` when its folder already holds the same `case.json` (a study
    /// stopped part-way, or a grid extended); otherwise every job runs.
    pub resume: bool,
}

/// The content of `jobs.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobsFile {
    /// The study definition.
    pub study: Study,
    /// The slice this folder ran (`null` = every job).
    pub shard: Option<Shard>,
    /// The jobs' statistics, in job order.
    pub jobs: Vec<JobStats>,
}

/// Runs the study's jobs (or one shard of them) and writes `jobs.json`; without a shard also
/// `study.json` and `report.md`. Returns the study result for an unsharded run.
pub fn run(study: &Study, opts: &StudyOptions) -> anyhow::Result<Option<aggregate::StudyResult>> {
    let started = Instant::now();
    if opts.jobs == 0 {
        bail!("--jobs must be ≥ 1");
    }
    let out = &opts.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    for f in [JOBS_FILE, STUDY_FILE] {
        let p = out.join(f);
        if p.is_file() {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    let conditions = study.conditions();
    let jobs: Vec<Job> = study
        .jobs()
        .into_iter()
        .enumerate()
        .filter(|(j, _)| opts.shard.is_none_or(|s| s.holds(*j)))
        .map(|(_, job)| job)
        .collect();
    let mut reuse = Vec::with_capacity(jobs.len());
    for job in &jobs {
        let dir = study.job_dir(out, job);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let text = serde_json::to_string_pretty(&study.job_case(job))? + "\n";
        let p = dir.join("case.json");
        let summary = dir.join(crate::outputs::SUMMARY);
        let same = std::fs::read_to_string(&p).is_ok_and(|old| old == text);
        reuse.push(opts.resume && same && summary.is_file());
        if !same {
            // A job whose case changed never keeps an older summary.
            if summary.is_file() {
                std::fs::remove_file(&summary)
                    .with_context(|| format!("cannot remove {}", summary.display()))?;
            }
            std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        }
    }
    let progress = Progress::new(opts.progress, &jobs, conditions.len());
    let results: Vec<Mutex<Option<anyhow::Result<JobStats>>>> =
        jobs.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    // Jobs side by side share the cores.
    let workers = opts.jobs.min(jobs.len());
    let threads = crate::threads::share(workers);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= jobs.len() || failed.load(Ordering::SeqCst) {
                        break;
                    }
                    let r = if reuse[i] {
                        aggregate::read_job(
                            &study.job_dir(out, &jobs[i]).join(crate::outputs::SUMMARY),
                            &jobs[i],
                        )
                    } else {
                        run_job(study, &jobs[i], out, &opts.program, threads)
                    };
                    if r.is_err() {
                        failed.store(true, Ordering::SeqCst);
                    }
                    progress.done(&jobs[i]);
                    *results[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                }
            });
        }
    });
    progress.finish();
    let mut stats = Vec::new();
    for (job, r) in jobs.iter().zip(results) {
        match r.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(s)) => stats.push(s),
            Some(Err(e)) => {
                let c = &conditions[job.condition];
                return Err(e.context(format!(
                    "job H4% {} m, Tp {} s, heading {} deg, seed {} failed",
                    c.h4, c.tp, c.heading, job.seed
                )));
            }
            // Not started after another job failed: that failure is reported above.
            None => {}
        }
    }
    let file = JobsFile {
        study: study.clone(),
        shard: opts.shard,
        jobs: stats,
    };
    write_json(&out.join(JOBS_FILE), &file)?;
    if opts.shard.is_some() {
        return Ok(None);
    }
    let info = aggregate::StudyRunInfo {
        harness_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: crate::report::run_info::git_commit().map(str::to_string),
        command_line: opts.command_line.clone(),
        study_file: opts.source.as_deref().map(HashedFile::of).transpose()?,
        jobs: Some(opts.jobs),
        merged_from: Vec::new(),
        wall_seconds: started.elapsed().as_secs_f64(),
    };
    let result = aggregate::study_result(study, &file.jobs, info)?;
    write_outputs(out, &result)?;
    Ok(Some(result))
}

/// Merges the `jobs.json` of shard folders `dirs` (any order) into `out`'s `study.json` and
/// `report.md`: the same `study.json` as an unsharded run, apart from `run_info`. The shards must
/// come from one study definition and together hold every job exactly once.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    command_line: Option<Vec<String>>,
) -> anyhow::Result<aggregate::StudyResult> {
    let started = Instant::now();
    if dirs.is_empty() {
        bail!("study-merge needs at least one folder");
    }
    let mut study: Option<Study> = None;
    let mut all: Vec<JobStats> = Vec::new();
    for d in dirs {
        let p = d.join(JOBS_FILE);
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("cannot read {} (run the study there first)", p.display()))?;
        let f: JobsFile = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a jobs file", p.display()))?;
        match &study {
            None => study = Some(f.study.clone()),
            Some(s) if *s != f.study => bail!(
                "{}: a different study definition from {} (every shard must run the same study file)",
                p.display(),
                dirs[0].join(JOBS_FILE).display()
            ),
            Some(_) => {}
        }
        all.extend(f.jobs);
    }
    let study = study.context("no study")?;
    let jobs = study.jobs();
    let conditions = study.conditions();
    let mut ordered = Vec::with_capacity(jobs.len());
    for job in &jobs {
        let found: Vec<&JobStats> = all
            .iter()
            .filter(|s| s.condition == job.condition && s.seed == job.seed)
            .collect();
        let c = &conditions[job.condition];
        match found.as_slice() {
            [one] => ordered.push((*one).clone()),
            [] => bail!(
                "job H4% {} m, Tp {} s, heading {} deg, seed {} is in none of the folders (a shard \
is missing or failed)",
                c.h4,
                c.tp,
                c.heading,
                job.seed
            ),
            _ => bail!(
                "job H4% {} m, Tp {} s, heading {} deg, seed {} is in more than one folder",
                c.h4,
                c.tp,
                c.heading,
                job.seed
            ),
        }
    }
    if all.len() != jobs.len() {
        bail!("the folders hold jobs that are not in the study's grid");
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let info = aggregate::StudyRunInfo {
        harness_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: crate::report::run_info::git_commit().map(str::to_string),
        command_line,
        study_file: None,
        jobs: None,
        merged_from: dirs.iter().map(|d| d.display().to_string()).collect(),
        wall_seconds: started.elapsed().as_secs_f64(),
    };
    let result = aggregate::study_result(&study, &ordered, info)?;
    write_json(
        &out.join(JOBS_FILE),
        &JobsFile {
            study: study.clone(),
            shard: None,
            jobs: ordered,
        },
    )?;
    write_outputs(out, &result)?;
    Ok(result)
}

/// Writes `study.json`, `report.md` and the report's plots into `out`.
pub fn write_outputs(out: &Path, result: &aggregate::StudyResult) -> anyhow::Result<()> {
    write_json(&out.join(STUDY_FILE), result)?;
    render::write(out, result)
}

/// Writes `value` as pretty JSON with a final newline.
fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("cannot write {}", path.display()))
}

/// Runs one job in its own process (with `threads` threads) and reads its statistics.
fn run_job(
    study: &Study,
    job: &Job,
    out: &Path,
    program: &Path,
    threads: usize,
) -> anyhow::Result<JobStats> {
    let dir = study.job_dir(out, job);
    let log = dir.join("stderr.log");
    let stderr =
        std::fs::File::create(&log).with_context(|| format!("cannot write {}", log.display()))?;
    let status = Command::new(program)
        .arg("run")
        .arg(dir.join("case.json"))
        .arg("--out")
        .arg(&dir)
        .arg("--no-series")
        .arg("--threads")
        .arg(threads.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .status()
        .with_context(|| format!("cannot start {}", program.display()))?;
    if !status.success() {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        let tail: Vec<&str> = text.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        bail!(
            "{} run {} exited with {status}: {}",
            program.display(),
            dir.join("case.json").display(),
            tail.join(" | ")
        );
    }
    aggregate::read_job(&dir.join(crate::outputs::SUMMARY), job)
}

/// The study's progress line on a terminal: jobs and conditions done, estimated time left.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// Jobs left per condition (of this run's jobs), and conditions done.
    left: Mutex<(Vec<usize>, usize)>,
    conditions: usize,
}

impl Progress {
    fn new(enabled: bool, jobs: &[Job], n_conditions: usize) -> Self {
        let mut left = vec![0; n_conditions];
        for j in jobs {
            left[j.condition] += 1;
        }
        let conditions = left.iter().filter(|n| **n > 0).count();
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(jobs.len() as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} jobs, {msg}, {elapsed} elapsed, about {eta} left",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_message(format!("0/{conditions} conditions done"));
            b
        });
        Self {
            bar,
            left: Mutex::new((left, 0)),
            conditions,
        }
    }

    fn done(&self, job: &Job) {
        let mut g = self.left.lock().unwrap_or_else(|e| e.into_inner());
        g.0[job.condition] -= 1;
        if g.0[job.condition] == 0 {
            g.1 += 1;
        }
        if let Some(b) = &self.bar {
            b.set_message(format!("{}/{} conditions done", g.1, self.conditions));
            b.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study_text(extra: &str) -> String {
        format!(
            r#"{{"duration": 60, "transient": 10, "modes": ["conventional", "active"], {extra}
"grid": {{"h4": [0.8, 1.8], "tp": [9, 11], "heading": [90], "seeds": [1, 2, 3]}}}}"#
        )
    }

    fn write_study(tag: &str, text: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("aqwa-study-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("study.json");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn grid_gives_conditions_and_jobs_in_order() {
        let p = write_study("order", &study_text(""));
        let s = Study::from_file(&p).unwrap();
        let c = s.conditions();
        assert_eq!(c.len(), 4);
        assert_eq!((c[1].h4, c[1].tp, c[2].h4), (0.8, 11.0, 1.8));
        let jobs = s.jobs();
        assert_eq!(jobs.len(), 12);
        assert_eq!((jobs[4].condition, jobs[4].seed), (1, 2));
        let case = s.job_case(&jobs[4]);
        assert_eq!(case.sea_states.len(), 1);
        let sea = &case.sea_states[0];
        assert_eq!(
            (sea.h4, sea.tp, sea.heading, sea.seed, sea.gamma),
            (0.8, 11.0, 90.0, 2, 3.3)
        );
        assert_eq!(sea.name, "h4-0.8m_tp-11s_heading-90deg_seed-2");
        assert_eq!(case.duration, 60.0);
        // The job case round-trips through the child's case file.
        let text = serde_json::to_string(&case).unwrap();
        assert_eq!(Case::from_json(&text, Path::new("j")).unwrap(), case);
        let _ = std::fs::remove_dir_all(p.parent().unwrap());
    }

    #[test]
    fn shards_cover_every_job_once() {
        for n in 1..5 {
            for j in 0..13 {
                let holders = (1..=n)
                    .filter(|&i| Shard { index: i, count: n }.holds(j))
                    .count();
                assert_eq!(holders, 1, "job {j} of {n} shards");
            }
        }
        assert_eq!("2/3".parse::<Shard>(), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_study_files_name_the_file_and_cause() {
        let p = write_study("bad", &study_text("\"sea_states\": [],"));
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(e.contains("study.json") && e.contains("sea_states"), "{e}");
        std::fs::write(
            &p,
            r#"{"grid": {"h4": [0.8], "tp": [9], "heading": [90], "seeds": []}}"#,
        )
        .unwrap();
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(e.contains("grid.seeds is empty"), "{e}");
        std::fs::write(
            &p,
            r#"{"grid": {"h4": [0.8, 0.8], "tp": [9], "heading": [90], "seeds": [1]}}"#,
        )
        .unwrap();
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(e.contains("grid.h4: 0.8 is given twice"), "{e}");
        std::fs::write(
            &p,
            r#"{"duraton": 5, "grid": {"h4": [0.8], "tp": [9], "heading": [90], "seeds": [1]}}"#,
        )
        .unwrap();
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(e.contains("duraton"), "{e}");
        std::fs::write(&p, "{\n  \"grid\": \n}").unwrap();
        let e = Study::from_file(&p).unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        std::fs::write(&p, r#"{"duration": 5}"#).unwrap();
        let e = Study::from_file(&p).unwrap_err().to_string();
        assert!(e.contains("missing \"grid\""), "{e}");
        let _ = std::fs::remove_dir_all(p.parent().unwrap());
    }

    #[test]
    fn the_shipped_paper_study_is_the_issue_grid() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/paper_study.json");
        let s = Study::from_file(&p).unwrap();
        assert_eq!(s.grid.h4, [0.8, 1.8]);
        assert_eq!(s.grid.tp, [6.2, 7.0, 9.0, 11.0]);
        assert_eq!(s.grid.heading, [90.0, 45.0, 135.0]);
        assert!(s.grid.seeds.len() >= 5);
        assert_eq!(s.case.duration, 10800.0);
        use crate::case::Mode;
        assert_eq!(
            s.case.modes,
            [Mode::Conventional, Mode::Passive, Mode::Active]
        );
        // The paper's two-unit berth, as the default case.
        let d = Case::default_case();
        assert_eq!(
            (&s.case.plugin.active_config, &s.case.plugin.passive_config),
            (&d.plugin.active_config, &d.plugin.passive_config)
        );
    }

    #[test]
    fn merge_patch_follows_rfc_7386() {
        // RFC 7386 appendix A, a few of its cases.
        let case = |t: &str, p: &str, r: &str| {
            let mut v: serde_json::Value = serde_json::from_str(t).unwrap();
            merge_patch(&mut v, &serde_json::from_str(p).unwrap());
            assert_eq!(
                v,
                serde_json::from_str::<serde_json::Value>(r).unwrap(),
                "{t} + {p}"
            );
        };
        case(r#"{"a":"b"}"#, r#"{"a":"c"}"#, r#"{"a":"c"}"#);
        case(r#"{"a":"b"}"#, r#"{"b":"c"}"#, r#"{"a":"b","b":"c"}"#);
        case(r#"{"a":"b"}"#, r#"{"a":null}"#, r#"{}"#);
        case(r#"{"a":["b"]}"#, r#"{"a":"c"}"#, r#"{"a":"c"}"#);
        case(
            r#"{"a":{"b":"c"}}"#,
            r#"{"a":{"b":"d","c":null}}"#,
            r#"{"a":{"b":"d"}}"#,
        );
        case(r#"{"a":[{"b":"c"}]}"#, r#"{"a":[1]}"#, r#"{"a":[1]}"#);
        case(r#"{"e":null}"#, r#"{"a":1}"#, r#"{"e":null,"a":1}"#);
        case(r#"[1,2]"#, r#"{"a":"b","c":null}"#, r#"{"a":"b"}"#);
    }

    #[test]
    fn variants_are_the_outermost_axis() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/sensitivity.json");
        let s = Study::from_file(&p).unwrap();
        let names: Vec<&str> = s.grid.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "lines16",
                "lines10",
                "lines20",
                "tails16",
                "cone_fenders",
                "depth25"
            ]
        );
        let c = s.conditions();
        let per_variant = s.grid.h4.len() * s.grid.tp.len() * s.grid.heading.len();
        assert_eq!(c.len(), 6 * per_variant);
        assert_eq!(c[0].variant.as_deref(), Some("lines16"));
        assert_eq!(c[per_variant].variant.as_deref(), Some("lines10"));
        assert_eq!(
            c[per_variant].label(),
            "variant-lines10_h4-0.8m_tp-6.2s_heading-90deg"
        );
        let labels: std::collections::BTreeSet<String> = c.iter().map(|c| c.label()).collect();
        assert_eq!(labels.len(), c.len());
        // Each job runs its variant's case: the line count, the tails, the fender curve, the
        // depth of the database.
        let job = |variant: usize| {
            s.job_case(&Job {
                condition: variant * per_variant,
                seed: 1,
            })
        };
        let count = |k: usize| job(k).moorings.lines().len();
        assert_eq!([count(0), count(1), count(2), count(3)], [16, 10, 20, 16]);
        assert!(job(0).moorings.lines().iter().all(|l| l.tail.is_none()));
        assert!(job(3).moorings.lines().iter().all(|l| l.tail.is_some()));
        assert_eq!(
            job(4).moorings.fenders()[0].curve,
            crate::moorings::CONE_SHAPE_FENDER_CURVE.to_vec()
        );
        assert_eq!(job(0).hydro, None);
        let deep = job(5).hydro.unwrap();
        assert_eq!(deep.water_depth_m, Some(25.0));
        // the variant's relative database path resolves from the study file's folder
        assert!(deep.wamit.unwrap().is_absolute());
        assert_eq!(job(5).vessel.roll_period_s, Some(14.92));
        // every variant shares the study's name, record and modes
        for k in 0..6 {
            let j = job(k);
            assert_eq!(
                (j.duration, j.transient),
                (s.case.duration, s.case.transient)
            );
            assert_eq!(j.modes, s.case.modes);
        }
        // a study without variants serialises its conditions as before (no variant key)
        let plain = serde_json::to_value(Condition::sea(0.8, 9.0, 90.0)).unwrap();
        assert!(!plain.as_object().unwrap().contains_key("variant"));
    }

    #[test]
    fn bad_variants_name_the_variant_and_cause() {
        let grid = |variants: &str| {
            study_text("").replace(
                "\"grid\": {",
                &format!("\"grid\": {{\"variants\": {variants}, "),
            )
        };
        for (name, variants, expect) in [
            (
                "v_shared",
                r#"[{"name": "a", "description": "", "case": {"duration": 60}}]"#,
                "grid.variants[a]: duration is shared by every variant",
            ),
            (
                "v_twice",
                r#"[{"name": "a", "description": "", "case": {}}, {"name": "a", "description": "", "case": {}}]"#,
                "grid.variants: \"a\" is given twice",
            ),
            (
                "v_name",
                r#"[{"name": "a b", "description": "", "case": {}}]"#,
                "must be non-empty letters",
            ),
            (
                "v_bad_case",
                r#"[{"name": "few", "description": "", "case": {"moorings": {"pattern": {"head": 0, "breast": 1, "spring": 1}}}}]"#,
                "grid.variants[few]: moorings.pattern 0:1:1: every group needs at least one line",
            ),
            (
                "v_both",
                r#"[{"name": "both", "description": "", "case": {"moorings": {"tails": {}, "lines": []}}}]"#,
                "grid.variants[both]: moorings.pattern/tails shapes the default lines",
            ),
        ] {
            let f = write_study(name, &grid(variants));
            let e = Study::from_file(&f).unwrap_err().to_string();
            assert!(e.contains(expect), "{name}: {e}");
            assert!(e.contains(&f.display().to_string()), "{name}: {e}");
            let _ = std::fs::remove_dir_all(f.parent().unwrap());
        }
    }

    #[test]
    fn wind_and_current_lists_are_grid_axes() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/paper_wind_current.json");
        let s = Study::from_file(&p).unwrap();
        let c = s.conditions();
        // h4 (2) × tp (2) × heading (1) × wind (2) × current (2), current innermost
        assert_eq!(c.len(), 2 * 2 * 2 * 2);
        assert_eq!(s.jobs().len(), c.len() * 3);
        assert_eq!(c[0].wind.unwrap().speed, 0.0);
        assert_eq!(c[1].current.unwrap().speed, 0.5);
        assert_eq!(c[2].wind.unwrap().speed, 15.0);
        assert_eq!(
            c[3].label(),
            "h4-0.8m_tp-6.2s_heading-90deg_wind-15ms-270deg-npd_current-0.5ms-270deg"
        );
        let labels: std::collections::BTreeSet<String> = c.iter().map(|c| c.label()).collect();
        assert_eq!(labels.len(), c.len());
        // the job's case carries its condition's wind and current
        let jc = s.job_case(&Job {
            condition: 3,
            seed: 2,
        });
        assert_eq!(jc.wind, c[3].wind);
        assert_eq!(jc.current, c[3].current);
        assert_eq!(jc.sea_states[0].seed, 2);
        // a grid without the axes serialises as before (no wind/current keys)
        let plain = serde_json::to_value(Condition::sea(0.8, 9.0, 90.0)).unwrap();
        assert_eq!(plain.as_object().unwrap().len(), 3);
        // both in the case fields and in the grid: refused
        let text = study_text(r#""wind": {"speed": 5.0, "direction": 90.0},"#).replace(
            "\"grid\": {",
            "\"grid\": {\"wind\": [{\"speed\": 5.0, \"direction\": 90.0}], ",
        );
        let f = write_study("wind_twice", &text);
        let e = Study::from_file(&f).unwrap_err().to_string();
        assert!(
            e.contains("both in the case fields and as grid.wind"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(f.parent().unwrap());
    }
}
