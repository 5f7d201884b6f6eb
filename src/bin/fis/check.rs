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

#[cfg(test)]
mod tests {
    use super::summary;
    use user_force64::fis::Fis;

    #[test]
    fn check_text_is_the_engine_summary_plus_path_and_notes() {
        let text = "[System]\nName='t'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\n\
                    Name='x'\nRange=[0 1]\nNumMFs=2\nMF1='a':'trimf',[0 0.5 1]\n\
                    MF2='b':'trimf',[0 1 2]\n[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\n\
                    MF1='c':'trimf',[0 0.5 1]\n[Rules]\n1, 1 (1) : 1\n";
        let fis = Fis::parse(text, "t.fis").unwrap();
        let s = summary(&fis, "m.fis");
        assert_eq!(
            s,
            format!(
                "m.fis: OK\n{}note: MF2 'b' of input 1 (x) is used by no rule\n",
                fis.summary()
            )
        );
        assert_eq!(fis.to_string(), fis.summary());
    }
}
