//! Reader for AQWA-LINE `.AH1` hydrodynamic database files (ASCII; hydro-model.md §6).
//!
//! Layout: `*` comment lines; a header `NSTRUCT NHEAD NFREQ` followed by the headings (deg) and
//! the frequencies (rad/s), six per line; then keyword blocks:
//! `GENERAL` (struct, depth, ρ, g — the AQWA ≥ 18.2 column order), `COG`, `MASS` (6×6),
//! `HYDSTIFFNESS` (6×6), `ADDEDMASS` and `DAMPING` (records `i j ifreq` + 6×6),
//! `FORCERAO` (`struct heading freq` + 6 amplitudes, then a line of 6 phases in degrees) and
//! `FARFIELD` (`struct heading freq` + Fx Fy 0 0 0 Mz per unit amplitude squared). Keywords
//! containing `LF`/`HF` (low/high-frequency extras written with the LHFR option) are skipped,
//! except an `ADDEDMASS…HF…` block, whose single matrix (ω = 100 rad/s) is taken as A∞.
//! Other keywords are skipped. Only structure 1 is read.
//!
//! Phase: AQWA gives the phase of the force relative to the wave at the COG with the opposite
//! sign to WAMIT; the reader stores `arg X = −φ_AQWA` (BEMIO `readAQWA.m`, quoted in
//! hydro-model.md §1.5, without the shift to the global origin since [`super::HydroDb`]
//! refers phases to the reference point, here the COG).

use super::{HydroDb, HydroError};
use nalgebra::{Complex, Matrix6, Vector3};
use std::path::Path;

struct Tokens<'a> {
    file: &'a str,
    lines: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Tokens<'a> {
    fn err(&self, line: usize, msg: impl Into<String>) -> HydroError {
        HydroError::new(self.file, line, msg)
    }
    fn cur_line(&self) -> usize {
        self.lines.get(self.pos).map(|l| l.0).unwrap_or(0)
    }
    /// Numbers on the current line; advances.
    fn numbers(&mut self) -> Result<(usize, Vec<f64>), HydroError> {
        let Some(&(n, l)) = self.lines.get(self.pos) else {
            return Err(self.err(0, "unexpected end of file"));
        };
        self.pos += 1;
        let v: Result<Vec<f64>, _> = l.split_whitespace().map(|t| t.parse::<f64>()).collect();
        let v = v.map_err(|e| self.err(n, format!("not a number ({e}): `{}`", l.trim())))?;
        Ok((n, v))
    }
    fn is_keyword(&self) -> Option<&'a str> {
        let l = self.lines.get(self.pos)?.1.trim();
        l.chars()
            .next()
            .filter(|c| c.is_ascii_alphabetic())
            .map(|_| l)
    }
    /// `count` numbers, continuing over lines (used for heading and frequency lists).
    fn take(&mut self, count: usize, mut have: Vec<f64>) -> Result<Vec<f64>, HydroError> {
        while have.len() < count {
            if self.is_keyword().is_some() {
                return Err(self.err(
                    self.cur_line(),
                    format!("expected {count} values, found {}", have.len()),
                ));
            }
            have.extend(self.numbers()?.1);
        }
        have.truncate(count);
        Ok(have)
    }
    /// A 6×6 record: `prefix` leading integers plus 6 values on the first line, 5 more lines.
    fn matrix(&mut self, prefix: usize) -> Result<(usize, Vec<f64>, Matrix6<f64>), HydroError> {
        let (n, first) = self.numbers()?;
        if first.len() != prefix + 6 {
            return Err(self.err(
                n,
                format!("expected {} numbers, found {}", prefix + 6, first.len()),
            ));
        }
        let mut m = Matrix6::zeros();
        for c in 0..6 {
            m[(0, c)] = first[prefix + c];
        }
        for r in 1..6 {
            let (nr, row) = self.numbers()?;
            if row.len() != 6 {
                return Err(self.err(
                    nr,
                    format!("expected 6 numbers in matrix row, found {}", row.len()),
                ));
            }
            for c in 0..6 {
                m[(r, c)] = row[c];
            }
        }
        Ok((n, first[..prefix].to_vec(), m))
    }
}

