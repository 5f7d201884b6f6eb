//! The evaluation plan: everything about a [`Fis`] that does not change between evaluations,
//! built once ([`EvalPlan::new`]) in named steps and then shared read-only (`Send + Sync`, cheap
//! to share through an [`Arc`]) by any number of [`Evaluator`](super::Evaluator)s.
//!
//! Build steps, in order:
//! 1. [`InputTables::build`] — input ranges and the flat list of input MFs;
//! 2. [`RuleTables::build`] — per rule, the antecedent indices into the fuzzified-input vector,
//!    weights and connections, and per input MF the rules it can fire;
//! 3. [`Operators::build`] — the And/Or/Imp/Agg/Defuzz methods as closed enums;
//! 4. [`OutputTables::build`] (Mamdani) — the output grids, every output MF and its NOT sampled
//!    on its grid ("rows"), with their non-zero supports and running sums;
//! 5. [`SlotIndex::build`] (Mamdani) — which rows each rule's consequents select, and the
//!    inverse index (rules per row);
//! 6. [`SugenoTables::build`] (Sugeno) — the constant/linear rule outputs;
//! 7. [`EvalPlan::fast_path_applies`] — whether the precomputed fast path is exact for the model;
//! 8. [`FiringGrid::build`] (Mamdani, two inputs, AND rules) — the rules of each pair of input
//!    MFs, so that an evaluation visits only the rules that can fire.

use std::sync::Arc;

use super::custom::{DefuzzFn, ImpFn, ReduceFn};
use super::error::{FisError, FisErrorKind};
use super::eval::{DiagnosticPolicy, EvalOptions, MAX_POINTS};
use super::mf::MfKind;
use super::{AggMethod, AndMethod, Connection, DefuzzMethod, Fis, FisType, ImpMethod, OrMethod};

/// A rule-combination operator (AndMethod or OrMethod).
#[derive(Clone)]
pub(super) enum Norm {
    Min,
    Prod,
    Max,
    Probor,
    Custom(Arc<ReduceFn>),
}

/// A built-in [`Norm`].
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Builtin {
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

/// Implication method.
#[derive(Clone)]
pub(super) enum Imp {
    Min,
    Prod,
    Custom(Arc<ImpFn>),
}

/// Aggregation method.
#[derive(Clone)]
pub(super) enum Agg {
    Max,
    Probor,
    Sum,
    Custom(Arc<ReduceFn>),
}

/// Defuzzification method.
#[derive(Clone)]
pub(super) enum Defuzz {
    Centroid,
    Bisector,
    Mom,
    Som,
    Lom,
    Wtaver,
    Wtsum,
    Custom(Arc<DefuzzFn>),
}

/// `SlotIndex::cons_slot` marker for a 0 consequent.
pub(super) const NO_SLOT: u32 = u32::MAX;

/// One Sugeno output MF.
#[derive(Clone, Copy)]
pub(super) enum SugOut {
    Constant(f64),
    /// Offset of N+1 coefficients in `SugenoTables::coef`.
    Linear(usize),
}

/// Step 1: the inputs.
pub(super) struct InputTables {
    /// `[lo, hi]` per input (drives the out-of-range diagnostic only).
    pub range: Vec<[f64; 2]>,
    /// Input `i`'s MFs are `mfs[off[i]..off[i + 1]]`.
    pub off: Vec<usize>,
    /// Every input MF, input by input.
    pub mfs: Vec<InputMf>,
    /// All input MFs are built in: μ is in [0, 1] or NaN for any input.
    pub bounded: bool,
}

impl InputTables {
    fn build(fis: &Fis) -> Self {
        let mut off = Vec::with_capacity(fis.inputs.len() + 1);
        let mut mfs = Vec::new();
        off.push(0);
        for v in &fis.inputs {
            mfs.extend(v.mfs.iter().map(|m| InputMf::new(&m.kind)));
            off.push(mfs.len());
        }
        let bounded = mfs
            .iter()
            .all(|m| !matches!(m, InputMf::Other(MfKind::Custom { .. })));
        InputTables {
            range: fis.inputs.iter().map(|v| v.range).collect(),
            off,
            mfs,
            bounded,
        }
    }

    /// Number of input MFs (the μ half of the fuzzified-input vector).
    pub fn n_mu(&self) -> usize {
        self.mfs.len()
    }
}

/// One input MF as the evaluator fuzzifies it: the `trimf` of the general case (`a ≠ b` and
/// `b ≠ c`, the branch every Ruspini partition's triangles take) with its two slopes' run
/// lengths `b − a` and `c − b` computed once (the same bits as at run time), any other MF as
/// itself ([`MfKind::eval`]).
#[derive(Clone)]
pub(super) enum InputMf {
    /// `trimf [a b c]` with `a ≠ b`, `b ≠ c`; `ba = b − a`, `cb = c − b` (input unit).
    Triangle {
        a: f64,
        b: f64,
        c: f64,
        ba: f64,
        cb: f64,
    },
    /// Any other MF.
    Other(MfKind),
}

impl InputMf {
    fn new(kind: &MfKind) -> InputMf {
        match *kind {
            MfKind::Trimf { a, b, c } if a != b && b != c => InputMf::Triangle {
                a,
                b,
                c,
                ba: b - a,
                cb: c - b,
            },
            ref k => InputMf::Other(k.clone()),
        }
    }

    /// Membership degree at `x`, bit for bit [`MfKind::eval`] of the MF it was built from.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        match *self {
            // MfKind::eval's general trimf branch with the run lengths precomputed.
            InputMf::Triangle { a, b, c, ba, cb } => {
                if x <= a || x >= c {
                    0.0
                } else if x < b {
                    (x - a) / ba
                } else if x > b {
                    (c - x) / cb
                } else if x == b {
                    1.0
                } else {
                    0.0
                }
            }
            InputMf::Other(ref k) => k.eval(x),
        }
    }
}

