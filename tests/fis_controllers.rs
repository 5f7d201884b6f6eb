//! The shipped controllers `fis/active_mooring_5x5.fis` and `fis/active_mooring_7x7.fis`
//! (documented in `fis/README.md`).
//!
//! * Conformance: our engine matches the committed reference outputs `fis/NAME.ref.csv` (made by
//!   `ci/make_fis_refs.sh` with `../shared/oracle/octave_eval.sh`, cross-checked there against
//!   `../shared/oracle/mlref.py`) within **1e-10 x output range** — the conformance tolerance of
//!   issue #2 ("matches its .ref.csv within 1e-10 x output range"); `fis-format.md` §6 recommends
//!   1e-12 x range; the measured difference is ~1e-15 x range.
//! * Analytic oracles: at the MF vertices exactly one rule fires, with strength 1, and each
//!   output is the centroid of that rule's consequent MF sampled on MATLAB's 101-point grid
//!   (`fis-format.md` §2.1 step 4), computed here from the formula.
//! * The rule tables are the documented formula, the variables are as documented, the files are
//!   in MATLAB `writefis` layout, and the control law raises both coefficients when the ship
//!   leaves the balance position and lowers them when it returns (seed paper §4.1).
//!
//! These tests need nothing from `../shared`: the references are committed in `fis/`.

use std::path::PathBuf;

use user_force64::fis::{Connection, Evaluator, Fis, FisType};

/// Conformance tolerance relative to the output range (issue #2, see the module docs).
const TOL_REL: f64 = 1e-10;

fn fis_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fis")
}

/// (file stem, terms per variable)
const MODELS: [(&str, usize); 2] = [("active_mooring_5x5", 5), ("active_mooring_7x7", 7)];

fn load(stem: &str) -> Fis {
    let p = fis_dir().join(format!("{stem}.fis"));
    Fis::read(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn read_csv(stem: &str, ext: &str) -> Vec<Vec<f64>> {
    let p = fis_dir().join(format!("{stem}.{ext}"));
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, l)| {
            l.split(',')
                .map(|f| {
                    f.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("{}:{}: {e}", p.display(), i + 1))
                })
                .collect()
        })
        .collect()
}

#[test]
fn engine_matches_committed_octave_references() {
    for (stem, _) in MODELS {
        let fis = load(stem);
        let inputs = read_csv(stem, "in.csv");
        let refs = read_csv(stem, "ref.csv");
        assert_eq!(inputs.len(), refs.len(), "{stem}: row counts");
        assert!(inputs.len() >= 150, "{stem}: {} rows", inputs.len());
        for corner in [[0.0, -1.0], [0.0, 1.0], [1.5, -1.0], [1.5, 1.0]] {
            assert!(
                inputs.iter().any(|r| r[..] == corner),
                "{stem}: corner {corner:?} missing"
            );
        }
        let mut ev = Evaluator::new(&fis);
        let mut y = vec![0.0; fis.num_outputs()];
        let mut worst = 0.0_f64;
        let mut out_of_range_rows = 0;
        for (row, (x, want)) in inputs.iter().zip(&refs).enumerate() {
            assert_eq!(x.len(), 2, "{stem}.in.csv:{}", row + 1);
            assert_eq!(want.len(), 2, "{stem}.ref.csv:{}", row + 1);
            let d = ev.eval(x, &mut y).unwrap();
            if d.inputs_out_of_range > 0 {
                out_of_range_rows += 1;
            }
            assert!(!d.no_rule_fired, "{stem}:{}: no rule fired", row + 1);
            for (j, v) in fis.outputs().iter().enumerate() {
                let range = v.range[1] - v.range[0];
                let tol = TOL_REL * if range > 0.0 { range } else { 1.0 };
                let diff = (y[j] - want[j]).abs();
                worst = worst.max(diff / range);
                assert!(
                    diff <= tol,
                    "{stem}.in.csv:{} output {} ({}): engine {} vs octave {} (|diff| {diff:e} > {tol:e})",
                    row + 1,
                    j + 1,
                    v.name,
                    y[j],
                    want[j]
                );
            }
        }
        // The inputs include out-of-range rows on purpose (never clipped, MATLAB semantics).
        assert_eq!(out_of_range_rows, 8, "{stem}: out-of-range rows");
        eprintln!("{stem}: max |engine - octave| / range = {worst:e}");
    }
}

