//! One platform unit: a hexapod of drive legs (UPS branches) between the quay and a suction pad
//! on the hull, plus the passive friction of the auxiliary branches.
//!
//! Seed paper §3.1–3.2: the drive branches give an active restoring force (coefficient k) and an
//! active damping force (coefficient c) along their axes; the auxiliary branches add passive
//! friction damping. Each leg i joins a base joint `b_i` (FRA, fixed to the quay) to a pad
//! joint `p_i` (definition coordinates, moving with the hull). Leg force (N, positive pushes the
//! pad away from the quay):
//!
//! `f_i = f_0 − k·(L_i − L0_i) − c·L̇_i − F_f·tanh(L̇_i / v_f)`
//!
//! with `L0_i` the leg length at the balance pose and `f_0` the optional preload per leg (the
//! paper's "constant pressure at both ends of the driving branch"). With limits on, the
//! actuator force saturates at the leg's push capacity (f > 0) or pull capacity (f < 0), and a
//! leg past its stroke limit adds the force of its end stop when it has one. The force acts on
//! the hull at `p_i` along the leg's unit vector `u_i` (base → pad); the platform's wrench at
//! the COG is `F = Σ f_i u_i`, `M = Σ r_i × f_i u_i` with `r_i = R·(p_i − COG)` (FRA).
//!
//! The pad releases when the pull exceeds its suction, the shear its friction capacity, or
//! the bending moment its peel capacity ([`super::config::PadConfig::moment_capacity`]); a leg
//! beyond its stroke limit releases it only when the leg has no end stop.

use super::config::DeviationKind;
use super::config::{Config, ControllerConfig, MAX_LEGS, PlatformConfig};
use super::controller::{CoefficientController, fuzzy_inputs, map_level};
use super::error::CoreError;
use super::math::{BodyState, Mat3, Mat6, Real, Vec3, rotation, skew};

/// The three monitored quantities, each with its own alarm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Leg stroke from mid-stroke over the stroke limit.
    Stroke = 0,
    /// Leg axial force over the leg force capacity.
    LegForce = 1,
    /// Pad force over the holding capacity (suction normal, friction shear).
    Holding = 2,
}

impl Quantity {
    /// All quantities in index order.
    pub const ALL: [Quantity; 3] = [Quantity::Stroke, Quantity::LegForce, Quantity::Holding];

    /// Lower-case name used in the logs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Stroke => "stroke",
            Self::LegForce => "leg force",
            Self::Holding => "pad holding",
        }
    }
}

/// Alarm level of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum AlarmLevel {
    /// Below the warning threshold.
    #[default]
    Normal = 0,
    /// ≥ warning threshold (default 70 %).
    Warning = 1,
    /// ≥ critical threshold (default 90 %).
    Critical = 2,
    /// ≥ 100 %: leg force saturated, holding capacity exceeded (pad released), or stroke limit
    /// exceeded (pad released, or the leg on its end stop).
    Limit = 3,
}

impl AlarmLevel {
    /// Classifies a utilisation (fraction of capacity).
    #[must_use]
    pub fn of(utilisation: Real, warning: Real, critical: Real) -> Self {
        if utilisation >= 1.0 {
            Self::Limit
        } else if utilisation >= critical {
            Self::Critical
        } else if utilisation >= warning {
            Self::Warning
        } else {
            Self::Normal
        }
    }

    /// Upper-case name used in the logs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Normal => "NORMAL",
            Self::Warning => "WARNING",
            Self::Critical => "CRITICAL",
            Self::Limit => "LIMIT",
        }
    }
}

/// Fixed description of a platform (from the configuration and the MODE 0 pose).
#[derive(Debug, Clone)]
pub struct Platform {
    /// Name for logs, e.g. "#1".
    pub name: String,
    /// Structure index, 0-based.
    pub structure: usize,
    /// Number of drive legs.
    pub legs: usize,
    /// Pad joints, definition coordinates (m).
    pub pad_joints: [Vec3; MAX_LEGS],
    /// Base joints, FRA (m).
    pub base_joints: [Vec3; MAX_LEGS],
    /// Leg lengths at mid-stroke (m): the lengths at the balance pose of MODE 0.
    pub mid_length: [Real; MAX_LEGS],
    /// Pad centre, definition coordinates (m).
    pub pad_centre: Vec3,
    /// Unit pad normal toward the quay, definition axes.
    pub pad_normal: Vec3,
    /// Stroke limit ± (m).
    pub stroke_limit: Real,
    /// Leg push (compression, f > 0) capacity (N).
    pub push_capacity: Real,
    /// Leg pull (tension, f < 0) capacity (N).
    pub pull_capacity: Real,
    /// End stop per leg past the stroke limit: (stiffness N/m, damping N·s/m); `None` = the
    /// stroke limit releases the pad.
    pub end_stop: Option<(Real, Real)>,
    /// Preload axial force per leg (N, positive pushes the pad away from the quay): the unit's
    /// configured preload divided by `Σ −u_i·n` at the MODE 0 balance pose, so the legs
    /// together push the hull with the preload along −n there.
    pub preload_leg_force: Real,
    /// Auxiliary-branch Coulomb friction per leg (N).
    pub friction_force: Real,
    /// Velocity scale of the smooth friction (m/s).
    pub friction_velocity: Real,
    /// Pad suction capacity (N).
    pub normal_capacity: Real,
    /// Pad rim radius for the moment (peel) capacity (m); `None` = no moment check.
    pub pad_radius: Option<Real>,
    /// Pad–hull friction coefficient.
    pub friction_coefficient: Real,
    /// Re-attach delay (s); negative = never.
    pub reattach_delay: Real,
    /// Moving mass (kg).
    pub moving_mass: Real,
}

/// Committed (or trial) memory of one platform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformState {
    /// Pad holds the hull.
    pub attached: bool,
    /// Time of the last attachment (s): start of the force ramp.
    pub attach_time: Real,
    /// Time of the last release (s).
    pub release_time: Real,
    /// Balance pose X, Y, Z, RX, RY, RZ (FRA; m, rad).
    pub balance: [Real; 6],
    /// Rotation matrix of the balance pose's angles (kept with `balance`).
    pub balance_rotation: Mat3,
    /// Leg lengths at the balance pose (m), `|bal.point(p_i) − b_i|`: the rest lengths L0 of
    /// the restoring force. Cached with `balance` (recomputed only when it or the COG moves).
    pub rest_length: [Real; MAX_LEGS],
    /// Pad centre at the balance pose, FRA (m) (cached with `rest_length`).
    pub rest_pad: Vec3,
    /// COG (definition coordinates) the cache was computed with.
    pub rest_cog: Vec3,
    /// Time this state belongs to (s).
    pub time: Real,
    /// Alarm level per [`Quantity`].
    pub alarms: [AlarmLevel; 3],
    /// Number of pad releases so far.
    pub releases: u32,
}

/// What one evaluation of one platform produced (logged on committed steps).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlatformResult {
    /// FIS input SD.
    pub sd: Real,
    /// FIS input rate.
    pub rate: Real,
    /// Damping level in [0, 1].
    pub damp_level: Real,
    /// Resilience level in [0, 1].
    pub resilience_level: Real,
    /// Leg damping coefficient c (N·s/m).
    pub damping: Real,
    /// Leg stiffness coefficient k (N/m).
    pub stiffness: Real,
    /// Leg strokes from mid-stroke (m).
    pub strokes: [Real; MAX_LEGS],
    /// Delivered leg axial forces (N).
    pub leg_forces: [Real; MAX_LEGS],
    /// Pad force component pulling the hull toward the quay (N; negative = pushing).
    pub pad_pull: Real,
    /// Pad force component tangential to the hull (N).
    pub pad_shear: Real,
    /// Utilisation per [`Quantity`] (fraction of capacity). For the leg force it is the
    /// *demanded* force (before saturation) over the capacity, so a value above 1 says how far
    /// into saturation the legs are; the delivered force never exceeds the capacity.
    pub utilisation: [Real; 3],
    /// Power absorbed by the drive legs and friction, −Σ f_i L̇_i (W).
    pub power: Real,
    /// Ramp factor in [0, 1].
    pub ramp: Real,
    /// Wrench on the structure at its COG, FRA (N, N·m).
    pub wrench: [Real; 6],
    /// Pad attached after this evaluation.
    pub attached: bool,
    /// The quantity that released the pad in this evaluation.
    pub released_by: Option<Quantity>,
}

