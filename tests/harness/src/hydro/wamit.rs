//! Reader for WAMIT-format output files `.1` (added mass, damping), `.3` (excitation),
//! `.hst` (hydrostatics) and `.8` (far-field mean drift), as written by WAMIT and by Capytaine's
//! `export_to_wamit`.
//!
//! Normalisation (hydro-model.md §6, WAMIT manual conventions): with ρ, g and length scale L,
//! * `.1`: `PER I J Ā [B̄]`, A = Ā ρ L^k, B = B̄ ρ ω L^k, k = 3 / 4 / 5 for
//!   translation–translation / mixed / rotation–rotation; PER = 0 means ω = ∞ (A∞) and PER = −1
//!   means ω = 0 (rows carry Ā only, ω = 0 rows are ignored);
//! * `.3`: `PER β I |X̄| phase Re Im`, X = X̄ ρ g L^m, m = 2 for forces and 3 for moments;
//! * `.hst`: `I J C̄`, C = C̄ ρ g L^k, k = 2 / 3 / 4 (heave / mixed / rotations). Capytaine 3.0's
//!   exporter uses 3 / 4 / 5 instead; both agree for L = 1, the value used by the project;
//! * `.8`: `PER β1 β2 I |F̄| phase Re Im`, F = F̄ ρ g L^k per unit amplitude squared, k = 1 for
//!   forces and 2 for moments; only β1 = β2 rows (mean drift) and I = 1, 2, 6 are used.
//!
//! WAMIT's `e^{+iωt}` phase convention is the one of [`super::HydroDb`]; phases are relative to
//! the incident wave at the origin of the WAMIT body axes.

