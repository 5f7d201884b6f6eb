//! Conventional mooring: HMPE lines, SUC2500H cell fenders, and the weak restraint of the `free` mode.
//!
//! Sources: `../shared/specs/hydro-model.md` §3.1 (lines), §3.2 (the "3:3:2:2" layout), §3.3 (fenders);
//! kinematics and frames from `../shared/specs/aqwa-user-force.md` §3: a point fixed on the ship is
//! `x_FRA = POS(1:3) + R·(x_def − COG_def)` with `R = Rz(rz)·Ry(ry)·Rx(rx)`, its velocity
//! `v = VEL(1:3) + ω × (R·(x_def − COG_def))`, and loads are returned as force and moment about the COG
//! in FRA.
//!
//! Axes of the default berth (hydro-model.md §3.2): x forward, y to port = toward the quay (port side to
//! the quay, seed paper §4.2), z up from the still-water level.

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Rotation matrix of AQWA's finite Euler angles (rad): `R = Rz(rz)·Ry(ry)·Rx(rx)`, columns = the
/// body (LSA) axes in FRA: the plugin's own, so the harness and the plugin place body points
/// with one function.
pub use user_force64::mooring::math::rotation;

/// The ship's pose and velocity at one instant, ready to place body points.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// COG position in FRA (m).
    pub cog: Vector3<f64>,
    /// Body-to-FRA rotation.
    pub rot: Matrix3<f64>,
    /// COG velocity in FRA (m/s).
    pub vel: Vector3<f64>,
    /// Angular velocity in FRA (rad/s).
    pub omega: Vector3<f64>,
}

impl Kinematics {
    /// From AQWA's POSITION (COG in FRA, finite Euler angles) and VELOCITY (FRA, ω in rad/s).
    pub fn new(position: &Vector6<f64>, velocity: &Vector6<f64>) -> Self {
        Self {
            cog: Vector3::new(position[0], position[1], position[2]),
            rot: rotation(position[3], position[4], position[5]),
            vel: Vector3::new(velocity[0], velocity[1], velocity[2]),
            omega: Vector3::new(velocity[3], velocity[4], velocity[5]),
        }
    }

    /// A body point given relative to the COG in body axes: (FRA position, FRA velocity, arm from the
    /// COG in FRA), all m or m/s.
    pub fn point(&self, r_body: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let arm = self.rot * r_body;
        (self.cog + arm, self.vel + self.omega.cross(&arm), arm)
    }
}

/// Force `f` (N, FRA) applied at `arm` (m from the COG, FRA) as force + moment about the COG.
pub fn wrench(arm: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
    let m = arm.cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Error in a mooring definition.
#[derive(Debug, Clone, PartialEq)]
pub struct MooringError(pub String);

impl std::fmt::Display for MooringError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "mooring definition: {}", self.0)
    }
}

impl std::error::Error for MooringError {}

/// One mooring line as given in CASE.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Label, e.g. `"head-1"`.
    pub name: String,
    /// Group, e.g. `"head"`, `"breast-fwd"`, `"spring-fwd"`.
    #[serde(default)]
    pub group: String,
    /// Fairlead on the ship, definition axes (m): x forward, y to port, z up from the waterline.
    pub fairlead: [f64; 3],
    /// Bollard / quick-release hook on the quay or dolphin, FRA (m); fixed.
    pub bollard: [f64; 3],
    /// Minimum breaking load (N). Default 1.2 MN: HMPE 40–48 mm, 1.0–1.4 MN (hydro-model.md §3.1).
    #[serde(default = "default_mbl")]
    pub mbl: f64,
    /// Tension at the definition position (N). Default 8 % MBL (5–10 % usual, hydro-model.md §3.1).
    #[serde(default)]
    pub pretension: Option<f64>,
    /// Linear coefficient of T/MBL = c1·ε + c2·ε² (default [`HMPE_C1`]).
    #[serde(default = "default_c1")]
    pub c1: f64,
    /// Quadratic coefficient of T/MBL = c1·ε + c2·ε² (default [`HMPE_C2`]).
    #[serde(default = "default_c2")]
    pub c2: f64,
    /// A synthetic tail in series between the line and the bollard; `null` = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail: Option<TailSpec>,
}

/// A mooring tail: a short synthetic rope in series with the line, at the bollard end, with its
/// own load–elongation law `T/MBL_tail = c1·ε + c2·ε²`. Every key is optional: `{}` is the
/// default nylon tail of OCIMF MEG4 ([`NYLON_TAIL_LENGTH`], [`NYLON_TAIL_MBL_FACTOR`],
/// [`NYLON_TAIL_C1`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TailSpec {
    /// Unstretched length (m).
    #[serde(default = "default_tail_length")]
    pub length: f64,
    /// Minimum breaking load (N); `null` = [`NYLON_TAIL_MBL_FACTOR`] × the line's MBL.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mbl: Option<f64>,
    /// Linear coefficient of T/MBL_tail = c1·ε + c2·ε².
    #[serde(default = "default_tail_c1")]
    pub c1: f64,
    /// Quadratic coefficient of T/MBL_tail = c1·ε + c2·ε².
    #[serde(default)]
    pub c2: f64,
}

impl Default for TailSpec {
    fn default() -> Self {
        Self {
            length: NYLON_TAIL_LENGTH,
            mbl: None,
            c1: NYLON_TAIL_C1,
            c2: 0.0,
        }
    }
}

/// Nylon tail length (m): OCIMF *Mooring Equipment Guidelines*, 4th ed. (MEG4, 2018), which limits
/// tails to 11 m.
pub const NYLON_TAIL_LENGTH: f64 = 11.0;
/// Tail MBL over line MBL: MEG4 §6.5.1 asks polyamide (nylon) tails for 137 % of the line's MBL
/// (125 % for synthetic tails, raised for nylon's 10–15 % strength loss when wet).
pub const NYLON_TAIL_MBL_FACTOR: f64 = 1.37;
/// Nylon tail load–elongation T/MBL = ε/0.25, linear to break at ε = 25 %: the maximum elongation
/// of new nylon rope before failure (New England Ropes tests reported by Practical Sailor, 2007).
/// With a 1.2 MN line: EA = 1.644 MN / 0.25 = 6.6 MN, and an 11 m tail alone 0.6 MN/m.
pub const NYLON_TAIL_C1: f64 = 4.0;

fn default_tail_length() -> f64 {
    NYLON_TAIL_LENGTH
}
fn default_tail_c1() -> f64 {
    NYLON_TAIL_C1
}

/// Strain ε ≥ 0 at which `T/MBL = c1·ε + c2·ε²` equals `tau ≥ 0` (the positive root).
fn strain_at(tau: f64, c1: f64, c2: f64) -> f64 {
    if c2 > 0.0 {
        (-c1 + (c1 * c1 + 4.0 * c2 * tau).sqrt()) / (2.0 * c2)
    } else {
        tau / c1
    }
}

/// A tail as the line evaluates it: its law and unstretched length.
#[derive(Debug, Clone, Copy)]
struct Tail {
    mbl: f64,
    c1: f64,
    c2: f64,
    unstretched: f64,
}