/// Consequent level of the documented tables (`fis/README.md`, "Rule tables"), 1-based:
/// Damp = clamp(s + d), Resilience = clamp(s + trunc(d / 2)), d = r - (n + 1) / 2.
fn table(n: usize, s: usize, r: usize) -> (i32, i32) {
    let (n, s, r) = (n as i32, s as i32, r as i32);
    let d = r - (n + 1) / 2;
    ((s + d).clamp(1, n), (s + d / 2).clamp(1, n))
}

#[test]
fn rule_tables_follow_the_documented_formula() {
    for (stem, n) in MODELS {
        let fis = load(stem);
        assert_eq!(fis.rules().len(), n * n, "{stem}");
        for (k, rule) in fis.rules().iter().enumerate() {
            let (s, r) = (k / n + 1, k % n + 1);
            assert_eq!(
                rule.antecedent,
                vec![s as i32, r as i32],
                "{stem} rule {}",
                k + 1
            );
            let (damp, res) = table(n, s, r);
            assert_eq!(rule.consequent, vec![damp, res], "{stem} rule {}", k + 1);
            assert_eq!(rule.weight, 1.0);
            assert_eq!(rule.connection, Connection::And);
        }
        // The paper's rule forms (seed paper §4.1) at their anchor cells.
        let c = n / 2 + 1; // 'okay' row and 'zero' column (n is odd)
        assert_eq!(
            table(n, c, c),
            (c as i32, c as i32),
            "okay & zero -> unchanged"
        );
        assert_eq!(table(n, n, c), (n as i32, n as i32), "big -> increased");
        assert_eq!(table(n, 1, c), (1, 1), "small -> decreased");
        assert!(
            table(n, c, c + 1).0 > c as i32,
            "okay & rate positive -> increased"
        );
    }
}

#[test]
fn variables_and_methods_are_as_documented() {
    for (stem, n) in MODELS {
        let fis = load(stem);
        assert_eq!(fis.name(), stem);
        assert_eq!(fis.fis_type(), FisType::Mamdani);
        let methods = [
            fis.and_method().to_string(),
            fis.or_method().to_string(),
            fis.imp_method().to_string(),
            fis.agg_method().to_string(),
            fis.defuzz_method().to_string(),
        ];
        assert_eq!(methods, ["min", "max", "min", "max", "centroid"]);
        let names: Vec<&str> = fis
            .inputs()
            .iter()
            .chain(fis.outputs())
            .map(|v| v.name.as_str())
            .collect();
        assert_eq!(names, ["SD", "rate", "Damp", "Resilience"]);
        let ranges: Vec<[f64; 2]> = fis
            .inputs()
            .iter()
            .chain(fis.outputs())
            .map(|v| v.range)
            .collect();
        assert_eq!(ranges, [[0.0, 1.5], [-1.0, 1.0], [0.0, 1.0], [0.0, 1.0]]);
        for v in fis.inputs() {
            let kinds: Vec<&str> = v.mfs.iter().map(|m| m.kind.type_name()).collect();
            assert_eq!(kinds.len(), n);
            assert_eq!(kinds[0], "zmf", "{stem} {}: open lower shoulder", v.name);
            assert_eq!(
                kinds[n - 1],
                "smf",
                "{stem} {}: open upper shoulder",
                v.name
            );
            assert!(kinds[1..n - 1].iter().all(|&k| k == "trimf"));
        }
        for v in fis.outputs() {
            assert_eq!(v.mfs.len(), n);
            assert!(v.mfs.iter().all(|m| m.kind.type_name() == "trimf"));
        }
    }
}

#[test]
fn files_are_in_writefis_layout() {
    for (stem, _) in MODELS {
        let path = fis_dir().join(format!("{stem}.fis"));
        let text = std::fs::read_to_string(&path).unwrap();
        let fis = Fis::parse(&text, stem).unwrap();
        // The engine's writer emits MATLAB writefis layout with shortest round-trip numbers;
        // the %.15g parameters of these files are already shortest, so the text is identical.
        assert_eq!(fis.to_fis_string(), text, "{stem}");
    }
}

/// MATLAB's 101-point output grid on [0, 1] (`lo + k * step`, fis-format.md §2.1).
fn grid() -> Vec<f64> {
    (0..101).map(|k| k as f64 * (1.0 / 100.0)).collect()
}

fn trimf(x: f64, a: f64, b: f64, c: f64) -> f64 {
    ((x - a) / (b - a)).min((c - x) / (c - b)).max(0.0)
}