fn index(t: &Tokens, line: usize, v: f64, n: usize, what: &str) -> Result<usize, HydroError> {
    let i = v.round();
    if (v - i).abs() > 1e-9 || i < 1.0 || i as usize > n {
        return Err(t.err(line, format!("{what} index {v} is not in 1..={n}")));
    }
    Ok(i as usize - 1)
}

/// Parses the text of an `.AH1` file; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<HydroDb, HydroError> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('*'))
        .collect();
    let mut t = Tokens {
        file,
        lines,
        pos: 0,
    };
    let (hl, head) = t.numbers()?;
    if head.len() < 3 {
        return Err(t.err(hl, "header must start with NSTRUCT NHEAD NFREQ"));
    }
    let (nh, nf) = (head[1] as usize, head[2] as usize);
    if nh == 0 || nf == 0 {
        return Err(t.err(hl, "no headings or no frequencies"));
    }
    let rest = head[3..].to_vec();
    let all = t.take(nh + nf, rest)?;
    let (headings, omega) = (all[..nh].to_vec(), all[nh..].to_vec());
    let mut db = HydroDb {
        source: file.to_string(),
        rho: 1025.0,
        g: 9.81,
        depth: f64::INFINITY,
        omega: omega.clone(),
        headings: headings.clone(),
        added_mass: vec![Matrix6::zeros(); nf],
        damping: vec![Matrix6::zeros(); nf],
        added_mass_inf: None,
        stiffness: Matrix6::zeros(),
        excitation: vec![vec![[Complex::new(0.0, 0.0); 6]; nf]; nh],
        drift: None,
        reference_point: Vector3::zeros(),
        mass: None,
    };
    let (mut got_am, mut got_b, mut got_x) =
        (vec![false; nf], vec![false; nf], vec![vec![false; nf]; nh]);
    let mut got_general = false;
    let mut drift = vec![vec![[0.0; 3]; nf]; nh];
    let mut got_drift = vec![vec![false; nf]; nh];
    while t.pos < t.lines.len() {
        let Some(kw) = t.is_keyword() else {
            let l = t.cur_line();
            return Err(t.err(l, "expected a keyword"));
        };
        let kl = t.cur_line();
        t.pos += 1;
        let word = kw
            .split_whitespace()
            .next()
            .unwrap_or("")
            .to_ascii_uppercase();
        let lhfr = word.contains("LF") || word.contains("HF");
        let mut body_lines = Vec::new();
        while t.pos < t.lines.len() && t.is_keyword().is_none() {
            body_lines.push(t.pos);
            t.pos += 1;
        }
        let end = t.pos;
        t.pos = body_lines.first().copied().unwrap_or(end);
        match word.as_str() {
            "GENERAL" => {
                let (n, v) = t.numbers()?;
                if v.len() < 4 {
                    return Err(t.err(n, "GENERAL needs struct, depth, density, gravity"));
                }
                db.depth = if v[1] <= 0.0 { f64::INFINITY } else { v[1] };
                (db.rho, db.g) = (v[2], v[3]);
                if !(900.0..=1100.0).contains(&db.rho) || !(9.0..=10.5).contains(&db.g) {
                    return Err(t.err(
                        n,
                        format!(
                            "implausible density {} or gravity {} (pre-18.2 column order?)",
                            db.rho, db.g
                        ),
                    ));
                }
                got_general = true;
            }
            "COG" => {
                let (n, v) = t.numbers()?;
                if v.len() < 4 {
                    return Err(t.err(n, "COG needs struct, x, y, z"));
                }
                if v[0] as usize == 1 {
                    db.reference_point = Vector3::new(v[1], v[2], v[3]);
                }
            }
            "MASS" | "HYDSTIFFNESS" => {
                let (_, p, m) = t.matrix(1)?;
                if p[0] as usize == 1 {
                    if word == "MASS" {
                        db.mass = Some(m);
                    } else {
                        db.stiffness = m;
                    }
                }
            }
            "ADDEDMASS" | "DAMPING" => {
                while t.pos < end {
                    let (n, p, m) = t.matrix(3)?;
                    if p[0] as usize != 1 || p[1] as usize != 1 {
                        continue;
                    }
                    let f = index(&t, n, p[2], nf, "frequency")?;
                    if word == "ADDEDMASS" {
                        db.added_mass[f] = m;
                        got_am[f] = true;
                    } else {
                        db.damping[f] = m;
                        got_b[f] = true;
                    }
                }
            }
            w if lhfr && w.starts_with("ADDEDMASS") && w.contains("HF") => {
                let (_, _p, m) = t.matrix(if t.lines[t.pos].1.split_whitespace().count() == 9 {
                    3
                } else {
                    2
                })?;
                db.added_mass_inf = Some(m);
            }
            "FORCERAO" => {
                while t.pos < end {
                    let (n, a) = t.numbers()?;
                    if a.len() != 9 {
                        return Err(t.err(n, format!("FORCERAO record needs struct heading freq + 6 amplitudes, found {} numbers", a.len())));
                    }
                    let (np, ph) = t.numbers()?;
                    if ph.len() != 6 {
                        return Err(t.err(np, "FORCERAO phase line needs 6 values (deg)"));
                    }
                    if a[0] as usize != 1 {
                        continue;
                    }
                    let h = index(&t, n, a[1], nh, "heading")?;
                    let f = index(&t, n, a[2], nf, "frequency")?;
                    for d in 0..6 {
                        db.excitation[h][f][d] = Complex::from_polar(a[3 + d], -ph[d].to_radians());
                    }
                    got_x[h][f] = true;
                }
            }
            "FARFIELD" => {
                while t.pos < end {
                    let (n, a) = t.numbers()?;
                    if a.len() != 9 {
                        return Err(t.err(n, format!("FARFIELD record needs struct heading freq + 6 values, found {} numbers", a.len())));
                    }
                    if a[0] as usize != 1 {
                        continue;
                    }
                    let h = index(&t, n, a[1], nh, "heading")?;
                    let f = index(&t, n, a[2], nf, "frequency")?;
                    drift[h][f] = [a[3], a[4], a[8]];
                    got_drift[h][f] = true;
                }
            }
            _ => {}
        }
        if t.pos > end {
            return Err(t.err(kl, format!("block {word} overruns the next keyword")));
        }
        t.pos = end;
    }
    if !got_general {
        return Err(t.err(0, "no GENERAL block (depth, density, gravity)"));
    }
    if let Some(f) = got_am.iter().zip(&got_b).position(|(a, b)| !a || !b) {
        return Err(t.err(
            0,
            format!("ADDEDMASS/DAMPING missing for frequency #{}", f + 1),
        ));
    }
    if got_x.iter().flatten().any(|g| !g) {
        return Err(t.err(0, "FORCERAO missing for some (heading, frequency) pairs"));
    }
    if got_drift.iter().flatten().any(|&g| g) {
        if got_drift.iter().flatten().any(|g| !g) {
            return Err(t.err(0, "FARFIELD missing for some (heading, frequency) pairs"));
        }
        db.drift = Some(drift);
    }
    // AQWA lists headings such as -180..180; keep them sorted (they already are in AQWA files).
    if db.headings.windows(2).any(|w| w[1] <= w[0]) {
        return Err(t.err(hl, "headings must be strictly increasing"));
    }
    db.validate()?;
    Ok(db)
}

