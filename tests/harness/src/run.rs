//! Running a case: per sea state and mode, one Cummins simulation with that mode's external forces,
//! then the reports (summary.json, CSV, SVG, the comparison table).

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use nalgebra::{Vector3, Vector6};

use crate::case::{Case, Mode, SeaState};
use crate::environment::{Environment, WithEnvironment};
use crate::host::{HostError, PluginCause, PluginHost};
use crate::hydro::{HydroDb, RetardationKernel, ShipModel};
use crate::locate;
use crate::moorings::{Kinematics, MooringSystem, WeakRestraint};
use crate::outputs;
use crate::plugin_adapter;
use crate::quay::{QuayContact, WithQuay};
use crate::report::run_info::{HashedFile, ModeFiles, RunInfo};
use crate::report::{self, ModeRecord, SeaStateSummary};
use crate::solver::{ExternalForce, SimConfig, Simulation, StepRecord};
use crate::waves::{self, WaveInput};

/// Environment variable our plugin reads for its log folder (overrides the configuration's
/// `log.dir`; [`crate::plugin_adapter::LOG_DIR_ENV`]).
pub use crate::plugin_adapter::LOG_DIR_ENV;

/// Command-line overrides of a case.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Overrides `duration` (s).
    pub duration: Option<f64>,
    /// Overrides `transient` (s).
    pub transient: Option<f64>,
    /// Overrides `modes`.
    pub modes: Option<Vec<Mode>>,
    /// Runs only this sea state (0-based).
    pub sea_state: Option<usize>,
    /// Overrides the plugin library path (relative: from the current directory).
    pub plugin: Option<PathBuf>,
    /// Show a progress bar (only honoured when stderr is a terminal).
    pub progress: bool,
    /// Write no files (tests that only need the records).
    pub no_files: bool,
    /// Write no time series (per-mode CSV, motion SVG): `summary.json` and the plugin logs only
    /// (the study's per-job runs).
    pub no_series: bool,
    /// The command line, recorded in summary.json's `run_info` (`None` for library callers).
    pub command_line: Option<Vec<String>>,
}

/// A command-line value that does not fit the case (e.g. `--sea-state 5` of two sea states, a
/// `--duration` not longer than the transient): `aqwa-harness` exits with status 2 for it.
#[derive(Debug, Clone, PartialEq)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

impl RunOptions {
    /// The case with these overrides applied and validated, and the sea states to run.
    pub fn apply(&self, case: &Case) -> Result<(Case, Vec<SeaState>), UsageError> {
        let mut case = case.clone();
        if let Some(d) = self.duration {
            case.duration = d;
        }
        if let Some(t) = self.transient {
            case.transient = t;
        }
        if let Some(m) = &self.modes {
            case.modes = m.clone();
        }
        case.validate().map_err(UsageError)?;
        let seas = match self.sea_state {
            Some(i) => vec![case.sea_states.get(i).cloned().ok_or_else(|| {
                UsageError(format!(
                    "--sea-state {i}: the case has {} sea states (0-based index)",
                    case.sea_states.len()
                ))
            })?],
            None => case.sea_states.clone(),
        };
        Ok((case, seas))
    }
}

/// The ship model and database every mode shares.
pub struct Model {
    /// Hydrodynamic database.
    pub db: HydroDb,
    /// Ship (mass, hydrostatics, viscous roll damping).
    pub ship: ShipModel,
}

impl Model {
    /// The built-in LNG carrier (hydro's default database and ship).
    pub fn lng_default() -> anyhow::Result<Self> {
        let db = HydroDb::lng_default()?;
        let ship = ShipModel::lng_default(&db)?;
        Ok(Self { db, ship })
    }

    /// The model a case names (`hydro` and `vessel`; [`crate::hydro::case_model`]). Errors name
    /// the case file, and the database file and line for a database problem.
    pub fn for_case(case: &Case) -> anyhow::Result<Self> {
        let (db, ship) = crate::hydro::case_model::build(case)?;
        Ok(Self { db, ship })
    }

