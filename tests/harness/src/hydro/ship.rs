//! Rigid-body model of the ship: mass matrix about the COG, hydrostatic stiffness with the
//! tuned GM, viscous roll damping, frequency-domain natural periods and RAOs.

use super::{HydroDb, HydroError};
use nalgebra::{Complex, Matrix6, Vector3};

/// Displacement of the loaded LNG carrier (kg): 146,871.2 t, seed paper Table 1.
pub const LNG_MASS: f64 = 1.468712e8;
/// Roll period of the loaded LNG carrier (s), seed paper Table 1.
pub const LNG_ROLL_PERIOD: f64 = 14.92;
/// Beam (m), seed paper Table 1.
pub const LNG_BEAM: f64 = 50.0;
/// Draft (m), seed paper Table 1 (depth D = 27 m, draft T = 12 m).
pub const LNG_DRAFT: f64 = 12.0;
/// Length between perpendiculars (m), seed paper Table 1.
pub const LNG_LPP: f64 = 290.0;
/// Default viscous roll damping, fraction of critical (hydro-model.md §2.1: 3–8 %, 5 % used).
pub const DEFAULT_ROLL_DAMPING: f64 = 0.05;

/// Index of a DOF with no hydrostatic restoring (|C_ii| below this fraction of the largest
/// translational/rotational diagonal term is treated as free).
const FREE_TOL: f64 = 1e-9;

/// Inputs of [`ShipModel::new`].
#[derive(Debug, Clone, Copy)]
pub struct ShipParams {
    /// Mass (kg).
    pub mass: f64,
    /// Dry radii of gyration about the COG, (k_xx, k_yy, k_zz) (m).
    pub radii_of_gyration: Vector3<f64>,
    /// Target undamped roll period (s) used to tune GM; ignored when `gm` is set. With neither,
    /// the database's C44 is kept and GM = C44 / (Δ g).
    pub roll_period: Option<f64>,
    /// Transverse metacentric height GM (m); `None` = tune it to `roll_period`.
    pub gm: Option<f64>,
    /// Viscous roll damping, fraction of critical (e.g. 0.05).
    pub roll_damping_fraction: f64,
}

impl ShipParams {
    /// The seed paper's loaded LNG carrier: Δ = 146,871.2 t and T_roll = 14.92 s (Table 1);
    /// k_xx = 0.35 B = 17.5 m, k_yy = k_zz = 0.25 LPP = 72.5 m (hydro-model.md §2.1: tune GM
    /// rather than push k_xx below 0.28 B); 5 % critical viscous roll damping.
    pub fn lng() -> Self {
        Self {
            mass: LNG_MASS,
            radii_of_gyration: Vector3::new(0.35 * LNG_BEAM, 0.25 * LNG_LPP, 0.25 * LNG_LPP),
            roll_period: Some(LNG_ROLL_PERIOD),
            gm: None,
            roll_damping_fraction: DEFAULT_ROLL_DAMPING,
        }
    }
}

/// The ship as the time-domain solver sees it (body axes at the COG, which is the database's
/// reference point).
#[derive(Debug, Clone)]
pub struct ShipModel {
    /// Mass (kg).
    pub mass: f64,
    /// Dry radii of gyration (k_xx, k_yy, k_zz) about the COG (m).
    pub radii_of_gyration: Vector3<f64>,
    /// Transverse metacentric height used for C44 = Δ·g·GM (m).
    pub gm: f64,
    /// Viscous roll damping, fraction of critical.
    pub roll_damping_fraction: f64,
    /// COG in body axes relative to midship on the waterline (m) (= the database reference point).
    pub cog: Vector3<f64>,
    /// Rigid-body mass matrix about the COG (kg, kg·m²).
    pub mass_matrix: Matrix6<f64>,
    /// Hydrostatic stiffness (database C with C44 replaced by Δ·g·GM) (N/m, N·m/rad).
    pub stiffness: Matrix6<f64>,
    /// Linear viscous damping (only B44, N·m·s/rad).
    pub viscous_damping: Matrix6<f64>,
}

/// Frequency-domain characteristics of one restoring mode.
#[derive(Debug, Clone, Copy)]
pub struct ModeEstimate {
    /// Undamped natural period (s), from ω² = C_jj / I_eff(ω).
    pub period: f64,
    /// Effective inertia at the natural frequency (free DOFs eliminated) (kg or kg·m²).
    pub inertia: f64,
    /// Damping ratio at the natural frequency (radiation + viscous).
    pub damping_ratio: f64,
    /// Damped period 2π/(ω_n √(1−ζ²)) (s).
    pub damped_period: f64,
}

