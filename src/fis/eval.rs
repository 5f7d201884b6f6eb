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
//! The output grid is fixed, so every output MF (and its NOT) is sampled on the grid once, in
//! the [`EvalPlan`] (built once per model and shared), together with the index range where each
//! sample row is non-zero. An [`Evaluator`] is a plan plus a small per-call scratch.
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
//! For two-input models whose rules all AND one MF of each input (min or prod; the usual
//! controller rule table), the plan indexes the rules by their pair of MFs ([`FiringGrid`]):
//! an evaluation lists each input's MFs > 0 and visits only the rules of those pairs (at most
//! 4 of 25 for a 5×5 table of overlapping neighbours). The other rules' strengths are ≤ 0 and
//! contribute nothing to the max aggregation; [`Evaluator::rule_strengths`] computes them on
//! demand. A NaN membership value sends the evaluation down the dense path.
//!
//! The fast path is used when Imp is min/prod, Agg is max/sum/probor, all sampled rows are finite
//! and ≥ 0, the grid is finite, and (checked per evaluation) every rule strength is finite and ≥ 0 — otherwise (NaN
//! input, custom functions) the reference path runs. Neither path allocates.
//!
//! `min`/`max` are fis.c's `x < y ? x : y` / `x > y ? x : y`, which fixes the result with NaN.

use std::fmt;
use std::sync::Arc;

use super::Fis;
use super::error::{EvalError, FisError};
use super::mf::{fmax, fmin};
use super::plan::{
    Agg, Builtin, CellRules, Defuzz, EvalPlan, FiringGrid, Imp, MAX_GRID_MFS, NO_RULE, NO_SLOT,
    Norm, SugOut,
};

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

/// Per-call working memory of an [`Evaluator`]: sized from its [`EvalPlan`] once, reused by
/// every evaluation (so [`Evaluator::eval`] does not allocate).
struct Scratch {
    /// `[μ of every input MF, 1 − μ of each, 1.0, 0.0]`: rule antecedents index into it.
    ext: Vec<f64>,
    /// Firing strength per rule.
    w: Vec<f64>,
    /// One rule's antecedent values (custom And/Or methods).
    vals: Vec<f64>,
    /// Merged strength per row slot.
    slot_w: Vec<f64>,
    /// Active rows of the current output: the first `active_len`
    /// (sized to the most row slots of one output).
    active: Vec<ActiveRow>,
    active_len: usize,
    /// Aggregated fuzzy set of the current output on its grid.
    agg_buf: Vec<f64>,
    /// One grid point's implied values, rule by rule (custom aggregation).
    col: Vec<f64>,
    /// The rules that fired and their strengths (the [`FiringGrid`] path): the first
    /// `fired_len` entries (sized to the rule count: each rule fires at most once).
    fired: Vec<(u32, f64)>,
    fired_len: usize,
    /// Merged strength per row slot on the [`FiringGrid`] path: 0 between evaluations.
    fired_slot_w: Vec<f64>,
    /// The row slots the fired rules select for the current output (sized to the most row
    /// slots of one output).
    fired_slots: Vec<u32>,
    /// `w` was not computed by the last evaluation (the [`FiringGrid`] path computes only the
    /// rules that can fire); [`Evaluator::rule_strengths`] computes it from `ext` on demand.
    w_stale: bool,
}

impl Scratch {
    fn for_plan(p: &EvalPlan) -> Scratch {
        let n_mu = p.inputs.n_mu();
        let mut ext = vec![0.0; 2 * n_mu + 2];
        ext[2 * n_mu] = 1.0;
        Scratch {
            ext,
            w: vec![0.0; p.n_rules],
            vals: vec![0.0; p.n_in],
            slot_w: vec![0.0; p.out.support.len()],
            active: vec![ActiveRow::default(); p.slots.max_slots_per_output],
            active_len: 0,
            agg_buf: vec![0.0; if p.sugeno { 0 } else { p.points }],
            col: vec![0.0; p.n_rules],
            fired: vec![(0, 0.0); if p.firing.is_some() { p.n_rules } else { 0 }],
            fired_len: 0,
            fired_slot_w: vec![
                0.0;
                if p.firing.is_some() {
                    p.out.support.len()
                } else {
                    0
                }
            ],
            fired_slots: vec![0; p.slots.max_slots_per_output],
            w_stale: false,
        }
    }
}

/// A ready-to-run evaluator for one [`Fis`]: a shared, immutable [`EvalPlan`] plus a small
/// per-call scratch. `'static + Send + Sync`; cloning shares the plan (an [`Arc`]) and copies
/// only the scratch. After construction [`Evaluator::eval`] performs no heap allocation.
pub struct Evaluator {
    plan: Arc<EvalPlan>,
    s: Scratch,
}

/// A clone shares the plan and gets a fresh scratch with the plan's reserved capacities
/// (a derived clone would copy the buffers at their lengths, and the first evaluation of the
/// clone would then grow them: an allocation on the hot path).
impl Clone for Evaluator {
    fn clone(&self) -> Self {
        Evaluator::from_plan(Arc::clone(&self.plan))
    }
}

impl fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Evaluator")
            .field("plan", &*self.plan)
            .finish_non_exhaustive()
    }
}

impl Evaluator {
    /// Builds an evaluator with MATLAB's defaults (101 points, all diagnostics reported).
    pub fn new(fis: &Fis) -> Evaluator {
        Self::from_plan(Arc::new(EvalPlan::new(fis)))
    }

    /// Builds an evaluator with options; errors if `points < 2` or `points > MAX_POINTS`.
    pub fn with_options(fis: &Fis, opts: EvalOptions) -> Result<Evaluator, FisError> {
        Ok(Self::from_plan(Arc::new(EvalPlan::with_options(
            fis, opts,
        )?)))
    }

    /// An evaluator over an existing (shared) plan: only the per-call scratch is allocated.
    pub fn from_plan(plan: Arc<EvalPlan>) -> Evaluator {
        let s = Scratch::for_plan(&plan);
        Evaluator { plan, s }
    }

    /// The shared plan (clone the [`Arc`] to make more evaluators of the same model).
    pub fn plan(&self) -> &Arc<EvalPlan> {
        &self.plan
    }

