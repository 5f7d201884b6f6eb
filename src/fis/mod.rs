//! The MATLAB-compatible fuzzy inference engine: reads MATLAB `.fis` files unchanged and
//! evaluates them exactly as MATLAB's `evalfis` (spec `../shared/specs/fis-format.md` §1 format,
//! §2.1 algorithm). Knows nothing of ships or AQWA.
//!
//! * [`Fis`] — a validated model: [`Fis::parse`] / [`Fis::read`] (reader, `reader.rs`),
//!   [`Fis::to_fis_string`] (writer in MATLAB `writefis` layout, `writer.rs`), introspection.
//! * [`EvalPlan`] — everything about a model that evaluation does not change (rule index
//!   arrays, the output MFs sampled on the output grids), built once and shared (`plan.rs`).
//! * [`Evaluator`] — a shared plan plus a small per-call scratch (`'static + Send + Sync`);
//!   evaluates without heap allocation (`eval.rs`).
//! * [`MfKind`] — the closed set of membership functions (`mf.rs`).
//! * [`CustomFunctions`] — Rust stand-ins for custom MATLAB functions (`custom.rs`).
//! * [`plot`] — SVG pictures of the membership functions and control surfaces (`fis plot`).
//! * [`expr`] — the numeric-expression grammar accepted in numeric fields.
//! * [`summary`] — the model described in words ([`Fis::summary`], what `fis check` prints).
//! * [`FisError`] / [`EvalError`] — typed errors with file, line and cause (`error.rs`).
//!
//! ```
//! use user_force64::fis::{Evaluator, Fis};
//! let text = "[System]\nName='t'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=2\n\
//!     AndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n\
//!     [Input1]\nName='x'\nRange=[0 10]\nNumMFs=2\nMF1='lo':'trimf',[-10 0 10]\nMF2='hi':'trimf',[0 10 20]\n\n\
//!     [Output1]\nName='y'\nRange=[0 1]\nNumMFs=2\nMF1='lo':'trimf',[-1 0 1]\nMF2='hi':'trimf',[0 1 2]\n\n\
//!     [Rules]\n1, 1 (1) : 1\n2, 2 (1) : 1\n";
//! let fis = Fis::parse(text, "t.fis").unwrap();
//! let mut ev = Evaluator::new(&fis);
//! let mut y = [0.0];
//! let diag = ev.eval(&[5.0], &mut y).unwrap();
//! assert!(diag.is_clean());
//! assert!((y[0] - 0.5).abs() < 1e-12); // symmetric
//! ```

use std::fmt;
use std::path::Path;

pub mod custom;
pub mod error;
mod eval;
pub mod expr;
mod file;
pub mod mf;
mod plan;
pub mod plot;
mod reader;
pub mod summary;
mod svg;
mod writer;

pub use custom::{CustomFn, CustomFunctions, DefuzzFn, ImpFn, MfFn, ReduceFn};
pub use error::{EvalError, FisError, FisErrorKind, LoadNote, NoteLevel};
pub use eval::{
    DEFAULT_POINTS, DiagnosticAction, DiagnosticPolicy, Diagnostics, EvalOptions, Evaluator,
    MAX_POINTS,
};
pub use file::MAX_FIS_BYTES;
pub use mf::{MembershipFunction, MfKind};
pub use plan::EvalPlan;

/// Reads and validates the `.fis` file at `path` (no custom functions): the same as
/// [`Fis::read`]. Only a regular file of at most [`MAX_FIS_BYTES`] is read; a directory, FIFO,
/// device or socket is an error naming the path and what it is, and is never opened.
pub fn read_fis_file(path: impl AsRef<Path>) -> Result<Fis, FisError> {
    Fis::read(path)
}

/// Inference type of a FIS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FisType {
    /// Mamdani: fuzzy output sets sampled on the output grid, then defuzzified.
    Mamdani,
    /// Sugeno (Takagi–Sugeno–Kang): constant/linear rule outputs, weighted average or sum.
    Sugeno,
}

impl fmt::Display for FisType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FisType::Mamdani => "mamdani",
            FisType::Sugeno => "sugeno",
        })
    }
}

/// How a rule combines its antecedents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connection {
    /// Connection `1`: AndMethod.
    And,
    /// Connection `2`: OrMethod.
    Or,
}

