//! Number formatting for the CLI's CSV output: C's `%.17g` (what MATLAB's `fprintf('%.17g')` and
//! the reference oracle `../shared/oracle/octave_eval.sh` write), which always reads back as the
//! same `f64` (17 significant digits identify every binary64 value, IEEE 754-2008 §5.12.2).

/// Formats `x` like C `printf("%.17g", x)`: 17 significant digits, trailing zeros removed, fixed
/// notation for decimal exponents in `-5..17`, otherwise `d.ddde±XX`. Non-finite values are
/// written `NaN`, `Inf`, `-Inf` (as MATLAB and Octave write them; Rust's `f64::from_str` reads
/// them back).
pub fn fmt_g17(x: f64) -> String {
    fmt_g(x, 17)
}

/// Formats `x` like C `printf("%.<prec>g", x)` (`prec` in 1..=17); see [`fmt_g17`].
pub fn fmt_g(x: f64, prec: usize) -> String {
    let prec = prec.clamp(1, 17);
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Inf" } else { "-Inf" }.to_string();
    }
    // Rust's `{:e}` is correctly rounded: mantissa digits "d.ddd" and a decimal exponent.
    let e_form = format!("{:.*e}", prec - 1, x);
    let (mant, exp) = e_form.split_once('e').unwrap_or((&e_form, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let (neg, mant) = match mant.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mant),
    };
    let digits: String = mant.chars().filter(|c| c.is_ascii_digit()).collect();
    let mut out = String::with_capacity(prec + 8);
    if neg {
        out.push('-');
    }
    if (-4..prec as i32).contains(&exp) {
        // Fixed notation with prec - 1 - exp decimals, then strip trailing zeros.
        if exp >= 0 {
            let int_len = exp as usize + 1;
            out.push_str(&digits[..int_len]);
            let frac = digits[int_len..].trim_end_matches('0');
            if !frac.is_empty() {
                out.push('.');
                out.push_str(frac);
            }
        } else {
            out.push_str("0.");
            for _ in 0..(-exp - 1) {
                out.push('0');
            }
            out.push_str(digits.trim_end_matches('0'));
        }
    } else {
        out.push_str(&digits[..1]);
        let frac = digits[1..].trim_end_matches('0');
        if !frac.is_empty() {
            out.push('.');
            out.push_str(frac);
        }
        out.push('e');
        out.push(if exp < 0 { '-' } else { '+' });
        let a = exp.unsigned_abs();
        if a < 10 {
            out.push('0');
        }
        out.push_str(&a.to_string());
    }
    // `0.0` has digits "000..." and exponent 0: the loop above leaves "0" (C prints "0").
    out
}

/// Formats `x` with exactly `decimals` digits after the point (C `%.*f`); non-finite values as
/// `NaN`, `Inf`, `-Inf` like [`fmt_g17`].
pub fn fmt_fixed(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Inf" } else { "-Inf" }.to_string();
    }
    format!("{x:.decimals$}")
}

/// Compact human-readable numbers (the engine's, so that `fis check` and the other commands
/// write numbers alike).
pub use user_force64::fis::summary::fmt_short;

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected strings are what glibc's printf("%.17g") prints for the same values.
    #[test]
    fn matches_c_printf_g17() {
        let cases: &[(f64, &str)] = &[
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (0.08000000000000003, "0.080000000000000029"),
            (0.92, "0.92000000000000004"),
            (0.1, "0.10000000000000001"),
            (123456.0, "123456"),
            (1e-5, "1.0000000000000001e-05"),
            (1e-4, "0.0001"),
            (1.5e-4, "0.00014999999999999999"),
            (1e17, "1e+17"),
            (1e16, "10000000000000000"),
            (-2.5, "-2.5"),
            (1.0 / 3.0, "0.33333333333333331"),
            (f64::MAX, "1.7976931348623157e+308"),
            (5e-324, "4.9406564584124654e-324"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "Inf"),
            (f64::NEG_INFINITY, "-Inf"),
        ];
        for &(x, want) in cases {
            assert_eq!(fmt_g17(x), want, "value {x:e}");
        }
    }

    #[test]
    fn g17_round_trips() {
        let mut x = 0.123_456_789_f64;
        for i in 0..2000 {
            x = (x * 7.3 + i as f64 * 1e-3).fract() * 10f64.powi(i % 40 - 20);
            let s = fmt_g17(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            let s = fmt_g17(-x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), (-x).to_bits(), "{s}");
        }
    }

    #[test]
    fn fixed_form() {
        assert_eq!(fmt_fixed(0.125, 2), "0.12"); // round half to even on the exact binary value
        assert_eq!(fmt_fixed(1.0 / 3.0, 4), "0.3333");
        assert_eq!(fmt_fixed(2.5, 0), "2");
        assert_eq!(fmt_fixed(-1.5e-7, 3), "-0.000");
        assert_eq!(fmt_fixed(f64::NAN, 3), "NaN");
        assert_eq!(fmt_fixed(f64::NEG_INFINITY, 3), "-Inf");
    }

    #[test]
    fn short_form() {
        assert_eq!(fmt_short(0.25), "0.25");
        assert_eq!(fmt_short(1.5), "1.5");
        assert_eq!(fmt_short(-1.0), "-1");
        assert_eq!(fmt_short(0.166666666666667), "0.166666666666667");
        assert_eq!(fmt_short(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(fmt_short(10.0), "10");
        assert_eq!(fmt_short(-0.0), "-0");
        assert_eq!(fmt_short(1e-7), "1e-7");
        assert_eq!(fmt_short(2.5e20), "2.5e20");
    }
}
