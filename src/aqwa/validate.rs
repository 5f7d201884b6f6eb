//! The checks of `fuzzymoor validate`: everything MODE 0 checks, without AQWA, with every
//! problem listed (MODE 0 stops at the first).
//!
//! It reuses the plugin's own code for every check: the configuration search
//! ([`ConfigSearch`]), the parse and validation ([`config_check`], which repeats the plugin's
//! own validation until every problem is found), the `.fis` binding ([`FisController::load`]),
//! the IUFC/RUFC overrides ([`overrides::apply`], applied entry by entry so that each bad
//! entry is reported with its deck record), and finally a **MODE 0 dry run**: the [`Run`] state
//! machine both front-ends use, called with the NSTRUC, COGs, IUFC/RUFC and time step of the
//! deck (or the IUFC/RUFC given in [`Options::controls`]), writing its logs into a temporary
//! folder that is deleted afterwards.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::deck::Deck;
use super::overrides;
use super::run::{CallArgs, CallOutputs, Host, Run};
use crate::mooring::config::{
    CONFIG_ENV, ConfigSearch, ConfigSource, ControllerMode, LOG_DIR_ENV, LoadedConfig,
};
use crate::mooring::config_check;
use crate::mooring::fis_controller::FisController;

/// What to check.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// A configuration named on the command line (used instead of the search, as
    /// `fuzzymoor serve --config` does; the DLL's own choice is still reported).
    pub config: Option<PathBuf>,
    /// The AQWA deck of the run.
    pub dat: Option<PathBuf>,
    /// NSTRUC when no deck gives it (default: the highest structure the platforms name).
    pub structures: Option<usize>,
    /// The search as the DLL would run it: `FUZZYMOOR_CONFIG`, `FUZZYMOOR_LOG_DIR`, the
    /// working directory (the deck's folder stands for it when a deck is given) and the
    /// library's folder.
    pub search: ConfigSearch,
    /// The IUFC/RUFC a host sends in MODE 0 when no deck gives them (a deck's take their
    /// place); `None` = all 0, as AQWA sends for a deck without IUFC/RUFC.
    pub controls: Option<Controls>,
}

/// MODE 0's control parameters: the 100 `I_CONTROL` (IUFC) and 100 `R_CONTROL` (RUFC).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controls {
    /// `I_CONTROL(1…100)`.
    pub i_control: [i32; 100],
    /// `R_CONTROL(1…100)`.
    pub r_control: [f32; 100],
}

impl Controls {
    /// The parameters of the run: the deck's, else `given`, else all 0.
    fn of_run(deck: Option<&Deck>, given: Option<&Controls>) -> Self {
        match (deck, given) {
            (Some(d), _) => Self {
                i_control: d.i_control,
                r_control: d.r_control,
            },
            (None, Some(c)) => *c,
            (None, None) => Self {
                i_control: [0; 100],
                r_control: [0.0; 100],
            },
        }
    }
}

/// The outcome: the report to print and its counts.
#[derive(Debug, Default)]
pub struct Report {
    /// The whole report, lines ending in `\n`.
    pub text: String,
    /// Problems: MODE 0 would fail, or AQWA would not run the plugin.
    pub errors: Vec<String>,
    /// Things to check.
    pub warnings: Vec<String>,
}

/// Time step of the dry run when no deck gives one (s).
const DEFAULT_TIMESTEP: f64 = 0.1;

/// Parameter number of the external forces in a Deck 18 `PRNT` record (as ANSYS's socket
/// example deck uses it; not confirmed in the manual pages we could read).
pub const PRNT_EXTERNAL_FORCE: u32 = 34;

/// The dry run's host: the configuration search with logs redirected, fallback lines kept.
struct DryHost {
    search: ConfigSearch,
    fallback: Mutex<Vec<String>>,
}

impl Host for DryHost {
    fn config_search(&self) -> ConfigSearch {
        self.search.clone()
    }
    fn fallback(&self, _time: f64, level: &str, message: std::fmt::Arguments<'_>) {
        if let Ok(mut v) = self.fallback.lock() {
            v.push(format!("{level} {message}"));
        }
    }
}

