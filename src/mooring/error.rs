//! Typed errors of the mooring plugin and the stable numeric `ERRORFLAG` table.
//!
//! The table below is the ONE place where error numbers are defined. `include/user_force.h`
//! mirrors it (a test checks both agree) and the README lists it. Codes are stable and never
//! reused; a retired code stays in the table marked "reserved". Ranges: 0 ok, 1xx configuration,
//! 2xx fuzzy inference system, 3xx ABI and input, 4xx runtime, 900 panic.

use std::path::PathBuf;

/// `ERRORFLAG` values returned to AQWA (a non-zero value makes AQWA abort and print it).
pub mod codes {
    /// Success.
    pub const OK: i32 = 0;
    /// No configuration file was found in any searched location.
    pub const CONFIG_NOT_FOUND: i32 = 101;
    /// The configuration file exists but cannot be read.
    pub const CONFIG_IO: i32 = 102;
    /// The configuration file is not valid JSON or has an unknown/mistyped key (file:line:column).
    pub const CONFIG_PARSE: i32 = 103;
    /// A configuration value is out of its documented range or inconsistent.
    pub const CONFIG_INVALID: i32 = 104;
    /// An IUFC/RUFC override is out of range.
    pub const CONTROL_OVERRIDE: i32 = 105;
    /// A platform refers to a structure number greater than NSTRUC (or < 1).
    pub const STRUCTURE_OUT_OF_RANGE: i32 = 106;
    /// A `.fis` file cannot be read or parsed (file:line: cause).
    pub const FIS_LOAD: i32 = 201;
    /// The `.fis` file lacks the inputs/outputs the controller needs.
    pub const FIS_SHAPE: i32 = 202;
    /// Evaluating the `.fis` failed (non-finite output or engine error).
    pub const FIS_EVAL: i32 = 203;
    /// A pointer argument is NULL (or not aligned for its type).
    pub const NULL_POINTER: i32 = 301;
    /// NSTRUC ≤ 0 or above the supported limit.
    pub const BAD_NSTRUC: i32 = 302;
    /// A real input (TIME, TIMESTEP, POSITION, VELOCITY, COG, R_CONTROL) is NaN or infinite.
    pub const NON_FINITE_INPUT: i32 = 303;
    /// MODE 1 arrived before any MODE 0 (or after MODE 99).
    pub const NOT_INITIALISED: i32 = 304;
    /// MODE 1 arrived after a MODE 0 that failed.
    pub const INIT_FAILED: i32 = 305;
    /// MODE is not 0, 1 or 99.
    pub const UNKNOWN_MODE: i32 = 306;
    /// NSTRUC differs from the value given at MODE 0.
    pub const NSTRUC_CHANGED: i32 = 307;
    /// STAGE at MODE 1 is not 1 or 2.
    pub const BAD_STAGE: i32 = 308;
    /// TIMESTEP is not strictly positive.
    pub const BAD_TIMESTEP: i32 = 309;
    /// A log file cannot be created or written.
    pub const LOG_IO: i32 = 401;
    /// The computed force or added mass is not finite (never returned to AQWA).
    pub const NON_FINITE_OUTPUT: i32 = 402;
    /// A Rust panic was caught inside `USER_FORCE` (a bug: please report it with the event log).
    pub const PANIC: i32 = 900;