/// Step 2: the rules' antecedents.
pub(super) struct RuleTables {
    /// Per rule and input: index into the fuzzified-input vector `ext = [μ…, 1 − μ…, 1, 0]`
    /// (μ, NOT μ, or the don't-care 1 for AND / 0 for OR).
    pub ante_ix: Vec<u32>,
    /// Per rule and output: the consequent as written (1-based MF index, negative = NOT).
    pub cons: Vec<i32>,
    /// Rule weights.
    pub weight: Vec<f64>,
    /// Every rule weight is 1 (`1 · f = f` exactly, so the uniform fold skips the product).
    pub unit_weights: bool,
    /// Per rule: AND (true) or OR connection.
    pub is_and: Vec<bool>,
    /// Some rule has a NOT antecedent (so `ext` needs the `1 − μ` half).
    pub uses_not: bool,
    /// The built-in operator every rule uses, when they all use the same one and every input
    /// MF is built in (`None`: mixed or custom).
    pub uniform: Option<Builtin>,
}

impl RuleTables {
    fn build(fis: &Fis, inputs: &InputTables, ops: &Operators) -> Self {
        let n_mu = inputs.n_mu();
        let mut ante_ix = Vec::with_capacity(fis.rules.len() * fis.inputs.len());
        let mut cons = Vec::with_capacity(fis.rules.len() * fis.outputs.len());
        for r in &fis.rules {
            for (i, &k) in r.antecedent.iter().enumerate() {
                let m = inputs.off[i] + (k.unsigned_abs() as usize).saturating_sub(1);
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
        let all_and = fis.rules.iter().all(|r| r.connection == Connection::And);
        let all_or = fis.rules.iter().all(|r| r.connection == Connection::Or);
        // Built-in input MFs give μ in [0, 1] or NaN (for any input), and the built-in operators
        // keep values in [0, 1+ε]; so strengths are finite and >= 0 unless NaN. Only then is the
        // cheap NaN test of the uniform rule fold a complete check.
        let uniform = if !inputs.bounded {
            None
        } else if all_and {
            ops.and_op.builtin()
        } else if all_or {
            ops.or_op.builtin()
        } else {
            None
        };
        RuleTables {
            ante_ix,
            cons,
            weight: fis.rules.iter().map(|r| r.weight).collect(),
            unit_weights: fis.rules.iter().all(|r| r.weight == 1.0),
            is_and: fis
                .rules
                .iter()
                .map(|r| r.connection == Connection::And)
                .collect(),
            uses_not: fis
                .rules
                .iter()
                .any(|r| r.antecedent.iter().any(|&k| k < 0)),
            uniform,
        }
    }
}

/// Step 3: the methods.
pub(super) struct Operators {
    pub and_op: Norm,
    pub or_op: Norm,
    pub imp: Imp,
    pub agg: Agg,
    pub defuzz: Defuzz,
}

impl Operators {
    fn build(fis: &Fis) -> Self {
        // Unreachable via the reader (Mamdani custom methods are always registered); a NaN
        // stand-in keeps the evaluator total instead of panicking.
        let unreg = || -> Arc<ReduceFn> { Arc::new(|_: &[f64]| f64::NAN) };
        let and_op = match &fis.and_method {
            AndMethod::Min => Norm::Min,
            AndMethod::Prod => Norm::Prod,
            AndMethod::Custom(c) => Norm::Custom(c.func().cloned().unwrap_or_else(unreg)),
        };
        let or_op = match &fis.or_method {
            OrMethod::Max => Norm::Max,
            OrMethod::Probor => Norm::Probor,
            OrMethod::Custom(c) => Norm::Custom(c.func().cloned().unwrap_or_else(unreg)),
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
            AggMethod::Custom(c) => Agg::Custom(c.func().cloned().unwrap_or_else(unreg)),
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
        Operators {
            and_op,
            or_op,
            imp,
            agg,
            defuzz,
        }
    }
}

/// Step 4 (Mamdani): the output grids and the sampled output MFs.
///
/// Output `j`, MF `m` (0-based) has two *rows* (row slots): slot `slot_base[j] + 2m` holds
/// `mf(x_k)` and slot `slot_base[j] + 2m + 1` holds `1 − mf(x_k)` (a NOT consequent), for the
/// `points` grid points `x_k` of output `j`.
pub(super) struct OutputTables {
    /// `[lo, hi]` per output (the grid and the midpoint fallback).
    pub range: Vec<[f64; 2]>,
    /// Output `j`'s grid is `grid[j * points..(j + 1) * points]`, `x_k = lo + k·step`.
    pub grid: Vec<f64>,
    /// Output `j`'s row slots are `slot_base[j]..slot_base[j + 1]`.
    pub slot_base: Vec<usize>,
    /// Row slot `s` is `rows[s * points..(s + 1) * points]`.
    pub rows: Vec<f64>,
    /// Per row slot, the index range `a..b` outside which the row is exactly 0 (`a == b`: all
    /// zero).
    pub support: Vec<(usize, usize)>,
    /// Every row value is finite and ≥ 0, and every grid point is finite.
    pub finite: bool,
}

impl OutputTables {
    fn build(fis: &Fis, points: usize) -> Self {
        let mut t = OutputTables {
            range: fis.outputs.iter().map(|v| v.range).collect(),
            grid: Vec::with_capacity(fis.outputs.len() * points),
            slot_base: Vec::with_capacity(fis.outputs.len() + 1),
            rows: Vec::new(),
            support: Vec::new(),
            finite: true,
        };
        for v in &fis.outputs {
            let g0 = t.grid.len();
            t.push_grid(v.range, points);
            t.slot_base.push(t.support.len());
            for m in &v.mfs {
                for not in [false, true] {
                    t.push_row(&m.kind, not, g0, points);
                }
            }
        }
        t.slot_base.push(t.support.len());
        // Skipping zero terms of the centroid sums is exact only for finite grid points
        // (0 · ∞ = NaN); a grid overflows when hi − lo does.
        t.finite &= t.grid.iter().all(|x| x.is_finite());
        t
    }

    /// Appends the grid `lo + step·k`, `step = (hi − lo)/(points − 1)` (MATLAB's formula).
    fn push_grid(&mut self, [lo, hi]: [f64; 2], points: usize) {
        let step = (hi - lo) / (points - 1) as f64;
        for k in 0..points {
            self.grid.push(lo + step * k as f64);
        }
    }

    /// Appends one row slot: `mf` (or `1 − mf`) sampled on the grid starting at `grid[g0]`,
    /// and its support.
    fn push_row(&mut self, mf: &MfKind, not: bool, g0: usize, points: usize) {
        let start = self.rows.len();
        for k in 0..points {
            let mv = mf.eval(self.grid[g0 + k]);
            let val = if not { 1.0 - mv } else { mv };
            // `+ 0.0` normalises -0.0 (changes no arithmetic result).
            let val = val + 0.0;
            self.finite &= val.is_finite() && val >= 0.0;
            self.rows.push(val);
        }
        let row = &self.rows[start..];
        let (a, b) = match row.iter().position(|&x| x != 0.0) {
            Some(a) => (a, row.iter().rposition(|&x| x != 0.0).map_or(a, |b| b) + 1),
            None => (0, 0),
        };
        self.support.push((a, b));
    }
}

/// Buckets laid end to end: bucket `i` is `items[start[i]..start[i + 1]]`.
fn flatten(buckets: &[Vec<u32>]) -> (Vec<usize>, Vec<u32>) {
    let mut start = Vec::with_capacity(buckets.len() + 1);
    let mut items = Vec::with_capacity(buckets.iter().map(Vec::len).sum());
    for b in buckets {
        start.push(items.len());
        items.extend_from_slice(b);
    }
    start.push(items.len());
    (start, items)
}

/// Step 5 (Mamdani): consequent → row slot, and its inverse.
#[derive(Default)]
pub(super) struct SlotIndex {
    /// Per rule and output: the row slot of the consequent, [`NO_SLOT`] for 0.
    pub cons_slot: Vec<u32>,
    /// For each row slot, the rules (in rule order) whose consequent is that slot:
    /// `slot_rules[slot_rules_start[s]..slot_rules_start[s + 1]]`.
    pub slot_rules_start: Vec<usize>,
    pub slot_rules: Vec<u32>,
    /// Per output, the row slots some rule uses: `used_slots[used_base[j]..used_base[j + 1]]`
    /// (the others keep strength 0 forever).
    pub used_base: Vec<usize>,
    pub used_slots: Vec<u32>,
    /// The largest number of row slots of one output.
    pub max_slots_per_output: usize,
}

impl SlotIndex {
    fn build(fis: &Fis, out: &OutputTables) -> Self {
        let n_slots = out.support.len();
        let mut cons_slot = Vec::with_capacity(fis.rules.len() * fis.outputs.len());
        for r in &fis.rules {
            for (j, &k) in r.consequent.iter().enumerate() {
                cons_slot.push(if k == 0 {
                    NO_SLOT
                } else {
                    (out.slot_base[j] + 2 * (k.unsigned_abs() as usize - 1) + usize::from(k < 0))
                        as u32
                });
            }
        }
        // Bucket the rules by slot, keeping rule order inside each bucket.
        let n_out = fis.outputs.len().max(1);
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); n_slots];
        for (i, &s) in cons_slot.iter().enumerate() {
            if s != NO_SLOT {
                buckets[s as usize].push((i / n_out) as u32);
            }
        }
        let (slot_rules_start, slot_rules) = flatten(&buckets);
        let mut used_base = Vec::with_capacity(fis.outputs.len() + 1);
        let mut used_slots = Vec::new();
        for j in 0..fis.outputs.len() {
            used_base.push(used_slots.len());
            used_slots.extend(
                (out.slot_base[j]..out.slot_base[j + 1])
                    .filter(|&s| !buckets[s].is_empty())
                    .map(|s| s as u32),
            );
        }
        used_base.push(used_slots.len());
        SlotIndex {
            cons_slot,
            slot_rules_start,
            slot_rules,
            used_base,
            used_slots,
            max_slots_per_output: out
                .slot_base
                .windows(2)
                .map(|w| w[1] - w[0])
                .max()
                .unwrap_or(0),
        }
    }

    /// The row slots of output `j` that some rule uses.
    #[inline(always)]
    pub fn used(&self, j: usize) -> &[u32] {
        &self.used_slots[self.used_base[j]..self.used_base[j + 1]]
    }

    /// The rules whose consequent is row slot `s`, in rule order.
    #[inline(always)]
    pub fn rules_of(&self, s: usize) -> &[u32] {
        &self.slot_rules[self.slot_rules_start[s]..self.slot_rules_start[s + 1]]
    }
}

/// Step 6 (Sugeno): the rule output functions.
#[derive(Default)]
pub(super) struct SugenoTables {
    /// Output `j`'s MFs are `mfs[base[j]..base[j + 1]]`.
    pub mfs: Vec<SugOut>,
    pub base: Vec<usize>,
    /// Linear coefficients (N + 1 per linear MF).
    pub coef: Vec<f64>,
}

impl SugenoTables {
    fn build(fis: &Fis) -> Self {
        let n_in = fis.inputs.len();
        let mut t = SugenoTables::default();
        for v in &fis.outputs {
            t.base.push(t.mfs.len());
            for m in &v.mfs {
                let out = match &m.kind {
                    MfKind::Constant(c) => SugOut::Constant(*c),
                    MfKind::Linear(p) => {
                        let off = t.coef.len();
                        t.coef.extend_from_slice(&p[..n_in + 1]);
                        SugOut::Linear(off)
                    }
                    // The reader only admits constant/linear Sugeno outputs.
                    _ => SugOut::Constant(f64::NAN),
                };
                t.mfs.push(out);
            }
        }
        t.base.push(t.mfs.len());
        t
    }
}

/// Step 8 (Mamdani models of two inputs whose rules all AND one MF of each input with the
/// built-in min or prod): the rules of each *cell*, a pair (MF `a` of input 1, MF `b` of input
/// 2). With AND, a rule's strength is 0 unless both of its MFs are > 0, so an evaluation that
/// knows the MFs > 0 of each input visits only the rules of their cells: at most 4 of 25 for a
/// partition of 5 MFs per input where at most two neighbours overlap.
pub(super) struct FiringGrid {
    /// Number of MFs of input 2 (the cell of (`a`, `b`) is `a · cols + b`, both 0-based).
    pub cols: usize,
    /// The rules of each cell.
    pub cells: CellRules,
}

/// The rules of each cell of a [`FiringGrid`].
pub(super) enum CellRules {
    /// No cell has two rules (a rule table): per cell its rule, or [`NO_RULE`].
    One(Vec<u32>),
    /// The rules of cell `c`, in rule order: `rules[start[c]..start[c + 1]]`.
    Many { start: Vec<usize>, rules: Vec<u32> },
}

/// [`CellRules::One`] marker for a cell without a rule.
pub(super) const NO_RULE: u32 = u32::MAX;

/// The most MFs per input [`FiringGrid::build`] accepts (the evaluator lists an input's MFs
/// > 0 in a stack array of this size, with `u8` indices; a power of two).
pub(super) const MAX_GRID_MFS: usize = 64;

impl FiringGrid {
    /// `None` unless the model has two inputs of at most [`MAX_GRID_MFS`] MFs each, every rule
    /// names an MF (no NOT, no don't-care) of each and connects them with AND, the AND method
    /// is the built-in min or prod, and every rule weight is finite (a NaN or infinite weight
    /// can make a strength NaN, which the dense path must see).
    fn build(fis: &Fis, rules: &RuleTables) -> Option<Self> {
        if fis.inputs.len() != 2
            || !matches!(rules.uniform, Some(Builtin::Min | Builtin::Prod))
            || !rules.weight.iter().all(|w| w.is_finite())
        {
            return None;
        }
        let (rows, cols) = (fis.inputs[0].mfs.len(), fis.inputs[1].mfs.len());
        if rows > MAX_GRID_MFS || cols > MAX_GRID_MFS {
            return None;
        }
        let n_cells = rows * cols;
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); n_cells];
        for (r, rule) in fis.rules.iter().enumerate() {
            let &[a, b] = rule.antecedent.as_slice() else {
                return None;
            };
            if rule.connection != Connection::And || a <= 0 || b <= 0 {
                return None;
            }
            let (a, b) = (a as usize - 1, b as usize - 1);
            if a >= rows || b >= cols {
                return None;
            }
            buckets[a * cols + b].push(r as u32);
        }
        let cells = if buckets.iter().all(|b| b.len() <= 1) {
            CellRules::One(
                buckets
                    .iter()
                    .map(|b| b.first().copied().unwrap_or(NO_RULE))
                    .collect(),
            )
        } else {
            let (start, rules) = flatten(&buckets);
            CellRules::Many { start, rules }
        };
        Some(FiringGrid { cols, cells })
    }
}