/// AND method (`AndMethod`).
#[derive(Debug, Clone, PartialEq)]
pub enum AndMethod {
    /// `min` (fis.c `x < y ? x : y`).
    Min,
    /// `prod`.
    Prod,
    /// A registered custom function.
    Custom(CustomFn<ReduceFn>),
}

/// OR method (`OrMethod`).
#[derive(Debug, Clone, PartialEq)]
pub enum OrMethod {
    /// `max` (fis.c `x > y ? x : y`).
    Max,
    /// `probor`: `a + b - a*b`.
    Probor,
    /// A registered custom function.
    Custom(CustomFn<ReduceFn>),
}

/// Implication method (`ImpMethod`; ignored for Sugeno, as MATLAB does).
#[derive(Debug, Clone, PartialEq)]
pub enum ImpMethod {
    /// `min`.
    Min,
    /// `prod`.
    Prod,
    /// A custom function (unregistered only in Sugeno files, where it is ignored).
    Custom(CustomFn<ImpFn>),
}

/// Aggregation method (`AggMethod`; ignored for Sugeno, as MATLAB does).
#[derive(Debug, Clone, PartialEq)]
pub enum AggMethod {
    /// `max`.
    Max,
    /// `probor`.
    Probor,
    /// `sum` (may exceed 1).
    Sum,
    /// A custom function (unregistered only in Sugeno files, where it is ignored).
    Custom(CustomFn<ReduceFn>),
}

/// Defuzzification method (`DefuzzMethod`).
#[derive(Debug, Clone, PartialEq)]
pub enum DefuzzMethod {
    /// Mamdani `centroid`: Σμx/Σμ.
    Centroid,
    /// Mamdani `bisector`: first grid x where the running sum reaches half the total.
    Bisector,
    /// Mamdani `mom`: mean of the maximisers.
    Mom,
    /// Mamdani `som`: maximiser with the smallest |x|.
    Som,
    /// Mamdani `lom`: maximiser with the largest |x|.
    Lom,
    /// Sugeno `wtaver`: Σ w z / Σ w (all rules in the denominator).
    Wtaver,
    /// Sugeno `wtsum`: Σ w z.
    Wtsum,
    /// A registered custom (Mamdani) defuzzifier.
    Custom(CustomFn<DefuzzFn>),
}

macro_rules! method_display {
    ($t:ty { $($v:ident => $s:literal),* }) => {
        impl fmt::Display for $t {
            /// The MATLAB name of the method.
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self {
                    $(Self::$v => f.write_str($s),)*
                    Self::Custom(c) => f.write_str(c.name()),
                }
            }
        }
    };
}
method_display!(AndMethod { Min => "min", Prod => "prod" });
method_display!(OrMethod { Max => "max", Probor => "probor" });
method_display!(ImpMethod { Min => "min", Prod => "prod" });
method_display!(AggMethod { Max => "max", Probor => "probor", Sum => "sum" });
method_display!(DefuzzMethod {
    Centroid => "centroid", Bisector => "bisector", Mom => "mom", Som => "som", Lom => "lom",
    Wtaver => "wtaver", Wtsum => "wtsum"
});

/// An input or output variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name as written in the file.
    pub name: String,
    /// `[lo, hi]` in the variable's own unit. Input ranges only drive the out-of-range
    /// diagnostic; output ranges define the Mamdani grid and the midpoint fallback.
    pub range: [f64; 2],
    /// Membership functions, referenced by rules with 1-based indices.
    pub mfs: Vec<MembershipFunction>,
}

/// A rule (MATLAB indexed form `a1 .. aN, c1 .. cM (w) : conn`).
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Per input: MF index (1-based), negative = NOT, 0 = don't care.
    pub antecedent: Vec<i32>,
    /// Per output: MF index (1-based), negative = NOT (Mamdani only), 0 = no consequent.
    pub consequent: Vec<i32>,
    /// Rule weight in [0, 1]; multiplies the firing strength.
    pub weight: f64,
    /// AND (1) or OR (2).
    pub connection: Connection,
}

