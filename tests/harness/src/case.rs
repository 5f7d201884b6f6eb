//! CASE.json: what to run (sea states, modes, moorings, plugin, outputs) and the built-in default.
//!
//! Every field has a default, so `{}` is a valid case equal to [`Case::default_case`]. Unknown fields
//! are errors (a typo must not silently fall back to a default). Errors name the file, line and column.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::moorings::{self, FenderSpec, LinePattern, LineSpec, RestraintSpec, TailSpec};
use crate::quay::QuaySpec;

/// How the ship is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// No mooring; only the weak horizontal restraint (the seed paper's "SVPD off").
    Free,
    /// HMPE lines and SUC2500H fenders.
    Conventional,
    /// The plugin's platforms attached but passive at their minimum coefficients (its vented
    /// configuration): the seed paper's model tests with the system "off".
    Vented,
    /// The plugin with constant mid-range coefficients (its passive configuration).
    Passive,
    /// The plugin with the fuzzy controller.
    Active,
}

impl Mode {
    /// All modes in report order.
    pub const ALL: [Mode; 5] = [
        Mode::Free,
        Mode::Conventional,
        Mode::Vented,
        Mode::Passive,
        Mode::Active,
    ];
    /// The modes a case runs by default (every mode but `vented`).
    pub const DEFAULT: [Mode; 4] = [Mode::Free, Mode::Conventional, Mode::Passive, Mode::Active];

    /// Lower-case name used on the command line, in file names and in summary.json.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Free => "free",
            Mode::Conventional => "conventional",
            Mode::Vented => "vented",
            Mode::Passive => "passive",
            Mode::Active => "active",
        }
    }

    /// True for the modes that call the `USER_FORCE` library.
    pub fn uses_plugin(self) -> bool {
        matches!(self, Mode::Vented | Mode::Passive | Mode::Active)
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Mode::ALL
            .into_iter()
            .find(|m| m.name() == s.trim())
            .ok_or_else(|| {
                format!(
                    "unknown mode {s:?} (expected free, conventional, vented, passive or active)"
                )
            })
    }
}

/// Parses `--modes free,active` (comma-separated, no duplicates, report order kept as given).
pub fn parse_modes(list: &str) -> Result<Vec<Mode>, String> {
    let mut out = Vec::new();
    for s in list.split(',').filter(|s| !s.trim().is_empty()) {
        let m: Mode = s.parse()?;
        if out.contains(&m) {
            return Err(format!("mode {m} given twice"));
        }
        out.push(m);
    }
    if out.is_empty() {
        return Err(
            "--modes needs at least one of free, conventional, vented, passive, active".into(),
        );
    }
    Ok(out)
}

/// One irregular sea state (JONSWAP).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeaState {
    /// Label used in the table, file names and summary.json.
    pub name: String,
    /// H4% (m): the height exceeded by 4 % of waves; Hs = H4% / 1.27 (hydro-model.md §1.5).
    pub h4: f64,
    /// Peak period Tp (s).
    pub tp: f64,
    /// JONSWAP peak enhancement γ (explicit; 3.3 = North Sea mean).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Wave heading (deg, AQWA convention: direction of travel; 90 = beam seas toward the quay, +y).
    #[serde(default = "default_heading")]
    pub heading: f64,
    /// RNG seed of the component phases.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

impl SeaState {
    /// The name made safe for file names: characters other than ASCII letters, digits, `.`, `-`
    /// and `_` become `_`.
    pub fn file_stem(&self) -> String {
        self.name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }

    /// Significant wave height Hs = H4% / 1.27 (m) (hydro-model.md §1.5; Rayleigh: H4% ≈ 1.27 Hs).
    pub fn hs(&self) -> f64 {
        self.h4 / 1.27
    }
}

