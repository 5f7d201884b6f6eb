//! Fuzz target for the `.fis` reader: arbitrary bytes must never panic. Inputs that parse are
//! also evaluated (fast and reference path must agree) and written back (read → write → read
//! must reproduce the model).
//!
//! Run (nightly toolchain): `cargo +nightly fuzz run parse -- -max_total_time=600 -jobs=1`
//! from the repository root.
#![no_main]

use libfuzzer_sys::fuzz_target;
use user_force64::fis::{CustomFunctions, EvalOptions, Evaluator, Fis};

fuzz_target!(|data: &[u8]| {
    let custom = CustomFunctions::new();
    let Ok(fis) = Fis::parse_bytes(data, "fuzz.fis", &custom) else {
        return;
    };
    let back = Fis::parse(&fis.to_fis_string(), "fuzz-rt.fis")
        .expect("the writer's output must read back");
    assert_eq!(fis, back, "read -> write -> read changed the model");
    let mut fast = Evaluator::new(&fis);
    let mut slow = Evaluator::with_options(
        &fis,
        EvalOptions {
            reference_path: true,
            ..Default::default()
        },
    )
    .expect("default options are valid");
    let mut a = vec![0.0; fis.num_outputs()];
    let mut b = vec![0.0; fis.num_outputs()];
    for probe in [0.0, 0.5, -1.0, 3.0, 1e6, f64::NAN] {
        let x: Vec<f64> = fis
            .inputs()
            .iter()
            .map(|v| v.range[0] + probe * (v.range[1] - v.range[0]))
            .collect();
        let da = fast.eval(&x, &mut a).expect("slice lengths are right");
        let db = slow.eval(&x, &mut b).expect("slice lengths are right");
        assert_eq!(da, db);
        for (p, q) in a.iter().zip(&b) {
            assert!(
                p.to_bits() == q.to_bits()
                    || (*p == 0.0 && *q == 0.0)
                    || (p.is_nan() && q.is_nan()),
                "fast {p:e} != reference {q:e}"
            );
        }
    }
});
