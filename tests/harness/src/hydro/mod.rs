//! Hydrodynamic database of a floating body and everything derived from it.
//!
//! * [`HydroDb`] — frequency-domain coefficients (SI units, 6 DOF surge…yaw, body axes
//!   x forward, y to port, z up, rotations and moments about [`HydroDb::reference_point`]).
//! * [`wamit`] / [`aqwa`] — readers for WAMIT `.1 .3 .hst .8` and AQWA `.AH1` files;
//!   [`export`] writes a database as an `.AH1`; [`command`] is `aqwa-harness hydro`.
//! * [`ship`] — the ship model (mass matrix about the COG, tuned GM, viscous roll damping).
//! * [`kernel`] — the retardation kernel K(t) of the Cummins equation.
//!
//! **Excitation phase convention** (the WAMIT one, `e^{+iωt}`): for an incident regular wave
//! whose elevation at the horizontal position of the reference point is `η(t) = a cos(ωt + ε)`,
//! the first-order force is `F_j(t) = Re{a X_j e^{i(ωt + ε)}} = a |X_j| cos(ωt + ε + arg X_j)`.

pub mod aqwa;
pub mod case_model;
pub mod command;
pub mod export;
pub mod kernel;
pub mod ship;
pub mod wamit;

use nalgebra::{Complex, Matrix6, Vector3};
use std::fmt;
use std::path::{Path, PathBuf};

pub use kernel::RetardationKernel;
pub use ship::{ModeEstimate, ShipModel, ShipParams};

/// Names of the six rigid-body degrees of freedom, in database order.
pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

/// A database file could not be read: names the file, the 1-based line (0 = whole file) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct HydroError {
    /// File being read (or a description of the in-memory source).
    pub file: PathBuf,
    /// 1-based line number, 0 when the problem concerns the whole file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl HydroError {
    /// Builds an error for `file` at `line` (1-based; 0 for the whole file).
    pub fn new(file: impl AsRef<Path>, line: usize, message: impl Into<String>) -> Self {
        Self {
            file: file.as_ref().to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for HydroError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}: {}", self.file.display(), self.line, self.message)
        } else {
            write!(f, "{}: {}", self.file.display(), self.message)
        }
    }
}

impl std::error::Error for HydroError {}

/// Frequency-domain hydrodynamic database of one rigid body (zero forward speed), in SI units.
///
/// Matrices are indexed `[influenced DOF, radiating DOF]` (surge, sway, heave, roll, pitch, yaw);
/// translations in m, rotations in rad; added mass in kg, kg·m, kg·m²; damping in kg/s, kg·m/s,
/// kg·m²/s; stiffness in N/m, N, N·m/rad.
#[derive(Debug, Clone)]
pub struct HydroDb {
    /// Where the data came from (file or description), for reports.
    pub source: String,
    /// Water density (kg/m³).
    pub rho: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Water depth (m); `f64::INFINITY` for deep water.
    pub depth: f64,
    /// Wave frequencies (rad/s), strictly increasing.
    pub omega: Vec<f64>,
    /// Wave headings (deg, direction the waves travel to, 0 = toward +x, 90 = toward +y), increasing.
    pub headings: Vec<f64>,
    /// Added mass A(ω), one matrix per frequency.
    pub added_mass: Vec<Matrix6<f64>>,
    /// Radiation damping B(ω), one matrix per frequency.
    pub damping: Vec<Matrix6<f64>>,
    /// Infinite-frequency added mass A∞, if the source provided it.
    pub added_mass_inf: Option<Matrix6<f64>>,
    /// Hydrostatic stiffness C about the reference point (as given by the source).
    pub stiffness: Matrix6<f64>,
    /// First-order excitation X(ω, β) per unit wave amplitude (N/m, N·m/m), `[heading][omega][dof]`,
    /// phase convention of the module docs.
    pub excitation: Vec<Vec<[Complex<f64>; 6]>>,
    /// Mean wave drift per unit amplitude squared (Fx N/m², Fy N/m², Mz N·m/m²),
    /// `[heading][omega]`, if available.
    pub drift: Option<Vec<Vec<[f64; 3]>>>,
    /// Reference point (rotation centre, point where moments are taken) in body axes relative to
    /// midship on the waterline (m).
    pub reference_point: Vector3<f64>,
    /// Structural mass matrix given by the source (AQWA `MASS`), if any.
    pub mass: Option<Matrix6<f64>>,
}