impl Tail {
    /// Builds the tail of a line of breaking load `line_mbl` (N).
    fn new(spec: &TailSpec, line_mbl: f64, name: &str) -> Result<Self, MooringError> {
        let mbl = spec.mbl.unwrap_or(NYLON_TAIL_MBL_FACTOR * line_mbl);
        let bad = |m: &str| Err(MooringError(format!("line {name:?}: tail {m}")));
        if !(mbl > 0.0 && mbl.is_finite()) {
            return bad("mbl must be > 0");
        }
        if !(spec.length > 0.0 && spec.length.is_finite()) {
            return bad("length must be > 0 m");
        }
        if !(spec.c1 >= 0.0 && spec.c2 >= 0.0 && spec.c1 + spec.c2 > 0.0) {
            return bad("c1, c2 must be ≥ 0 and not both 0");
        }
        Ok(Self {
            mbl,
            c1: spec.c1,
            c2: spec.c2,
            unstretched: spec.length,
        })
    }

    /// Stretch (m) at tension `t` (N).
    fn stretch(&self, t: f64) -> f64 {
        self.stretch_and_compliance(t).0
    }

    /// Stretch (m) and its derivative d(stretch)/dT (m/N) at tension `t` (N), from one strain.
    fn stretch_and_compliance(&self, t: f64) -> (f64, f64) {
        let eps = strain_at(t / self.mbl, self.c1, self.c2);
        (
            self.unstretched * eps,
            self.unstretched / (self.mbl * (self.c1 + 2.0 * self.c2 * eps)),
        )
    }
}

/// HMPE default load–elongation fit T/MBL = c1 ε + c2 ε² through T/MBL = 0.5 at ε = 2 % and 1.0 at
/// ε = 3.5 % (hydro-model.md §3.1): c1 = 25 − 0.02·c2, c2 = 0.125 / 0.000525.
pub const HMPE_C2: f64 = 0.125 / 0.000525;
/// See [`HMPE_C2`].
pub const HMPE_C1: f64 = 25.0 - 0.02 * HMPE_C2;
/// Default HMPE MBL (N): mid-range of 1.0–1.4 MN (hydro-model.md §3.1).
pub const HMPE_MBL: f64 = 1.2e6;
/// Default pretension as a fraction of MBL (hydro-model.md §3.1: 5–10 %).
pub const PRETENSION_FRACTION: f64 = 0.08;

fn default_mbl() -> f64 {
    HMPE_MBL
}
fn default_c1() -> f64 {
    HMPE_C1
}
fn default_c2() -> f64 {
    HMPE_C2
}

/// A tension-only line with a nonlinear load–elongation curve, ready to evaluate.
#[derive(Debug, Clone)]
pub struct MooringLine {
    /// The definition.
    pub spec: LineSpec,
    r_body: Vector3<f64>,
    bollard: Vector3<f64>,
    /// Unstretched length (m) of the line without its tail, chosen so that the tension at the
    /// definition position is the pretension.
    pub unstretched: f64,
    tail: Option<Tail>,
}

impl MooringLine {
    /// Builds the line for a ship whose COG is `cog_def` (definition axes) and which starts at its
    /// definition position.
    pub fn new(spec: &LineSpec, cog_def: &Vector3<f64>) -> Result<Self, MooringError> {
        let bad = |m: &str| Err(MooringError(format!("line {:?}: {m}", spec.name)));
        if !(spec.mbl > 0.0 && spec.mbl.is_finite()) {
            return bad("mbl must be > 0");
        }
        if !(spec.c1 >= 0.0 && spec.c2 >= 0.0 && spec.c1 + spec.c2 > 0.0) {
            return bad("c1, c2 must be ≥ 0 and not both 0");
        }
        let pre = spec.pretension.unwrap_or(PRETENSION_FRACTION * spec.mbl);
        if !(0.0..spec.mbl).contains(&pre) {
            return bad("pretension must be in [0, MBL)");
        }
        let fair = Vector3::from(spec.fairlead);
        let bollard = Vector3::from(spec.bollard);
        let l_init = (fair - bollard).norm();
        if l_init.is_nan() || l_init <= 0.1 {
            return bad("fairlead and bollard coincide");
        }
        // Strain at pretension: c2 ε² + c1 ε − T0/MBL = 0 (positive root).
        let eps0 = strain_at(pre / spec.mbl, spec.c1, spec.c2);
        let tail = spec
            .tail
            .as_ref()
            .map(|t| Tail::new(t, spec.mbl, &spec.name))
            .transpose()?;
        // The tail takes its stretched length at the pretension; the line the rest.
        let line_init = l_init - tail.map_or(0.0, |t| t.unstretched + t.stretch(pre));
        if line_init <= 0.1 {
            return bad("the tail is longer than the fairlead–bollard distance");
        }
        Ok(Self {
            spec: spec.clone(),
            r_body: fair - cog_def,
            bollard,
            unstretched: line_init / (1.0 + eps0),
            tail,
        })
    }

    /// Tension (N) at stretched length `len` (m) of line and tail together: MBL·(c1 ε + c2 ε²)
    /// for ε > 0, else 0 (slack). With a tail, the one tension T at which the two stretches add up
    /// to the total, `L·ε(T) + L_tail·ε_tail(T) = len − L − L_tail`, solved by Newton's method
    /// from T = 0 (the stretch is concave in T, so the iterates rise monotonically to the root).
    pub fn tension_at(&self, len: f64) -> f64 {
        let Some(tail) = &self.tail else {
            let eps = len / self.unstretched - 1.0;
            return if eps <= 0.0 {
                0.0
            } else {
                self.spec.mbl * (self.spec.c1 * eps + self.spec.c2 * eps * eps)
            };
        };
        let stretch = len - self.unstretched - tail.unstretched;
        if stretch <= 0.0 {
            return 0.0;
        }
        let (c1, c2, mbl) = (self.spec.c1, self.spec.c2, self.spec.mbl);
        let mut t = 0.0_f64;
        for _ in 0..60 {
            let eps = strain_at(t / mbl, c1, c2);
            let (tail_stretch, tail_compliance) = tail.stretch_and_compliance(t);
            let g = self.unstretched * eps + tail_stretch - stretch;
            let slope = self.unstretched / (mbl * (c1 + 2.0 * c2 * eps)) + tail_compliance;
            let next = t - g / slope;
            if (next - t).abs() <= 1e-12 * mbl {
                return next;
            }
            t = next;
        }
        t
    }

    /// Load on the ship (about the COG, FRA) and the tension (N).
    pub fn evaluate(&self, k: &Kinematics) -> (Vector6<f64>, f64) {
        let (p, _, arm) = k.point(&self.r_body);
        let d = self.bollard - p;
        let len = d.norm();
        let t = self.tension_at(len);
        if t == 0.0 {
            return (Vector6::zeros(), 0.0);
        }
        (wrench(&arm, &(d * (t / len))), t)
    }
}