#[test]
fn at_mf_vertices_one_rule_fires_and_outputs_are_consequent_centroids() {
    for (stem, n) in MODELS {
        let fis = load(stem);
        let mut ev = Evaluator::new(&fis);
        let mut y = [0.0; 2];
        let step = 1.0 / (n - 1) as f64;
        for s in 1..=n {
            for r in 1..=n {
                // Vertices: the peaks of the SD terms on [0, 1], of the rate terms on [-1, 1].
                let x = [(s - 1) as f64 * step, -1.0 + 2.0 * (r - 1) as f64 * step];
                let d = ev.eval(&x, &mut y).unwrap();
                assert!(d.is_clean());
                let w = ev.rule_strengths();
                let k = (s - 1) * n + (r - 1);
                for (i, &wi) in w.iter().enumerate() {
                    // Vertices are rounded to 15 digits in the file: strengths are 1 or 0 to
                    // within 1e-14.
                    let want = if i == k { 1.0 } else { 0.0 };
                    assert!(
                        (wi - want).abs() < 1e-14,
                        "{stem} at {x:?}: w{} = {wi}",
                        i + 1
                    );
                }
                let (damp, res) = table(n, s, r);
                for (j, level) in [damp, res].into_iter().enumerate() {
                    let c = (level - 1) as f64 * step;
                    let (num, den) = grid().iter().fold((0.0, 0.0), |(a, b), &g| {
                        let m = trimf(g, c - step, c, c + step);
                        (a + g * m, b + m)
                    });
                    let want = num / den;
                    assert!(
                        (y[j] - want).abs() < 1e-12,
                        "{stem} at {x:?} output {}: {} vs centroid {want}",
                        j + 1,
                        y[j]
                    );
                }
            }
        }
    }
}

#[test]
fn leaving_raises_and_returning_lowers_the_coefficients() {
    // Seed paper §4.1: "when the ship exceeds the balance position ... or tends towards doing
    // so, the mooring coefficient is increased; the mooring coefficient is reduced when the ship
    // approaches the motion equilibrium position or tends towards doing so."
    for (stem, _) in MODELS {
        let fis = load(stem);
        let mut ev = Evaluator::new(&fis);
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        let mut strictly = 0;
        let mut worst_dip = 0.0_f64;
        let sd: Vec<f64> = (0..=60).map(|i| 1.5 * i as f64 / 60.0).collect();
        let rate: Vec<f64> = (0..=40).map(|j| -1.0 + 2.0 * j as f64 / 40.0).collect();
        for &x in &sd {
            for &r in rate.iter().filter(|&&r| r > 0.0) {
                ev.eval(&[x, r], &mut a).unwrap();
                ev.eval(&[x, -r], &mut b).unwrap();
                for j in 0..2 {
                    assert!(
                        a[j] >= b[j],
                        "{stem}: SD {x} output {}: leaving {} < returning {}",
                        j + 1,
                        a[j],
                        b[j]
                    );
                    if a[j] > b[j] + 1e-3 {
                        strictly += 1;
                    }
                }
            }
            // Along rate and along SD the outputs rise, up to the centroid ripple of a min/max
            // Mamdani system (measured < 0.0096 x range; a wrong table entry gives >= 0.1).
            for w in rate.windows(2) {
                ev.eval(&[x, w[0]], &mut a).unwrap();
                ev.eval(&[x, w[1]], &mut b).unwrap();
                for j in 0..2 {
                    worst_dip = worst_dip.max(a[j] - b[j]);
                }
            }
        }
        for &r in &rate {
            for w in sd.windows(2) {
                ev.eval(&[w[0], r], &mut a).unwrap();
                ev.eval(&[w[1], r], &mut b).unwrap();
                for j in 0..2 {
                    worst_dip = worst_dip.max(a[j] - b[j]);
                }
            }
        }
        assert!(strictly > 100, "{stem}: rate barely matters ({strictly})");
        assert!(
            worst_dip < 0.012,
            "{stem}: outputs fall by {worst_dip} along a rising input"
        );
        // Well beyond the ranges the open shoulders (zmf/smf) still fire: no midpoint fallback.
        let d = ev.eval(&[50.0, 50.0], &mut a).unwrap();
        assert!(!d.no_rule_fired && d.inputs_out_of_range == 2);
        assert!(
            a[0] > 0.9 && a[1] > 0.9,
            "{stem}: far outside -> highest level: {a:?}"
        );
    }
}
