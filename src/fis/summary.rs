//! The human-readable description of a model — what `fis check` prints and what
//! [`Fis`]'s `Display` writes: variables with ranges and MFs, rules in MATLAB's verbose
//! `showrule` form, methods, and remarks about MFs that no rule uses.

use std::fmt::Write as _;

use super::{Connection, Fis, FisType, Variable};

/// Formats `x` compactly for human-readable text (axis ticks, summaries, warnings): the shortest
/// decimal that reads back as `x`, in fixed notation for 1e-5 <= |x| < 1e16 (`10`, `0.25`,
/// `0.166666666666667`), otherwise in exponent form (`1e-7`, `1.5e300`).
pub fn fmt_short(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Inf" } else { "-Inf" }.to_string();
    }
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `[lo hi]` as MATLAB's `mat2str` writes a range.
pub fn range_text(r: [f64; 2]) -> String {
    format!("[{} {}]", fmt_short(r[0]), fmt_short(r[1]))
}

/// `[p1 p2 ...]`.
pub fn params_text(p: &[f64]) -> String {
    let v: Vec<String> = p.iter().map(|&x| fmt_short(x)).collect();
    format!("[{}]", v.join(" "))
}

/// `text` followed by spaces up to `width` characters (any width; never truncates).
fn pad_right(text: &str, width: usize) -> String {
    let n = text.chars().count();
    let mut s = String::with_capacity(text.len() + width.saturating_sub(n));
    s.push_str(text);
    s.extend(std::iter::repeat_n(' ', width.saturating_sub(n)));
    s
}

/// Appends the block of `vars` (inputs or outputs) titled `title`: one line per variable, one
/// per MF with aligned name and type columns.
fn variable_block(s: &mut String, title: &str, vars: &[Variable]) {
    let _ = writeln!(s, "{title}:   {}", vars.len());
    for (i, v) in vars.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {}. {}  range {}  {} MF{}",
            i + 1,
            v.name,
            range_text(v.range),
            v.mfs.len(),
            if v.mfs.len() == 1 { "" } else { "s" }
        );
        // Column widths in characters. Padded by hand: `{:<w$}` panics for widths above
        // u16::MAX, and an MF name can be that long.
        let w = v.mfs.iter().map(|m| m.name.chars().count()).max();
        let wk = v
            .mfs
            .iter()
            .map(|m| m.kind.type_name().chars().count())
            .max();
        for (k, m) in v.mfs.iter().enumerate() {
            let _ = writeln!(
                s,
                "       MF{} {}  {}  {}",
                k + 1,
                pad_right(&format!("'{}'", m.name), w.unwrap_or(0) + 2),
                pad_right(m.kind.type_name(), wk.unwrap_or(0)),
                params_text(&m.kind.params()),
            );
        }
    }
}

impl Fis {
    /// The model described in words (what `fis check` prints after its `PATH: OK` line):
    /// name, type, inputs and outputs with ranges and MFs, rules in MATLAB's verbose
    /// `showrule` form, and methods. See [`Fis::usage_notes`] for the remarks that follow.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Name:     {}", self.name);
        let _ = writeln!(s, "Type:     {}", self.fis_type);
        variable_block(&mut s, "Inputs", &self.inputs);
        variable_block(&mut s, "Outputs", &self.outputs);
        let _ = writeln!(s, "Rules:    {}", self.rules.len());
        for r in 0..self.rules.len() {
            let _ = writeln!(s, "  {}", self.rule_text(r));
        }
        let ignored = if self.fis_type == FisType::Sugeno {
            "  (ImpMethod/AggMethod are not used by Sugeno inference)"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "Methods:  AndMethod={} OrMethod={} ImpMethod={} AggMethod={} DefuzzMethod={}{ignored}",
            self.and_method, self.or_method, self.imp_method, self.agg_method, self.defuzz_method
        );
        s
    }

    /// Rule `index` (0-based) in MATLAB's verbose `showrule` form, e.g.
    /// `3. If (SD is small) and (rate is zero) then (Damp is low)(Resilience is low) (1)`.
    /// Panics if `index` is out of range.
    pub fn rule_text(&self, index: usize) -> String {
        let rule = &self.rules[index];
        let connective = match rule.connection {
            Connection::And => " and ",
            Connection::Or => " or ",
        };
        let term = |vars: &[Variable], i: usize, k: i32| -> Option<String> {
            if k == 0 {
                return None;
            }
            let var = vars.get(i)?;
            let mf = var
                .mfs
                .get(k.unsigned_abs() as usize - 1)
                .map(|m| m.name.as_str())
                .unwrap_or("?");
            let not = if k < 0 { "not " } else { "" };
            Some(format!("({} is {not}{mf})", var.name))
        };
        let ante: Vec<String> = rule
            .antecedent
            .iter()
            .enumerate()
            .filter_map(|(i, &k)| term(&self.inputs, i, k))
            .collect();
        let cons: Vec<String> = rule
            .consequent
            .iter()
            .enumerate()
            .filter_map(|(i, &k)| term(&self.outputs, i, k))
            .collect();
        format!(
            "{}. If {} then {} ({})",
            index + 1,
            ante.join(connective),
            cons.join(""),
            fmt_short(rule.weight)
        )
    }

    /// Remarks about a model that loads: variables that no rule uses, and MFs that no rule
    /// refers to (one sentence each, e.g. `MF3 'high' of input 1 (SD) is used by no rule`).
    pub fn usage_notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        let groups = [
            ("input", &self.inputs, true),
            ("output", &self.outputs, false),
        ];
        for (what, vars, is_input) in groups {
            for (i, v) in vars.iter().enumerate() {
                let mut used = vec![false; v.mfs.len()];
                for r in &self.rules {
                    let idx = if is_input {
                        r.antecedent.get(i)
                    } else {
                        r.consequent.get(i)
                    };
                    if let Some(&k) = idx
                        && k != 0
                        && let Some(u) = used.get_mut(k.unsigned_abs() as usize - 1)
                    {
                        *u = true;
                    }
                }
                if !v.mfs.is_empty() && used.iter().all(|u| !u) {
                    notes.push(format!("{what} {} ({}) is used by no rule", i + 1, v.name));
                    continue;
                }
                for (k, u) in used.iter().enumerate() {
                    if !u {
                        notes.push(format!(
                            "MF{} '{}' of {what} {} ({}) is used by no rule",
                            k + 1,
                            v.mfs[k].name,
                            i + 1,
                            v.name
                        ));
                    }
                }
            }
        }
        notes
    }
}
