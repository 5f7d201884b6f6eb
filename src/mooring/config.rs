//! The plugin's JSON configuration: discovery, parsing and validation.
//!
//! All quantities are SI (m, s, N, N/m, N·s/m, kg, rad). Positions of the lower platforms'
//! joints are in FRA; positions on the hull (pad centre, pad joints) are in the structure's
//! definition coordinates (AQWA Deck 1), which coincide with FRA at the definition position.
//! Relative paths inside the file resolve from the configuration file's folder.
//!
//! Discovery order (first hit wins; the event log records which one was used):
//! 1. the file named by the environment variable `FUZZYMOOR_CONFIG` (an error if it is missing);
//! 2. `fuzzymoor.json` in the working directory (AQWA runs in the `.DAT`'s folder);
//! 3. `fuzzymoor.json` beside the `.DAT` named on the process's command line;
//! 4. `fuzzymoor.json` beside the plugin library itself.
//!
//! The environment variable `FUZZYMOOR_LOG_DIR` ([`LOG_DIR_ENV`]), when set,
//! overrides `log.dir`: every log file of the run goes there (tests and batch scripts use it to
//! keep logs out of the folder holding the configuration).

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::CoreError;

/// File name looked for in the working directory, beside the `.DAT` and beside the library.
pub const CONFIG_FILE_NAME: &str = "fuzzymoor.json";
/// Environment variable naming the configuration file explicitly.
pub const CONFIG_ENV: &str = "FUZZYMOOR_CONFIG";
/// Environment variable naming the folder of every log file of a run (overrides `log.dir`).
pub const LOG_DIR_ENV: &str = "FUZZYMOOR_LOG_DIR";
/// Largest number of drive legs per platform (fixed-size buffers keep MODE 1 allocation-free).
pub const MAX_LEGS: usize = 12;
/// Largest magnitude of a pad or joint coordinate (m): 100 km holds any real model, so a larger
/// value means wrong units.
pub const MAX_COORDINATE: f64 = 1.0e5;
/// Largest platform dimension (m): `height`, the joint-circle radii, `stroke_limit`, and every
/// leg length. A platform leg of a kilometre means wrong units or joints.
pub const MAX_PLATFORM_SIZE: f64 = 1.0e3;

/// Where the configuration search looks. [`ConfigSearch::from_process`] fills it from the
/// running process; tests build it by hand.
#[derive(Debug, Clone, Default)]
pub struct ConfigSearch {
    /// A file named by the front-end itself (e.g. a server's `--config`): used before every
    /// other rule, and an error if it is missing.
    pub explicit: Option<PathBuf>,
    /// Value of `FUZZYMOOR_CONFIG`, if set.
    pub env_path: Option<PathBuf>,
    /// The working directory.
    pub working_dir: Option<PathBuf>,
    /// The process's command-line arguments (searched for a `*.dat` file).
    pub args: Vec<OsString>,
    /// The folder holding the plugin library (`.so`/`.dll`).
    pub library_dir: Option<PathBuf>,
    /// Value of `FUZZYMOOR_LOG_DIR`, if set: overrides the configuration's `log.dir`.
    pub log_dir: Option<PathBuf>,
}

impl ConfigSearch {
    /// Search locations of the running process; `library_dir` comes from the ABI layer.
    #[must_use]
    pub fn from_process(library_dir: Option<PathBuf>) -> Self {
        Self {
            explicit: None,
            env_path: std::env::var_os(CONFIG_ENV)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            working_dir: std::env::current_dir().ok(),
            args: std::env::args_os().collect(),
            library_dir,
            log_dir: std::env::var_os(LOG_DIR_ENV)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
        }
    }

    /// Finds and loads the configuration, trying the locations in the documented order.
    ///
    /// # Errors
    /// [`CoreError::ConfigNotFound`] when no location has the file; read, parse and
    /// validation errors of the file that was found.
    pub fn load(&self) -> Result<LoadedConfig, CoreError> {
        let mut loaded = self.find()?;
        loaded.log_dir_override.clone_from(&self.log_dir);
        Ok(loaded)
    }

    fn find(&self) -> Result<LoadedConfig, CoreError> {
        for (p, source, by) in [
            (&self.explicit, ConfigSource::Explicit, "the caller"),
            (&self.env_path, ConfigSource::Environment, CONFIG_ENV),
        ] {
            let Some(p) = p else { continue };
            if !p.exists() {
                return Err(CoreError::ConfigIo {
                    path: p.clone(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        format!("named by {by} but not found"),
                    ),
                });
            }
            return LoadedConfig::read(p, source);
        }
        let mut tried = Vec::new();
        for (p, src) in self.candidates() {
            // Anything at the name counts as found: a directory or FIFO called
            // `fuzzymoor.json` is reported as what it is, not skipped as "not found".
            if p.exists() {
                return LoadedConfig::read(&p, src);
            }
            tried.push(p.display().to_string());
        }
        if tried.is_empty() {
            tried.push(format!("{CONFIG_ENV} unset, no working directory"));
        }
        Err(CoreError::ConfigNotFound {
            tried: tried.join("; "),
        })
    }

    /// The files the search tries after the explicit file and `FUZZYMOOR_CONFIG`, in order:
    /// `fuzzymoor.json` in the working directory, beside each `.DAT` on the command line,
    /// beside the library. The first that exists is used.
    #[must_use]
    pub fn candidates(&self) -> Vec<(PathBuf, ConfigSource)> {
        let mut candidates: Vec<(PathBuf, ConfigSource)> = Vec::new();
        if let Some(wd) = &self.working_dir {
            candidates.push((wd.join(CONFIG_FILE_NAME), ConfigSource::WorkingDir));
        }
        for a in self.args.iter().skip(1) {
            let p = Path::new(a);
            let p = if p.is_absolute() {
                p.to_path_buf()
            } else if let Some(wd) = &self.working_dir {
                wd.join(p)
            } else {
                p.to_path_buf()
            };
            // `RUN.DAT` (any case), or `RUN` naming an existing `RUN.DAT` / `RUN.dat` (AQWA
            // also accepts the run name without its extension).
            let is_dat = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("dat"))
                || ["DAT", "dat"].iter().any(|x| {
                    let mut q = p.clone().into_os_string();
                    q.push(".");
                    q.push(x);
                    Path::new(&q).is_file()
                });
            if is_dat && let Some(dir) = p.parent() {
                candidates.push((dir.join(CONFIG_FILE_NAME), ConfigSource::BesideDat));
            }
        }
        if let Some(ld) = &self.library_dir {
            candidates.push((ld.join(CONFIG_FILE_NAME), ConfigSource::BesideLibrary));
        }
        candidates
    }
}