    /// Number of FIS inputs (length of the `inputs` slice of [`Evaluator::eval`]).
    pub fn num_inputs(&self) -> usize {
        self.plan.n_in
    }
    /// Number of FIS outputs (length of the `outputs` slice of [`Evaluator::eval`]).
    pub fn num_outputs(&self) -> usize {
        self.plan.n_out
    }
    /// Number of rules (length of [`Evaluator::rule_strengths`]).
    pub fn num_rules(&self) -> usize {
        self.plan.n_rules
    }
    /// Number of output sample points N.
    pub fn points(&self) -> usize {
        self.plan.points
    }
    /// Firing strength `w_r` (rule weight included) of every rule from the last evaluation
    /// (zeros before the first). Takes `&mut self` because an evaluation that visited only
    /// the rules that can fire leaves the others to be computed here, on demand, from the
    /// same fuzzified inputs (the same bits as computing them during the evaluation).
    pub fn rule_strengths(&mut self) -> &[f64] {
        if self.s.w_stale {
            self.s.fire(&self.plan);
            self.s.w_stale = false;
        }
        &self.s.w
    }
    /// The Mamdani sample grid of output `j` (`lo + k·step`), empty for Sugeno or bad `j`.
    pub fn output_grid(&self, j: usize) -> &[f64] {
        self.plan.output_grid(j)
    }
    /// Whether the precomputed fast path is available for this model (see the module docs).
    pub fn uses_fast_path(&self) -> bool {
        self.plan.uses_fast_path()
    }

    /// Evaluates the FIS for one input vector (one value per FIS input, in FIS order, in each
    /// input's unit), writing one value per output. Returns the diagnostics MATLAB would warn
    /// about (filtered by the policy), or [`EvalError`] on wrong slice lengths or a diagnostic
    /// whose policy is [`DiagnosticAction::Error`] (outputs written in that case too).
    pub fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<Diagnostics, EvalError> {
        let p = &*self.plan;
        if inputs.len() != p.n_in {
            return Err(EvalError::InputLength {
                expected: p.n_in,
                got: inputs.len(),
            });
        }
        if outputs.len() != p.n_out {
            return Err(EvalError::OutputLength {
                expected: p.n_out,
                got: outputs.len(),
            });
        }
        let s = &mut self.s;
        let mut diag = Diagnostics {
            inputs_out_of_range: s.fuzzify(p, inputs),
            ..Diagnostics::default()
        };
        s.w_stale = false;
        if let Some(grid) = &p.firing
            && let Some(fired) = s.fire_cells(p, grid)
        {
            s.w_stale = true;
            if fired {
                diag.empty_outputs = s.fired_centroids(p, outputs);
            } else {
                s.midpoints(p, outputs);
                diag.no_rule_fired = true;
            }
            return apply_policy(p.policy, diag);
        }
        let (all_ok, any_pos) = s.fire(p);
        // Σ w in rule order (Sugeno denominator; the no-fire test otherwise). When every w is
        // finite and >= 0, `Σ w == 0` exactly iff no w is > 0 (a sum of non-negative numbers
        // cannot round to 0), so the Mamdani fast path skips the sequential sum.
        let total = if p.sugeno || !all_ok {
            s.w.iter().fold(0.0, |t, &w| t + w)
        } else if any_pos {
            1.0
        } else {
            0.0
        };
        if total == 0.0 {
            s.midpoints(p, outputs);
            diag.no_rule_fired = true;
        } else if p.sugeno {
            s.sugeno_outputs(p, inputs, total, outputs);
        } else {
            diag.empty_outputs = s.mamdani_outputs(p, all_ok, outputs);
        }
        apply_policy(p.policy, diag)
    }
}

/// The uniform rule fold of [`Scratch::fire_uniform`] for two inputs: `w_r = weight_r ·
/// op(ext[i0], ext[i1])` into `w`, the product left out when `UNIT` (every weight is 1, and
/// `1 · f = f` exactly). Returns (no strength is NaN, some strength is > 0).
#[inline(always)]
fn fire_two_inputs<const UNIT: bool>(
    w: &mut [f64],
    ante_ix: &[u32],
    weight: &[f64],
    ext: &[f64],
    op: impl Fn(f64, f64) -> f64,
) -> (bool, bool) {
    let (mut nan, mut any_pos) = (false, false);
    for ((w, ix), &weight) in w.iter_mut().zip(ante_ix.chunks_exact(2)).zip(weight) {
        let f = op(ext[ix[0] as usize], ext[ix[1] as usize]);
        let v = if UNIT { f } else { weight * f };
        nan |= v.is_nan();
        any_pos |= v > 0.0;
        *w = v;
    }
    (!nan, any_pos)
}

/// Adds one grid point's aggregated value `g` at `x` to the centroid sums `Σ g`, `Σ g·x`.
#[inline(always)]
fn add_point(total: &mut f64, sum: &mut f64, g: f64, x: f64) {
    *total += g;
    *sum += g * x;
}

/// [`add_point`] for two neighbouring grid points `x[0]`, `x[1]`, in that order (their
/// products are independent of the sums, so the processor computes them side by side).
#[inline(always)]
fn add_two_points(total: &mut f64, sum: &mut f64, g: [f64; 2], x: &[f64]) {
    let gx = [g[0] * x[0], g[1] * x[1]];
    *total += g[0];
    *sum += gx[0];
    *total += g[1];
    *sum += gx[1];
}

/// One output's grid and the plan's sampled rows: adds grid points `lo..hi` to the centroid
/// sums `(Σ g, Σ g·x)`, in grid order, with `g_k = max_s imp(W_s, row_s[k])` over the rows
/// given (two points per step for 1–3 rows, which halves the loop's own instructions; the
/// sums still add point by point).
struct Walk<'a> {
    grid: &'a [f64],
    rows: &'a [f64],
}