impl Report {
    fn line(&mut self, s: impl AsRef<str>) {
        self.text.push_str(s.as_ref());
        self.text.push('\n');
    }
    fn error(&mut self, s: impl Into<String>) {
        self.errors.push(s.into());
    }
    fn warn(&mut self, s: impl Into<String>) {
        self.warnings.push(s.into());
    }
}

/// The search the DLL would run for this deck: its folder is AQWA's working folder (AQWA runs
/// in the `.DAT`'s folder, as far as we know) and the deck is on AQWA's command line.
fn dll_search(opts: &Options) -> ConfigSearch {
    let mut s = opts.search.clone();
    s.explicit = None;
    if let Some(dat) = &opts.dat {
        let dir = dat
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        s.working_dir = Some(dir);
        // AQWA is started in the deck's folder with the deck's name: `aqwa /nowind RUN.DAT`.
        let name = dat
            .file_name()
            .map_or_else(|| dat.clone().into_os_string(), Into::into);
        s.args = vec!["aqwa".into(), "/nowind".into(), name];
    }
    s
}

/// Reports the search in the DLL's order; returns the file the DLL would use.
fn report_search(r: &mut Report, s: &ConfigSearch) -> Option<(PathBuf, ConfigSource)> {
    r.line("configuration search (the DLL's order at MODE 0; the first file found is used):");
    let mut chosen = None;
    match &s.env_path {
        Some(p) => {
            let found = p.exists();
            r.line(format!(
                "  1. {CONFIG_ENV} = {}: {}",
                p.display(),
                if found {
                    "found"
                } else {
                    "MISSING (MODE 0 stops with ERRORFLAG 102)"
                }
            ));
            chosen = Some((p.clone(), ConfigSource::Environment));
        }
        None => r.line(format!("  1. {CONFIG_ENV}: not set")),
    }
    for (k, (p, src)) in s.candidates().into_iter().enumerate() {
        let found = p.exists();
        let used = found && chosen.is_none();
        r.line(format!(
            "  {}. {src}: {}: {}{}",
            k + 2,
            p.display(),
            if found { "found" } else { "not found" },
            if used {
                "  <- the DLL uses this one"
            } else {
                ""
            }
        ));
        if used {
            chosen = Some((p, src));
        }
    }
    chosen
}