    /// Every code with its symbolic name and a one-line meaning, in ascending order.
    pub const TABLE: &[(i32, &str, &str)] = &[
        (OK, "UF_OK", "success"),
        (
            CONFIG_NOT_FOUND,
            "UF_CONFIG_NOT_FOUND",
            "no configuration file found",
        ),
        (
            CONFIG_IO,
            "UF_CONFIG_IO",
            "configuration file cannot be read",
        ),
        (
            CONFIG_PARSE,
            "UF_CONFIG_PARSE",
            "configuration is not valid JSON / unknown key",
        ),
        (
            CONFIG_INVALID,
            "UF_CONFIG_INVALID",
            "configuration value out of range",
        ),
        (
            CONTROL_OVERRIDE,
            "UF_CONTROL_OVERRIDE",
            "IUFC/RUFC override out of range",
        ),
        (
            STRUCTURE_OUT_OF_RANGE,
            "UF_STRUCTURE_OUT_OF_RANGE",
            "platform structure > NSTRUC",
        ),
        (
            FIS_LOAD,
            "UF_FIS_LOAD",
            ".fis file cannot be read or parsed",
        ),
        (
            FIS_SHAPE,
            "UF_FIS_SHAPE",
            ".fis lacks the required inputs/outputs",
        ),
        (FIS_EVAL, "UF_FIS_EVAL", "fuzzy evaluation failed"),
        (
            NULL_POINTER,
            "UF_NULL_POINTER",
            "a pointer argument is NULL",
        ),
        (
            BAD_NSTRUC,
            "UF_BAD_NSTRUC",
            "NSTRUC <= 0 or above the limit",
        ),
        (
            NON_FINITE_INPUT,
            "UF_NON_FINITE_INPUT",
            "NaN or Inf in a real input",
        ),
        (
            NOT_INITIALISED,
            "UF_NOT_INITIALISED",
            "MODE 1 before MODE 0",
        ),
        (
            INIT_FAILED,
            "UF_INIT_FAILED",
            "MODE 1 after a failed MODE 0",
        ),
        (UNKNOWN_MODE, "UF_UNKNOWN_MODE", "MODE not 0, 1 or 99"),
        (
            NSTRUC_CHANGED,
            "UF_NSTRUC_CHANGED",
            "NSTRUC differs from MODE 0",
        ),
        (BAD_STAGE, "UF_BAD_STAGE", "STAGE not 1 or 2 at MODE 1"),
        (BAD_TIMESTEP, "UF_BAD_TIMESTEP", "TIMESTEP <= 0"),
        (LOG_IO, "UF_LOG_IO", "log file cannot be written"),
        (
            NON_FINITE_OUTPUT,
            "UF_NON_FINITE_OUTPUT",
            "computed output not finite",
        ),
        (PANIC, "UF_PANIC", "internal panic caught"),
    ];
}