/// Running extremes and counters of one platform over the committed steps of a run (the
/// MODE 99 `SUMMARY` line of the event log, see [`super::Plugin::finish`]).
///
/// Updated only when a predictor call commits a new step ([`PlatformStats::record`]), from the same
/// values the per-step CSV row of that step holds (whatever the CSV decimation, and also with
/// the CSV off); re-evaluations and corrector calls never touch it. Fixed size: no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlatformStats {
    /// Committed steps recorded.
    pub steps: u64,
    /// Max |leg stroke from mid-stroke| over all legs and steps (m).
    pub max_abs_stroke: Real,
    /// Max |delivered leg axial force| over all legs and steps (N).
    pub max_abs_leg_force: Real,
    /// Max utilisation per [`Quantity`] (fraction of capacity).
    pub max_utilisation: [Real; 3],
    /// Steps whose highest committed alarm over the three quantities is WARNING, CRITICAL and
    /// LIMIT respectively.
    pub alarm_steps: [u64; 3],
    /// Steps with the pad detached after the step's evaluation.
    pub detached_steps: u64,
    /// Pad releases (one per `pad RELEASED` event).
    pub releases: u64,
    /// Pad re-attachments (one per `pad re-attached` event).
    pub reattachments: u64,
}

impl PlatformStats {
    /// Records one committed step: `res` its evaluation, `legs` the platform's leg count,
    /// `alarms` the committed alarm levels, `reattached` whether the pad re-attached in it.
    pub fn record(
        &mut self,
        res: &PlatformResult,
        legs: usize,
        alarms: &[AlarmLevel; 3],
        reattached: bool,
    ) {
        self.steps += 1;
        let legs = legs.min(MAX_LEGS);
        for s in &res.strokes[..legs] {
            self.max_abs_stroke = self.max_abs_stroke.max(s.abs());
        }
        for f in &res.leg_forces[..legs] {
            self.max_abs_leg_force = self.max_abs_leg_force.max(f.abs());
        }
        for (m, u) in self.max_utilisation.iter_mut().zip(res.utilisation) {
            *m = m.max(u);
        }
        let level = alarms.iter().copied().max().unwrap_or_default();
        if level != AlarmLevel::Normal {
            self.alarm_steps[level as usize - 1] += 1;
        }
        if !res.attached {
            self.detached_steps += 1;
        }
        if res.released_by.is_some() {
            self.releases += 1;
        }
        if reattached {
            self.reattachments += 1;
        }
    }

    /// Steps with any alarm ≥ WARNING.
    #[must_use]
    pub fn total_alarm_steps(&self) -> u64 {
        self.alarm_steps.iter().sum()
    }

    /// Highest alarm level seen.
    #[must_use]
    pub fn max_alarm(&self) -> AlarmLevel {
        match self.alarm_steps {
            [_, _, l] if l > 0 => AlarmLevel::Limit,
            [_, c, _] if c > 0 => AlarmLevel::Critical,
            [w, _, _] if w > 0 => AlarmLevel::Warning,
            _ => AlarmLevel::Normal,
        }
    }
}

/// Global settings an evaluation needs.
#[derive(Debug, Clone, Copy)]
pub struct EvalSettings {
    /// Physical limits active.
    pub limits: bool,
    /// Ramp time (s), 0 = off.
    pub ramp_time: Real,
    /// Warning fraction.
    pub warning: Real,
    /// Critical fraction.
    pub critical: Real,
    /// Balance tracking time constant (s), 0 = fixed.
    pub balance_time_constant: Real,
}

impl EvalSettings {
    /// From a configuration.
    #[must_use]
    pub fn from_config(c: &Config) -> Self {
        Self {
            limits: c.limits,
            ramp_time: c.ramp_time,
            warning: c.alarms.warning,
            critical: c.alarms.critical,
            balance_time_constant: c.balance.time_constant,
        }
    }
}

/// The controller of one platform for one evaluation.
pub struct Control<'a> {
    /// The platform's index (its slot in the controller).
    pub index: usize,
    /// The controller settings: deviation kind, input scaling, coefficient ranges.
    pub config: &'a ControllerConfig,
    /// The source of the damping and resilience levels (the FIS, or constants).
    pub levels: &'a mut dyn CoefficientController,
}

/// One call's inputs of one platform.
#[derive(Debug, Clone, Copy)]
pub struct PlatformCall<'a> {
    /// The structure's pose and velocity (FRA).
    pub body: &'a BodyState,
    /// Evaluation time (s).
    pub time: Real,
    /// The memory the call starts from (committed, or the one before for a re-evaluation).
    pub memory: &'a PlatformState,
}

/// The controller's output for one platform and call: its inputs, levels and coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    /// FIS input SD.
    pub sd: Real,
    /// FIS input rate.
    pub rate: Real,
    /// Damping level in [0, 1].
    pub damp_level: Real,
    /// Resilience level in [0, 1].
    pub resilience_level: Real,
    /// Leg damping coefficient c (N·s/m).
    pub damping: Real,
    /// Leg stiffness coefficient k (N/m).
    pub stiffness: Real,
}

/// Kinematics of one leg at one pose (FRA).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegKinematics {
    /// Lever arm from the COG to the pad joint, `R·(p_i − COG)` (m).
    pub lever: Vec3,
    /// Unit vector base → pad joint.
    pub unit: Vec3,
    /// Leg length (m).
    pub length: Real,
    /// Leg extension rate L̇ (m/s, positive = lengthening).
    pub rate: Real,
}

impl LegKinematics {
    /// A placeholder for the unused slots of a fixed-size array of legs: zero lever, unit
    /// vector and length, at rest.
    pub const REST: LegKinematics = LegKinematics {
        lever: Vec3::new(0.0, 0.0, 0.0),
        unit: Vec3::new(0.0, 0.0, 0.0),
        length: 0.0,
        rate: 0.0,
    };
}

/// The force law of a platform's legs for one call: the coefficients, the ramp-in factor
/// (0 … 1) and whether the leg capacities and end stops apply.
#[derive(Debug, Clone, Copy)]
pub struct LegLaw<'a> {
    /// Stiffness and damping per leg.
    pub co: &'a Coefficients,
    /// Ramp-in factor (dimensionless, 0 … 1).
    pub ramp: Real,
    /// Saturate at the capacities and add the end stop.
    pub limits: bool,
}

/// Axial force of one leg (N, positive pushes the pad away from the quay).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegForce {
    /// Stroke from mid-stroke (m).
    pub stroke: Real,
    /// Demanded (ramped, unsaturated) force (N): the leg-force utilisation's numerator.
    pub demand: Real,
    /// Delivered force after the capacities and the end stop (N).
    pub delivered: Real,
}

/// The legs' loads on the hull summed leg by leg (FRA).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLoads {
    /// Force `Σ f_i u_i` (N).
    pub force: Vec3,
    /// Moment about the COG `Σ r_i × f_i u_i` (N·m).
    pub moment: Vec3,
    /// Moment about the pad centre (N·m); summed only when the pad has a radius.
    pub pad_moment: Vec3,
    /// Power absorbed, `−Σ f_i L̇_i` (W).
    pub power: Real,
    /// Lever arm of the pad centre (m).
    lever_pad: Vec3,
    /// Whether the pad moment is needed.
    with_pad_moment: bool,
}

impl LegLoads {
    /// No load yet; `lever_pad` is the pad centre's lever arm (m), `with_pad_moment` whether
    /// to sum the moment about it.
    #[must_use]
    pub fn new(lever_pad: Vec3, with_pad_moment: bool) -> Self {
        Self {
            force: Vec3::zeros(),
            moment: Vec3::zeros(),
            pad_moment: Vec3::zeros(),
            power: 0.0,
            lever_pad,
            with_pad_moment,
        }
    }