/// Reads the deck and reports what it says about the plugin.
fn report_deck(r: &mut Report, d: &Deck) {
    r.line(format!("deck: {}", d.path.display()));
    if let Some((p, l)) = &d.program {
        r.line(format!("  JOB program {p} (line {l})"));
    }
    let opts: Vec<&str> = d.options.iter().map(|o| o.0.as_str()).collect();
    r.line(format!("  OPTIONS: {}", opts.join(" ")));
    let (fdll, sufc) = (d.has_option("FDLL"), d.has_option("SUFC"));
    let at = |name: &str| {
        d.options
            .iter()
            .find(|o| o.0 == name)
            .map_or(String::new(), |o| {
                format!(" (line {}, column {})", o.1, o.2)
            })
    };
    match (fdll, sufc) {
        (true, false) => r.line(format!(
            "  route: the DLL (FDLL{}): AQWA calls user_force64.dll",
            at("FDLL")
        )),
        (false, true) => {
            r.line(format!(
                "  route: the external-force server (SUFC{}): start `fuzzymoor serve` before AQWA",
                at("SUFC")
            ));
            r.warn(format!(
                "{}: FDLL is off: AQWA will not call the DLL; SUFC is on, so the server route is used",
                d.path.display()
            ));
        }
        (true, true) => {
            r.line("  route: both the DLL (FDLL) and the server (SUFC)");
            r.warn(format!(
                "{}: FDLL and SUFC are both on: AQWA adds both forces, so with fuzzymoor on both routes the mooring is applied twice",
                d.path.display()
            ));
        }
        (false, false) => r.error(format!(
            "{}: neither FDLL nor SUFC is among the Deck 0 OPTIONS: AQWA will call neither the DLL nor a server",
            d.path.display()
        )),
    }
    if let Some((a, b, l)) = d.restart {
        r.line(format!("  RESTART stages {a} to {b} (line {l})"));
    }
    match d.structure_count() {
        Some(n) => r.line(format!("  structures (Deck 2): {n}")),
        None => r.line("  structures: not in this deck (a restart from stage 2 or later, or no Deck 2): NSTRUC and the COGs come from the restart file"),
    }
    for s in &d.structures {
        match (s.cog_node, s.cog) {
            (Some((node, l)), Some(c)) => r.line(format!(
                "  structure {}: COG ({}, {}, {}) m, node {node} of its PMAS element (line {l})",
                s.number, c[0], c[1], c[2]
            )),
            (Some((node, l)), None) => r.warn(format!(
                "{}:{l}: structure {}: the COG node {node} of its PMAS element has no plain Deck 1 coordinate record",
                d.path.display(),
                s.number
            )),
            (None, _) => r.warn(format!(
                "{}:{}: structure {}: no PMAS element, so no COG",
                d.path.display(),
                s.line,
                s.number
            )),
        }
    }
    if let Some((steps, dt, t0, l)) = d.time {
        r.line(format!(
            "  time integration (Deck 16 TIME, line {l}): {steps} steps of {dt} s from {t0} s"
        ));
    }
    let set: Vec<String> = (0..100)
        .filter_map(|i| {
            let iv = d.i_origin[i].map(|(l, c)| {
                format!(
                    "I_CONTROL({}) = {} (line {l}, column {c})",
                    i + 1,
                    d.i_control[i]
                )
            });
            let rv = d.r_origin[i].map(|(l, c)| {
                format!(
                    "R_CONTROL({}) = {} (line {l}, column {c})",
                    i + 1,
                    d.r_control[i]
                )
            });
            match (iv, rv) {
                (None, None) => None,
                (a, b) => Some([a, b].into_iter().flatten().collect::<Vec<_>>().join("; ")),
            }
        })
        .collect();
    if set.is_empty() {
        r.line("  IUFC/RUFC (Deck 10): none (every entry 0 = use the configuration)");
    } else {
        r.line("  IUFC/RUFC (Deck 10):");
        for s in set {
            r.line(format!("    {s}"));
        }
    }
    for m in &d.errors {
        r.error(d.describe(m));
    }
    for m in &d.warnings {
        r.warn(d.describe(m));
    }
}

