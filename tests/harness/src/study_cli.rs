//! The `study`, `study-merge` and `study-report` subcommands (exit status as `run`'s: 0 success,
//! 2 usage error or bad study file, 1 any other error, e.g. a failed job or a stale report).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aqwa_harness::study::{self, Shard, Study, StudyOptions};

use super::{Command, report};

/// Runs a study subcommand.
pub fn main(command: Command) -> ExitCode {
    let r = match command {
        Command::Study {
            study,
            out,
            jobs,
            shard,
            resume,
        } => run_study(&study, out, jobs, shard, resume),
        Command::StudyMerge { dirs, out } => {
            study::merge(&dirs, &out, Some(std::env::args().collect())).map(|_| {
                println!("study.json and report.md in {}", out.display());
                ExitCode::SUCCESS
            })
        }
        Command::StudyReport {
            study_json,
            out,
            check,
        } => study_report(&study_json, out, check),
        Command::Run { .. } | Command::Hydro { .. } => {
            unreachable!("run and hydro are handled by main")
        }
    };
    r.unwrap_or_else(|e| {
        report(format_args!("error: {e:#}"));
        ExitCode::FAILURE
    })
}

fn run_study(
    file: &Path,
    out: PathBuf,
    jobs: Option<u32>,
    shard: Option<Shard>,
    resume: bool,
) -> anyhow::Result<ExitCode> {
    let s = match Study::from_file(file) {
        Ok(s) => s,
        Err(e) => {
            report(format_args!("error: {e}"));
            return Ok(ExitCode::from(2));
        }
    };
    let jobs = match jobs {
        Some(n) => n as usize,
        None => aqwa_harness::threads::machine_cores(),
    };
    let opts = StudyOptions {
        out: out.clone(),
        jobs,
        shard,
        program: std::env::current_exe()?,
        progress: true,
        command_line: Some(std::env::args().collect()),
        source: Some(file.to_path_buf()),
        resume,
    };
    study::run(&s, &opts)?;
    match shard {
        Some(sh) => println!(
            "shard {}/{}: jobs.json in {} (merge with study-merge)",
            sh.index,
            sh.count,
            out.display()
        ),
        None => println!("study.json and report.md in {}", out.display()),
    }
    Ok(ExitCode::SUCCESS)
}

fn study_report(study_json: &Path, out: Option<PathBuf>, check: bool) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(study_json)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", study_json.display()))?;
    if study::reproduction::is_manifest(&text) {
        return reproduction_report(study_json, out, check);
    }
    let result: study::aggregate::StudyResult = serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: not a study.json: {e}", study_json.display()))?;
    let dir = out.unwrap_or_else(|| study_json.parent().map(PathBuf::from).unwrap_or_default());
    if check {
        let stale = study::render::check(&dir, &result)?;
        if !stale.is_empty() {
            report(format_args!(
                "error: {} differ from a fresh render of {} (rerun without --check)",
                stale.join(", "),
                study_json.display()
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

/// `study-report MANIFEST.json`: the claim-by-claim reproduction report (`--out` names the file).
fn reproduction_report(
    manifest: &Path,
    out: Option<PathBuf>,
    check: bool,
) -> anyhow::Result<ExitCode> {
    let mut r = study::reproduction::Reproduction::load(manifest)?;
    if let Some(out) = out {
        r.report_path = out;
    }
    if study::reproduction::write_or_check(&r, check)? {
        let what = if check { "up to date" } else { "written" };
        println!("{} {what}", r.report_path.display());
        Ok(ExitCode::SUCCESS)
    } else {
        report(format_args!(
            "error: {} differs from a fresh render of {} (rerun without --check)",
            r.report_path.display(),
            manifest.display()
        ));
        Ok(ExitCode::FAILURE)
    }
}