    /// The case's wind and current on this ship, for a run of `steps` steps; `seed` seeds the
    /// gusts. The hull is the built-in LNG carrier's at the database's draft (`hydro.draft_m`,
    /// else the 12 m design draft), displacing mass/ρ.
    pub fn environment(&self, case: &Case, steps: usize, seed: u64) -> Environment {
        let draft = case
            .hydro
            .as_ref()
            .and_then(|h| h.draft_m)
            .unwrap_or(crate::hydro::ship::LNG_DRAFT);
        Environment::new(
            case.wind.as_ref(),
            case.current.as_ref(),
            &self.ship.cog,
            draft,
            self.ship.mass / self.db.rho,
            self.db.depth,
            self.db.rho,
            case.dt,
            steps,
            seed,
        )
    }

    /// Rigid-body + A∞ inertia of surge, sway, yaw (kg, kg, kg·m²).
    pub fn horizontal_inertia(&self) -> [f64; 3] {
        let m = self.ship.mass_matrix + self.infinite_added_mass();
        [m[(0, 0)], m[(1, 1)], m[(5, 5)]]
    }

    /// A∞ as the solver uses it (the database's, else Ogilvie's).
    fn infinite_added_mass(&self) -> nalgebra::Matrix6<f64> {
        self.db
            .added_mass_inf
            .unwrap_or_else(|| self.db.added_mass_infinite())
    }

    /// Surge, sway and yaw inertia (kg, kg, kg·m²) the time-domain model shows at angular frequency
    /// `omega` (rad/s): M + A∞ − (1/ω)∫₀^L K(t) sin(ωt) dt with the solver's own retardation kernel
    /// (Δt `dt`, length `kernel_length`), i.e. the added mass the Cummins model reproduces there
    /// (Ogilvie's relation). Below the database's lowest frequency (0.12 rad/s for the default) this
    /// differs a lot from A∞: in 15 m of water the low-frequency sway added mass is ~2× A∞.
    pub fn horizontal_inertia_at(&self, omega: f64, dt: f64, kernel_length: f64) -> [f64; 3] {
        let k = RetardationKernel::from_db(&self.db, dt, kernel_length);
        let n = k.samples.len();
        let mut integral = nalgebra::Matrix6::zeros();
        for (i, s) in k.samples.iter().enumerate() {
            let w = if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
            integral += s * (w * (omega * i as f64 * dt).sin() * dt);
        }
        let m = self.ship.mass_matrix + self.infinite_added_mass() - integral / omega;
        [m[(0, 0)], m[(1, 1)], m[(5, 5)]]
    }
}

/// Everything a finished case produced.
pub struct CaseResult {
    /// One summary per sea state run.
    pub summaries: Vec<SeaStateSummary>,
    /// The records, `[sea state][mode]`.
    pub records: Vec<Vec<ModeRecord>>,
    /// The comparison table as printed.
    pub table: String,
}

/// The plugin library to use: `--plugin` (relative: from the current directory), else the case's
/// `plugin.path`, else ours ([`locate::default_plugin`]). An existing file is resolved
/// ([`locate::resolved`]).
pub fn plugin_path(case: &Case, opts: &RunOptions) -> anyhow::Result<PathBuf> {
    let p = match (&opts.plugin, &case.plugin.path) {
        (Some(p), _) => {
            std::path::absolute(p).with_context(|| format!("--plugin {}", p.display()))?
        }
        (None, Some(p)) => p.clone(),
        (None, None) => return locate::default_plugin(),
    };
    Ok(if p.exists() { locate::resolved(&p) } else { p })
}

/// The plugin configuration of `mode` (`plugin.passive_config`, `plugin.vented_config` or
/// `plugin.active_config`;
/// `null` = none, for a library other than ours) and the I_CONTROL the mode sends:
/// `plugin.i_control`, with `plugin.log_decimation` (when set) in I_CONTROL(2), our plugin's CSV
/// decimation. Passive and active differ by their configuration only.
fn plugin_config(case: &Case, mode: Mode) -> anyhow::Result<(Option<PathBuf>, [i32; 100])> {
    // Our plugin's CSV decimation override (validated by `Case::validate`).
    let ic = plugin_adapter::i_control(&case.plugin.i_control, case.plugin.log_decimation);
    let path = match mode {
        Mode::Active => case.plugin.active_config.clone(),
        Mode::Vented => case.plugin.vented_config.clone(),
        _ => case.plugin.passive_config.clone(),
    };
    if let Some(p) = path.as_ref().filter(|p| !p.is_file()) {
        let hint = if locate::shipped_fis_dir().is_none() {
            let looked: Vec<String> = locate::fis_search_path()
                .iter()
                .map(|d| d.display().to_string())
                .collect();
            format!(
                " (the shipped fis/ folder was not found; looked in {})",
                looked.join(", ")
            )
        } else {
            String::new()
        };
        anyhow::bail!(
            "plugin configuration {} (mode {mode}) does not exist or is not a file{hint}",
            p.display()
        );
    }
    Ok((path, ic))
}

