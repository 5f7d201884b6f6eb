//! The evaluator: MATLAB `evalfis` (fis.c `fisEvaluate`) semantics, spec §2.1, allocation-free.
//!
//! Algorithm per evaluation (all f64, every reduction a left fold in rule order):
//! 1. Fuzzify every input MF at the crisp input — **never clipped** to the input range; inputs
//!    outside it are only counted ([`Diagnostics::inputs_out_of_range`]).
//! 2. Rule strength `w_r = weight · fold(values)` with AndMethod/OrMethod over all inputs in
//!    order: index k>0 → μ, k<0 → 1−μ, k=0 → 1 (AND) or 0 (OR).
//! 3. If `Σ w_r == 0`, every output is the midpoint of its range ([`Diagnostics::no_rule_fired`]).
//! 4. Mamdani: on the grid `x_k = lo + k·step`, `step = (hi−lo)/(N−1)` (N = 101 by default),
//!    implied set `imp(w_r, m_r(x_k))` (NOT consequent: `1 − m_r`, 0 consequent: 0), aggregated by
//!    a left fold over rules with AggMethod, then defuzzified (centroid, bisector, mom, som/lom by
//!    |x|). An empty aggregated set gives the midpoint ([`Diagnostics::empty_outputs`]).
//! 5. Sugeno: `Σ w_r z_r / Σ w_r` (wtaver; the denominator sums **all** rules, including those
//!    whose consequent for this output is 0) or `Σ w_r z_r` (wtsum); Imp/Agg are ignored.
//!
//! # Speed without changing a bit
//! The output grid is fixed, so every output MF (and its NOT) is sampled on the grid once, when
//! the [`Evaluator`] is built, together with the index range where each sample row is non-zero.
//! Per evaluation only the inputs are fuzzified and the rules folded; aggregation then runs over
//! the precomputed rows, and only over their non-zero support. This *fast path* is bit-identical
//! to the straightforward *reference path* (also kept, see [`EvalOptions::reference_path`], and
//! compared bit for bit in the tests) because, for finite non-negative strengths and rows:
//! * a rule with `w_r = 0`, a 0 consequent, or a grid point where `m_r = 0` contributes exactly
//!   0, and `max(a, 0) = a`, `a + 0 = a`, `a + 0 − a·0 = a` are exact, so they are skipped;
//! * with max aggregation, `max(imp(w1,m), imp(w2,m)) = imp(max(w1,w2), m)` exactly for min and
//!   for prod (rounding is monotone), so rules sharing a consequent are merged first;
//! * sums and probor keep rule order; the centroid's sums keep grid order (zeros skipped).
//!
//! With max aggregation and the centroid (the common controller configuration) aggregation and
//! defuzzification are fused into one pass over the union of the active supports, computing
//! `g_k = max_s imp(W_s, row_s[k])` and the two centroid sums point by point. All rules firing
//! with a built-in AND (or OR) are folded without per-rule dispatch.
//!
//! The fast path is used when Imp is min/prod, Agg is max/sum/probor, all sampled rows are finite
//! and ≥ 0, the grid is finite, and (checked per evaluation) every rule strength is finite and ≥ 0 — otherwise (NaN
//! input, custom functions) the reference path runs. Neither path allocates.
//!
//! `min`/`max` are fis.c's `x < y ? x : y` / `x > y ? x : y`, which fixes the result with NaN.

use std::fmt;
use std::sync::Arc;

use super::custom::{DefuzzFn, ImpFn, ReduceFn};
use super::error::{EvalError, FisError, FisErrorKind};
use super::mf::{MfKind, fmax, fmin};
use super::{AggMethod, AndMethod, Connection, DefuzzMethod, Fis, FisType, ImpMethod, OrMethod};

/// MATLAB's default number of output sample points (old `evalfis` doc; fis.c `MF_POINT_N`,
/// spec §2.1 step 4).
pub const DEFAULT_POINTS: usize = 101;

/// Largest accepted [`EvalOptions::points`] (bounds the precomputed tables).
pub const MAX_POINTS: usize = 1_000_000;

/// What to do with one kind of diagnostic (MATLAB `evalfisOptions` "warning" / "error" / "none").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiagnosticAction {
    /// Do not report it (the field stays 0/false in [`Diagnostics`]).
    Ignore,
    /// Report it in [`Diagnostics`]; the caller decides whether to print a warning (default).
    #[default]
    Warn,
    /// Make [`Evaluator::eval`] return [`EvalError::Rejected`] (outputs are still written).
    Error,
}

/// Policy per diagnostic kind, as MATLAB's `evalfisOptions` `OutOfRangeInputValueMessage`,
/// `NoRuleFiredMessage` and `EmptyOutputFuzzySetMessage`. Default: all [`DiagnosticAction::Warn`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DiagnosticPolicy {
    /// Inputs outside their declared range.
    pub out_of_range_input: DiagnosticAction,
    /// No rule fired (all outputs set to their range midpoint).
    pub no_rule_fired: DiagnosticAction,
    /// A Mamdani output's aggregated fuzzy set was empty (output set to its range midpoint).
    pub empty_output: DiagnosticAction,
}

/// Evaluator options (MATLAB `evalfisOptions`).
#[derive(Debug, Clone, PartialEq)]
pub struct EvalOptions {
    /// Number of output sample points N > 1 (`NumSamplePoints`); default 101. Any N in
    /// `2..=MAX_POINTS` is honoured as in current MATLAB (the FLT 2.x MEX silently raised
    /// N < 101 to 101; spec §2.1 step 4).
    pub points: usize,
    /// Diagnostic policy.
    pub policy: DiagnosticPolicy,
    /// Always use the straightforward reference path instead of the precomputed fast path
    /// (same results bit for bit; for verification).
    pub reference_path: bool,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            points: DEFAULT_POINTS,
            policy: DiagnosticPolicy::default(),
            reference_path: false,
        }
    }
}

