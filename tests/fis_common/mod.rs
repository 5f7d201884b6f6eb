//! Shared helpers for the `fis_*` integration tests: locating `../shared` (env
//! `FUZZYMOOR_SHARED`), reading the corpus CSVs, and the Rust stand-ins for `custtip.fis`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use user_force64::fis::{CustomFunctions, MfKind};

/// `../shared` (or `$FUZZYMOOR_SHARED`). `None` (test skipped with a message) when missing,
/// except under `CI=true`, where a missing corpus fails the test.
pub fn shared_dir() -> Option<PathBuf> {
    let p = std::env::var_os("FUZZYMOOR_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    if p.join("fis-corpus").is_dir() {
        return Some(p);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "reference corpus not found at {} (set FUZZYMOOR_SHARED); required under CI=true",
            p.display()
        );
    }
    eprintln!(
        "SKIPPED: reference corpus not found at {} (set FUZZYMOOR_SHARED)",
        p.display()
    );
    None
}

/// Every `.fis` in `fis-corpus/` and `fis-corpus/synthetic/`, sorted.
pub fn corpus_files(shared: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for d in [
        shared.join("fis-corpus"),
        shared.join("fis-corpus/synthetic"),
    ] {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "fis") {
                v.push(p);
            }
        }
    }
    v.sort();
    assert!(v.len() >= 44, "corpus incomplete: {} files", v.len());
    v
}

/// File stem (`tipper`).
pub fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

/// Octave-dialect files MATLAB cannot evaluate (issue #2: must load or fail clearly).
pub const OCTAVE_ONLY: [&str; 2] = ["oct_investment_portfolio", "oct_sugeno_tip_calculator"];

/// Reads a headerless numeric CSV.
pub fn read_csv(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|t| {
                    t.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|_| panic!("{}: bad number {t:?}", path.display()))
                })
                .collect()
        })
        .collect()
}

/// Reads `<name>.ref.csv` (header `in1..inN,out1..outL`): (inputs, outputs) per row.
pub fn read_ref(path: &Path, n_in: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().expect("header");
    assert!(
        header.starts_with("in1"),
        "{}: header {header}",
        path.display()
    );
    lines
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|t| {
                    let t = t.trim();
                    match t {
                        "NaN" | "nan" => f64::NAN,
                        "Inf" | "inf" => f64::INFINITY,
                        "-Inf" | "-inf" => f64::NEG_INFINITY,
                        _ => t.parse().unwrap_or_else(|_| panic!("bad number {t:?}")),
                    }
                })
                .collect();
            (v[..n_in].to_vec(), v[n_in..].to_vec())
        })
        .collect()
}

/// Rust stand-ins for the MATLAB demo custom functions of `custtip.fis`, with the formulas of
/// `../shared/oracle/custom_demo/*.m`.
pub fn custtip_functions() -> CustomFunctions {
    let mut c = CustomFunctions::new();
    // custmf.m: trapmf in disguise. A model that gives it fewer than 4 parameters (the
    // mutation tests make such files) gets NaN, where custmf.m would stop with an index error.
    c.register_mf("custmf", |x, p| {
        let q = |i: usize| p.get(i).copied().unwrap_or(f64::NAN);
        MfKind::Trapmf {
            a: q(0),
            b: q(1),
            c: q(2),
            d: q(3),
        }
        .eval(x)
    });
    // custand.m: y = min(x)^0.5.
    c.register_and("custand", |v| {
        let mut m = v[0];
        for &x in &v[1..] {
            if x < m {
                m = x;
            }
        }
        m.powf(0.5)
    });
    // custor.m: y = probor(x)/2.
    c.register_or("custor", |v| {
        let mut y = v[0];
        for &x in &v[1..] {
            y = y + x - y * x;
        }
        y / 2.0
    });
    // custimp.m: y = (x1.*x2).^2.
    c.register_imp("custimp", |w, m| (w * m).powf(2.0));
    // custagg.m: y = (sum(x)/2).^0.5, column-wise.
    c.register_agg("custagg", |col| {
        let mut s = 0.0;
        for &v in col {
            s += v;
        }
        (s / 2.0).powf(0.5)
    });
    // custdfuz.m: MATLAB centroid / 2 (midpoint when the set is empty).
    c.register_defuzz("custdfuz", |x, mu| {
        let (mut t, mut s) = (0.0, 0.0);
        for (xi, mi) in x.iter().zip(mu) {
            t += mi;
            s += mi * xi;
        }
        if t == 0.0 {
            (x[0] + x[x.len() - 1]) / 2.0 / 2.0
        } else {
            s / t / 2.0
        }
    });
    c
}