fn default_gamma() -> f64 {
    3.3
}
fn default_heading() -> f64 {
    90.0
}
fn default_seed() -> u64 {
    1
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// Conventional mooring and free-mode restraint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MooringCase {
    /// FRA y of the quay front / fender line (m). Default 28 m = B/2 (25 m, seed Table 1) + 3 m
    /// stand-off (seed §4.2; hydro-model.md §3.3 panel + fender ≈ 2.5–3 m).
    pub quay_y: f64,
    /// Height of the bollards above still water (m), used by the default layout.
    pub bollard_z: f64,
    /// Lines; `null` = the default layout of `pattern` ([`moorings::default_lines`]).
    pub lines: Option<Vec<LineSpec>>,
    /// Lines per group of the default layout (head : breast : spring per end); default
    /// 3 : 3 : 2, the 16-line "3:3:2:2". Only with `lines` = `null`.
    #[serde(skip_serializing_if = "is_default")]
    pub pattern: LinePattern,
    /// A tail on every line of the default layout (`{}` = the MEG4 nylon tail); `null` = none.
    /// Only with `lines` = `null`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tails: Option<TailSpec>,
    /// Fenders; `null` = four SUC2500H ([`moorings::default_fenders`]).
    pub fenders: Option<Vec<FenderSpec>>,
    /// Reaction curve of the default fenders: `"cell"` ([`moorings::CELL_FENDER_CURVE`]),
    /// `"cone"` ([`moorings::CONE_SHAPE_FENDER_CURVE`]) or `[[δ/H %, R/R_r], …]`; `null` =
    /// `"cell"`. Only with `fenders` = `null`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fender_curve: Option<FenderCurve>,
    /// Free-mode restraint.
    pub restraint: RestraintSpec,
    /// Hull–quay contact at the quay face `quay_y`, in every mode.
    pub quay: QuaySpec,
}

impl Default for MooringCase {
    fn default() -> Self {
        Self {
            quay_y: 28.0,
            bollard_z: 5.0,
            lines: None,
            pattern: LinePattern::default(),
            tails: None,
            fenders: None,
            fender_curve: None,
            restraint: RestraintSpec::default(),
            quay: QuaySpec::default(),
        }
    }
}

impl MooringCase {
    /// The lines to use.
    pub fn lines(&self) -> Vec<LineSpec> {
        self.lines.clone().unwrap_or_else(|| {
            moorings::default_lines(
                &self.pattern,
                self.tails.as_ref(),
                self.quay_y,
                self.bollard_z,
            )
        })
    }

    /// The fenders to use.
    pub fn fenders(&self) -> Vec<FenderSpec> {
        self.fenders.clone().unwrap_or_else(|| {
            let curve = self.fender_curve.as_ref().unwrap_or(&FenderCurve::CELL);
            moorings::default_fenders(curve.points())
        })
    }

    /// Checks that the default-layout keys are not given beside explicit lines or fenders.
    pub fn validate(&self) -> Result<(), String> {
        self.pattern.validate()?;
        let beside = |key: &str, what: &str| {
            format!(
                "moorings.{key} shapes the default {what}: give it or moorings.{what}, not both"
            )
        };
        if self.lines.is_some() && (self.pattern != LinePattern::default() || self.tails.is_some())
        {
            return Err(beside("pattern/tails", "lines"));
        }
        if self.fenders.is_some() && self.fender_curve.is_some() {
            return Err(beside("fender_curve", "fenders"));
        }
        Ok(())
    }
}

/// The reaction curve of the default fenders: a named one or `[δ/H %, R/R_r]` points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FenderCurve {
    /// `"cell"` or `"cone"`.
    Named(NamedFenderCurve),
    /// `[[δ/H %, R/R_r], …]`.
    Points(Vec<[f64; 2]>),
}

/// The shipped fender curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NamedFenderCurve {
    /// [`moorings::CELL_FENDER_CURVE`].
    Cell,
    /// [`moorings::CONE_SHAPE_FENDER_CURVE`].
    Cone,
}

impl FenderCurve {
    /// The default curve.
    pub const CELL: Self = Self::Named(NamedFenderCurve::Cell);

    /// The curve's points.
    pub fn points(&self) -> &[[f64; 2]] {
        match self {
            Self::Named(NamedFenderCurve::Cell) => &moorings::CELL_FENDER_CURVE,
            Self::Named(NamedFenderCurve::Cone) => &moorings::CONE_SHAPE_FENDER_CURVE,
            Self::Points(p) => p,
        }
    }
}

/// Default `FUZZYMOOR_CONFIG` of the active mode, a file of the shipped `fis/` folder
/// ([`crate::locate::shipped_fis_dir`]): the seed paper's two-unit berth at paper scale (the
/// Froude-scaled 100 N model unit at λ = 60, 3 m gap, no fenders; the sizing and its derivation
/// are in the file's `notes`). The six-unit vacuum-pad berth is
/// `tests/harness/cases/vacuum_pads_6units.json`.
pub const DEFAULT_ACTIVE_CONFIG: &str = crate::locate::ACTIVE_CONFIG_FILE;
/// Default `FUZZYMOOR_CONFIG` of the passive mode (in the shipped `fis/`): the same two units at
/// constant mid-range levels.
pub const DEFAULT_PASSIVE_CONFIG: &str = "lng_berth_passive.json";
/// Default `FUZZYMOOR_CONFIG` of the vented mode (in the shipped `fis/`): the same two units at
/// constant minimum levels (c = 0.1 MN·s/m, k = 0.33 MN/m per leg).
pub const DEFAULT_VENTED_CONFIG: &str = "lng_berth_vented.json";