/// Which discovery rule found the configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigSource {
    /// `FUZZYMOOR_CONFIG`.
    Environment,
    /// `./fuzzymoor.json`.
    WorkingDir,
    /// Beside the `.DAT` named on the command line.
    BesideDat,
    /// Beside the plugin library.
    BesideLibrary,
    /// Given directly by a caller (tests, harness).
    Explicit,
}

impl std::fmt::Display for ConfigSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Environment => "environment variable FUZZYMOOR_CONFIG",
            Self::WorkingDir => "working directory",
            Self::BesideDat => "beside the .DAT on the command line",
            Self::BesideLibrary => "beside the plugin library",
            Self::Explicit => "given explicitly",
        })
    }
}

/// A parsed and validated configuration with its origin.
#[derive(Debug, Clone)]
pub struct LoadedConfig {
    /// The configuration file.
    pub path: PathBuf,
    /// Its folder (base of relative paths).
    pub dir: PathBuf,
    /// How it was found.
    pub source: ConfigSource,
    /// The content.
    pub config: Config,
    /// `FUZZYMOOR_LOG_DIR` when set: replaces `config.log.dir` (see [`LoadedConfig::log_dir`]).
    pub log_dir_override: Option<PathBuf>,
}

impl LoadedConfig {
    /// Reads, parses and validates one configuration file: a regular UTF-8 file (a leading
    /// byte-order mark is dropped) of at most [`super::files::MAX_CONFIG_BYTES`]; a directory,
    /// FIFO or device is an error naming what it is, and is never read.
    ///
    /// # Errors
    /// [`CoreError::ConfigIo`], [`CoreError::ConfigParse`], [`CoreError::ConfigInvalid`].
    pub fn read(path: &Path, source: ConfigSource) -> Result<Self, CoreError> {
        let text = super::files::read_text(path, super::files::MAX_CONFIG_BYTES).map_err(|e| {
            CoreError::ConfigIo {
                path: path.to_path_buf(),
                source: e,
            }
        })?;
        Self::parse(&text, path, source)
    }

    /// Parses and validates configuration text; `path` names it in errors and gives the base
    /// folder of relative paths.
    ///
    /// # Errors
    /// [`CoreError::ConfigParse`] (with line and column), [`CoreError::ConfigInvalid`].
    pub fn parse(text: &str, path: &Path, source: ConfigSource) -> Result<Self, CoreError> {
        let config: Config = serde_json::from_str(text).map_err(|e| CoreError::ConfigParse {
            path: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: strip_position(&e.to_string()),
        })?;
        let dir = path
            .parent()
            .map(|p| {
                if p.as_os_str().is_empty() {
                    PathBuf::from(".")
                } else {
                    p.to_path_buf()
                }
            })
            .unwrap_or_else(|| PathBuf::from("."));
        let loaded = Self {
            path: path.to_path_buf(),
            dir,
            source,
            config,
            log_dir_override: None,
        };
        loaded.config.validate(&loaded.path)?;
        Ok(loaded)
    }

    /// The folder of the run's log files: `FUZZYMOOR_LOG_DIR` when set (relative to the
    /// working directory), else `log.dir` resolved from the configuration's folder.
    #[must_use]
    pub fn log_dir(&self) -> PathBuf {
        match &self.log_dir_override {
            Some(d) => d.clone(),
            None => self.resolve(&self.config.log.dir),
        }
    }

    /// Resolves a path from the file against the configuration's folder.
    #[must_use]
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }
}

/// serde_json appends " at line L column C"; the error type carries them separately.
fn strip_position(s: &str) -> String {
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s.to_string(),
    }
}

/// Root of `fuzzymoor.json`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Free-text notes (ignored by the plugin; used to document sizing in the file itself).
    #[serde(default)]
    pub notes: Vec<String>,
    /// The controller: FIS or constant levels, SD/rate definition, coefficient ranges.
    #[serde(default)]
    pub controller: ControllerConfig,
    /// Balance pose tracking.
    #[serde(default)]
    pub balance: BalanceConfig,
    /// Time over which forces ramp in from 0 to 100 % after MODE 0 and after a re-attach (s);
    /// 0 switches the ramp off. Default 20 s: AQWA-Librium's equilibrium does not include DLL
    /// forces, so a start-up transient is expected (an inference: AQWA calls `user_force` only
    /// from Aqwa-Drift and Aqwa-Naut, ANSYS Aqwa Reference Manual, chapter 30 "External Force
    /// Calculation").
    #[serde(default = "default_ramp")]
    pub ramp_time: f64,
    /// Physical limits active (leg force saturation, stroke and holding-capacity release).
    /// `false` keeps the force linear (used to verify the spring-damper); alarms still report.
    #[serde(default = "default_true")]
    pub limits: bool,
    /// Alarm thresholds.
    #[serde(default)]
    pub alarms: AlarmConfig,
    /// Return the moving platforms' mass as added mass (default off: no added mass is returned
    /// unless asked for).
    #[serde(default)]
    pub add_mass: bool,
    /// Log files.
    #[serde(default)]
    pub log: LogConfig,
    /// The platform units (at least one).
    pub platforms: Vec<PlatformConfig>,
}

fn default_ramp() -> f64 {
    20.0
}
fn default_true() -> bool {
    true
}