/// The immutable part of an evaluator for one [`Fis`] and one set of [`EvalOptions`]: input
/// MFs, rule index arrays, methods, and (Mamdani) every output MF sampled on its output grid.
/// Built once; share it with [`Arc`] and make one [`Evaluator`](super::Evaluator) per thread or
/// per user with [`Evaluator::from_plan`](super::Evaluator::from_plan) (each adds only a small
/// per-call scratch).
pub struct EvalPlan {
    pub(super) sugeno: bool,
    pub(super) n_in: usize,
    pub(super) n_out: usize,
    pub(super) n_rules: usize,
    pub(super) points: usize,
    pub(super) inputs: InputTables,
    pub(super) rules: RuleTables,
    pub(super) ops: Operators,
    /// Mamdani only (empty for Sugeno).
    pub(super) out: OutputTables,
    /// Mamdani only (empty for Sugeno).
    pub(super) slots: SlotIndex,
    /// Sugeno only (empty for Mamdani).
    pub(super) sug: SugenoTables,
    /// The precomputed fast path is exact for this model (see the evaluator's module docs).
    pub(super) fast: bool,
    /// Max aggregation: rules sharing a consequent are merged before aggregating.
    pub(super) merge: bool,
    /// Present when the fused max-aggregation centroid applies and [`FiringGrid::build`]
    /// accepts the rules: evaluations then visit only the rules that can fire.
    pub(super) firing: Option<FiringGrid>,
    pub(super) policy: DiagnosticPolicy,
    pub(super) reference: bool,
}

