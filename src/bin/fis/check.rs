//! `fis check MODEL.fis`: load and summarise a model.

use crate::args::{self, Spec};
use crate::model;
use crate::{CHECK_HELP, CliError};
use user_force64::fis::Fis;

const SPEC: Spec = Spec {
    valued: &[],
    flags: &[],
    positional: &["MODEL.fis"],
};

/// Runs `fis check`.
pub fn run(argv: &[String]) -> Result<(), CliError> {
    let p = args::parse(argv, &SPEC).map_err(|m| CliError::usage("check", m))?;
    if p.help {
        return crate::print_out(CHECK_HELP);
    }
    let path = &p.positional[0];
    let fis = model::load(path)?;
    crate::print_out(&summary(&fis, path))
}

/// What `fis check` prints for `fis` loaded from `path`: `PATH: OK`, the model's
/// [`Fis::summary`], the reader's notes located at `path`, then the model's
/// [`Fis::usage_notes`].
pub fn summary(fis: &Fis, path: &str) -> String {
    let mut s = format!("{path}: OK\n");
    s.push_str(&fis.summary());
    for n in fis.load_notes() {
        s.push_str(&n.located(path));
        s.push('\n');
    }
    for note in fis.usage_notes() {
        s.push_str("note: ");
        s.push_str(&note);
        s.push('\n');
    }
    s
}