/// How the FIS outputs become coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerMode {
    /// Evaluate the `.fis` every call.
    Fis,
    /// Fixed levels `damp_level` / `resilience_level` (the "passive" reference).
    Constant,
}

/// Which output values of the FIS map to level 0 and level 1 (and so to `c_min`/`c_max`,
/// `k_min`/`k_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputScaling {
    /// The smallest and largest output the FIS actually produces, found at MODE 0 by
    /// evaluating it on a 61 × 61 grid over the SD and rate input ranges (default). A Mamdani
    /// centroid never reaches the ends of its output range (the shipped 5x5 controller gives
    /// about [0.08, 0.92] of [0, 1]), so this makes the configured extremes reachable.
    Attained,
    /// The output variable's declared `Range` (MATLAB's `[min max]`).
    Range,
}

impl OutputScaling {
    /// The configuration's spelling (`"attained"`, `"range"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Attained => "attained",
            Self::Range => "range",
        }
    }
}

/// Which deviation of the pad feeds the SD input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviationKind {
    /// Norm of the pad centre's translational deviation (default).
    Translation,
    /// |deviation| along FRA X (surge direction).
    X,
    /// |deviation| along FRA Y (sway direction, toward the quay).
    Y,
    /// |deviation| along FRA Z (heave).
    Z,
    /// Norm of the structure's Euler-angle deviation (rad) over `allowable_rotation`.
    Rotation,
}

/// Controller settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// `"fis"` or `"constant"`.
    pub mode: ControllerMode,
    /// The `.fis` file (relative to the configuration's folder).
    pub fis: PathBuf,
    /// Output sample points of the Mamdani defuzzifier (MATLAB default 101).
    pub fis_points: usize,
    /// Name of the FIS input fed with SD.
    pub input_sd: String,
    /// Name of the FIS input fed with rate.
    pub input_rate: String,
    /// Name of the FIS output mapped to leg damping.
    pub output_damping: String,
    /// Name of the FIS output mapped to leg stiffness.
    pub output_stiffness: String,
    /// Constant mode: damping level in [0, 1].
    pub damp_level: f64,
    /// Constant mode: stiffness (resilience) level in [0, 1].
    pub resilience_level: f64,
    /// SD definition.
    pub deviation: DeviationKind,
    /// Pad excursion giving SD = 1 (m).
    pub allowable_excursion: f64,
    /// Rotation giving SD = 1 for `deviation = "rotation"` (rad).
    pub allowable_rotation: f64,
    /// rate = d(SD)/dt × this time scale (s); rate = ±1 is the FIS's full range.
    pub rate_time_scale: f64,
    /// Which FIS output values map to level 0 and 1: `"attained"` (default) or `"range"`.
    pub output_scaling: OutputScaling,
    /// Leg damping at level 0 and level 1, [c_min, c_max] (N·s/m).
    pub damping_range: [f64; 2],
    /// Leg stiffness at level 0 and level 1, [k_min, k_max] (N/m).
    pub stiffness_range: [f64; 2],
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            mode: ControllerMode::Fis,
            fis: PathBuf::from("active_mooring_5x5.fis"),
            fis_points: 101,
            input_sd: "SD".into(),
            input_rate: "rate".into(),
            output_damping: "Damp".into(),
            output_stiffness: "Resilience".into(),
            damp_level: 0.5,
            resilience_level: 0.5,
            deviation: DeviationKind::Translation,
            output_scaling: OutputScaling::Attained,
            // SD = 1 ("big") at 0.6 m: 80 % of the default 0.75 m stroke, inside the ±0.5–1.0 m
            // stroke range assumed for automated-mooring units (an assumption; no product data
            // sheet found gives unit strokes).
            allowable_excursion: 0.6,
            // 2° = PIANC WG24 (1995) roll/pitch/yaw limit for gas tankers (PIANC, "Criteria for
            // movements of moored ships in harbours: a practical guide", 1995).
            allowable_rotation: 2.0_f64.to_radians(),
            // rate = 1 at 0.3 m/s pad speed with the default 0.6 m excursion (PIANC 1995
            // velocity criteria 0.3–0.6 m/s, quoted for ships of about 1000–8000 DWT):
            // 0.6 m / 0.3 m/s = 2 s.
            rate_time_scale: 2.0,
            // Sized for the default hexapod (Σu_n² = 3.02 along the pad normal) and the 300 kN
            // pad (an assumed capacity): k_max·3.02·0.6 m = 190 kN = 63 % of the capacity at
            // SD = 1, below the 70 % alarm; c_max·3.02·0.3 m/s = 91 kN. See fis/lng_berth.json.
            damping_range: [5.0e3, 1.0e5],
            stiffness_range: [1.0e4, 1.05e5],
        }
    }
}

/// Balance pose settings.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct BalanceConfig {
    /// Time constant (s) of a first-order filter moving the balance pose toward the actual
    /// pose (tide and draft changes during cargo transfer); 0 = fixed balance pose.
    pub time_constant: f64,
}

/// Alarm thresholds as fractions of the capacity (stroke, leg force, pad holding).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AlarmConfig {
    /// First-stage alarm (default 0.7; an assumption, no product data sheet found gives
    /// alarm thresholds).
    pub warning: f64,
    /// Second-stage alarm (default 0.9; an assumption, as for the first stage).
    pub critical: f64,
}

impl Default for AlarmConfig {
    fn default() -> Self {
        Self {
            warning: 0.7,
            critical: 0.9,
        }
    }
}

/// Log settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogConfig {
    /// Folder for the log files (relative to the configuration's folder).
    pub dir: PathBuf,
    /// File-name prefix; files are `<prefix>-<UTC date-time>-p<pid>-<n>.{events.log,csv}` (plus the front-end's own, e.g. `.diag.csv`).
    pub prefix: String,
    /// Write the per-step CSV (committed predictor steps only).
    pub csv: bool,
    /// Write one CSV row every `decimation` committed steps (≥ 1).
    pub decimation: u32,
    /// Diagnostic mode: the front-end logs every call's raw arguments.
    pub diagnostic: bool,
}