/// What happened during one evaluation that MATLAB would warn about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Diagnostics {
    /// Number of inputs outside their declared range (used unclipped, as MATLAB does). NaN is
    /// not counted (MATLAB's range test is false for NaN).
    pub inputs_out_of_range: u32,
    /// No rule fired (Σ w = 0): every output was set to the midpoint of its range.
    pub no_rule_fired: bool,
    /// Mamdani outputs whose aggregated fuzzy set was empty although some rule fired; each was
    /// set to the midpoint of its range. (Not counted for custom defuzzifiers, which are always
    /// called.)
    pub empty_outputs: u32,
}

impl Diagnostics {
    /// True when nothing was reported.
    pub fn is_clean(&self) -> bool {
        self.inputs_out_of_range == 0 && !self.no_rule_fired && self.empty_outputs == 0
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_clean() {
            return f.write_str("no diagnostics");
        }
        let mut parts = Vec::new();
        if self.inputs_out_of_range > 0 {
            parts.push(format!(
                "{} input value(s) outside the input range (used unclipped)",
                self.inputs_out_of_range
            ));
        }
        if self.no_rule_fired {
            parts.push("no rule fired: outputs set to their range midpoints".to_string());
        }
        if self.empty_outputs > 0 {
            parts.push(format!(
                "{} output(s) with an empty fuzzy set set to their range midpoint",
                self.empty_outputs
            ));
        }
        f.write_str(&parts.join("; "))
    }
}

#[derive(Clone)]
enum Norm {
    Min,
    Prod,
    Max,
    Probor,
    Custom(Arc<ReduceFn>),
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Builtin {
    Min,
    Prod,
    Max,
    Probor,
}

impl Norm {
    fn builtin(&self) -> Option<Builtin> {
        match self {
            Norm::Min => Some(Builtin::Min),
            Norm::Prod => Some(Builtin::Prod),
            Norm::Max => Some(Builtin::Max),
            Norm::Probor => Some(Builtin::Probor),
            Norm::Custom(_) => None,
        }
    }
}

#[derive(Clone)]
enum Imp {
    Min,
    Prod,
    Custom(Arc<ImpFn>),
}

#[derive(Clone)]
enum Agg {
    Max,
    Probor,
    Sum,
    Custom(Arc<ReduceFn>),
}

#[derive(Clone)]
enum Defuzz {
    Centroid,
    Bisector,
    Mom,
    Som,
    Lom,
    Wtaver,
    Wtsum,
    Custom(Arc<DefuzzFn>),
}

/// `cons_slot` marker for a 0 consequent.
const NO_SLOT: u32 = u32::MAX;

#[derive(Clone, Copy)]
enum SugOut {
    Constant(f64),
    /// Offset of N+1 coefficients in `sug_coef`.
    Linear(usize),
}

/// A ready-to-run evaluator for one [`Fis`]. Owns copies of everything it needs (`'static +
/// Send`); after construction [`Evaluator::eval`] performs no heap allocation.
#[derive(Clone)]
pub struct Evaluator {
    sugeno: bool,
    n_in: usize,
    n_out: usize,
    n_rules: usize,
    points: usize,
    in_range: Vec<[f64; 2]>,
    in_off: Vec<usize>,
    in_mfs: Vec<MfKind>,
    /// `[μ of every input MF, 1 − μ of each, 1.0, 0.0]`: rule antecedents index into it.
    ext: Vec<f64>,
    /// Per rule and input: index into `ext` (μ, NOT μ, or the don't-care 1/0).
    ante_ix: Vec<u32>,
    /// Some rule has a NOT antecedent (so `ext` needs the `1 − μ` half).
    uses_not: bool,
    cons: Vec<i32>,
    /// Per rule and Mamdani output: global row slot of the consequent, `NO_SLOT` for 0.
    cons_slot: Vec<u32>,
    weight: Vec<f64>,
    is_and: Vec<bool>,
    w: Vec<f64>,
    vals: Vec<f64>,
    and_op: Norm,
    or_op: Norm,
    /// The built-in operator every rule uses, when they all use the same one (`None`: mixed or
    /// custom).
    uniform: Option<Builtin>,
    imp: Imp,
    agg: Agg,
    defuzz: Defuzz,
    out_range: Vec<[f64; 2]>,
    grid: Vec<f64>,
    slot_base: Vec<usize>,
    rows: Vec<f64>,
    support: Vec<(usize, usize)>,
    /// Merged strength per row slot.
    slot_w: Vec<f64>,
    /// For each row slot, the rules (in rule order) whose consequent is that slot: CSR
    /// `slot_rules[slot_rules_start[s]..slot_rules_start[s + 1]]`.
    slot_rules_start: Vec<usize>,
    slot_rules: Vec<u32>,
    /// Per output, the row slots some rule uses: `used_slots[used_base[j]..used_base[j + 1]]`
    /// (others keep strength 0 forever).
    used_base: Vec<usize>,
    used_slots: Vec<u32>,
    /// Active (row offset, strength) pairs of the current output (capacity reserved at build).
    active: Vec<(usize, f64)>,
    fast: bool,
    merge: bool,
    agg_buf: Vec<f64>,
    col: Vec<f64>,
    sug: Vec<SugOut>,
    sug_base: Vec<usize>,
    sug_coef: Vec<f64>,
    policy: DiagnosticPolicy,
    reference: bool,
}

impl fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Evaluator")
            .field("sugeno", &self.sugeno)
            .field("inputs", &self.n_in)
            .field("outputs", &self.n_out)
            .field("rules", &self.n_rules)
            .field("points", &self.points)
            .field("fast_path", &(self.fast && !self.reference))
            .finish_non_exhaustive()
    }
}