/// `run_info` of summary.json for a run of `case` over `seas` with `plugin`.
fn run_info(
    case: &Case,
    seas: &[SeaState],
    plugin: Option<&Path>,
    command_line: Option<Vec<String>>,
) -> anyhow::Result<RunInfo> {
    let mut modes = BTreeMap::new();
    for &mode in case.modes.iter().filter(|m| m.uses_plugin()) {
        let (config, ic) = plugin_config(case, mode)?;
        let files = match &config {
            Some(c) => ModeFiles {
                config: Some(HashedFile::of(c)?),
                fis: plugin_adapter::fis_files(c, ic[0])?
                    .iter()
                    .filter(|f| f.is_file())
                    .map(|f| HashedFile::of(f))
                    .collect::<anyhow::Result<_>>()?,
            },
            None => ModeFiles {
                config: None,
                fis: Vec::new(),
            },
        };
        modes.insert(mode.to_string(), files);
    }
    Ok(RunInfo {
        harness_version: env!("CARGO_PKG_VERSION"),
        git_commit: report::run_info::git_commit(),
        command_line,
        case_file: case.source.as_deref().map(HashedFile::of).transpose()?,
        plugin: plugin.map(HashedFile::of).transpose()?,
        modes,
        seeds: seas.iter().map(|s| (s.name.clone(), s.seed)).collect(),
        hydro_database: None,
    })
}

/// Where our plugin logged during one mode: its run log (folder, prefix) and its fallback log
/// with the byte length it had before the mode started (`None` for a library without a
/// configuration).
struct PluginLogFiles<'a> {
    run: Option<&'a (PathBuf, String)>,
    fallback: Option<(&'a Path, u64)>,
    /// The id of the process whose logs these are (the harness, or its `fuzzymoor serve`).
    pid: u32,
}

/// After a failed plugin mode (AQWA stops without MODE 99): keeps the plugin's event log with the
/// outputs as `<stem>_plugin.*` (or discards it when there are none), and puts the plugin's own
/// `ERROR` line, from that event log or else from the fallback log's new lines, into the
/// ERRORFLAG error it explains.
fn after_plugin_failure(
    mut e: anyhow::Error,
    files: &PluginLogFiles<'_>,
    out: Option<&Path>,
    stem: &str,
) -> anyhow::Error {
    let events = files.run.and_then(|(dir, prefix)| match out {
        Some(o) => plugin_adapter::collect_from(dir, prefix, files.pid, o, stem)
            .ok()?
            .into_iter()
            .find(|p| p.to_string_lossy().ends_with(".events.log")),
        None => plugin_adapter::newest_events_log(dir, prefix, files.pid),
    });
    let cause = events
        .and_then(|ev| plugin_adapter::last_error(&ev, 0).map(|l| (l, ev)))
        .or_else(|| {
            let (fallback, from) = files.fallback?;
            plugin_adapter::last_error(fallback, from).map(|l| (l, fallback.to_path_buf()))
        });
    if out.is_none() {
        if let Some((dir, prefix)) = files.run {
            plugin_adapter::discard_from(dir, prefix, files.pid);
        }
        // The per-process temporary folder's fallback log: read, so removed.
        if let Some((fallback, _)) = files.fallback {
            let _ = std::fs::remove_file(fallback);
        }
    }
    if let (Some(HostError::Plugin { cause: c, .. }), Some((line, file))) =
        (e.downcast_mut::<HostError>(), cause)
    {
        *c = Some(PluginCause { line, file });
    }
    e
}

/// What every mode of one sea state shares, computed once: the simulation's retardation kernel
/// and wave loads, and the wind and current with their gusts (seeded from the sea state's seed,
/// so every mode sees the same wind).
pub struct SeaRun {
    sim: Simulation,
    env: Environment,
    /// Whether a run has reported the set-up time yet (only the first one does).
    setup_reported: std::cell::Cell<bool>,
}