/// Reaction curve of a cell fender, R/R_r against δ/H in %: the "typical cell-fender shape" of
/// hydro-model.md §3.3 (rated at 52.5 % deflection, where R/R_r = 1.0).
pub const CELL_FENDER_CURVE: [[f64; 2]; 14] = [
    [0.0, 0.0],
    [5.0, 0.25],
    [10.0, 0.5],
    [15.0, 0.72],
    [20.0, 0.88],
    [25.0, 0.97],
    [30.0, 1.0],
    [35.0, 0.99],
    [40.0, 0.96],
    [45.0, 0.95],
    [50.0, 0.97],
    [52.5, 1.0],
    [55.0, 1.1],
    [57.5, 1.3],
];

/// A second fender curve for the sensitivity study: the cone-fender (SPC) performance table of the
/// ShibataFenderTeam catalogue (R/R_r = 0, 0.27, 0.48, 0.65, 0.79, 0.90, 0.97, 1.00, 0.99, 0.93,
/// 0.84, 0.73, 0.68, 0.76, 1.00, 1.32 at δ/H = 0, 5, …, 70, 72 %, rated at 72 %), its deflection
/// axis compressed by 52.5/72 so that it is rated at a cell fender's 52.5 % (hydro-model.md
/// §3.3). Against [`CELL_FENDER_CURVE`] it peaks earlier (R_r at 25.5 %) and buckles deeper (to
/// 0.68 R_r at 43.75 %).
pub const CONE_SHAPE_FENDER_CURVE: [[f64; 2]; 16] = {
    const D: [f64; 16] = [
        0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0,
        72.0,
    ];
    const R: [f64; 16] = [
        0.0, 0.27, 0.48, 0.65, 0.79, 0.90, 0.97, 1.00, 0.99, 0.93, 0.84, 0.73, 0.68, 0.76, 1.00,
        1.32,
    ];
    let mut c = [[0.0; 2]; 16];
    let mut i = 0;
    while i < 16 {
        c[i] = [D[i] * (RATED_DEFLECTION * 100.0 / 72.0), R[i]];
        i += 1;
    }
    c
};

/// Rated reaction of an SUC2500H (N): mid-range of 3.5–4.5 MN (hydro-model.md §3.3, not verified
/// against a manufacturer sheet).
pub const SUC2500H_RATED_REACTION: f64 = 4.0e6;
/// Height H of an SUC2500H (m).
pub const SUC2500H_HEIGHT: f64 = 2.5;
/// Panel friction coefficient, UHMW-PE face (hydro-model.md §3.3: μ ≈ 0.15–0.2).
pub const PANEL_FRICTION: f64 = 0.15;
/// Velocity scale (m/s) that regularises the friction sign: |F_t| reaches 71 % of μR at 1 cm/s.
pub const FRICTION_VELOCITY: f64 = 0.01;

/// One fender as given in CASE.json. It acts along −y (pushes the ship away from the quay).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FenderSpec {
    /// Label, e.g. `"F1"`.
    pub name: String,
    /// Contact point on the hull, definition axes (m).
    pub contact: [f64; 3],
    /// FRA y (m) of the uncompressed panel face. `null`: the hull contact y minus the equilibrium
    /// pre-compression (see [`MooringSystem::new`]).
    #[serde(default)]
    pub face_y: Option<f64>,
    /// Fender height H (m); default SUC2500H 2.5 m.
    #[serde(default = "default_fender_height")]
    pub height: f64,
    /// Rated reaction R_r (N); default [`SUC2500H_RATED_REACTION`].
    #[serde(default = "default_rated")]
    pub rated_reaction: f64,
    /// Reaction curve points `[δ/H %, R/R_r]`; default [`CELL_FENDER_CURVE`]. Beyond the last point the
    /// last segment's slope continues (bottoming out).
    #[serde(default = "default_curve")]
    pub curve: Vec<[f64; 2]>,
    /// Panel friction coefficient μ; default [`PANEL_FRICTION`].
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Linear damping while compressed (N·s/m); default 0 (hysteresis not modelled unless set).
    #[serde(default)]
    pub damping: f64,
}

fn default_fender_height() -> f64 {
    SUC2500H_HEIGHT
}
fn default_rated() -> f64 {
    SUC2500H_RATED_REACTION
}
fn default_curve() -> Vec<[f64; 2]> {
    CELL_FENDER_CURVE.to_vec()
}
fn default_friction() -> f64 {
    PANEL_FRICTION
}

/// Shape-preserving monotone cubic (Fritsch–Carlson / PCHIP) interpolant: C¹, no overshoot between
/// points, local extrema only at data points.
#[derive(Debug, Clone)]
pub struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    d: Vec<f64>,
}

impl Pchip {
    /// From strictly increasing `x` and values `y` (at least 2 points).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, MooringError> {
        let n = x.len();
        if n < 2 || y.len() != n {
            return Err(MooringError("a curve needs at least 2 points".into()));
        }
        if x.windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            || x.iter().chain(&y).any(|v| !v.is_finite())
        {
            return Err(MooringError(
                "curve x values must be finite and strictly increasing".into(),
            ));
        }
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let del: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
        let mut d = vec![0.0; n];
        if n == 2 {
            d[0] = del[0];
            d[1] = del[0];
        } else {
            for k in 1..n - 1 {
                if del[k - 1] * del[k] > 0.0 {
                    // Weighted harmonic mean (Fritsch & Butland 1984, as in MATLAB's pchip).
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    d[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
                }
            }
            let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
                let mut s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
                if s * d0 <= 0.0 {
                    s = 0.0;
                } else if d0 * d1 <= 0.0 && s.abs() > (3.0 * d0).abs() {
                    s = 3.0 * d0;
                }
                s
            };
            d[0] = end(h[0], h[1], del[0], del[1]);
            d[n - 1] = end(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
        }
        Ok(Self { x, y, d })
    }

    /// Value at `t`; outside the range, linear extension with the end slope of the last segment.
    pub fn eval(&self, t: f64) -> f64 {
        let n = self.x.len();
        if t <= self.x[0] {
            return self.y[0] + (t - self.x[0]) * self.d[0];
        }
        if t >= self.x[n - 1] {
            let slope = (self.y[n - 1] - self.y[n - 2]) / (self.x[n - 1] - self.x[n - 2]);
            return self.y[n - 1] + (t - self.x[n - 1]) * slope;
        }
        let k = self.x.partition_point(|&v| v <= t) - 1;
        let h = self.x[k + 1] - self.x[k];
        let s = (t - self.x[k]) / h;
        let (h00, h10) = (
            (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
            s * (1.0 - s) * (1.0 - s),
        );
        let (h01, h11) = (s * s * (3.0 - 2.0 * s), s * s * (s - 1.0));
        h00 * self.y[k] + h10 * h * self.d[k] + h01 * self.y[k + 1] + h11 * h * self.d[k + 1]
    }
}

/// A compression-only fender, ready to evaluate.
#[derive(Debug, Clone)]
pub struct Fender {
    /// The definition.
    pub spec: FenderSpec,
    r_body: Vector3<f64>,
    curve: Pchip,
    /// Static absorbed energy E(δ) = ∫₀^δ R dδ (J) at δ/H = 0, 0.1 %, 0.2 %, … (see [`ENERGY_STEP`]).
    energy: Vec<f64>,
    /// FRA y of the uncompressed face (m).
    pub face_y: f64,
}

/// Step of the fender energy table in δ/H (0.1 %); the table spans 0–80 % and continues linearly.
pub const ENERGY_STEP: f64 = 0.001;
/// Rated deflection of a cell fender, δ/H (hydro-model.md §3.3: rated at 52.5 %).
pub const RATED_DEFLECTION: f64 = 0.525;

/// What one fender does at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FenderState {
    /// Deflection δ (m), ≥ 0.
    pub deflection: f64,
    /// Normal reaction (N), ≥ 0.
    pub reaction: f64,
    /// Static absorbed energy at this deflection (J): ∫₀^δ R_static dδ.
    pub energy: f64,
}