impl Walk<'_> {
    /// Row `r`'s samples at `lo..hi`.
    #[inline(always)]
    fn row(&self, r: &ActiveRow, (lo, hi): (usize, usize)) -> &[f64] {
        &self.rows[r.off + lo..r.off + hi]
    }

    /// One row over the grid points `span`.
    #[inline(always)]
    fn one(
        &self,
        sums: &mut (f64, f64),
        r0: ActiveRow,
        span: (usize, usize),
        imp: impl Fn(f64, f64) -> f64,
    ) {
        let (grid, m0) = (&self.grid[span.0..span.1], self.row(&r0, span));
        let g = |m0: f64| imp(r0.w, m0);
        let (total, sum) = (&mut sums.0, &mut sums.1);
        for (x, m0) in grid.chunks_exact(2).zip(m0.chunks_exact(2)) {
            add_two_points(total, sum, [g(m0[0]), g(m0[1])], x);
        }
        if let Some(k) = odd_last(grid) {
            add_point(total, sum, g(m0[k]), grid[k]);
        }
    }

    /// Two rows over their supports, in up to three pieces: the one that starts first alone
    /// up to where the other starts (or it ends), both up to where the first of them ends
    /// (nothing when they do not overlap), then the one that ends last alone.
    #[inline(always)]
    fn pair(
        &self,
        sums: &mut (f64, f64),
        [r0, r1]: [ActiveRow; 2],
        imp: impl Fn(f64, f64) -> f64 + Copy,
    ) {
        let (r0, r1) = if r0.a <= r1.a { (r0, r1) } else { (r1, r0) };
        let alone = r1.a.min(r0.b);
        let both = r0.b.min(r1.b).max(r1.a);
        self.one(sums, r0, (r0.a, alone), imp);
        self.two(sums, [r0, r1], (r1.a, both), imp);
        let last = if r1.b >= r0.b { r1 } else { r0 };
        self.one(sums, last, (both, last.b), imp);
    }

    /// Three rows of a chain ([`as_chain`]), in four pieces: the first alone up to where the
    /// second starts, the first and second up to where the third starts, the second and third
    /// up to where the first of them ends, then the one that ends last alone.
    #[inline(always)]
    fn chain(
        &self,
        sums: &mut (f64, f64),
        [r0, r1, r2]: [ActiveRow; 3],
        imp: impl Fn(f64, f64) -> f64 + Copy,
    ) {
        let both = r1.b.min(r2.b).max(r2.a);
        let last = if r2.b >= r1.b { r2 } else { r1 };
        self.one(sums, r0, (r0.a, r1.a), imp);
        self.two(sums, [r0, r1], (r1.a, r2.a), imp);
        self.two(sums, [r1, r2], (r2.a, both), imp);
        self.one(sums, last, (both, last.b.max(both)), imp);
    }

    /// Two rows over the grid points `span`.
    #[inline(always)]
    fn two(
        &self,
        sums: &mut (f64, f64),
        [r0, r1]: [ActiveRow; 2],
        span: (usize, usize),
        imp: impl Fn(f64, f64) -> f64,
    ) {
        let grid = &self.grid[span.0..span.1];
        let (m0, m1) = (self.row(&r0, span), self.row(&r1, span));
        let g = |m0: f64, m1: f64| fmax(imp(r0.w, m0), imp(r1.w, m1));
        let (total, sum) = (&mut sums.0, &mut sums.1);
        for ((x, m0), m1) in grid
            .chunks_exact(2)
            .zip(m0.chunks_exact(2))
            .zip(m1.chunks_exact(2))
        {
            add_two_points(total, sum, [g(m0[0], m1[0]), g(m0[1], m1[1])], x);
        }
        if let Some(k) = odd_last(grid) {
            add_point(total, sum, g(m0[k], m1[k]), grid[k]);
        }
    }

    /// Three rows over the grid points `span`.
    #[inline(always)]
    fn three(
        &self,
        sums: &mut (f64, f64),
        [r0, r1, r2]: [ActiveRow; 3],
        span: (usize, usize),
        imp: impl Fn(f64, f64) -> f64,
    ) {
        let grid = &self.grid[span.0..span.1];
        let (m0, m1, m2) = (
            self.row(&r0, span),
            self.row(&r1, span),
            self.row(&r2, span),
        );
        let g = |m0: f64, m1: f64, m2: f64| fmax(fmax(imp(r0.w, m0), imp(r1.w, m1)), imp(r2.w, m2));
        let (total, sum) = (&mut sums.0, &mut sums.1);
        for (((x, m0), m1), m2) in grid
            .chunks_exact(2)
            .zip(m0.chunks_exact(2))
            .zip(m1.chunks_exact(2))
            .zip(m2.chunks_exact(2))
        {
            let gp = [g(m0[0], m1[0], m2[0]), g(m0[1], m1[1], m2[1])];
            add_two_points(total, sum, gp, x);
        }
        if let Some(k) = odd_last(grid) {
            add_point(total, sum, g(m0[k], m1[k], m2[k]), grid[k]);
        }
    }

    /// Any number of rows, one point per step.
    #[inline(always)]
    fn any(
        &self,
        sums: &mut (f64, f64),
        active: &[ActiveRow],
        (lo, hi): (usize, usize),
        imp: impl Fn(f64, f64) -> f64,
    ) {
        for (k, &x) in (lo..hi).zip(&self.grid[lo..hi]) {
            let mut g = 0.0;
            for r in active {
                g = fmax(g, imp(r.w, self.rows[r.off + k]));
            }
            add_point(&mut sums.0, &mut sums.1, g, x);
        }
    }
}

/// The index of the last point of `grid` when its length is odd (the point a walk over
/// `chunks_exact(2)` leaves out).
fn odd_last(grid: &[f64]) -> Option<usize> {
    (grid.len() % 2 == 1).then(|| grid.len() - 1)
}

/// Merges the fired rules' strengths per row slot of output `j`: `cons_slot[r · n_out + j]`
/// is rule `r`'s slot for it ([`NO_SLOT`] for a 0 consequent); `merged[s]` (0 for every slot
/// on entry) becomes the max strength of the rules that select `s`, and each slot selected is
/// listed once in `slots`. Returns how many. The max is order-free for strengths > 0, so it
/// is the value of the max in rule order.
fn merge_fired_slots(
    fired: &[(u32, f64)],
    cons_slot: &[u32],
    (n_out, j): (usize, usize),
    merged: &mut [f64],
    slots: &mut [u32],
) -> usize {
    let mut n = 0;
    for &(r, w) in fired {
        let s = cons_slot[r as usize * n_out + j];
        if s == NO_SLOT {
            continue;
        }
        let m = &mut merged[s as usize];
        if *m > 0.0 {
            *m = fmax(*m, w);
        } else {
            *m = w;
            // At most the output's row slots.
            slots[n] = s;
            n += 1;
        }
    }
    n
}

/// One active consequent row of the current output: its offset into the plan's rows, its
/// merged strength (> 0) and the grid index range `a..b` outside which the row is 0.
#[derive(Debug, Clone, Copy, Default)]
struct ActiveRow {
    /// Offset of the row in the plan's output rows.
    off: usize,
    /// Merged strength (> 0).
    w: f64,
    /// Support start (grid index).
    a: usize,
    /// Support end (grid index, exclusive).
    b: usize,
}

/// Three rows in the order of their supports' starts, when the first ends before the last
/// starts (neighbouring output MFs: no point has all three non-zero); `None` otherwise.
fn as_chain(rows: [ActiveRow; 3]) -> Option<[ActiveRow; 3]> {
    let [r0, r1, r2] = by_start(rows);
    (r0.b <= r2.a).then_some([r0, r1, r2])
}

/// Three rows in the order of their supports' starts.
fn by_start([mut r0, mut r1, mut r2]: [ActiveRow; 3]) -> [ActiveRow; 3] {
    if r1.a < r0.a {
        std::mem::swap(&mut r0, &mut r1);
    }
    if r2.a < r1.a {
        std::mem::swap(&mut r1, &mut r2);
    }
    if r1.a < r0.a {
        std::mem::swap(&mut r0, &mut r1);
    }
    [r0, r1, r2]
}