impl SeaRun {
    /// Prepares `sea` for `duration` seconds of `case` on `model`.
    pub fn new(model: &Model, case: &Case, sea: &SeaState, duration: f64) -> anyhow::Result<Self> {
        let cfg = SimConfig {
            dt: case.dt,
            duration,
            kernel_length: case.kernel_length,
            cog_fra: model.ship.cog,
            ..SimConfig::default()
        };
        let mut spectrum =
            waves::SeaState::from_h4(sea.h4, sea.tp, sea.gamma, sea.heading, sea.seed);
        // The components span from_h4's 0.12–1.6 rad/s (clipped by the solver to the database's
        // range), the band of the LNG-scale seas. A case's own database whose sea peaks outside
        // that band (a small body: the cylinder's Tp = 0.98 s peaks at 6.4 rad/s, its database
        // spans 0.04–10.5 rad/s) spans the database's whole range instead, so its sea is not
        // missed. A sea inside the band keeps it, so an exported built-in database runs the
        // built-in path's sea.
        let peak = std::f64::consts::TAU / sea.tp;
        let (lo, hi) = spectrum.omega_range;
        if case.hydro.is_some() && !(lo..=hi).contains(&peak) {
            spectrum.omega_range = (0.0, f64::INFINITY);
        }
        let wave = WaveInput::Irregular(spectrum);
        let sim = Simulation::new(&model.ship, &model.db, &wave, cfg)?;
        // Wind and current (docs/hydrodynamics.md "Wind and current").
        let env = model.environment(case, sim.steps(), sea.seed);
        Ok(Self {
            sim,
            env,
            setup_reported: std::cell::Cell::new(false),
        })
    }

    /// A simulation at its start; the first one reports the set-up time, the others 0.
    fn simulation(&self) -> Simulation {
        let first = !self.setup_reported.replace(true);
        self.sim.fresh(if first {
            self.sim.precompute_seconds()
        } else {
            0.0
        })
    }
}

/// Runs one mode in one sea state and returns its record ([`SeaRun::new`], then
/// [`run_mode_in`]).
#[allow(clippy::too_many_arguments)]
pub fn run_mode(
    model: &Model,
    case: &Case,
    sea: &SeaState,
    mode: Mode,
    duration: f64,
    plugin: Option<&Path>,
    out: Option<&Path>,
    tick: &mut dyn FnMut(u64),
) -> anyhow::Result<ModeRecord> {
    let prepared = SeaRun::new(model, case, sea, duration)?;
    run_mode_in(&prepared, model, case, sea, mode, plugin, out, tick)
}