impl Fender {
    /// Builds the fender; `face_y` overrides the spec's face position.
    pub fn new(
        spec: &FenderSpec,
        cog_def: &Vector3<f64>,
        face_y: Option<f64>,
    ) -> Result<Self, MooringError> {
        let bad = |m: &str| Err(MooringError(format!("fender {:?}: {m}", spec.name)));
        if !(spec.height > 0.0 && spec.rated_reaction > 0.0) {
            return bad("height and rated_reaction must be > 0");
        }
        if !(spec.friction >= 0.0 && spec.damping >= 0.0) {
            return bad("friction and damping must be ≥ 0");
        }
        let (x, y): (Vec<f64>, Vec<f64>) = spec.curve.iter().map(|p| (p[0], p[1])).unzip();
        let curve = Pchip::new(x, y)
            .map_err(|e| MooringError(format!("fender {:?}: {}", spec.name, e.0)))?;
        let mut f = Self {
            spec: spec.clone(),
            r_body: Vector3::from(spec.contact) - cog_def,
            curve,
            energy: Vec::new(),
            face_y: face_y.or(spec.face_y).unwrap_or(spec.contact[1]),
        };
        // Trapezoid on the 0.1 % grid with 8 sub-intervals per cell (the curve is C¹).
        let n = (0.8 / ENERGY_STEP).round() as usize;
        let dd = ENERGY_STEP * spec.height;
        let mut e = vec![0.0; n + 1];
        for k in 0..n {
            let mut cell = 0.0;
            for j in 0..8 {
                let (a, b) = (
                    (k as f64 + j as f64 / 8.0) * dd,
                    (k as f64 + (j + 1) as f64 / 8.0) * dd,
                );
                cell += 0.5 * (f.reaction_at(a) + f.reaction_at(b)) * (b - a);
            }
            e[k + 1] = e[k] + cell;
        }
        f.energy = e;
        Ok(f)
    }

    /// Static absorbed energy (J) at deflection δ (m); linear between table points, and beyond the
    /// table `E(end) + R(δ)·(δ − δ_end)`.
    pub fn energy_at(&self, deflection: f64) -> f64 {
        if deflection <= 0.0 {
            return 0.0;
        }
        let x = deflection / (ENERGY_STEP * self.spec.height);
        let n = self.energy.len() - 1;
        if x >= n as f64 {
            let end = n as f64 * ENERGY_STEP * self.spec.height;
            return self.energy[n] + self.reaction_at(deflection) * (deflection - end);
        }
        let k = x.floor() as usize;
        let w = x - k as f64;
        self.energy[k] * (1.0 - w) + self.energy[k + 1] * w
    }

    /// Rated energy E_r (J): the absorbed energy at the rated deflection (52.5 % of H).
    pub fn rated_energy(&self) -> f64 {
        self.energy_at(RATED_DEFLECTION * self.spec.height)
    }

    /// Static reaction (N) at deflection δ (m): R_r·f(100 δ/H); 0 for δ ≤ 0.
    pub fn reaction_at(&self, deflection: f64) -> f64 {
        if deflection <= 0.0 {
            0.0
        } else {
            (self.spec.rated_reaction * self.curve.eval(100.0 * deflection / self.spec.height))
                .max(0.0)
        }
    }

    /// Load on the ship (about the COG, FRA) and the fender state. Normal along −y; friction
    /// −μR·v_t/√(|v_t|² + v₀²) opposes the sliding velocity of the contact point (x and z).
    pub fn evaluate(&self, k: &Kinematics) -> (Vector6<f64>, FenderState) {
        let (p, v, arm) = k.point(&self.r_body);
        let delta = p.y - self.face_y;
        if delta <= 0.0 {
            return (Vector6::zeros(), FenderState::default());
        }
        let r = (self.reaction_at(delta) + self.spec.damping * v.y).max(0.0);
        let vt = Vector3::new(v.x, 0.0, v.z);
        let scale = (vt.norm_squared() + FRICTION_VELOCITY * FRICTION_VELOCITY).sqrt();
        let ft = vt * (-self.spec.friction * r / scale);
        let f = Vector3::new(ft.x, -r, ft.z);
        (
            wrench(&arm, &f),
            FenderState {
                deflection: delta,
                reaction: r,
                energy: self.energy_at(delta),
            },
        )
    }
}

/// The free-mode restraint as given in CASE.json: linear springs and dampers on surge, sway and yaw
/// about the definition position, sized by natural period — the "SVPD off" soft mooring of the seed
/// paper's model tests (§5), which only keeps slow drift bounded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestraintSpec {
    /// Natural period of surge, sway and yaw on the restraint (s). Default 200 s (issue #4).
    #[serde(default = "default_restraint_period")]
    pub period: f64,
    /// Damping as a fraction of critical. Default 0.05.
    #[serde(default = "default_restraint_damping")]
    pub damping_ratio: f64,
}

impl Default for RestraintSpec {
    fn default() -> Self {
        Self {
            period: default_restraint_period(),
            damping_ratio: default_restraint_damping(),
        }
    }
}

fn default_restraint_period() -> f64 {
    200.0
}
fn default_restraint_damping() -> f64 {
    0.05
}

/// The weak horizontal restraint, ready to evaluate.
#[derive(Debug, Clone)]
pub struct WeakRestraint {
    /// Stiffness for surge (N/m), sway (N/m), yaw (N·m/rad).
    pub stiffness: [f64; 3],
    /// Damping for surge (N·s/m), sway (N·s/m), yaw (N·m·s/rad).
    pub damping: [f64; 3],
    origin: Vector6<f64>,
}

impl WeakRestraint {
    /// `inertia` = rigid-body plus infinite-frequency added inertia of surge, sway, yaw (kg, kg, kg·m²);
    /// k = m·(2π/T)², c = 2ζ√(k m). `origin` = the definition position (POSITION at rest).
    pub fn new(
        spec: &RestraintSpec,
        inertia: [f64; 3],
        origin: Vector6<f64>,
    ) -> Result<Self, MooringError> {
        if !(spec.period > 0.0 && spec.damping_ratio >= 0.0) {
            return Err(MooringError(
                "restraint period must be > 0 and damping_ratio ≥ 0".into(),
            ));
        }
        let w = 2.0 * std::f64::consts::PI / spec.period;
        let stiffness = inertia.map(|m| m * w * w);
        let damping =
            std::array::from_fn(|i| 2.0 * spec.damping_ratio * (stiffness[i] * inertia[i]).sqrt());
        Ok(Self {
            stiffness,
            damping,
            origin,
        })
    }