/// The active list of one output from (row slot, merged strength) pairs: the slots with
/// strength > 0 whose row is not all zero, into `active`. Returns (how many, the union
/// `lo..hi` of their supports).
fn activate(
    slots: impl Iterator<Item = (usize, f64)>,
    support: &[(usize, usize)],
    points: usize,
    active: &mut [ActiveRow],
) -> (usize, usize, usize) {
    let (mut n, mut lo, mut hi) = (0, points, 0usize);
    for (s, w) in slots {
        let (a, b) = support[s];
        if w > 0.0 && a < b {
            lo = lo.min(a);
            hi = hi.max(b);
            // At most the output's row slots.
            active[n] = ActiveRow {
                off: s * points,
                w,
                a,
                b,
            };
            n += 1;
        }
    }
    (n, lo, hi)
}

/// The cells of a [`FiringGrid`] whose two MFs are both > 0: `nonzero[i][..len[i]]` lists
/// input `i`'s MFs > 0 (0-based), `mu[i]` its membership degrees.
struct CellVisit<'a> {
    nonzero: &'a [[u8; MAX_GRID_MFS]; 2],
    len: [usize; 2],
    mu: [&'a [f64]; 2],
    cols: usize,
    /// AND is prod (else min).
    prod: bool,
}

impl CellVisit<'_> {
    /// Calls `cell(c, f)` for every such cell `c` (`a · cols + b`) with its AND of the two
    /// degrees, `f = min(μa, μb)` or `μa · μb` (the operand order of [`fire_two_inputs`]).
    #[inline(always)]
    fn for_each(&self, mut cell: impl FnMut(usize, f64)) {
        for &a in &self.nonzero[0][..self.len[0]] {
            let ma = self.mu[0][usize::from(a)];
            let row = usize::from(a) * self.cols;
            for &b in &self.nonzero[1][..self.len[1]] {
                let mb = self.mu[1][usize::from(b)];
                let f = if self.prod { ma * mb } else { fmin(ma, mb) };
                cell(row + usize::from(b), f);
            }
        }
    }
}

/// The rules of a [`FiringGrid`] model that fire for the fuzzified inputs `mu` (the MFs of
/// input 1 and of input 2): only the rules of the cells whose two MFs are both > 0 are
/// visited, and those with strength > 0 are written to `fired` as (rule, strength). Returns
/// how many, or `None` when some MF is NaN. `weight`: the rule weights, `None` when all are
/// 1; `prod`: AND is prod (else min).
///
/// Exact: with AND min or prod, a rule of any other cell has strength min(μa, μb) or μa·μb
/// with a factor ≤ 0, so ≤ 0, and contributes nothing to a max aggregation; the strengths
/// computed are the expressions of [`fire_two_inputs`], in the same operand order.
#[inline(always)]
fn fire_cells(
    mu: [&[f64]; 2],
    grid: &FiringGrid,
    weight: Option<&[f64]>,
    prod: bool,
    fired: &mut [(u32, f64)],
) -> Option<usize> {
    // Per input, the indices of its MFs > 0: every index is stored, and the count advances
    // past those > 0 (no branch per MF).
    let mut nonzero = [[0u8; MAX_GRID_MFS]; 2];
    let mut len = [0usize; 2];
    let mut nan = false;
    for ((nonzero, len), mu) in nonzero.iter_mut().zip(&mut len).zip(mu) {
        // At most MAX_GRID_MFS MFs (FiringGrid::build), so `n` stays below it.
        let mu = &mu[..mu.len().min(MAX_GRID_MFS)];
        let mut n = 0;
        for (&v, k) in mu.iter().zip(0u8..) {
            nonzero[n & (MAX_GRID_MFS - 1)] = k;
            n += usize::from(v > 0.0);
            nan |= v.is_nan();
        }
        *len = n;
    }
    if nan {
        return None;
    }
    let mut count = 0;
    let mut fire = |r: u32, f: f64| {
        let w = weight.map_or(f, |weight| weight[r as usize] * f);
        if w > 0.0 {
            fired[count] = (r, w);
            count += 1;
        }
    };
    let cells = CellVisit {
        nonzero: &nonzero,
        len,
        mu,
        cols: grid.cols,
        prod,
    };
    match &grid.cells {
        CellRules::One(rule) => cells.for_each(|c, f| {
            if rule[c] != NO_RULE {
                fire(rule[c], f);
            }
        }),
        CellRules::Many { start, rules } => cells.for_each(|c, f| {
            for &r in &rules[start[c]..start[c + 1]] {
                fire(r, f);
            }
        }),
    }
    Some(count)
}