use super::{HydroDb, HydroError};
use nalgebra::{Complex, Matrix6, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

/// Dimensional constants and the geometry that the WAMIT files do not carry.
#[derive(Debug, Clone, Copy)]
pub struct WamitOptions {
    /// Water density (kg/m³) used for the normalisation.
    pub rho: f64,
    /// Gravity (m/s²) used for the normalisation.
    pub g: f64,
    /// WAMIT length scale ULEN (m).
    pub length: f64,
    /// Water depth (m), `f64::INFINITY` for deep water.
    pub depth: f64,
    /// Reference point (rotation centre) of the coefficients, body axes relative to midship on
    /// the waterline (m).
    pub reference_point: Vector3<f64>,
}

fn is_rot(i: usize) -> bool {
    i >= 3
}

fn parse_fields(file: &str, lineno: usize, line: &str, min: usize) -> Result<Vec<f64>, HydroError> {
    let v: Result<Vec<f64>, _> = line.split_whitespace().map(|t| t.parse::<f64>()).collect();
    let v = v.map_err(|e| {
        HydroError::new(
            file,
            lineno,
            format!("not a number ({e}): `{}`", line.trim()),
        )
    })?;
    if v.len() < min {
        return Err(HydroError::new(
            file,
            lineno,
            format!("expected at least {min} columns, found {}", v.len()),
        ));
    }
    Ok(v)
}

fn dof_index(file: &str, lineno: usize, v: f64) -> Result<usize, HydroError> {
    let i = v.round();
    if (v - i).abs() > 1e-9 || !(1.0..=6.0).contains(&i) {
        return Err(HydroError::new(
            file,
            lineno,
            format!("mode index {v} is not in 1..=6"),
        ));
    }
    Ok(i as usize - 1)
}

/// Key for frequencies read from periods (exact text round trip is not guaranteed, so group
/// by a rounded value).
fn key(x: f64) -> i64 {
    (x * 1e7).round() as i64
}

fn omega_of_period(per: f64) -> f64 {
    if per == 0.0 {
        f64::INFINITY
    } else if per < 0.0 {
        0.0
    } else {
        2.0 * std::f64::consts::PI / per
    }
}

/// Parses WAMIT files given as `(name, text)` pairs (name used in error messages).
pub fn parse(
    opts: &WamitOptions,
    file1: (&str, &str),
    file3: (&str, &str),
    hst: (&str, &str),
    file8: Option<(&str, &str)>,
) -> Result<HydroDb, HydroError> {
    let (rho, g, l) = (opts.rho, opts.g, opts.length);
    // ---- .1
    let (name1, text1) = file1;
    let mut am: BTreeMap<i64, (f64, Matrix6<f64>, Matrix6<f64>)> = BTreeMap::new();
    let mut ainf: Option<Matrix6<f64>> = None;
    for (n, line) in text1.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let v = parse_fields(name1, n + 1, line, 4)?;
        let (i, j) = (
            dof_index(name1, n + 1, v[1])?,
            dof_index(name1, n + 1, v[2])?,
        );
        let k = 3 + is_rot(i) as i32 + is_rot(j) as i32;
        let w = omega_of_period(v[0]);
        let a = v[3] * rho * l.powi(k);
        if w.is_infinite() {
            ainf.get_or_insert_with(Matrix6::zeros)[(i, j)] = a;
        } else if w > 0.0 {
            if v.len() < 5 {
                return Err(HydroError::new(
                    name1,
                    n + 1,
                    "finite-period row without damping column",
                ));
            }
            let e = am
                .entry(key(w))
                .or_insert((w, Matrix6::zeros(), Matrix6::zeros()));
            e.1[(i, j)] = a;
            e.2[(i, j)] = v[4] * rho * w * l.powi(k);
        }
    }
    if am.is_empty() {
        return Err(HydroError::new(
            name1,
            0,
            "no finite-frequency added-mass rows",
        ));
    }
    let omega: Vec<f64> = am.values().map(|e| e.0).collect();
    let added_mass: Vec<_> = am.values().map(|e| e.1).collect();
    let damping: Vec<_> = am.values().map(|e| e.2).collect();
    let fkeys: Vec<i64> = am.keys().copied().collect();
    let find_freq = |name: &str, n: usize, w: f64| -> Result<usize, HydroError> {
        fkeys.binary_search(&key(w)).map_err(|_| {
            HydroError::new(
                name,
                n,
                format!("frequency {w:.6} rad/s is not in the .1 file"),
            )
        })
    };
    // ---- .3
    let (name3, text3) = file3;
    let mut rows3: Vec<(f64, usize, usize, Complex<f64>)> = Vec::new();
    let mut heads: Vec<f64> = Vec::new();
    for (n, line) in text3.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let v = parse_fields(name3, n + 1, line, 5)?;
        let w = omega_of_period(v[0]);
        if !(w.is_finite() && w > 0.0) {
            continue;
        }
        let fi = find_freq(name3, n + 1, w)?;
        let d = dof_index(name3, n + 1, v[2])?;
        let m = if is_rot(d) { 3 } else { 2 };
        let scale = rho * g * l.powi(m);
        let x = if v.len() >= 7 {
            Complex::new(v[5], v[6])
        } else {
            Complex::from_polar(v[3], v[4].to_radians())
        } * scale;
        if !heads.iter().any(|&h| (h - v[1]).abs() < 1e-6) {
            heads.push(v[1]);
        }
        rows3.push((v[1], fi, d, x));
    }
    heads.sort_by(|a, b| a.total_cmp(b));
    let hidx = |b: f64| heads.iter().position(|&h| (h - b).abs() < 1e-6);
    let mut excitation = vec![vec![[Complex::new(0.0, 0.0); 6]; omega.len()]; heads.len()];
    let mut seen = vec![vec![false; omega.len()]; heads.len()];
    for (b, fi, d, x) in rows3 {
        let h = hidx(b).expect("heading registered above");
        excitation[h][fi][d] = x;
        seen[h][fi] = true;
    }
    if let Some((h, f)) = seen
        .iter()
        .enumerate()
        .find_map(|(h, r)| r.iter().position(|s| !s).map(|f| (h, f)))
    {
        return Err(HydroError::new(
            name3,
            0,
            format!(
                "no excitation for heading {}° at ω = {:.4} rad/s",
                heads[h], omega[f]
            ),
        ));
    }
    // ---- .hst
    let (namehst, texthst) = hst;
    let mut stiffness = Matrix6::zeros();
    for (n, line) in texthst.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let v = parse_fields(namehst, n + 1, line, 3)?;
        let (i, j) = (
            dof_index(namehst, n + 1, v[0])?,
            dof_index(namehst, n + 1, v[1])?,
        );
        let k = 2 + is_rot(i) as i32 + is_rot(j) as i32;
        stiffness[(i, j)] = v[2] * rho * g * l.powi(k);
    }
    // ---- .8
    let drift = match file8 {
        None => None,
        Some((name8, text8)) => {
            let mut d = vec![vec![[0.0f64; 3]; omega.len()]; heads.len()];
            let mut seen8 = vec![vec![false; omega.len()]; heads.len()];
            for (n, line) in text8.lines().enumerate() {
                if line.trim().is_empty() {
                    continue;
                }
                let v = parse_fields(name8, n + 1, line, 6)?;
                if (v[1] - v[2]).abs() > 1e-6 {
                    continue;
                }
                let w = omega_of_period(v[0]);
                if !(w.is_finite() && w > 0.0) {
                    continue;
                }
                let Some(h) = hidx(v[1]) else { continue };
                let fi = find_freq(name8, n + 1, w)?;
                let mode = dof_index(name8, n + 1, v[3])?;
                let re = if v.len() >= 8 {
                    v[6]
                } else {
                    v[4] * v[5].to_radians().cos()
                };
                let (slot, k) = match mode {
                    0 => (0, 1),
                    1 => (1, 1),
                    5 => (2, 2),
                    _ => continue,
                };
                d[h][fi][slot] = re * rho * g * l.powi(k);
                seen8[h][fi] = true;
            }
            if seen8.iter().flatten().any(|s| !s) {
                return Err(HydroError::new(
                    name8,
                    0,
                    "mean drift missing for some (heading, frequency) pairs",
                ));
            }
            Some(d)
        }
    };
    let db = HydroDb {
        source: name1.to_string(),
        rho,
        g,
        depth: opts.depth,
        omega,
        headings: heads,
        added_mass,
        damping,
        added_mass_inf: ainf,
        stiffness,
        excitation,
        drift,
        reference_point: opts.reference_point,
        mass: None,
    };
    db.validate()?;
    Ok(db)
}

