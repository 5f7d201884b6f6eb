//! Registry of Rust stand-ins for custom MATLAB functions.
//!
//! MATLAB lets a `.fis` file name any function on the MATLAB path as an AND, OR, implication,
//! aggregation or defuzzification method, or as a membership-function type. Such functions cannot
//! run here, so loading a file that names one is a [`FisErrorKind::UnregisteredCustom`] error —
//! unless the caller registered a Rust function under that name in a [`CustomFunctions`] and loads
//! with [`Fis::parse_with`] / [`Fis::read_with`].
//!
//! Calling conventions (the MATLAB ones of spec §1.2, as scalar/slice Rust closures):
//!
//! | role | signature | MATLAB convention |
//! |---|---|---|
//! | AND / OR | `Fn(&[f64]) -> f64` | `y = f(v)`, v = the rule's per-input values in input order; don't-care inputs are 1 (AND) or 0 (OR) |
//! | implication | `Fn(w, mu) -> f64` | `y = f(w, mf)`, elementwise; called once per rule and grid point |
//! | aggregation | `Fn(&[f64]) -> f64` | `y = f(M)` reducing each column: called once per grid point with the rules' implied values in rule order |
//! | defuzzification | `Fn(x: &[f64], mu: &[f64]) -> f64` | `y = f(x, aggMF)` on the output grid |
//! | membership | `Fn(x, params: &[f64]) -> f64` | `y = f(x, params)`; params as written in the file |
//!
//! The functions must be pure and must not allocate if the caller relies on the evaluator being
//! allocation-free. Custom output MFs are sampled once on the output grid when the evaluator is
//! built. A custom defuzzifier is always called, even on an empty fuzzy set (it is the user's
//! function; no midpoint substitution). Built-in names (`min`, `max`, `trimf`, ...) always mean the
//! built-in; registering them has no effect.
//!
//! ```
//! use user_force64::fis::{CustomFunctions, Fis};
//! let text = "[System]\nName='c'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n\
//!             AndMethod='sqrtmin'\n\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=1\n\
//!             MF1='a':'trimf',[0 0.5 1]\n\n[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\n\
//!             MF1='b':'trimf',[0 0.5 1]\n\n[Rules]\n1, 1 (1) : 1\n";
//! // Without a registration the file does not load, and the message names the function.
//! let err = Fis::parse(text, "c.fis").unwrap_err();
//! assert!(err.to_string().contains("'sqrtmin'"));
//! let mut custom = CustomFunctions::new();
//! custom.register_and("sqrtmin", |v: &[f64]| {
//!     v.iter().copied().fold(f64::INFINITY, f64::min).sqrt()
//! });
//! let fis = Fis::parse_with(text, "c.fis", &custom).unwrap();
//! assert_eq!(fis.and_method().to_string(), "sqrtmin");
//! ```
//!
//! [`FisErrorKind::UnregisteredCustom`]: crate::fis::FisErrorKind::UnregisteredCustom
//! [`Fis::parse_with`]: crate::fis::Fis::parse_with
//! [`Fis::read_with`]: crate::fis::Fis::read_with

use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

/// A custom AND, OR or aggregation function: reduces a slice to one value.
pub type ReduceFn = dyn Fn(&[f64]) -> f64 + Send + Sync;
/// A custom implication function `(w, mu) -> value`.
pub type ImpFn = dyn Fn(f64, f64) -> f64 + Send + Sync;
/// A custom defuzzifier `(grid x, aggregated mu) -> crisp value`.
pub type DefuzzFn = dyn Fn(&[f64], &[f64]) -> f64 + Send + Sync;
/// A custom membership function `(x, params) -> degree`.
pub type MfFn = dyn Fn(f64, &[f64]) -> f64 + Send + Sync;

/// A custom function as referenced by a model: the name used in the file plus the registered
/// Rust implementation (`None` only where MATLAB ignores the method, i.e. Sugeno Imp/Agg).
pub struct CustomFn<F: ?Sized> {
    name: String,
    func: Option<Arc<F>>,
}