impl Default for LogConfig {
    fn default() -> Self {
        Self {
            dir: PathBuf::from("."),
            prefix: "fuzzymoor".into(),
            csv: true,
            decimation: 1,
            diagnostic: false,
        }
    }
}

/// Passive friction of the auxiliary branches, lumped along each drive leg's axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionConfig {
    /// Coulomb friction force per leg (N); 0 = off.
    pub force: f64,
    /// Velocity scale of the smooth Coulomb law `F·tanh(L̇/v)` (m/s).
    pub velocity: f64,
}

impl Default for FrictionConfig {
    fn default() -> Self {
        // Assumption (no source found): 2 kN per branch, ~2 % of the leg capacity, a usual
        // order for hydraulic cylinder seal friction.
        Self {
            force: 2.0e3,
            velocity: 0.01,
        }
    }
}

/// Suction pad.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PadConfig {
    /// Suction holding capacity normal to the hull (N). Default 300 kN, the middle of
    /// 200–400 kN assumed for the simulated platforms (an assumption; the Cavotec MoorMaster
    /// MM200 unit is quoted with a suction force of up to 20 t).
    pub normal_capacity: f64,
    /// Friction coefficient pad–hull for the shear capacity (assumed range 0.5–0.7).
    pub friction_coefficient: f64,
    /// Time after a release before the pad re-attaches (s); negative = never. Re-attachment
    /// also needs every leg within the warning fraction of its stroke; the pad then grips at
    /// the current pose (new balance pose) and the force ramps in again.
    /// Default 30 s: "moor in ~30 s" (Cavotec MoorMaster, per Cavotec and Busch Vacuum product
    /// descriptions).
    pub reattach_delay: f64,
    /// Radius of the circular pad's contact rim (m), for the pad's moment (peel) capacity;
    /// `null` (default) = no moment check. A pad pressed on the hull by its holding force
    /// `N` and pulled by `P` tips about its rim when the bending moment exceeds
    /// `radius × (N − P)`: the contact reaction `N − P` can move at most to the rim
    /// (see [`PadConfig::moment_capacity`]).
    pub radius: Option<f64>,
}

impl Default for PadConfig {
    fn default() -> Self {
        Self {
            normal_capacity: 3.0e5,
            friction_coefficient: 0.6,
            reattach_delay: 30.0,
            radius: None,
        }
    }
}

impl PadConfig {
    /// Bending-moment capacity of the pad (N·m) under a normal pull `pull` (N, positive away
    /// from the hull): `radius × (normal_capacity − pull)`, ≥ 0; `None` without a radius.
    ///
    /// Derivation: the suction (or any holding) force `N` presses the pad's rim on the hull
    /// plating; under a pull `P` the rim carries the contact reaction `N − P`. A bending moment
    /// `M` about an axis in the pad plane shifts that reaction's resultant off the centre by
    /// `M / (N − P)`; the pad starts to peel when the resultant reaches the rim, at distance
    /// `radius` from the centre.
    #[must_use]
    pub fn moment_capacity(&self, pull: f64) -> Option<f64> {
        self.radius
            .map(|a| a * (self.normal_capacity - pull).max(0.0))
    }
}

/// Mechanical end stops at both ends of a drive leg's stroke: past the stroke limit the leg
/// carries load through a stiff spring-damper into the structure instead of releasing the pad.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndStopConfig {
    /// Stiffness of the stop per leg (N/m), acting on the overtravel beyond the stroke limit.
    pub stiffness: f64,
    /// Damping of the stop per leg (N·s/m), acting on the overtravel rate while engaged. The
    /// stop only pushes back (unilateral): its force never pulls the leg onto the stop.
    pub damping: f64,
}

/// One platform unit: a hexapod of drive legs between the quay and a suction pad on the hull.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    /// Name used in logs, e.g. "#1".
    pub name: String,
    /// AQWA structure number (1-based) holding the pad.
    #[serde(default = "default_structure")]
    pub structure: i64,
    /// Pad centre on the hull, definition coordinates (m).
    pub pad_centre: [f64; 3],
    /// Unit hull normal at the pad pointing from the hull toward the quay (definition axes).
    pub pad_normal: [f64; 3],
    /// Explicit upper (pad) joints, definition coordinates (m); with `base_joints`.
    #[serde(default)]
    pub pad_joints: Option<Vec<[f64; 3]>>,
    /// Explicit lower (quay) joints in FRA (m); leg i joins `base_joints[i]` to `pad_joints[i]`.
    #[serde(default)]
    pub base_joints: Option<Vec<[f64; 3]>>,
    /// Generated hexapod: distance from pad plane to base plane along the normal (m).
    /// Default 3 m: the hull–quay gap of the seed paper §4.2.
    #[serde(default = "default_height")]
    pub height: f64,
    /// Generated hexapod: radius of the pad joint circle (m).
    #[serde(default = "default_pad_radius")]
    pub pad_radius: f64,
    /// Generated hexapod: radius of the base joint circle (m).
    #[serde(default = "default_base_radius")]
    pub base_radius: f64,
    /// Generated hexapod: angular spacing of the two joints of a pair on the pad (deg).
    #[serde(default = "default_spread")]
    pub pad_spread_deg: f64,
    /// Generated hexapod: angular spacing of the two joints of a pair on the base (deg).
    #[serde(default = "default_spread")]
    pub base_spread_deg: f64,
    /// Stroke limit ± from mid-stroke (m). Default 0.75 m (middle of an assumed ±0.5–1.0 m).
    #[serde(default = "default_stroke")]
    pub stroke_limit: f64,
    /// Axial force capacity of one drive leg (N); the force saturates there. The default of
    /// both [`PlatformConfig::push_capacity`] and [`PlatformConfig::pull_capacity`].
    #[serde(default = "default_leg_capacity")]
    pub leg_capacity: f64,
    /// Push (compression) capacity of one drive leg (N); `null` = `leg_capacity`.
    #[serde(default)]
    pub push_capacity: Option<f64>,
    /// Pull (tension) capacity of one drive leg (N); `null` = `leg_capacity`.
    #[serde(default)]
    pub pull_capacity: Option<f64>,
    /// End stops at the stroke limits; `null` (default) = none: a leg past its stroke limit
    /// releases the pad.
    #[serde(default)]
    pub end_stop: Option<EndStopConfig>,
    /// Preload (N): the constant force the unit exerts on the hull along −`pad_normal`
    /// (positive pushes the hull away from the quay), shared by the drive legs as one equal
    /// axial force (constant pressure in every drive branch). Default 0 = none.
    #[serde(default)]
    pub preload: f64,
    /// Passive friction of the auxiliary branches.
    #[serde(default)]
    pub friction: FrictionConfig,
    /// Suction pad.
    #[serde(default)]
    pub pad: PadConfig,
    /// Moving (upper platform + pad) mass returned as added mass when `add_mass` is on (kg).
    #[serde(default = "default_moving_mass")]
    pub moving_mass: f64,
    /// Balance pose of the structure (X, Y, Z, RX, RY, RZ in FRA, m and rad); default: the
    /// POSITION at MODE 0.
    #[serde(default)]
    pub balance_pose: Option<[f64; 6]>,
}