/// Linear interpolation weights of `x` in the increasing grid `xs`, clamped at both ends.
pub(crate) fn interp_weights(xs: &[f64], x: f64) -> (usize, usize, f64) {
    let n = xs.len();
    if n == 1 || x <= xs[0] {
        return (0, 0, 0.0);
    }
    if x >= xs[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let i = xs.partition_point(|&v| v <= x).saturating_sub(1).min(n - 2);
    let w = (x - xs[i]) / (xs[i + 1] - xs[i]);
    (i, i + 1, w)
}

impl HydroDb {
    /// The project's default database: the seed paper's LNG carrier (Table 1) at 15 m depth,
    /// computed with Capytaine 3.0 by `tests/harness/scripts/capytaine_db.py` (see
    /// `tests/harness/data/lng_h15/README.md`). Embedded in the binary.
    pub fn lng_default() -> Result<HydroDb, HydroError> {
        let meta: serde_json::Value =
            serde_json::from_str(include_str!("../../data/lng_h15/meta.json"))
                .map_err(|e| HydroError::new("data/lng_h15/meta.json", e.line(), e.to_string()))?;
        let get = |k: &str| -> Result<f64, HydroError> {
            meta.get(k).and_then(|v| v.as_f64()).ok_or_else(|| {
                HydroError::new("data/lng_h15/meta.json", 0, format!("missing number `{k}`"))
            })
        };
        let opts = wamit::WamitOptions {
            rho: get("rho")?,
            g: get("g")?,
            length: 1.0,
            depth: get("water_depth_m")?,
            reference_point: Vector3::new(0.0, 0.0, get("cog_z_above_wl_m")?),
        };
        let mut db = wamit::parse(
            &opts,
            (
                "data/lng_h15/lng.1",
                include_str!("../../data/lng_h15/lng.1"),
            ),
            (
                "data/lng_h15/lng.3",
                include_str!("../../data/lng_h15/lng.3"),
            ),
            (
                "data/lng_h15/lng.hst",
                include_str!("../../data/lng_h15/lng.hst"),
            ),
            Some((
                "data/lng_h15/lng.8",
                include_str!("../../data/lng_h15/lng.8"),
            )),
        )?;
        db.source = "built-in LNG carrier, h = 15 m (Capytaine 3.0, data/lng_h15)".into();
        Ok(db)
    }

    /// Added mass A(ω) (linear interpolation, clamped outside the frequency range).
    pub fn added_mass_at(&self, omega: f64) -> Matrix6<f64> {
        let (i, j, w) = interp_weights(&self.omega, omega);
        self.added_mass[i] * (1.0 - w) + self.added_mass[j] * w
    }

    /// Radiation damping B(ω): linear interpolation, linear to 0 at ω = 0 below the first
    /// frequency, and 0 above the last one.
    pub fn damping_at(&self, omega: f64) -> Matrix6<f64> {
        let n = self.omega.len();
        if omega <= 0.0 || omega > self.omega[n - 1] {
            return Matrix6::zeros();
        }
        if omega < self.omega[0] {
            return self.damping[0] * (omega / self.omega[0]);
        }
        let (i, j, w) = interp_weights(&self.omega, omega);
        self.damping[i] * (1.0 - w) + self.damping[j] * w
    }

    /// Bracketing headings and weight for heading `beta_deg` (deg); errors when the database
    /// does not cover it (tried modulo 360°).
    fn heading_weights(&self, beta_deg: f64) -> Result<(usize, usize, f64), HydroError> {
        let h = &self.headings;
        let (lo, hi) = (h[0], h[h.len() - 1]);
        for shift in [0.0, 360.0, -360.0] {
            let b = beta_deg + shift;
            if b >= lo - 1e-9 && b <= hi + 1e-9 {
                if h.len() == 1 {
                    return Ok((0, 0, 0.0));
                }
                return Ok(interp_weights(h, b));
            }
        }
        Err(HydroError::new(
            &self.source,
            0,
            format!("wave heading {beta_deg}° is outside the database headings {lo}°…{hi}°"),
        ))
    }

    /// Excitation X(ω, β) per unit amplitude (complex, module phase convention); zero outside
    /// the frequency range of the database.
    pub fn excitation_at(
        &self,
        omega: f64,
        beta_deg: f64,
    ) -> Result<[Complex<f64>; 6], HydroError> {
        let (h0, h1, wh) = self.heading_weights(beta_deg)?;
        let n = self.omega.len();
        let mut out = [Complex::new(0.0, 0.0); 6];
        if omega < self.omega[0] * (1.0 - 1e-12) || omega > self.omega[n - 1] * (1.0 + 1e-12) {
            return Ok(out);
        }
        let (i, j, w) = interp_weights(&self.omega, omega);
        for (d, o) in out.iter_mut().enumerate() {
            let a = self.excitation[h0][i][d] * (1.0 - w) + self.excitation[h0][j][d] * w;
            let b = self.excitation[h1][i][d] * (1.0 - w) + self.excitation[h1][j][d] * w;
            *o = a * (1.0 - wh) + b * wh;
        }
        Ok(out)
    }

    /// Mean drift (Fx, Fy, Mz) per unit amplitude squared at (ω, β); zeros when the database
    /// has no drift data or ω is outside its range.
    pub fn drift_at(&self, omega: f64, beta_deg: f64) -> Result<[f64; 3], HydroError> {
        let Some(drift) = &self.drift else {
            return Ok([0.0; 3]);
        };
        let (h0, h1, wh) = self.heading_weights(beta_deg)?;
        let n = self.omega.len();
        if omega < self.omega[0] * (1.0 - 1e-12) || omega > self.omega[n - 1] * (1.0 + 1e-12) {
            return Ok([0.0; 3]);
        }
        let (i, j, w) = interp_weights(&self.omega, omega);
        let mut out = [0.0; 3];
        for (d, o) in out.iter_mut().enumerate() {
            let a = drift[h0][i][d] * (1.0 - w) + drift[h0][j][d] * w;
            let b = drift[h1][i][d] * (1.0 - w) + drift[h1][j][d] * w;
            *o = a * (1.0 - wh) + b * wh;
        }
        Ok(out)
    }

    /// A∞: the value given by the source, else Ogilvie's relation
    /// `A∞ = A(ω) + (1/ω) ∫ K(t) sin ωt dt` averaged over the database frequencies
    /// 0.3 rad/s ≤ ω ≤ 0.7 ω_max (hydro-model.md §1.1 method 2, §2.3 "mean ω ≥ 0.3"; the top 30 %
    /// of the band is left out: coarse-mesh and lid artefacts there), kernel 120 s at 0.1 s.
    pub fn added_mass_infinite(&self) -> Matrix6<f64> {
        self.added_mass_inf
            .unwrap_or_else(|| self.added_mass_ogilvie())
    }

    /// Ogilvie's A∞ estimate (see [`Self::added_mass_infinite`]), whatever the source provided.
    pub fn added_mass_ogilvie(&self) -> Matrix6<f64> {
        let k = RetardationKernel::from_db(self, 0.1, 120.0);
        let n = self.omega.len();
        let mut acc = Matrix6::zeros();
        let mut count = 0.0;
        let first = self
            .omega
            .iter()
            .position(|&w| w >= 0.3)
            .unwrap_or(0)
            .min(n - 1);
        let wtop = 0.7 * self.omega[n - 1];
        for idx in first..n {
            if self.omega[idx] > wtop && count > 0.0 {
                break;
            }
            let w = self.omega[idx];
            let mut s = Matrix6::zeros();
            for (m, km) in k.samples.iter().enumerate() {
                let t = m as f64 * k.dt;
                let wt = if m == 0 || m + 1 == k.samples.len() {
                    0.5
                } else {
                    1.0
                };
                s += km * ((w * t).sin() * wt * k.dt);
            }
            acc += self.added_mass[idx] + s / w;
            count += 1.0;
        }
        acc / count
    }

    /// The same database referred to another reference point `p` (body axes, m): rigid-body
    /// transformation `A' = Tᵀ A T`, `B' = Tᵀ B T`, `X' = Tᵀ X` with `T = [[I, −[r]×], [0, I]]`,
    /// `r = old − new`; mean drift Mz' = Mz − (r × F)_z. The hydrostatic stiffness is kept as
    /// is (its gravity part depends on the COG, not only on the reference point).
    pub fn shifted_reference(&self, p: Vector3<f64>) -> HydroDb {
        let r = self.reference_point - p;
        let mut t = Matrix6::identity();
        let rx = nalgebra::Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
        t.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx));
        let tt = t.transpose();
        let mut out = self.clone();
        for m in out
            .added_mass
            .iter_mut()
            .chain(out.damping.iter_mut())
            .chain(out.added_mass_inf.iter_mut())
        {
            *m = tt * *m * t;
        }
        for x in out.excitation.iter_mut().flatten() {
            let v = nalgebra::Vector6::from_iterator(x.iter().copied());
            let tc = tt.map(|e| Complex::new(e, 0.0));
            let y = tc * v;
            for d in 0..6 {
                x[d] = y[d];
            }
        }
        if let Some(d) = out.drift.as_mut() {
            for f in d.iter_mut().flatten() {
                // moment about the new point: M_p = M_o + (o − p) × F, z component
                f[2] += r.x * f[1] - r.y * f[0];
            }
        }
        out.reference_point = p;
        out
    }

    /// Checks shapes and finiteness; used by the readers.
    pub(crate) fn validate(&self) -> Result<(), HydroError> {
        let err = |m: String| Err(HydroError::new(&self.source, 0, m));
        if self.omega.is_empty() {
            return err("no wave frequencies".into());
        }
        if self.omega.windows(2).any(|w| w[1] <= w[0]) || self.omega[0] <= 0.0 {
            return err("frequencies must be positive and strictly increasing".into());
        }
        if self.headings.is_empty() || self.headings.windows(2).any(|w| w[1] <= w[0]) {
            return err("headings must be non-empty and strictly increasing".into());
        }
        if self.added_mass.len() != self.omega.len() || self.damping.len() != self.omega.len() {
            return err("added mass/damping missing for some frequencies".into());
        }
        if self.excitation.len() != self.headings.len()
            || self.excitation.iter().any(|e| e.len() != self.omega.len())
        {
            return err("excitation missing for some (heading, frequency) pairs".into());
        }
        if let Some(d) = &self.drift
            && (d.len() != self.headings.len() || d.iter().any(|e| e.len() != self.omega.len()))
        {
            return err("mean drift missing for some (heading, frequency) pairs".into());
        }
        let finite = self
            .added_mass
            .iter()
            .chain(&self.damping)
            .all(|m| m.iter().all(|v| v.is_finite()))
            && self.stiffness.iter().all(|v| v.is_finite())
            && self
                .excitation
                .iter()
                .flatten()
                .flatten()
                .all(|c| c.re.is_finite() && c.im.is_finite());
        if !finite {
            return err("non-finite coefficient".into());
        }
        Ok(())
    }
}
