//! Property tests (proptest) of the fuzzy engine (issue #2):
//! * every built-in MF returns a value in [0, 1] for any finite input and any parameters the
//!   reader accepts (domain: |values| ≤ 1e150 — beyond that the MATLAB formulas themselves can
//!   overflow intermediate differences to ∞ − ∞ = NaN);
//! * the short-cut trimf evaluation is bit-identical to the literal fis.c formula;
//! * Mamdani outputs lie inside the output range (up to the grid's rounding, 1e-12 × range), for
//!   random generated models and for every corpus model;
//! * the parser never panics on arbitrary bytes, on token soup, or on mutated corpus files; a
//!   mutated file that still parses evaluates without panicking and round-trips through the writer.

mod fis_common;

use std::sync::OnceLock;

use fis_common::*;
use proptest::prelude::*;
use user_force64::fis::{CustomFunctions, Evaluator, Fis, FisType, MfKind};

const TYPES: [&str; 13] = [
    "trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "dsigmf", "psigmf", "pimf",
    "smf", "zmf", "linsmf", "linzmf",
];

/// Finite values over many scales, including 0 and exact repeats (degenerate MFs).
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-20i32..=20).prop_map(f64::from),
        -100.0..100.0f64,
        -1e150..1e150f64,
        (-1e-6..1e-6f64),
        Just(0.0),
    ]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn mf_in_unit_interval(t in 0usize..TYPES.len(), p in prop::collection::vec(value(), 4),
                           sort in any::<bool>(), x in value()) {
        // Sorted parameters make ordered-parameter types (trimf, trapmf, ...) accepted often.
        let p = if sort { sorted(p) } else { p };
        if let Ok(Some(mf)) = MfKind::from_matlab(TYPES[t], &p, 1, &CustomFunctions::new()) {
            let y = mf.eval(x);
            prop_assert!((0.0..=1.0).contains(&y), "{}{:?}({x}) = {y}", TYPES[t], p);
        }
    }

    #[test]
    fn trimf_shortcut_matches_formula(p in prop::collection::vec(value(), 3), x in value()) {
        let p = sorted(p);
        let (a, b, c) = (p[0], p[1], p[2]);
        prop_assume!(a < b && b < c);
        let fmin = |x: f64, y: f64| if x < y { x } else { y };
        let fmax = |x: f64, y: f64| if x > y { x } else { y };
        let want = fmax(fmin((x - a) / (b - a), (c - x) / (c - b)), 0.0);
        let got = MfKind::Trimf { a, b, c }.eval(x);
        prop_assert_eq!(got.to_bits(), want.to_bits(), "trimf{:?}({})", p, x);
    }
}

/// A generated variable: MFs (type index, params, sort params?), range lo, range hi.
type GenVar = (Vec<(usize, Vec<f64>, bool)>, f64, f64);