fn default_structure() -> i64 {
    1
}
fn default_height() -> f64 {
    3.0
}
fn default_pad_radius() -> f64 {
    1.2
}
fn default_base_radius() -> f64 {
    // 3.8 m with the 1.2 m pad circle and 3 m height inclines the legs 45° to the pad normal:
    // Σu_n² = 3.02, Σu_t² = 1.49 per tangential axis, so the pad is held in surge and heave
    // with half its sway stiffness, the surge : sway ratio of conventional lines (3 MN/m : 6 MN/m,
    // derived here for a 16-line HMPE layout read from the seed paper's 3:3:2:2 arrangement);
    // real units restrain in three axes (the Cavotec MoorMaster arm moves through three axes).
    3.8
}
fn default_spread() -> f64 {
    20.0
}
fn default_stroke() -> f64 {
    0.75
}
fn default_leg_capacity() -> f64 {
    // Default hexapod, k_max = 105 kN/m at the 0.75 m stroke limit: 79 kN, plus c_max =
    // 100 kN·s/m at 0.3 m/s × 0.709 (leg cosine): 21 kN → 100 kN peak; 120 kN leaves margin and
    // 6 legs (510 kN along the normal) exceed the 300 kN pad, so the pad, not a leg, limits.
    1.2e5
}
fn default_moving_mass() -> f64 {
    // Assumption (no source found): upper platform + pad of a 300 kN unit, 10 t.
    1.0e4
}

impl PlatformConfig {
    /// Push (compression) capacity of one drive leg (N): `push_capacity`, else `leg_capacity`.
    #[must_use]
    pub fn push_capacity(&self) -> f64 {
        self.push_capacity.unwrap_or(self.leg_capacity)
    }

    /// Pull (tension) capacity of one drive leg (N): `pull_capacity`, else `leg_capacity`.
    #[must_use]
    pub fn pull_capacity(&self) -> f64 {
        self.pull_capacity.unwrap_or(self.leg_capacity)
    }

    /// Leg joints `(pad joint in definition coordinates, base joint in FRA)`, generated for a
    /// standard hexapod when no explicit joints are given.
    ///
    /// Generated layout: three joint pairs on each circle; pad pairs centred at 0°, 120°, 240°,
    /// base pairs offset by 60°, each leg joining a pad joint to the nearer joint of the
    /// neighbouring base pair (the classic Stewart zig-zag). Angles are measured in the pad
    /// plane from `t1 = normalise(n × Z)` (X for a port-side pad, n = +Y) toward `t2 = t1 × n`.
    #[must_use]
    pub fn joints(&self) -> Vec<([f64; 3], [f64; 3])> {
        if let (Some(p), Some(b)) = (&self.pad_joints, &self.base_joints) {
            return p.iter().copied().zip(b.iter().copied()).collect();
        }
        let n = normalise(self.pad_normal);
        let mut t1 = cross(n, [0.0, 0.0, 1.0]);
        if norm(t1) < 1e-6 {
            t1 = cross(n, [1.0, 0.0, 0.0]);
        }
        let t1 = normalise(t1);
        let t2 = cross(t1, n);
        let c = self.pad_centre;
        let base_c = [
            c[0] + self.height * n[0],
            c[1] + self.height * n[1],
            c[2] + self.height * n[2],
        ];
        let on_circle = |centre: [f64; 3], r: f64, deg: f64| {
            let (s, co) = deg.to_radians().sin_cos();
            [
                centre[0] + r * (co * t1[0] + s * t2[0]),
                centre[1] + r * (co * t1[1] + s * t2[1]),
                centre[2] + r * (co * t1[2] + s * t2[2]),
            ]
        };
        let (sp, sb) = (self.pad_spread_deg / 2.0, self.base_spread_deg / 2.0);
        // Leg 2k joins pad angle φ_k + sp to base angle φ_k + 60° − sb; leg 2k+1 joins
        // φ_k − sp to φ_k − 60° + sb.
        let mut out = Vec::with_capacity(6);
        for k in 0..3 {
            let phi = 120.0 * f64::from(k);
            out.push((
                on_circle(c, self.pad_radius, phi + sp),
                on_circle(base_c, self.base_radius, phi + 60.0 - sb),
            ));
            out.push((
                on_circle(c, self.pad_radius, phi - sp),
                on_circle(base_c, self.base_radius, phi - 60.0 + sb),
            ));
        }
        out
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn normalise(a: [f64; 3]) -> [f64; 3] {
    let l = norm(a);
    [a[0] / l, a[1] / l, a[2] / l]
}

/// A length in an error message: plain decimals up to a million, scientific notation above
/// (`1e300`, not a 301-digit number).
pub struct Metres(pub f64);

impl std::fmt::Display for Metres {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.abs() < 1e6 {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// A finite number > 0 at `key`.
fn positive(path: &Path, key: &str, v: f64) -> Result<(), CoreError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CoreError::ConfigInvalid {
            path: path.to_path_buf(),
            key: key.into(),
            message: format!("must be a finite number > 0, got {v}"),
        })
    }
}

/// A finite number >= 0 at `key`.
fn non_negative(path: &Path, key: &str, v: f64) -> Result<(), CoreError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(CoreError::ConfigInvalid {
            path: path.to_path_buf(),
            key: key.into(),
            message: format!("must be a finite number >= 0, got {v}"),
        })
    }
}