impl Evaluator {
    /// Builds an evaluator with MATLAB's defaults (101 points, all diagnostics reported).
    pub fn new(fis: &Fis) -> Evaluator {
        Self::build(fis, &EvalOptions::default())
    }

    /// Builds an evaluator with options; errors if `points < 2` or `points > MAX_POINTS`.
    pub fn with_options(fis: &Fis, opts: EvalOptions) -> Result<Evaluator, FisError> {
        if opts.points < 2 || opts.points > MAX_POINTS {
            return Err(FisError::new(
                fis.name(),
                None,
                FisErrorKind::InvalidOption(format!(
                    "points must be an integer in 2..={MAX_POINTS} (MATLAB NumSamplePoints > 1), \
                     got {}",
                    opts.points
                )),
            ));
        }
        Ok(Self::build(fis, &opts))
    }

    fn build(fis: &Fis, opts: &EvalOptions) -> Evaluator {
        let n_in = fis.inputs.len();
        let n_out = fis.outputs.len();
        let n_rules = fis.rules.len();
        let points = opts.points;
        let sugeno = fis.fis_type == FisType::Sugeno;
        let mut in_off = Vec::with_capacity(n_in + 1);
        let mut in_mfs = Vec::new();
        in_off.push(0);
        for v in &fis.inputs {
            in_mfs.extend(v.mfs.iter().map(|m| m.kind.clone()));
            in_off.push(in_mfs.len());
        }
        let n_mu = in_mfs.len();
        let mut ante_ix = Vec::with_capacity(n_rules * n_in);
        let mut cons = Vec::with_capacity(n_rules * n_out);
        for r in &fis.rules {
            for (i, &k) in r.antecedent.iter().enumerate() {
                let m = in_off[i] + (k.unsigned_abs() as usize).saturating_sub(1);
                ante_ix.push(if k > 0 {
                    m
                } else if k < 0 {
                    n_mu + m
                } else if r.connection == Connection::And {
                    2 * n_mu
                } else {
                    2 * n_mu + 1
                } as u32);
            }
            cons.extend_from_slice(&r.consequent);
        }
        let mut ext = vec![0.0; 2 * n_mu + 2];
        ext[2 * n_mu] = 1.0;
        let unreg = |n: &str| -> Arc<ReduceFn> {
            // Unreachable via the reader (Mamdani custom methods are always registered); a NaN
            // stand-in keeps the evaluator total instead of panicking.
            let _ = n;
            Arc::new(|_: &[f64]| f64::NAN)
        };
        let and_op = match &fis.and_method {
            AndMethod::Min => Norm::Min,
            AndMethod::Prod => Norm::Prod,
            AndMethod::Custom(c) => {
                Norm::Custom(c.func().cloned().unwrap_or_else(|| unreg(c.name())))
            }
        };
        let or_op = match &fis.or_method {
            OrMethod::Max => Norm::Max,
            OrMethod::Probor => Norm::Probor,
            OrMethod::Custom(c) => {
                Norm::Custom(c.func().cloned().unwrap_or_else(|| unreg(c.name())))
            }
        };
        let imp = match &fis.imp_method {
            ImpMethod::Min => Imp::Min,
            ImpMethod::Prod => Imp::Prod,
            ImpMethod::Custom(c) => match c.func() {
                Some(f) => Imp::Custom(f.clone()),
                None => Imp::Custom(Arc::new(|_: f64, _: f64| f64::NAN)),
            },
        };
        let agg = match &fis.agg_method {
            AggMethod::Max => Agg::Max,
            AggMethod::Probor => Agg::Probor,
            AggMethod::Sum => Agg::Sum,
            AggMethod::Custom(c) => {
                Agg::Custom(c.func().cloned().unwrap_or_else(|| unreg(c.name())))
            }
        };
        let defuzz = match &fis.defuzz_method {
            DefuzzMethod::Centroid => Defuzz::Centroid,
            DefuzzMethod::Bisector => Defuzz::Bisector,
            DefuzzMethod::Mom => Defuzz::Mom,
            DefuzzMethod::Som => Defuzz::Som,
            DefuzzMethod::Lom => Defuzz::Lom,
            DefuzzMethod::Wtaver => Defuzz::Wtaver,
            DefuzzMethod::Wtsum => Defuzz::Wtsum,
            DefuzzMethod::Custom(c) => match c.func() {
                Some(f) => Defuzz::Custom(f.clone()),
                None => Defuzz::Custom(Arc::new(|_: &[f64], _: &[f64]| f64::NAN)),
            },
        };
        let out_range: Vec<[f64; 2]> = fis.outputs.iter().map(|v| v.range).collect();
        let mut grid = Vec::new();
        let mut slot_base = Vec::with_capacity(n_out + 1);
        let mut rows = Vec::new();
        let mut support = Vec::new();
        let mut sug = Vec::new();
        let mut sug_base = Vec::with_capacity(n_out + 1);
        let mut sug_coef = Vec::new();
        let mut rows_ok = true;
        if sugeno {
            for v in &fis.outputs {
                sug_base.push(sug.len());
                for m in &v.mfs {
                    sug.push(match &m.kind {
                        MfKind::Constant(c) => SugOut::Constant(*c),
                        MfKind::Linear(p) => {
                            let off = sug_coef.len();
                            sug_coef.extend_from_slice(&p[..n_in + 1]);
                            SugOut::Linear(off)
                        }
                        // The reader only admits constant/linear Sugeno outputs.
                        _ => SugOut::Constant(f64::NAN),
                    });
                }
            }
            sug_base.push(sug.len());
        } else {
            for v in &fis.outputs {
                let [lo, hi] = v.range;
                let step = (hi - lo) / (points - 1) as f64;
                let g0 = grid.len();
                for k in 0..points {
                    grid.push(lo + step * k as f64);
                }
                slot_base.push(support.len());
                for m in &v.mfs {
                    for not in [false, true] {
                        let start = rows.len();
                        for k in 0..points {
                            let mv = m.kind.eval(grid[g0 + k]);
                            let val = if not { 1.0 - mv } else { mv };
                            // `+ 0.0` normalises -0.0 (changes no arithmetic result).
                            let val = val + 0.0;
                            rows_ok &= val.is_finite() && val >= 0.0;
                            rows.push(val);
                        }
                        let row = &rows[start..];
                        let first = row.iter().position(|&x| x != 0.0);
                        let sup = match first {
                            Some(a) => {
                                let b = row.iter().rposition(|&x| x != 0.0).map_or(a, |b| b) + 1;
                                (a, b)
                            }
                            None => (0, 0),
                        };
                        support.push(sup);
                    }
                }
            }
            slot_base.push(support.len());
        }
        let mut cons_slot = Vec::with_capacity(if sugeno { 0 } else { n_rules * n_out });
        if !sugeno {
            for r in &fis.rules {
                for (j, &k) in r.consequent.iter().enumerate() {
                    cons_slot.push(if k == 0 {
                        NO_SLOT
                    } else {
                        (slot_base[j] + 2 * (k.unsigned_abs() as usize - 1) + usize::from(k < 0))
                            as u32
                    });
                }
            }
        }
        let n_slots = support.len();
        let mut slot_rules_start = Vec::with_capacity(n_slots + 1);
        let mut slot_rules = Vec::new();
        for s in 0..n_slots {
            slot_rules_start.push(slot_rules.len());
            for r in 0..n_rules {
                for j in 0..n_out {
                    if cons_slot[r * n_out + j] == s as u32 {
                        slot_rules.push(r as u32);
                    }
                }
            }
        }
        slot_rules_start.push(slot_rules.len());
        let mut used_base = Vec::with_capacity(n_out + 1);
        let mut used_slots = Vec::new();
        if !sugeno {
            for j in 0..n_out {
                used_base.push(used_slots.len());
                for s in slot_base[j]..slot_base[j + 1] {
                    if slot_rules_start[s + 1] > slot_rules_start[s] {
                        used_slots.push(s as u32);
                    }
                }
            }
            used_base.push(used_slots.len());
        }
        // Skipping zero terms of the centroid sums is exact only for finite grid points
        // (0 · ∞ = NaN); a grid overflows when hi − lo does.
        let grid_ok = grid.iter().all(|x: &f64| x.is_finite());
        let fast = !sugeno
            && rows_ok
            && grid_ok
            && matches!(imp, Imp::Min | Imp::Prod)
            && matches!(agg, Agg::Max | Agg::Sum | Agg::Probor);
        let merge = matches!(agg, Agg::Max);
        let all_and = fis.rules.iter().all(|r| r.connection == Connection::And);
        let all_or = fis.rules.iter().all(|r| r.connection == Connection::Or);
        // Built-in input MFs give μ in [0, 1] or NaN (for any input), and the built-in operators
        // keep values in [0, 1+ε]; so strengths are finite and >= 0 unless NaN. Only then is the
        // cheap NaN test of `fire_uniform` a complete check.
        let bounded = in_mfs.iter().all(|m| !matches!(m, MfKind::Custom { .. }));
        let uniform = if !bounded {
            None
        } else if all_and {
            and_op.builtin()
        } else if all_or {
            or_op.builtin()
        } else {
            None
        };
        Evaluator {
            sugeno,
            n_in,
            n_out,
            n_rules,
            points,
            in_range: fis.inputs.iter().map(|v| v.range).collect(),
            in_off,
            ext,
            in_mfs,
            uses_not: fis
                .rules
                .iter()
                .any(|r| r.antecedent.iter().any(|&k| k < 0)),
            ante_ix,
            cons,
            cons_slot,
            weight: fis.rules.iter().map(|r| r.weight).collect(),
            is_and: fis
                .rules
                .iter()
                .map(|r| r.connection == Connection::And)
                .collect(),
            w: vec![0.0; n_rules],
            vals: vec![0.0; n_in],
            and_op,
            or_op,
            uniform,
            imp,
            agg,
            defuzz,
            out_range,
            grid,
            slot_w: vec![0.0; support.len()],
            slot_rules_start,
            slot_rules,
            used_base,
            used_slots,
            active: Vec::with_capacity(
                slot_base.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0),
            ),
            slot_base,
            rows,
            support,
            fast,
            merge,
            agg_buf: vec![0.0; if sugeno { 0 } else { points }],
            col: vec![0.0; n_rules],
            sug,
            sug_base,
            sug_coef,
            policy: opts.policy,
            reference: opts.reference_path,
        }
    }

    /// Number of FIS inputs (length of the `inputs` slice of [`Evaluator::eval`]).
    pub fn num_inputs(&self) -> usize {
        self.n_in
    }
    /// Number of FIS outputs (length of the `outputs` slice of [`Evaluator::eval`]).
    pub fn num_outputs(&self) -> usize {
        self.n_out
    }
    /// Number of rules (length of [`Evaluator::rule_strengths`]).
    pub fn num_rules(&self) -> usize {
        self.n_rules
    }
    /// Number of output sample points N.
    pub fn points(&self) -> usize {
        self.points
    }
    /// Firing strength `w_r` (rule weight included) of every rule from the last evaluation
    /// (zeros before the first).
    pub fn rule_strengths(&self) -> &[f64] {
        &self.w
    }
    /// The Mamdani sample grid of output `j` (`lo + k·step`), empty for Sugeno or bad `j`.
    pub fn output_grid(&self, j: usize) -> &[f64] {
        self.grid
            .get(j * self.points..(j + 1) * self.points)
            .unwrap_or(&[])
    }
    /// Whether the precomputed fast path is available for this model (see the module docs).
    pub fn uses_fast_path(&self) -> bool {
        self.fast && !self.reference
    }

    /// Evaluates the FIS for one input vector (one value per FIS input, in FIS order, in each
    /// input's unit), writing one value per output. Returns the diagnostics MATLAB would warn
    /// about (filtered by the policy), or [`EvalError`] on wrong slice lengths or a diagnostic
    /// whose policy is [`DiagnosticAction::Error`] (outputs written in that case too).
    pub fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<Diagnostics, EvalError> {
        if inputs.len() != self.n_in {
            return Err(EvalError::InputLength {
                expected: self.n_in,
                got: inputs.len(),
            });
        }
        if outputs.len() != self.n_out {
            return Err(EvalError::OutputLength {
                expected: self.n_out,
                got: outputs.len(),
            });
        }
        let mut diag = Diagnostics::default();
        // 1. Fuzzify (no clipping).
        for (i, &x) in inputs.iter().enumerate() {
            let [lo, hi] = self.in_range[i];
            if x < lo || x > hi {
                diag.inputs_out_of_range += 1;
            }
            let n_mu = self.in_mfs.len();
            for m in self.in_off[i]..self.in_off[i + 1] {
                let v = self.in_mfs[m].eval(x);
                self.ext[m] = v;
                if self.uses_not {
                    self.ext[n_mu + m] = 1.0 - v;
                }
            }
        }
        // 2. Rule strengths.
        let (all_ok, any_pos) = match self.uniform {
            Some(Builtin::Min) => self.fire_uniform(fmin),
            Some(Builtin::Max) => self.fire_uniform(fmax),
            Some(Builtin::Prod) => self.fire_uniform(|a, b| a * b),
            Some(Builtin::Probor) => self.fire_uniform(|a, b| a + b - a * b),
            None => self.fire_rules(),
        };
        // Σ w in rule order (Sugeno denominator; the no-fire test otherwise). When every w is
        // finite and >= 0, `Σ w == 0` exactly iff no w is > 0 (a sum of non-negative numbers
        // cannot round to 0), so the Mamdani fast path skips the sequential sum.
        let total = if self.sugeno || !all_ok {
            let mut t = 0.0;
            for &w in &self.w {
                t += w;
            }
            t
        } else if any_pos {
            1.0
        } else {
            0.0
        };
        // 3. No rule fired.
        if total == 0.0 {
            for (o, r) in outputs.iter_mut().zip(&self.out_range) {
                *o = (r[0] + r[1]) / 2.0;
            }
            diag.no_rule_fired = true;
        } else if self.sugeno {
            self.sugeno_outputs(inputs, total, outputs);
        } else {
            let fast = self.fast && all_ok && !self.reference;
            for (j, out) in outputs.iter_mut().enumerate() {
                let (y, empty) = if fast && self.merge && matches!(self.defuzz, Defuzz::Centroid) {
                    self.fused_centroid(j)
                } else {
                    let (a, b) = if fast {
                        self.aggregate_fast(j)
                    } else {
                        self.aggregate_reference(j);
                        (0, self.points)
                    };
                    self.defuzzify(j, a, b)
                };
                *out = y;
                diag.empty_outputs += empty as u32;
            }
        }
        self.apply_policy(diag)
    }

    fn apply_policy(&self, mut d: Diagnostics) -> Result<Diagnostics, EvalError> {
        use DiagnosticAction::{Error, Ignore};
        let p = self.policy;
        if p.out_of_range_input == Ignore {
            d.inputs_out_of_range = 0;
        }
        if p.no_rule_fired == Ignore {
            d.no_rule_fired = false;
        }
        if p.empty_output == Ignore {
            d.empty_outputs = 0;
        }
        let reject = (p.out_of_range_input == Error && d.inputs_out_of_range > 0)
            || (p.no_rule_fired == Error && d.no_rule_fired)
            || (p.empty_output == Error && d.empty_outputs > 0);
        if reject {
            Err(EvalError::Rejected(d))
        } else {
            Ok(d)
        }
    }

    /// Computes `w` for every rule; returns (all strengths finite and ≥ 0, some strength > 0).
    fn fire_rules(&mut self) -> (bool, bool) {
        let n_in = self.n_in;
        let ext = &self.ext;
        let mut all_ok = true;
        let mut any_pos = false;
        for r in 0..self.n_rules {
            let ix = &self.ante_ix[r * n_in..(r + 1) * n_in];
            let and = self.is_and[r];
            let op = if and { &self.and_op } else { &self.or_op };
            let f = match ix.split_first() {
                None => {
                    if and {
                        1.0
                    } else {
                        0.0
                    }
                }
                Some((&first, rest)) => {
                    let mut acc = ext[first as usize];
                    match op {
                        Norm::Min => {
                            for &k in rest {
                                acc = fmin(acc, ext[k as usize]);
                            }
                            acc
                        }
                        Norm::Max => {
                            for &k in rest {
                                acc = fmax(acc, ext[k as usize]);
                            }
                            acc
                        }
                        Norm::Prod => {
                            for &k in rest {
                                acc *= ext[k as usize];
                            }
                            acc
                        }
                        Norm::Probor => {
                            for &k in rest {
                                let b = ext[k as usize];
                                acc = acc + b - acc * b;
                            }
                            acc
                        }
                        Norm::Custom(func) => {
                            for (v, &k) in self.vals.iter_mut().zip(ix) {
                                *v = ext[k as usize];
                            }
                            func(&self.vals)
                        }
                    }
                }
            };
            let w = self.weight[r] * f;
            // NaN fails `>=`; +Inf fails `<`.
            all_ok &= (0.0..f64::INFINITY).contains(&w);
            any_pos |= w > 0.0;
            self.w[r] = w;
        }
        (all_ok, any_pos)
    }

    /// [`Self::fire_rules`] for models whose rules all use the same built-in operator `op` and
    /// whose input MFs are all built in (same left fold, no per-rule dispatch; strengths are
    /// then in [0, 1+ε] or NaN, so "all finite and >= 0" is "no NaN").
    #[inline(always)]
    fn fire_uniform(&mut self, op: impl Fn(f64, f64) -> f64) -> (bool, bool) {
        let n_in = self.n_in;
        let ext = &self.ext;
        let mut nan = false;
        let mut any_pos = false;
        if n_in == 0 {
            return self.fire_rules();
        }
        if n_in == 2 {
            for ((w, ix), &weight) in self
                .w
                .iter_mut()
                .zip(self.ante_ix.chunks_exact(2))
                .zip(&self.weight)
            {
                let v = weight * op(ext[ix[0] as usize], ext[ix[1] as usize]);
                nan |= v.is_nan();
                any_pos |= v > 0.0;
                *w = v;
            }
            return (!nan, any_pos);
        }
        for ((w, ix), &weight) in self
            .w
            .iter_mut()
            .zip(self.ante_ix.chunks_exact(n_in))
            .zip(&self.weight)
        {
            let mut acc = ext[ix[0] as usize];
            for &k in &ix[1..] {
                acc = op(acc, ext[k as usize]);
            }
            let v = weight * acc;
            nan |= v.is_nan();
            any_pos |= v > 0.0;
            *w = v;
        }
        (!nan, any_pos)
    }

    fn sugeno_outputs(&self, inputs: &[f64], total: f64, outputs: &mut [f64]) {
        let n_in = self.n_in;
        for (j, out) in outputs.iter_mut().enumerate() {
            let base = self.sug_base[j];
            let mut num = 0.0;
            for r in 0..self.n_rules {
                let k = self.cons[r * self.n_out + j];
                let z = if k == 0 {
                    0.0
                } else {
                    match self.sug[base + k as usize - 1] {
                        SugOut::Constant(c) => c,
                        SugOut::Linear(off) => {
                            let p = &self.sug_coef[off..off + n_in + 1];
                            let mut z = 0.0;
                            for i in 0..n_in {
                                z += inputs[i] * p[i];
                            }
                            z + p[n_in]
                        }
                    }
                };
                num += self.w[r] * z;
            }
            *out = match self.defuzz {
                Defuzz::Wtsum => num,
                _ => num / total,
            };
        }
    }

    /// Straightforward aggregation over the full grid (spec §2.1 step 4, mlref order).
    fn aggregate_reference(&mut self, j: usize) {
        let n = self.points;
        for k in 0..n {
            let mut acc = 0.0;
            for r in 0..self.n_rules {
                let s = self.cons_slot[r * self.n_out + j];
                let m = if s == NO_SLOT {
                    0.0
                } else {
                    self.rows[s as usize * n + k]
                };
                let w = self.w[r];
                let v = match &self.imp {
                    Imp::Min => fmin(w, m),
                    Imp::Prod => w * m,
                    Imp::Custom(f) => f(w, m),
                };
                match &self.agg {
                    Agg::Custom(_) => self.col[r] = v,
                    _ if r == 0 => acc = v,
                    Agg::Max => acc = fmax(acc, v),
                    Agg::Probor => acc = acc + v - acc * v,
                    Agg::Sum => acc += v,
                }
            }
            self.agg_buf[k] = match &self.agg {
                Agg::Custom(f) => f(&self.col),
                _ => acc,
            };
        }
    }

    /// `slot_w[s] = max of w_r over the rules whose consequent is slot s` for output j (0 for
    /// none). Order-free and exact for non-NaN strengths; one register fold per slot.
    #[inline(always)]
    fn merge_slots(&mut self, j: usize) {
        for &s in &self.used_slots[self.used_base[j]..self.used_base[j + 1]] {
            let s = s as usize;
            let mut m = 0.0;
            for &r in &self.slot_rules[self.slot_rules_start[s]..self.slot_rules_start[s + 1]] {
                m = fmax(m, self.w[r as usize]);
            }
            self.slot_w[s] = m;
        }
    }

    /// Max aggregation (min/prod implication) fused with the centroid, point by point over the
    /// union of the active supports: the aggregated value at each point is the max over the
    /// merged consequent rows (exact, order-free), and the two centroid sums run in grid order
    /// exactly as in [`Self::defuzzify`], so the result is bit-identical to the reference path.
    fn fused_centroid(&mut self, j: usize) -> (f64, bool) {
        let n = self.points;
        self.merge_slots(j);
        let (mut lo, mut hi) = (n, 0usize);
        self.active.clear();
        for &s in &self.used_slots[self.used_base[j]..self.used_base[j + 1]] {
            let s = s as usize;
            let w = self.slot_w[s];
            let (a, b) = self.support[s];
            if w > 0.0 && a < b {
                lo = lo.min(a);
                hi = hi.max(b);
                // Within the reserved capacity: no allocation.
                self.active.push((s * n, w));
            }
        }
        let [rlo, rhi] = self.out_range[j];
        let mid = (rlo + rhi) / 2.0;
        if lo >= hi {
            return (mid, true);
        }
        let (total, sum) = if matches!(self.imp, Imp::Min) {
            self.fused_sums(j, lo, hi, fmin)
        } else {
            self.fused_sums(j, lo, hi, |w, m| w * m)
        };
        if total == 0.0 {
            (mid, true)
        } else {
            (sum / total, false)
        }
    }

    /// The centroid sums `(Σ g_k, Σ g_k x_k)` over `lo..hi` in grid order, with
    /// `g_k = max_s imp(W_s, row_s[k])` over the active slots (unrolled for 1–3 slots).
    #[inline(always)]
    fn fused_sums(
        &self,
        j: usize,
        lo: usize,
        hi: usize,
        imp: impl Fn(f64, f64) -> f64,
    ) -> (f64, f64) {
        let n = self.points;
        let grid = &self.grid[j * n + lo..j * n + hi];
        let row = |off: usize| &self.rows[off + lo..off + hi];
        let (mut total, mut sum) = (0.0, 0.0);
        match self.active[..] {
            [(o0, w0)] => {
                for (&x, &m0) in grid.iter().zip(row(o0)) {
                    let g = fmax(0.0, imp(w0, m0));
                    total += g;
                    sum += g * x;
                }
            }
            [(o0, w0), (o1, w1)] => {
                for ((&x, &m0), &m1) in grid.iter().zip(row(o0)).zip(row(o1)) {
                    let g = fmax(fmax(0.0, imp(w0, m0)), imp(w1, m1));
                    total += g;
                    sum += g * x;
                }
            }
            [(o0, w0), (o1, w1), (o2, w2)] => {
                for (((&x, &m0), &m1), &m2) in grid.iter().zip(row(o0)).zip(row(o1)).zip(row(o2)) {
                    let g = fmax(fmax(fmax(0.0, imp(w0, m0)), imp(w1, m1)), imp(w2, m2));
                    total += g;
                    sum += g * x;
                }
            }
            _ => {
                for (k, &x) in (lo..hi).zip(grid) {
                    let mut g = 0.0;
                    for &(off, w) in &self.active {
                        g = fmax(g, imp(w, self.rows[off + k]));
                    }
                    total += g;
                    sum += g * x;
                }
            }
        }
        (total, sum)
    }

    /// Aggregation over precomputed rows and their supports; returns the index range outside
    /// which the aggregated set is zero. Bit-identical to [`Self::aggregate_reference`] under
    /// the conditions in the module docs.
    fn aggregate_fast(&mut self, j: usize) -> (usize, usize) {
        let n = self.points;
        let (mut lo, mut hi) = (n, 0usize);
        let min_imp = matches!(self.imp, Imp::Min);
        // The centroid reads only the union of the active supports; the other defuzzifiers
        // read the whole grid.
        let centroid = matches!(self.defuzz, Defuzz::Centroid);
        if self.merge {
            let (s0, s1) = (self.slot_base[j], self.slot_base[j + 1]);
            self.merge_slots(j);
            for s in s0..s1 {
                let (a, b) = self.support[s];
                if self.slot_w[s] > 0.0 && a < b {
                    lo = lo.min(a);
                    hi = hi.max(b);
                }
            }
            if centroid {
                if lo < hi {
                    self.agg_buf[lo..hi].fill(0.0);
                }
            } else {
                self.agg_buf.fill(0.0);
            }
            for s in s0..s1 {
                let w = self.slot_w[s];
                let (a, b) = self.support[s];
                if w > 0.0 && a < b {
                    let row = &self.rows[s * n + a..s * n + b];
                    let g = &mut self.agg_buf[a..b];
                    if min_imp {
                        for (g, &m) in g.iter_mut().zip(row) {
                            *g = fmax(*g, fmin(w, m));
                        }
                    } else {
                        for (g, &m) in g.iter_mut().zip(row) {
                            *g = fmax(*g, w * m);
                        }
                    }
                }
            }
        } else {
            self.agg_buf.fill(0.0);
            let sum = matches!(self.agg, Agg::Sum);
            for r in 0..self.n_rules {
                let w = self.w[r];
                let s = self.cons_slot[r * self.n_out + j];
                if !(w > 0.0 && s != NO_SLOT) {
                    continue;
                }
                let s = s as usize;
                let (a, b) = self.support[s];
                if a >= b {
                    continue;
                }
                lo = lo.min(a);
                hi = hi.max(b);
                let row = &self.rows[s * n + a..s * n + b];
                let g = &mut self.agg_buf[a..b];
                for (g, &m) in g.iter_mut().zip(row) {
                    let v = if min_imp { fmin(w, m) } else { w * m };
                    *g = if sum { *g + v } else { *g + v - *g * v };
                }
            }
        }
        if lo >= hi { (0, 0) } else { (lo, hi) }
    }

    /// Defuzzifies `agg_buf` for output `j`; `a..b` bounds its non-zero part (used by the
    /// centroid). Returns (value, empty-set flag).
    fn defuzzify(&self, j: usize, a: usize, b: usize) -> (f64, bool) {
        let n = self.points;
        let [lo, hi] = self.out_range[j];
        let mid = (lo + hi) / 2.0;
        let grid = &self.grid[j * n..(j + 1) * n];
        let mu = &self.agg_buf[..];
        if let Defuzz::Custom(f) = &self.defuzz {
            return (f(grid, mu), false);
        }
        if let Defuzz::Centroid = self.defuzz {
            let mut total = 0.0;
            let mut s = 0.0;
            for (&m, &x) in mu[a..b].iter().zip(&grid[a..b]) {
                total += m;
                s += m * x;
            }
            if total == 0.0 {
                return (mid, true);
            }
            return (s / total, false);
        }
        let mut total = 0.0;
        for &v in mu {
            total += v;
        }
        if total == 0.0 {
            return (mid, true);
        }
        let y = match self.defuzz {
            Defuzz::Bisector => {
                let half = total / 2.0;
                let mut s = 0.0;
                let mut y = grid[n - 1];
                for (k, &v) in mu.iter().enumerate() {
                    s += v;
                    if s >= half {
                        y = grid[k];
                        break;
                    }
                }
                y
            }
            Defuzz::Mom | Defuzz::Som | Defuzz::Lom => {
                let mut m = mu[0];
                for &v in &mu[1..] {
                    m = fmax(v, m);
                }
                match self.defuzz {
                    Defuzz::Mom => {
                        let (mut sum, mut cnt) = (0usize, 0usize);
                        for (k, &v) in mu.iter().enumerate() {
                            if v == m {
                                sum += k;
                                cnt += 1;
                            }
                        }
                        let step = (hi - lo) / (n - 1) as f64;
                        if cnt == 0 {
                            f64::NAN
                        } else {
                            lo + step * sum as f64 / cnt as f64
                        }
                    }
                    Defuzz::Som => {
                        let mut best = f64::INFINITY;
                        let mut y = f64::NAN;
                        for (k, &v) in mu.iter().enumerate() {
                            if v == m {
                                let d = grid[k].abs();
                                if d < best {
                                    best = d;
                                    y = grid[k];
                                }
                            }
                        }
                        y
                    }
                    _ => {
                        let mut best = f64::NEG_INFINITY;
                        let mut y = f64::NAN;
                        for (k, &v) in mu.iter().enumerate() {
                            if v == m {
                                let d = grid[k].abs();
                                if d > best {
                                    best = d;
                                    y = grid[k];
                                }
                            }
                        }
                        y
                    }
                }
            }
            // Centroid, Custom handled above; Wtaver/Wtsum are Sugeno-only (reader-enforced).
            _ => f64::NAN,
        };
        (y, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_static<T: Send + Sync + 'static>() {}

    #[test]
    fn evaluator_is_send_static() {
        assert_send_static::<Evaluator>();
        assert_send_static::<Fis>();
        assert_send_static::<crate::fis::CustomFunctions>();
    }

    #[test]
    fn options_validated() {
        let text = "[System]\nName='t'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\n\
                    Name='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n[Output1]\n\
                    Name='y'\nRange=[0 1]\nNumMFs=1\nMF1='b':'trimf',[0 0.5 1]\n[Rules]\n1, 1 (1) : 1\n";
        let fis = Fis::parse(text, "t.fis").unwrap();
        for p in [0, 1, MAX_POINTS + 1] {
            let e = Evaluator::with_options(
                &fis,
                EvalOptions {
                    points: p,
                    ..Default::default()
                },
            )
            .unwrap_err();
            assert!(e.to_string().contains("points must be"), "{e}");
        }
        let mut ev = Evaluator::with_options(
            &fis,
            EvalOptions {
                points: 2,
                ..Default::default()
            },
        )
        .unwrap();
        let mut y = [0.0];
        // 2 points: grid {0, 1}, trimf is 0 at both -> empty set -> midpoint.
        let d = ev.eval(&[0.5], &mut y).unwrap();
        assert_eq!(y[0], 0.5);
        assert_eq!(d.empty_outputs, 1);
        assert!(!d.no_rule_fired);
        assert_eq!(
            ev.eval(&[0.5, 1.0], &mut y).unwrap_err(),
            EvalError::InputLength {
                expected: 1,
                got: 2
            }
        );
        assert_eq!(
            ev.eval(&[0.5], &mut []).unwrap_err(),
            EvalError::OutputLength {
                expected: 1,
                got: 0
            }
        );
    }

    #[test]
    fn overflowing_grid_disables_fast_path() {
        // hi - lo overflows: step = inf, grid point 0 = lo + inf * 0 = NaN.
        let text = "[System]\nName='t'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\n\
                    Name='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n[Output1]\n\
                    Name='y'\nRange=[-1e308 1e308]\nNumMFs=1\nMF1='b':'smf',[0 1]\n\
                    [Rules]\n1, 1 (1) : 1\n";
        let fis = Fis::parse(text, "t.fis").unwrap();
        let mut ev = Evaluator::new(&fis);
        assert!(!ev.uses_fast_path());
        let mut y = [0.0];
        ev.eval(&[0.5], &mut y).unwrap();
        assert!(
            y[0].is_nan(),
            "the MATLAB formula on this grid gives NaN, got {}",
            y[0]
        );
    }

    #[test]
    fn policy_filters_and_rejects() {
        let text = "[System]\nName='t'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\n\
                    Name='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n[Output1]\n\
                    Name='y'\nRange=[0 4]\nNumMFs=1\nMF1='b':'trimf',[0 2 4]\n[Rules]\n1, 1 (1) : 1\n";
        let fis = Fis::parse(text, "t.fis").unwrap();
        let mut ev = Evaluator::new(&fis);
        let mut y = [0.0];
        let d = ev.eval(&[2.0], &mut y).unwrap();
        assert_eq!(d.inputs_out_of_range, 1);
        assert!(d.no_rule_fired);
        assert_eq!(y[0], 2.0);
        assert!(d.to_string().contains("no rule fired"));
        let mut policy = DiagnosticPolicy {
            out_of_range_input: DiagnosticAction::Ignore,
            ..Default::default()
        };
        let mut ev = Evaluator::with_options(
            &fis,
            EvalOptions {
                policy,
                ..Default::default()
            },
        )
        .unwrap();
        let d = ev.eval(&[2.0], &mut y).unwrap();
        assert_eq!(d.inputs_out_of_range, 0);
        assert!(d.no_rule_fired);
        policy.no_rule_fired = DiagnosticAction::Error;
        let mut ev = Evaluator::with_options(
            &fis,
            EvalOptions {
                policy,
                ..Default::default()
            },
        )
        .unwrap();
        y[0] = -1.0;
        match ev.eval(&[2.0], &mut y) {
            Err(EvalError::Rejected(d)) => assert!(d.no_rule_fired),
            other => panic!("expected rejection, got {other:?}"),
        }
        assert_eq!(y[0], 2.0, "outputs are written even when rejected");
        assert!(ev.eval(&[0.5], &mut y).unwrap().is_clean());
    }
}