/// The `USER_FORCE` library and its per-mode configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PluginCase {
    /// Library path; `null` = our `libuser_force64.so` ([`crate::locate::default_plugin`]).
    /// `--plugin` overrides it. Relative paths resolve like the configurations'.
    pub path: Option<PathBuf>,
    /// `FUZZYMOOR_CONFIG` for the passive mode; `null` = none (a library other than ours). Relative
    /// paths resolve from the case file's folder (a case without a file: the current directory).
    /// Default: [`DEFAULT_PASSIVE_CONFIG`] in the shipped `fis/`.
    pub passive_config: Option<PathBuf>,
    /// `FUZZYMOOR_CONFIG` for the active mode, resolved as `passive_config`. Default:
    /// [`DEFAULT_ACTIVE_CONFIG`] in the shipped `fis/`.
    pub active_config: Option<PathBuf>,
    /// `FUZZYMOOR_CONFIG` for the vented mode, resolved as `passive_config`. Default:
    /// [`DEFAULT_VENTED_CONFIG`] in the shipped `fis/`.
    pub vented_config: Option<PathBuf>,
    /// I_CONTROL values (IUFC), at most 100, the rest 0.
    pub i_control: Vec<i32>,
    /// R_CONTROL values (RUFC), at most 100, the rest 0.
    pub r_control: Vec<f32>,
    /// Our plugin's per-step CSV decimation: one row every n committed steps (≥ 1), sent as
    /// I_CONTROL(2) (plugin README, "IUFC / RUFC overrides"); `null` = the configuration's
    /// `log.decimation` (1 in the shipped berths). The platform statistics of summary.json come
    /// from the plugin's MODE 99 `SUMMARY` lines, which cover every step whatever this is, so a
    /// long run can thin the CSV (e.g. 10 for 1 s at Δt = 0.1 s) without losing them. Must agree
    /// with `i_control[1]` when both are given.
    pub log_decimation: Option<u32>,
}

impl Default for PluginCase {
    fn default() -> Self {
        Self {
            path: None,
            passive_config: Some(crate::locate::shipped_fis_file(DEFAULT_PASSIVE_CONFIG)),
            active_config: Some(crate::locate::shipped_fis_file(DEFAULT_ACTIVE_CONFIG)),
            vented_config: Some(crate::locate::shipped_fis_file(DEFAULT_VENTED_CONFIG)),
            i_control: Vec::new(),
            r_control: Vec::new(),
            log_decimation: None,
        }
    }
}

/// Motion limits (PIANC WG24 1995, gas tankers with loading arms, hydro-model.md §4.1); `null` = none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Surge (m), peak-to-peak.
    pub surge: Option<f64>,
    /// Sway (m), zero-to-peak.
    pub sway: Option<f64>,
    /// Heave (m).
    pub heave: Option<f64>,
    /// Roll (deg), peak-to-peak.
    pub roll: Option<f64>,
    /// Pitch (deg), peak-to-peak.
    pub pitch: Option<f64>,
    /// Yaw (deg), peak-to-peak.
    pub yaw: Option<f64>,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            surge: Some(2.0),
            sway: Some(2.0),
            heave: None,
            roll: Some(2.0),
            pitch: Some(2.0),
            yaw: Some(2.0),
        }
    }
}

impl Limits {
    /// Limits in DOF order (surge … yaw).
    pub fn as_array(&self) -> [Option<f64>; 6] {
        [
            self.surge, self.sway, self.heave, self.roll, self.pitch, self.yaw,
        ]
    }
}