/// Runs one mode of the sea state `prepared` was made for and returns its record.
#[allow(clippy::too_many_arguments)]
pub fn run_mode_in(
    prepared: &SeaRun,
    model: &Model,
    case: &Case,
    sea: &SeaState,
    mode: Mode,
    plugin: Option<&Path>,
    out: Option<&Path>,
    tick: &mut dyn FnMut(u64),
) -> anyhow::Result<ModeRecord> {
    let cog = model.ship.cog;
    let mut sim = prepared.simulation();
    let env = &prepared.env;
    let mut origin = Vector6::zeros();
    origin.fixed_rows_mut::<3>(0).copy_from(&cog);

    let mut moor = MooringSystem::default();
    if mode == Mode::Conventional {
        moor = MooringSystem::new(
            &case.moorings.lines(),
            &case.moorings.fenders(),
            &cog,
            &origin,
        )?;
    }
    if mode == Mode::Free {
        let omega = 2.0 * std::f64::consts::PI / case.moorings.restraint.period;
        moor.restraint = Some(WeakRestraint::new(
            &case.moorings.restraint,
            model.horizontal_inertia_at(omega, case.dt, case.kernel_length),
            origin,
        )?);
    }
    let mut rec = ModeRecord {
        mode: Some(mode),
        lines: moor
            .lines
            .iter()
            .map(|l| (l.spec.name.clone(), l.spec.mbl))
            .collect(),
        fenders: moor
            .fenders
            .iter()
            .map(|f| (f.spec.name.clone(), f.spec.rated_reaction))
            .collect(),
        fender_rated_energy: moor.fenders.iter().map(|f| f.rated_energy()).collect(),
        ..Default::default()
    };
    let manifold = Vector3::from(case.manifold);
    let r_man = manifold - cog;
    let diag = moor.clone();
    // The quay face and its contact with the hull points nearest to it (every mode); the same points
    // give the quay clearance.
    let quay = QuayContact::new(&case.moorings.quay, case.moorings.quay_y, &cog)?;
    let has_moor = !diag.lines.is_empty() || !diag.fenders.is_empty();
    let mut observer = |s: &StepRecord| {
        let p = s.position - origin;
        let deg = 180.0 / std::f64::consts::PI;
        rec.time.push(s.time);
        rec.motion
            .push([p[0], p[1], p[2], p[3] * deg, p[4] * deg, p[5] * deg]);
        let v = s.velocity;
        rec.velocity
            .push([v[0], v[1], v[2], v[3] * deg, v[4] * deg, v[5] * deg]);
        let k = Kinematics::new(&s.position, &s.velocity);
        let pm = k.point(&r_man).0 - manifold;
        rec.manifold.push([pm.x, pm.y, pm.z]);
        rec.wave.push(s.wave_elevation);
        let contact = quay.evaluate(&s.position, &s.velocity).1;
        rec.quay_gap.push(-contact.penetration);
        rec.contact_force.push(contact.normal_force);
        if has_moor {
            let st = diag.state(&s.position, &s.velocity);
            rec.tensions.push(st.tensions);
            rec.reactions
                .push(st.fenders.iter().map(|f| f.reaction).collect());
            rec.energies
                .push(st.fenders.iter().map(|f| f.energy).collect());
        }
        if s.step % 200 == 199 {
            tick(200);
        }
    };
    if mode.uses_plugin() {
        let lib = plugin.context("plugin modes need a library")?;
        let (config, ic) = plugin_config(case, mode)?;
        let mut host = PluginHost::open(lib)?;
        host.i_control = ic;
        host.r_control = plugin_adapter::r_control(&case.plugin.r_control);
        // Our plugin writes its logs where `FUZZYMOOR_LOG_DIR` says (it overrides the
        // configuration's `log.dir`, root src/mooring/config.rs): the run's output folder, or a
        // per-process temporary folder when no files are kept, never the configuration's folder
        // (fis/ is source tree).
        let log_dir = plugin_adapter::log_dir(out);
        if let Some(c) = &config {
            host.env = plugin_adapter::run_env(c, &log_dir);
        }
        let fallback = log_dir.join(plugin_adapter::FALLBACK_LOG);
        let fallback_from = plugin_adapter::log_length(&fallback);
        let result = run_at_berth(&mut sim, &mut host, &quay, env, &mut observer);
        // Where our plugin logs (nothing for a library without a configuration).
        let log = config
            .as_deref()
            .map(|c| plugin_adapter::log_location(c).map(|(_, prefix)| (log_dir.clone(), prefix)))
            .transpose();
        let stem = format!("{}_{}", sea.file_stem(), mode);
        let result = result.map_err(|e| {
            let files = PluginLogFiles {
                run: log.as_ref().ok().and_then(|l| l.as_ref()),
                fallback: config.as_ref().map(|_| (fallback.as_path(), fallback_from)),
                pid: host.log_pid(),
            };
            after_plugin_failure(e, &files, out, &stem)
        });
        let stats =
            result.with_context(|| format!("{} / {mode} with {}", sea.name, lib.display()))?;
        rec.seconds = (
            stats.hydro_seconds + stats.precompute_seconds,
            host.plugin_seconds(),
        );
        rec.plugin_calls = host.counts().total();
        // Collect the plugin's log while `host` still holds the session lock (no other run can
        // start a newer log in this process meanwhile).
        if let Some((dir, prefix)) = log? {
            if let Some(out) = out {
                let moved =
                    plugin_adapter::collect_from(&dir, &prefix, host.log_pid(), out, &stem)?;
                // The MODE 99 SUMMARY lines of the event log cover every step and cost nothing to
                // read; the step CSV (possibly decimated, or off) is only the fallback.
                rec.platforms = plugin_adapter::platform_summaries(&moved)?;
                rec.plugin_files = moved
                    .iter()
                    .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                    .collect();
            } else {
                plugin_adapter::discard_from(&dir, &prefix, host.log_pid());
            }
        }
        drop(host);
    } else {
        let ext: &mut dyn ExternalForce = &mut moor;
        let stats = run_at_berth(&mut sim, ext, &quay, env, &mut observer)
            .with_context(|| format!("{} / {mode}", sea.name))?;
        rec.seconds = (
            stats.hydro_seconds + stats.precompute_seconds,
            stats.external_seconds,
        );
    }
    Ok(rec)
}