    /// Load at the COG in FRA.
    pub fn evaluate(&self, position: &Vector6<f64>, velocity: &Vector6<f64>) -> Vector6<f64> {
        let mut f = Vector6::zeros();
        for (i, dof) in [0usize, 1, 5].into_iter().enumerate() {
            f[dof] = -self.stiffness[i] * (position[dof] - self.origin[dof])
                - self.damping[i] * velocity[dof];
        }
        f
    }
}

/// Lines, fenders and restraint of one mode, evaluated together.
#[derive(Debug, Clone, Default)]
pub struct MooringSystem {
    /// Mooring lines.
    pub lines: Vec<MooringLine>,
    /// Fenders.
    pub fenders: Vec<Fender>,
    /// Optional weak restraint (free mode).
    pub restraint: Option<WeakRestraint>,
}

/// Line tensions and fender states at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MooringState {
    /// Tension per line (N), in [`MooringSystem::lines`] order.
    pub tensions: Vec<f64>,
    /// State per fender, in [`MooringSystem::fenders`] order.
    pub fenders: Vec<FenderState>,
}

impl MooringSystem {
    /// Lines and fenders for a ship whose COG is `cog_def` (definition axes) and whose definition
    /// position is `origin`. Fenders with `face_y = null` are placed so that the definition position is
    /// the sway equilibrium: the quay-ward pull of all line pretensions is shared equally by those
    /// fenders as a pre-compression δ₀ (solved by bisection on the reaction curve).
    pub fn new(
        lines: &[LineSpec],
        fenders: &[FenderSpec],
        cog_def: &Vector3<f64>,
        origin: &Vector6<f64>,
    ) -> Result<Self, MooringError> {
        let lines: Vec<MooringLine> = lines
            .iter()
            .map(|s| MooringLine::new(s, cog_def))
            .collect::<Result<_, _>>()?;
        let k0 = Kinematics::new(origin, &Vector6::zeros());
        let pull: f64 = lines.iter().map(|l| l.evaluate(&k0).0[1]).sum();
        let auto: Vec<usize> = (0..fenders.len())
            .filter(|&i| fenders[i].face_y.is_none())
            .collect();
        let mut built = Vec::with_capacity(fenders.len());
        for (i, s) in fenders.iter().enumerate() {
            let mut f = Fender::new(s, cog_def, None)?;
            if auto.contains(&i) && pull > 0.0 {
                let target = pull / auto.len() as f64;
                let (mut lo, mut hi) = (0.0, 0.3 * s.height);
                if f.reaction_at(hi) < target {
                    return Err(MooringError(format!(
                        "fender {:?}: line pretension pull {pull:.0} N exceeds what the fenders carry \
                         at 30 % deflection",
                        s.name
                    )));
                }
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if f.reaction_at(mid) < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let (p, _, _) = k0.point(&f.r_body);
                f.face_y = p.y - 0.5 * (lo + hi);
            }
            built.push(f);
        }
        Ok(Self {
            lines,
            fenders: built,
            restraint: None,
        })
    }

    /// Total load at the COG in FRA (N, N·m).
    pub fn load(&self, position: &Vector6<f64>, velocity: &Vector6<f64>) -> Vector6<f64> {
        let k = Kinematics::new(position, velocity);
        let mut f = Vector6::zeros();
        for l in &self.lines {
            f += l.evaluate(&k).0;
        }
        for d in &self.fenders {
            f += d.evaluate(&k).0;
        }
        if let Some(r) = &self.restraint {
            f += r.evaluate(position, velocity);
        }
        f
    }

    /// Line tensions and fender states.
    pub fn state(&self, position: &Vector6<f64>, velocity: &Vector6<f64>) -> MooringState {
        let k = Kinematics::new(position, velocity);
        MooringState {
            tensions: self.lines.iter().map(|l| l.evaluate(&k).1).collect(),
            fenders: self.fenders.iter().map(|d| d.evaluate(&k).1).collect(),
        }
    }
}

/// The default layout. With the default [`LinePattern`] it is the 16-line reading of the seed
/// paper's "3:3:2:2" (hydro-model.md §3.2): 3 head, 3 forward breast, 2 forward spring, 2 aft
/// spring, 3 aft breast, 3 stern lines, coordinates spread evenly over the ranges of the table
/// there; another pattern puts its count of lines over the same ranges (one line: the middle).
/// Fairleads at deck level (z = depth − draft = 27 − 12 = 15 m, seed Table 1) on the port side
/// (y = +B/2 = +25 m); bollards at `quay_y` + the table's distance behind the fender line, at
/// `bollard_z` above still water. Every line gets `tail` when one is given.
pub fn default_lines(
    pattern: &LinePattern,
    tail: Option<&TailSpec>,
    quay_y: f64,
    bollard_z: f64,
) -> Vec<LineSpec> {
    /// (group, count, fairlead x range, bollard x range, bollard distance behind the fender line).
    type Group = (&'static str, usize, [f64; 2], [f64; 2], f64);
    let groups: [Group; 6] = [
        ("head", pattern.head, [135.0, 140.0], [185.0, 200.0], 40.0),
        (
            "breast-fwd",
            pattern.breast,
            [95.0, 110.0],
            [100.0, 115.0],
            45.0,
        ),
        (
            "spring-fwd",
            pattern.spring,
            [40.0, 50.0],
            [-10.0, -20.0],
            8.0,
        ),
        (
            "spring-aft",
            pattern.spring,
            [-40.0, -50.0],
            [10.0, 20.0],
            8.0,
        ),
        (
            "breast-aft",
            pattern.breast,
            [-95.0, -110.0],
            [-100.0, -115.0],
            45.0,
        ),
        (
            "stern",
            pattern.head,
            [-130.0, -138.0],
            [-180.0, -195.0],
            40.0,
        ),
    ];
    let mut out = Vec::new();
    for (group, n, fx, bx, by) in groups {
        for i in 0..n {
            // Spread evenly over the group's ranges; one line sits in the middle.
            let s = if n == 1 {
                0.5
            } else {
                i as f64 / (n - 1) as f64
            };
            out.push(LineSpec {
                name: format!("{group}-{}", i + 1),
                group: group.to_string(),
                fairlead: [fx[0] + s * (fx[1] - fx[0]), 25.0, 15.0],
                bollard: [bx[0] + s * (bx[1] - bx[0]), quay_y + by, bollard_z],
                mbl: HMPE_MBL,
                pretension: None,
                c1: HMPE_C1,
                c2: HMPE_C2,
                tail: tail.copied(),
            });
        }
    }
    out
}

/// How many lines the default layout ([`default_lines`]) puts in each group, per end of the
/// ship: `head` head lines forward and as many stern lines aft, `breast` breast lines at each
/// end, `spring` spring lines at each end. Default 3 : 3 : 2, the 16 lines of the seed paper's
/// "3:3:2:2"; 2 : 2 : 1 gives 10 lines and 4 : 4 : 2 gives 20.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinePattern {
    /// Head lines (and as many stern lines).
    pub head: usize,
    /// Breast lines at each end.
    pub breast: usize,
    /// Spring lines at each end.
    pub spring: usize,
}