/// Adds the platform's name to a validation error of one of its keys.
fn name_platform(e: CoreError, name: &str) -> CoreError {
    match e {
        CoreError::ConfigInvalid { path, key, message } => CoreError::ConfigInvalid {
            path,
            key,
            message: format!("{message} (platform '{name}')"),
        },
        other => other,
    }
}

impl Config {
    /// Checks every value against its documented range.
    ///
    /// # Errors
    /// [`CoreError::ConfigInvalid`] naming the key.
    pub fn validate(&self, path: &Path) -> Result<(), CoreError> {
        let bad = |key: String, message: String| CoreError::ConfigInvalid {
            path: path.to_path_buf(),
            key,
            message,
        };
        let pos = |key: &str, v: f64| positive(path, key, v);
        let nonneg = |key: &str, v: f64| non_negative(path, key, v);
        let unit = |key: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(key.into(), format!("must be in [0, 1], got {v}")))
            }
        };
        let c = &self.controller;
        unit("controller.damp_level", c.damp_level)?;
        unit("controller.resilience_level", c.resilience_level)?;
        pos("controller.allowable_excursion", c.allowable_excursion)?;
        pos("controller.allowable_rotation", c.allowable_rotation)?;
        pos("controller.rate_time_scale", c.rate_time_scale)?;
        if !(2..=100_000).contains(&c.fis_points) {
            return Err(bad(
                "controller.fis_points".into(),
                format!("must be in 2..=100000, got {}", c.fis_points),
            ));
        }
        for (key, r) in [
            ("controller.damping_range", c.damping_range),
            ("controller.stiffness_range", c.stiffness_range),
        ] {
            nonneg(key, r[0])?;
            nonneg(key, r[1])?;
            if r[1] < r[0] {
                return Err(bad(key.into(), format!("max {} < min {}", r[1], r[0])));
            }
        }
        nonneg("balance.time_constant", self.balance.time_constant)?;
        nonneg("ramp_time", self.ramp_time)?;
        let a = &self.alarms;
        if !(a.warning > 0.0 && a.warning <= a.critical && a.critical <= 1.0) {
            return Err(bad(
                "alarms".into(),
                format!(
                    "need 0 < warning <= critical <= 1, got {} / {}",
                    a.warning, a.critical
                ),
            ));
        }
        if self.log.decimation == 0 {
            return Err(bad("log.decimation".into(), "must be >= 1".into()));
        }
        if self.log.prefix.is_empty()
            || self
                .log
                .prefix
                .chars()
                .any(|ch| !(ch.is_ascii_alphanumeric() || "-_.".contains(ch)))
        {
            return Err(bad(
                "log.prefix".into(),
                "must be non-empty ASCII letters, digits, '-', '_' or '.'".into(),
            ));
        }
        if self.platforms.is_empty() {
            return Err(bad(
                "platforms".into(),
                "at least one platform needed".into(),
            ));
        }
        for (i, p) in self.platforms.iter().enumerate() {
            self.validate_platform(i, p, path)
                .map_err(|e| name_platform(e, &p.name))?;
        }
        Ok(())
    }

    /// Checks platform `i` of the configuration at `path` (geometry first: a platform whose
    /// derived joints or leg lengths are not finite and sane is refused here, before any step).
    fn validate_platform(
        &self,
        i: usize,
        p: &PlatformConfig,
        path: &Path,
    ) -> Result<(), CoreError> {
        let k = |s: &str| format!("platforms[{i}].{s}");
        let bad = |key: String, message: String| CoreError::ConfigInvalid {
            path: path.to_path_buf(),
            key,
            message,
        };
        let pos = |key: &str, v: f64| positive(path, key, v);
        let nonneg = |key: &str, v: f64| non_negative(path, key, v);
        let size = |key: &str, v: f64| {
            if v <= MAX_PLATFORM_SIZE {
                Ok(())
            } else {
                Err(bad(
                    key.into(),
                    format!(
                        "{} m is above {MAX_PLATFORM_SIZE} m: wrong units?",
                        Metres(v)
                    ),
                ))
            }
        };
        let coordinates = |key: &str, v: &[f64; 3]| {
            if v.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
                Ok(())
            } else {
                Err(bad(
                    key.into(),
                    format!(
                        "coordinates must be finite and within ±{MAX_COORDINATE} m, got {v:?}: wrong units?"
                    ),
                ))
            }
        };
        if p.structure < 1 {
            return Err(bad(
                k("structure"),
                format!("must be >= 1, got {}", p.structure),
            ));
        }
        for (name, v) in [("pad_centre", p.pad_centre), ("pad_normal", p.pad_normal)] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(bad(k(name), "must be finite".into()));
            }
        }
        coordinates(&k("pad_centre"), &p.pad_centre)?;
        let n = norm(p.pad_normal);
        if !n.is_finite() {
            return Err(bad(
                k("pad_normal"),
                format!(
                    "its length overflows ({:?}): give a direction such as a unit vector",
                    p.pad_normal
                ),
            ));
        }
        if n < 1e-9 {
            return Err(bad(k("pad_normal"), "must be a non-zero vector".into()));
        }
        match (&p.pad_joints, &p.base_joints) {
            (None, None) => {
                for (key, v) in [
                    ("height", p.height),
                    ("pad_radius", p.pad_radius),
                    ("base_radius", p.base_radius),
                ] {
                    pos(&k(key), v)?;
                    size(&k(key), v)?;
                }
                nonneg(&k("pad_spread_deg"), p.pad_spread_deg)?;
                nonneg(&k("base_spread_deg"), p.base_spread_deg)?;
                if p.pad_spread_deg >= 120.0 || p.base_spread_deg >= 120.0 {
                    return Err(bad(k("pad_spread_deg"), "spreads must be < 120°".into()));
                }
            }
            (Some(pj), Some(bj)) => {
                if pj.len() != bj.len() || pj.is_empty() || pj.len() > MAX_LEGS {
                    return Err(bad(
                        k("pad_joints"),
                        format!(
                            "pad_joints ({}) and base_joints ({}) need the same length in 1..={MAX_LEGS}",
                            pj.len(),
                            bj.len()
                        ),
                    ));
                }
                if pj.iter().chain(bj.iter()).flatten().any(|x| !x.is_finite()) {
                    return Err(bad(
                        k("pad_joints"),
                        "joint coordinates must be finite".into(),
                    ));
                }
                for (key, joints) in [("pad_joints", pj), ("base_joints", bj)] {
                    for (j, x) in joints.iter().enumerate() {
                        coordinates(&k(&format!("{key}[{j}]")), x)?;
                    }
                }
            }
            _ => {
                return Err(bad(
                    k("pad_joints"),
                    "give both pad_joints and base_joints, or neither".into(),
                ));
            }
        }
        // The derived hexapod: every joint and leg length must come out finite and sane.
        for (j, (pj, bj)) in p.joints().iter().enumerate() {
            let leg = k(&format!("leg {}", j + 1));
            if pj.iter().chain(bj).any(|x| !x.is_finite()) {
                return Err(bad(
                    leg,
                    format!("the generated joints are not finite (pad {pj:?}, base {bj:?})"),
                ));
            }
            let d = [bj[0] - pj[0], bj[1] - pj[1], bj[2] - pj[2]];
            let length = norm(d);
            if length.is_nan() || length < 1e-3 {
                return Err(bad(
                    leg,
                    "pad and base joints coincide (leg length < 1 mm)".into(),
                ));
            }
            if length.is_nan() || length > MAX_PLATFORM_SIZE {
                return Err(bad(
                    leg,
                    format!(
                        "leg length {} m is above {MAX_PLATFORM_SIZE} m: wrong units or joints?",
                        Metres(length)
                    ),
                ));
            }
        }
        pos(&k("stroke_limit"), p.stroke_limit)?;
        size(&k("stroke_limit"), p.stroke_limit)?;
        pos(&k("leg_capacity"), p.leg_capacity)?;
        pos(&k("push_capacity"), p.push_capacity())?;
        pos(&k("pull_capacity"), p.pull_capacity())?;
        if let Some(es) = &p.end_stop {
            pos(&k("end_stop.stiffness"), es.stiffness)?;
            nonneg(&k("end_stop.damping"), es.damping)?;
        }
        if !p.preload.is_finite() {
            return Err(bad(k("preload"), "must be finite".into()));
        }
        if let Some(a) = p.pad.radius {
            pos(&k("pad.radius"), a)?;
        }
        nonneg(&k("friction.force"), p.friction.force)?;
        pos(&k("friction.velocity"), p.friction.velocity)?;
        pos(&k("pad.normal_capacity"), p.pad.normal_capacity)?;
        pos(&k("pad.friction_coefficient"), p.pad.friction_coefficient)?;
        if !p.pad.reattach_delay.is_finite() {
            return Err(bad(k("pad.reattach_delay"), "must be finite".into()));
        }
        nonneg(&k("moving_mass"), p.moving_mass)?;
        if let Some(b) = p.balance_pose
            && b.iter().any(|x| !x.is_finite())
        {
            return Err(bad(k("balance_pose"), "must be finite".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str =
        r##"{"platforms":[{"name":"#1","pad_centre":[0,25,3],"pad_normal":[0,1,0]}]}"##;

    #[test]
    fn defaults_and_generated_hexapod() {
        let c = LoadedConfig::parse(MIN, Path::new("/x/fuzzymoor.json"), ConfigSource::Explicit)
            .unwrap();
        assert_eq!(c.dir, Path::new("/x"));
        let j = c.config.platforms[0].joints();
        assert_eq!(j.len(), 6);
        for (p, b) in &j {
            assert!(
                (p[1] - 25.0).abs() < 1e-12,
                "pad joints on the hull plane y = 25"
            );
            assert!(
                (b[1] - 28.0).abs() < 1e-12,
                "base joints 3 m further toward the quay"
            );
        }
        assert_eq!(c.resolve(Path::new("a.fis")), Path::new("/x/a.fis"));
    }

    #[test]
    fn parse_error_names_line_and_column() {
        let text = "{\n  \"platforms\": [],\n  \"bogus\": 1\n}";
        let e = LoadedConfig::parse(text, Path::new("c.json"), ConfigSource::Explicit).unwrap_err();
        match &e {
            CoreError::ConfigParse { line, .. } => assert_eq!(*line, 3),
            other => panic!("unexpected {other}"),
        }
        assert!(e.to_string().starts_with("c.json:3:"), "{e}");
    }

    #[test]
    fn invalid_value_names_key() {
        let text = MIN.replace(
            "\"pad_normal\":[0,1,0]",
            "\"pad_normal\":[0,1,0],\"stroke_limit\":-1",
        );
        let e =
            LoadedConfig::parse(&text, Path::new("c.json"), ConfigSource::Explicit).unwrap_err();
        assert!(e.to_string().contains("platforms[0].stroke_limit"), "{e}");
        assert!(matches!(e, CoreError::ConfigInvalid { .. }), "{e:?}");
    }

    /// The validation error of [`MIN`] with `extra` added to its platform.
    fn platform_error(extra: &str) -> String {
        let text = MIN.replace(
            "\"pad_normal\":[0,1,0]",
            &format!("\"pad_normal\":[0,1,0],{extra}"),
        );
        let e = LoadedConfig::parse(&text, Path::new("c.json"), ConfigSource::Explicit)
            .expect_err(extra);
        assert!(matches!(e, CoreError::ConfigInvalid { .. }), "{e:?}");
        e.to_string()
    }

    #[test]
    fn absurd_geometry_is_refused_naming_the_field_and_the_platform() {
        for (extra, needle) in [
            (
                "\"height\":1e300",
                "platforms[0].height: 1e300 m is above 1000 m",
            ),
            (
                "\"pad_radius\":5e3",
                "platforms[0].pad_radius: 5000 m is above",
            ),
            ("\"base_radius\":1e308", "platforms[0].base_radius"),
            ("\"stroke_limit\":1e9", "platforms[0].stroke_limit"),
        ] {
            let e = platform_error(extra);
            assert!(
                e.contains(needle) && e.ends_with("(platform '#1')"),
                "{extra}: {e}"
            );
        }
        let text = MIN.replace("[0,25,3]", "[1e300,25,3]");
        let e = LoadedConfig::parse(&text, Path::new("c.json"), ConfigSource::Explicit)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("platforms[0].pad_centre: coordinates must be finite and within"),
            "{e}"
        );
        // A normal whose length overflows gave NaN joints (and a non-finite force every step).
        let text = MIN.replace("[0,1,0]", "[1e300,1e300,0]");
        let e = LoadedConfig::parse(&text, Path::new("c.json"), ConfigSource::Explicit)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("platforms[0].pad_normal: its length overflows") && e.contains("'#1'"),
            "{e}"
        );
        // A large but representable normal is still a direction.
        let text = MIN.replace("[0,1,0]", "[0,1e150,0]");
        let c = LoadedConfig::parse(&text, Path::new("c.json"), ConfigSource::Explicit).unwrap();
        assert!(
            c.config.platforms[0]
                .joints()
                .iter()
                .flat_map(|(p, b)| p.iter().chain(b))
                .all(|x| x.is_finite())
        );
        let joints = "\"pad_joints\":[[0,25,3]],\"base_joints\":[[0,2e3,3]]";
        let e = platform_error(joints);
        assert!(
            e.contains("platforms[0].leg 1: leg length 1975 m is above 1000 m"),
            "{e}"
        );
        let joints = "\"pad_joints\":[[0,25,3]],\"base_joints\":[[0,1e6,3]]";
        let e = platform_error(joints);
        assert!(
            e.contains("platforms[0].base_joints[0]: coordinates must be"),
            "{e}"
        );
    }

    #[test]
    fn discovery_order() {
        let dir = std::env::temp_dir().join(format!("fm-cfg-{}", std::process::id()));
        let (wd, dat, lib) = (dir.join("wd"), dir.join("dat"), dir.join("lib"));
        for d in [&wd, &dat, &lib] {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(lib.join(CONFIG_FILE_NAME), MIN).unwrap();
        let mut s = ConfigSearch {
            explicit: None,
            env_path: None,
            working_dir: Some(wd.clone()),
            args: vec![
                "aqwa.exe".into(),
                "/nowind".into(),
                dat.join("RUN.DAT").into(),
            ],
            library_dir: Some(lib.clone()),
            log_dir: None,
        };
        let l = s.load().unwrap();
        assert_eq!(l.source, ConfigSource::BesideLibrary);
        assert_eq!(l.path, lib.join(CONFIG_FILE_NAME));
        assert_eq!(
            l.log_dir(),
            lib.join("."),
            "log.dir '.' = the config's folder"
        );
        std::fs::write(dat.join(CONFIG_FILE_NAME), MIN).unwrap();
        assert_eq!(s.load().unwrap().source, ConfigSource::BesideDat);
        // The run name without its extension also finds the .DAT's folder.
        std::fs::write(dat.join("RUN.DAT"), "").unwrap();
        s.args[2] = dat.join("RUN").into();
        let l = s.load().unwrap();
        assert_eq!(
            (l.source, l.path),
            (ConfigSource::BesideDat, dat.join(CONFIG_FILE_NAME))
        );
        s.args[2] = dat.join("OTHER").into();
        assert_eq!(s.load().unwrap().source, ConfigSource::BesideLibrary);
        s.args[2] = dat.join("RUN.DAT").into();
        std::fs::write(wd.join(CONFIG_FILE_NAME), MIN).unwrap();
        assert_eq!(s.load().unwrap().source, ConfigSource::WorkingDir);
        let explicit = dir.join("explicit.json");
        std::fs::write(&explicit, MIN).unwrap();
        s.env_path = Some(explicit.clone());
        s.log_dir = Some(dir.join("logs"));
        let l = s.load().unwrap();
        assert_eq!(
            (l.source, l.path.clone()),
            (ConfigSource::Environment, explicit)
        );
        assert_eq!(
            l.log_dir(),
            dir.join("logs"),
            "FUZZYMOOR_LOG_DIR overrides log.dir"
        );
        // A front-end's own file comes before the environment variable.
        let own = dir.join("own.json");
        std::fs::write(&own, MIN).unwrap();
        s.explicit = Some(own.clone());
        let l = s.load().unwrap();
        assert_eq!((l.source, l.path), (ConfigSource::Explicit, own));
        s.explicit = Some(dir.join("missing-own.json"));
        assert!(matches!(s.load().unwrap_err(), CoreError::ConfigIo { .. }));
        s.explicit = None;
        s.log_dir = None;
        s.env_path = Some(dir.join("missing.json"));
        assert!(matches!(s.load().unwrap_err(), CoreError::ConfigIo { .. }));
        s.env_path = None;
        s.working_dir = None;
        s.args.clear();
        s.library_dir = None;
        assert!(matches!(
            s.load().unwrap_err(),
            CoreError::ConfigNotFound { .. }
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
