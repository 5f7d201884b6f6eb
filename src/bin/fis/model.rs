//! Loading a model and describing it (names, MF types and parameters, rules in words): the one
//! place where the CLI looks inside `user_force64::fis` beyond evaluation.

use crate::CliError;
use user_force64::fis::{EvalOptions, Evaluator, Fis, FisType};

/// Loads `path` as a `.fis` model; errors read `PATH:LINE: cause`. The reader's notes stay in
/// the model ([`Fis::load_notes`]); see [`load_and_warn`].
pub fn load(path: &str) -> Result<Fis, CliError> {
    Fis::read(path).map_err(|e| CliError::Failed(e.to_string()))
}

/// Load notes printed on stderr by [`load_and_warn`] before the rest are only counted.
pub const NOTE_CAP: usize = 10;

/// [`load`], then prints the reader's notes and warnings on stderr (`PATH:LINE: warning: ...`,
/// at most [`NOTE_CAP`], then a count pointing to `fis check`), as `eval`, `bench` and `plot`
/// do.
pub fn load_and_warn(path: &str) -> Result<Fis, CliError> {
    let fis = load(path)?;
    let notes = fis.load_notes();
    let mut text = String::new();
    for n in notes.iter().take(NOTE_CAP) {
        text.push_str(&n.located(path));
        text.push('\n');
    }
    if notes.len() > NOTE_CAP {
        text.push_str(&format!(
            "{path}: note: {} more note(s) not shown; `fis check {path}` lists them all\n",
            notes.len() - NOTE_CAP
        ));
    }
    if !text.is_empty() {
        use std::io::Write;
        std::io::stderr()
            .lock()
            .write_all(text.as_bytes())
            .map_err(CliError::io)?;
    }
    Ok(fis)
}

/// Builds the evaluator `fis eval` and `fis bench` use, with `points` output sample points.
pub fn evaluator(fis: &Fis, points: usize, origin: &str) -> Result<Evaluator, CliError> {
    let opts = EvalOptions {
        points,
        ..EvalOptions::default()
    };
    Evaluator::with_options(fis, opts).map_err(|e| CliError::Failed(format!("{origin}: {e}")))
}

/// `mamdani` or `sugeno`, as in the file's `Type` key.
pub fn type_name(fis: &Fis) -> &'static str {
    match fis.fis_type() {
        FisType::Sugeno => "sugeno",
        _ => "mamdani",
    }
}

/// `[lo hi]` as MATLAB's `mat2str` writes a range.
pub fn range_str(r: [f64; 2]) -> String {
    user_force64::fis::summary::range_text(r)
}
