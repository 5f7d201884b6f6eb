//! `fuzzymoor._native`: the compiled core of the `fuzzymoor` Python package.
//!
//! It wraps the library crate's MATLAB-exact `.fis` engine ([`user_force64::fis`]) for NumPy
//! arrays: [`PyFis`] (exported to Python as `fuzzymoor.Fis`) reads, writes, evaluates and plots a
//! model; `FisError` (a `ValueError`) carries the reader's `FILE:LINE: cause` message. The
//! evaluation loop runs with the GIL released. No engine code lives here: every number comes from
//! [`Evaluator::eval`], the function `fis eval` calls.

use std::path::PathBuf;

use numpy::ndarray::{Array1, Array2, ArrayViewD, Axis};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use pyo3::{create_exception, intern};
use user_force64::fis::{
    self, DEFAULT_POINTS, Diagnostics, EvalError, EvalOptions, Evaluator, Fis, FisType, plot,
};

create_exception!(
    fuzzymoor,
    FisError,
    PyValueError,
    "A malformed or unsupported .fis model.\n\nThe message starts with `FILE:LINE:` (or `FILE:` \
     when no single line is at fault) followed by the cause, as the `fis` command line prints it."
);

create_exception!(
    fuzzymoor,
    FisWarning,
    PyUserWarning,
    "An evaluation MATLAB would warn about: an input outside its range (used unclipped), no rule \
     fired (outputs set to their range midpoints), or an empty Mamdani output set."
);

/// The Python `FisError` for an engine load error.
fn fis_error(e: &fis::FisError) -> PyErr {
    FisError::new_err(e.to_string())
}

/// A validated MATLAB `.fis` fuzzy inference system (type-1 Mamdani or Sugeno), evaluated exactly
/// as MATLAB's `evalfis` and the `fis eval` command line.
///
/// Create one with `Fis.read(path)` or `Fis.from_string(text)`. Introspection: `name`, `type`
/// (`"mamdani"` or `"sugeno"`), `inputs` / `outputs` (names in file order), `input_ranges` /
/// `output_ranges` (lists of `(lo, hi)` in each variable's unit), `num_rules`.
///
/// Evaluation: `eval(x)` takes one row per sample and one column per input and returns one
/// column per output (float64, bit-identical to what `fis eval` prints); `eval(x, trace=True)`
/// also returns the rule firing strengths; `diagnostics(x)` counts what MATLAB warns about.
/// `to_fis()` writes the model in MATLAB `writefis` layout; `plot(out_dir)` writes the SVG
/// pictures `fis plot` writes. Instances are immutable, picklable and safe to share between
/// threads.
#[pyclass(name = "Fis", module = "fuzzymoor", frozen)]
pub struct PyFis {
    fis: Fis,
    /// The name the model was read from (path or `<string>`), used in messages.
    origin: String,
    /// An evaluator with MATLAB's defaults, cloned per call (built once).
    default_ev: Evaluator,
    /// Read from a file (`origin` is its path), not from a string.
    from_file: bool,
}

/// What one `eval` call over many rows found, summed over the rows.
#[derive(Debug, Default, Clone, Copy)]
struct DiagnosticTotals {
    rows: usize,
    inputs_out_of_range: u64,
    no_rule_fired: u64,
    empty_outputs: u64,
}

impl DiagnosticTotals {
    fn add(&mut self, d: &Diagnostics) {
        self.rows += 1;
        self.inputs_out_of_range += u64::from(d.inputs_out_of_range);
        self.no_rule_fired += u64::from(d.no_rule_fired);
        self.empty_outputs += u64::from(d.empty_outputs);
    }

    fn is_clean(&self) -> bool {
        self.inputs_out_of_range == 0 && self.no_rule_fired == 0 && self.empty_outputs == 0
    }

    /// The one-line warning text of a call with diagnostics.
    fn message(&self, origin: &str) -> String {
        let mut parts = Vec::new();
        if self.inputs_out_of_range > 0 {
            parts.push(format!(
                "{} input value(s) outside their ranges (used unclipped)",
                self.inputs_out_of_range
            ));
        }
        if self.no_rule_fired > 0 {
            parts.push(format!(
                "no rule fired in {} row(s) (outputs set to their range midpoints)",
                self.no_rule_fired
            ));
        }
        if self.empty_outputs > 0 {
            parts.push(format!(
                "{} empty output fuzzy set(s) (set to their range midpoints)",
                self.empty_outputs
            ));
        }
        format!(
            "{origin}: {} (of {} row(s); see Fis.diagnostics)",
            parts.join("; "),
            self.rows
        )
    }
}

