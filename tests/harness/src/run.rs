//! Running a case: per sea state and mode, one Cummins simulation with that mode's external forces,
//! then the reports (summary.json, CSV, SVG, the comparison table).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use nalgebra::{Vector3, Vector6};

use crate::case::{Case, Mode, SeaState};
use crate::host::{PluginHost, Profile, ensure_default_plugin};
use crate::hydro::{HydroDb, ShipModel};
use crate::moorings::{Kinematics, MooringSystem, WeakRestraint};
use crate::report::{self, ModeRecord, SeaStateSummary, plugin_log};
use crate::solver::{ExternalForce, SimConfig, Simulation, StepRecord};
use crate::waves::{self, WaveInput};

/// Command-line overrides of a case.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Overrides `duration` (s).
    pub duration: Option<f64>,
    /// Overrides `modes`.
    pub modes: Option<Vec<Mode>>,
    /// Runs only this sea state (0-based).
    pub sea_state: Option<usize>,
    /// Overrides the plugin library path.
    pub plugin: Option<PathBuf>,
    /// Show a progress bar (only honoured when stderr is a terminal).
    pub progress: bool,
    /// Write no files (tests that only need the records).
    pub no_files: bool,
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

    /// Rigid-body + A∞ inertia of surge, sway, yaw (kg, kg, kg·m²).
    pub fn horizontal_inertia(&self) -> [f64; 3] {
        let ainf = self
            .db
            .added_mass_inf
            .unwrap_or_else(|| self.db.added_mass_infinite());
        let m = self.ship.mass_matrix + ainf;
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

/// The plugin library to use: `--plugin`, else the case's, else ours (built on demand).
pub fn plugin_path(case: &Case, opts: &RunOptions) -> anyhow::Result<PathBuf> {
    if let Some(p) = &opts.plugin {
        return Ok(p.clone());
    }
    if let Some(p) = &case.plugin.path {
        return Ok(case.resolve(p));
    }
    ensure_default_plugin(Profile::current())
}

/// The plugin configuration of `mode` and the I_CONTROL it needs.
///
/// `passive`: `plugin.passive_config` when that file exists; otherwise the active configuration with
/// I_CONTROL(1) = 2 (our plugin's "constant coefficients" override, plugin README).
fn plugin_config(case: &Case, mode: Mode) -> anyhow::Result<(PathBuf, [i32; 100])> {
    let mut ic = [0i32; 100];
    for (d, s) in ic.iter_mut().zip(&case.plugin.i_control) {
        *d = *s;
    }
    let active = case.plugin.active_config.as_ref().map(|p| case.resolve(p));
    let path = match mode {
        Mode::Active => active,
        _ => match case.plugin.passive_config.as_ref().map(|p| case.resolve(p)) {
            Some(p) if p.exists() => Some(p),
            _ => {
                if ic[0] == 0 {
                    ic[0] = 2;
                }
                active
            }
        },
    };
    let path =
        path.context("plugin.active_config is null: the plugin modes need a configuration")?;
    if !path.exists() {
        anyhow::bail!(
            "plugin configuration {} (mode {mode}) does not exist",
            path.display()
        );
    }
    Ok((path, ic))
}

/// Runs one mode in one sea state and returns its record.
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
    let cog = model.ship.cog;
    let cfg = SimConfig {
        dt: case.dt,
        duration,
        kernel_length: case.kernel_length,
        cog_fra: cog,
        ..SimConfig::default()
    };
    let wave = WaveInput::Irregular(waves::SeaState::from_h4(
        sea.h4,
        sea.tp,
        sea.gamma,
        sea.heading,
        sea.seed,
    ));
    let mut sim = Simulation::new(&model.ship, &model.db, &wave, cfg)?;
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
        moor.restraint = Some(WeakRestraint::new(
            &case.moorings.restraint,
            model.horizontal_inertia(),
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
        ..Default::default()
    };
    let manifold = Vector3::from(case.manifold);
    let r_man = manifold - cog;
    let diag = moor.clone();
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
        if has_moor {
            let st = diag.state(&s.position, &s.velocity);
            rec.tensions.push(st.tensions);
            rec.reactions
                .push(st.fenders.iter().map(|f| f.reaction).collect());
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
        for (d, s) in host.r_control.iter_mut().zip(&case.plugin.r_control) {
            *d = *s;
        }
        host.env.push((
            crate::host::CONFIG_ENV.to_string(),
            config.display().to_string(),
        ));
        let stats = sim
            .run(&mut host, &mut observer)
            .with_context(|| format!("{} / {mode} with {}", sea.name, lib.display()))?;
        rec.seconds = (
            stats.hydro_seconds + stats.precompute_seconds,
            host.plugin_seconds(),
        );
        rec.plugin_calls = host.counts().total();
        // Collect the plugin's log while `host` still holds the session lock (no other run can
        // start a newer log in this process meanwhile).
        if let Some(out) = out {
            let (dir, prefix) = plugin_log::log_location(&config)?;
            let moved =
                plugin_log::collect(&dir, &prefix, out, &format!("{}_{}", sea.file_stem(), mode))?;
            if let Some(csv) = moved.iter().find(|p| {
                p.extension().is_some_and(|e| e == "csv")
                    && !p.to_string_lossy().ends_with(".diag.csv")
            }) {
                rec.platforms = plugin_log::summarise(csv)?;
            }
            rec.plugin_files = moved
                .iter()
                .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .collect();
        }
        drop(host);
    } else {
        let ext: &mut dyn ExternalForce = &mut moor;
        let stats = sim
            .run(ext, &mut observer)
            .with_context(|| format!("{} / {mode}", sea.name))?;
        rec.seconds = (
            stats.hydro_seconds + stats.precompute_seconds,
            stats.external_seconds,
        );
    }
    Ok(rec)
}

/// Runs a case with command-line overrides; writes the outputs unless `opts.no_files`.
pub fn run_case(case: &Case, opts: &RunOptions) -> anyhow::Result<CaseResult> {
    let mut case = case.clone();
    if let Some(d) = opts.duration {
        case.duration = d;
    }
    if let Some(m) = &opts.modes {
        case.modes = m.clone();
    }
    case.validate().map_err(|m| anyhow::anyhow!("{m}"))?;
    let seas: Vec<SeaState> = match opts.sea_state {
        Some(i) => vec![case.sea_states.get(i).cloned().with_context(|| {
            format!(
                "--sea-state {i}: the case has {} sea states (0-based index)",
                case.sea_states.len()
            )
        })?],
        None => case.sea_states.clone(),
    };
    let model = Model::lng_default()?;
    let plugin = if case.modes.iter().any(|m| m.uses_plugin()) {
        Some(plugin_path(&case, opts)?)
    } else {
        None
    };
    let out = (!opts.no_files).then_some(opts.out.as_path());
    if let Some(o) = out {
        std::fs::create_dir_all(o).with_context(|| format!("cannot create {}", o.display()))?;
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
        for &mode in &case.modes {
            if let Some(b) = &bar {
                b.set_message(format!("{} {mode}", sea.name));
            }
            let mut tick = |n: u64| {
                if let Some(b) = &bar {
                    b.inc(n);
                }
            };
            let r = run_mode(
                &model,
                &case,
                sea,
                mode,
                case.duration,
                plugin.as_deref(),
                out,
                &mut tick,
            )?;
            if let Some(o) = out {
                report::write_csv(&o.join(format!("{}_{mode}.csv", sea.file_stem())), &r)?;
            }
            recs.push(r);
        }
        let s = report::summarise(sea, &recs, case.transient, case.dt, &case.limits);
        if let Some(o) = out {
            report::plot::motions_svg(
                &o.join(format!("{}_motions.svg", sea.file_stem())),
                &format!("{} — {}", case.name, sea.name),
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
        report::write_summary(&o.join("summary.json"), &case.name, &summaries)?;
    }
    let table = report::table(&summaries);
    Ok(CaseResult {
        summaries,
        records,
        table,
    })
}