/// A random Mamdani model as `.fis` text (valid by construction apart from MF parameter
/// validation, which the reader may still reject).
fn mamdani_text() -> impl Strategy<Value = String> {
    let mf = (
        0usize..TYPES.len(),
        prop::collection::vec(-12.0..12.0f64, 4),
        prop::bool::weighted(0.9),
    );
    let var = (prop::collection::vec(mf, 1..4), -10.0..0.0f64, 0.0..10.0f64);
    (
        prop::collection::vec(var.clone(), 1..4),
        var,
        prop::collection::vec(
            (
                prop::collection::vec(-3i32..=3, 4),
                -3i32..=3,
                0.0..=1.0f64,
                1u8..=2,
            ),
            1..8,
        ),
        (0usize..2, 0usize..2, 0usize..2, 0usize..3, 0usize..5),
    )
        .prop_map(|(ins, out, rules, (and, or, imp, agg, dfz))| {
            let mut s = String::new();
            s += "[System]\nName='p'\nType='mamdani'\n";
            s += &format!(
                "NumInputs={}\nNumOutputs=1\nNumRules={}\n",
                ins.len(),
                rules.len()
            );
            s += &format!("AndMethod='{}'\n", ["min", "prod"][and]);
            s += &format!("OrMethod='{}'\n", ["max", "probor"][or]);
            s += &format!("ImpMethod='{}'\n", ["min", "prod"][imp]);
            s += &format!("AggMethod='{}'\n", ["max", "probor", "sum"][agg]);
            s += &format!(
                "DefuzzMethod='{}'\n",
                ["centroid", "bisector", "mom", "som", "lom"][dfz]
            );
            let var_text = |label: &str, v: &GenVar| {
                let mut t = format!(
                    "[{label}]\nName='v'\nRange=[{} {}]\nNumMFs={}\n",
                    v.1,
                    v.2,
                    v.0.len()
                );
                for (k, (ty, p, sort)) in v.0.iter().enumerate() {
                    let p = if *sort { sorted(p.clone()) } else { p.clone() };
                    let ps: Vec<String> = p.iter().map(|x| format!("{x}")).collect();
                    t += &format!("MF{}='m':'{}',[{}]\n", k + 1, TYPES[*ty], ps.join(" "));
                }
                t
            };
            for (i, v) in ins.iter().enumerate() {
                s += &var_text(&format!("Input{}", i + 1), v);
            }
            s += &var_text("Output1", &out);
            s += "[Rules]\n";
            for (a, c, w, conn) in &rules {
                let ante: Vec<String> = ins
                    .iter()
                    .zip(a)
                    .enumerate()
                    .map(|(i, (v, k))| {
                        let k = k % (v.0.len() as i32 + 1);
                        // Input 1 always has a premise (MATLAB rejects all-zero antecedents).
                        if i == 0 && k == 0 { 1 } else { k }.to_string()
                    })
                    .collect();
                let c = c % (out.0.len() as i32 + 1);
                s += &format!("{}, {} ({}) : {}\n", ante.join(" "), c, w, conn);
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn mamdani_output_inside_range(text in mamdani_text(),
                                   xs in prop::collection::vec(prop::collection::vec(-15.0..15.0f64, 3), 1..6)) {
        // Models the reader rejects (invalid MF parameters, all-zero antecedents) are skipped.
        let fis = match Fis::parse(&text, "prop.fis") {
            Ok(f) => f,
            Err(e) => {
                // Only MF-parameter validation may reject these models.
                prop_assert!(e.to_string().contains("invalid parameters for MF"), "{}", e);
                return Ok(());
            }
        };
        let mut ev = Evaluator::new(&fis);
        let [lo, hi] = fis.outputs()[0].range;
        let tol = 1e-12 * (hi - lo);
        let mut y = [0.0];
        for x in xs {
            ev.eval(&x[..fis.num_inputs()], &mut y).unwrap();
            prop_assert!(y[0] >= lo - tol && y[0] <= hi + tol, "{} for x={:?}\n{}", y[0], x, text);
        }
    }

    #[test]
    fn parser_never_panics_on_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let _ = Fis::parse_bytes(&bytes, "fuzz.fis", &CustomFunctions::new());
    }

    #[test]
    fn parser_never_panics_on_token_soup(toks in prop::collection::vec(prop_oneof![
        Just("[System]\n"), Just("[Input1]\n"), Just("[Output1]\n"), Just("[Rules]\n"),
        Just("Name='a'\n"), Just("Type='sugeno'\n"), Just("Type='mamdani'\n"),
        Just("NumInputs=1\n"), Just("NumOutputs=1\n"), Just("NumRules=1\n"), Just("NumMFs=1\n"),
        Just("Range=[0 1]\n"), Just("MF1='m':'trimf',[0 0.5 1]\n"), Just("MF1='c':'linear',[1 2]\n"),
        Just("1, 1 (1) : 1\n"), Just("-1, 0 (0.5) : 2\n"), Just("="), Just("'"), Just("["), Just("]"),
        Just("("), Just(")"), Just(","), Just(":"), Just("%"), Just("#"), Just("-"), Just("pi"),
        Just("1e308"), Just("Inf"), Just("NaN"), Just("\n"), Just(" "), Just("0"), Just("99999999999"),
    ], 0..60)) {
        let text: String = toks.concat();
        if let Ok(fis) = Fis::parse(&text, "soup.fis") {
            let mut ev = Evaluator::new(&fis);
            let x = vec![0.5; fis.num_inputs()];
            let mut y = vec![0.0; fis.num_outputs()];
            ev.eval(&x, &mut y).unwrap();
        }
    }
}

fn corpus_texts() -> &'static [(String, Vec<u8>)] {
    static T: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    T.get_or_init(|| match shared_dir() {
        None => Vec::new(),
        Some(shared) => corpus_files(&shared)
            .into_iter()
            .map(|p| (stem(&p), std::fs::read(&p).unwrap()))
            .collect(),
    })
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    DupLine(usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (
            any::<usize>(),
            prop::collection::vec(
                prop_oneof![
                    Just(b'0'),
                    Just(b'-'),
                    Just(b'.'),
                    Just(b'\n'),
                    Just(b'['),
                    Just(b']'),
                    Just(b'\''),
                    Just(b'='),
                    Just(b','),
                    Just(b'9'),
                    Just(b' '),
                    Just(b'e'),
                    any::<u8>()
                ],
                1..8
            )
        )
            .prop_map(|(i, v)| Mutation::Insert(i, v)),
        any::<usize>().prop_map(Mutation::DupLine),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(mut b: Vec<u8>, muts: &[Mutation]) -> Vec<u8> {
    for m in muts {
        let n = b.len().max(1);
        match m {
            Mutation::Flip(i, v) => {
                if !b.is_empty() {
                    b[i % n] = *v;
                }
            }
            Mutation::Delete(i, k) => {
                let s = i % n;
                let e = (s + k).min(b.len());
                if s < e {
                    b.drain(s..e);
                }
            }
            Mutation::Insert(i, v) => {
                let s = (i % n).min(b.len());
                b.splice(s..s, v.iter().copied());
            }
            Mutation::DupLine(i) => {
                let lines: Vec<&[u8]> = b.split(|&c| c == b'\n').collect();
                let k = i % lines.len();
                let mut out = Vec::with_capacity(b.len() + 80);
                for (j, l) in lines.iter().enumerate() {
                    out.extend_from_slice(l);
                    out.push(b'\n');
                    if j == k {
                        out.extend_from_slice(l);
                        out.push(b'\n');
                    }
                }
                b = out;
            }
            Mutation::Truncate(i) => b.truncate(i % n),
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn mutated_corpus_never_panics(f in any::<usize>(), muts in prop::collection::vec(mutation(), 1..4),
                                   x in prop::collection::vec(-20.0..20.0f64, 8)) {
        let texts = corpus_texts();
        if texts.is_empty() {
            return Ok(());
        }
        let (name, bytes) = &texts[f % texts.len()];
        let custom = custtip_functions();
        let mutated = apply(bytes.clone(), &muts);
        if let Ok(fis) = Fis::parse_bytes(&mutated, name, &custom) {
            let mut ev = Evaluator::new(&fis);
            let mut y = vec![0.0; fis.num_outputs()];
            ev.eval(&x[..fis.num_inputs().min(8)], &mut y).ok();
            let back = Fis::parse_with(&fis.to_fis_string(), name, &custom).unwrap();
            prop_assert_eq!(&fis, &back);
        }
    }
}

/// Corpus Mamdani models: outputs stay inside the output range on random inputs well beyond
/// the input ranges too.
#[test]
fn corpus_mamdani_outputs_inside_range() {
    let Some(shared) = shared_dir() else { return };
    let custom = custtip_functions();
    // xorshift64* (deterministic; uniform in [0, 1) from the top 53 bits).
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for path in corpus_files(&shared) {
        let name = stem(&path);
        if OCTAVE_ONLY.contains(&name.as_str()) || name == "custtip" {
            continue;
        }
        let fis = Fis::read_with(&path, &custom).unwrap();
        if fis.fis_type() != FisType::Mamdani {
            continue;
        }
        let mut ev = Evaluator::new(&fis);
        let mut y = vec![0.0; fis.num_outputs()];
        for _ in 0..2000 {
            let x: Vec<f64> = fis
                .inputs()
                .iter()
                .map(|v| {
                    let w = v.range[1] - v.range[0];
                    v.range[0] - w + 3.0 * w * uniform()
                })
                .collect();
            ev.eval(&x, &mut y).unwrap();
            for (j, &yj) in y.iter().enumerate() {
                let [lo, hi] = fis.outputs()[j].range;
                let tol = 1e-12 * (hi - lo);
                assert!(yj >= lo - tol && yj <= hi + tol, "{name}: {yj} for {x:?}");
            }
        }
        checked += 1;
    }
    assert!(checked >= 15, "{checked}");
}