impl ShipModel {
    /// Builds the model against `db`: mass matrix, C44 = Δ·g·GM with GM given or tuned so
    /// the undamped roll period equals `params.roll_period`, and B44 viscous =
    /// 2ζ·√(C44·I_eff).
    pub fn new(db: &HydroDb, params: &ShipParams) -> Result<ShipModel, HydroError> {
        let k = params.radii_of_gyration;
        let m = params.mass;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(m)
            || !k.iter().all(|v| positive(*v))
            || !(positive(params.roll_damping_fraction) || params.roll_damping_fraction == 0.0)
        {
            return Err(HydroError::new(
                &db.source,
                0,
                "ship mass, radii of gyration and roll damping must be positive",
            ));
        }
        let mass_matrix = Matrix6::from_diagonal(&nalgebra::Vector6::new(
            m,
            m,
            m,
            m * k.x * k.x,
            m * k.y * k.y,
            m * k.z * k.z,
        ));
        let mut model = ShipModel {
            mass: m,
            radii_of_gyration: k,
            gm: 0.0,
            roll_damping_fraction: params.roll_damping_fraction,
            cog: db.reference_point,
            mass_matrix,
            stiffness: db.stiffness,
            viscous_damping: Matrix6::zeros(),
        };
        let gm = match (params.gm, params.roll_period) {
            (Some(gm), _) => gm,
            (None, Some(t)) => {
                let w = 2.0 * std::f64::consts::PI / t;
                let (i_eff, _) = model.effective_impedance(db, 3, w);
                w * w * i_eff / (m * db.g)
            }
            // Neither: keep the database's C44 (an AQWA `HYDSTIFFNESS` as written).
            (None, None) => db.stiffness[(3, 3)] / (m * db.g),
        };
        if gm.is_nan() || gm <= 0.0 {
            return Err(HydroError::new(
                &db.source,
                0,
                format!("GM {gm} m is not positive"),
            ));
        }
        model.gm = gm;
        if params.gm.is_some() || params.roll_period.is_some() {
            model.stiffness[(3, 3)] = m * db.g * gm;
        }
        let roll = model.mode(db, 3);
        model.viscous_damping[(3, 3)] =
            2.0 * params.roll_damping_fraction * (model.stiffness[(3, 3)] * roll.inertia).sqrt();
        Ok(model)
    }

    /// The seed paper's LNG carrier on `db` ([`ShipParams::lng`]).
    pub fn lng_default(db: &HydroDb) -> Result<ShipModel, HydroError> {
        Self::new(db, &ShipParams::lng())
    }

    /// Effective (inertia, damping) of restoring DOF `j` at ω with the DOFs that have no
    /// hydrostatic restoring eliminated (Schur complement of the complex impedance
    /// −ω²(M+A) + iω(B+B_visc)); coupling to the other restoring DOFs is neglected.
    pub fn effective_impedance(&self, db: &HydroDb, j: usize, omega: f64) -> (f64, f64) {
        self.effective_impedance_with(&db.added_mass_at(omega), &db.damping_at(omega), j, omega)
    }

    /// [`Self::effective_impedance`] with given added mass `a` and radiation damping `b` at ω.
    pub fn effective_impedance_with(
        &self,
        a: &Matrix6<f64>,
        b: &Matrix6<f64>,
        j: usize,
        omega: f64,
    ) -> (f64, f64) {
        let b = b + self.viscous_damping;
        let z = |r: usize, c: usize| {
            Complex::new(
                -omega * omega * (self.mass_matrix[(r, c)] + a[(r, c)]),
                omega * b[(r, c)],
            )
        };
        let cmax = (0..6)
            .map(|i| self.stiffness[(i, i)].abs())
            .fold(0.0, f64::max);
        let free: Vec<usize> = (0..6)
            .filter(|&i| i != j && self.stiffness[(i, i)].abs() <= FREE_TOL * cmax)
            .collect();
        let mut zeff = z(j, j);
        if !free.is_empty() {
            let n = free.len();
            let zff = nalgebra::DMatrix::from_fn(n, n, |r, c| z(free[r], free[c]));
            let zfj = nalgebra::DVector::from_fn(n, |r, _| z(free[r], j));
            let zjf = nalgebra::RowDVector::from_fn(n, |_, c| z(j, free[c]));
            if let Some(sol) = zff.lu().solve(&zfj) {
                zeff -= (zjf * sol)[(0, 0)];
            }
        }
        (-zeff.re / (omega * omega), zeff.im / omega)
    }