/// Reads an `.AH1` file from disk.
pub fn read(path: &Path) -> Result<HydroDb, HydroError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| HydroError::new(path, 0, e.to_string()))?;
    parse(&path.display().to_string(), &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made two-heading, two-frequency file in the AH1 layout.
    fn snippet() -> String {
        let mut s = String::from(
            "* hand-written test file\n* FILE VERSION NO 6\n  1  2  2       0.00000    90.00000\n               0.5000000   1.0000000\nGENERAL\n  1              15.000    1025.000       9.810     0     0\nCOG\n  1               0.000       0.000       3.000\n",
        );
        let mat = |k: &str, rows: usize, base: f64| {
            let mut o = format!("{k}\n");
            for r in 0..rows {
                let pre = if r == 0 {
                    "  1 ".to_string()
                } else {
                    "    ".to_string()
                };
                let vals: Vec<String> = (0..6)
                    .map(|c| format!("{:12.4E}", if r == c { base * (r + 1) as f64 } else { 0.0 }))
                    .collect();
                o += &format!("{pre}{}\n", vals.join(""));
            }
            o
        };
        s += &mat("MASS", 6, 1.0e7);
        s += &mat("HYDSTIFFNESS", 6, 2.0e6);
        for (kw, base) in [("ADDEDMASS", 1.0e6), ("DAMPING", 1.0e5)] {
            s += kw;
            s += "\n";
            for f in 1..=2 {
                for r in 0..6 {
                    let pre = if r == 0 {
                        format!("  1  1 {f:3}")
                    } else {
                        "           ".into()
                    };
                    let vals: Vec<String> = (0..6)
                        .map(|c| format!("{:12.4E}", if r == c { base * f as f64 } else { 0.0 }))
                        .collect();
                    s += &format!("{pre}{}\n", vals.join(""));
                }
            }
        }
        s += "FORCERAO\n";
        for h in 1..=2 {
            for f in 1..=2 {
                s += &format!(
                    "  1 {h:2} {f:3}   1.0E+06  2.0E+06  3.0E+06  4.0E+06  5.0E+06  6.0E+06\n"
                );
                s += "                  30.00      -45.00       90.00        0.00      180.00       10.00\n";
            }
        }
        s += "FARFIELD\n";
        for h in 1..=2 {
            for f in 1..=2 {
                s += &format!(
                    "  1 {h:2} {f:3}  -1.0E+04  {:.1E}  0.0  0.0  0.0  5.0E+05\n",
                    2.0e5 * h as f64
                );
            }
        }
        s += "FINISH\n";
        s
    }

    #[test]
    fn reads_hand_written_ah1() {
        let db = parse("test.AH1", &snippet()).unwrap();
        assert_eq!(db.headings, vec![0.0, 90.0]);
        assert_eq!(db.omega, vec![0.5, 1.0]);
        assert_eq!((db.depth, db.rho, db.g), (15.0, 1025.0, 9.81));
        assert_eq!(db.reference_point, Vector3::new(0.0, 0.0, 3.0));
        assert_eq!(db.mass.unwrap()[(3, 3)], 4.0e7);
        assert_eq!(db.stiffness[(2, 2)], 6.0e6);
        assert_eq!(db.added_mass[1][(4, 4)], 2.0e6);
        assert_eq!(db.damping[0][(0, 0)], 1.0e5);
        let x = db.excitation[1][0];
        assert!((x[0].norm() - 1.0e6).abs() < 1e-3);
        assert!(
            (x[0].arg() + 30f64.to_radians()).abs() < 1e-12,
            "phase sign flipped"
        );
        assert!((x[1].arg() - 45f64.to_radians()).abs() < 1e-12);
        let d = db.drift.as_ref().unwrap();
        assert_eq!(d[1][1], [-1.0e4, 4.0e5, 5.0e5]);
        assert_eq!(d[0][0], [-1.0e4, 2.0e5, 5.0e5]);
    }

    #[test]
    fn truncated_matrix_names_line() {
        let s = snippet().replace("DAMPING\n  1  1   1", "DAMPING\n  1  1   1  1.0");
        let e = parse("bad.AH1", &s).unwrap_err();
        assert!(
            e.line > 0 && e.message.contains("expected 9 numbers"),
            "{e}"
        );
        let s = snippet().replace("    1025.000", "    abc");
        let e = parse("bad.AH1", &s).unwrap_err();
        assert_eq!(e.line, 6, "{e}");
    }

    #[test]
    fn missing_forcerao_is_reported() {
        let s = snippet();
        let cut = s.find("FORCERAO").unwrap();
        let end = s.find("FARFIELD").unwrap();
        let s = format!("{}{}", &s[..cut], &s[end..]);
        let e = parse("x.AH1", &s).unwrap_err();
        assert!(e.message.contains("FORCERAO missing"), "{e}");
    }
}