/// A validated fuzzy inference system (type-1, Mamdani or Sugeno).
///
/// Two models compare equal when they infer the same way: the reader's
/// [`load_notes`](Fis::load_notes) describe the source text, not the model, and are ignored.
#[derive(Debug, Clone)]
pub struct Fis {
    pub(crate) name: String,
    pub(crate) fis_type: FisType,
    pub(crate) and_method: AndMethod,
    pub(crate) or_method: OrMethod,
    pub(crate) imp_method: ImpMethod,
    pub(crate) agg_method: AggMethod,
    pub(crate) defuzz_method: DefuzzMethod,
    pub(crate) inputs: Vec<Variable>,
    pub(crate) outputs: Vec<Variable>,
    pub(crate) rules: Vec<Rule>,
    pub(crate) notes: Vec<LoadNote>,
}

impl PartialEq for Fis {
    fn eq(&self, other: &Self) -> bool {
        // Destructured so that a new field cannot be forgotten here.
        let Fis {
            name,
            fis_type,
            and_method,
            or_method,
            imp_method,
            agg_method,
            defuzz_method,
            inputs,
            outputs,
            rules,
            notes: _,
        } = self;
        *name == other.name
            && *fis_type == other.fis_type
            && *and_method == other.and_method
            && *or_method == other.or_method
            && *imp_method == other.imp_method
            && *agg_method == other.agg_method
            && *defuzz_method == other.defuzz_method
            && *inputs == other.inputs
            && *outputs == other.outputs
            && *rules == other.rules
    }
}

impl Fis {
    /// Parses `.fis` text; `origin` names the source in error messages (e.g. `"fis/active.fis"`).
    /// Custom function names are errors (see [`Fis::parse_with`]).
    pub fn parse(text: &str, origin: &str) -> Result<Fis, FisError> {
        reader::parse(text, origin, &CustomFunctions::new())
    }
    /// Parses `.fis` text, resolving custom function names in `custom`.
    pub fn parse_with(text: &str, origin: &str, custom: &CustomFunctions) -> Result<Fis, FisError> {
        reader::parse(text, origin, custom)
    }
    /// Reads a `.fis` file. Only a regular file of at most [`MAX_FIS_BYTES`] is read (a
    /// directory, FIFO, device or socket is an error naming what it is, and is never opened);
    /// its bytes are then decoded as [`Fis::parse_bytes`] does.
    pub fn read(path: impl AsRef<Path>) -> Result<Fis, FisError> {
        Self::read_with(path, &CustomFunctions::new())
    }
    /// Reads a `.fis` file as [`Fis::read`] does, resolving custom function names in `custom`.
    pub fn read_with(path: impl AsRef<Path>, custom: &CustomFunctions) -> Result<Fis, FisError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let bytes = file::read_limited(path, &origin, MAX_FIS_BYTES)?;
        reader::parse_bytes(&bytes, &origin, custom)
    }
    /// Parses raw bytes (as read from a file). UTF-8 (with or without a byte-order mark) is read
    /// as is; other bytes are decoded as Windows-1252, as MATLAB on Windows writes `.fis` files,
    /// with a [`LoadNote`] per non-ASCII byte. Binary content (control bytes, a `.mat` file,
    /// UTF-16) is a typed error, never a panic.
    pub fn parse_bytes(
        bytes: &[u8],
        origin: &str,
        custom: &CustomFunctions,
    ) -> Result<Fis, FisError> {
        reader::parse_bytes(bytes, origin, custom)
    }
    /// The model in MATLAB `writefis` layout (`Version=2.0`), numbers in the shortest form that
    /// reads back bit-identical.
    pub fn to_fis_string(&self) -> String {
        writer::write(self)
    }
    /// The reader's notes and warnings about the source text (bytes decoded as Windows-1252,
    /// extra MF parameters, ...), in file order. Empty for a clean file.
    pub fn load_notes(&self) -> &[LoadNote] {
        &self.notes
    }
    /// The `Name` of the system.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Mamdani or Sugeno.
    pub fn fis_type(&self) -> FisType {
        self.fis_type
    }
    /// Input variables in FIS order.
    pub fn inputs(&self) -> &[Variable] {
        &self.inputs
    }
    /// Output variables in FIS order.
    pub fn outputs(&self) -> &[Variable] {
        &self.outputs
    }
    /// Rules in file order.
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }
    /// Number of inputs.
    pub fn num_inputs(&self) -> usize {
        self.inputs.len()
    }
    /// Number of outputs.
    pub fn num_outputs(&self) -> usize {
        self.outputs.len()
    }
    /// AND method.
    pub fn and_method(&self) -> &AndMethod {
        &self.and_method
    }
    /// OR method.
    pub fn or_method(&self) -> &OrMethod {
        &self.or_method
    }
    /// Implication method as written (ignored for Sugeno).
    pub fn imp_method(&self) -> &ImpMethod {
        &self.imp_method
    }
    /// Aggregation method as written (ignored for Sugeno).
    pub fn agg_method(&self) -> &AggMethod {
        &self.agg_method
    }
    /// Defuzzification method.
    pub fn defuzz_method(&self) -> &DefuzzMethod {
        &self.defuzz_method
    }
    /// Membership degree of MF `mf` (0-based) of input `input` (0-based) at `x` — for plotting
    /// (`plotmf`). `None` if an index is out of range.
    pub fn input_mf_value(&self, input: usize, mf: usize, x: f64) -> Option<f64> {
        Some(self.inputs.get(input)?.mfs.get(mf)?.kind.eval(x))
    }
    /// Membership degree of MF `mf` (0-based) of output `output` at `x` (Mamdani outputs;
    /// NaN for Sugeno constant/linear outputs). `None` if an index is out of range.
    pub fn output_mf_value(&self, output: usize, mf: usize, x: f64) -> Option<f64> {
        Some(self.outputs.get(output)?.mfs.get(mf)?.kind.eval(x))
    }
}