/// Filters `d` by the policy; `Err(Rejected)` when a kind set to [`DiagnosticAction::Error`]
/// occurred.
fn apply_policy(p: DiagnosticPolicy, mut d: Diagnostics) -> Result<Diagnostics, EvalError> {
    use DiagnosticAction::{Error, Ignore};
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

impl Scratch {
    /// Step 1: every input MF at its crisp input (no clipping) into `ext`; returns the number
    /// of inputs outside their range.
    fn fuzzify(&mut self, p: &EvalPlan, inputs: &[f64]) -> u32 {
        let t = &p.inputs;
        let mut out_of_range = 0;
        for ((&x, range), ends) in inputs.iter().zip(&t.range).zip(t.off.windows(2)) {
            let [lo, hi] = *range;
            out_of_range += u32::from(x < lo || x > hi);
            let (mfs, mu) = (&t.mfs[ends[0]..ends[1]], &mut self.ext[ends[0]..ends[1]]);
            for (mu, mf) in mu.iter_mut().zip(mfs) {
                *mu = mf.eval(x);
            }
        }
        if p.rules.uses_not {
            let (mu, rest) = self.ext.split_at_mut(t.n_mu());
            for (not, &mu) in rest.iter_mut().zip(mu.iter()) {
                *not = 1.0 - mu;
            }
        }
        out_of_range
    }

    /// Step 2: rule strengths into `w`; returns (all finite and ≥ 0, some > 0).
    fn fire(&mut self, p: &EvalPlan) -> (bool, bool) {
        match p.rules.uniform {
            Some(Builtin::Min) => self.fire_uniform(p, fmin),
            Some(Builtin::Max) => self.fire_uniform(p, fmax),
            Some(Builtin::Prod) => self.fire_uniform(p, |a, b| a * b),
            Some(Builtin::Probor) => self.fire_uniform(p, |a, b| a + b - a * b),
            None => self.fire_rules(p),
        }
    }

    /// Every output at the midpoint of its range (no rule fired).
    fn midpoints(&self, p: &EvalPlan, outputs: &mut [f64]) {
        for (o, r) in outputs.iter_mut().zip(&p.out.range) {
            *o = (r[0] + r[1]) / 2.0;
        }
    }

    /// Step 2 on the [`FiringGrid`] path: [`fire_cells`] into `fired`. Returns whether some
    /// rule fired, or `None` when an MF is NaN (the dense path then runs, which gives NaN its
    /// exact treatment).
    fn fire_cells(&mut self, p: &EvalPlan, grid: &FiringGrid) -> Option<bool> {
        let off = &p.inputs.off;
        let rules = &p.rules;
        let n = fire_cells(
            [&self.ext[off[0]..off[1]], &self.ext[off[1]..off[2]]],
            grid,
            (!rules.unit_weights).then_some(&rules.weight[..]),
            matches!(rules.uniform, Some(Builtin::Prod)),
            &mut self.fired,
        )?;
        self.fired_len = n;
        Some(n > 0)
    }

    /// Steps 4–5 on the [`FiringGrid`] path: every output's fused centroid over the rules in
    /// `fired`. Returns the number of empty output sets.
    fn fired_centroids(&mut self, p: &EvalPlan, outputs: &mut [f64]) -> u32 {
        let mut empty_outputs = 0;
        for (j, out) in outputs.iter_mut().enumerate() {
            let (lo, hi) = self.merge_fired(p, j);
            let (y, empty) = self.centroid_of_active(p, j, lo, hi);
            *out = y;
            empty_outputs += u32::from(empty);
        }
        empty_outputs
    }

    /// [`Self::merge_slots`] and the active list of [`Self::fused_centroid`] for output `j`
    /// from the fired rules only: each selected slot's strength is the max over its fired
    /// rules (order-free for strengths > 0, so the same value as the max in rule order).
    /// Leaves `fired_slot_w` at 0 again. Returns the union `lo..hi` of the active supports.
    fn merge_fired(&mut self, p: &EvalPlan, j: usize) -> (usize, usize) {
        let n = merge_fired_slots(
            &self.fired[..self.fired_len],
            &p.slots.cons_slot,
            (p.n_out, j),
            &mut self.fired_slot_w,
            &mut self.fired_slots,
        );
        let merged = &mut self.fired_slot_w;
        let slots = self.fired_slots[..n]
            .iter()
            .map(|&s| (s as usize, std::mem::take(&mut merged[s as usize])));
        let (len, lo, hi) = activate(slots, &p.out.support, p.points, &mut self.active);
        self.active_len = len;
        (lo, hi)
    }

    /// Computes `w` for every rule; returns (all strengths finite and ≥ 0, some strength > 0).
    fn fire_rules(&mut self, p: &EvalPlan) -> (bool, bool) {
        let n_in = p.n_in;
        let rules = &p.rules;
        let ext = &self.ext;
        let mut all_ok = true;
        let mut any_pos = false;
        for r in 0..p.n_rules {
            let ix = &rules.ante_ix[r * n_in..(r + 1) * n_in];
            let and = rules.is_and[r];
            let op = if and { &p.ops.and_op } else { &p.ops.or_op };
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
            let w = rules.weight[r] * f;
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
    fn fire_uniform(&mut self, p: &EvalPlan, op: impl Fn(f64, f64) -> f64) -> (bool, bool) {
        let n_in = p.n_in;
        let rules = &p.rules;
        let ext = &self.ext;
        let mut nan = false;
        let mut any_pos = false;
        if n_in == 0 {
            return self.fire_rules(p);
        }
        if n_in == 2 {
            return if rules.unit_weights {
                fire_two_inputs::<true>(&mut self.w, &rules.ante_ix, &rules.weight, ext, op)
            } else {
                fire_two_inputs::<false>(&mut self.w, &rules.ante_ix, &rules.weight, ext, op)
            };
        }
        for ((w, ix), &weight) in self
            .w
            .iter_mut()
            .zip(rules.ante_ix.chunks_exact(n_in))
            .zip(&rules.weight)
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

    /// Step 5 (Sugeno): `Σ w z / total` (wtaver) or `Σ w z` (wtsum) per output.
    fn sugeno_outputs(&self, p: &EvalPlan, inputs: &[f64], total: f64, outputs: &mut [f64]) {
        let n_in = p.n_in;
        let t = &p.sug;
        for (j, out) in outputs.iter_mut().enumerate() {
            let base = t.base[j];
            let mut num = 0.0;
            for r in 0..p.n_rules {
                let k = p.rules.cons[r * p.n_out + j];
                let z = if k == 0 {
                    0.0
                } else {
                    match t.mfs[base + k as usize - 1] {
                        SugOut::Constant(c) => c,
                        SugOut::Linear(off) => {
                            let c = &t.coef[off..off + n_in + 1];
                            let mut z = 0.0;
                            for i in 0..n_in {
                                z += inputs[i] * c[i];
                            }
                            z + c[n_in]
                        }
                    }
                };
                num += self.w[r] * z;
            }
            *out = match p.ops.defuzz {
                Defuzz::Wtsum => num,
                _ => num / total,
            };
        }
    }

    /// Step 4 (Mamdani): aggregate and defuzzify every output; `all_ok` (every strength finite
    /// and ≥ 0) allows the fast path. Returns the number of empty output sets.
    fn mamdani_outputs(&mut self, p: &EvalPlan, all_ok: bool, outputs: &mut [f64]) -> u32 {
        let fast = p.fast && all_ok && !p.reference;
        let fused = all_ok && p.fuses_centroid();
        let mut empty_outputs = 0;
        for (j, out) in outputs.iter_mut().enumerate() {
            let (y, empty) = if fused {
                self.fused_centroid(p, j)
            } else {
                let (a, b) = if fast {
                    self.aggregate_fast(p, j)
                } else {
                    self.aggregate_reference(p, j);
                    (0, p.points)
                };
                self.defuzzify(p, j, a, b)
            };
            *out = y;
            empty_outputs += empty as u32;
        }
        empty_outputs
    }

    /// Straightforward aggregation over the full grid (spec §2.1 step 4, mlref order).
    fn aggregate_reference(&mut self, p: &EvalPlan, j: usize) {
        let n = p.points;
        for k in 0..n {
            let mut acc = 0.0;
            for r in 0..p.n_rules {
                let s = p.slots.cons_slot[r * p.n_out + j];
                let m = if s == NO_SLOT {
                    0.0
                } else {
                    p.out.rows[s as usize * n + k]
                };
                let w = self.w[r];
                let v = match &p.ops.imp {
                    Imp::Min => fmin(w, m),
                    Imp::Prod => w * m,
                    Imp::Custom(f) => f(w, m),
                };
                match &p.ops.agg {
                    Agg::Custom(_) => self.col[r] = v,
                    _ if r == 0 => acc = v,
                    Agg::Max => acc = fmax(acc, v),
                    Agg::Probor => acc = acc + v - acc * v,
                    Agg::Sum => acc += v,
                }
            }
            self.agg_buf[k] = match &p.ops.agg {
                Agg::Custom(f) => f(&self.col),
                _ => acc,
            };
        }
    }

    /// `slot_w[s] = max of w_r over the rules whose consequent is slot s` for output j (0 for
    /// none). Order-free and exact for non-NaN strengths; one register fold per slot.
    #[inline(always)]
    fn merge_slots(&mut self, p: &EvalPlan, j: usize) {
        for &s in p.slots.used(j) {
            let s = s as usize;
            let mut m = 0.0;
            for &r in p.slots.rules_of(s) {
                m = fmax(m, self.w[r as usize]);
            }
            self.slot_w[s] = m;
        }
    }

    /// Max aggregation (min/prod implication) fused with the centroid, point by point over the
    /// union of the active supports: the aggregated value at each point is the max over the
    /// merged consequent rows (exact, order-free), and the two centroid sums run in grid order
    /// exactly as in [`Self::defuzzify`], so the result is bit-identical to the reference path.
    fn fused_centroid(&mut self, p: &EvalPlan, j: usize) -> (f64, bool) {
        self.merge_slots(p, j);
        let slot_w = &self.slot_w;
        let slots = p
            .slots
            .used(j)
            .iter()
            .map(|&s| (s as usize, slot_w[s as usize]));
        let (len, lo, hi) = activate(slots, &p.out.support, p.points, &mut self.active);
        self.active_len = len;
        self.centroid_of_active(p, j, lo, hi)
    }

    /// The centroid of output `j` over the `active` (row offset, strength > 0) pairs, whose
    /// rows' supports have the union `lo..hi`: the two sums over it, or the range midpoint
    /// (and `true`) for an empty set.
    fn centroid_of_active(&self, p: &EvalPlan, j: usize, lo: usize, hi: usize) -> (f64, bool) {
        let [rlo, rhi] = p.out.range[j];
        let mid = (rlo + rhi) / 2.0;
        if lo >= hi {
            return (mid, true);
        }
        let (total, sum) = if matches!(p.ops.imp, Imp::Min) {
            self.fused_sums(p, j, lo, hi, fmin)
        } else {
            self.fused_sums(p, j, lo, hi, |w, m| w * m)
        };
        if total == 0.0 {
            (mid, true)
        } else {
            (sum / total, false)
        }
    }

    /// The centroid sums `(Σ g_k, Σ g_k x_k)` over `lo..hi` in grid order, with
    /// `g_k = max_s imp(W_s, row_s[k])` over the active rows (unrolled for 1–3 rows;
    /// `imp(W_s, m) ≥ +0` for `W_s > 0` and rows ≥ +0, so the max needs no 0 to start from).
    ///
    /// Two rows are walked in pieces by which of them can be non-zero ([`Walk::pair`]), and
    /// so are three rows of which the first and the last do not overlap ([`Walk::chain`]). A row left out where it is 0, or walked where it is 0, adds
    /// `imp(W_s, 0) = +0` to a max of values ≥ +0, which changes nothing, and a point where
    /// every row is 0 adds +0 to the sums (or is skipped), so every point keeps its value and
    /// the sums their order of terms.
    #[inline(always)]
    fn fused_sums(
        &self,
        p: &EvalPlan,
        j: usize,
        lo: usize,
        hi: usize,
        imp: impl Fn(f64, f64) -> f64 + Copy,
    ) -> (f64, f64) {
        let n = p.points;
        let walk = Walk {
            grid: &p.out.grid[j * n..(j + 1) * n],
            rows: &p.out.rows,
        };
        let mut sums = (0.0, 0.0);
        match *self.active_rows() {
            [r0] => walk.one(&mut sums, r0, (lo, hi), imp),
            [r0, r1] => walk.pair(&mut sums, [r0, r1], imp),
            [r0, r1, r2] => match as_chain([r0, r1, r2]) {
                Some(chain) => walk.chain(&mut sums, chain, imp),
                None => walk.three(&mut sums, [r0, r1, r2], (lo, hi), imp),
            },
            ref active => walk.any(&mut sums, active, (lo, hi), imp),
        }
        sums
    }

    /// The active rows of the current output.
    fn active_rows(&self) -> &[ActiveRow] {
        &self.active[..self.active_len]
    }

    /// Aggregation over precomputed rows and their supports; returns the index range outside
    /// which the aggregated set is zero. Bit-identical to [`Self::aggregate_reference`] under
    /// the conditions in the module docs.
    fn aggregate_fast(&mut self, p: &EvalPlan, j: usize) -> (usize, usize) {
        let n = p.points;
        let (mut lo, mut hi) = (n, 0usize);
        let min_imp = matches!(p.ops.imp, Imp::Min);
        // The centroid reads only the union of the active supports; the other defuzzifiers
        // read the whole grid.
        let centroid = matches!(p.ops.defuzz, Defuzz::Centroid);
        let out = &p.out;
        if p.merge {
            let (s0, s1) = (out.slot_base[j], out.slot_base[j + 1]);
            self.merge_slots(p, j);
            for s in s0..s1 {
                let (a, b) = out.support[s];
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
                let (a, b) = out.support[s];
                if w > 0.0 && a < b {
                    let row = &out.rows[s * n + a..s * n + b];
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
            let sum = matches!(p.ops.agg, Agg::Sum);
            for r in 0..p.n_rules {
                let w = self.w[r];
                let s = p.slots.cons_slot[r * p.n_out + j];
                if !(w > 0.0 && s != NO_SLOT) {
                    continue;
                }
                let s = s as usize;
                let (a, b) = out.support[s];
                if a >= b {
                    continue;
                }
                lo = lo.min(a);
                hi = hi.max(b);
                let row = &out.rows[s * n + a..s * n + b];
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
    fn defuzzify(&self, p: &EvalPlan, j: usize, a: usize, b: usize) -> (f64, bool) {
        let n = p.points;
        let [lo, hi] = p.out.range[j];
        let mid = (lo + hi) / 2.0;
        let grid = &p.out.grid[j * n..(j + 1) * n];
        let mu = &self.agg_buf[..];
        match &p.ops.defuzz {
            Defuzz::Custom(f) => (f(grid, mu), false),
            Defuzz::Centroid => {
                centroid(&mu[a..b], &grid[a..b]).map_or((mid, true), |y| (y, false))
            }
            d => {
                let total = mu.iter().fold(0.0, |t, &v| t + v);
                if total == 0.0 {
                    return (mid, true);
                }
                let y = match d {
                    Defuzz::Bisector => bisector(mu, grid, total),
                    Defuzz::Mom => mean_of_maximum(mu, lo, hi),
                    Defuzz::Som => extreme_of_maximum(mu, grid, f64::INFINITY, |d, best| d < best),
                    Defuzz::Lom => {
                        extreme_of_maximum(mu, grid, f64::NEG_INFINITY, |d, best| d > best)
                    }
                    // Wtaver/Wtsum are Sugeno-only (reader-enforced).
                    _ => f64::NAN,
                };
                (y, false)
            }
        }
    }
}

/// Σμx/Σμ summed in grid order; `None` when Σμ = 0.
fn centroid(mu: &[f64], grid: &[f64]) -> Option<f64> {
    let mut total = 0.0;
    let mut s = 0.0;
    for (&m, &x) in mu.iter().zip(grid) {
        total += m;
        s += m * x;
    }
    if total == 0.0 { None } else { Some(s / total) }
}

/// The first grid point where the running sum of μ reaches half of `total`.
fn bisector(mu: &[f64], grid: &[f64], total: f64) -> f64 {
    let half = total / 2.0;
    let mut s = 0.0;
    for (k, &v) in mu.iter().enumerate() {
        s += v;
        if s >= half {
            return grid[k];
        }
    }
    grid[grid.len() - 1]
}

/// The largest μ (fis.c's max fold from μ_0).
fn max_membership(mu: &[f64]) -> f64 {
    mu[1..].iter().fold(mu[0], |m, &v| fmax(v, m))
}

/// MATLAB `mom`: `lo + step · mean(indices of the maximum)`.
fn mean_of_maximum(mu: &[f64], lo: f64, hi: f64) -> f64 {
    let m = max_membership(mu);
    let (mut sum, mut cnt) = (0usize, 0usize);
    for (k, &v) in mu.iter().enumerate() {
        if v == m {
            sum += k;
            cnt += 1;
        }
    }
    let step = (hi - lo) / (mu.len() - 1) as f64;
    if cnt == 0 {
        f64::NAN
    } else {
        lo + step * sum as f64 / cnt as f64
    }
}

/// MATLAB `som` / `lom`: the maximiser whose |x| wins `better(|x|, best)` first, from `start`.
fn extreme_of_maximum(
    mu: &[f64],
    grid: &[f64],
    start: f64,
    better: impl Fn(f64, f64) -> bool,
) -> f64 {
    let m = max_membership(mu);
    let mut best = start;
    let mut y = f64::NAN;
    for (k, &v) in mu.iter().enumerate() {
        if v == m {
            let d = grid[k].abs();
            if better(d, best) {
                best = d;
                y = grid[k];
            }
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An evaluator of `fis` on the reference path (no precomputation).
    fn reference_evaluator(fis: &Fis) -> Evaluator {
        Evaluator::with_options(
            fis,
            EvalOptions {
                reference_path: true,
                ..Default::default()
            },
        )
        .unwrap()
    }

    fn assert_send_static<T: Send + Sync + 'static>() {}

    #[test]
    fn evaluator_is_send_static() {
        assert_send_static::<Evaluator>();
        assert_send_static::<EvalPlan>();
        assert_send_static::<Fis>();
        assert_send_static::<crate::fis::CustomFunctions>();
    }

    #[test]
    fn evaluators_sharing_a_plan_match_fresh_ones() {
        let text = "[System]\nName='t'\nNumInputs=2\nNumOutputs=2\nNumRules=3\n[Input1]\n\
                    Name='x'\nRange=[0 1]\nNumMFs=2\nMF1='lo':'trimf',[-1 0 1]\n\
                    MF2='hi':'trimf',[0 1 2]\n[Input2]\nName='y'\nRange=[0 1]\nNumMFs=2\n\
                    MF1='lo':'gaussmf',[0.3 0]\nMF2='hi':'gaussmf',[0.3 1]\n[Output1]\n\
                    Name='u'\nRange=[0 4]\nNumMFs=2\nMF1='a':'trimf',[0 1 2]\n\
                    MF2='b':'trapmf',[1 2 3 4]\n[Output2]\nName='v'\nRange=[-1 1]\nNumMFs=1\n\
                    MF1='c':'gaussmf',[0.4 0.2]\n[Rules]\n1 1, 1 1 (1) : 1\n2 -2, 2 -1 (0.5) : 1\n\
                    2 0, 1 0 (1) : 1\n";
        let fis = Fis::parse(text, "t.fis").unwrap();
        let plan = Arc::new(EvalPlan::new(&fis));
        let mut a = Evaluator::from_plan(Arc::clone(&plan));
        let mut b = a.clone();
        assert!(Arc::ptr_eq(a.plan(), &plan) && Arc::ptr_eq(b.plan(), &plan));
        let mut fresh = Evaluator::new(&fis);
        let (mut ya, mut yb, mut yf) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for k in 0..50 {
            let x = [k as f64 / 49.0, 1.0 - k as f64 / 61.0];
            let x2 = [x[1], x[0]];
            // Interleaved: each evaluator's scratch is its own.
            a.eval(&x, &mut ya).unwrap();
            b.eval(&x2, &mut yb).unwrap();
            fresh.eval(&x, &mut yf).unwrap();
            assert_eq!(ya.map(f64::to_bits), yf.map(f64::to_bits), "at {x:?}");
            assert_eq!(a.rule_strengths(), fresh.rule_strengths());
            fresh.eval(&x2, &mut yf).unwrap();
            assert_eq!(yb.map(f64::to_bits), yf.map(f64::to_bits), "at {x2:?}");
        }
    }

    /// A two-input AND model in every variant the firing grid takes (min and prod AND,
    /// weights, two rules in one cell, a 0 consequent, a NOT consequent, MFs that overlap by
    /// more than two, inputs where nothing fires, NaN inputs): bit for bit the reference path,
    /// outputs, diagnostics and rule strengths.
    #[test]
    fn firing_grid_matches_the_reference_path() {
        // `shared` is the fourth rule's cell: "2 2" shares the third rule's (several rules
        // per cell), "3 2" is a cell of its own (one rule per cell).
        let model = |and: &str, weights: [&str; 2], shared: &str| {
            format!(
                "[System]\nName='g'\nNumInputs=2\nNumOutputs=2\nNumRules=7\nAndMethod='{and}'\n\
                 [Input1]\nName='x'\nRange=[0 1]\nNumMFs=3\nMF1='a':'trimf',[-0.5 0 0.5]\n\
                 MF2='b':'gaussmf',[0.2 0.5]\nMF3='c':'smf',[0.4 1]\n\
                 [Input2]\nName='y'\nRange=[-1 1]\nNumMFs=3\nMF1='n':'zmf',[-1 0]\n\
                 MF2='z':'trimf',[-0.5 0 0.5]\nMF3='p':'trapmf',[0 0.5 1 2]\n\
                 [Output1]\nName='u'\nRange=[0 1]\nNumMFs=3\nMF1='l':'trimf',[-0.5 0 0.5]\n\
                 MF2='m':'trimf',[0 0.5 1]\nMF3='h':'trimf',[0.5 1 1.5]\n\
                 [Output2]\nName='v'\nRange=[-2 2]\nNumMFs=2\nMF1='d':'gaussmf',[0.5 -1]\n\
                 MF2='e':'gbellmf',[1 2 1]\n[Rules]\n1 1, 1 1 ({}) : 1\n1 2, 2 0 (1) : 1\n\
                 2 2, 2 -2 (1) : 1\n{shared}, 3 2 ({}) : 1\n3 3, 3 1 (1) : 1\n2 3, 0 2 (1) : 1\n\
                 3 1, -1 1 (1) : 1\n",
                weights[0], weights[1]
            )
        };
        let cases = ["min", "prod"].into_iter().flat_map(|and| {
            [["1", "1"], ["0.5", "0"]]
                .into_iter()
                .flat_map(move |weights| ["2 2", "3 2"].map(|shared| (and, weights, shared)))
        });
        for (and, weights, shared) in cases {
            let fis = Fis::parse(&model(and, weights, shared), "g.fis").unwrap();
            let mut ev = Evaluator::new(&fis);
            let Some(grid) = &ev.plan.firing else {
                panic!("{and} {weights:?} {shared}: no firing grid");
            };
            assert_eq!(
                matches!(grid.cells, CellRules::One(_)),
                shared == "3 2",
                "{shared}"
            );
            let mut reference = reference_evaluator(&fis);
            let (mut y, mut yr) = ([0.0; 2], [0.0; 2]);
            let mut inputs: Vec<[f64; 2]> = (0..=40)
                .flat_map(|i| {
                    (0..=40).map(move |k| [-0.5 + i as f64 / 20.0, -1.5 + k as f64 / 13.0])
                })
                .collect();
            inputs.extend([[f64::NAN, 0.2], [0.3, f64::NAN], [5.0, 5.0], [0.0, -1.0]]);
            for x in inputs {
                let d = ev.eval(&x, &mut y);
                let dr = reference.eval(&x, &mut yr);
                assert_eq!(d, dr, "{and} {weights:?} at {x:?}");
                assert_eq!(
                    y.map(f64::to_bits),
                    yr.map(f64::to_bits),
                    "{and} {weights:?} at {x:?}"
                );
                let bits = |w: &[f64]| w.iter().map(|w| w.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(ev.rule_strengths()),
                    bits(reference.rule_strengths()),
                    "at {x:?}"
                );
            }
        }
    }

    /// The centroid's pieces ([`Walk::pair`], [`Walk::chain`]) give the reference path's
    /// bits for output rows that are disjoint, touch, overlap, nest, start together, and (NOT
    /// consequents) cover nearly the whole grid, with min and prod implication.
    #[test]
    fn centroid_pieces_match_the_reference_path() {
        let mfs = "NumMFs=5\nMF1='l':'trimf',[0 0.1 0.2]\nMF2='m':'trimf',[0.1 0.2 0.3]\n\
                   MF3='w':'trapmf',[0 0.05 0.6 0.7]\nMF4='h':'trimf',[0.6 0.7 0.8]\n\
                   MF5='s':'trimf',[0 0.3 0.9]\n";
        let input = "Range=[0 1]\nNumMFs=3\nMF1='a':'trimf',[-0.5 0 0.5]\n\
                     MF2='b':'trimf',[0 0.5 1]\nMF3='c':'trimf',[0.5 1 1.5]\n";
        // Rule k = 3a + b ANDs MF a of x with MF b of y; output 2 takes NOT of output 1's
        // consequent, or output 1's own counted down.
        let model = |imp: &str, cons: &[i32; 9], not: bool| {
            let rules: String = cons
                .iter()
                .enumerate()
                .map(|(k, &c)| {
                    let c2 = if not { -c } else { 6 - c };
                    format!("{} {}, {c} {c2} (1) : 1\n", k / 3 + 1, k % 3 + 1)
                })
                .collect();
            format!(
                "[System]\nName='p'\nNumInputs=2\nNumOutputs=2\nNumRules=9\nImpMethod='{imp}'\n\
                 [Input1]\nName='x'\n{input}[Input2]\nName='y'\n{input}\
                 [Output1]\nName='u'\nRange=[0 1]\n{mfs}[Output2]\nName='v'\nRange=[0 1]\n{mfs}\
                 [Rules]\n{rules}"
            )
        };
        // Evaluations whose last output had two rows, a three-row chain, three overlapping.
        let mut seen = [0usize; 3];
        for imp in ["min", "prod"] {
            for (shift, not) in (0..5).flat_map(|s| [(s, false), (s, true)]) {
                // Rule (a, b)'s consequent (p·a + q·b + shift) mod 5: two, three or four
                // distinct rows for the four rules a point fires.
                for (p, q) in [(1, 0), (1, 1), (2, 1)] {
                    let cons: [i32; 9] =
                        std::array::from_fn(|k| (p * (k / 3) + q * (k % 3) + shift) as i32 % 5 + 1);
                    let fis = Fis::parse(&model(imp, &cons, not), "p.fis").unwrap();
                    let mut ev = Evaluator::new(&fis);
                    assert!(ev.plan.firing.is_some(), "{imp} {cons:?} {not}: no grid");
                    let mut reference = reference_evaluator(&fis);
                    let (mut y, mut yr) = ([0.0; 2], [0.0; 2]);
                    for i in 0..=40 {
                        for k in 0..=40 {
                            let x = [i as f64 / 40.0, k as f64 / 37.0];
                            ev.eval(&x, &mut y).unwrap();
                            reference.eval(&x, &mut yr).unwrap();
                            assert_eq!(
                                y.map(f64::to_bits),
                                yr.map(f64::to_bits),
                                "{imp} {cons:?} {not} at {x:?}"
                            );
                            match *ev.s.active_rows() {
                                [_, _] => seen[0] += 1,
                                [r0, r1, r2] if as_chain([r0, r1, r2]).is_some() => {
                                    seen[1] += 1;
                                }
                                [_, _, _] => seen[2] += 1,
                                _ => {}
                            }
                        }
                    }
                }
            }
        }
        assert!(seen.iter().all(|&n| n > 1000), "{seen:?}");
    }

    /// Models the firing grid does not take keep the dense rule fold: OR rules, a don't-care
    /// or NOT antecedent, three inputs, another defuzzifier.
    #[test]
    fn firing_grid_only_for_two_input_and_rules() {
        let model = |rules: &str, defuzz: &str| {
            format!(
                "[System]\nName='g'\nNumInputs=2\nNumOutputs=1\nNumRules=1\nDefuzzMethod='{defuzz}'\n\
                 [Input1]\nName='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n\
                 [Input2]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='b':'trimf',[0 0.5 1]\n\
                 [Output1]\nName='u'\nRange=[0 1]\nNumMFs=1\nMF1='l':'trimf',[0 0.5 1]\n\
                 [Rules]\n{rules}\n"
            )
        };
        let firing = |rules: &str, defuzz: &str| {
            let fis = Fis::parse(&model(rules, defuzz), "g.fis").unwrap();
            EvalPlan::new(&fis).firing.is_some()
        };
        assert!(firing("1 1, 1 (1) : 1", "centroid"));
        assert!(!firing("1 1, 1 (1) : 2", "centroid"));
        assert!(!firing("1 0, 1 (1) : 1", "centroid"));
        assert!(!firing("1 -1, 1 (1) : 1", "centroid"));
        assert!(!firing("1 1, 1 (1) : 1", "bisector"));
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