/// The evaluated arrays, before they become NumPy arrays: outputs `n × n_out` and (with trace)
/// strengths `n × n_rules`, row-major.
struct Evaluated {
    y: Vec<f64>,
    w: Vec<f64>,
    totals: DiagnosticTotals,
}

/// Evaluates every row of `x` (shape `(n, n_in)`, any strides) with `ev`. Never touches Python
/// objects, so it runs with the GIL released.
fn eval_rows(
    ev: &mut Evaluator,
    x: &ArrayViewD<'_, f64>,
    trace: bool,
) -> Result<Evaluated, EvalError> {
    let n_in = ev.num_inputs();
    let n_out = ev.num_outputs();
    let n_rules = ev.num_rules();
    let n = x.len_of(Axis(0));
    let mut y = vec![0.0; n * n_out];
    let mut w = if trace {
        vec![0.0; n * n_rules]
    } else {
        Vec::new()
    };
    let mut totals = DiagnosticTotals::default();
    let mut row_buf = vec![0.0; n_in];
    let contiguous = x.as_slice();
    for r in 0..n {
        let row: &[f64] = match contiguous {
            Some(all) => &all[r * n_in..(r + 1) * n_in],
            None => {
                for (dst, src) in row_buf.iter_mut().zip(x.index_axis(Axis(0), r).iter()) {
                    *dst = *src;
                }
                &row_buf
            }
        };
        let out = &mut y[r * n_out..(r + 1) * n_out];
        let diag = match ev.eval(row, out) {
            Ok(d) => d,
            // A diagnostic the policy makes an error still wrote the outputs (as `fis eval`).
            Err(EvalError::Rejected(d)) => d,
            Err(e) => return Err(e),
        };
        totals.add(&diag);
        if trace {
            w[r * n_rules..(r + 1) * n_rules].copy_from_slice(ev.rule_strengths());
        }
    }
    Ok(Evaluated { y, w, totals })
}

impl PyFis {
    fn new(fis: Fis, origin: String, from_file: bool) -> PyFis {
        let default_ev = Evaluator::new(&fis);
        PyFis {
            fis,
            origin,
            default_ev,
            from_file,
        }
    }

    /// The file stem `fis plot` would use: the model file's name, else the model's name.
    fn default_stem(&self) -> &str {
        if self.from_file {
            std::path::Path::new(&self.origin)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("model")
        } else {
            self.fis.name()
        }
    }

    /// The shape `eval` expects, for messages: `(n, 2) or (2,)`.
    fn expected_shape(&self) -> String {
        let n_in = self.fis.num_inputs();
        let names: Vec<&str> = self.fis.inputs().iter().map(|v| v.name.as_str()).collect();
        format!(
            "(n, {n_in}) or ({n_in},) (one column per input: {})",
            names.join(", ")
        )
    }

