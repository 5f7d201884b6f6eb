//! Writes a single-body [`HydroDb`] as an AQWA-LINE `.AH1` file (one structure, the layout of
//! AQWA 2020 R1 and later: indexed `GENERAL`, one header block), readable by
//! [`super::aqwa::Ah1File`].
//!
//! The database stores the excitation as complex numbers `X` (`e^{+iωt}`); the file stores
//! amplitude `|X|` and the lag phase `φ = −arg X` in degrees. Every value is written with 17
//! significant digits, so a read back differs from the database only by the rounding of that
//! polar round trip (a few 1e-16 relative), not by AQWA's 5-digit print.

use super::HydroDb;
use nalgebra::Matrix6;
use std::fmt::Write as _;

/// What the `.AH1` needs beyond the database: the structure's mass matrix about the COG (kg,
/// kg·m²), its total hydrostatic stiffness (N/m, N·m/rad; replaces the database's), its draft (m)
/// and a one-line description for the comment header.
#[derive(Debug, Clone)]
pub struct Ah1Extras<'a> {
    /// Structural mass matrix about the COG (kg, kg·m²).
    pub mass: Matrix6<f64>,
    /// Hydrostatic stiffness about the COG written as `HYDSTIFFNESS`.
    pub stiffness: Matrix6<f64>,
    /// Depth of the lowest point below still water (m).
    pub draft: f64,
    /// Description written in the first comment line.
    pub title: &'a str,
}

/// One real, 17 significant digits (exact round trip).
fn num(v: f64) -> String {
    format!(" {:>24}", format!("{v:.16E}"))
}

fn row(out: &mut String, lead: &str, vals: impl IntoIterator<Item = f64>) {
    out.push_str(lead);
    for v in vals {
        out.push_str(&num(v));
    }
    out.push('\n');
}

/// A 6×6 block record with `lead` (the indices) before its first row.
fn block(out: &mut String, lead: &str, m: &Matrix6<f64>) {
    let pad = " ".repeat(lead.len());
    for r in 0..6 {
        row(
            out,
            if r == 0 { lead } else { &pad },
            (0..6).map(|c| m[(r, c)]),
        );
    }
}

/// The `.AH1` text of `db` as structure 1.
pub fn to_ah1(db: &HydroDb, extras: &Ah1Extras<'_>) -> String {
    let mut s = String::new();
    let p = db.reference_point;
    let _ = writeln!(s, "* {}", extras.title);
    s.push_str("* FILE VERSION NO 5  WRITTEN BY aqwa-harness hydro export (not by AQWA-LINE)\n");
    s.push_str("* ADDED MASS AT HIGH-FREQUENCY (ADDEDMASS_HF) IS THE INFINITE-FREQUENCY VALUE\n");
    let (nh, nf) = (db.headings.len(), db.omega.len());
    let values: Vec<f64> = db.headings.iter().chain(&db.omega).copied().collect();
    let _ = write!(s, "  1 {nh:3} {nf:3}");
    let mut on_line = 0;
    for (k, v) in values.iter().enumerate() {
        // The frequencies start on a new line, six values per line.
        if k == nh || (on_line == 6) {
            s.push_str("\n           ");
            on_line = 0;
        }
        s.push_str(&num(*v));
        on_line += 1;
    }
    s.push('\n');
    let depth = if db.depth.is_finite() { db.depth } else { 0.0 };
    let _ = writeln!(
        s,
        "GENERAL\n  1{}{}{}     0     0",
        num(depth),
        num(db.rho),
        num(db.g)
    );
    let _ = writeln!(s, "COG\n  1{}{}{}", num(p.x), num(p.y), num(p.z));
    let _ = writeln!(s, "DRAFT\n  1{}", num(extras.draft));
    s.push_str("MASS\n");
    block(&mut s, "  1", &extras.mass);
    s.push_str("HYDSTIFFNESS\n");
    block(&mut s, "  1", &extras.stiffness);
    for (kw, mats) in [("ADDEDMASS", &db.added_mass), ("DAMPING", &db.damping)] {
        s.push_str(kw);
        s.push('\n');
        for (f, m) in mats.iter().enumerate() {
            block(&mut s, &format!("  1  1 {:3}", f + 1), m);
        }
    }
    if let Some(a) = &db.added_mass_inf {
        s.push_str("ADDEDMASS_HF\n");
        block(&mut s, "  1  1", a);
    }
    s.push_str("FORCERAO\n");
    for (h, per_f) in db.excitation.iter().enumerate() {
        for (f, x) in per_f.iter().enumerate() {
            row(
                &mut s,
                &format!("  1 {:2} {:3}", h + 1, f + 1),
                x.iter().map(|c| c.norm()),
            );
            row(
                &mut s,
                "          ",
                x.iter().map(|c| -c.arg().to_degrees()),
            );
        }
    }
    if let Some(drift) = &db.drift {
        s.push_str("FARFIELD\n");
        for (h, per_f) in drift.iter().enumerate() {
            for (f, d) in per_f.iter().enumerate() {
                row(
                    &mut s,
                    &format!("  1 {:2} {:3}", h + 1, f + 1),
                    [d[0], d[1], 0.0, 0.0, 0.0, d[2]],
                );
            }
        }
    }
    s
}
