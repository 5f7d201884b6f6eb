//! The `.fis`-driven [`CoefficientController`], evaluated by the crate's fuzzy engine.

use super::config::{ControllerConfig, OutputScaling};
use super::controller::{CoefficientController, normalise};
use super::error::CoreError;
use super::math::Real;
use std::path::{Path, PathBuf};

/// A Mamdani/Sugeno `.fis` evaluated by the crate's engine ([`crate::fis::Evaluator`]).
/// A clone is an independent controller of the same parsed file (see [`FisCache`]).
#[derive(Clone)]
pub struct FisController {
    evaluator: crate::fis::Evaluator,
    inputs: Vec<Real>,
    outputs: Vec<Real>,
    sd_index: usize,
    rate_index: usize,
    damp_index: usize,
    res_index: usize,
    damp_range: [Real; 2],
    res_range: [Real; 2],
    declared: [[Real; 2]; 2],
}

/// Grid points per input when sampling the attained output span (61 × 61: steps of 1/60 of
/// each input range, which include the MF vertices of the shipped controllers).
pub const SPAN_GRID: usize = 61;

impl std::fmt::Debug for FisController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FisController")
            .field("sd_index", &self.sd_index)
            .field("rate_index", &self.rate_index)
            .finish_non_exhaustive()
    }
}