    /// `x` as a float64 NumPy array of 1 or 2 dimensions with one column per input; a clear
    /// `ValueError` naming the expected shape otherwise.
    fn input_array<'py>(&self, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let py = x.py();
        let np = py.import(intern!(py, "numpy"))?;
        let expected = self.expected_shape();
        let arr = np.call_method1(intern!(py, "asarray"), (x,)).map_err(|e| {
            PyValueError::new_err(format!(
                "expected a numeric array of shape {expected}, got an object NumPy cannot \
                     read as an array: {e}"
            ))
        })?;
        let dtype = arr.getattr(intern!(py, "dtype"))?;
        let kind: String = dtype.getattr(intern!(py, "kind"))?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(PyValueError::new_err(format!(
                "expected a numeric (bool, integer or real float) array of shape {expected}, got \
                 dtype {}",
                dtype.str()?
            )));
        }
        let arr = np.call_method1(intern!(py, "asarray"), (arr, intern!(py, "float64")))?;
        let arr = arr.cast_into::<PyArrayDyn<f64>>().map_err(|e| {
            PyValueError::new_err(format!("expected a float64 array of shape {expected}: {e}"))
        })?;
        let n_in = self.fis.num_inputs();
        let shape = arr.shape();
        let ok = match shape {
            [k] => *k == n_in,
            [_, k] => *k == n_in,
            _ => false,
        };
        if !ok {
            let got: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
            let got = if got.len() == 1 {
                format!("({},)", got[0])
            } else {
                format!("({})", got.join(", "))
            };
            return Err(PyValueError::new_err(format!(
                "expected an array of shape {expected}, got shape {got}"
            )));
        }
        Ok(arr)
    }

    /// An evaluator with `points` output sample points (a clone of the default one for 101).
    fn evaluator(&self, points: i64) -> PyResult<Evaluator> {
        let Ok(points) = usize::try_from(points) else {
            return Err(PyValueError::new_err(format!(
                "{}: points must be an integer in 2..={} (MATLAB NumSamplePoints > 1), got {points}",
                self.origin,
                fis::MAX_POINTS
            )));
        };
        if points == DEFAULT_POINTS {
            return Ok(self.default_ev.clone());
        }
        let opts = EvalOptions {
            points,
            ..EvalOptions::default()
        };
        Evaluator::with_options(&self.fis, opts).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Converts `x`, evaluates it without the GIL and returns the raw results and whether `x`
    /// was one row (1-D).
    fn run<'py>(
        &self,
        x: &Bound<'py, PyAny>,
        points: i64,
        trace: bool,
    ) -> PyResult<(Evaluated, usize, bool)> {
        let py = x.py();
        let arr = self.input_array(x)?;
        let mut ev = self.evaluator(points)?;
        let ro = arr.readonly();
        let view = ro.as_array();
        let single = view.ndim() == 1;
        let view = if single {
            view.insert_axis(Axis(0))
        } else {
            view
        };
        let n = view.len_of(Axis(0));
        let result = py.detach(|| eval_rows(&mut ev, &view, trace));
        result
            .map(|e| (e, n, single))
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", self.origin)))
    }
}