/// Reads `PREFIX.1`, `PREFIX.3`, `PREFIX.hst` and, if present, `PREFIX.8`.
pub fn read(prefix: &Path, opts: &WamitOptions) -> Result<HydroDb, HydroError> {
    let with_ext = |ext: &str| {
        let mut s = prefix.as_os_str().to_owned();
        s.push(ext);
        std::path::PathBuf::from(s)
    };
    let load =
        |p: &Path| std::fs::read_to_string(p).map_err(|e| HydroError::new(p, 0, e.to_string()));
    let (p1, p3, ph, p8) = (
        with_ext(".1"),
        with_ext(".3"),
        with_ext(".hst"),
        with_ext(".8"),
    );
    let (t1, t3, th) = (load(&p1)?, load(&p3)?, load(&ph)?);
    let t8 = if p8.exists() { Some(load(&p8)?) } else { None };
    let (n1, n3, nh, n8) = (
        p1.display().to_string(),
        p3.display().to_string(),
        ph.display().to_string(),
        p8.display().to_string(),
    );
    let mut db = parse(
        opts,
        (&n1, &t1),
        (&n3, &t3),
        (&nh, &th),
        t8.as_deref().map(|t| (n8.as_str(), t)),
    )?;
    db.source = prefix.display().to_string();
    Ok(db)
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPTS: WamitOptions = WamitOptions {
        rho: 1025.0,
        g: 9.81,
        length: 1.0,
        depth: 15.0,
        reference_point: Vector3::new(0.0, 0.0, 0.0),
    };

    #[test]
    fn dimensional_conversion_and_special_periods() {
        let p = 2.0 * std::f64::consts::PI / 0.5; // ω = 0.5
        let f1 = format!(
            "-1.0 3 3 9.0\n0.0 3 3 2.0\n0.0 4 4 3.0\n{p} 3 3 4.0 0.5\n{p} 4 4 5.0 0.25\n{p} 2 4 1.0 0.1\n"
        );
        let f3 = format!("{p} 90.0 3 2.0 90.0 0.0 2.0\n{p} 90.0 4 1.0 0.0 1.0 0.0\n");
        let hst = "3 3 100.0\n4 4 10.0\n";
        let f8 = format!(
            "{p} 90.0 90.0 2 3.0 0.0 3.0 0.0\n{p} 90.0 0.0 2 7.0 0.0 7.0 0.0\n{p} 90.0 90.0 1 0.0 0.0 0.0 0.0\n{p} 90.0 90.0 6 0.0 0.0 0.0 0.0\n"
        );
        let db = parse(
            &OPTS,
            ("a.1", &f1),
            ("a.3", &f3),
            ("a.hst", hst),
            Some(("a.8", &f8)),
        )
        .unwrap();
        assert_eq!(db.omega.len(), 1);
        assert!((db.omega[0] - 0.5).abs() < 1e-12);
        let rho = 1025.0;
        let rg = rho * 9.81;
        assert!((db.added_mass[0][(2, 2)] - 4.0 * rho).abs() < 1e-6);
        assert!((db.damping[0][(2, 2)] - 0.5 * rho * 0.5).abs() < 1e-9);
        assert!((db.damping[0][(3, 3)] - 0.25 * rho * 0.5).abs() < 1e-9);
        let ainf = db.added_mass_inf.unwrap();
        assert!((ainf[(2, 2)] - 2.0 * rho).abs() < 1e-9 && (ainf[(3, 3)] - 3.0 * rho).abs() < 1e-9);
        assert!((db.excitation[0][0][2] - Complex::new(0.0, 2.0 * rg)).norm() < 1e-6);
        assert!((db.excitation[0][0][3] - Complex::new(rg, 0.0)).norm() < 1e-6);
        assert!((db.stiffness[(2, 2)] - 100.0 * rg).abs() < 1e-6);
        assert_eq!(db.drift.as_ref().unwrap()[0][0], [0.0, 3.0 * rg, 0.0]);
    }

    #[test]
    fn bad_number_names_file_and_line() {
        let e = parse(
            &OPTS,
            ("x.1", "6.28 3 3 1.0 1.0\n6.28 3 x 1 1\n"),
            ("x.3", ""),
            ("x.hst", ""),
            None,
        )
        .unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.to_string().starts_with("x.1:2:"), "{e}");
        let e = parse(
            &OPTS,
            ("x.1", "6.28 3 9 1.0 1.0\n"),
            ("x.3", ""),
            ("x.hst", ""),
            None,
        )
        .unwrap_err();
        assert!(e.message.contains("1..=6"), "{e}");
    }

    #[test]
    fn missing_excitation_is_reported() {
        let f1 = "6.283185307 3 3 1.0 1.0\n3.14159265 3 3 1.0 1.0\n";
        let f3 = "6.283185307 90 3 1 0 1 0\n";
        let e = parse(&OPTS, ("x.1", f1), ("x.3", f3), ("x.hst", ""), None).unwrap_err();
        assert!(e.message.contains("no excitation"), "{e}");
    }
}