impl FisController {
    /// Loads the `.fis` at `path` and binds its variables by the names in `cfg`.
    ///
    /// # Errors
    /// [`CoreError::FisLoad`] (engine message "ORIGIN:LINE: cause"), [`CoreError::FisShape`].
    pub fn load(path: &Path, cfg: &ControllerConfig) -> Result<Self, CoreError> {
        // A FIFO, device or directory is refused before the engine opens it (it would block
        // or never end).
        super::files::check_regular(path).map_err(|e| CoreError::FisLoad {
            path: path.to_path_buf(),
            message: format!("{}: cannot read the FIS file: {e}", path.display()),
        })?;
        let fis = crate::fis::Fis::read(path).map_err(|e| CoreError::FisLoad {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let shape = |message: String| CoreError::FisShape {
            path: path.to_path_buf(),
            message,
        };
        let find = |vars: &[crate::fis::Variable], name: &str, what: &str| {
            vars.iter().position(|v| v.name == name).ok_or_else(|| {
                let have: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
                shape(format!("no {what} named '{name}' (have {have:?})"))
            })
        };
        let sd_index = find(fis.inputs(), &cfg.input_sd, "input")?;
        let rate_index = find(fis.inputs(), &cfg.input_rate, "input")?;
        let damp_index = find(fis.outputs(), &cfg.output_damping, "output")?;
        let res_index = find(fis.outputs(), &cfg.output_stiffness, "output")?;
        let damp_range = fis.outputs()[damp_index].range;
        let res_range = fis.outputs()[res_index].range;
        for (n, r) in [
            (&cfg.output_damping, damp_range),
            (&cfg.output_stiffness, res_range),
        ] {
            if r[1].partial_cmp(&r[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(shape(format!("output '{n}' has an empty range {r:?}")));
            }
        }
        if fis.num_inputs() != 2 {
            return Err(shape(format!(
                "expected 2 inputs (SD, rate), found {}",
                fis.num_inputs()
            )));
        }
        let opts = crate::fis::EvalOptions {
            points: cfg.fis_points,
            ..Default::default()
        };
        let evaluator =
            crate::fis::Evaluator::with_options(&fis, opts).map_err(|e| CoreError::FisLoad {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        let mut c = Self {
            inputs: vec![0.0; fis.num_inputs()],
            outputs: vec![0.0; fis.num_outputs()],
            evaluator,
            sd_index,
            rate_index,
            damp_index,
            res_index,
            damp_range,
            res_range,
            declared: [damp_range, res_range],
        };
        if cfg.output_scaling == OutputScaling::Attained {
            let sd_r = fis.inputs()[sd_index].range;
            let rate_r = fis.inputs()[rate_index].range;
            let spans = c.attained_spans(sd_r, rate_r);
            // A (nearly) constant output has no span to stretch: keep the declared range.
            for (span, declared) in [(spans[0], &mut c.damp_range), (spans[1], &mut c.res_range)] {
                if span[1] - span[0] > 1e-6 * (declared[1] - declared[0]) {
                    *declared = span;
                }
            }
        }
        Ok(c)
    }

    /// Smallest and largest value of the Damp and Resilience outputs over a
    /// [`SPAN_GRID`]² grid spanning the SD and rate input ranges.
    fn attained_spans(&mut self, sd: [Real; 2], rate: [Real; 2]) -> [[Real; 2]; 2] {
        let mut lo = [Real::INFINITY; 2];
        let mut hi = [Real::NEG_INFINITY; 2];
        let at = |r: [Real; 2], i: usize| {
            #[allow(clippy::cast_precision_loss)]
            let f = i as Real / (SPAN_GRID - 1) as Real;
            r[0] + f * (r[1] - r[0])
        };
        for i in 0..SPAN_GRID {
            for j in 0..SPAN_GRID {
                self.inputs[self.sd_index] = at(sd, i);
                self.inputs[self.rate_index] = at(rate, j);
                if self
                    .evaluator
                    .eval(&self.inputs, &mut self.outputs)
                    .is_err()
                {
                    continue;
                }
                for (k, idx) in [self.damp_index, self.res_index].into_iter().enumerate() {
                    let y = self.outputs[idx];
                    if y.is_finite() {
                        lo[k] = lo[k].min(y);
                        hi[k] = hi[k].max(y);
                    }
                }
            }
        }
        [[lo[0], hi[0]], [lo[1], hi[1]]]
    }

    /// The output values mapped to level 0 and level 1, `[Damp, Resilience]`: the attained
    /// span (`output_scaling = "attained"`) or the declared variable range.
    #[must_use]
    pub fn level_spans(&self) -> [[Real; 2]; 2] {
        [self.damp_range, self.res_range]
    }

    /// The declared ranges of the Damp and Resilience output variables.
    #[must_use]
    pub fn declared_ranges(&self) -> [[Real; 2]; 2] {
        self.declared
    }
}

/// The `.fis` controllers of one load (one [`ControllerConfig`]): each file is read, parsed
/// and scaled once, keyed by its canonical path, and every platform naming it gets a clone of
/// that controller (its own evaluation buffers, the same parsed engine and level spans).
#[derive(Debug)]
pub struct FisCache {
    cfg: ControllerConfig,
    loaded: Vec<(PathBuf, FisController)>,
    parses: usize,
}

impl FisCache {
    /// An empty cache for controllers bound by the names and options in `cfg`.
    #[must_use]
    pub fn new(cfg: &ControllerConfig) -> Self {
        Self {
            cfg: cfg.clone(),
            loaded: Vec::new(),
            parses: 0,
        }
    }

    /// The controller of the `.fis` at `path`: loaded with [`FisController::load`] the first
    /// time its canonical path is asked for, cloned from the cache afterwards.
    ///
    /// # Errors
    /// As [`FisController::load`].
    pub fn controller(&mut self, path: &Path) -> Result<FisController, CoreError> {
        // A path that cannot be canonicalised (missing) is kept as given: the load reports it.
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if let Some((_, c)) = self.loaded.iter().find(|(k, _)| *k == key) {
            return Ok(c.clone());
        }
        let c = FisController::load(path, &self.cfg)?;
        self.parses += 1;
        self.loaded.push((key, c.clone()));
        Ok(c)
    }

    /// Number of `.fis` files read and parsed so far (one per distinct canonical path).
    #[must_use]
    pub fn parses(&self) -> usize {
        self.parses
    }
}

impl CoefficientController for FisController {
    fn levels(&mut self, platform: usize, sd: Real, rate: Real) -> Result<[Real; 2], CoreError> {
        self.inputs[self.sd_index] = sd;
        self.inputs[self.rate_index] = rate;
        self.evaluator
            .eval(&self.inputs, &mut self.outputs)
            .map_err(|_| CoreError::FisEval {
                platform,
                message: "engine rejected the input/output slices",
            })?;
        let d = self.outputs[self.damp_index];
        let r = self.outputs[self.res_index];
        if !(d.is_finite() && r.is_finite()) {
            return Err(CoreError::FisEval {
                platform,
                message: "non-finite output",
            });
        }
        Ok([normalise(d, self.damp_range), normalise(r, self.res_range)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(scaling: OutputScaling) -> FisController {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fis/active_mooring_5x5.fis");
        let cfg = ControllerConfig {
            output_scaling: scaling,
            ..ControllerConfig::default()
        };
        FisController::load(&path, &cfg).unwrap()
    }

    #[test]
    fn the_cache_parses_each_canonical_file_once_and_hands_out_equal_controllers() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fis");
        let mut cache = FisCache::new(&ControllerConfig::default());
        let mut a = cache
            .controller(&dir.join("active_mooring_5x5.fis"))
            .unwrap();
        // Another spelling of the same file is the same entry.
        let mut b = cache
            .controller(&dir.join(".").join("active_mooring_5x5.fis"))
            .unwrap();
        assert_eq!(cache.parses(), 1);
        assert_eq!(a.level_spans(), b.level_spans());
        for (sd, rate) in [(0.3, 0.2), (1.1, -0.7), (0.0, 0.0)] {
            let (la, lb) = (
                a.levels(0, sd, rate).unwrap(),
                b.levels(1, sd, rate).unwrap(),
            );
            assert_eq!(la.map(f64::to_bits), lb.map(f64::to_bits));
        }
        cache
            .controller(&dir.join("active_mooring_7x7.fis"))
            .unwrap();
        assert_eq!(cache.parses(), 2);
        assert!(cache.controller(&dir.join("missing.fis")).is_err());
        assert_eq!(cache.parses(), 2);
    }

    #[test]
    fn attained_scaling_makes_the_level_extremes_reachable() {
        // fis/README.md: centroid end effects keep the 5x5 outputs in about [0.08, 0.92].
        let mut c = shipped(OutputScaling::Attained);
        for span in c.level_spans() {
            assert!(
                (span[0] - 0.08).abs() < 2e-3 && (span[1] - 0.92).abs() < 2e-3,
                "{span:?}"
            );
        }
        assert_eq!(c.declared_ranges(), [[0.0, 1.0]; 2]);
        // At rest and far out, moving away fast, the levels reach 0 and 1.
        let low = c.levels(0, 0.0, -1.0).unwrap();
        let high = c.levels(0, 1.5, 1.0).unwrap();
        assert!(low.iter().all(|l| *l < 1e-9), "{low:?}");
        assert!(high.iter().all(|l| *l > 1.0 - 1e-9), "{high:?}");
        // The declared-range mapping cannot get there.
        let mut r = shipped(OutputScaling::Range);
        assert_eq!(r.level_spans(), [[0.0, 1.0]; 2]);
        let low = r.levels(0, 0.0, -1.0).unwrap();
        assert!(low.iter().all(|l| (*l - 0.08).abs() < 2e-3), "{low:?}");
    }
}