impl std::fmt::Debug for EvalPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvalPlan")
            .field("sugeno", &self.sugeno)
            .field("inputs", &self.n_in)
            .field("outputs", &self.n_out)
            .field("rules", &self.n_rules)
            .field("points", &self.points)
            .field("fast_path", &self.uses_fast_path())
            .finish_non_exhaustive()
    }
}

impl EvalPlan {
    /// Builds the plan with MATLAB's defaults (101 points, all diagnostics reported).
    pub fn new(fis: &Fis) -> EvalPlan {
        Self::build(fis, &EvalOptions::default())
    }

    /// Builds the plan with options; errors if `points < 2` or `points > MAX_POINTS`.
    pub fn with_options(fis: &Fis, opts: EvalOptions) -> Result<EvalPlan, FisError> {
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

    pub(super) fn build(fis: &Fis, opts: &EvalOptions) -> EvalPlan {
        let sugeno = fis.fis_type == FisType::Sugeno;
        let inputs = InputTables::build(fis);
        let ops = Operators::build(fis);
        let rules = RuleTables::build(fis, &inputs, &ops);
        let (out, slots, sug) = if sugeno {
            let out = OutputTables {
                range: fis.outputs.iter().map(|v| v.range).collect(),
                grid: Vec::new(),
                slot_base: Vec::new(),
                rows: Vec::new(),
                support: Vec::new(),
                finite: false,
            };
            (out, SlotIndex::default(), SugenoTables::build(fis))
        } else {
            let out = OutputTables::build(fis, opts.points);
            let slots = SlotIndex::build(fis, &out);
            (out, slots, SugenoTables::default())
        };
        let mut plan = EvalPlan {
            sugeno,
            n_in: fis.inputs.len(),
            n_out: fis.outputs.len(),
            n_rules: fis.rules.len(),
            points: opts.points,
            inputs,
            rules,
            ops,
            out,
            slots,
            sug,
            fast: false,
            merge: false,
            firing: None,
            policy: opts.policy,
            reference: opts.reference_path,
        };
        plan.fast = plan.fast_path_applies();
        plan.merge = matches!(plan.ops.agg, Agg::Max);
        if plan.fuses_centroid() {
            plan.firing = FiringGrid::build(fis, &plan.rules);
        }
        plan
    }

    /// Step 7: the fast path needs Imp min/prod, Agg max/sum/probor, and finite, non-negative
    /// rows on a finite grid (Mamdani).
    fn fast_path_applies(&self) -> bool {
        !self.sugeno
            && self.out.finite
            && matches!(self.ops.imp, Imp::Min | Imp::Prod)
            && matches!(self.ops.agg, Agg::Max | Agg::Sum | Agg::Probor)
    }

    /// Max aggregation and the centroid on the fast path: aggregation and defuzzification run
    /// as one fused pass over the active supports (when every strength is finite and ≥ 0).
    pub(super) fn fuses_centroid(&self) -> bool {
        self.fast && !self.reference && self.merge && matches!(self.ops.defuzz, Defuzz::Centroid)
    }

    /// Number of FIS inputs.
    pub fn num_inputs(&self) -> usize {
        self.n_in
    }
    /// Number of FIS outputs.
    pub fn num_outputs(&self) -> usize {
        self.n_out
    }
    /// Number of rules.
    pub fn num_rules(&self) -> usize {
        self.n_rules
    }
    /// Number of output sample points N.
    pub fn points(&self) -> usize {
        self.points
    }
    /// The Mamdani sample grid of output `j` (`lo + k·step`, in the output's unit), empty for
    /// Sugeno or a bad `j`.
    pub fn output_grid(&self, j: usize) -> &[f64] {
        self.out
            .grid
            .get(j * self.points..(j + 1) * self.points)
            .unwrap_or(&[])
    }
    /// Whether the precomputed fast path is used for this model (see the evaluator's module
    /// docs).
    pub fn uses_fast_path(&self) -> bool {
        self.fast && !self.reference
    }
}