    /// Adds the delivered force `f` (N) of a leg with kinematics `kin`.
    #[inline]
    pub fn add(&mut self, kin: &LegKinematics, f: Real) {
        let fv = kin.unit * f;
        self.force += fv;
        self.moment += kin.lever.cross(&fv);
        if self.with_pad_moment {
            self.pad_moment += (kin.lever - self.lever_pad).cross(&fv);
        }
        self.power -= f * kin.rate;
    }
}

/// The pad's loads and holding utilisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadCheck {
    /// Force component pulling the hull toward the quay (N; negative = pushing).
    pub pull: Real,
    /// Force component tangential to the hull (N).
    pub shear: Real,
    /// Holding utilisation: the largest of suction, friction and peel (fraction).
    pub utilisation: Real,
}

/// Ramp-in factor in [0, 1] after `elapsed` seconds attached, with ramp time `ramp_time`
/// (s, 0 = off): the half cosine `½(1 − cos πs)`, s = elapsed / ramp time.
#[must_use]
pub fn ramp_factor(ramp_time: Real, elapsed: Real) -> Real {
    if ramp_time > 0.0 {
        let s = (elapsed / ramp_time).clamp(0.0, 1.0);
        if s < 1.0 {
            0.5 * (1.0 - (std::f64::consts::PI * s).cos())
        } else {
            // The ramp is complete: the same value (cos π = −1 exactly) without the cos.
            1.0
        }
    } else {
        1.0
    }
}

