//! `aqwa-harness hydro inspect` and `aqwa-harness hydro export`: the work behind the command
//! line (which only maps an error to `error: …` on stderr and exit status 2).

use super::aqwa::Ah1File;
use super::export::{Ah1Extras, to_ah1};
use super::ship::LNG_DRAFT;
use super::{HydroDb, HydroError, ShipModel};
use std::io::Write as _;
use std::path::Path;

/// Reads `file` and prints the `--json` document (one JSON value and a newline) or a summary on
/// stdout; warnings (skipped unknown sections) go to stderr. Nothing is printed on stdout when
/// the file is malformed.
pub fn inspect(file: &Path, json: bool) -> Result<(), HydroError> {
    let ah1 = Ah1File::read(file)?;
    for w in &ah1.warnings {
        let _ = writeln!(std::io::stderr().lock(), "warning: {w}");
    }
    let text = if json {
        let mut t = serde_json::to_string(&ah1.to_json())
            .map_err(|e| HydroError::new(file, 0, format!("cannot encode JSON: {e}")))?;
        t.push('\n');
        t
    } else {
        ah1.summary()
    };
    // A closed stdout (`| head`) is not an error of the file.
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(())
}

/// The built-in LNG carrier database as `.AH1` text: the database of
/// [`HydroDb::lng_default`] with the ship of [`ShipModel::lng_default`] (its mass matrix, and the
/// hydrostatic stiffness with C44 from the tuned GM, so that a case reading the file back with
/// `vessel` left at its defaults runs the same ship).
pub fn lng_ah1() -> Result<String, HydroError> {
    let db = HydroDb::lng_default()?;
    let ship = ShipModel::lng_default(&db)?;
    Ok(to_ah1(
        &db,
        &Ah1Extras {
            mass: ship.mass_matrix,
            stiffness: ship.stiffness,
            draft: LNG_DRAFT,
            title: &format!("{}; ship of the seed paper, GM {} m", db.source, ship.gm),
        },
    ))
}

/// `hydro export --format ah1 [--out FILE]`: writes [`lng_ah1`] to `out` (never over an existing
/// file) or to stdout.
pub fn export_ah1(out: Option<&Path>) -> Result<(), HydroError> {
    let text = lng_ah1()?;
    match out {
        Some(p) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(p)
                .map_err(|e| HydroError::new(p, 0, format!("cannot create: {e}")))?;
            f.write_all(text.as_bytes())
                .map_err(|e| HydroError::new(p, 0, format!("cannot write: {e}")))
        }
        None => {
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
            Ok(())
        }
    }
}
