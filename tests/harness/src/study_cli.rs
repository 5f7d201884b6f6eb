//! The `study`, `study-merge` and `study-report` subcommands (exit status as `run`'s: 0 success,
//! 2 usage error or bad study file, 1 any other error, e.g. a failed job or a stale report).

use std::path::PathBuf;
use std::process::ExitCode;

use aqwa_harness::study::{self, Shard, Study, StudyOptions};
use clap::Args;

use super::{Command, report};

/// `aqwa-harness study STUDY.json [--out DIR] [--jobs N] [--shard I/N]`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// STUDY.json: a case file without sea_states, plus "grid": {"h4", "tp", "heading", "seeds"}.
    study: PathBuf,
    /// Output folder: study.json, report.md and its plots, jobs.json, runs/ (one folder per job).
    #[arg(long, default_value = "study")]
    out: PathBuf,
    /// Jobs run at once, each in its own process (default: the number of cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    jobs: Option<u32>,
    /// Run only the I-th of N slices of the jobs (1-based; for cluster job arrays); writes
    /// jobs.json only, for `study-merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
}

/// `aqwa-harness study-merge DIR... --out DIR`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard folders (each holds the jobs.json of a `study --shard` run).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder for study.json and report.md.
    #[arg(long)]
    out: PathBuf,
}

/// `aqwa-harness study-report STUDY_JSON [--out DIR] [--check]`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A study.json written by `study` or `study-merge`.
    study_json: PathBuf,
    /// Folder for report.md and its plots (default: the study.json's folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write nothing; exit with 1 when report.md or a plot differs from a fresh render.
    #[arg(long)]
    check: bool,
}

/// Runs a study subcommand.
pub fn main(command: Command) -> ExitCode {
    let r = match command {
        Command::Study(a) => run_study(a),
        Command::StudyMerge(a) => study::merge(&a.dirs, &a.out, Some(std::env::args().collect()))
            .map(|_| {
                println!("study.json and report.md in {}", a.out.display());
                ExitCode::SUCCESS
            }),
        Command::StudyReport(a) => study_report(a),
        Command::Run { .. } => unreachable!("run is handled by main"),
    };
    r.unwrap_or_else(|e| {
        report(format_args!("error: {e:#}"));
        ExitCode::FAILURE
    })
}

fn run_study(a: StudyArgs) -> anyhow::Result<ExitCode> {
    let s = match Study::from_file(&a.study) {
        Ok(s) => s,
        Err(e) => {
            report(format_args!("error: {e}"));
            return Ok(ExitCode::from(2));
        }
    };
    let jobs = match a.jobs {
        Some(n) => n as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let opts = StudyOptions {
        out: a.out.clone(),
        jobs,
        shard: a.shard,
        program: std::env::current_exe()?,
        progress: true,
        command_line: Some(std::env::args().collect()),
        source: Some(a.study.clone()),
    };
    study::run(&s, &opts)?;
    match a.shard {
        Some(sh) => println!(
            "shard {}/{}: jobs.json in {} (merge with study-merge)",
            sh.index,
            sh.count,
            a.out.display()
        ),
        None => println!("study.json and report.md in {}", a.out.display()),
    }
    Ok(ExitCode::SUCCESS)
}

fn study_report(a: ReportArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&a.study_json)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", a.study_json.display()))?;
    let result: study::aggregate::StudyResult = serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: not a study.json: {e}", a.study_json.display()))?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| a.study_json.parent().map(PathBuf::from).unwrap_or_default());
    if a.check {
        let stale = study::render::check(&dir, &result)?;
        if !stale.is_empty() {
            report(format_args!(
                "error: {} differ from a fresh render of {} (rerun without --check)",
                stale.join(", "),
                a.study_json.display()
            ));
            return Ok(ExitCode::FAILURE);
        }
        println!("report up to date in {}", dir.display());
    } else {
        std::fs::create_dir_all(&dir)?;
        study::render::write(&dir, &result)?;
        println!("report.md in {}", dir.display());
    }
    Ok(ExitCode::SUCCESS)
}