/// The hydrodynamic database of the vessel (`"hydro"`; absent or `null` = the built-in LNG
/// carrier). Give exactly one of `aqwa_ah1` and `wamit`; paths resolve from the case file's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroCase {
    /// An AQWA-LINE `.AH1` file; its coefficients, sea and COG are used as written (AQWA's fixed
    /// reference axes).
    #[serde(default)]
    pub aqwa_ah1: Option<PathBuf>,
    /// Which structure of the `.AH1` is the vessel (1-based); default 1.
    #[serde(default)]
    pub structure: Option<usize>,
    /// A WAMIT file prefix: reads `PREFIX.1`, `.3`, `.hst` and `.8` when present.
    #[serde(default)]
    pub wamit: Option<PathBuf>,
    /// WAMIT: water density of the normalisation (kg/m³).
    #[serde(default)]
    pub rho: Option<f64>,
    /// WAMIT: gravity of the normalisation (m/s²).
    #[serde(default)]
    pub g: Option<f64>,
    /// WAMIT: length scale ULEN (m).
    #[serde(default)]
    pub ulen: Option<f64>,
    /// WAMIT: water depth (m).
    #[serde(default)]
    pub water_depth_m: Option<f64>,
    /// WAMIT: reference point of the coefficients, the vessel's COG (m, database axes).
    #[serde(default)]
    pub cog_m: Option<[f64; 3]>,
    /// WAMIT: draft (m).
    #[serde(default)]
    pub draft_m: Option<f64>,
}

impl HydroCase {
    /// Checks that the object names one database with the keys it needs.
    pub fn validate(&self) -> Result<(), String> {
        let wamit_keys = [
            ("rho", self.rho.is_some()),
            ("g", self.g.is_some()),
            ("ulen", self.ulen.is_some()),
            ("water_depth_m", self.water_depth_m.is_some()),
            ("cog_m", self.cog_m.is_some()),
            ("draft_m", self.draft_m.is_some()),
        ];
        match (&self.aqwa_ah1, &self.wamit) {
            (Some(_), None) => {
                if let Some((k, _)) = wamit_keys.iter().find(|(_, set)| *set) {
                    return Err(format!(
                        "hydro.{k} belongs to a WAMIT database; an .AH1 carries it"
                    ));
                }
                if self.structure == Some(0) {
                    return Err("hydro.structure = 0: structures are numbered from 1".into());
                }
                Ok(())
            }
            (None, Some(_)) => {
                if self.structure.is_some() {
                    return Err("hydro.structure applies to an .AH1 only".into());
                }
                let missing: Vec<&str> = wamit_keys
                    .iter()
                    .filter(|(_, set)| !set)
                    .map(|(k, _)| *k)
                    .collect();
                if !missing.is_empty() {
                    return Err(format!(
                        "hydro.wamit needs {} (WAMIT files carry neither constants nor geometry)",
                        missing.join(", ")
                    ));
                }
                let positive = [self.rho, self.g, self.ulen, self.water_depth_m]
                    .iter()
                    .all(|v| v.is_some_and(|v| v.is_finite() && v > 0.0));
                if !positive || !self.cog_m.is_some_and(|c| c.iter().all(|v| v.is_finite())) {
                    return Err(
                        "hydro: rho, g, ulen, water_depth_m must be > 0 and cog_m finite".into(),
                    );
                }
                Ok(())
            }
            _ => Err("hydro: give exactly one of aqwa_ah1 or wamit".into()),
        }
    }
}

/// The vessel's own properties (`"vessel"`): every key optional, `null` = from the database (or the
/// built-in LNG carrier's values for the built-in database).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VesselCase {
    /// Mass (kg); an `.AH1`: its `MASS[0][0]`; WAMIT: required.
    pub mass_kg: Option<f64>,
    /// Dry radii of gyration about the COG `[kxx, kyy, kzz]` (m); an `.AH1`: √(diag(I)/m) of its
    /// `MASS`; WAMIT: required.
    pub radii_of_gyration_m: Option<[f64; 3]>,
    /// Transverse metacentric height (m): C44 = Δ g GM.
    pub gm_m: Option<f64>,
    /// Longitudinal metacentric height (m): C55 = Δ g GM_L; `null` = the database's C55 as
    /// written (the built-in carrier's, or an `.AH1`'s `HYDSTIFFNESS`), which must be positive.
    pub gml_m: Option<f64>,
    /// Undamped roll period (s) to which GM is tuned; with neither this nor `gm_m`, an `.AH1`
    /// keeps its C44 as written and the built-in database uses the seed paper's 14.92 s.
    pub roll_period_s: Option<f64>,
    /// Viscous roll damping, fraction of critical.
    pub roll_damping_fraction: f64,
    /// Hull points `[x, y, z]` (m, database axes) for the quay contact and clearance, used when
    /// `moorings.quay.points` is not given.
    pub hull_points: Option<Vec<[f64; 3]>>,
}

impl Default for VesselCase {
    fn default() -> Self {
        Self {
            mass_kg: None,
            radii_of_gyration_m: None,
            gm_m: None,
            gml_m: None,
            roll_period_s: None,
            roll_damping_fraction: crate::hydro::ship::DEFAULT_ROLL_DAMPING,
            hull_points: None,
        }
    }
}

