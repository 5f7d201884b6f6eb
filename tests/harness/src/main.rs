//! `aqwa-harness` command line: `aqwa-harness run [CASE.json] [--out DIR] [--duration SECONDS]
//! [--transient SECONDS] [--modes LIST] [--sea-state INDEX] [--plugin PATH | --via-server]`;
//! `aqwa-harness study STUDY.json [--out DIR] [--jobs N] [--shard I/N]`,
//! `aqwa-harness study-merge DIR... --out DIR`, `aqwa-harness study-report STUDY_JSON [--check]`;
//! `aqwa-harness hydro inspect FILE.AH1 [--json]`, `aqwa-harness hydro export --format ah1
//! [--out FILE]`.
//!
//! Exit status: 0 success, 2 usage error (bad option value, bad case file, an option that does not
//! fit the case), 1 any other error. A closed stdout (`aqwa-harness run | head`) ends the printing
//! quietly; the run's files are complete by then.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use aqwa_harness::case::{Case, Mode, parse_modes};
use aqwa_harness::run::{RunOptions, UsageError, run_case};
use clap::{CommandFactory, Parser, Subcommand};

/// AQWA stand-in: drives a USER_FORCE library with a Cummins model of a berthed LNG carrier.
#[derive(Parser, Debug)]
#[command(name = "aqwa-harness", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case (or the built-in default) and compare the mooring modes.
    Run {
        /// CASE.json; without it, the built-in default (seed paper's LNG carrier, beam seas,
        /// H4% = 0.8 m and 1.8 m, Tp = 9 s, gamma = 3.3, all four modes).
        case: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Simulated duration per sea state and mode (s, > 0); overrides the case. Must exceed
        /// the transient.
        #[arg(long, value_name = "SECONDS", value_parser = positive_seconds, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Start-up time skipped by the statistics (s, ≥ 0); overrides the case.
        #[arg(long, value_name = "SECONDS", value_parser = non_negative_seconds, allow_negative_numbers = true)]
        transient: Option<f64>,
        /// Comma-separated modes from free,conventional,vented,passive,active.
        #[arg(long, value_name = "LIST", value_parser = parse_mode_list)]
        modes: Option<ModeList>,
        /// Only this sea state (0-based index into the case's sea_states).
        #[arg(long, value_name = "INDEX", allow_negative_numbers = true)]
        sea_state: Option<usize>,
        /// USER_FORCE library to load instead of ours (a relative path is from the current
        /// directory).
        #[arg(long, value_name = "PATH")]
        plugin: Option<PathBuf>,
        /// Reach our plugin as AQWA reaches an external-force server (OPTIONS SUFC): each plugin
        /// run starts its own `fuzzymoor serve` (found beside this program) and talks to it over
        /// loopback.
        #[arg(long, conflicts_with = "plugin")]
        via_server: bool,
        /// Write summary.json and the plugin logs only, no time series (a study's jobs).
        #[arg(long, hide = true)]
        no_series: bool,
        /// Threads per run (≥ 1; default: the machine's cores): the wave-load synthesis, and
        /// with two or more the radiation-memory history beside the plugin's STAGE 1 call.
        /// The results are the same with any number.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        threads: Option<u32>,
    },
    /// Run a study: every (condition, seed) of the grid, each job in its own process.
    Study {
        /// STUDY.json: a case file without sea_states, plus "grid": {"h4", "tp", "heading",
        /// "seeds"}.
        study: PathBuf,
        /// Output folder: study.json, report.md and its plots, jobs.json, runs/ (one folder per
        /// job).
        #[arg(long, default_value = "study")]
        out: PathBuf,
        /// Jobs run at once, each in its own process (default: the number of cores).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        jobs: Option<u32>,
        /// Run only the I-th of N slices of the jobs (1-based, for cluster job arrays); writes
        /// jobs.json only, for `study-merge`.
        #[arg(long, value_name = "I/N")]
        shard: Option<aqwa_harness::study::Shard>,
        /// Reuse the summary.json of every job whose folder already holds the same case.json (a
        /// study stopped part-way); the other jobs run.
        #[arg(long)]
        resume: bool,
    },
    /// Merge the folders of `study --shard` runs into one study.json and report.md.
    StudyMerge {
        /// The shard folders (each holds the jobs.json of a `study --shard` run).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for study.json and report.md.
        #[arg(long)]
        out: PathBuf,
    },
    /// Render report.md and its plots from a study.json, or the paper-reproduction report from a
    /// manifest naming several (or check that they are up to date).
    StudyReport {
        /// A study.json written by `study` or `study-merge`, or a reproduction manifest
        /// (`docs/studies/reproduction.json`).
        study_json: PathBuf,
        /// Folder for report.md and its plots (default: the study.json's folder); for a
        /// manifest, the report file (default: the manifest's `report`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write nothing; exit with 1 when report.md or a plot differs from a fresh render.
        #[arg(long)]
        check: bool,
    },
    /// Hydrodynamic databases: inspect an AQWA `.AH1`, export the built-in one.
    Hydro {
        #[command(subcommand)]
        action: HydroAction,
    },
}