/// Applies the deck's IUFC/RUFC entries one at a time (every bad entry is reported, with its
/// record), then all together. Returns the effective configuration when none fails.
fn apply_overrides(
    r: &mut Report,
    loaded: &LoadedConfig,
    deck: Option<&Deck>,
    controls: &Controls,
) -> Option<LoadedConfig> {
    let Controls {
        i_control,
        r_control,
    } = *controls;
    let r64 = r_control.map(f64::from);
    let place = |array: &str, index: usize| -> String {
        let origin = deck.and_then(|d| {
            if array == "I_CONTROL" {
                d.i_origin[index - 1]
            } else {
                d.r_origin[index - 1]
            }
            .map(|(l, c)| format!("{}:{l}:{c}: ", d.path.display()))
        });
        origin.unwrap_or_default()
    };
    let mut ok = true;
    for i in 0..100 {
        for integer in [true, false] {
            let (mut ic, mut rc) = ([0; 100], [0.0; 100]);
            if integer && i_control[i] != 0 {
                ic[i] = i_control[i];
            } else if !integer && r64[i] != 0.0 {
                rc[i] = r64[i];
            } else {
                continue;
            }
            let mut c = loaded.config.clone();
            if let Err(e) = overrides::apply(&mut c, &ic, &rc) {
                let array = if integer { "I_CONTROL" } else { "R_CONTROL" };
                r.error(format!(
                    "{}{e} (MODE 0 stops with ERRORFLAG {})",
                    place(array, i + 1),
                    e.code()
                ));
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let mut effective = loaded.clone();
    match overrides::apply(&mut effective.config, &i_control, &r64) {
        Ok(unused) => {
            for ((array, index), w) in unused.iter().zip(overrides::unused_warnings(&unused)) {
                r.warn(format!("{}{w}", place(array, *index)));
            }
            Some(effective)
        }
        Err(e) => {
            r.error(format!("{e} (MODE 0 stops with ERRORFLAG {})", e.code()));
            None
        }
    }
}

/// `(x, y, z)` with 3 decimals.
fn v3(v: [f64; 3]) -> String {
    format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2])
}

/// A force in MN or kN, whichever reads better.
fn force(n: f64) -> String {
    if n.abs() >= 1.0e6 {
        format!("{:.3} MN", n / 1.0e6)
    } else {
        format!("{:.1} kN", n / 1.0e3)
    }
}

/// The effective configuration and one table per platform.
fn report_platforms(
    r: &mut Report,
    c: &LoadedConfig,
    cogs: &[Option<[f64; 3]>],
    fis: Option<&FisController>,
) {
    let cfg = &c.config;
    let ctl = &cfg.controller;
    r.line("effective configuration (after IUFC/RUFC):");
    match ctl.mode {
        ControllerMode::Fis => r.line(format!(
            "  controller: fis {} (inputs '{}', '{}'; outputs '{}', '{}'; output_scaling \"{}\")",
            c.resolve(&ctl.fis).display(),
            ctl.input_sd,
            ctl.input_rate,
            ctl.output_damping,
            ctl.output_stiffness,
            ctl.output_scaling.name()
        )),
        ControllerMode::Constant => r.line(format!(
            "  controller: constant levels, damping {} resilience {}",
            ctl.damp_level, ctl.resilience_level
        )),
    }
    if let Some(f) = fis {
        let [d, k] = f.level_spans();
        r.line(format!(
            "  FIS output span mapped to level 0..1: '{}' {:.4}..{:.4}, '{}' {:.4}..{:.4}",
            ctl.output_damping, d[0], d[1], ctl.output_stiffness, k[0], k[1]
        ));
    }
    r.line(format!(
        "  SD = 1 at {} m ({:?}), rate = d(SD)/dt x {} s; ramp {} s; limits {}; ADDMASS {}; alarms {} / {}; balance {}",
        ctl.allowable_excursion,
        ctl.deviation,
        ctl.rate_time_scale,
        cfg.ramp_time,
        if cfg.limits { "on" } else { "off" },
        if cfg.add_mass { "on" } else { "off" },
        cfg.alarms.warning,
        cfg.alarms.critical,
        if cfg.balance.time_constant > 0.0 {
            format!("follows the pose, {} s", cfg.balance.time_constant)
        } else {
            "fixed".into()
        }
    ));
    for p in &cfg.platforms {
        let cog = usize::try_from(p.structure - 1)
            .ok()
            .and_then(|s| cogs.get(s).copied().flatten());
        r.line(format!(
            "platform '{}' on structure {}:",
            p.name, p.structure
        ));
        let joints = p.joints();
        let lengths: Vec<f64> = joints
            .iter()
            .map(|(a, b)| {
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
            })
            .collect();
        let (lmin, lmax) = lengths
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
                (lo.min(l), hi.max(l))
            });
        let rows: Vec<(&str, String)> = vec![
            ("pad centre (deck axes)", format!("{} m", v3(p.pad_centre))),
            (
                "pad centre - COG",
                cog.map_or("COG not known (give --dat)".into(), |g| {
                    format!(
                        "{} m",
                        v3([
                            p.pad_centre[0] - g[0],
                            p.pad_centre[1] - g[1],
                            p.pad_centre[2] - g[2]
                        ])
                    )
                }),
            ),
            ("pad normal (toward the quay)", v3(p.pad_normal)),
            (
                "legs",
                format!(
                    "{}, mid-stroke length {lmin:.3} .. {lmax:.3} m",
                    joints.len()
                ),
            ),
            ("stroke limit", format!("+/- {} m", p.stroke_limit)),
            (
                "leg capacity push / pull",
                format!(
                    "{} / {}",
                    force(p.push_capacity()),
                    force(p.pull_capacity())
                ),
            ),
            (
                "pad holding capacity",
                format!(
                    "{} normal, friction {}, moment {}",
                    force(p.pad.normal_capacity),
                    p.pad.friction_coefficient,
                    p.pad
                        .moment_capacity(0.0)
                        .map_or("not checked".into(), |m| format!("{:.3} MN m", m / 1.0e6))
                ),
            ),
            (
                "damping c per leg",
                format!("{} .. {} N s/m", ctl.damping_range[0], ctl.damping_range[1]),
            ),
            (
                "stiffness k per leg",
                format!(
                    "{} .. {} N/m",
                    ctl.stiffness_range[0], ctl.stiffness_range[1]
                ),
            ),
        ];
        for (k, v) in rows {
            r.line(format!("  {k:<30} {v}"));
        }
    }
}