/// A whole case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Case {
    /// Case name (printed and stored).
    pub name: String,
    /// Simulated duration per sea state and mode (s).
    pub duration: f64,
    /// Time step (s); AQWA's 0.1 s in the seed paper (§4.2).
    pub dt: f64,
    /// Retardation-kernel length (s) (issue #4: ≥ 60 s, default 120 s).
    pub kernel_length: f64,
    /// Modes to run.
    pub modes: Vec<Mode>,
    /// Sea states.
    pub sea_states: Vec<SeaState>,
    /// The point where motions are also reported (the manifold), definition axes (m).
    pub manifold: [f64; 3],
    /// Time (s) skipped at the start of every record before the statistics (start transient); the
    /// duration must exceed it by at least 2 dt.
    pub transient: f64,
    /// Conventional mooring and restraint.
    pub moorings: MooringCase,
    /// The plugin.
    pub plugin: PluginCase,
    /// PIANC limits.
    pub limits: Limits,
    /// The hydrodynamic database; `null` = the built-in LNG carrier.
    pub hydro: Option<HydroCase>,
    /// The vessel's mass, inertia, roll and hull points (defaults from the database).
    pub vessel: VesselCase,
    /// Wind (speed at 10 m, direction it blows to, gust spectrum); `null` = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<crate::environment::WindCase>,
    /// Current (speed, direction it flows to); `null` = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current: Option<crate::environment::CurrentCase>,
    /// Where the case file was read from (not part of the JSON).
    #[serde(skip)]
    pub source: Option<PathBuf>,
}

impl Default for Case {
    fn default() -> Self {
        Self::default_case()
    }
}

/// A CASE.json problem, with where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    /// The file (or `<built-in>`).
    pub file: PathBuf,
    /// 1-based line (0 when not tied to a line).
    pub line: usize,
    /// 1-based column (0 when not tied to a line).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(
                f,
                "{}:{}:{}: {}",
                self.file.display(),
                self.line,
                self.column,
                self.message
            )
        } else {
            write!(f, "{}: {}", self.file.display(), self.message)
        }
    }
}

impl std::error::Error for CaseError {}

impl Case {
    /// The built-in default: the seed paper's LNG carrier (Table 1) at its berth, port side to the quay,
    /// beam seas (heading 90°), H4% = 0.8 m and 1.8 m (seed §4.3) with Tp = 9 s and γ = 3.3 (the
    /// hydro-model.md §5.3 reference condition), all four modes, 2400 s per run at Δt = 0.1 s,
    /// statistics after a 300 s start transient: three slow-drift sway periods of the platform berth
    /// (~100 s, measured; the ship settles onto its mean drift offset in that time, and a 60 s window
    /// inflated the passive sway significant amplitude by ~5 %), leaving 2100 s ≈ 20 slow-drift
    /// cycles for the statistics. The whole default run takes ~4 s in release mode on one core
    /// (3.8–4.0 s measured, `taskset -c 0`, host README "Performance").
    pub fn default_case() -> Self {
        let sea = |h4: f64| SeaState {
            name: format!("h4-{h4}m"),
            h4,
            tp: 9.0,
            gamma: 3.3,
            heading: 90.0,
            seed: 1,
        };
        Self {
            name: "LNG carrier at berth, beam seas (seed paper §4.2–4.3)".into(),
            duration: 2400.0,
            dt: 0.1,
            kernel_length: 120.0,
            modes: Mode::DEFAULT.to_vec(),
            sea_states: vec![sea(0.8), sea(1.8)],
            // Liquid manifold: midship, on deck (z = 27 − 12 = 15 m above the waterline, seed Table 1)
            // plus ~2 m of manifold platform, 5 m inboard of the port side.
            manifold: [0.0, 20.0, 17.0],
            transient: 300.0,
            moorings: MooringCase::default(),
            plugin: PluginCase::default(),
            limits: Limits::default(),
            hydro: None,
            vessel: VesselCase::default(),
            wind: None,
            current: None,
            source: None,
        }
    }