    /// Natural period, effective inertia and damping ratio of restoring DOF `j`
    /// (2 heave, 3 roll, 4 pitch), iterating ω = √(C_jj / I_eff(ω)).
    pub fn mode(&self, db: &HydroDb, j: usize) -> ModeEstimate {
        let c = self.stiffness[(j, j)];
        let mut w = (c / (self.mass_matrix[(j, j)] + db.added_mass_at(0.5)[(j, j)])).sqrt();
        for _ in 0..100 {
            let (i_eff, _) = self.effective_impedance(db, j, w);
            let wn = (c / i_eff).sqrt();
            if (wn - w).abs() < 1e-12 * w {
                w = wn;
                break;
            }
            w = 0.5 * (w + wn);
        }
        let (i_eff, b_eff) = self.effective_impedance(db, j, w);
        let zeta = b_eff / (2.0 * i_eff * w);
        let two_pi = 2.0 * std::f64::consts::PI;
        ModeEstimate {
            period: two_pi / w,
            inertia: i_eff,
            damping_ratio: zeta,
            damped_period: two_pi / (w * (1.0 - zeta * zeta).max(1e-12).sqrt()),
        }
    }

    /// Frequency-domain free-decay oracle of restoring DOF `j` released from `x0` at rest:
    /// `x(t) = x0 (1 − C_jj s(t))` with the step response `s(t) = (2/π) ∫ Re H(ω) sin(ωt)/ω dω`
    /// of `H = 1/(−ω² I_eff(ω) + iω B_eff(ω) + C_jj)` (free DOFs eliminated as in
    /// [`Self::effective_impedance`]). The database A(ω), B(ω) are used from its first frequency
    /// up to 85 % of the band (below the kernel taper); outside, where the database has no
    /// data, the values implied by the time-domain model: below the band
    /// `A = a_inf − (1/ω)∫K sin ωt dt`, `B = ∫K cos ωt dt` from `kernel`, above it `a_inf`, B = 0.
    pub fn decay_response(
        &self,
        db: &HydroDb,
        j: usize,
        a_inf: &Matrix6<f64>,
        kernel: &super::RetardationKernel,
        x0: f64,
        times: &[f64],
    ) -> Vec<f64> {
        let c = self.stiffness[(j, j)];
        let (lo, cut) = (db.omega[0], 0.85 * db.omega[db.omega.len() - 1]);
        let dw = 5e-4;
        let n = (8.0 / dw) as usize;
        let nk = kernel.samples.len();
        let weights: Vec<(f64, f64)> = (0..n)
            .map(|q| {
                let w = (q as f64 + 0.5) * dw;
                let (i_eff, b_eff) = if w < lo {
                    let (mut sa, mut cb) = (Matrix6::zeros(), Matrix6::zeros());
                    for (m, km) in kernel.samples.iter().enumerate() {
                        let wt = if m == 0 || m + 1 == nk { 0.5 } else { 1.0 } * kernel.dt;
                        let (sn, cs) = (w * m as f64 * kernel.dt).sin_cos();
                        sa += km * (sn * wt);
                        cb += km * (cs * wt);
                    }
                    self.effective_impedance_with(&(a_inf - sa / w), &cb, j, w)
                } else if w <= cut {
                    self.effective_impedance(db, j, w)
                } else {
                    self.effective_impedance_with(a_inf, &Matrix6::zeros(), j, w)
                };
                let h = Complex::new(c - w * w * i_eff, w * b_eff).inv();
                (w, h.re / w * dw)
            })
            .collect();
        times
            .iter()
            .map(|&t| {
                let s: f64 = weights.iter().map(|(w, h)| h * (w * t).sin()).sum::<f64>() * 2.0
                    / std::f64::consts::PI;
                x0 * (1.0 - c * s)
            })
            .collect()
    }

    /// Frequency-domain motion RAO at ω for waves of heading `beta_deg`, per unit amplitude
    /// (m/m, rad/m), phase convention of [`super::HydroDb`]: solves
    /// `[−ω²(M+A) + iω(B+B_visc) + C + C_extra] ξ = X`.
    pub fn rao(
        &self,
        db: &HydroDb,
        omega: f64,
        beta_deg: f64,
        extra_stiffness: &Matrix6<f64>,
    ) -> Result<[Complex<f64>; 6], HydroError> {
        let a = db.added_mass_at(omega);
        let b = db.damping_at(omega) + self.viscous_damping;
        let c = self.stiffness + extra_stiffness;
        let h = Matrix6::from_fn(|r, q| {
            Complex::new(
                -omega * omega * (self.mass_matrix[(r, q)] + a[(r, q)]) + c[(r, q)],
                omega * b[(r, q)],
            )
        });
        let x = db.excitation_at(omega, beta_deg)?;
        let rhs = nalgebra::Vector6::from_iterator(x);
        let sol = h.lu().solve(&rhs).ok_or_else(|| {
            HydroError::new(&db.source, 0, format!("singular impedance at ω = {omega}"))
        })?;
        Ok([sol[0], sol[1], sol[2], sol[3], sol[4], sol[5]])
    }
}
