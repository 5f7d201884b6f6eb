//! `fis`: MATLAB's `evalfis` (and `plotmf`, `gensurf`, `showrule`) on the command line.
//!
//! ```text
//! fis eval  MODEL.fis INPUTS.csv [--points N] [--trace] [--delimiter D] [--header]
//!           [--columns NAME,...] [--with-inputs] [--output-header] [--decimals N]
//! fis check MODEL.fis
//! fis plot  MODEL.fis [--out DIR] [--inputs I,J] [--points N]
//! fis bench MODEL.fis INPUTS.csv [--repeat N] [--points N]
//! ```
//!
//! Exit status: 0 success, 1 error in a model, data file or evaluation (message on stderr naming
//! file, line and cause), 2 usage error. See `fis --help` and `fis COMMAND --help`.

mod args;
mod bench;
mod check;
mod csv;
mod eval;
mod model;
mod num;
mod plot;

use std::process::ExitCode;

/// A failure of a command: what to print on stderr and how to exit.
#[derive(Debug)]
pub enum CliError {
    /// Bad command line (exit status 2); the message is followed by a hint to `--help`.
    Usage {
        /// The command the usage error belongs to ("" for the top level).
        command: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A model, data or evaluation error (exit status 1): `FILE:LINE: cause` where one applies.
    Failed(String),
    /// stdout was closed by the reader (e.g. `fis eval ... | head`): stop quietly, status 0.
    BrokenPipe,
}

impl CliError {
    /// A usage error of `command`.
    pub fn usage(command: &'static str, message: impl Into<String>) -> Self {
        CliError::Usage {
            command,
            message: message.into(),
        }
    }

    /// Maps a write error on stdout/stderr: broken pipes end quietly, others are failures.
    pub fn io(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            CliError::BrokenPipe
        } else {
            CliError::Failed(format!("cannot write output: {e}"))
        }
    }
}

/// Help text of `fis --help`.
pub const TOP_HELP: &str = "\
fis - evaluate, check, plot and benchmark MATLAB .fis fuzzy inference systems
      (the same engine the fuzzymoor AQWA plugin runs; results follow MATLAB evalfis)

usage:
  fis eval  MODEL.fis INPUTS.csv [--points N] [--trace] [input/output options]
  fis check MODEL.fis
  fis plot  MODEL.fis [--out DIR] [--inputs I,J] [--points N]
  fis bench MODEL.fis INPUTS.csv [--repeat N] [--points N]
  fis help [COMMAND] | fis COMMAND --help | fis --version

commands:
  eval    evaluate every row of INPUTS.csv, print one CSV row of outputs per sample
  check   load a model and print its summary (variables, MFs, rules, methods)
  plot    write SVG pictures of the membership functions and the control surfaces
  bench   time the evaluator on INPUTS.csv, print a checksum and 'NUMBER ns/eval'

exit status: 0 ok, 1 error in a model/data file or evaluation, 2 bad command line
";

/// Help text of `fis eval --help`.
pub const EVAL_HELP: &str = "\
usage: fis eval MODEL.fis INPUTS.csv [--points N] [--trace] [--delimiter D] [--header]
                [--columns NAME,...] [--with-inputs] [--output-header] [--decimals N]

Evaluates MODEL.fis (MATLAB evalfis semantics) for every row of INPUTS.csv.

INPUTS.csv  one row per sample; numbers as in 1, -2.5e-3, NaN, Inf; blank lines skipped;
            '-' reads standard input. Without a header: one column per FIS input, in FIS
            order. A first row of names (every field holds a letter and is not a number) is
            a header: columns named like the FIS inputs are used in any order, or choose them
            with --columns.
stdout      one CSV row per sample, one column per FIS output, printed with %.17g
            (17 significant digits: every value reads back as the same f64).

input options:
  --delimiter D        field separator: ',' (default), ';', tab ('\t' or tab) or space
                       (' ' or space: runs of blanks)
  --header             the first row is a header even if it looks like numbers
  --columns A,B,...    the input columns, in FIS input order, by header name (exact, else
                       ignoring case) or 1-based column number; e.g. the SD and rate columns
                       of a plugin step log:  --columns u1_sd,u1_rate
output options:
  --with-inputs        start each row with the input values used
  --output-header      first print a header row: input names (with --with-inputs), then
                       output names
  --decimals N         fixed notation with N digits after the point (0..=20) instead of %.17g