impl Default for LinePattern {
    fn default() -> Self {
        Self {
            head: 3,
            breast: 3,
            spring: 2,
        }
    }
}

impl LinePattern {
    /// Total number of lines: 2 × (head + breast + spring).
    pub fn count(&self) -> usize {
        2 * (self.head + self.breast + self.spring)
    }

    /// Checks that every group has at least one line.
    pub fn validate(&self) -> Result<(), String> {
        if self.head == 0 || self.breast == 0 || self.spring == 0 {
            return Err(format!(
                "moorings.pattern {}:{}:{}: every group needs at least one line",
                self.head, self.breast, self.spring
            ));
        }
        Ok(())
    }
}

/// Four SUC2500H fenders on the port side at x = −90, −30, +30, +90 m, at the waterline (z = 0),
/// faces placed by the pretension equilibrium ([`MooringSystem::new`]). The fender positions are an
/// assumption (breasting dolphins inside the parallel body, hydro-model.md §3.2 keeps the layout
/// configurable).
pub fn default_fenders(curve: &[[f64; 2]]) -> Vec<FenderSpec> {
    [-90.0, -30.0, 30.0, 90.0]
        .iter()
        .enumerate()
        .map(|(i, &x)| FenderSpec {
            name: format!("F{}", i + 1),
            contact: [x, 25.0, 0.0],
            face_y: None,
            height: SUC2500H_HEIGHT,
            rated_reaction: SUC2500H_RATED_REACTION,
            curve: curve.to_vec(),
            friction: PANEL_FRICTION,
            damping: 0.0,
        })
        .collect()
}

impl crate::solver::ExternalForce for MooringSystem {
    fn load(
        &mut self,
        req: &crate::solver::ForceRequest,
    ) -> anyhow::Result<crate::solver::ExternalLoad> {
        Ok(crate::solver::ExternalLoad {
            force: MooringSystem::load(self, req.position, req.velocity),
            added_mass: nalgebra::Matrix6::zeros(),
        })
    }
}

/// Several external forces acting together: loads and added masses are summed; `start`/`finish` are
/// passed to each in order.
pub struct Combined(pub Vec<Box<dyn crate::solver::ExternalForce>>);

impl crate::solver::ExternalForce for Combined {
    fn start(
        &mut self,
        time: f64,
        timestep: f64,
        position: &Vector6<f64>,
        velocity: &Vector6<f64>,
        cog: &Vector3<f64>,
    ) -> anyhow::Result<()> {
        for f in &mut self.0 {
            f.start(time, timestep, position, velocity, cog)?;
        }
        Ok(())
    }