/// `aqwa-harness hydro …`.
#[derive(Subcommand, Debug)]
enum HydroAction {
    /// Read an AQWA-LINE `.AH1` file and print what it holds (exit 2 when it is malformed).
    Inspect {
        /// The `.AH1` file.
        file: PathBuf,
        /// Print the whole database as one JSON document (numbers as written in the file).
        #[arg(long)]
        json: bool,
    },
    /// Write the built-in LNG carrier database in another format.
    Export {
        /// Output format (only `ah1`, AQWA-LINE's ASCII database).
        #[arg(long, value_parser = ["ah1"])]
        format: String,
        /// Output file; without it, stdout. An existing file is not overwritten.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
}

mod study_cli;

/// The value of `--modes`.
#[derive(Debug, Clone)]
struct ModeList(Vec<Mode>);

fn parse_mode_list(s: &str) -> Result<ModeList, String> {
    parse_modes(s).map(ModeList)
}

/// A finite number of seconds.
fn seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of seconds"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{s:?} is not a finite number of seconds"))
    }
}

/// `--duration`: seconds > 0.
fn positive_seconds(s: &str) -> Result<f64, String> {
    let v = seconds(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} s: must be > 0"))
    }
}

/// `--transient`: seconds ≥ 0.
fn non_negative_seconds(s: &str) -> Result<f64, String> {
    let v = seconds(s)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} s: must be ≥ 0"))
    }
}

/// Prints a usage error the way clap prints its own (with the usage line) and exits with 2.
fn usage_error(message: &str) -> ! {
    Cli::command()
        .error(clap::error::ErrorKind::ValueValidation, message)
        .exit()
}

/// Writes to stderr, ignoring a failure (there is nowhere left to report it).
fn report(message: std::fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{message}");
}

/// `aqwa-harness hydro inspect|export`: exit 0, or 2 with `error: FILE:LINE: cause` on stderr.
fn hydro(action: HydroAction) -> ExitCode {
    let result = match action {
        HydroAction::Inspect { file, json } => aqwa_harness::hydro::command::inspect(&file, json),
        HydroAction::Export { out, .. } => aqwa_harness::hydro::command::export_ah1(out.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            report(format_args!("error: {e}"));
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = match cli.command {
        Command::Hydro { action } => return hydro(action),
        other => other,
    };
    let Command::Run {
        case,
        out,
        duration,
        transient,
        modes,
        sea_state,
        plugin,
        via_server,
        no_series,
        threads,
    } = command
    else {
        return study_cli::main(command);
    };
    if let Some(n) = threads {
        aqwa_harness::threads::set(n as usize);
    }
    let plugin = match (via_server, plugin) {
        (true, _) => match aqwa_harness::server_client::default_server() {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("error: {e:#}");
                return ExitCode::FAILURE;
            }
        },
        (false, p) => p,
    };
    let case = match &case {
        Some(p) => match Case::from_file(p) {
            Ok(c) => c,
            Err(e) => {
                report(format_args!("error: {e}"));
                return ExitCode::from(2);
            }
        },
        None => Case::default_case(),
    };
    let opts = RunOptions {
        out: out.clone(),
        duration,
        transient,
        modes: modes.map(|m| m.0),
        sea_state,
        plugin,
        progress: true,
        no_files: false,
        no_series,
        command_line: Some(std::env::args().collect()),
    };
    if let Err(e) = opts.apply(&case) {
        usage_error(&e.0);
    }
    match run_case(&case, &opts) {
        Ok(r) => {
            // `| head` closes stdout early: stop printing, the files are written.
            let mut stdout = std::io::stdout().lock();
            let _ = write!(stdout, "{}", r.table)
                .and_then(|()| writeln!(stdout, "outputs in {}", out.display()))
                .and_then(|()| stdout.flush());
            ExitCode::SUCCESS
        }
        Err(e) if e.downcast_ref::<UsageError>().is_some() => usage_error(&format!("{e:#}")),
        Err(e) => {
            report(format_args!("error: {e:#}"));
            ExitCode::FAILURE
        }
    }
}