/// A `(n, k)` array from row-major data, or a `(k,)` array when the input was one row.
fn to_numpy(
    py: Python<'_>,
    data: Vec<f64>,
    n: usize,
    k: usize,
    single: bool,
) -> PyResult<Py<PyAny>> {
    if single {
        return Ok(Array1::from_vec(data).into_pyarray(py).into_any().unbind());
    }
    let a = Array2::from_shape_vec((n, k), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error ({n}, {k}): {e}")))?;
    Ok(a.into_pyarray(py).into_any().unbind())
}

#[pymethods]
impl PyFis {
    /// Reads and validates a MATLAB `.fis` file.
    ///
    /// `path` is a `str` or `os.PathLike`. Only a regular file of at most 16 MiB is read;
    /// UTF-8 (with or without BOM) is read as is, other bytes as Windows-1252 (as MATLAB on
    /// Windows writes them). Raises `FisError` (`FILE:LINE: cause`) for a malformed or
    /// unsupported model, including one that names custom MATLAB functions.
    #[staticmethod]
    fn read(path: PathBuf) -> PyResult<PyFis> {
        let fis = Fis::read(&path).map_err(|e| fis_error(&e))?;
        Ok(PyFis::new(fis, path.display().to_string(), true))
    }

    /// Parses `.fis` text (the content of a `.fis` file).
    ///
    /// `origin` names the text in error messages (default `"<string>"`). Raises `FisError` as
    /// `Fis.read` does.
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_string(text: &str, origin: &str) -> PyResult<PyFis> {
        let fis = Fis::parse(text, origin).map_err(|e| fis_error(&e))?;
        Ok(PyFis::new(fis, origin.to_string(), false))
    }

    /// The `Name` of the system, as written in the file.
    #[getter]
    fn name(&self) -> &str {
        self.fis.name()
    }

    /// The inference type: `"mamdani"` or `"sugeno"`.
    #[getter]
    fn r#type(&self) -> &'static str {
        match self.fis.fis_type() {
            FisType::Sugeno => "sugeno",
            FisType::Mamdani => "mamdani",
        }
    }

    /// Input variable names, in file order (the column order of `eval`'s `x`).
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.fis.inputs().iter().map(|v| v.name.clone()).collect()
    }

    /// Output variable names, in file order (the column order of `eval`'s result).
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.fis.outputs().iter().map(|v| v.name.clone()).collect()
    }

    /// Input ranges `[(lo, hi), ...]` in each input's unit, in file order. Values outside them
    /// are used unclipped (and counted by `diagnostics`), as MATLAB does.
    #[getter]
    fn input_ranges(&self) -> Vec<(f64, f64)> {
        self.fis
            .inputs()
            .iter()
            .map(|v| (v.range[0], v.range[1]))
            .collect()
    }

    /// Output ranges `[(lo, hi), ...]` in each output's unit, in file order. For Mamdani
    /// systems they define the output sample grid; every system falls back to their midpoints
    /// when no rule fires.
    #[getter]
    fn output_ranges(&self) -> Vec<(f64, f64)> {
        self.fis
            .outputs()
            .iter()
            .map(|v| (v.range[0], v.range[1]))
            .collect()
    }

    /// Number of rules (the number of columns of the `trace=True` firing strengths).
    #[getter]
    fn num_rules(&self) -> usize {
        self.fis.rules().len()
    }

    /// The reader's notes and warnings about the source text, as `FILE:LINE: level: message`
    /// strings in file order (empty for a clean file).
    #[getter]
    fn load_notes(&self) -> Vec<String> {
        self.fis
            .load_notes()
            .iter()
            .map(|n| n.located(&self.origin))
            .collect()
    }

    /// Evaluates the system, exactly as MATLAB's `evalfis` and `fis eval`.
    ///
    /// `x`: array-like of shape `(n, n_inputs)` (one row per sample, one column per input, in
    /// each input's unit) or `(n_inputs,)` for one sample. C- or Fortran-ordered float64 is read
    /// in place; other numeric dtypes are converted. `points`: number of output sample points of
    /// Mamdani systems (MATLAB `NumSamplePoints`, 2..=1000000, default 101).
    ///
    /// Returns float64 outputs of shape `(n, n_outputs)` (or `(n_outputs,)`), bit-identical to
    /// the numbers `fis eval` prints. With `trace=True` returns `(y, w)`, where `w` has shape
    /// `(n, num_rules)` (or `(num_rules,)`): each rule's firing strength, its weight included.
    ///
    /// Inputs outside their range are used unclipped; a call with such rows, or rows where no
    /// rule fired or a Mamdani output set was empty, emits one `FisWarning` (see
    /// `diagnostics`). Raises `ValueError` naming the expected shape for a wrong shape or a
    /// non-numeric array. The GIL is released while evaluating.
    #[pyo3(
        signature = (x, points = DEFAULT_POINTS as i64, trace = false),
        text_signature = "(self, /, x, points=101, trace=False)"
    )]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        points: i64,
        trace: bool,
    ) -> PyResult<Py<PyAny>> {
        let (res, n, single) = self.run(x, points, trace)?;
        if !res.totals.is_clean() {
            let msg = res.totals.message(&self.origin);
            PyErr::warn(
                py,
                &py.get_type::<FisWarning>(),
                &std::ffi::CString::new(msg)?,
                1,
            )?;
        }
        let y = to_numpy(py, res.y, n, self.fis.num_outputs(), single)?;
        if trace {
            let w = to_numpy(py, res.w, n, self.fis.rules().len(), single)?;
            Ok(PyTuple::new(py, [y, w])?.into_any().unbind())
        } else {
            Ok(y)
        }
    }

    /// Counts, over the rows of `x`, what MATLAB's `evalfis` warns about.
    ///
    /// `x` and `points` as for `eval`. Returns a dict: `rows` (rows evaluated),
    /// `inputs_out_of_range` (input values outside their ranges, NaN not counted),
    /// `no_rule_fired` (rows where no rule fired), `empty_outputs` (Mamdani outputs whose
    /// aggregated fuzzy set was empty although some rule fired). Emits no warning.
    #[pyo3(
        signature = (x, points = DEFAULT_POINTS as i64),
        text_signature = "(self, /, x, points=101)"
    )]
    fn diagnostics<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        points: i64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (res, _, _) = self.run(x, points, false)?;
        let t = res.totals;
        let d = PyDict::new(py);
        d.set_item("rows", t.rows)?;
        d.set_item("inputs_out_of_range", t.inputs_out_of_range)?;
        d.set_item("no_rule_fired", t.no_rule_fired)?;
        d.set_item("empty_outputs", t.empty_outputs)?;
        Ok(d)
    }

    /// The model as `.fis` text in MATLAB `writefis` layout (`Version=2.0`), numbers in the
    /// shortest form that reads back bit-identical: `Fis.from_string(fis.to_fis())` equals
    /// `fis`, and writing it again gives the same text.
    fn to_fis(&self) -> String {
        self.fis.to_fis_string()
    }

    /// Writes the SVG pictures `fis plot` writes into `out_dir` (created if missing) and returns
    /// their paths: `STEM_input<k>_<name>.svg` per input and `STEM_output<k>_<name>.svg` per
    /// Mamdani output (MATLAB `plotmf`), `STEM_surface<k>_<name>.svg` per output (MATLAB
    /// `gensurf`). `stem` defaults to the file name of a model read from a file, else its name.
    /// `inputs`: the two surface axes as 1-based input numbers `(i, j)` (default `(1, 2)`);
    /// `points`: surface grid points per axis (2..=401; default 31, or 201 for a one-input
    /// curve). Sugeno outputs have no membership-function picture. Existing files of the same
    /// names are replaced. Raises `OSError` when a file cannot be written.
    #[pyo3(signature = (out_dir, inputs = None, points = None, stem = None))]
    fn plot(
        &self,
        py: Python<'_>,
        out_dir: PathBuf,
        inputs: Option<(usize, usize)>,
        points: Option<usize>,
        stem: Option<&str>,
    ) -> PyResult<Vec<String>> {
        let n_in = self.fis.num_inputs();
        let pair = match inputs {
            None => (0, 1),
            Some((a, b)) if a >= 1 && b >= 1 && a <= n_in && b <= n_in && a != b => (a - 1, b - 1),
            Some((a, b)) => {
                return Err(PyValueError::new_err(format!(
                    "inputs expects two different input numbers (i, j) in 1..={n_in}, got ({a}, {b})"
                )));
            }
        };
        if let Some(g) = points
            && !(2..=401).contains(&g)
        {
            return Err(PyValueError::new_err(format!(
                "points must be in 2..=401, got {g}"
            )));
        }
        let stem = plot::sanitize(stem.unwrap_or_else(|| self.default_stem()));
        std::fs::create_dir_all(&out_dir).map_err(|e| {
            PyOSError::new_err(format!(
                "cannot create output folder {}: {e}",
                out_dir.display()
            ))
        })?;
        let fis = &self.fis;
        let plots = py
            .detach(|| plot::write_all(fis, &stem, &out_dir, pair, points))
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        Ok(plots
            .files
            .iter()
            .map(|p| p.display().to_string())
            .collect())
    }

    /// A human-readable summary: type, methods, inputs and outputs with ranges and MFs, rules
    /// (what `fis check` prints).
    fn summary(&self) -> String {
        self.fis.summary()
    }

    fn __str__(&self) -> String {
        self.fis.summary()
    }

    fn __repr__(&self) -> String {
        format!(
            "Fis(name={:?}, type={:?}, inputs={:?}, outputs={:?}, rules={})",
            self.fis.name(),
            self.r#type(),
            self.inputs(),
            self.outputs(),
            self.fis.rules().len()
        )
    }

    /// Two systems are equal when they infer the same way (reader notes are ignored).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyFis>().is_ok_and(|o| o.get().fis == self.fis)
    }

    /// Pickle support: a `Fis` travels as its `.fis` text (bit-identical round trip).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = py.get_type::<PyFis>().getattr(intern!(py, "from_string"))?;
        let me = slf.get();
        let args = (me.fis.to_fis_string(), me.origin.clone());
        PyTuple::new(
            py,
            [ctor.unbind(), args.into_pyobject(py)?.into_any().unbind()],
        )
    }
}

/// The fuzzymoor source tree this module was built from (the parent of this crate's folder),
/// where a source build keeps the `aqwa-harness` program in `target/<profile>/`.
fn source_tree() -> String {
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = here.parent().unwrap_or(here);
    root.canonicalize()
        .unwrap_or_else(|_| root.to_path_buf())
        .display()
        .to_string()
}

/// The compiled core of `fuzzymoor` (import `fuzzymoor`, not this module).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyFis>()?;
    m.add("FisError", py.get_type::<FisError>())?;
    m.add("FisWarning", py.get_type::<FisWarning>())?;
    m.add("ENGINE_VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add("SOURCE_TREE", source_tree())?;
    Ok(())
}