other options:
  --points N  output sample points of the Mamdani defuzzification grid (N >= 2; default 101,
              MATLAB's default NumSamplePoints)
  --trace     also print each rule's firing strength per sample, on stderr, as CSV lines:
                trace,sample,line,w1,w2,...,wR        (header, once)
                trace,<sample>,<csv line>,<w1>,...     (one per sample, %.17g)
              w_r = rule weight x fold of its antecedent (MATLAB's firing strength);
              stdout is unchanged, so `fis eval ... --trace 2>trace.csv` keeps both.

model notes (stderr, MODEL.fis:LINE: note|warning: ...; at most 10, `fis check` lists all):
bytes read as Windows-1252 in a file that is not UTF-8, MF parameters beyond what the type uses.

warnings (stderr, MATLAB wording, prefixed with INPUTS.csv:LINE; at most 10 per kind, then a
count): an input outside its range (never clipped, as in MATLAB), no rule fired (outputs set
to the mid-range value), an empty aggregated output set (output set to the mid-range value).

errors (stderr, exit 1): unreadable or malformed model (MODEL.fis:LINE: cause), unreadable
inputs, a row with the wrong column count (with a hint when another delimiter seems to be
used) or a field that is not a number (INPUTS.csv:LINE: ...).
Nothing is printed on stdout unless every row parses.

example:
  fis eval fis/active_mooring_5x5.fis fis/active_mooring_5x5.in.csv > out.csv
";

/// Help text of `fis check --help`.
pub const CHECK_HELP: &str = "\
usage: fis check MODEL.fis

Loads MODEL.fis and prints a summary on stdout: name, type, each input and output with its
range and membership functions (name, type, parameters), the rules in MATLAB's verbose
showrule form, and the inference methods. Then the reader's remarks, one per line as
MODEL.fis:LINE: note|warning: ... (each byte decoded as Windows-1252 in a file that is not
UTF-8; MF parameters beyond what the type uses, ignored as MATLAB does), and notes on
membership functions no rule uses.
On a load error prints MODEL.fis:LINE: cause on stderr and exits 1 (e.g. an unknown MF type,
with the built-in it most likely means). Only a regular file of at most 16 MiB is read.
";

/// Help text of `fis plot --help`.
pub const PLOT_HELP: &str = "\
usage: fis plot MODEL.fis [--out DIR] [--inputs I,J] [--points N]

Writes SVG pictures (self-contained, generic sans-serif text) and prints each file's path:
  DIR/NAME_input<k>_<var>.svg     membership functions of input k      (MATLAB plotmf)
  DIR/NAME_output<k>_<var>.svg    membership functions of output k     (Mamdani only)
  DIR/NAME_surface<k>_<var>.svg   control surface of output k over inputs I and J, other
                                  inputs held at their range midpoints (MATLAB gensurf):
                                  3-D view and a colour map with contour lines and colour bar
options:
  --out DIR      output folder, created if missing (default: the current folder)
  --inputs I,J   the two inputs (1-based) spanning the surface (default 1,2)
  --points N     surface grid points per axis (2..=401; default 31)
A model with one input gets a curve of each output instead of a surface.
";

/// Help text of `fis bench --help`.
pub const BENCH_HELP: &str = "\
usage: fis bench MODEL.fis INPUTS.csv [--repeat N] [--points N] [--delimiter D] [--header]
                 [--columns NAME,...]

Evaluates every row of INPUTS.csv with the same evaluator `fis eval` uses, first once (the
checksum: the sum of every output of every row, in row order, i.e. the sum of what `fis eval`
prints), then N more passes timed with a monotonic clock. The LAST line is the mean time per
evaluation:  <number> ns/eval.

options:
  --repeat N  timed passes over the rows (default: as many as fit in about 1 s)
  --points N  as for `fis eval` (default 101)
  --delimiter, --header, --columns  read INPUTS.csv as `fis eval` does
Build with --release for meaningful figures:  cargo run --release --bin fis -- bench ...
";

/// Help text of `command`, or `None` for an unknown command.
fn help_of(command: &str) -> Option<&'static str> {
    Some(match command {
        "eval" => EVAL_HELP,
        "check" => CHECK_HELP,
        "plot" => PLOT_HELP,
        "bench" => BENCH_HELP,
        _ => return None,
    })
}

/// Runs the command line `argv` (without the program name).
fn run(argv: &[String]) -> Result<(), CliError> {
    let Some(cmd) = argv.first() else {
        return Err(CliError::usage("", "missing command"));
    };
    let rest = &argv[1..];
    match cmd.as_str() {
        "-h" | "--help" => print_out(TOP_HELP),
        "help" => match rest.first() {
            None => print_out(TOP_HELP),
            Some(c) => match help_of(c) {
                Some(h) => print_out(h),
                None => Err(CliError::usage("", format!("unknown command '{c}'"))),
            },
        },
        "-V" | "--version" => print_out(&format!("fis {}\n", env!("CARGO_PKG_VERSION"))),
        "eval" => eval::run(rest),
        "check" => check::run(rest),
        "plot" => plot::run(rest),
        "bench" => bench::run(rest),
        other => Err(CliError::usage("", format!("unknown command '{other}'"))),
    }
}

/// Prints `text` on stdout.
pub fn print_out(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).map_err(CliError::io)?;
    out.flush().map_err(CliError::io)
}

fn main() -> ExitCode {
    let argv: Vec<String> = match std::env::args_os()
        .skip(1)
        .map(|a| a.into_string())
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(v) => v,
        Err(a) => {
            eprintln!(
                "fis: error: argument {} is not valid UTF-8",
                a.to_string_lossy()
            );
            return ExitCode::from(2);
        }
    };
    match run(&argv) {
        Ok(()) | Err(CliError::BrokenPipe) => ExitCode::SUCCESS,
        Err(CliError::Failed(msg)) => {
            eprintln!("fis: error: {msg}");
            ExitCode::from(1)
        }
        Err(CliError::Usage { command, message }) => {
            let (prefix, hint) = if command.is_empty() {
                ("fis".to_string(), "fis --help".to_string())
            } else {
                (format!("fis {command}"), format!("fis {command} --help"))
            };
            eprintln!("{prefix}: {message}\n(see '{hint}')");
            ExitCode::from(2)
        }
    }
}
