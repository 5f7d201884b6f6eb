//! `fis plot MODEL.fis [--out DIR] [--inputs I,J] [--points N]`: SVG pictures of the membership
//! functions (MATLAB `plotmf`) and of the control surfaces (MATLAB `gensurf`), drawn by the
//! library's [`user_force64::fis::plot`].

use std::path::{Path, PathBuf};

use crate::args::{self, Spec};
use crate::model;
use crate::{CliError, PLOT_HELP};
use user_force64::fis::plot::{sanitize, write_all};

const SPEC: Spec = Spec {
    valued: &["out", "inputs", "points"],
    flags: &[],
    positional: &["MODEL.fis"],
};

/// Runs `fis plot`.
pub fn run(argv: &[String]) -> Result<(), CliError> {
    let p = args::parse(argv, &SPEC).map_err(|m| CliError::usage("plot", m))?;
    if p.help {
        return crate::print_out(PLOT_HELP);
    }
    let grid = p
        .usize_opt("points", 2, 401)
        .map_err(|m| CliError::usage("plot", m))?;
    let model_path = &p.positional[0];
    let fis = model::load_and_warn(model_path)?;
    let pair = match p.values.get("inputs") {
        Some(s) => parse_pair(s, fis.num_inputs()).map_err(|m| CliError::usage("plot", m))?,
        None => (0, 1),
    };
    let dir = PathBuf::from(p.values.get("out").map(String::as_str).unwrap_or("."));
    std::fs::create_dir_all(&dir).map_err(|e| {
        CliError::Failed(format!(
            "cannot create output folder {}: {e}",
            dir.display()
        ))
    })?;
    let stem = sanitize(
        Path::new(model_path)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("model"),
    );
    let plots =
        write_all(&fis, &stem, &dir, pair, grid).map_err(|e| CliError::Failed(e.to_string()))?;
    for note in &plots.notes {
        eprintln!("fis plot: note: {note}");
    }
    let mut listing = String::new();
    for f in plots.files {
        listing.push_str(&f.display().to_string());
        listing.push('\n');
    }
    crate::print_out(&listing)
}

/// Parses `I,J` (1-based, distinct, at most `n`) into 0-based indices.
pub fn parse_pair(s: &str, n: usize) -> Result<(usize, usize), String> {
    let bad = || format!("--inputs expects two different input numbers I,J in 1..={n}, got '{s}'");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let a: usize = a.trim().parse().map_err(|_| bad())?;
    let b: usize = b.trim().parse().map_err(|_| bad())?;
    if a == 0 || b == 0 || a > n || b > n || a == b {
        return Err(bad());
    }
    Ok((a - 1, b - 1))
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_parsing() {
        assert_eq!(parse_pair("1,2", 2), Ok((0, 1)));
        assert_eq!(parse_pair(" 3 , 1", 3), Ok((2, 0)));
        for bad in ["1,1", "0,1", "1,3", "1", "a,b", "1,2,3"] {
            assert!(parse_pair(bad, 2).is_err(), "{bad}");
        }
    }
}