/// Runs `sim` with the mode's own external force `inner` at the berth: with the quay contact
/// and the wind and current acting too, whatever the mode.
fn run_at_berth(
    sim: &mut Simulation,
    inner: &mut dyn ExternalForce,
    quay: &QuayContact,
    env: &Environment,
    observer: &mut dyn FnMut(&StepRecord),
) -> anyhow::Result<crate::solver::RunStats> {
    sim.run(
        &mut WithEnvironment {
            inner: &mut WithQuay { inner, quay },
            env,
        },
        observer,
    )
}

/// Before any mode runs: the checks of `fuzzymoor validate` on the configuration of every plugin
/// mode of `case` (ours only: a mode without a configuration is somebody else's library), as the
/// plugin at `plugin` will find it, with the IUFC/RUFC the mode will send. Warnings are printed
/// on stderr; problems stop the run with every message ([`plugin_adapter::Invalid`]). `log_dir`
/// is the plugin's log folder of the run.
pub fn validate_configs(case: &Case, plugin: &Path, log_dir: &Path) -> anyhow::Result<()> {
    let mut seen: Vec<PathBuf> = Vec::new();
    for &mode in case.modes.iter().filter(|m| m.uses_plugin()) {
        let (Some(config), i_control) = plugin_config(case, mode)? else {
            continue;
        };
        if seen.contains(&config) {
            continue;
        }
        let controls = plugin_adapter::Controls {
            i_control,
            r_control: plugin_adapter::r_control(&case.plugin.r_control),
        };
        let v = plugin_adapter::validate(&config, log_dir, plugin, &controls)?;
        for w in &v.warnings {
            eprintln!(
                "warning: {} (mode {mode}, fuzzymoor validate): {w}",
                config.display()
            );
        }
        seen.push(config);
    }
    Ok(())
}

