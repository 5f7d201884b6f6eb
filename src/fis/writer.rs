//! The `.fis` writer: MATLAB `writefis` layout (FLT 2.x, `Version=2.0`; spec §1.2–§1.5).
//!
//! Numbers are written in the shortest decimal form that parses back to the identical `f64`
//! (Rust's shortest round-trip formatting, plain or exponent notation, whichever is shorter), so
//! read → write → read reproduces the model bit for bit. MF parameter vectors are written with
//! exactly the parameters the type uses (zero padding of FIS-matrix-era files is not kept;
//! MATLAB ignores it). Custom method and MF names are written as they were read.

use std::fmt::Write as _;

use super::{Connection, Fis, Variable};

/// Shortest round-trip text of `v` (`1`, `0.5`, `-2.5e-16`, `1e+300`).
pub(crate) fn num(v: f64) -> String {
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    // `{:e}` gives e.g. "1e300" / "2.5e-16"; MATLAB style puts a sign on positive exponents.
    let exp = match exp.split_once('e') {
        Some((m, e)) if !e.starts_with('-') => format!("{m}e+{e}"),
        _ => exp,
    };
    if exp.len() < plain.len() { exp } else { plain }
}

fn vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(" "))
}

fn var(out: &mut String, label: &str, k: usize, v: &Variable) {
    let _ = writeln!(out, "[{label}{k}]");
    let _ = writeln!(out, "Name='{}'", v.name);
    let _ = writeln!(out, "Range={}", vector(&v.range));
    let _ = writeln!(out, "NumMFs={}", v.mfs.len());
    for (i, m) in v.mfs.iter().enumerate() {
        let _ = writeln!(
            out,
            "MF{}='{}':'{}',{}",
            i + 1,
            m.name,
            m.kind.type_name(),
            vector(&m.kind.params())
        );
    }
    out.push('\n');
}

/// Writes `fis` as `.fis` text.
pub(crate) fn write(fis: &Fis) -> String {
    let mut out = String::new();
    out.push_str("[System]\n");
    let _ = writeln!(out, "Name='{}'", fis.name);
    let _ = writeln!(out, "Type='{}'", fis.fis_type);
    out.push_str("Version=2.0\n");
    let _ = writeln!(out, "NumInputs={}", fis.inputs.len());
    let _ = writeln!(out, "NumOutputs={}", fis.outputs.len());
    let _ = writeln!(out, "NumRules={}", fis.rules.len());
    let _ = writeln!(out, "AndMethod='{}'", fis.and_method);
    let _ = writeln!(out, "OrMethod='{}'", fis.or_method);
    let _ = writeln!(out, "ImpMethod='{}'", fis.imp_method);
    let _ = writeln!(out, "AggMethod='{}'", fis.agg_method);
    let _ = writeln!(out, "DefuzzMethod='{}'", fis.defuzz_method);
    out.push('\n');
    for (i, v) in fis.inputs.iter().enumerate() {
        var(&mut out, "Input", i + 1, v);
    }
    for (i, v) in fis.outputs.iter().enumerate() {
        var(&mut out, "Output", i + 1, v);
    }
    out.push_str("[Rules]\n");
    for r in &fis.rules {
        let a: Vec<String> = r.antecedent.iter().map(|k| k.to_string()).collect();
        let c: Vec<String> = r.consequent.iter().map(|k| k.to_string()).collect();
        let conn = match r.connection {
            Connection::And => 1,
            Connection::Or => 2,
        };
        let _ = writeln!(
            out,
            "{}, {} ({}) : {}",
            a.join(" "),
            c.join(" "),
            num(r.weight),
            conn
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn shortest_round_trip_numbers() {
        for (v, s) in [
            (1.0, "1"),
            (0.5, "0.5"),
            (-2.5, "-2.5"),
            (10.0, "10"),
            (1.665e-16, "1.665e-16"),
            (1e300, "1e+300"),
            (0.1 + 0.2, "0.30000000000000004"),
            (-0.0, "-0"),
        ] {
            assert_eq!(num(v), s);
        }
        for v in [
            std::f64::consts::PI,
            5e-324,
            f64::MAX,
            -1.2345678901234567e-100,
            123456789012345680000.0,
        ] {
            let t = num(v);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{t}");
        }
    }
}
