//! AQWA `.AH1` import on real files (`data/aqwa/`, WEC-Sim, Apache-2.0; see its README):
//! `aqwa-harness hydro inspect --json` against the expected documents of an independent reader,
//! malformed copies rejected with `error: FILE:LINE: cause` and exit 2, and a cross-check of the
//! import against the AQWA-LINE listing (`.LIS`) of the same run at the listing's print precision.

use std::path::{Path, PathBuf};
use std::process::Command;

use aqwa_harness::hydro::aqwa::Ah1File;
use nalgebra::{DMatrix, Matrix6};
use serde_json::Value;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/aqwa")
        .join(name)
}

fn harness(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aqwa-harness"))
        .args(args)
        .output()
        .expect("run aqwa-harness")
}

/// Largest magnitude of the numbers in `v`.
fn max_abs(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().unwrap().abs(),
        Value::Array(a) => a.iter().map(max_abs).fold(0.0, f64::max),
        _ => 0.0,
    }
}

/// Compares `ours` with `want`: keys, types, shapes and nulls exactly; integers equal; numbers
/// within 1e-6·|want| + 1e-9·(largest |want| of the top-level field).
fn compare(ours: &Value, want: &Value, path: &str, scale: f64, errors: &mut Vec<String>) {
    match (ours, want) {
        (Value::Object(o), Value::Object(w)) => {
            for (k, wv) in w {
                let Some(ov) = o.get(k) else {
                    errors.push(format!("{path}.{k}: missing"));
                    continue;
                };
                let s = if path.is_empty() { max_abs(wv) } else { scale };
                compare(ov, wv, &format!("{path}.{k}"), s, errors);
            }
        }
        (Value::Array(o), Value::Array(w)) => {
            if o.len() != w.len() {
                errors.push(format!("{path}: length {} ≠ {}", o.len(), w.len()));
                return;
            }
            for (i, (a, b)) in o.iter().zip(w).enumerate() {
                compare(a, b, &format!("{path}[{i}]"), scale, errors);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            if b.is_i64() && !a.is_i64() {
                errors.push(format!("{path}: {a} is not an integer"));
            }
            let (x, y) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (x - y).abs() > 1e-6 * y.abs() + 1e-9 * scale {
                errors.push(format!("{path}: {x} ≠ {y}"));
            }
        }
        (a, b) if a == b => {}
        (a, b) => errors.push(format!("{path}: {a} ≠ {b} (type or value)")),
    }
}

#[test]
fn inspect_matches_the_expected_documents() {
    for name in ["cylinder.AH1", "two_body_2020R2.AH1"] {
        let file = data(name);
        let out = harness(&["hydro", "inspect", file.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{name}: {out:?}");
        assert!(out.stderr.is_empty(), "{name}: stderr {:?}", out.stderr);
        let ours: Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
        let want: Value = serde_json::from_str(
            &std::fs::read_to_string(data(&format!("expected/{name}.json"))).unwrap(),
        )
        .unwrap();
        let mut errors = Vec::new();
        compare(&ours, &want, "", 0.0, &mut errors);
        assert!(
            errors.is_empty(),
            "{name}: {} differences, first: {:?}",
            errors.len(),
            &errors[..errors.len().min(10)]
        );
    }
}

#[test]
fn inspect_without_json_summarises() {
    let out = harness(&[
        "hydro",
        "inspect",
        data("two_body_2020R2.AH1").to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("structures     2"), "{text}");
    assert!(text.contains("AQWA-LINE 2020 R2"), "{text}");
    assert!(text.contains("coupled to other structures"), "{text}");
}

/// Writes `text` to a temporary file named `name` and runs inspect on it.
fn inspect_bytes(name: &str, bytes: &[u8]) -> (PathBuf, std::process::Output) {
    let dir = std::env::temp_dir().join(format!("hydro-ah1-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    let out = harness(&["hydro", "inspect", p.to_str().unwrap(), "--json"]);
    (p, out)
}

#[test]
fn malformed_copies_exit_2_with_file_and_line() {
    let real = std::fs::read_to_string(data("cylinder.AH1")).unwrap();
    let lines: Vec<&str> = real.lines().collect();
    let forcerao = lines.iter().position(|l| *l == "FORCERAO").unwrap();
    // Truncated at a record boundary inside FORCERAO.
    let truncated = lines[..forcerao + 1 + 2 * 70].join("\n") + "\n";
    // One numeric token corrupted (a letter O for a zero), on a known line.
    let bad_line = forcerao + 1 + 2 * 10 + 1; // 0-based: a phase line
    let mut corrupted: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    corrupted[bad_line] = corrupted[bad_line].replacen('0', "O", 1);
    let corrupted = corrupted.join("\n") + "\n";
    // A section header deleted: DAMPING's records run into ADDEDMASS.
    let deleted = real.replacen("\nDAMPING\n", "\n", 1);
    let cases = [
        ("truncated.AH1", truncated, None, "FORCERAO: no record"),
        (
            "corrupted.AH1",
            corrupted,
            Some(bad_line + 1),
            "not a number",
        ),
        ("deleted.AH1", deleted, None, "given twice"),
    ];
    for (name, text, line, cause) in cases {
        let (path, out) = inspect_bytes(name, text.as_bytes());
        assert_eq!(out.status.code(), Some(2), "{name}: {out:?}");
        assert!(out.stdout.is_empty(), "{name}: stdout must be empty");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        let prefix = match line {
            Some(l) => format!("error: {}:{l}: ", path.display()),
            None => format!("error: {}:", path.display()),
        };
        assert!(err.starts_with(&prefix), "{name}: {err}");
        assert!(err.contains(cause), "{name}: {err}");
    }
    // Unreadable file.
    let out = harness(&["hydro", "inspect", "/nonexistent/x.AH1", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: /nonexistent/x.AH1: "));
}

#[test]
fn crlf_copy_with_a_gbk_comment_reads_the_same() {
    let real = std::fs::read(data("cylinder.AH1")).unwrap();
    let mut bytes = Vec::new();
    // The run path of the first comment in GBK (研究), CRLF line endings.
    for (i, line) in real.split(|&b| b == b'\n').enumerate() {
        if i > 0 {
            bytes.extend_from_slice(b"\r\n");
        }
        if i == 0 {
            bytes.extend_from_slice(b"* RUN:E:\\\xD1\xD0\xBE\xBF\\ANALYSIS");
        } else {
            bytes.extend_from_slice(line);
        }
    }
    let a = Ah1File::parse("x.AH1", &bytes).unwrap();
    let b = Ah1File::read(&data("cylinder.AH1")).unwrap();
    assert_eq!(a.to_json()["added_mass"], b.to_json()["added_mass"]);
    assert_eq!(a.excitation_phase_deg, b.excitation_phase_deg);
}

// ---------------------------------------------------------------------------------------------
// The .LIS cross-check.

/// Half a unit in the last digit of `v` printed with `sig` significant digits.
fn half_unit(v: f64, sig: i32) -> f64 {
    if v == 0.0 {
        return 0.5 * 10f64.powi(-30);
    }
    0.5 * 10f64.powi(v.abs().log10().floor() as i32 - (sig - 1))
}

const DOFS: [&str; 6] = ["X", "Y", "Z", "RX", "RY", "RZ"];

/// The 6×6 table whose rows are labelled X … RZ, first row at or after line `from`; returns it and
/// the line after its last row.
fn labelled_table(lines: &[&str], from: usize) -> (Matrix6<f64>, usize) {
    let mut m = Matrix6::zeros();
    let mut r = 0;
    let mut i = from;
    while r < 6 {
        let f: Vec<&str> = lines[i].split_whitespace().collect();
        if f.len() == 7 && f[0] == DOFS[r] {
            for c in 0..6 {
                m[(r, c)] = f[c + 1].parse().unwrap();
            }
            r += 1;
        }
        i += 1;
    }
    (m, i)
}

/// Index of the first line at or after `from` that contains `needle`.
fn find(lines: &[&str], from: usize, needle: &str) -> usize {
    from + lines[from..]
        .iter()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{needle:?} not found after line {from}"))
}

/// Compares a listing 6×6 table with the import (both printed with 5 significant digits): half a
/// unit of each printing, plus 1e-7 × the largest entry for the tiny cross terms.
fn assert_table(what: &str, lis: &Matrix6<f64>, ah1: &Matrix6<f64>) -> usize {
    let floor = 1e-7 * lis.amax();
    for r in 0..6 {
        for c in 0..6 {
            let (a, b) = (ah1[(r, c)], lis[(r, c)]);
            let tol = half_unit(a, 5) + half_unit(b, 5) + floor;
            assert!(
                (a - b).abs() <= tol,
                "{what} [{}][{}]: AH1 {a} vs LIS {b}",
                DOFS[r],
                DOFS[c]
            );
        }
    }
    36
}

fn block(m: &DMatrix<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| m[(r, c)])
}

#[test]
fn import_agrees_with_the_listing_of_the_same_run() {
    let ah1 = Ah1File::read(&data("cylinder.AH1")).unwrap();
    let lis_bytes = std::fs::read(data("cylinder.LIS")).unwrap();
    let lis_text: String = lis_bytes.iter().map(|&b| char::from(b)).collect();
    let lines: Vec<&str> = lis_text.lines().collect();
    let mut compared = 0;

    // Hydrostatic stiffness: the STIFFNESS MATRIX of the hydrodynamic parameters.
    let hydro = find(
        &lines,
        0,
        "H Y D R O D Y N A M I C   P A R A M E T E R S   F O R",
    );
    let (k, _) = labelled_table(&lines, find(&lines, hydro, "STIFFNESS MATRIX"));
    compared += assert_table("stiffness", &k, &ah1.structures[0].hydrostatic_stiffness);

    // Added mass and damping at every frequency.
    let low_high = find(&lines, 0, "L O W   &   H I G H");
    let mut f = 0;
    let mut i = hydro;
    while let Some(p) = lines[i..low_high]
        .iter()
        .position(|l| l.contains("WAVE PERIOD =") && l.contains("WAVE FREQUENCY ="))
    {
        let at = i + p;
        let omega: f64 = lines[at]
            .split("WAVE FREQUENCY =")
            .nth(1)
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert!(
            (omega - ah1.frequencies[f]).abs() <= 5e-5 + 1e-12,
            "frequency {f}: LIS {omega} vs AH1 {}",
            ah1.frequencies[f]
        );
        let (a, next) = labelled_table(&lines, find(&lines, at, "ADDED  MASS"));
        let (b, next) = labelled_table(&lines, find(&lines, next, "DAMPING"));
        compared += assert_table(
            &format!("added mass, ω #{}", f + 1),
            &a,
            &block(&ah1.added_mass[f]),
        );
        compared += assert_table(
            &format!("damping, ω #{}", f + 1),
            &b,
            &block(&ah1.damping[f]),
        );
        f += 1;
        i = next;
    }
    assert_eq!(f, ah1.frequencies.len(), "one listing table per frequency");

    // Low- and high-frequency matrices.
    let lf = find(&lines, low_high, "WAVE FREQUENCY =");
    let (a, next) = labelled_table(&lines, find(&lines, lf, "ADDED MASS"));
    let (b, next) = labelled_table(&lines, find(&lines, next, "DAMPING"));
    let hf = find(&lines, next, "WAVE FREQUENCY =");
    assert!(lines[hf].contains("100.0000"), "{}", lines[hf]);
    let (c, _) = labelled_table(&lines, find(&lines, hf, "ADDED MASS"));
    compared += assert_table(
        "low-frequency added mass",
        &a,
        &block(ah1.added_mass_low_frequency.as_ref().unwrap()),
    );
    compared += assert_table(
        "low-frequency damping",
        &b,
        &block(ah1.damping_low_frequency.as_ref().unwrap()),
    );
    compared += assert_table(
        "high-frequency added mass",
        &c,
        &block(ah1.added_mass_infinite.as_ref().unwrap()),
    );

    // Froude-Krylov + diffraction force RAOs: amplitude with 3 significant digits, phase 0.01°.
    let mut tables = 0;
    let mut from = 0;
    let mut worst_phase: f64 = 0.0;
    while let Some(p) = lines[from..]
        .iter()
        .position(|l| l.contains("FROUDE KRYLOV + DIFFRACTION FORCES-VARIATION"))
    {
        let title = from + p;
        let mut heading = None;
        let mut fi = 0;
        let mut j = title + 1;
        while fi < ah1.frequencies.len() {
            let fields: Vec<&str> = lines[j].split_whitespace().collect();
            j += 1;
            let nums: Option<Vec<f64>> = fields.iter().map(|t| t.parse().ok()).collect();
            let Some(nums) = nums else { continue };
            let vals = match nums.len() {
                15 => {
                    heading = Some(nums[2]);
                    &nums[3..]
                }
                14 => &nums[2..],
                _ => continue,
            };
            let beta = heading.expect("direction on the first row");
            let h = ah1
                .headings
                .iter()
                .position(|x| (x - beta).abs() < 0.006)
                .unwrap_or_else(|| panic!("direction {beta} not in the AH1 headings"));
            assert!((nums[1] - ah1.frequencies[fi]).abs() <= 5e-4 + 1e-12);
            for d in 0..6 {
                let (amp, ph) = (vals[2 * d], vals[2 * d + 1]);
                let a = ah1.excitation_amplitude[0][h][fi][d];
                let tol = half_unit(amp, 3) + half_unit(a, 5);
                assert!(
                    (a - amp).abs() <= tol,
                    "force amplitude heading {beta} ω #{} {}: AH1 {a} vs LIS {amp}",
                    fi + 1,
                    DOFS[d]
                );
                let p = ah1.excitation_phase_deg[0][h][fi][d];
                let diff = ((p - ph + 180.0).rem_euclid(360.0) - 180.0).abs();
                // Both print 2 decimals of the same value: each rounds by at most half a unit.
                assert!(
                    diff <= 0.01 + 1e-9,
                    "force phase heading {beta} ω #{} {}: AH1 {p} vs LIS {ph}",
                    fi + 1,
                    DOFS[d]
                );
                worst_phase = worst_phase.max(diff);
                compared += 2;
            }
            fi += 1;
        }
        tables += 1;
        from = j;
    }
    assert_eq!(tables, ah1.headings.len(), "one force table per heading");
    assert!(compared > 5000, "{compared} values compared");
    assert!(worst_phase <= 0.01 + 1e-9);
}
