//! `fuzzymoor`: the plugin's command-line tool.
//!
//! ```text
//! fuzzymoor serve [--config PATH] [--host ADDR] [--port N] [--details-file PATH]
//!                 [--max-connections N] [--log-dir DIR] [--read-timeout SECONDS]
//! fuzzymoor validate [CONFIG] [--dat FILE.DAT] [--structure N]
//! ```
//!
//! `validate` runs every check of MODE 0 without AQWA and lists every problem: exit 0 when
//! valid, 1 with problems, 2 for a bad command line.
//!
//! `serve` is AQWA's external-force server (`OPTIONS SUFC` in Deck 0): every AQWA run that
//! connects gets its own mooring plugin, answering each call as the `USER_FORCE` DLL does.
//! Exit status: 0 after a clean stop (SIGINT, SIGTERM, Ctrl+C / Ctrl+Break, or
//! `--max-connections` reached); 1 when the server cannot start; 2 for a bad command line.

use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use user_force64::aqwa::server::{DETAILS_FILE_NAME, ServeOptions, Server};
use user_force64::aqwa::validate::Options;
use user_force64::mooring::config::ConfigSearch;

/// The fuzzymoor active-mooring plugin's tool.
#[derive(Debug, Parser)]
#[command(name = "fuzzymoor", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// AQWA's external-force server (Deck 0 `OPTIONS SUFC`): one mooring run per connection.
    ///
    /// Writes the details file AQWA reads (HOST:PORT) once it listens, serves AQWA runs
    /// concurrently, each with its own plugin state and log files, and logs every event to
    /// DIR/fuzzymoor-serve.log. Stops cleanly on SIGINT/SIGTERM (Ctrl+C / Ctrl+Break).
    Serve(ServeArgs),
    /// Check a configuration (and an AQWA deck) as MODE 0 would, without AQWA.
    ///
    /// Reports the configuration search in the DLL's order, every problem of the JSON file,
    /// the .fis binding, the IUFC/RUFC records and Deck 0 options of the deck, the effective
    /// configuration with one table per platform, and the log files the run will write; then
    /// runs MODE 0 itself (logs to a temporary folder). Exit 0 valid, 1 problems, 2 bad
    /// command line.
    Validate(ValidateArgs),
}

#[derive(Debug, Args)]
struct ValidateArgs {
    /// The configuration to check [default: the file the DLL would find, the deck's folder
    /// standing for AQWA's working folder]
    #[arg(value_name = "CONFIG")]
    config: Option<PathBuf>,
    /// The AQWA input deck of the run: its Deck 0 OPTIONS (FDLL/SUFC), structures and COGs,
    /// IUFC/RUFC records and time step are checked and used
    #[arg(long, value_name = "FILE.DAT")]
    dat: Option<PathBuf>,
    /// NSTRUC, the number of structures, when no deck gives it [default: the highest
    /// structure the platforms name]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100))]
    structure: Option<u64>,
}

fn validate(a: ValidateArgs) -> ExitCode {
    for (what, p) in [("CONFIG", &a.config), ("--dat", &a.dat)] {
        if let Some(p) = p
            && !p.exists()
        {
            eprintln!(
                "fuzzymoor validate: error: {what} {} does not exist",
                p.display()
            );
            return ExitCode::from(2);
        }
    }
    let library_dir = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(std::path::Path::to_path_buf));
    let options = Options {
        config: a.config,
        dat: a.dat,
        structures: a.structure.and_then(|n| usize::try_from(n).ok()),
        search: ConfigSearch::from_process(library_dir),
        controls: None,
    };
    let report = user_force64::aqwa::validate::validate(&options);
    print!("{}", report.text);
    if report.errors.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

#[derive(Debug, Args)]
struct ServeArgs {
    /// The configuration of every run, read again at each MODE 0 [default: found by the DLL's
    /// rules, the handshake's input file standing for the .DAT]
    #[arg(long, value_name = "PATH")]
    config: Option<PathBuf>,
    /// The one address to bind (0.0.0.0 when AQWA runs on another machine)
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    host: IpAddr,
    /// TCP port; 0 lets the system choose a free one
    #[arg(long, value_name = "N", default_value_t = 0)]
    port: u16,
    /// Where to write the HOST:PORT file AQWA reads (put it in the .DAT's folder)
    #[arg(long, value_name = "PATH", default_value = DETAILS_FILE_NAME)]
    details_file: PathBuf,
    /// Accept N connections, then exit once they have ended [default: unlimited]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    max_connections: Option<u64>,
    /// Folder of the serve log and of every run's logs (created if missing; overrides log.dir
    /// and FUZZYMOOR_LOG_DIR) [default: FUZZYMOOR_LOG_DIR, else the serve log in the current
    /// folder and run logs where the configuration says]
    #[arg(long, value_name = "DIR")]
    log_dir: Option<PathBuf>,
    /// Drop a connection that sends nothing for this long
    #[arg(long, value_name = "SECONDS", default_value_t = 3600.0, value_parser = positive_seconds)]
    read_timeout: f64,
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v < 1.0e9 => Ok(v),
        _ => Err(format!("'{s}' is not a positive number of seconds")),
    }
}

/// Set by the signal handler.
static STOP: AtomicBool = AtomicBool::new(false);

fn fail(code: u8, cause: impl std::fmt::Display) -> ExitCode {
    eprintln!("fuzzymoor serve: error: {cause}");
    ExitCode::from(code)
}

fn serve(a: ServeArgs) -> ExitCode {
    if let Some(c) = &a.config
        && !c.is_file()
    {
        return fail(2, format_args!("--config {} does not exist", c.display()));
    }
    let options = ServeOptions {
        config: a.config,
        host: a.host,
        port: a.port,
        details_file: a.details_file,
        max_connections: a.max_connections,
        log_dir: a.log_dir,
        read_timeout: Duration::from_secs_f64(a.read_timeout),
        echo_stderr: true,
    };
    if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst)) {
        return fail(1, format_args!("cannot install the signal handler: {e}"));
    }
    match Server::start(options) {
        Ok(server) => {
            server.run(&STOP);
            ExitCode::SUCCESS
        }
        Err(e) => fail(1, e),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            let text = e.render().to_string();
            let cause = text.lines().next().unwrap_or("bad command line");
            let cause = cause.strip_prefix("error: ").unwrap_or(cause);
            let sub = if std::env::args().nth(1).as_deref() == Some("validate") {
                "validate"
            } else {
                "serve"
            };
            eprintln!("fuzzymoor {sub}: error: {cause}");
            eprintln!("Try 'fuzzymoor {sub} --help'.");
            return ExitCode::from(2);
        }
    };
    match cli.command {
        Command::Serve(a) => serve(a),
        Command::Validate(a) => validate(a),
    }
}
