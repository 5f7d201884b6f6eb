//! Loading a model and describing it (names, MF types and parameters, rules in words): the one
//! place where the CLI looks inside `user_force64::fis` beyond evaluation.

use crate::CliError;
use crate::num::fmt_short;
use user_force64::fis::{Connection, EvalOptions, Evaluator, Fis, FisType};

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

/// One membership function as text: name, MATLAB type name and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MfInfo {
    /// MF name as in the file.
    pub name: String,
    /// MATLAB type name (`trimf`, `gaussmf`, `constant`, a custom name, ...).
    pub kind: String,
    /// Parameters as MATLAB holds them.
    pub params: Vec<f64>,
}

/// The MFs of every input (first) and output (after) in file order.
pub fn mf_infos(fis: &Fis) -> Vec<Vec<MfInfo>> {
    fis.inputs()
        .iter()
        .chain(fis.outputs())
        .map(|v| {
            v.mfs
                .iter()
                .map(|m| MfInfo {
                    name: m.name.clone(),
                    kind: m.kind.type_name().to_string(),
                    params: m.kind.params(),
                })
                .collect()
        })
        .collect()
}

/// `[lo hi]` as MATLAB's `mat2str` writes a range (the library's, shared with `fis plot`).
pub use user_force64::fis::plot::range_str;

/// `[p1 p2 ...]`.
pub fn params_str(p: &[f64]) -> String {
    let v: Vec<String> = p.iter().map(|&x| fmt_short(x)).collect();
    format!("[{}]", v.join(" "))
}

/// Rule `index` (0-based) in MATLAB's verbose `showrule` form, e.g.
/// `3. If (SD is small) and (rate is zero) then (Damp is low)(Resilience is low) (1)`.
pub fn rule_text(fis: &Fis, index: usize) -> String {
    let rule = &fis.rules()[index];
    let connective = match rule.connection {
        Connection::And => " and ",
        Connection::Or => " or ",
    };
    let term = |vars: &[user_force64::fis::Variable], i: usize, k: i32| -> Option<String> {
        if k == 0 {
            return None;
        }
        let var = vars.get(i)?;
        let mf = var
            .mfs
            .get(k.unsigned_abs() as usize - 1)
            .map(|m| m.name.as_str())
            .unwrap_or("?");
        let not = if k < 0 { "not " } else { "" };
        Some(format!("({} is {not}{mf})", var.name))
    };
    let ante: Vec<String> = rule
        .antecedent
        .iter()
        .enumerate()
        .filter_map(|(i, &k)| term(fis.inputs(), i, k))
        .collect();
    let cons: Vec<String> = rule
        .consequent
        .iter()
        .enumerate()
        .filter_map(|(i, &k)| term(fis.outputs(), i, k))
        .collect();
    format!(
        "{}. If {} then {} ({})",
        index + 1,
        ante.join(connective),
        cons.join(""),
        fmt_short(rule.weight)
    )
}