    /// Reads and validates CASE.json. Relative paths in it (`plugin.path`,
    /// `plugin.passive_config`, `plugin.active_config`) resolve from the file's folder.
    pub fn from_file(path: &Path) -> Result<Self, CaseError> {
        let err = |message: String| CaseError {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let folder = std::path::absolute(path)
            .map_err(|e| err(format!("cannot resolve its folder: {e}")))?
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut case = Self::parse(&text, path)?;
        case.resolve_paths(&folder);
        case.source = Some(path.to_path_buf());
        Ok(case)
    }

    /// Parses and validates JSON text that is not read from a file (e.g. a case built in Python):
    /// relative paths resolve from the current directory; `file` is used in messages only.
    pub fn from_json(text: &str, file: &Path) -> Result<Self, CaseError> {
        let mut case = Self::parse(text, file)?;
        case.resolve_paths(&current_dir(file)?);
        Ok(case)
    }

    /// A case given as a JSON value (a dict from Python): the same rules as [`Case::from_json`].
    pub fn from_value(value: serde_json::Value) -> Result<Self, CaseError> {
        let label = Path::new("<case>");
        let case: Case = serde_json::from_value(value).map_err(|e| CaseError {
            file: label.to_path_buf(),
            line: 0,
            column: 0,
            message: e.to_string(),
        })?;
        let mut case = case.validated(label)?;
        case.resolve_paths(&current_dir(label)?);
        Ok(case)
    }

    /// A case given as the JSON value of the fields read from `file` (a study file without its
    /// `grid`): relative paths resolve from the file's folder, as in [`Case::from_file`].
    pub fn from_value_at(value: serde_json::Value, file: &Path) -> Result<Self, CaseError> {
        let err = |message: String| CaseError {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            message,
        };
        let case: Case = serde_json::from_value(value).map_err(|e| err(e.to_string()))?;
        let mut case = case.validated(file)?;
        let folder = std::path::absolute(file)
            .map_err(|e| err(format!("cannot resolve its folder: {e}")))?
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        case.resolve_paths(&folder);
        case.source = Some(file.to_path_buf());
        Ok(case)
    }

    /// Parses and validates JSON text; paths stay as written.
    fn parse(text: &str, file: &Path) -> Result<Self, CaseError> {
        let case: Case = serde_json::from_str(text).map_err(|e| CaseError {
            file: file.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e
                .to_string()
                .split(" at line ")
                .next()
                .unwrap_or_default()
                .to_string(),
        })?;
        case.validated(file)
    }

    fn validated(self, file: &Path) -> Result<Self, CaseError> {
        self.validate().map_err(|message| CaseError {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            message,
        })?;
        Ok(self)
    }

    /// Makes the case's relative paths absolute against `folder`.
    fn resolve_paths(&mut self, folder: &Path) {
        let p = &mut self.plugin;
        for path in [
            &mut p.path,
            &mut p.passive_config,
            &mut p.active_config,
            &mut p.vented_config,
        ]
        .into_iter()
        .flatten()
        {
            if path.is_relative() {
                *path = folder.join(&*path);
            }
        }
        if let Some(h) = &mut self.hydro {
            for path in [&mut h.aqwa_ah1, &mut h.wamit].into_iter().flatten() {
                if path.is_relative() {
                    *path = folder.join(&*path);
                }
            }
        }
    }

    /// Checks ranges that serde cannot.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.dt) || self.dt > 1.0 {
            return Err(format!("dt = {} s: must be in (0, 1]", self.dt));
        }
        if !pos(self.duration) || self.duration < 2.0 * self.dt {
            return Err(format!("duration = {} s: must be ≥ 2 dt", self.duration));
        }
        if self.kernel_length.is_nan() || self.kernel_length < 10.0 * self.dt {
            return Err(format!(
                "kernel_length = {} s: must be ≥ 10 dt",
                self.kernel_length
            ));
        }
        if !self.transient.is_finite() || self.transient < 0.0 {
            return Err(format!("transient = {} s: must be ≥ 0", self.transient));
        }
        if self.duration - self.transient < 2.0 * self.dt - 1e-9 {
            return Err(format!(
                "duration = {} s must exceed transient = {} s by at least 2 dt = {} s: the \
statistics skip the transient, so nothing would be left to summarise (give a longer duration or \
a shorter transient; on the command line --duration SECONDS, --transient SECONDS)",
                self.duration,
                self.transient,
                2.0 * self.dt
            ));
        }
        if self.modes.is_empty() {
            return Err("modes is empty".into());
        }
        if self.sea_states.is_empty() {
            return Err("sea_states is empty".into());
        }
        for (i, s) in self.sea_states.iter().enumerate() {
            let ok = s.h4.is_finite()
                && s.h4 >= 0.0
                && pos(s.tp)
                && s.gamma.is_finite()
                && s.gamma >= 1.0
                && s.heading.is_finite();
            if !ok {
                return Err(format!(
                    "sea_states[{i}] ({:?}): need h4 ≥ 0, tp > 0, gamma ≥ 1, finite heading",
                    s.name
                ));
            }
            if self.sea_states[..i]
                .iter()
                .any(|o| o.file_stem() == s.file_stem())
            {
                return Err(format!(
                    "sea_states[{i}]: name {:?} repeats an earlier one (output files would clash)",
                    s.name
                ));
            }
            if s.name.is_empty() || s.name.contains(['/', '\\']) {
                return Err(format!(
                    "sea_states[{i}]: name must be non-empty and contain no slashes"
                ));
            }
        }
        if let Some(h) = &self.hydro {
            h.validate()?;
        }
        self.moorings.validate()?;
        if let Some(w) = &self.wind {
            w.validate()?;
        }
        if let Some(c) = &self.current {
            c.validate()?;
        }
        self.validate_vessel()?;
        if self.plugin.i_control.len() > 100 || self.plugin.r_control.len() > 100 {
            return Err("plugin.i_control / r_control: at most 100 values".into());
        }
        if let Some(d) = self.plugin.log_decimation {
            if d == 0 || i32::try_from(d).is_err() {
                return Err(format!(
                    "plugin.log_decimation = {d}: must be in 1 ..= {} (steps per CSV row)",
                    i32::MAX
                ));
            }
            let ic2 = self.plugin.i_control.get(1).copied().unwrap_or(0);
            if ic2 != 0 && i64::from(ic2) != i64::from(d) {
                return Err(format!(
                    "plugin.log_decimation = {d} contradicts plugin.i_control[1] = {ic2} \
(both set I_CONTROL(2)); give one of them"
                ));
            }
        }
        Ok(())
    }
}