/// Runs a case with command-line overrides; writes the outputs unless `opts.no_files`. The
/// output folder is first cleared of the files an earlier run wrote ([`outputs::prepare`]).
/// Overrides that do not fit the case are a [`UsageError`].
pub fn run_case(case: &Case, opts: &RunOptions) -> anyhow::Result<CaseResult> {
    let (mut case, seas) = opts.apply(case)?;
    let model = Model::for_case(&case)?;
    if case.moorings.quay.points.is_none() {
        case.moorings.quay.points = case.vessel.hull_points.clone();
    }
    let plugin = if case.modes.iter().any(|m| m.uses_plugin()) {
        let p = plugin_path(&case, opts)?;
        // A library that does not load fails now, not after the modes before it have run
        // (the server executable is started per run instead).
        drop(PluginHost::open(&p)?);
        Some(p)
    } else {
        None
    };
    let out = (!opts.no_files).then_some(opts.out.as_path());
    if let Some(p) = &plugin {
        validate_configs(&case, p, &plugin_adapter::log_dir(out))?;
    }
    let mut info = run_info(&case, &seas, plugin.as_deref(), opts.command_line.clone())?;
    info.hydro_database = Some(crate::hydro::case_model::describe(
        &case,
        &model.db,
        &model.ship,
    ));
    if let Some(o) = out {
        std::fs::create_dir_all(o).with_context(|| format!("cannot create {}", o.display()))?;
        outputs::prepare(o, &outputs::planned(&case, &seas))?;
    }
    let steps_per = (case.duration / case.dt).round() as u64;
    let bar = (opts.progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(steps_per * (seas.len() * case.modes.len()) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps {elapsed}/{eta} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut summaries = Vec::new();
    let mut records = Vec::new();
    for sea in &seas {
        let mut recs = Vec::new();
        let prepared = SeaRun::new(&model, &case, sea, case.duration)?;
        for &mode in &case.modes {
            if let Some(b) = &bar {
                b.set_message(format!("{} {mode}", sea.name));
            }
            let mut tick = |n: u64| {
                if let Some(b) = &bar {
                    b.inc(n);
                }
            };
            let r = run_mode_in(
                &prepared,
                &model,
                &case,
                sea,
                mode,
                plugin.as_deref(),
                out,
                &mut tick,
            )?;
            if let Some(o) = out.filter(|_| !opts.no_series) {
                report::write_csv(&o.join(format!("{}_{mode}.csv", sea.file_stem())), &r)?;
            }
            recs.push(r);
        }
        let s = report::summarise(sea, &recs, case.transient, case.dt, &case.limits);
        if let Some(o) = out.filter(|_| !opts.no_series) {
            report::plot::motions_svg(
                &o.join(format!("{}_motions.svg", sea.file_stem())),
                &format!("{} — {} (x axes: time, s)", case.name, sea.name),
                &recs,
            )?;
        }
        summaries.push(s);
        records.push(recs);
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(o) = out {
        report::write_summary(&o.join(outputs::SUMMARY), &case, &summaries, &info)?;
    }
    let table = report::table(&summaries);
    Ok(CaseResult {
        summaries,
        records,
        table,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plugin_configs_per_mode() {
        let mut case = Case::default_case();
        let (active, ic) = plugin_config(&case, Mode::Active).unwrap();
        let active = active.unwrap();
        assert!(active.ends_with(crate::case::DEFAULT_ACTIVE_CONFIG));
        assert!(active.is_absolute());
        assert_eq!(ic, [0; 100]);
        let (passive, ic) = plugin_config(&case, Mode::Passive).unwrap();
        assert!(
            passive
                .unwrap()
                .ends_with(crate::case::DEFAULT_PASSIVE_CONFIG)
        );
        assert_eq!(ic, [0; 100]);
        // Passive and active differ by configuration only: a missing passive configuration is an
        // error, never the active one with a hard-coded I_CONTROL(1) = 2.
        case.plugin.passive_config = Some(PathBuf::from("fis/does_not_exist.json"));
        let e = plugin_config(&case, Mode::Passive).unwrap_err().to_string();
        assert!(
            e.contains("fis/does_not_exist.json") && e.contains("does not exist"),
            "{e}"
        );
        case.plugin.passive_config = Some(active.clone());
        let (p, ic) = plugin_config(&case, Mode::Passive).unwrap();
        assert_eq!((p, ic[0]), (Some(active.clone()), 0));
        // A user's own I_CONTROL is kept.
        case.plugin.i_control = vec![1, 5];
        let (_, ic) = plugin_config(&case, Mode::Passive).unwrap();
        assert_eq!(&ic[..3], &[1, 5, 0]);
        // plugin.log_decimation goes into I_CONTROL(2) in every plugin mode.
        case.plugin.log_decimation = Some(10);
        for mode in [Mode::Passive, Mode::Active] {
            let (_, ic) = plugin_config(&case, mode).unwrap();
            assert_eq!(&ic[..3], &[1, 10, 0], "{mode}");
        }
        // No configuration (a library other than ours): none set.
        case.plugin.passive_config = None;
        assert_eq!(plugin_config(&case, Mode::Passive).unwrap().0, None);
    }

    #[test]
    fn overrides_that_do_not_fit_the_case_are_usage_errors() {
        let case = Case::default_case();
        let opts = |duration, transient, sea_state| RunOptions {
            duration,
            transient,
            sea_state,
            ..RunOptions::default()
        };
        let e = opts(Some(40.0), None, None).apply(&case).unwrap_err();
        assert!(
            e.0.contains("duration = 40 s must exceed transient = 300 s"),
            "{e}"
        );
        let (c, seas) = opts(Some(40.0), Some(10.0), Some(1)).apply(&case).unwrap();
        assert_eq!((c.duration, c.transient, seas.len()), (40.0, 10.0, 1));
        assert_eq!(seas[0].name, "h4-1.8m");
        let e = opts(None, None, Some(2)).apply(&case).unwrap_err();
        assert_eq!(
            e.0,
            "--sea-state 2: the case has 2 sea states (0-based index)"
        );
    }
}