/// The log files the run writes, and whether their folder will do.
fn report_logs(r: &mut Report, c: &LoadedConfig, working_dir: Option<&Path>) {
    let dir = c.log_dir();
    let why = if c.log_dir_override.is_some() {
        format!("from {LOG_DIR_ENV}")
    } else {
        "log.dir of the configuration".into()
    };
    r.line(format!(
        "log files the run will write, in {} ({why}):",
        dir.display()
    ));
    let stem = format!("{}-<UTC date-time>-p<pid>-<n>", c.config.log.prefix);
    r.line(format!(
        "  {stem}.events.log   events, warnings, errors; SUMMARY lines at the end"
    ));
    if c.config.log.csv {
        r.line(format!(
            "  {stem}.csv          one row every {} committed step(s)",
            c.config.log.decimation
        ));
    }
    if c.config.log.diagnostic {
        r.line(format!(
            "  {stem}.diag.csv     the raw arguments of every call"
        ));
    }
    let fallback_dir = c
        .log_dir_override
        .clone()
        .or_else(|| working_dir.map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."));
    r.line(format!(
        "  {}   only if MODE 0 fails before the event log exists",
        fallback_dir
            .join(super::fallback::FALLBACK_FILE_NAME)
            .display()
    ));
    match std::fs::metadata(&dir) {
        Ok(m) if !m.is_dir() => r.error(format!(
            "{}: the log folder is not a folder (MODE 0 stops with ERRORFLAG 401)",
            dir.display()
        )),
        Ok(m) if m.permissions().readonly() => r.warn(format!(
            "{}: the log folder is read-only (MODE 0 stops with ERRORFLAG 401 unless AQWA's user may write there)",
            dir.display()
        )),
        Ok(_) => {}
        Err(_) => r.line(format!("  ({} does not exist yet: MODE 0 creates it)", dir.display())),
    }
}

/// A folder for the dry run's logs, unique to this process and call.
fn scratch_dir() -> std::io::Result<PathBuf> {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let d = std::env::temp_dir().join(format!("fuzzymoor-validate-{}-{nanos}", std::process::id()));
    std::fs::create_dir(&d)?;
    Ok(d)
}

/// MODE 0 through the run state machine, with the deck's arguments; logs into a scratch
/// folder that is removed afterwards. Returns the event log's lines (without time stamps).
fn dry_run(
    r: &mut Report,
    config: &Path,
    nstruc: usize,
    cogs: &[Option<[f64; 3]>],
    deck: Option<&Deck>,
    controls: &Controls,
) {
    let scratch = match scratch_dir() {
        Ok(d) => d,
        Err(e) => {
            r.warn(format!("MODE 0 dry run skipped: no scratch folder: {e}"));
            return;
        }
    };
    let host = DryHost {
        search: ConfigSearch {
            explicit: Some(config.to_path_buf()),
            log_dir: Some(scratch.clone()),
            ..ConfigSearch::default()
        },
        fallback: Mutex::new(Vec::new()),
    };
    #[allow(clippy::cast_possible_truncation)]
    let cog: Vec<f32> = (0..nstruc)
        .flat_map(|s| cogs.get(s).copied().flatten().unwrap_or([0.0; 3]))
        .map(|x| x as f32)
        .collect();
    let mut position = vec![0.0f32; 6 * nstruc];
    for s in 0..nstruc {
        position[6 * s..6 * s + 3].copy_from_slice(&cog[3 * s..3 * s + 3]);
    }
    let velocity = vec![0.0f32; 6 * nstruc];
    let (t0, dt) = deck
        .and_then(|d| d.time)
        .map_or((0.0, DEFAULT_TIMESTEP), |(_, dt, t0, _)| (t0, dt));
    let mut force = vec![0.0f32; 6 * nstruc];
    let mut addmass = vec![0.0f32; 36 * nstruc];
    #[allow(clippy::cast_possible_truncation)]
    let mut args = CallArgs {
        mode: Some(0),
        i_control: Some(&controls.i_control),
        r_control: Some(&controls.r_control),
        nstruc: Some(i32::try_from(nstruc).unwrap_or(i32::MAX)),
        time: Some(t0 as f32),
        timestep: Some(dt as f32),
        stage: Some(1),
        position: Some(&position),
        velocity: Some(&velocity),
        cog: Some(&cog),
        errorflag_in: 0,
    };
    let mut run = Run::new();
    let flag = run.call(
        &host,
        &args,
        &mut CallOutputs {
            force: Some(&mut force),
            addmass: Some(&mut addmass),
        },
    );
    let scratch_text = scratch.display().to_string();
    let events: Vec<String> = run
        .plugin()
        .and_then(|p| std::fs::read_to_string(p.log().events_path()).ok())
        .unwrap_or_default()
        .lines()
        .filter(|l| !l.contains(&scratch_text))
        .map(|l| l.split_once(' ').map_or(l, |(_, rest)| rest).to_string())
        .collect();
    args.mode = Some(99);
    let _ = run.call(
        &host,
        &args,
        &mut CallOutputs {
            force: Some(&mut force),
            addmass: Some(&mut addmass),
        },
    );
    let _ = std::fs::remove_dir_all(&scratch);
    if flag == 0 {
        r.line(format!(
            "MODE 0 dry run (NSTRUC {nstruc}, TIMESTEP {dt} s): ERRORFLAG 0; the run's event log begins:"
        ));
        for e in events {
            r.line(format!("  {e}"));
        }
    } else {
        let why = host
            .fallback
            .lock()
            .map(|v| v.join("; "))
            .unwrap_or_default();
        r.error(format!(
            "MODE 0 dry run (NSTRUC {nstruc}, TIMESTEP {dt} s): ERRORFLAG {flag}: {why}"
        ));
    }
}

/// Runs every check; see the module documentation.
#[must_use]
pub fn validate(opts: &Options) -> Report {
    let mut r = Report::default();
    r.line(format!("fuzzymoor validate {}", env!("CARGO_PKG_VERSION")));
    let deck = opts.dat.as_ref().and_then(|p| match Deck::read(p) {
        Ok(d) => Some(d),
        Err(e) => {
            r.error(format!("{}: cannot read the deck: {e}", p.display()));
            None
        }
    });
    let search = dll_search(opts);
    let dll_choice = report_search(&mut r, &search);
    let chosen = match (&opts.config, &dll_choice) {
        (Some(p), dll) => {
            r.line(format!(
                "configuration: {} (given on the command line, as `fuzzymoor serve --config` does; the DLL would find {})",
                p.display(),
                dll.as_ref().map_or("none".into(), |(d, _)| d.display().to_string())
            ));
            Some((p.clone(), ConfigSource::Explicit))
        }
        (None, Some((p, src))) => {
            r.line(format!("configuration: {} ({src})", p.display()));
            Some((p.clone(), *src))
        }
        (None, None) => {
            if let Err(e) = search.load() {
                r.error(format!(
                    "{e} (MODE 0 stops with ERRORFLAG {})",
                    super::codes::core_code(&e)
                ));
            }
            None
        }
    };
    if let Some(d) = &deck {
        report_deck(&mut r, d);
    }
    let Some((path, source)) = chosen else {
        return finish(r);
    };
    let text =
        match crate::mooring::files::read_text(&path, crate::mooring::files::MAX_CONFIG_BYTES) {
            Ok(t) => t,
            Err(e) => {
                r.error(format!(
                    "{}: cannot read configuration: {e}",
                    path.display()
                ));
                return finish(r);
            }
        };
    let checked = config_check::check(&text, &path, source);
    let config_ok = checked.problems.is_empty();
    for p in &checked.problems {
        r.error(format!(
            "{p} (MODE 0 stops with ERRORFLAG {})",
            super::codes::core_code(p)
        ));
    }
    let Some(mut loaded) = checked.config else {
        return finish(r);
    };
    loaded.log_dir_override.clone_from(&search.log_dir);
    let fis = match FisController::load(
        &loaded.resolve(&loaded.config.controller.fis),
        &loaded.config.controller,
    ) {
        Ok(f) => Some(f),
        Err(e) => {
            let msg = format!(
                "{e} (MODE 0 stops with ERRORFLAG {})",
                super::codes::core_code(&e)
            );
            if loaded.config.controller.mode == ControllerMode::Fis {
                r.error(msg);
            } else {
                r.warn(format!(
                    "{msg} [only if the controller mode is switched to fis]"
                ));
            }
            None
        }
    };
    let controls = Controls::of_run(deck.as_ref(), opts.controls.as_ref());
    let effective = apply_overrides(&mut r, &loaded, deck.as_ref(), &controls);
    let shown = effective.as_ref().unwrap_or(&loaded);
    let highest = shown
        .config
        .platforms
        .iter()
        .map(|p| usize::try_from(p.structure).unwrap_or(0))
        .max()
        .unwrap_or(1);
    let nstruc = match (
        deck.as_ref().and_then(Deck::structure_count),
        opts.structures,
    ) {
        (Some(n), given) => {
            if given.is_some_and(|g| g != n) {
                r.warn(format!(
                    "--structure {} ignored: the deck has {n} structures",
                    given.unwrap_or(0)
                ));
            }
            for p in &shown.config.platforms {
                if usize::try_from(p.structure).unwrap_or(usize::MAX) > n {
                    r.warn(format!(
                        "{}: platform '{}' is on structure {} but the deck has {n} structure(s) (MODE 0 stops with ERRORFLAG 106)",
                        shown.path.display(),
                        p.name,
                        p.structure
                    ));
                }
            }
            n
        }
        (None, Some(g)) => g,
        (None, None) => highest,
    };
    let cogs: Vec<Option<[f64; 3]>> = (1..=nstruc)
        .map(|s| deck.as_ref().and_then(|d| d.cog(s)))
        .collect();
    for p in config_check::placement_problems(shown, &cogs) {
        r.error(p.to_string());
    }
    if let Some(d) = &deck {
        for p in &shown.config.platforms {
            let s = usize::try_from(p.structure).unwrap_or(0);
            let printed = d
                .prints
                .iter()
                .any(|(ps, params, _)| *ps == s && params.contains(&PRNT_EXTERNAL_FORCE));
            if !printed {
                r.warn(format!(
                    "{}: no Deck 18 PRNT record asks for the external forces of structure {s} (parameter {PRNT_EXTERNAL_FORCE}, as far as we know): the platform forces will not be in the listing",
                    d.path.display()
                ));
                break;
            }
        }
    }
    if config_ok {
        report_platforms(&mut r, shown, &cogs, fis.as_ref());
        report_logs(&mut r, shown, search.working_dir.as_deref());
    }
    if config_ok && effective.is_some() {
        dry_run(&mut r, &path, nstruc, &cogs, deck.as_ref(), &controls);
    } else {
        r.line("MODE 0 dry run: not run (fix the problems above first)");
    }
    finish(r)
}

/// Appends the warnings, the problems and the verdict.
fn finish(mut r: Report) -> Report {
    let mut tail = String::new();
    if !r.warnings.is_empty() {
        let _ = writeln!(tail, "warnings ({}):", r.warnings.len());
        for w in &r.warnings {
            let _ = writeln!(tail, "  warning: {w}");
        }
    }
    if !r.errors.is_empty() {
        let _ = writeln!(tail, "problems ({}):", r.errors.len());
        for e in &r.errors {
            let _ = writeln!(tail, "  error: {e}");
        }
    }
    let _ = writeln!(
        tail,
        "{}: {} problem(s), {} warning(s)",
        if r.errors.is_empty() {
            "valid"
        } else {
            "NOT VALID"
        },
        r.errors.len(),
        r.warnings.len()
    );
    r.text.push_str(&tail);
    r
}