impl Case {
    /// Ranges of `vessel` that serde cannot check.
    fn validate_vessel(&self) -> Result<(), String> {
        let v = &self.vessel;
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if v.gm_m.is_some() && v.roll_period_s.is_some() {
            return Err("vessel: give at most one of gm_m and roll_period_s".into());
        }
        let ok = v.mass_kg.is_none_or(pos)
            && v.radii_of_gyration_m
                .is_none_or(|k| k.iter().all(|x| pos(*x)))
            && v.gm_m.is_none_or(pos)
            && v.gml_m.is_none_or(pos)
            && v.roll_period_s.is_none_or(pos)
            && v.roll_damping_fraction.is_finite()
            && v.roll_damping_fraction >= 0.0
            && v.hull_points
                .as_ref()
                .is_none_or(|p| !p.is_empty() && p.iter().flatten().all(|x| x.is_finite()));
        if !ok {
            return Err(
                "vessel: mass_kg, radii_of_gyration_m, gm_m, gml_m, roll_period_s must be > 0, \
roll_damping_fraction ≥ 0, hull_points non-empty and finite"
                    .into(),
            );
        }
        if self.hydro.as_ref().is_some_and(|h| h.wamit.is_some())
            && (v.mass_kg.is_none() || v.radii_of_gyration_m.is_none())
        {
            return Err(
                "vessel.mass_kg and vessel.radii_of_gyration_m are required with a WAMIT database"
                    .into(),
            );
        }
        Ok(())
    }
}

