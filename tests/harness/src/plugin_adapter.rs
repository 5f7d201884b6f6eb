//! Everything the harness knows about **our** plugin, in one place; the host ([`crate::host`])
//! and the runner ([`crate::run`]) know only AQWA's contract and ask this module for the rest.
//!
//! * how it finds its configuration and where it logs: the environment variables
//!   [`CONFIG_ENV`] and [`LOG_DIR_ENV`] (the plugin's own constants, root
//!   `src/mooring/config.rs`), set per run by [`run_env`]; the per-process temporary log folder
//!   when a run keeps no files ([`temp_log_dir`]) and the fallback log in it ([`FALLBACK_LOG`]);
//! * its I_CONTROL conventions: I_CONTROL(2) is the CSV decimation ([`IC_LOG_DECIMATION`],
//!   [`i_control`]). Passive and active differ by their configuration file only, never by a
//!   hard-coded I_CONTROL(1);
//! * its log files: where they are and how they are read, the event-log parsing entry points of
//!   [`crate::report::plugin_log`] re-exported here;
//! * the checks before a run: [`validate`] runs the plugin library's own `fuzzymoor validate`
//!   code on the configuration exactly as the plugin will find it.
//!
//! "Ours" means: the mode has a configuration (`plugin.passive_config` / `plugin.active_config`
//! not `null`). A library of somebody else's runs with none of this.

use std::path::{Path, PathBuf};

use user_force64::aqwa::validate::{self as plugin_validate, Options};
use user_force64::mooring::config::ConfigSearch;

pub use crate::report::plugin_log::{
    FALLBACK_LOG, collect_from, discard_from, fis_files, last_error, log_length, log_location,
    newest_events_log, platform_summaries,
};
pub use user_force64::aqwa::validate::Controls;
pub use user_force64::mooring::config::{CONFIG_ENV, LOG_DIR_ENV};

/// 0-based index of I_CONTROL(2), our plugin's per-step CSV decimation (plugin README,
/// "IUFC / RUFC overrides").
pub const IC_LOG_DECIMATION: usize = 1;

/// The log folder of a run that keeps no files: one per harness process under the system's
/// temporary folder (never the configuration's folder: fis/ is source tree).
pub fn temp_log_dir() -> PathBuf {
    std::env::temp_dir().join(format!("aqwa-harness-{}", std::process::id()))
}

/// The log folder our plugin is given (through [`LOG_DIR_ENV`]) in a run writing its outputs
/// into `out`: `out` itself, or [`temp_log_dir`] when the run keeps no files.
pub fn log_dir(out: Option<&Path>) -> PathBuf {
    out.map_or_else(temp_log_dir, Path::to_path_buf)
}

/// The I_CONTROL a plugin mode sends: the case's `plugin.i_control` (the rest 0) with
/// `log_decimation`, when given, in I_CONTROL(2).
pub fn i_control(user: &[i32], log_decimation: Option<u32>) -> [i32; crate::host::CONTROL_LEN] {
    let mut ic = control_array(user);
    if let Some(d) = log_decimation {
        ic[IC_LOG_DECIMATION] = i32::try_from(d).unwrap_or(i32::MAX);
    }
    ic
}

/// The R_CONTROL a plugin mode sends: the case's `plugin.r_control`, the rest 0.
pub fn r_control(user: &[f32]) -> [f32; crate::host::CONTROL_LEN] {
    control_array(user)
}

/// A case's control values (at most [`crate::host::CONTROL_LEN`], validated by
/// `Case::validate`) as the full array a host sends, the rest 0.
fn control_array<T: Copy + Default>(user: &[T]) -> [T; crate::host::CONTROL_LEN] {
    let mut a = [T::default(); crate::host::CONTROL_LEN];
    for (d, s) in a.iter_mut().zip(user) {
        *d = *s;
    }
    a
}

/// The environment of one plugin run: our plugin reads its configuration from `config` and
/// writes its logs into `log_dir` (which overrides the configuration's `log.dir`).
pub fn run_env(config: &Path, log_dir: &Path) -> Vec<(String, String)> {
    vec![
        (CONFIG_ENV.to_string(), config.display().to_string()),
        (LOG_DIR_ENV.to_string(), log_dir.display().to_string()),
    ]
}

/// The outcome of [`validate`] for a configuration that passed: the warnings to print.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Validation {
    /// `fuzzymoor validate`'s warnings (things to check that do not stop MODE 0).
    pub warnings: Vec<String>,
}

/// A configuration `fuzzymoor validate` rejects: its problems (every one, not just the first).
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// The configuration checked.
    pub config: PathBuf,
    /// Its problems, as `fuzzymoor validate` prints them.
    pub problems: Vec<String>,
    /// Its warnings.
    pub warnings: Vec<String>,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "plugin configuration {} is invalid (the checks of `fuzzymoor validate`; MODE 0 would \
             fail):",
            self.config.display()
        )?;
        for p in &self.problems {
            write!(f, "\n  error: {p}")?;
        }
        for w in &self.warnings {
            write!(f, "\n  warning: {w}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Invalid {}

/// The checks of `fuzzymoor validate` (the plugin library's own code,
/// `user_force64::aqwa::validate`) on `config` as our plugin at `library` will find it in a run
/// of the harness: through [`CONFIG_ENV`], logging into `log_dir`, one structure (NSTRUC = 1),
/// no deck, the run's IUFC/RUFC `controls` ([`i_control`], [`r_control`]). They include a MODE 0
/// dry run whose logs go into a temporary folder that is removed.
pub fn validate(
    config: &Path,
    log_dir: &Path,
    library: &Path,
    controls: &Controls,
) -> Result<Validation, Invalid> {
    let opts = Options {
        config: None,
        dat: None,
        structures: Some(1),
        search: ConfigSearch {
            explicit: None,
            env_path: Some(config.to_path_buf()),
            working_dir: std::env::current_dir().ok(),
            args: Vec::new(),
            library_dir: library.parent().map(Path::to_path_buf),
            log_dir: Some(log_dir.to_path_buf()),
        },
        controls: Some(*controls),
    };
    let report = plugin_validate::validate(&opts);
    if report.errors.is_empty() {
        Ok(Validation {
            warnings: report.warnings,
        })
    } else {
        Err(Invalid {
            config: config.to_path_buf(),
            problems: report.errors,
            warnings: report.warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn i_control_conventions() {
        assert_eq!(i_control(&[], None), [0; 100]);
        let ic = i_control(&[1, 5, 7], None);
        assert_eq!(&ic[..4], &[1, 5, 7, 0]);
        let ic = i_control(&[1, 5], Some(10));
        assert_eq!(&ic[..3], &[1, 10, 0]);
    }

    #[test]
    fn env_names_are_the_plugins() {
        assert_eq!(CONFIG_ENV, "FUZZYMOOR_CONFIG");
        assert_eq!(LOG_DIR_ENV, "FUZZYMOOR_LOG_DIR");
        let env = run_env(Path::new("/c/x.json"), Path::new("/o"));
        assert_eq!(env[0], (CONFIG_ENV.into(), "/c/x.json".into()));
        assert_eq!(env[1], (LOG_DIR_ENV.into(), "/o".into()));
    }
}