impl fmt::Display for Fis {
    /// Same as [`Fis::summary`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.summary())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: &str = "[System]\nName='tip'\nType='sugeno'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n\
                     AndMethod='prod'\nOrMethod='probor'\nImpMethod='max'\nAggMethod='max'\n\
                     DefuzzMethod='wtsum'\n[Input1]\nName='service'\nRange=[0 10]\nNumMFs=1\n\
                     MF1='good':'gaussmf',[1.5 5]\n[Output1]\nName='tip'\nRange=[0 30]\nNumMFs=1\n\
                     MF1='c':'linear',[2 1.5]\n[Rules]\n1, 1 (1) : 1\n";

    #[test]
    fn introspection_and_summary() {
        let fis = Fis::parse(T, "tip.fis").unwrap();
        assert_eq!(fis.name(), "tip");
        assert_eq!(fis.fis_type(), FisType::Sugeno);
        assert_eq!(fis.and_method().to_string(), "prod");
        assert_eq!(fis.or_method().to_string(), "probor");
        assert_eq!(fis.imp_method().to_string(), "max");
        assert_eq!(fis.defuzz_method().to_string(), "wtsum");
        assert_eq!(fis.input_mf_value(0, 0, 5.0), Some(1.0));
        assert_eq!(fis.input_mf_value(0, 1, 5.0), None);
        assert_eq!(fis.input_mf_value(1, 0, 5.0), None);
        assert!(fis.output_mf_value(0, 0, 5.0).unwrap().is_nan());
        assert_eq!(
            fis.outputs()[0].mfs[0].kind.sugeno_value(&[4.0]),
            Some(2.0 * 4.0 + 1.5)
        );
        let s = fis.summary();
        for want in [
            "Name:     tip\n",
            "Type:     sugeno\n",
            "Inputs:   1\n  1. service  range [0 10]  1 MF\n       MF1 'good'  gaussmf  [1.5 5]\n",
            "Outputs:   1\n  1. tip  range [0 30]  1 MF\n       MF1 'c'  linear  [2 1.5]\n",
            "Rules:    1\n  1. If (service is good) then (tip is c) (1)\n",
            "Methods:  AndMethod=prod OrMethod=probor ImpMethod=max AggMethod=max \
             DefuzzMethod=wtsum  (ImpMethod/AggMethod are not used by Sugeno inference)\n",
        ] {
            assert!(s.contains(want), "missing {want:?} in\n{s}");
        }
        assert!(fis.usage_notes().is_empty());
        assert_eq!(fis.to_string(), s);
    }

    #[test]
    fn sugeno_wtsum_value() {
        let fis = Fis::parse(T, "tip.fis").unwrap();
        let mut ev = Evaluator::new(&fis);
        let mut y = [0.0];
        ev.eval(&[6.5], &mut y).unwrap();
        // w = exp(-((6.5-5)/1.5)^2/2) = exp(-0.5); z = 2*6.5 + 1.5; wtsum = w z.
        let w = (-0.5f64).exp();
        assert_eq!(ev.rule_strengths(), &[w]);
        assert!((y[0] - w * 14.5).abs() < 1e-14);
    }
}
