//! Proof that evaluation allocates nothing on the heap after the evaluator is built (issue #2):
//! a counting global allocator counts every allocation made by this thread from the first
//! evaluation on, over every corpus model and every defuzzifier (Mamdani: centroid, bisector,
//! mom, som, lom; Sugeno: wtaver, wtsum), on both the fast and the reference path, including
//! NaN and out-of-range inputs.

mod fis_common;

mod alloc_support;

use fis_common::*;
use user_force64::fis::{EvalOptions, Evaluator, Fis, FisType};

#[global_allocator]
static GLOBAL: alloc_support::Tracking = alloc_support::Tracking;

/// Counts the allocations `f` makes on this thread.
fn count_allocs(f: impl FnOnce()) -> u64 {
    alloc_support::track(f).1.allocations
}

#[test]
fn the_counter_counts() {
    // The check must be able to fail: a Vec allocation is seen.
    let n = count_allocs(|| {
        let v: Vec<u8> = Vec::with_capacity(std::hint::black_box(16));
        std::hint::black_box(v);
    });
    assert!(n >= 1);
    // And the live bytes: a kept Vec stays counted, a dropped one does not.
    let (kept, used) = alloc_support::track(|| Vec::<u8>::with_capacity(std::hint::black_box(64)));
    assert_eq!(used.live_bytes, 64);
    let ((), freed) = alloc_support::track(|| drop(kept));
    assert_eq!(freed.live_bytes, -64);
}

#[test]
fn eval_does_not_allocate() {
    let Some(shared) = shared_dir() else { return };
    let mut files = corpus_files(&shared);
    files.push(shared.join("bench/bench5x5.fis"));
    let mut runs = 0;
    let mut evals = 0u64;
    for path in files {
        let name = stem(&path);
        if OCTAVE_ONLY.contains(&name.as_str()) {
            continue;
        }
        let custom = custtip_functions();
        let text = std::fs::read_to_string(&path).unwrap();
        let base = Fis::parse_with(&text, &name, &custom).unwrap();
        let methods: &[&str] = match (base.fis_type(), name.as_str()) {
            (_, "custtip") => &["custdfuz"],
            (FisType::Mamdani, _) => &["centroid", "bisector", "mom", "som", "lom"],
            (FisType::Sugeno, _) => &["wtaver", "wtsum"],
        };
        let orig = base.defuzz_method().to_string();
        let mut rows: Vec<Vec<f64>> = if name == "bench5x5" {
            read_csv(&shared.join("bench/in2000.csv"))
        } else {
            read_ref(&path.with_extension("ref.csv"), base.num_inputs())
                .into_iter()
                .map(|r| r.0)
                .collect()
        };
        // NaN (reference path) and far out-of-range inputs (no rule fired) too.
        rows.push(vec![f64::NAN; base.num_inputs()]);
        rows.push(vec![1e9; base.num_inputs()]);
        for m in methods {
            let t = text
                .replace(
                    &format!("DefuzzMethod='{orig}'"),
                    &format!("DefuzzMethod='{m}'"),
                )
                .replace(
                    &format!("DefuzzMethod = '{orig}'"),
                    &format!("DefuzzMethod='{m}'"),
                );
            let fis = Fis::parse_with(&t, &name, &custom).unwrap();
            assert_eq!(fis.defuzz_method().to_string(), *m, "{name}");
            for (points, reference_path) in [(101, false), (101, true), (257, false)] {
                let mut ev = Evaluator::with_options(
                    &fis,
                    EvalOptions {
                        points,
                        reference_path,
                        ..Default::default()
                    },
                )
                .unwrap();
                let mut out = vec![0.0; fis.num_outputs()];
                let mut sink = 0.0;
                let n = count_allocs(|| {
                    for x in &rows {
                        let d = ev.eval(x, &mut out).expect("eval");
                        sink += out[0] + d.inputs_out_of_range as f64;
                        sink += ev.rule_strengths().iter().sum::<f64>();
                    }
                });
                std::hint::black_box(sink);
                assert_eq!(
                    n, 0,
                    "{name} ({m}, {points} points): {n} heap allocations in eval"
                );
                runs += 1;
                evals += rows.len() as u64;
            }
        }
    }
    assert!(runs >= 150, "only {runs} evaluator runs");
    println!("{runs} evaluator runs, {evals} evaluations, 0 allocations");
}
