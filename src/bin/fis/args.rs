//! Command-line parsing with std only: positional arguments plus `--flag` and `--opt VALUE`
//! (or `--opt=VALUE`) options, each command declaring which options it takes.

use std::collections::BTreeMap;

/// What a command accepts: option names (without `--`) that take a value, and flags.
pub struct Spec {
    /// Options that take a value, e.g. `points`.
    pub valued: &'static [&'static str],
    /// Options without a value, e.g. `trace`.
    pub flags: &'static [&'static str],
    /// Names of the positional arguments, for the "missing argument" message.
    pub positional: &'static [&'static str],
}

/// Parsed arguments of one command.
#[derive(Debug, Default)]
pub struct Parsed {
    /// Positional arguments in order.
    pub positional: Vec<String>,
    /// Valued options by name (last occurrence wins).
    pub values: BTreeMap<&'static str, String>,
    /// Flags given.
    pub flags: Vec<&'static str>,
    /// `--help` or `-h` was given.
    pub help: bool,
}

impl Parsed {
    /// Whether flag `name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.flags.contains(&name)
    }

    /// Parses the value of option `name` as an integer in `min..=max`; `None` if absent.
    pub fn usize_opt(&self, name: &str, min: usize, max: usize) -> Result<Option<usize>, String> {
        match self.values.get(name) {
            None => Ok(None),
            Some(v) => match v.trim().parse::<usize>() {
                Ok(n) if (min..=max).contains(&n) => Ok(Some(n)),
                _ => Err(format!(
                    "--{name} expects an integer in {min}..={max}, got '{v}'"
                )),
            },
        }
    }
}

/// Parses `args` (after the command name) against `spec`. Errors are usage messages.
pub fn parse(args: &[String], spec: &Spec) -> Result<Parsed, String> {
    let mut p = Parsed::default();
    let mut i = 0;
    let mut only_positional = false;
    while i < args.len() {
        let a = &args[i];
        i += 1;
        if only_positional || !a.starts_with('-') || a == "-" {
            p.positional.push(a.clone());
            continue;
        }
        if a == "--" {
            only_positional = true;
            continue;
        }
        if a == "-h" || a == "--help" {
            p.help = true;
            continue;
        }
        let Some(body) = a.strip_prefix("--") else {
            return Err(format!("unknown option '{a}'"));
        };
        let (name, inline) = match body.split_once('=') {
            Some((n, v)) => (n, Some(v.to_string())),
            None => (body, None),
        };
        if let Some(&n) = spec.valued.iter().find(|&&n| n == name) {
            let v = match inline {
                Some(v) => v,
                None => {
                    let Some(v) = args.get(i) else {
                        return Err(format!("option --{n} needs a value"));
                    };
                    i += 1;
                    v.clone()
                }
            };
            p.values.insert(n, v);
        } else if let Some(&n) = spec.flags.iter().find(|&&n| n == name) {
            if inline.is_some() {
                return Err(format!("option --{n} takes no value"));
            }
            p.flags.push(n);
        } else {
            return Err(format!("unknown option '--{name}'"));
        }
    }
    if !p.help {
        if p.positional.len() < spec.positional.len() {
            return Err(format!(
                "missing argument {}",
                spec.positional[p.positional.len()]
            ));
        }
        if p.positional.len() > spec.positional.len() {
            return Err(format!(
                "unexpected argument '{}'",
                p.positional[spec.positional.len()]
            ));
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: Spec = Spec {
        valued: &["points"],
        flags: &["trace"],
        positional: &["MODEL.fis", "INPUTS.csv"],
    };

    fn v(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn parses_options_anywhere() {
        let p = parse(&v(&["--points", "11", "m.fis", "--trace", "in.csv"]), &SPEC).unwrap();
        assert_eq!(p.positional, v(&["m.fis", "in.csv"]));
        assert_eq!(p.usize_opt("points", 2, 100).unwrap(), Some(11));
        assert!(p.flag("trace"));
        let p = parse(&v(&["m.fis", "in.csv", "--points=7"]), &SPEC).unwrap();
        assert_eq!(p.usize_opt("points", 2, 100).unwrap(), Some(7));
        let p = parse(&v(&["--", "-m.fis", "in.csv"]), &SPEC).unwrap();
        assert_eq!(p.positional[0], "-m.fis");
    }

    #[test]
    fn usage_errors() {
        let e = |a: &[&str]| parse(&v(a), &SPEC).unwrap_err();
        assert_eq!(e(&["m.fis"]), "missing argument INPUTS.csv");
        assert_eq!(e(&["m.fis", "a", "b"]), "unexpected argument 'b'");
        assert_eq!(e(&["m.fis", "a", "--bogus"]), "unknown option '--bogus'");
        assert_eq!(e(&["m.fis", "a", "-x"]), "unknown option '-x'");
        assert_eq!(
            e(&["m.fis", "a", "--points"]),
            "option --points needs a value"
        );
        assert_eq!(
            e(&["m.fis", "a", "--trace=1"]),
            "option --trace takes no value"
        );
        let p = parse(&v(&["m.fis", "a", "--points", "1"]), &SPEC).unwrap();
        assert_eq!(
            p.usize_opt("points", 2, 100).unwrap_err(),
            "--points expects an integer in 2..=100, got '1'"
        );
        assert!(parse(&v(&["--help"]), &SPEC).unwrap().help);
    }
}