impl<F: ?Sized> Clone for CustomFn<F> {
    fn clone(&self) -> Self {
        CustomFn {
            name: self.name.clone(),
            func: self.func.clone(),
        }
    }
}

impl<F: ?Sized> CustomFn<F> {
    pub(crate) fn new(name: String, func: Option<Arc<F>>) -> Self {
        CustomFn { name, func }
    }
    /// The name used in the `.fis` file.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The registered implementation (`None` for an ignored Sugeno Imp/Agg method).
    pub fn func(&self) -> Option<&Arc<F>> {
        self.func.as_ref()
    }
}

impl<F: ?Sized> PartialEq for CustomFn<F> {
    /// Custom functions compare by name (closures cannot be compared).
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl<F: ?Sized> fmt::Debug for CustomFn<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "CustomFn({:?}{})",
            self.name,
            if self.func.is_some() {
                ""
            } else {
                ", unregistered"
            }
        )
    }
}

/// Rust implementations of custom MATLAB functions, by the name a `.fis` file uses.
/// See the [module documentation](self) for the calling conventions.
#[derive(Clone, Default)]
pub struct CustomFunctions {
    pub(crate) mfs: HashMap<String, Arc<MfFn>>,
    pub(crate) ands: HashMap<String, Arc<ReduceFn>>,
    pub(crate) ors: HashMap<String, Arc<ReduceFn>>,
    pub(crate) imps: HashMap<String, Arc<ImpFn>>,
    pub(crate) aggs: HashMap<String, Arc<ReduceFn>>,
    pub(crate) defuzzes: HashMap<String, Arc<DefuzzFn>>,
}

impl fmt::Debug for CustomFunctions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn keys<V>(m: &HashMap<String, V>) -> Vec<&String> {
            let mut k: Vec<_> = m.keys().collect();
            k.sort();
            k
        }
        f.debug_struct("CustomFunctions")
            .field("mfs", &keys(&self.mfs))
            .field("ands", &keys(&self.ands))
            .field("ors", &keys(&self.ors))
            .field("imps", &keys(&self.imps))
            .field("aggs", &keys(&self.aggs))
            .field("defuzzes", &keys(&self.defuzzes))
            .finish()
    }
}

impl CustomFunctions {
    /// An empty registry (only built-in functions available).
    pub fn new() -> Self {
        Self::default()
    }
    /// Registers a membership-function type `name`: `f(x, params)`.
    pub fn register_mf(
        &mut self,
        name: &str,
        f: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.mfs.insert(name.to_string(), Arc::new(f));
        self
    }
    /// Registers an AND method `name`: `f(values)` over the rule's per-input values.
    pub fn register_and(
        &mut self,
        name: &str,
        f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.ands.insert(name.to_string(), Arc::new(f));
        self
    }
    /// Registers an OR method `name`: `f(values)` over the rule's per-input values.
    pub fn register_or(
        &mut self,
        name: &str,
        f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.ors.insert(name.to_string(), Arc::new(f));
        self
    }
    /// Registers an implication method `name`: `f(w, mu)` elementwise.
    pub fn register_imp(
        &mut self,
        name: &str,
        f: impl Fn(f64, f64) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.imps.insert(name.to_string(), Arc::new(f));
        self
    }
    /// Registers an aggregation method `name`: `f(column)` over the rules' implied values at one
    /// grid point, in rule order.
    pub fn register_agg(
        &mut self,
        name: &str,
        f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.aggs.insert(name.to_string(), Arc::new(f));
        self
    }
    /// Registers a (Mamdani) defuzzification method `name`: `f(grid, aggregated)`.
    pub fn register_defuzz(
        &mut self,
        name: &str,
        f: impl Fn(&[f64], &[f64]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.defuzzes.insert(name.to_string(), Arc::new(f));
        self
    }
}