fn v3(a: [Real; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn pose_of(b: &BodyState) -> [Real; 6] {
    [
        b.position.x,
        b.position.y,
        b.position.z,
        b.angles.x,
        b.angles.y,
        b.angles.z,
    ]
}

impl Platform {
    /// Builds the platform and its initial state; `body` is the structure at MODE 0 and `time`
    /// the MODE 0 TIME (s).
    #[must_use]
    pub fn new(cfg: &PlatformConfig, body: &BodyState, time: Real) -> (Self, PlatformState) {
        let joints = cfg.joints();
        let mut pad_joints = [Vec3::zeros(); MAX_LEGS];
        let mut base_joints = [Vec3::zeros(); MAX_LEGS];
        for (i, (p, b)) in joints.iter().enumerate() {
            pad_joints[i] = v3(*p);
            base_joints[i] = v3(*b);
        }
        let balance = cfg.balance_pose.unwrap_or_else(|| pose_of(body));
        let bal_body = BodyState::new(&balance, &[0.0; 6], &[body.cog.x, body.cog.y, body.cog.z]);
        let mut mid_length = [0.0; MAX_LEGS];
        for i in 0..joints.len() {
            mid_length[i] = (bal_body.point(&pad_joints[i]) - base_joints[i]).norm();
        }
        let n = v3(cfg.pad_normal);
        let n = n / n.norm();
        let preload_leg_force = if cfg.preload == 0.0 {
            0.0
        } else {
            // Σ −u_i·n at the balance pose: how much of an equal axial leg force reaches the
            // hull along −n (u_i base → pad, n pad → quay).
            let n_fra = bal_body.rotation * n;
            let share: Real = (0..joints.len())
                .map(|i| {
                    let d = bal_body.point(&pad_joints[i]) - base_joints[i];
                    -d.dot(&n_fra) / d.norm()
                })
                .sum();
            cfg.preload / share
        };
        let p = Self {
            name: cfg.name.clone(),
            structure: usize::try_from(cfg.structure - 1).unwrap_or(0),
            legs: joints.len(),
            pad_joints,
            base_joints,
            mid_length,
            pad_centre: v3(cfg.pad_centre),
            pad_normal: n,
            stroke_limit: cfg.stroke_limit,
            push_capacity: cfg.push_capacity(),
            pull_capacity: cfg.pull_capacity(),
            end_stop: cfg.end_stop.map(|e| (e.stiffness, e.damping)),
            preload_leg_force,
            friction_force: cfg.friction.force,
            friction_velocity: cfg.friction.velocity,
            normal_capacity: cfg.pad.normal_capacity,
            pad_radius: cfg.pad.radius,
            friction_coefficient: cfg.pad.friction_coefficient,
            reattach_delay: cfg.pad.reattach_delay,
            moving_mass: cfg.moving_mass,
        };
        let state = PlatformState {
            attached: true,
            attach_time: time,
            release_time: Real::NEG_INFINITY,
            balance_rotation: rotation(balance[3], balance[4], balance[5]),
            rest_length: mid_length,
            rest_pad: bal_body.point(&v3(cfg.pad_centre)),
            rest_cog: body.cog,
            balance,
            time,
            alarms: [AlarmLevel::Normal; 3],
            releases: 0,
        };
        (p, state)
    }

    /// Evaluates the platform for one call: reads `call.memory`, writes the successor state
    /// to `output` and the forces to `res`. Pure with respect to its inputs (no hidden
    /// memory), so a corrector call can use it freely and discard `output`.
    ///
    /// The pipeline: the memory advanced to the pose ([`Platform::advance_memory`]), the
    /// controller's coefficients ([`Platform::coefficients`]), the ramp ([`ramp_factor`]), then
    /// per leg its kinematics ([`Platform::leg_kinematics`]) and force with limits
    /// ([`Platform::leg_force`]) summed into the wrench ([`LegLoads`]), and last the pad check
    /// ([`Platform::pad_check`]) that may release the pad.
    ///
    /// # Errors
    /// Controller errors ([`CoreError::FisEval`]).
    pub fn evaluate(
        &self,
        settings: &EvalSettings,
        control: Control<'_>,
        call: &PlatformCall<'_>,
        output: &mut PlatformState,
        res: &mut PlatformResult,
    ) -> Result<(), CoreError> {
        let (body, time) = (call.body, call.time);
        self.advance_memory(settings, body, time, call.memory, output);
        *res = PlatformResult::default();
        let co = self.coefficients(control, body, output)?;
        res.sd = co.sd;
        res.rate = co.rate;
        res.damp_level = co.damp_level;
        res.resilience_level = co.resilience_level;
        res.damping = co.damping;
        res.stiffness = co.stiffness;
        res.attached = output.attached;
        if !output.attached {
            output.alarms = [AlarmLevel::Normal; 3];
            return Ok(());
        }
        res.ramp = ramp_factor(settings.ramp_time, time - output.attach_time);

        let mut loads = LegLoads::new(body.lever(&self.pad_centre), self.pad_radius.is_some());
        let (mut u_stroke, mut u_leg): (Real, Real) = (0.0, 0.0);
        // Every leg's kinematics, then every leg's friction factor, then the forces: each
        // leg's square root, divisions and `tanh` wait on the one before them, and the legs do
        // not wait on each other, so a loop per step lets the processor work on several legs'
        // chains at once (the same operations on the same values as leg by leg).
        let mut kins = [LegKinematics::REST; MAX_LEGS];
        let kins = &mut kins[..self.legs];
        for (i, kin) in kins.iter_mut().enumerate() {
            *kin = self.leg_kinematics(body, i);
        }
        let mut friction = [0.0; MAX_LEGS];
        for (f, kin) in friction.iter_mut().zip(kins.iter()) {
            *f = self.friction_factor(kin.rate);
        }
        let law = LegLaw {
            co: &co,
            ramp: res.ramp,
            limits: settings.limits,
        };
        for (i, (kin, &friction)) in kins.iter().zip(&friction).enumerate() {
            let leg = self.leg_force(&law, kin, friction, output.rest_length[i], i);
            u_stroke = u_stroke.max(leg.stroke.abs() / self.stroke_limit);
            u_leg = u_leg.max(self.leg_utilisation(leg.demand));
            res.strokes[i] = leg.stroke;
            res.leg_forces[i] = leg.delivered;
            loads.add(kin, leg.delivered);
        }
        res.power = loads.power;
        let pad = self.pad_check(&loads, body);
        res.pad_pull = pad.pull;
        res.pad_shear = pad.shear;
        res.utilisation = [u_stroke, u_leg, pad.utilisation];
        for q in Quantity::ALL {
            output.alarms[q as usize] = AlarmLevel::of(
                res.utilisation[q as usize],
                settings.warning,
                settings.critical,
            );
        }
        if let Some(q) = self.release_cause(settings.limits, u_stroke, pad.utilisation) {
            res.released_by = Some(q);
            output.attached = false;
            output.release_time = time;
            output.releases += 1;
            res.attached = false;
            res.leg_forces = [0.0; MAX_LEGS];
            res.power = 0.0;
            return Ok(());
        }
        let (f, m) = (loads.force, loads.moment);
        res.wrench = [f.x, f.y, f.z, m.x, m.y, m.z];
        Ok(())
    }

    /// Pipeline step 1, pose → memory: writes to `out` the `memory` advanced to the pose
    /// `body` at `time` (s): the pad re-attaches when its delay has passed and the hull is
    /// within reach, the balance pose follows the hull with its time constant, and the cached
    /// rest geometry (rest lengths, rest pad centre) is recomputed when the balance pose or the
    /// COG moved. (An out-parameter: the state is copied once, not returned and copied again.)
    pub fn advance_memory(
        &self,
        settings: &EvalSettings,
        body: &BodyState,
        time: Real,
        memory: &PlatformState,
        out: &mut PlatformState,
    ) {
        *out = *memory;
        let pose = pose_of(body);
        if !out.attached
            && self.reattach_delay >= 0.0
            && time - out.release_time >= self.reattach_delay
            && self.stroke_utilisation(body) <= settings.warning
        {
            out.attached = true;
            out.attach_time = time;
            out.balance = pose;
        }
        let dt = (time - memory.time).max(0.0);
        if out.attached && settings.balance_time_constant > 0.0 && dt > 0.0 {
            let alpha = 1.0 - (-dt / settings.balance_time_constant).exp();
            for (b, p) in out.balance.iter_mut().zip(pose.iter()) {
                *b += alpha * (p - *b);
            }
        }
        let moved = out.balance != memory.balance;
        if moved {
            let b = &out.balance;
            out.balance_rotation = rotation(b[3], b[4], b[5]);
        }
        if moved || out.rest_cog != body.cog {
            // The balance pose (or the COG) moved: recompute the cached rest geometry.
            let b = &out.balance;
            let bal = BodyState {
                position: Vec3::new(b[0], b[1], b[2]),
                angles: Vec3::new(b[3], b[4], b[5]),
                linvel: Vec3::zeros(),
                angvel: Vec3::zeros(),
                cog: body.cog,
                rotation: out.balance_rotation,
            };
            for i in 0..self.legs {
                out.rest_length[i] = (bal.point(&self.pad_joints[i]) - self.base_joints[i]).norm();
            }
            out.rest_pad = bal.point(&self.pad_centre);
            out.rest_cog = body.cog;
        }
        out.time = time;
    }

    /// Pipeline step 2, deviation → coefficients: the FIS inputs from the pad's deviation
    /// from its balance (or the hull's rotation, per the controller's deviation kind) and the
    /// levels and leg coefficients `control` gives for them.
    ///
    /// # Errors
    /// Controller errors ([`CoreError::FisEval`]).
    pub fn coefficients(
        &self,
        control: Control<'_>,
        body: &BodyState,
        memory: &PlatformState,
    ) -> Result<Coefficients, CoreError> {
        let cfg = control.config;
        let (dev, vel) = if cfg.deviation == DeviationKind::Rotation {
            let b = &memory.balance;
            (body.angles - Vec3::new(b[3], b[4], b[5]), body.angvel)
        } else {
            let r = body.lever(&self.pad_centre);
            (
                body.position + r - memory.rest_pad,
                body.linvel + body.angvel.cross(&r),
            )
        };
        let fi = fuzzy_inputs(cfg, &dev, &vel);
        let [ld, lr] = control.levels.levels(control.index, fi.sd, fi.rate)?;
        Ok(Coefficients {
            sd: fi.sd,
            rate: fi.rate,
            damp_level: ld,
            resilience_level: lr,
            damping: map_level(ld, cfg.damping_range),
            stiffness: map_level(lr, cfg.stiffness_range),
        })
    }

    /// Pipeline step 3, leg kinematics: lever arm, unit vector, length and rate of leg `i`
    /// at the pose `body`.
    #[inline]
    #[must_use]
    pub fn leg_kinematics(&self, body: &BodyState, i: usize) -> LegKinematics {
        let r = body.lever(&self.pad_joints[i]);
        let x = body.position + r;
        let v = body.linvel + body.angvel.cross(&r);
        let d = x - self.base_joints[i];
        let length = d.norm();
        let unit = d / length;
        LegKinematics {
            lever: r,
            unit,
            length,
            rate: unit.dot(&v),
        }
    }

    /// Pipeline step 4a, the smooth Coulomb law of a leg's auxiliary branch at extension rate
    /// `ldot` (m/s): `tanh(L̇ / v_f)` (dimensionless, −1 … 1), 0 without friction. Once per
    /// leg and call.
    #[inline]
    #[must_use]
    pub fn friction_factor(&self, ldot: Real) -> Real {
        if self.friction_force > 0.0 {
            (ldot / self.friction_velocity).tanh()
        } else {
            0.0
        }
    }

    /// Pipeline step 4b, leg force with limits: the spring-damper, preload and friction force
    /// of leg `i` with the law's coefficients and friction factor `friction`
    /// ([`Self::friction_factor`]), scaled by the law's ramp, then (with its limits) saturated
    /// at the leg's capacities with its end stop added. `rest_length` is the leg's L0 (m).
    #[inline]
    #[must_use]
    pub fn leg_force(
        &self,
        law: &LegLaw<'_>,
        kin: &LegKinematics,
        friction: Real,
        rest_length: Real,
        i: usize,
    ) -> LegForce {
        let LegLaw { co, ramp, limits } = *law;
        let (len, ldot) = (kin.length, kin.rate);
        let mut f = -co.stiffness * (len - rest_length) - co.damping * ldot;
        if self.preload_leg_force != 0.0 {
            f += self.preload_leg_force;
        }
        if self.friction_force > 0.0 {
            f -= self.friction_force * friction;
        }
        let stroke = len - self.mid_length[i];
        let demand = f * ramp;
        let delivered = if !limits {
            demand
        } else if self.end_stop.is_none() {
            demand.clamp(-self.pull_capacity, self.push_capacity)
        } else {
            // The stop loads the same leg structure: the total stays within its rating.
            let actuator = demand.clamp(-self.pull_capacity, self.push_capacity);
            (actuator + self.end_stop_force(stroke, ldot))
                .clamp(-self.pull_capacity, self.push_capacity)
        };
        LegForce {
            stroke,
            demand,
            delivered,
        }
    }

    /// Utilisation of a demanded leg force (N): over the push capacity when it pushes, the
    /// pull capacity when it pulls.
    #[must_use]
    pub fn leg_utilisation(&self, demand: Real) -> Real {
        if demand >= 0.0 {
            demand / self.push_capacity
        } else {
            -demand / self.pull_capacity
        }
    }

    /// Pipeline step 5, pad check: the pull, shear and holding utilisation (suction,
    /// friction and peel) of the pad under the summed leg loads at the pose `body`.
    #[must_use]
    pub fn pad_check(&self, loads: &LegLoads, body: &BodyState) -> PadCheck {
        let n = body.rotation * self.pad_normal;
        let pull = loads.force.dot(&n);
        let shear = (loads.force - n * pull).norm();
        let contact = self.normal_capacity - pull;
        let u_normal = pull.max(0.0) / self.normal_capacity;
        let u_shear = if contact > 0.0 {
            shear / (self.friction_coefficient * contact)
        } else {
            0.0
        };
        let u_moment = self.moment_utilisation(&loads.pad_moment, &n, pull);
        PadCheck {
            pull,
            shear,
            utilisation: u_normal.max(u_shear).max(u_moment),
        }
    }

    /// What releases the pad, with `limits` on: the holding capacity exceeded, or the stroke
    /// limit exceeded by a leg without an end stop; `None` when the pad holds.
    #[must_use]
    pub fn release_cause(&self, limits: bool, u_stroke: Real, u_hold: Real) -> Option<Quantity> {
        let stroke_releases = self.end_stop.is_none() && u_stroke > 1.0;
        if !limits || !(stroke_releases || u_hold > 1.0) {
            None
        } else if u_hold > 1.0 {
            Some(Quantity::Holding)
        } else {
            Some(Quantity::Stroke)
        }
    }

    /// Axial force of a leg's end stop (N, positive pushes the pad away from the quay) at
    /// `stroke` (m from mid-stroke) and leg rate `ldot` (m/s): zero within the stroke limit or
    /// without an end stop; past it `k_s·o + c_s·ȯ` (overtravel o, ≥ 0, never pulling) against
    /// the overtravel.
    #[must_use]
    pub fn end_stop_force(&self, stroke: Real, ldot: Real) -> Real {
        let Some((ks, cs)) = self.end_stop else {
            return 0.0;
        };
        let over = stroke.abs() - self.stroke_limit;
        if over <= 0.0 {
            return 0.0;
        }
        let side = stroke.signum();
        let push_back = (ks * over + cs * side * ldot).max(0.0);
        -side * push_back
    }

    /// Pad bending-moment utilisation: the moment about the pad centre (N·m, FRA) without its
    /// component along the pad normal `n` (FRA), over the peel capacity
    /// `radius × (suction − pull)`; 0 without a pad radius or without contact (then the
    /// suction check has already failed).
    fn moment_utilisation(&self, pad_moment: &Vec3, n: &Vec3, pull: Real) -> Real {
        let Some(a) = self.pad_radius else {
            return 0.0;
        };
        let contact = self.normal_capacity - pull;
        if contact <= 0.0 {
            return 0.0;
        }
        let bending = (pad_moment - n * pad_moment.dot(n)).norm();
        bending / (a * contact)
    }

    /// Largest |stroke| / stroke limit over the legs at the pose `body` (the re-attach rule
    /// needs the hull within reach: ≤ the warning fraction, so a re-grip does not re-alarm).
    #[must_use]
    pub fn stroke_utilisation(&self, body: &BodyState) -> Real {
        (0..self.legs)
            .map(|i| {
                let len = (body.point(&self.pad_joints[i]) - self.base_joints[i]).norm();
                (len - self.mid_length[i]).abs() / self.stroke_limit
            })
            .fold(0.0, Real::max)
    }

    /// Added-mass contribution (kg, kg·m, kg·m²; about the COG, FRA axes) of the moving mass
    /// lumped at the pad centre: `[[m·I, −m[r]×], [m[r]×, −m[r]×[r]×]]`, r = R·(pad − COG).
    #[must_use]
    pub fn added_mass(&self, body: &BodyState) -> Mat6 {
        let m = self.moving_mass;
        let r = body.lever(&self.pad_centre);
        let s = skew(&r);
        let mut a = Mat6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(super::math::Mat3::identity() * m));
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(s * -m));
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&(s * m));
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&(s * s * -m));
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mooring::config::{ConfigSource, LoadedConfig};
    use crate::mooring::controller::ConstantController;
    use std::path::Path;

    fn setup(extra: &str) -> (Config, Platform, PlatformState, BodyState) {
        let text = format!(
            r##"{{"ramp_time":0,{extra}"platforms":[{{"name":"#1","pad_centre":[10,25,3],"pad_normal":[0,1,0],"friction":{{"force":0}}}}]}}"##
        );
        let c = LoadedConfig::parse(&text, Path::new("t.json"), ConfigSource::Explicit)
            .unwrap()
            .config;
        let body = BodyState::new(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[0.0; 6], &[0.0, 0.0, 5.0]);
        let (p, s) = Platform::new(&c.platforms[0], &body, 0.0);
        (c, p, s, body)
    }

    fn eval(
        c: &Config,
        p: &Platform,
        s: &PlatformState,
        b: &BodyState,
        t: f64,
    ) -> (PlatformState, PlatformResult) {
        let mut out = *s;
        let mut res = PlatformResult::default();
        let mut ctl = ConstantController {
            damp: 0.5,
            resilience: 0.5,
        };
        let control = Control {
            index: 0,
            config: &c.controller,
            levels: &mut ctl,
        };
        let call = PlatformCall {
            body: b,
            time: t,
            memory: s,
        };
        p.evaluate(
            &EvalSettings::from_config(c),
            control,
            &call,
            &mut out,
            &mut res,
        )
        .unwrap();
        (out, res)
    }

    #[test]
    fn zero_force_at_balance_and_restoring_when_displaced() {
        let (c, p, s, body) = setup("");
        let (_, r) = eval(&c, &p, &s, &body, 1.0);
        assert!(r.wrench.iter().all(|x| x.abs() < 1e-9), "{:?}", r.wrench);
        // Sway away from the quay (−Y): the pad pulls the hull back toward +Y.
        let moved = BodyState::new(
            &[0.0, -0.1, 0.0, 0.0, 0.0, 0.0],
            &[0.0; 6],
            &[0.0, 0.0, 5.0],
        );
        let (_, r) = eval(&c, &p, &s, &moved, 1.0);
        assert!(r.wrench[1] > 0.0 && r.pad_pull > 0.0, "{:?}", r.wrench);
        assert!(r.attached);
    }

    #[test]
    fn releases_beyond_stroke_and_reattaches_after_delay() {
        let (c, p, s, _) = setup("");
        let far = BodyState::new(
            &[0.0, -2.0, 0.0, 0.0, 0.0, 0.0],
            &[0.0; 6],
            &[0.0, 0.0, 5.0],
        );
        let (s1, r) = eval(&c, &p, &s, &far, 1.0);
        assert!(!s1.attached && r.released_by.is_some());
        assert!(r.wrench.iter().all(|x| *x == 0.0));
        let (s2, _) = eval(&c, &p, &s1, &far, 10.0);
        assert!(!s2.attached, "30 s default delay not elapsed");
        let (s3, _) = eval(&c, &p, &s2, &far, 31.5);
        assert!(!s3.attached, "hull out of reach (stroke > 70 %)");
        let near = BodyState::new(
            &[0.0, -0.2, 0.0, 0.0, 0.0, 0.0],
            &[0.0; 6],
            &[0.0, 0.0, 5.0],
        );
        let (s3, r3) = eval(&c, &p, &s3, &near, 32.0);
        assert!(s3.attached && r3.attached);
        assert!(
            r3.wrench.iter().all(|x| x.abs() < 1e-6),
            "re-grips at the current pose"
        );
    }

    fn with(extra: &str, pl_extra: &str) -> (Config, Platform, PlatformState) {
        let text = format!(
            r##"{{{extra}"platforms":[{{"name":"#1","pad_centre":[10,25,3],"pad_normal":[0,1,0],"friction":{{"force":0}}{pl_extra}}}]}}"##
        );
        let c = LoadedConfig::parse(&text, Path::new("t.json"), ConfigSource::Explicit)
            .unwrap()
            .config;
        let body = BodyState::new(&[0.0; 6], &[0.0; 6], &[0.0, 0.0, 5.0]);
        let (p, s) = Platform::new(&c.platforms[0], &body, 0.0);
        (c, p, s)
    }

    fn sway(y: f64) -> BodyState {
        BodyState::new(&[0.0, y, 0.0, 0.0, 0.0, 0.0], &[0.0; 6], &[0.0, 0.0, 5.0])
    }

    #[test]
    fn ramp_scales_the_force_as_half_cosine() {
        let (c, p, s) = with("\"ramp_time\":10,", "");
        let (_, full) = eval(&c, &p, &s, &sway(-0.1), 20.0);
        let (_, half) = eval(&c, &p, &s, &sway(-0.1), 5.0);
        let (_, zero) = eval(&c, &p, &s, &sway(-0.1), 0.0);
        assert!((half.ramp - 0.5).abs() < 1e-12 && zero.ramp == 0.0 && full.ramp == 1.0);
        assert!((half.wrench[1] - 0.5 * full.wrench[1]).abs() < 1e-9 * full.wrench[1].abs());
        assert_eq!(zero.wrench[1], 0.0);
    }

    #[test]
    fn balance_tracking_relaxes_the_restoring_force() {
        let (c, p, s) = with("\"ramp_time\":0,\"balance\":{\"time_constant\":10},", "");
        let (s1, r1) = eval(&c, &p, &s, &sway(-0.1), 1e-9);
        let mut st = s1;
        let mut last = r1.wrench[1];
        assert!(last > 0.0);
        for n in 1..=50 {
            let (next, r) = eval(&c, &p, &st, &sway(-0.1), f64::from(n));
            assert!(r.wrench[1] < last, "force decays as the balance follows");
            last = r.wrench[1];
            st = next;
        }
        // After 5 time constants the balance has moved 1 − e^-5 of the way.
        assert!(
            (st.balance[1] + 0.1 * (1.0 - (-5.0f64).exp())).abs() < 1e-6,
            "{:?}",
            st.balance
        );
    }

    #[test]
    fn leg_force_saturates_and_alarms() {
        let (c, p, s) = with("\"ramp_time\":0,", ",\"leg_capacity\":1000");
        let (st, r) = eval(&c, &p, &s, &sway(-0.1), 1.0);
        assert!(r.leg_forces[..6].iter().all(|f| f.abs() <= 1000.0 + 1e-9));
        assert!(
            r.leg_forces[..6]
                .iter()
                .any(|f| (f.abs() - 1000.0).abs() < 1e-9)
        );
        assert!(r.utilisation[Quantity::LegForce as usize] > 1.0);
        assert_eq!(st.alarms[Quantity::LegForce as usize], AlarmLevel::Limit);
        assert!(st.attached, "saturation alone does not release the pad");
        assert_eq!(AlarmLevel::of(0.75, 0.7, 0.9), AlarmLevel::Warning);
        assert_eq!(AlarmLevel::of(0.95, 0.7, 0.9), AlarmLevel::Critical);
    }

    #[test]
    fn holding_capacity_releases_the_pad() {
        // 40 kN suction: the restoring pull at 0.3 m of sway (≈ 3.02·57.5 kN/m·0.3 m ≈ 52 kN,
        // default hexapod and level 0.5) exceeds it.
        let (c, p, s) = with("\"ramp_time\":0,", ",\"pad\":{\"normal_capacity\":4e4}");
        let (st, r) = eval(&c, &p, &s, &sway(-0.3), 1.0);
        assert_eq!(
            r.released_by,
            Some(Quantity::Holding),
            "{:?}",
            r.utilisation
        );
        assert!(!st.attached && r.wrench.iter().all(|x| *x == 0.0));
        assert_eq!(st.releases, 1);
    }

    /// Leg length, unit vector (base → pad) and rate of leg `i` at `b`.
    fn leg(p: &Platform, b: &BodyState, i: usize) -> (f64, Vec3, f64) {
        let r = b.lever(&p.pad_joints[i]);
        let d = b.position + r - p.base_joints[i];
        let u = d / d.norm();
        (d.norm(), u, u.dot(&(b.linvel + b.angvel.cross(&r))))
    }

    #[test]
    fn end_stop_carries_the_overtravel_without_releasing() {
        // 2 m of sway off the quay: every leg past the 0.75 m stroke limit.
        let stop =
            ",\"end_stop\":{\"stiffness\":1e7,\"damping\":2e5},\"pad\":{\"normal_capacity\":1e9}";
        let es = format!("{stop},\"leg_capacity\":1e9");
        let (c, p, s) = with("\"ramp_time\":0,", &es);
        let far = BodyState::new(
            &[0.0, -2.0, 0.0, 0.0, 0.0, 0.0],
            &[0.0, -0.1, 0.0, 0.0, 0.0, 0.0],
            &[0.0, 0.0, 5.0],
        );
        let (st, r) = eval(&c, &p, &s, &far, 1.0);
        assert!(st.attached && r.released_by.is_none(), "{r:?}");
        assert!(r.utilisation[Quantity::Stroke as usize] > 1.0);
        assert_eq!(st.alarms[Quantity::Stroke as usize], AlarmLevel::Limit);
        // Oracle per leg: the actuator's spring-damper plus the stop, k_s·o + c_s·ȯ against
        // the extension.
        let mut fy = 0.0;
        for i in 0..p.legs {
            let (len, u, ldot) = leg(&p, &far, i);
            let over = (len - p.mid_length[i]) - 0.75;
            assert!(over > 0.0 && ldot > 0.0);
            let spring = -r.stiffness * (len - p.mid_length[i]) - r.damping * ldot;
            let expect = spring - (1e7 * over + 2e5 * ldot);
            assert!(
                (r.leg_forces[i] - expect).abs() < 1e-6 * expect.abs(),
                "leg {i}"
            );
            fy += expect * u.y;
        }
        assert!((r.wrench[1] - fy).abs() < 1e-6 * fy.abs());
        // The stop only pushes back: a leg leaving it fast gets no pulling force from it.
        assert_eq!(p.end_stop_force(0.8, -5.0), 0.0);
        assert!((p.end_stop_force(-0.8, -0.01) - (1e7 * 0.05 + 2e5 * 0.01)).abs() < 1e-6);
        assert_eq!(p.end_stop_force(0.5, 1.0), 0.0, "within the stroke");
        // The stop loads the leg structure: actuator + stop stay within the leg's rating.
        let (cr, pr, sr) = with("\"ramp_time\":0,", &format!("{stop},\"leg_capacity\":5e6"));
        let (str_, rr) = eval(&cr, &pr, &sr, &far, 1.0);
        assert!(str_.attached);
        assert!(rr.leg_forces[..6].iter().all(|f| *f >= -5e6));
        assert!(rr.leg_forces[..6].contains(&-5e6), "{:?}", rr.leg_forces);
        // Without the stop the same pose releases the pad by stroke.
        let strong = ",\"pad\":{\"normal_capacity\":1e9}";
        let (c0, p0, s0) = with("\"ramp_time\":0,", strong);
        let (st0, r0) = eval(&c0, &p0, &s0, &far, 1.0);
        assert_eq!(r0.released_by, Some(Quantity::Stroke));
        assert!(!st0.attached);
    }

    #[test]
    fn push_and_pull_capacities_saturate_separately() {
        let caps = ",\"push_capacity\":3000,\"pull_capacity\":1000";
        let (c, p, s) = with("\"ramp_time\":0,", caps);
        assert_eq!((p.push_capacity, p.pull_capacity), (3000.0, 1000.0));
        // Off the quay the legs pull; toward it they push (level 0.5: k = 57.5 kN/m).
        let (_, off) = eval(&c, &p, &s, &sway(-0.1), 1.0);
        let (_, on) = eval(&c, &p, &s, &sway(0.1), 1.0);
        assert!(
            off.leg_forces[..6]
                .iter()
                .all(|f| *f < 0.0 && *f >= -1000.0)
        );
        assert!(
            off.leg_forces[..6]
                .iter()
                .any(|f| (*f + 1000.0).abs() < 1e-9)
        );
        assert!(on.leg_forces[..6].iter().all(|f| *f > 0.0 && *f <= 3000.0));
        assert!(
            on.leg_forces[..6]
                .iter()
                .any(|f| (*f - 3000.0).abs() < 1e-9)
        );
        // Utilisation: demanded force over the capacity of its own direction.
        let (_, lin) = eval(&c, &p, &s, &sway(-0.1), 1.0);
        let demand = (0..6)
            .map(|i| {
                let (len, _, _) = leg(&p, &sway(-0.1), i);
                lin.stiffness * (len - p.mid_length[i]) / 1000.0
            })
            .fold(0.0, f64::max);
        let u = off.utilisation[Quantity::LegForce as usize];
        assert!((u - demand).abs() < 1e-9 * demand, "{u} vs {demand}");
        // A single `leg_capacity` sets both, as before the split.
        let (_, q, _) = with("", ",\"leg_capacity\":5000");
        assert_eq!((q.push_capacity, q.pull_capacity), (5000.0, 5000.0));
    }

    #[test]
    fn pad_moment_capacity_releases_a_bending_pad() {
        // COG at the pad centre: a yaw turns the pad about its own vertical axis (in the pad
        // plane), so the legs bend it with almost no net pull.
        let pc = ",\"pad\":{\"normal_capacity\":1e5,\"radius\":0.05}";
        let text = format!(
            r##"{{"ramp_time":0,"platforms":[{{"name":"#1","pad_centre":[10,25,3],"pad_normal":[0,1,0],"friction":{{"force":0}}{pc}}}]}}"##
        );
        let cfg = LoadedConfig::parse(&text, Path::new("t.json"), ConfigSource::Explicit)
            .unwrap()
            .config;
        let cog = [10.0, 25.0, 3.0];
        let at = |yaw: f64| BodyState::new(&[10.0, 25.0, 3.0, 0.0, 0.0, yaw], &[0.0; 6], &cog);
        let (p, s) = Platform::new(&cfg.platforms[0], &at(0.0), 0.0);
        let (st, r) = eval(&cfg, &p, &s, &at(0.1), 1.0);
        assert_eq!(r.released_by, Some(Quantity::Holding), "{r:?}");
        assert!(!st.attached);
        // The oracle: bending moment about the pad centre over radius × (N − pull).
        let mut m = Vec3::zeros();
        let b = at(0.1);
        let (_, free) = {
            let mut cfg2 = cfg.clone();
            cfg2.platforms[0].pad.radius = None;
            let (p2, s2) = Platform::new(&cfg2.platforms[0], &at(0.0), 0.0);
            eval(&cfg2, &p2, &s2, &b, 1.0)
        };
        assert!(free.attached, "without a radius the pad holds: {free:?}");
        for i in 0..p.legs {
            let (_, u, _) = leg(&p, &b, i);
            m += (b.lever(&p.pad_joints[i]) - b.lever(&p.pad_centre))
                .cross(&(u * free.leg_forces[i]));
        }
        let n = b.rotation * p.pad_normal;
        let bending = (m - n * m.dot(&n)).norm();
        let expect = bending / (0.05 * (1e5 - free.pad_pull));
        let u = r.utilisation[Quantity::Holding as usize];
        assert!(
            expect > 1.0 && (u - expect).abs() < 1e-9 * expect,
            "{u} vs {expect}"
        );
        assert_eq!(cfg.platforms[0].pad.moment_capacity(2e4), Some(0.05 * 8e4));
    }

    #[test]
    fn preload_pushes_the_hull_off_the_quay_with_the_configured_force() {
        // The hull at its definition position (POSITION = COG), so the generated hexapod is
        // symmetric about the pad normal.
        let cog = [0.0, 0.0, 5.0];
        let at = |y: f64| BodyState::new(&[0.0, y, 5.0, 0.0, 0.0, 0.0], &[0.0; 6], &cog);
        let unit = |pre: &str| {
            let text = format!(
                r##"{{"ramp_time":0,"platforms":[{{"name":"#1","pad_centre":[10,25,3],"pad_normal":[0,1,0],"friction":{{"force":0}}{pre}}}]}}"##
            );
            let c = LoadedConfig::parse(&text, Path::new("t.json"), ConfigSource::Explicit)
                .unwrap()
                .config;
            let (p, s) = Platform::new(&c.platforms[0], &at(0.0), 0.0);
            (c, p, s)
        };
        // 50 kN preload: at the balance pose the unit pushes the hull with 50 kN along −n
        // (−y), shared equally by the legs, and nothing along x or z.
        let (c, p, s) = unit(",\"preload\":5e4");
        let (_, r) = eval(&c, &p, &s, &at(0.0), 1.0);
        assert!((r.wrench[1] + 5e4).abs() < 1e-6, "{:?}", r.wrench);
        assert!(
            r.wrench[0].abs() < 1e-6 && r.wrench[2].abs() < 1e-6,
            "{:?}",
            r.wrench
        );
        assert!(p.preload_leg_force > 0.0);
        assert!(
            r.leg_forces[..6]
                .iter()
                .all(|f| (f - p.preload_leg_force).abs() < 1e-9)
        );
        // Oracle: a steady 50 kN push toward the quay (+y, e.g. a mean wave drift) is carried
        // at the balance pose with no offset. Without the preload the same pose carries
        // nothing, and the hull has to move toward the quay until the leg springs carry it.
        let drift = 5e4;
        assert!((r.wrench[1] + drift).abs() < 1e-6);
        let (c0, p0, s0) = unit("");
        assert_eq!(p0.preload_leg_force, 0.0);
        let (_, bare) = eval(&c0, &p0, &s0, &at(0.0), 1.0);
        assert!(bare.wrench[1].abs() < 1e-9, "{:?}", bare.wrench);
        let (_, pushed) = eval(&c0, &p0, &s0, &at(0.1), 1.0);
        assert!(pushed.wrench[1] < 0.0 && pushed.wrench[1] > -drift);
    }

    #[test]
    fn stats_track_extremes_and_counts() {
        let mut st = PlatformStats::default();
        let mut r = PlatformResult {
            attached: true,
            utilisation: [0.2, 0.5, 0.1],
            ..PlatformResult::default()
        };
        r.strokes[0] = -0.3;
        r.strokes[1] = 0.1;
        // A leg beyond `legs` is ignored.
        r.strokes[2] = 9.0;
        r.leg_forces[1] = -2.0e5;
        let w = [AlarmLevel::Normal, AlarmLevel::Warning, AlarmLevel::Normal];
        st.record(&r, 2, &w, false);
        r.attached = false;
        r.released_by = Some(Quantity::Stroke);
        r.utilisation = [1.1, 0.3, 0.0];
        r.strokes[0] = 0.05;
        let l = [AlarmLevel::Limit, AlarmLevel::Critical, AlarmLevel::Normal];
        st.record(&r, 2, &l, false);
        st.record(
            &PlatformResult::default(),
            2,
            &[AlarmLevel::Normal; 3],
            true,
        );
        assert_eq!(st.steps, 3);
        assert_eq!((st.max_abs_stroke, st.max_abs_leg_force), (0.3, 2.0e5));
        assert_eq!(st.max_utilisation, [1.1, 0.5, 0.1]);
        assert_eq!(st.alarm_steps, [1, 0, 1]);
        assert_eq!(
            (st.total_alarm_steps(), st.max_alarm()),
            (2, AlarmLevel::Limit)
        );
        assert_eq!(
            (st.detached_steps, st.releases, st.reattachments),
            (2, 1, 1)
        );
    }

    fn ctl(c: &Config) -> (ConstantController, ControllerConfig) {
        let levels = ConstantController {
            damp: 0.25,
            resilience: 0.75,
        };
        (levels, c.controller.clone())
    }

    #[test]
    fn pipeline_leg_kinematics_is_the_rigid_body_point_and_rate() {
        let (_, p, _, _) = setup("");
        let b = BodyState::new(
            &[0.1, -0.2, 0.05, 0.01, -0.02, 0.03],
            &[0.3, -0.1, 0.02, 0.001, 0.002, -0.004],
            &[0.0, 0.0, 5.0],
        );
        for i in 0..p.legs {
            let k = p.leg_kinematics(&b, i);
            let d = b.point(&p.pad_joints[i]) - p.base_joints[i];
            assert!((k.length - d.norm()).abs() < 1e-12);
            assert!((k.unit - d / d.norm()).norm() < 1e-12);
            assert!((k.rate - k.unit.dot(&b.point_velocity(&p.pad_joints[i]))).abs() < 1e-12);
            assert!((k.lever - b.lever(&p.pad_joints[i])).norm() < 1e-12);
        }
    }

    #[test]
    fn pipeline_leg_force_is_spring_damper_friction_then_limits() {
        let stop = ",\"end_stop\":{\"stiffness\":1e7,\"damping\":0},\"leg_capacity\":1e6";
        let (_, mut p, _) = with("", stop);
        p.friction_force = 100.0;
        p.friction_velocity = 0.5;
        let co = Coefficients {
            damping: 2.0e3,
            stiffness: 1.0e5,
            ..Coefficients::default()
        };
        let l0 = p.mid_length[0];
        let kin = |length: Real, rate: Real| LegKinematics {
            lever: Vec3::zeros(),
            unit: Vec3::y(),
            length,
            rate,
        };
        // The force of leg 0 at `length` and `rate`, with its friction factor.
        let force = |limits: bool, ramp: Real, length: Real, rate: Real| {
            let friction = p.friction_factor(rate);
            let law = LegLaw {
                co: &co,
                ramp,
                limits,
            };
            p.leg_force(&law, &kin(length, rate), friction, l0, 0)
        };
        // Within the stroke: −k·ΔL − c·L̇ − F·tanh(L̇/v), ramped.
        assert_eq!(p.friction_factor(0.2), (0.2f64 / 0.5).tanh());
        let f = force(true, 0.5, l0 + 0.1, 0.2);
        let expect = 0.5 * (-1.0e5 * 0.1 - 2.0e3 * 0.2 - 100.0 * (0.2f64 / 0.5).tanh());
        assert!((f.demand - expect).abs() < 1e-9 && f.delivered == f.demand);
        assert!((f.stroke - 0.1).abs() < 1e-12);
        // Past the stroke the stop pushes back; the total stays within the capacity.
        let f = force(true, 1.0, l0 + p.stroke_limit + 0.01, 0.0);
        assert!(
            (f.delivered - (f.demand - 1.0e7 * 0.01)).abs() < 1e-6,
            "{f:?}"
        );
        let f = force(true, 1.0, l0 + p.stroke_limit + 1.0, 0.0);
        assert_eq!(f.delivered, -1.0e6);
        // Limits off: the demand is delivered as is, without the stop.
        let f = force(false, 1.0, l0 + p.stroke_limit + 1.0, 0.0);
        assert_eq!(f.delivered, f.demand);
        // Without friction the factor is 0.
        p.friction_force = 0.0;
        assert_eq!(p.friction_factor(0.2), 0.0);
        assert!((p.leg_utilisation(-2.0e5) - 0.2).abs() < 1e-15);
        assert!((p.leg_utilisation(5.0e5) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn pipeline_ramp_is_a_half_cosine_and_off_at_zero_time() {
        assert_eq!(ramp_factor(0.0, 3.0), 1.0);
        assert_eq!(ramp_factor(10.0, -1.0), 0.0);
        assert!((ramp_factor(10.0, 5.0) - 0.5).abs() < 1e-15);
        assert!(
            (ramp_factor(10.0, 2.5) - 0.5 * (1.0 - (0.25 * std::f64::consts::PI).cos())).abs()
                < 1e-15
        );
        assert_eq!(ramp_factor(10.0, 10.0), 1.0);
    }

    #[test]
    fn pipeline_leg_loads_sum_force_moment_and_power() {
        let lever_pad = Vec3::new(1.0, 0.0, 0.0);
        let mut loads = LegLoads::new(lever_pad, true);
        let a = LegKinematics {
            lever: Vec3::new(1.0, 1.0, 0.0),
            unit: Vec3::y(),
            length: 3.0,
            rate: 0.5,
        };
        let b = LegKinematics {
            lever: Vec3::new(0.0, 0.0, 2.0),
            unit: Vec3::x(),
            length: 3.0,
            rate: -0.25,
        };
        loads.add(&a, 10.0);
        loads.add(&b, -4.0);
        assert_eq!(loads.force, Vec3::new(-4.0, 10.0, 0.0));
        let m = a.lever.cross(&(Vec3::y() * 10.0)) + b.lever.cross(&(Vec3::x() * -4.0));
        assert_eq!(loads.moment, m);
        let mp = (a.lever - lever_pad).cross(&(Vec3::y() * 10.0))
            + (b.lever - lever_pad).cross(&(Vec3::x() * -4.0));
        assert_eq!(loads.pad_moment, mp);
        assert_eq!(loads.power, -(10.0 * 0.5) - (-4.0 * -0.25));
        let mut no_pad = LegLoads::new(lever_pad, false);
        no_pad.add(&a, 10.0);
        assert_eq!(no_pad.pad_moment, Vec3::zeros());
    }

    #[test]
    fn pipeline_pad_check_splits_pull_and_shear_and_release_cause_ranks_holding_first() {
        let (_, p, _) = with(
            "",
            ",\"pad\":{\"normal_capacity\":1e4,\"friction_coefficient\":0.5}",
        );
        let body = sway(0.0);
        let mut loads = LegLoads::new(Vec3::zeros(), false);
        loads.force = Vec3::new(3.0e3, 4.0e3, 0.0);
        let pad = p.pad_check(&loads, &body);
        assert_eq!((pad.pull, pad.shear), (4.0e3, 3.0e3));
        // max(pull / N, shear / (μ (N − pull))) = max(0.4, 3e3 / 3e3).
        assert!((pad.utilisation - 1.0).abs() < 1e-12);
        assert_eq!(p.release_cause(true, 0.5, 1.1), Some(Quantity::Holding));
        assert_eq!(p.release_cause(true, 1.2, 1.1), Some(Quantity::Holding));
        assert_eq!(p.release_cause(true, 1.2, 0.5), Some(Quantity::Stroke));
        assert_eq!(p.release_cause(true, 0.9, 0.9), None);
        assert_eq!(p.release_cause(false, 2.0, 2.0), None);
    }

    #[test]
    fn pipeline_memory_reattaches_and_tracks_the_balance() {
        let (c, p, s) = with("\"balance\":{\"time_constant\":10},", "");
        let settings = EvalSettings::from_config(&c);
        let body = sway(-0.05);
        // Attached: the balance moves 1 − e^(−dt/τ) of the way and the rest geometry follows.
        let mut m = s;
        p.advance_memory(&settings, &body, 1.0, &s, &mut m);
        let alpha = 1.0 - (-0.1f64).exp();
        assert!((m.balance[1] + 0.05 * alpha).abs() < 1e-15 && m.time == 1.0);
        assert_ne!(m.rest_pad, s.rest_pad);
        // Released long enough ago and within reach: re-attaches at the current pose.
        let released = PlatformState {
            attached: false,
            release_time: 0.0,
            ..s
        };
        let mut m = s;
        p.advance_memory(&settings, &body, 31.0, &released, &mut m);
        assert!(m.attached && m.attach_time == 31.0 && m.balance[1] == -0.05);
        let mut early = s;
        p.advance_memory(&settings, &body, 10.0, &released, &mut early);
        assert!(!early.attached);
    }

    #[test]
    fn pipeline_coefficients_map_the_levels_onto_the_ranges() {
        let (c, p, s, body) = setup("");
        let (mut levels, cfg) = ctl(&c);
        let control = Control {
            index: 0,
            config: &cfg,
            levels: &mut levels,
        };
        let co = p.coefficients(control, &sway(-0.2), &s).unwrap();
        assert_eq!(co.damp_level, 0.25);
        assert_eq!(co.damping, map_level(0.25, cfg.damping_range));
        assert_eq!(co.stiffness, map_level(0.75, cfg.stiffness_range));
        assert!((co.sd - 0.2 / cfg.allowable_excursion).abs() < 1e-12);
        let (mut levels, _) = ctl(&c);
        let control = Control {
            index: 0,
            config: &cfg,
            levels: &mut levels,
        };
        assert_eq!(p.coefficients(control, &body, &s).unwrap().sd, 0.0);
    }

    #[test]
    fn added_mass_is_symmetric_point_mass() {
        let (_, p, _, body) = setup("");
        let a = p.added_mass(&body);
        assert!((a - a.transpose()).norm() < 1e-9);
        assert_eq!(a[(0, 0)], 1.0e4);
        // r = (10, 25, −2): M_z from a_x is m·r_y... (r × a)_z = r_x a_y − r_y a_x.
        assert!((a[(5, 0)] + 1.0e4 * 25.0).abs() < 1e-6);
    }
}