/// Every way the mooring plugin can fail. Each variant maps to one code of [`codes`] through
/// [`PluginError::code`]; the `Display` text names the file, line and cause where they apply.
#[derive(Debug, thiserror::Error)]
pub enum PluginError {
    /// No configuration file found; `tried` lists the searched locations in order.
    #[error("no configuration file found (searched: {tried})")]
    ConfigNotFound {
        /// Searched locations, separated by "; ".
        tried: String,
    },
    /// The configuration file cannot be read.
    #[error("{}: cannot read configuration: {source}", path.display())]
    ConfigIo {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// JSON syntax error or unknown/mistyped key.
    #[error("{}:{line}:{column}: {message}", path.display())]
    ConfigParse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is out of range or inconsistent.
    #[error("{}: {key}: {message}", path.display())]
    ConfigInvalid {
        /// The file.
        path: PathBuf,
        /// JSON path of the offending key, e.g. `platforms[1].pad.normal_capacity`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// An IUFC/RUFC override is out of range.
    #[error("{array}({index}) = {value}: {message}")]
    ControlOverride {
        /// `I_CONTROL` or `R_CONTROL`.
        array: &'static str,
        /// 1-based Fortran index.
        index: usize,
        /// The value received.
        value: f64,
        /// What is wrong.
        message: &'static str,
    },
    /// A platform's structure number is not in `1..=NSTRUC`.
    #[error("{}: platform {platform}: structure {structure} is not in 1..={nstruc} (NSTRUC)", path.display())]
    StructureOutOfRange {
        /// The configuration file.
        path: PathBuf,
        /// Platform name.
        platform: String,
        /// Configured structure (1-based).
        structure: i64,
        /// NSTRUC of the call.
        nstruc: usize,
    },
    /// A `.fis` file cannot be read or parsed; `message` is the engine's "ORIGIN:LINE: cause".
    #[error("{message}")]
    FisLoad {
        /// The `.fis` path.
        path: PathBuf,
        /// The engine's message.
        message: String,
    },
    /// The `.fis` lacks a required input or output.
    #[error("{}: {message}", path.display())]
    FisShape {
        /// The `.fis` path.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// Fuzzy evaluation failed.
    #[error("fuzzy evaluation failed for platform {platform}: {message}")]
    FisEval {
        /// Platform index (0-based).
        platform: usize,
        /// Cause.
        message: &'static str,
    },
    /// A pointer argument is NULL (or not aligned for its type).
    #[error("argument {arg} is a NULL or misaligned pointer")]
    NullPointer {
        /// Argument name.
        arg: &'static str,
    },
    /// NSTRUC out of the supported range.
    #[error("NSTRUC = {nstruc} is not in 1..={limit}")]
    BadNstruc {
        /// The value received.
        nstruc: i32,
        /// Supported maximum.
        limit: usize,
    },
    /// A real input is NaN or infinite. Named in Fortran notation: `TIME`, `R_CONTROL(5)`,
    /// `POSITION(2,1)` (component 2 of structure 1).
    #[error("{} is not finite ({value})", element_name(arg, *component, *structure))]
    NonFiniteInput {
        /// Argument name.
        arg: &'static str,
        /// 1-based component; 0 for a scalar (TIME, TIMESTEP).
        component: usize,
        /// 1-based structure; 0 when the argument is not per structure (R_CONTROL, scalars).
        structure: usize,
        /// The value.
        value: f32,
    },
    /// MODE 1 before MODE 0.
    #[error("MODE 1 called before MODE 0 (or after MODE 99)")]
    NotInitialised,
    /// MODE 1 after a failed MODE 0.
    #[error("MODE 1 called after MODE 0 failed with code {code}")]
    InitFailed {
        /// The MODE 0 failure code.
        code: i32,
    },
    /// MODE is not 0, 1 or 99.
    #[error("unknown MODE {mode} (expected 0, 1 or 99)")]
    UnknownMode {
        /// The value received.
        mode: i32,
    },
    /// NSTRUC changed after MODE 0.
    #[error("NSTRUC = {got} differs from {expected} given at MODE 0")]
    NstrucChanged {
        /// NSTRUC at MODE 0.
        expected: usize,
        /// NSTRUC now.
        got: i32,
    },
    /// STAGE is not 1 or 2.
    #[error("STAGE = {stage} at MODE 1 (expected 1 or 2)")]
    BadStage {
        /// The value received.
        stage: i32,
    },
    /// TIMESTEP is not strictly positive.
    #[error("TIMESTEP = {timestep} s is not > 0")]
    BadTimestep {
        /// The value received.
        timestep: f32,
    },
    /// A log file cannot be created or written.
    #[error("{}: log file error: {source}", path.display())]
    LogIo {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A computed output is not finite.
    #[error("computed {what} for structure {structure} is not finite")]
    NonFiniteOutput {
        /// FORCE or ADDMASS.
        what: &'static str,
        /// 1-based structure.
        structure: usize,
    },
}

/// `ARG`, `ARG(k)` or `ARG(k,s)` (1-based, Fortran order).
fn element_name(arg: &str, component: usize, structure: usize) -> String {
    match (component, structure) {
        (0, _) => arg.to_string(),
        (k, 0) => format!("{arg}({k})"),
        (k, s) => format!("{arg}({k},{s})"),
    }
}

impl PluginError {
    /// The `ERRORFLAG` value of this error (see [`codes`]); the single mapping point.
    #[must_use]
    pub fn code(&self) -> i32 {
        use PluginError as E;
        match self {
            E::ConfigNotFound { .. } => codes::CONFIG_NOT_FOUND,
            E::ConfigIo { .. } => codes::CONFIG_IO,
            E::ConfigParse { .. } => codes::CONFIG_PARSE,
            E::ConfigInvalid { .. } => codes::CONFIG_INVALID,
            E::ControlOverride { .. } => codes::CONTROL_OVERRIDE,
            E::StructureOutOfRange { .. } => codes::STRUCTURE_OUT_OF_RANGE,
            E::FisLoad { .. } => codes::FIS_LOAD,
            E::FisShape { .. } => codes::FIS_SHAPE,
            E::FisEval { .. } => codes::FIS_EVAL,
            E::NullPointer { .. } => codes::NULL_POINTER,
            E::BadNstruc { .. } => codes::BAD_NSTRUC,
            E::NonFiniteInput { .. } => codes::NON_FINITE_INPUT,
            E::NotInitialised => codes::NOT_INITIALISED,
            E::InitFailed { .. } => codes::INIT_FAILED,
            E::UnknownMode { .. } => codes::UNKNOWN_MODE,
            E::NstrucChanged { .. } => codes::NSTRUC_CHANGED,
            E::BadStage { .. } => codes::BAD_STAGE,
            E::BadTimestep { .. } => codes::BAD_TIMESTEP,
            E::LogIo { .. } => codes::LOG_IO,
            E::NonFiniteOutput { .. } => codes::NON_FINITE_OUTPUT,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::codes;

    #[test]
    fn code_table_is_sorted_unique_and_grouped() {
        let t = codes::TABLE;
        for w in t.windows(2) {
            assert!(
                w[0].0 < w[1].0,
                "table not strictly ascending at {}",
                w[1].0
            );
        }
        for (code, name, _) in t {
            assert!(name.starts_with("UF_"));
            assert!(matches!(code, 0 | 101..=199 | 201..=299 | 301..=399 | 401..=499 | 900));
        }
    }
}