/// The current directory, as a case error when the OS cannot tell.
fn current_dir(file: &Path) -> Result<PathBuf, CaseError> {
    std::env::current_dir().map_err(|e| CaseError {
        file: file.to_path_buf(),
        line: 0,
        column: 0,
        message: format!("cannot read the current directory: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_object_is_the_default() {
        let c = Case::from_json("{}", Path::new("x.json")).unwrap();
        assert_eq!(c, Case::default_case());
        assert_eq!(c.sea_states.len(), 2);
        assert!((c.sea_states[1].hs() - 1.8 / 1.27).abs() < 1e-12);
    }

    #[test]
    fn errors_carry_file_line_and_cause() {
        let e = Case::from_json("{\n  \"duraton\": 10\n}", Path::new("c.json")).unwrap_err();
        assert_eq!((e.line, e.file.as_path()), (2, Path::new("c.json")));
        assert!(e.message.contains("duraton"), "{e}");
        let e = Case::from_json("{\"modes\": [\"actve\"]}", Path::new("c.json")).unwrap_err();
        assert_eq!(e.line, 1);
        let e = Case::from_json("{\"dt\": -1}", Path::new("c.json")).unwrap_err();
        assert!(e.to_string().contains("dt"), "{e}");
    }

    #[test]
    fn log_decimation_is_validated() {
        let c =
            Case::from_json(r#"{"plugin": {"log_decimation": 10}}"#, Path::new("c.json")).unwrap();
        assert_eq!(c.plugin.log_decimation, Some(10));
        assert_eq!(Case::default_case().plugin.log_decimation, None);
        let e = Case::from_json(r#"{"plugin": {"log_decimation": 0}}"#, Path::new("c.json"))
            .unwrap_err();
        assert!(e.to_string().contains("plugin.log_decimation = 0"), "{e}");
        let e = Case::from_json(
            r#"{"plugin": {"log_decimation": 10, "i_control": [0, 5]}}"#,
            Path::new("c.json"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("contradicts"), "{e}");
        // The same value twice is fine.
        Case::from_json(
            r#"{"plugin": {"log_decimation": 5, "i_control": [0, 5]}}"#,
            Path::new("c.json"),
        )
        .unwrap();
        let e = Case::from_json(r#"{"plugin": {"log_decimation": -1}}"#, Path::new("c.json"))
            .unwrap_err();
        assert_eq!(e.line, 1, "{e}");
    }

    #[test]
    fn modes_parse() {
        assert_eq!(
            parse_modes("free,active").unwrap(),
            [Mode::Free, Mode::Active]
        );
        assert!(parse_modes("free,free").is_err());
        assert!(parse_modes("fre").is_err());
        assert!(parse_modes("").is_err());
    }

    #[test]
    fn relative_paths_resolve_from_the_case_folder() {
        let dir = std::env::temp_dir().join(format!("aqwa-case-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("cfg")).unwrap();
        let f = dir.join("case.json");
        std::fs::write(
            &f,
            r#"{"plugin": {"path": "lib/libx.so", "active_config": "cfg/a.json"}}"#,
        )
        .unwrap();
        let c = Case::from_file(&f).unwrap();
        assert_eq!(c.plugin.path, Some(dir.join("lib/libx.so")));
        assert_eq!(c.plugin.active_config, Some(dir.join("cfg/a.json")));
        // Left out: the built-in default (the shipped fis/), not a path in the case folder.
        assert_eq!(
            c.plugin.passive_config,
            Case::default_case().plugin.passive_config
        );
        assert!(c.plugin.passive_config.unwrap().is_file());
        assert_eq!(c.source.as_deref(), Some(f.as_path()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_case_without_a_file_resolves_from_the_current_directory() {
        let cwd = std::env::current_dir().unwrap();
        let v = serde_json::json!({"duration": 100.0, "transient": 10.0,
            "plugin": {"active_config": "my/berth.json", "passive_config": null}});
        let c = Case::from_value(v).unwrap();
        assert_eq!(c.plugin.active_config, Some(cwd.join("my/berth.json")));
        assert_eq!(c.plugin.passive_config, None);
        // Every field it leaves out is the built-in default.
        let d = Case::default_case();
        assert_eq!((c.sea_states, c.modes, c.dt), (d.sea_states, d.modes, d.dt));
        let c = Case::from_json(r#"{"plugin": {"path": "p.so"}}"#, Path::new("<text>")).unwrap();
        assert_eq!(c.plugin.path, Some(cwd.join("p.so")));
        let e = Case::from_value(serde_json::json!({"duraton": 1})).unwrap_err();
        assert!(e.to_string().contains("duraton"), "{e}");
    }

    #[test]
    fn the_shipped_cases_name_existing_files_from_any_directory() {
        let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
        for name in ["two_units.json", "example.json"] {
            let c = Case::from_file(&cases.join(name)).unwrap();
            for p in [&c.plugin.active_config, &c.plugin.passive_config] {
                let p = p.as_ref().unwrap();
                assert!(p.is_absolute() && p.is_file(), "{name}: {}", p.display());
            }
        }
    }

    #[test]
    fn duration_must_exceed_the_transient() {
        let e = Case::from_json(r#"{"duration": 300}"#, Path::new("c.json")).unwrap_err();
        assert!(
            e.message
                .contains("duration = 300 s must exceed transient = 300 s"),
            "{e}"
        );
        Case::from_json(r#"{"duration": 300.2}"#, Path::new("c.json")).unwrap();
        assert!(Case::from_json(r#"{"duration": 300.1}"#, Path::new("c.json")).is_err());
    }

    #[test]
    fn sea_state_round_trips() {
        let c = Case::default_case();
        let j = serde_json::to_string(&c).unwrap();
        assert_eq!(Case::from_json(&j, Path::new("j")).unwrap(), c);
    }
}