    fn load(
        &mut self,
        req: &crate::solver::ForceRequest,
    ) -> anyhow::Result<crate::solver::ExternalLoad> {
        let mut total = crate::solver::ExternalLoad::zero();
        for f in &mut self.0 {
            let l = f.load(req)?;
            total.force += l.force;
            total.added_mass += l.added_mass;
        }
        Ok(total)
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        for f in &mut self.0 {
            f.finish()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_angles_rotate_about_fixed_axes_rx_first() {
        use std::f64::consts::FRAC_PI_2;
        // RX = 90° then RZ = 90° (fixed axes): body z → −y (RX) → +x (RZ).
        let r = rotation(FRAC_PI_2, 0.0, FRAC_PI_2);
        let z = r * Vector3::z();
        assert!((z - Vector3::x()).norm() < 1e-12, "{z}");
        // Columns are the body axes in FRA: body x → +y under RZ = 90°.
        let r = rotation(0.0, 0.0, FRAC_PI_2);
        assert!((r.column(0) - Vector3::y()).norm() < 1e-12);
        // RY = 90°: body x → −z (right-handed about +y).
        let r = rotation(0.0, FRAC_PI_2, 0.0);
        assert!((r * Vector3::x() + Vector3::z()).norm() < 1e-12);
        // A point's velocity includes ω × arm.
        let mut v = Vector6::zeros();
        v[5] = 0.1;
        let k = Kinematics::new(&Vector6::zeros(), &v);
        let (_, vp, _) = k.point(&Vector3::new(100.0, 0.0, 0.0));
        assert!((vp - Vector3::new(0.0, 10.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn hmpe_fit_hits_both_points() {
        let t = |e: f64| HMPE_C1 * e + HMPE_C2 * e * e;
        assert!((t(0.02) - 0.5).abs() < 1e-12);
        assert!((t(0.035) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn line_pretension_and_slack() {
        let spec = LineSpec {
            name: "l".into(),
            group: String::new(),
            fairlead: [0.0, 25.0, 15.0],
            bollard: [0.0, 73.0, 5.0],
            mbl: 1.2e6,
            pretension: Some(1.0e5),
            c1: HMPE_C1,
            c2: HMPE_C2,
            tail: None,
        };
        let cog = Vector3::new(0.0, 0.0, 0.0);
        let line = MooringLine::new(&spec, &cog).unwrap();
        let (f, t) = line.evaluate(&Kinematics::new(&Vector6::zeros(), &Vector6::zeros()));
        assert!((t - 1.0e5).abs() < 1e-6 * 1.0e5, "{t}");
        // Force points from the fairlead to the bollard: +y, −z.
        let d = Vector3::new(0.0, 48.0, -10.0).normalize();
        assert!((f[1] - 1.0e5 * d.y).abs() < 1e-3 && (f[2] - 1.0e5 * d.z).abs() < 1e-3);
        // Moment about the COG = arm × F.
        let m = Vector3::new(0.0, 25.0, 15.0).cross(&(d * 1.0e5));
        assert!((f[3] - m.x).abs() < 1e-3);
        // Move toward the bollard by more than the pretension stretch: slack, zero force.
        let mut pos = Vector6::zeros();
        pos[1] = 2.0;
        let (f, t) = line.evaluate(&Kinematics::new(&pos, &Vector6::zeros()));
        assert_eq!(t, 0.0);
        assert_eq!(f, Vector6::zeros());
        // Move away: tension rises along the curve.
        pos[1] = -0.5;
        let (_, t2) = line.evaluate(&Kinematics::new(&pos, &Vector6::zeros()));
        let len: f64 = (Vector3::new(0.0, 48.5, -10.0)).norm();
        let eps = len / line.unstretched - 1.0;
        assert!((t2 - 1.2e6 * (HMPE_C1 * eps + HMPE_C2 * eps * eps)).abs() < 1e-6 * t2);
    }

    /// A line of 50 m between fairlead and bollard, along +y.
    fn straight_line(c2: f64, tail: Option<TailSpec>) -> LineSpec {
        LineSpec {
            name: "l".into(),
            group: String::new(),
            fairlead: [0.0, 25.0, 0.0],
            bollard: [0.0, 75.0, 0.0],
            mbl: 1.2e6,
            pretension: Some(1.0e5),
            c1: 30.0,
            c2,
            tail,
        }
    }

    #[test]
    fn a_linear_line_with_a_linear_tail_is_two_springs_in_series() {
        let tail = TailSpec::default();
        let line = MooringLine::new(&straight_line(0.0, Some(tail)), &Vector3::zeros()).unwrap();
        // k = EA/L of each part; in series 1/k = 1/k_line + 1/k_tail.
        let tail_mbl = NYLON_TAIL_MBL_FACTOR * 1.2e6;
        let compliance =
            line.unstretched / (1.2e6 * 30.0) + NYLON_TAIL_LENGTH / (tail_mbl * NYLON_TAIL_C1);
        let slack = line.unstretched + NYLON_TAIL_LENGTH;
        // At the definition length the tension is the pretension.
        let t0 = line.tension_at(50.0);
        assert!((t0 - 1.0e5).abs() < 1e-6, "{t0}");
        for stretch in [0.01, 0.3, 1.0, 2.5] {
            let t = line.tension_at(slack + stretch);
            let exact = stretch / compliance;
            assert!((t - exact).abs() < 1e-9 * exact, "{t} vs {exact}");
        }
        assert_eq!(line.tension_at(slack - 1e-3), 0.0);
        // The tail softens the line: 0.5 m beyond the berth position the tension rises by
        // k_series/k_line of the bare line's rise (about 0.50 for these two).
        let bare = MooringLine::new(&straight_line(0.0, None), &Vector3::zeros()).unwrap();
        let k_line = 1.2e6 * 30.0 / bare.unstretched;
        let ratio = (line.tension_at(50.5) - 1.0e5) / (bare.tension_at(50.5) - 1.0e5);
        let expected = 1.0 / (compliance * k_line);
        assert!(
            (ratio - expected).abs() < 1e-9 && ratio < 0.6,
            "{ratio} vs {expected}"
        );
    }

    #[test]
    fn a_tail_on_an_hmpe_line_shares_one_tension() {
        let tail = TailSpec::default();
        let line =
            MooringLine::new(&straight_line(HMPE_C2, Some(tail)), &Vector3::zeros()).unwrap();
        assert!((line.tension_at(50.0) - 1.0e5).abs() < 1e-6);
        for len in [50.2, 50.8, 51.5] {
            let t = line.tension_at(len);
            // Line stretch from its law + tail stretch from its law = the total stretch.
            let eps = strain_at(t / 1.2e6, 30.0, HMPE_C2);
            let eps_t = t / (NYLON_TAIL_MBL_FACTOR * 1.2e6 * NYLON_TAIL_C1);
            let total = line.unstretched * (1.0 + eps) + NYLON_TAIL_LENGTH * (1.0 + eps_t);
            assert!((total - len).abs() < 1e-9, "{total} vs {len}");
        }
        // A tail longer than the line is an error that names the line.
        let long = TailSpec {
            length: 60.0,
            ..TailSpec::default()
        };
        let e = MooringLine::new(&straight_line(HMPE_C2, Some(long)), &Vector3::zeros())
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"l\"") && e.contains("tail is longer"), "{e}");
    }

    #[test]
    fn patterns_give_ten_sixteen_and_twenty_lines_in_equilibrium() {
        for (pattern, n) in [
            (
                LinePattern {
                    head: 2,
                    breast: 2,
                    spring: 1,
                },
                10,
            ),
            (LinePattern::default(), 16),
            (
                LinePattern {
                    head: 4,
                    breast: 4,
                    spring: 2,
                },
                20,
            ),
        ] {
            assert_eq!(pattern.count(), n);
            let lines = default_lines(&pattern, Some(&TailSpec::default()), 28.0, 5.0);
            assert_eq!(lines.len(), n);
            let sys = MooringSystem::new(
                &lines,
                &default_fenders(&CELL_FENDER_CURVE),
                &Vector3::zeros(),
                &Vector6::zeros(),
            )
            .unwrap();
            let f = sys.load(&Vector6::zeros(), &Vector6::zeros());
            assert!(f[1].abs() < 1.0, "{n} lines: {f}");
            let st = sys.state(&Vector6::zeros(), &Vector6::zeros());
            assert!(st.tensions.iter().all(|t| (t - 0.08 * 1.2e6).abs() < 1e-3));
        }
        // Pulled 0.3 m off the quay, more lines pull back harder, and tails soften the berth.
        let pull_back = |pattern: &LinePattern, tail: Option<&TailSpec>| {
            let sys = MooringSystem::new(
                &default_lines(pattern, tail, 28.0, 5.0),
                &default_fenders(&CELL_FENDER_CURVE),
                &Vector3::zeros(),
                &Vector6::zeros(),
            )
            .unwrap();
            let mut p = Vector6::zeros();
            p[1] = -0.3;
            sys.load(&p, &Vector6::zeros())[1]
        };
        let ten = LinePattern {
            head: 2,
            breast: 2,
            spring: 1,
        };
        let twenty = LinePattern {
            head: 4,
            breast: 4,
            spring: 2,
        };
        let sixteen = LinePattern::default();
        let (f10, f16, f20) = (
            pull_back(&ten, None),
            pull_back(&sixteen, None),
            pull_back(&twenty, None),
        );
        assert!(0.0 < f10 && f10 < f16 && f16 < f20, "{f10} {f16} {f20}");
        let tailed = pull_back(&sixteen, Some(&TailSpec::default()));
        assert!(0.0 < tailed && tailed < f16, "{tailed} vs {f16}");
        // One spring per end sits in the middle of the spring ranges.
        let one = default_lines(
            &LinePattern {
                head: 2,
                breast: 2,
                spring: 1,
            },
            None,
            28.0,
            5.0,
        );
        let spring = one.iter().find(|l| l.group == "spring-fwd").unwrap();
        assert_eq!(spring.fairlead[0], 45.0);
        assert_eq!(spring.bollard[0], -15.0);
        assert!(
            LinePattern {
                head: 1,
                breast: 0,
                spring: 1
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn the_cone_shape_curve_is_rated_at_the_cell_deflection() {
        let last = CONE_SHAPE_FENDER_CURVE[15];
        assert!((last[0] - 52.5 * 72.0 / 72.0).abs() < 1e-12 && last[1] == 1.32);
        let rated = CONE_SHAPE_FENDER_CURVE[14];
        assert!((rated[0] - 70.0 * 52.5 / 72.0).abs() < 1e-12 && rated[1] == 1.0);
        let spec = FenderSpec {
            curve: CONE_SHAPE_FENDER_CURVE.to_vec(),
            ..default_fenders(&CELL_FENDER_CURVE)[0].clone()
        };
        let f = Fender::new(&spec, &Vector3::zeros(), Some(0.0)).unwrap();
        // R_r at 35 % of the cone table = 25.52 % here; the buckling dip 0.68 R_r at 43.75 %.
        let at = |pct: f64| f.reaction_at(pct / 100.0 * spec.height) / spec.rated_reaction;
        assert!((at(35.0 * 52.5 / 72.0) - 1.0).abs() < 1e-12);
        assert!((at(60.0 * 52.5 / 72.0) - 0.68).abs() < 1e-12);
    }

    #[test]
    fn pchip_interpolates_and_preserves_shape() {
        let (x, y): (Vec<f64>, Vec<f64>) = CELL_FENDER_CURVE.iter().map(|p| (p[0], p[1])).unzip();
        let c = Pchip::new(x.clone(), y.clone()).unwrap();
        for (a, b) in x.iter().zip(&y) {
            assert!((c.eval(*a) - b).abs() < 1e-12);
        }
        // No overshoot: between two points the value stays within their range.
        for k in 0..x.len() - 1 {
            for j in 1..20 {
                let t = x[k] + (x[k + 1] - x[k]) * j as f64 / 20.0;
                let v = c.eval(t);
                let (lo, hi) = (y[k].min(y[k + 1]), y[k].max(y[k + 1]));
                assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "{t}: {v}");
            }
        }
        // C¹: left and right difference quotients agree at an interior knot.
        let h: f64 = 1e-6;
        let l: f64 = (c.eval(20.0) - c.eval(20.0 - h)) / h;
        let r: f64 = (c.eval(20.0 + h) - c.eval(20.0)) / h;
        assert!((l - r).abs() < 1e-4, "{l} {r}");
        assert!(Pchip::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
    }

    #[test]
    fn fender_is_compression_only_with_rated_point() {
        let spec = &default_fenders(&CELL_FENDER_CURVE)[0];
        let cog = Vector3::zeros();
        let f = Fender::new(spec, &cog, Some(25.0)).unwrap();
        assert_eq!(f.reaction_at(-0.1), 0.0);
        assert!((f.reaction_at(0.525 * 2.5) - 4.0e6).abs() < 1e-6);
        let mut pos = Vector6::zeros();
        pos[1] = -0.1;
        assert_eq!(
            f.evaluate(&Kinematics::new(&pos, &Vector6::zeros())).0,
            Vector6::zeros()
        );
        pos[1] = 0.25; // δ = 10 % of H → R = 0.5 R_r
        let mut vel = Vector6::zeros();
        vel[0] = 1.0; // sliding forward: friction backward, close to μR
        let (w, s) = f.evaluate(&Kinematics::new(&pos, &vel));
        assert!((s.reaction - 2.0e6).abs() < 1e-3);
        assert!((w[1] + 2.0e6).abs() < 1e-3);
        assert!(w[0] < 0.0 && (w[0] + 0.15 * 2.0e6).abs() < 0.15 * 2.0e6 * 1e-4);
        // Energy: E(δ) at 10 % of H by fine Simpson quadrature of the reaction curve.
        let (a, b, n) = (0.0, 0.25, 2000);
        let h = (b - a) / n as f64;
        let simpson: f64 = (0..=n)
            .map(|i| {
                let wgt = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                wgt * f.reaction_at(a + i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        assert!(
            (s.energy - simpson).abs() < 1e-4 * simpson,
            "{} vs {simpson}",
            s.energy
        );
        // hydro-model.md §3.3: E_r ≈ R_r·H·(0.525 − 0.1) = 1.06 m × R_r for a cell fender (and
        // 4–5.5 MJ for an SUC2500H); this curve gives 1.03 m × 4 MN = 4.1 MJ.
        let er = f.rated_energy();
        assert!(
            (er / 4.0e6 - 2.5 * 0.425).abs() < 0.1,
            "E_r/R_r = {}",
            er / 4.0e6
        );
        assert!(er > 4.0e6 && er < 5.5e6, "E_r = {er}");
    }

    #[test]
    fn default_layout_is_sixteen_lines_in_equilibrium() {
        let lines = default_lines(&LinePattern::default(), None, 28.0, 5.0);
        assert_eq!(lines.len(), 16);
        let counts: Vec<usize> = [
            "head",
            "breast-fwd",
            "spring-fwd",
            "spring-aft",
            "breast-aft",
            "stern",
        ]
        .iter()
        .map(|g| lines.iter().filter(|l| l.group == *g).count())
        .collect();
        assert_eq!(counts, [3, 3, 2, 2, 3, 3]);
        let cog = Vector3::new(0.0, 0.0, 0.0);
        let sys = MooringSystem::new(
            &lines,
            &default_fenders(&CELL_FENDER_CURVE),
            &cog,
            &Vector6::zeros(),
        )
        .unwrap();
        let f = sys.load(&Vector6::zeros(), &Vector6::zeros());
        // Sway balanced by the fender pre-compression.
        assert!(f[1].abs() < 1.0, "{f}");
        let st = sys.state(&Vector6::zeros(), &Vector6::zeros());
        assert!(st.fenders.iter().all(|s| s.reaction > 0.0));
        assert!(st.tensions.iter().all(|t| (t - 0.08 * 1.2e6).abs() < 1e-3));
        // Pushed off the quay (−y) the lines pull back (+y); pushed on, the fenders push back.
        let mut p = Vector6::zeros();
        p[1] = -0.3;
        assert!(sys.load(&p, &Vector6::zeros())[1] > 1e5);
        p[1] = 0.3;
        assert!(sys.load(&p, &Vector6::zeros())[1] < -1e5);
    }

    #[test]
    fn combined_sums_loads() {
        use crate::solver::{ExternalForce, ForceRequest, Stage};
        let r = WeakRestraint::new(&RestraintSpec::default(), [1e8; 3], Vector6::zeros()).unwrap();
        let a = MooringSystem {
            restraint: Some(r),
            ..Default::default()
        };
        let mut c = Combined(vec![Box::new(a.clone()), Box::new(a.clone())]);
        let mut p = Vector6::zeros();
        p[0] = 0.5;
        let v = Vector6::zeros();
        c.start(0.0, 0.1, &p, &v, &Vector3::zeros()).unwrap();
        let req = ForceRequest {
            time: 0.0,
            timestep: 0.1,
            stage: Stage::Predictor,
            step: 0,
            position: &p,
            velocity: &v,
        };
        let l = c.load(&req).unwrap();
        assert_eq!(l.force, a.load(&p, &v) * 2.0);
        assert!(l.force[0] < 0.0);
        c.finish().unwrap();
    }

    #[test]
    fn restraint_period_is_two_hundred_seconds() {
        let m = [2.0e8, 2.5e8, 1.5e12];
        let r = WeakRestraint::new(&RestraintSpec::default(), m, Vector6::zeros()).unwrap();
        for (mi, ki) in m.iter().zip(r.stiffness) {
            let t = 2.0 * std::f64::consts::PI * (mi / ki).sqrt();
            assert!((t - 200.0).abs() < 1e-9);
        }
        let mut p = Vector6::zeros();
        p[1] = 1.0;
        assert!((r.evaluate(&p, &Vector6::zeros())[1] + r.stiffness[1]).abs() < 1e-6);
    }
}
