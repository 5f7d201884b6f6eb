//! Outputs of a run: statistics, `summary.json`, per-mode time-series CSV, PIANC criteria, the
//! comparison table and the SVG plots.
//!
//! Conventions: motions are displacements of the COG from the definition (berth) position, FRA axes;
//! translations in m, angles in degrees (finite Euler angles RX, RY, RZ). Statistics skip the case's
//! `transient` at the start of the record.
//! * `significant` = 2 × the standard deviation about the mean (significant single amplitude);
//! * `rms` = root mean square of the displacement itself (about the berth position, so it includes the
//!   mean offset);
//! * `max_velocity` = max |velocity| (m/s, deg/s);
//! * `std` = standard deviation about the mean (the seed paper's model-test statistic);
//! * `range` = max − min (peak to peak, the paper's "range of motion");
//! * `max_abs` = max |x|, the largest single amplitude from the berth position (the static
//!   equilibrium at t = 0, before the waves);
//! * `bands` (COG motions only) = `std` split by frequency band ([`bands`]).

pub mod bands;
pub mod plot;
pub mod plugin_log;
pub mod run_info;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::case::{Limits, Mode, SeaState};
use plugin_log::PlatformSummary;

/// DOF names in POSITION order.
pub const DOF: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
/// DOF units in reports.
pub const DOF_UNIT: [&str; 6] = ["m", "m", "m", "deg", "deg", "deg"];

/// The committed time series of one mode in one sea state.
#[derive(Debug, Clone, Default)]
pub struct ModeRecord {
    /// Mode.
    pub mode: Option<Mode>,
    /// Time (s).
    pub time: Vec<f64>,
    /// COG displacement from the berth position: surge, sway, heave (m), roll, pitch, yaw (deg).
    pub motion: Vec<[f64; 6]>,
    /// COG velocity: m/s and deg/s.
    pub velocity: Vec<[f64; 6]>,
    /// Displacement of the manifold point from its berth position, FRA x, y, z (m).
    pub manifold: Vec<[f64; 3]>,
    /// Wave elevation at the COG (m), when the solver provides it.
    pub wave: Vec<f64>,
    /// Smallest distance (m) from the port side of the parallel mid-body to the quay front per step;
    /// negative = the hull is in the quay face by that much (the contact's elastic penetration).
    pub quay_gap: Vec<f64>,
    /// Total normal hull–quay contact force per step (N), [`crate::quay`].
    pub contact_force: Vec<f64>,
    /// Line names, MBLs (N), and tensions per step (N).
    pub lines: Vec<(String, f64)>,
    /// Tension per step per line (N).
    pub tensions: Vec<Vec<f64>>,
    /// Fender names and rated reactions (N).
    pub fenders: Vec<(String, f64)>,
    /// Reaction per step per fender (N).
    pub reactions: Vec<Vec<f64>>,
    /// Rated energy per fender (J), in [`ModeRecord::fenders`] order.
    pub fender_rated_energy: Vec<f64>,
    /// Static absorbed energy per step per fender (J).
    pub energies: Vec<Vec<f64>>,
    /// Platforms, from the plugin's step log.
    pub platforms: Vec<PlatformSummary>,
    /// Files of the plugin's log that were moved into the output folder.
    pub plugin_files: Vec<String>,
    /// Wall seconds in the hydrodynamics and in the external forces (plugin calls or moorings).
    pub seconds: (f64, f64),
    /// USER_FORCE calls made (0 for modes without the plugin).
    pub plugin_calls: u64,
}

/// Statistics of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Maximum.
    pub max: f64,
    /// Minimum.
    pub min: f64,
    /// 2 × standard deviation about the mean.
    pub significant: f64,
    /// Root mean square.
    pub rms: f64,
    /// Max |velocity|.
    pub max_velocity: f64,
    /// Standard deviation about the mean.
    pub std: f64,
    /// max − min.
    pub range: f64,
    /// max |x| (from the berth position).
    pub max_abs: f64,
    /// `std` per frequency band (COG motions; absent for the manifold).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bands: Option<bands::Bands>,
}

/// Statistics of `x` (and `v` for the velocity).
pub fn stats(x: &[f64], v: &[f64]) -> Stats {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n;
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = x.iter().copied().fold(f64::INFINITY, f64::min);
    Stats {
        max,
        min,
        significant: 2.0 * var.sqrt(),
        rms: (x.iter().map(|a| a * a).sum::<f64>() / n).sqrt(),
        max_velocity: v.iter().map(|a| a.abs()).fold(0.0, f64::max),
        std: var.sqrt(),
        range: max - min,
        max_abs: x.iter().map(|a| a.abs()).fold(0.0, f64::max),
        bands: None,
    }
}

/// One PIANC criterion evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Criterion {
    /// Limit (m or deg).
    pub limit: f64,
    /// `"peak-to-peak"` or `"zero-to-peak"`.
    pub measure: &'static str,
    /// The measured value (max − min, or max |x| for sway).
    pub value: f64,
    /// value / limit × 100.
    pub percent_of_limit: f64,
    /// Time with |x − mean| > limit/2 (peak-to-peak) or |x| > limit (zero-to-peak) (s).
    pub exceedance_time: f64,
}

/// PIANC WG24 (1995) criteria, hydro-model.md §4.1: values are peak-to-peak except sway, which is
/// zero-to-peak; the measured value is the maximum over the record.
pub fn pianc(
    record: &ModeRecord,
    from: usize,
    dt: f64,
    limits: &Limits,
) -> BTreeMap<&'static str, Criterion> {
    let mut out = BTreeMap::new();
    for (d, lim) in limits.as_array().into_iter().enumerate() {
        let Some(limit) = lim else { continue };
        let x: Vec<f64> = record.motion[from..].iter().map(|m| m[d]).collect();
        if x.is_empty() {
            continue;
        }
        let s = stats(&x, &[]);
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let (measure, value, over) = if DOF[d] == "sway" {
            (
                "zero-to-peak",
                s.max.abs().max(s.min.abs()),
                x.iter().filter(|a| a.abs() > limit).count(),
            )
        } else {
            (
                "peak-to-peak",
                s.max - s.min,
                x.iter().filter(|a| (*a - mean).abs() > 0.5 * limit).count(),
            )
        };
        out.insert(
            DOF[d],
            Criterion {
                limit,
                measure,
                value,
                percent_of_limit: 100.0 * value / limit,
                exceedance_time: over as f64 * dt,
            },
        );
    }
    out
}

/// Mooring extremes of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MooringSummary {
    /// Per line: max tension (N) and % MBL.
    pub lines: BTreeMap<String, (f64, f64)>,
    /// Highest % MBL over all lines.
    pub max_line_percent_mbl: f64,
    /// Per fender extremes.
    pub fenders: BTreeMap<String, FenderSummary>,
    /// Highest % rated reaction over all fenders.
    pub max_fender_percent_rated: f64,
    /// Highest % rated energy over all fenders.
    pub max_fender_percent_rated_energy: f64,
}

/// Extremes of one fender.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FenderSummary {
    /// Max reaction (N).
    pub max_reaction: f64,
    /// Max reaction in % of the rated reaction R_r.
    pub percent_rated_reaction: f64,
    /// Max static absorbed energy (J).
    pub max_energy: f64,
    /// Max energy in % of the rated energy E_r (energy at 52.5 % deflection).
    pub percent_rated_energy: f64,
}

fn mooring_summary(r: &ModeRecord, from: usize) -> MooringSummary {
    let mut lines = BTreeMap::new();
    let mut max_line = 0.0f64;
    for (i, (name, mbl)) in r.lines.iter().enumerate() {
        let t = r.tensions[from..]
            .iter()
            .map(|row| row[i])
            .fold(0.0, f64::max);
        max_line = max_line.max(100.0 * t / mbl);
        lines.insert(name.clone(), (t, 100.0 * t / mbl));
    }
    let mut fenders = BTreeMap::new();
    let (mut max_f, mut max_e) = (0.0f64, 0.0f64);
    for (i, (name, rated)) in r.fenders.iter().enumerate() {
        let col = |rows: &[Vec<f64>]| rows[from..].iter().map(|row| row[i]).fold(0.0, f64::max);
        let t = col(&r.reactions);
        let e = if r.energies.is_empty() {
            0.0
        } else {
            col(&r.energies)
        };
        let er = r.fender_rated_energy.get(i).copied().unwrap_or(f64::NAN);
        max_f = max_f.max(100.0 * t / rated);
        max_e = max_e.max(100.0 * e / er);
        fenders.insert(
            name.clone(),
            FenderSummary {
                max_reaction: t,
                percent_rated_reaction: 100.0 * t / rated,
                max_energy: e,
                percent_rated_energy: 100.0 * e / er,
            },
        );
    }
    MooringSummary {
        lines,
        max_line_percent_mbl: max_line,
        fenders,
        max_fender_percent_rated: max_f,
        max_fender_percent_rated_energy: max_e,
    }
}

/// Everything about one sea state, as written to summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct SeaStateSummary {
    /// Sea-state name.
    pub name: String,
    /// H4% (m).
    pub h4: f64,
    /// Hs = H4%/1.27 (m).
    pub hs: f64,
    /// Tp (s).
    pub tp: f64,
    /// JONSWAP γ.
    pub gamma: f64,
    /// Heading (deg).
    pub heading: f64,
    /// RNG seed of the wave phases.
    pub seed: u64,
    /// Per mode, per DOF statistics of the COG motion.
    pub modes: BTreeMap<String, BTreeMap<String, Stats>>,
    /// Per mode, statistics of the manifold displacement (x, y, z in m).
    pub manifold: BTreeMap<String, BTreeMap<String, Stats>>,
    /// Per mode, PIANC criteria.
    pub pianc: BTreeMap<String, BTreeMap<&'static str, Criterion>>,
    /// Per mode (modes with lines or fenders), line %MBL and fender %rated reaction.
    pub moorings: BTreeMap<String, MooringSummary>,
    /// Per mode, clearance between the hull and the quay front.
    pub quay: BTreeMap<String, QuaySummary>,
    /// Per mode (plugin modes), platform stroke/force/alarms from the plugin's step log.
    pub platforms: BTreeMap<String, Vec<PlatformSummary>>,
    /// Per mode: steps, wall seconds (hydrodynamics, external forces), USER_FORCE calls.
    pub run: BTreeMap<String, RunSummary>,
}

/// Clearance between the hull and the quay front over a record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuaySummary {
    /// Smallest gap (m); negative = the hull is in the quay face by that much (elastic penetration
    /// of the contact).
    pub min_gap: f64,
    /// Time with a gap ≤ 0 (s).
    pub contact_time: f64,
    /// Largest total normal contact force of the quay on the hull (N).
    pub max_contact_force: f64,
    /// Number of contacts: steps where the contact force becomes non-zero after a step without.
    pub contact_events: u64,
}

/// Run bookkeeping of one mode.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Committed steps.
    pub steps: usize,
    /// Wall seconds in the hydrodynamics.
    pub hydro_seconds: f64,
    /// Wall seconds in the external forces (the plugin calls for plugin modes).
    pub external_seconds: f64,
    /// USER_FORCE calls.
    pub plugin_calls: u64,
    /// Plugin log files moved into the output folder.
    pub plugin_files: Vec<String>,
}

/// Builds the summary of one sea state from its mode records.
pub fn summarise(
    sea: &SeaState,
    records: &[ModeRecord],
    transient: f64,
    dt: f64,
    limits: &Limits,
) -> SeaStateSummary {
    let mut s = SeaStateSummary {
        name: sea.name.clone(),
        h4: sea.h4,
        hs: sea.hs(),
        tp: sea.tp,
        gamma: sea.gamma,
        heading: sea.heading,
        seed: sea.seed,
        modes: BTreeMap::new(),
        manifold: BTreeMap::new(),
        pianc: BTreeMap::new(),
        moorings: BTreeMap::new(),
        quay: BTreeMap::new(),
        platforms: BTreeMap::new(),
        run: BTreeMap::new(),
    };
    for r in records {
        let name = r.mode.map(|m| m.name()).unwrap_or("?").to_string();
        let from = r
            .time
            .partition_point(|&t| t < r.time.first().copied().unwrap_or(0.0) + transient);
        // `Case::validate` leaves at least two steps after the transient; never fall back to the
        // start-up.
        let from = from.min(r.time.len().saturating_sub(1));
        let mut dofs = BTreeMap::new();
        for (d, dof) in DOF.iter().enumerate() {
            let x: Vec<f64> = r.motion[from..].iter().map(|m| m[d]).collect();
            let v: Vec<f64> = r.velocity[from..].iter().map(|m| m[d]).collect();
            let mut st = stats(&x, &v);
            st.bands = Some(bands::bands(&x, dt));
            dofs.insert(dof.to_string(), st);
        }
        s.modes.insert(name.clone(), dofs);
        let mut man = BTreeMap::new();
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let x: Vec<f64> = r.manifold[from..].iter().map(|m| m[k]).collect();
            let v: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
            man.insert(axis.to_string(), stats(&x, &v));
        }
        s.manifold.insert(name.clone(), man);
        s.pianc.insert(name.clone(), pianc(r, from, dt, limits));
        if !r.lines.is_empty() || !r.fenders.is_empty() {
            s.moorings.insert(name.clone(), mooring_summary(r, from));
        }
        if r.quay_gap.len() > from {
            let g = &r.quay_gap[from..];
            let (_, max_contact_force, contact_events) =
                crate::quay::contact_stats(r.contact_force.get(from..).unwrap_or_default(), dt);
            s.quay.insert(
                name.clone(),
                QuaySummary {
                    min_gap: g.iter().copied().fold(f64::INFINITY, f64::min),
                    contact_time: g.iter().filter(|v| **v <= 0.0).count() as f64 * dt,
                    max_contact_force,
                    contact_events,
                },
            );
        }
        if !r.platforms.is_empty() {
            s.platforms.insert(name.clone(), r.platforms.clone());
        }
        s.run.insert(
            name,
            RunSummary {
                steps: r.time.len(),
                hydro_seconds: r.seconds.0,
                external_seconds: r.seconds.1,
                plugin_calls: r.plugin_calls,
                plugin_files: r.plugin_files.clone(),
            },
        );
    }
    s
}

/// Writes `summary.json` = `{"case": name, "duration": s, "dt": s, "transient": s, "run_info":
/// {…}, "sea_states": [...]}`.
pub fn write_summary(
    path: &Path,
    case: &crate::case::Case,
    seas: &[SeaStateSummary],
    run_info: &run_info::RunInfo,
) -> anyhow::Result<()> {
    #[derive(Serialize)]
    struct Top<'a> {
        case: &'a str,
        duration: f64,
        dt: f64,
        transient: f64,
        run_info: &'a run_info::RunInfo,
        sea_states: &'a [SeaStateSummary],
    }
    let text = serde_json::to_string_pretty(&Top {
        case: &case.name,
        duration: case.duration,
        dt: case.dt,
        transient: case.transient,
        run_info,
        sea_states: seas,
    })?;
    std::fs::write(path, text + "\n")
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// Appends `x` to `out` in the form of `format!("{x:e}")` (`1.5e-7`, `-2e3`, `0e0`, `NaN`,
/// `inf`): the shortest digits that read back as `x`, nearest to it, from `zmij`, several
/// times faster than core::fmt. The text is core::fmt's but for an exact tie between two
/// shortest strings, which core::fmt rounds up and zmij to even: the same length, and both
/// read back as the same `x`.
pub fn push_exp(out: &mut Vec<u8>, digits: &mut zmij::Buffer, x: f64) {
    if !x.is_finite() {
        out.extend_from_slice(if x.is_nan() {
            b"NaN"
        } else if x > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let s = digits.format_finite(x).as_bytes();
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    let (mantissa, exp) = match s.iter().position(|&c| c == b'e') {
        Some(i) => (
            &s[..i],
            std::str::from_utf8(&s[i + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0),
        ),
        None => (s, 0),
    };
    // mantissa = the digits with the decimal point after `int_len` of them
    let int_len = mantissa
        .iter()
        .position(|&c| c == b'.')
        .unwrap_or(mantissa.len());
    let mut d: [u8; 40] = [0; 40];
    let mut n = 0;
    for &c in mantissa.iter().filter(|c| c.is_ascii_digit()) {
        if n < d.len() {
            d[n] = c;
            n += 1;
        }
    }
    let lead = d[..n].iter().take_while(|&&c| c == b'0').count();
    let digits = &d[lead..n];
    let end = digits.len() - digits.iter().rev().take_while(|&&c| c == b'0').count();
    let digits = &digits[..end];
    if neg {
        out.push(b'-');
    }
    let Some((first, rest)) = digits.split_first() else {
        out.extend_from_slice(b"0e0");
        return;
    };
    out.push(*first);
    if !rest.is_empty() {
        out.push(b'.');
        out.extend_from_slice(rest);
    }
    let e = i32::try_from(int_len).unwrap_or(0) - i32::try_from(lead).unwrap_or(0) + exp - 1;
    let _ = write!(out, "e{e}");
}

/// Writes the time series of one mode as CSV (header with units; full precision).
pub fn write_csv(path: &Path, r: &ModeRecord) -> anyhow::Result<()> {
    let f = std::fs::File::create(path)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let mut head = String::from("time_s");
    for (d, u) in DOF.iter().zip(DOF_UNIT) {
        write!(head, ",{d}_{u}")?;
    }
    for (d, u) in DOF.iter().zip(DOF_UNIT) {
        write!(head, ",{d}_vel_{u}ps")?;
    }
    head.push_str(",manifold_x_m,manifold_y_m,manifold_z_m");
    if !r.wave.is_empty() {
        head.push_str(",wave_m");
    }
    for (n, _) in &r.lines {
        write!(head, ",T_{n}_N")?;
    }
    for (n, _) in &r.fenders {
        write!(head, ",R_{n}_N")?;
    }
    writeln!(w, "{head}")?;
    let mut line = Vec::with_capacity(512);
    for i in 0..r.time.len() {
        line.clear();
        write!(line, "{}", r.time[i])?;
        let row = r.motion[i]
            .iter()
            .chain(&r.velocity[i])
            .chain(&r.manifold[i])
            .chain(r.wave.get(i))
            .chain(r.tensions.get(i).into_iter().flatten())
            .chain(r.reactions.get(i).into_iter().flatten());
        let mut digits = zmij::Buffer::new();
        for v in row {
            line.push(b',');
            push_exp(&mut line, &mut digits, *v);
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    w.flush()?;
    Ok(())
}

/// Noise floor of the comparison lines (m for surge, sway, heave; deg for roll, pitch, yaw): where
/// the reference mode's significant amplitude is below it, the table prints `n/a` instead of a
/// percentage. 0.01 m / 0.01° is 0.5 % of the PIANC gas-tanker limits (2 m, 2°); below it a
/// percentage compares noise, e.g. a beam-sea surge of 0.9 mm against 1.9 mm would read −106 %.
pub const NOISE_FLOOR: f64 = 0.01;

/// One comparison cell: the reduction of `value` against `reference` in %
/// ((reference − value)/reference × 100; positive = smaller than the reference), `n/a` when the
/// reference is below [`NOISE_FLOOR`].
pub fn reduction_cell(reference: f64, value: f64) -> String {
    if reference < NOISE_FLOOR {
        "n/a".into()
    } else {
        format!("{:.1}", 100.0 * (reference - value) / reference)
    }
}

/// Unit numbers as a compact label: `unit 3`, `units 1–6`, `units 1–2, 5`.
fn units_label(units: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < units.len() {
        let mut j = i;
        while j + 1 < units.len() && units[j + 1] == units[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            units[i].to_string()
        } else {
            format!("{}–{}", units[i], units[j])
        });
        i = j + 1;
    }
    let noun = if units.len() == 1 { "unit" } else { "units" };
    format!("{noun} {}", parts.join(", "))
}

/// The comparison table: per sea state, per mode, significant amplitudes per DOF, then the reduction
/// of `active` against `conventional` and against `passive` in % (see [`reduction_cell`]), then per
/// mode the worst PIANC criterion, the moorings, the quay gap and the platforms (units with
/// identical figures share one line).
pub fn table(seas: &[SeaStateSummary]) -> String {
    let mut s = String::new();
    for sea in seas {
        let _ = writeln!(
            s,
            "{}: H4% = {} m (Hs = {:.2} m), Tp = {} s, gamma = {}, heading = {} deg — significant amplitude (2 sigma)",
            sea.name, sea.h4, sea.hs, sea.tp, sea.gamma, sea.heading
        );
        let _ = write!(s, "  {:<22}", "mode");
        for (d, u) in DOF.iter().zip(DOF_UNIT) {
            let _ = write!(s, "{:>13}", format!("{d} ({u})"));
        }
        let _ = writeln!(s);
        for (mode, dofs) in ordered(&sea.modes) {
            let _ = write!(s, "  {mode:<22}");
            for d in DOF {
                let _ = write!(s, "{:>13.4}", dofs[d].significant);
            }
            let _ = writeln!(s);
        }
        if let Some(a) = sea.modes.get("active") {
            for (reference, label) in [
                ("conventional", "active vs conv. (%)"),
                ("passive", "active vs passive (%)"),
            ] {
                let Some(r) = sea.modes.get(reference) else {
                    continue;
                };
                let _ = write!(s, "  {label:<22}");
                for d in DOF {
                    let cell = reduction_cell(r[d].significant, a[d].significant);
                    let _ = write!(s, "{cell:>13}");
                }
                let _ = writeln!(s);
            }
        }
        for (mode, p) in ordered(&sea.pianc) {
            let worst = p
                .iter()
                .max_by(|a, b| a.1.percent_of_limit.total_cmp(&b.1.percent_of_limit));
            if let Some((dof, c)) = worst {
                let _ = writeln!(
                    s,
                    "  PIANC {mode:<16} worst: {dof} {:.1} % of {} {} ({}), exceeded {:.1} s",
                    c.percent_of_limit,
                    c.limit,
                    if *dof == "sway" || *dof == "surge" || *dof == "heave" {
                        "m"
                    } else {
                        "deg"
                    },
                    c.measure,
                    c.exceedance_time
                );
            }
        }
        for (mode, m) in ordered(&sea.moorings) {
            let _ = writeln!(
                s,
                "  moorings {mode:<13} max line {:.1} % MBL, max fender {:.1} % rated reaction, {:.1} % rated energy",
                m.max_line_percent_mbl,
                m.max_fender_percent_rated,
                m.max_fender_percent_rated_energy
            );
        }
        for (mode, q) in ordered(&sea.quay) {
            let _ = writeln!(s, "  quay {mode:<17} {}", quay_line(q));
        }
        for (mode, ps) in ordered(&sea.platforms) {
            // Units with identical figures (as printed) share one line, in first-unit order.
            let mut lines: Vec<(Vec<usize>, String)> = Vec::new();
            for p in ps {
                let text = format!(
                    "max |stroke| {:.3} m, max |leg force| {:.0} kN, max util stroke/force/holding {:.0}/{:.0}/{:.0} %, alarm steps {}, pad detached {} of {} steps",
                    p.max_abs_stroke,
                    p.max_abs_leg_force / 1e3,
                    100.0 * p.max_util_stroke,
                    100.0 * p.max_util_leg_force,
                    100.0 * p.max_util_holding,
                    p.alarm_steps,
                    p.detached_steps,
                    p.rows
                );
                match lines.iter_mut().find(|(_, t)| *t == text) {
                    Some((units, _)) => units.push(p.unit),
                    None => lines.push((vec![p.unit], text)),
                }
            }
            for (units, text) in lines {
                let _ = writeln!(s, "  platform {mode:<13} {}: {text}", units_label(&units));
            }
        }
    }
    s
}

/// The quay line of the table: the smallest gap and, when the hull touched the quay, a flag with
/// the contact time, the number of contacts and the peak contact force.
fn quay_line(q: &QuaySummary) -> String {
    let mut line = format!("min gap {:.2} m", q.min_gap);
    if q.contact_time > 0.0 || q.contact_events > 0 {
        let _ = write!(
            line,
            ", ** QUAY CONTACT ** {:.1} s in {} contacts, peak {:.2} MN",
            q.contact_time,
            q.contact_events,
            q.max_contact_force / 1e6
        );
    } else {
        line.push_str(", no quay contact");
    }
    line
}

/// Map entries in report mode order (free, conventional, vented, passive, active), then any others.
fn ordered<V>(m: &BTreeMap<String, V>) -> Vec<(&str, &V)> {
    let mut v: Vec<(&str, &V)> = m.iter().map(|(k, v)| (k.as_str(), v)).collect();
    v.sort_by_key(|(k, _)| {
        Mode::ALL
            .iter()
            .position(|m| m.name() == *k)
            .unwrap_or(usize::MAX)
    });
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_exp_writes_what_the_lower_exp_format_writes() {
        let mut digits = zmij::Buffer::new();
        let (mut same, mut ties) = (0, 0);
        let mut check = |x: f64| {
            let mut out = Vec::new();
            push_exp(&mut out, &mut digits, x);
            let ours = String::from_utf8(out).unwrap();
            let core = format!("{x:e}");
            if ours == core {
                same += 1;
                return;
            }
            // Only a tie between two shortest strings may differ (core::fmt rounds it up,
            // zmij to even): the same length and exponent, and both read back as `x`.
            ties += 1;
            let back: f64 = ours.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{ours} vs {core}");
            assert_eq!(ours.len(), core.len(), "{ours} vs {core}");
            assert_eq!(
                ours.split_once('e').map(|p| p.1),
                core.split_once('e').map(|p| p.1)
            );
        };
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1.5e-7,
            123.456,
            1e16,
            1e15,
            1e21,
            1e22,
            1e-5,
            1e-4,
            100.0,
            1234567.0,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9007199254740993.0,
            0.30000000000000004,
        ] {
            check(x);
        }
        for k in -330..=310 {
            check(10f64.powi(k));
            check(-3.7 * 10f64.powi(k));
        }
        // random bit patterns (every exponent) and random values of a record's scale
        let mut s = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..200_000 {
            check(f64::from_bits(next()));
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            check((u - 0.5) * 2.0e7);
            check(u * 1e-3);
        }
        assert!(ties * 1000 < same, "{ties} ties in {same}");
    }

    #[test]
    fn stats_of_a_sine() {
        let n = 10_000;
        let x: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * i as f64 / 100.0).sin())
            .collect();
        let s = stats(&x, &[-3.0, 2.0]);
        assert!((s.max - 1.5).abs() < 1e-9 && (s.min - 0.5).abs() < 1e-9);
        // σ of a sine = a/√2 → 2σ = 0.7071.
        assert!((s.significant - 2.0 * 0.5 / 2f64.sqrt()).abs() < 1e-9);
        assert!((s.rms - (1.0f64 + 0.125).sqrt()).abs() < 1e-9);
        assert_eq!(s.max_velocity, 3.0);
        assert!((s.std - 0.5 / 2f64.sqrt()).abs() < 1e-9);
        assert!((s.range - 1.0).abs() < 1e-9 && (s.max_abs - 1.5).abs() < 1e-9);
        let s = stats(&[-2.0, 0.5, 1.0], &[]);
        assert_eq!((s.max_abs, s.range), (2.0, 3.0));
    }

    #[test]
    fn table_reports_reduction_of_active_against_conventional() {
        let sea = SeaState {
            name: "s".into(),
            h4: 1.8,
            tp: 9.0,
            gamma: 3.3,
            heading: 90.0,
            seed: 1,
        };
        let rec = |mode: Mode, amp: f64| {
            let mut r = ModeRecord {
                mode: Some(mode),
                ..Default::default()
            };
            for i in 0..1000 {
                let t = i as f64 * 0.1;
                let x = amp * (0.7 * t).sin();
                r.time.push(t);
                r.motion.push([0.0, x, 0.0, 2.0 * x, 1e-6 * x, 0.0]);
                r.velocity.push([0.0; 6]);
                r.manifold.push([0.0; 3]);
            }
            r
        };
        let s = summarise(
            &sea,
            &[rec(Mode::Conventional, 1.0), rec(Mode::Active, 0.9)],
            0.0,
            0.1,
            &Limits::default(),
        );
        let t = table(&[s]);
        let row = t
            .lines()
            .find(|l| l.contains("active vs conv. (%)"))
            .unwrap();
        let cells: Vec<&str> = row.split_whitespace().skip(4).collect();
        // surge n/a (zero), sway 10.0 %, heave n/a, roll 10.0 %, pitch n/a (1e-6 scale), yaw n/a.
        assert_eq!(cells, ["n/a", "10.0", "n/a", "10.0", "n/a", "n/a"], "{row}");
    }

    #[test]
    fn comparison_lines_against_conventional_and_passive_with_a_noise_floor() {
        let sea = SeaState {
            name: "s".into(),
            h4: 0.8,
            tp: 9.0,
            gamma: 3.3,
            heading: 90.0,
            seed: 1,
        };
        // Sine amplitudes a give significant amplitudes 2σ = a·√2: surge 0.9 mm / 1.9 mm (below
        // the floor), sway 0.5 / 0.4 / 0.45 m.
        let rec = |mode: Mode, surge: f64, sway: f64| {
            let mut r = ModeRecord {
                mode: Some(mode),
                ..Default::default()
            };
            for i in 0..1000 {
                let t = i as f64 * 0.1;
                let w = (0.7 * t).sin() * std::f64::consts::SQRT_2 / 2.0;
                r.time.push(t);
                r.motion.push([surge * w, sway * w, 0.0, 0.0, 0.0, 0.0]);
                r.velocity.push([0.0; 6]);
                r.manifold.push([0.0; 3]);
            }
            r
        };
        let s = summarise(
            &sea,
            &[
                rec(Mode::Conventional, 0.0009, 0.5),
                rec(Mode::Passive, 0.0009, 0.45),
                rec(Mode::Active, 0.0019, 0.4),
            ],
            0.0,
            0.1,
            &Limits::default(),
        );
        let t = table(&[s]);
        let cells = |label: &str| -> Vec<String> {
            let row = t.lines().find(|l| l.contains(label)).expect(label);
            row[2 + 22..]
                .split_whitespace()
                .map(str::to_string)
                .collect()
        };
        assert_eq!(
            cells("active vs conv. (%)"),
            ["n/a", "20.0", "n/a", "n/a", "n/a", "n/a"],
            "{t}"
        );
        assert_eq!(
            cells("active vs passive (%)"),
            ["n/a", "11.1", "n/a", "n/a", "n/a", "n/a"],
            "{t}"
        );
        assert_eq!(reduction_cell(0.0099, 0.02), "n/a");
        assert_eq!(reduction_cell(0.01, 0.02), "-100.0");
    }

    #[test]
    fn identical_platform_lines_are_collapsed() {
        let unit = |unit: usize, stroke: f64| PlatformSummary {
            unit,
            max_abs_stroke: stroke,
            max_abs_leg_force: 1.2e5,
            max_util_stroke: 0.5,
            max_util_leg_force: 0.6,
            max_util_holding: 0.7,
            alarm_steps: 3,
            max_alarm: 1,
            detached_steps: 0,
            rows: 100,
        };
        assert_eq!(units_label(&[1, 2, 3, 4, 5, 6]), "units 1–6");
        assert_eq!(units_label(&[1, 2, 5]), "units 1–2, 5");
        assert_eq!(units_label(&[4]), "unit 4");
        let mut sea = summarise(
            &SeaState {
                name: "s".into(),
                h4: 0.8,
                tp: 9.0,
                gamma: 3.3,
                heading: 90.0,
                seed: 1,
            },
            &[],
            0.0,
            0.1,
            &Limits::default(),
        );
        // 0.2004 and 0.2001 print alike (0.200 m): same line.
        let ps = vec![
            unit(1, 0.2004),
            unit(2, 0.2001),
            unit(3, 0.3),
            unit(4, 0.2),
            unit(5, 0.2),
            unit(6, 0.2),
        ];
        sea.platforms.insert("active".into(), ps);
        let t = table(&[sea]);
        let lines: Vec<&str> = t.lines().filter(|l| l.contains("platform")).collect();
        assert_eq!(lines.len(), 2, "{t}");
        assert!(
            lines[0].starts_with("  platform active        units 1–2, 4–6: max |stroke| 0.200 m"),
            "{t}"
        );
        assert!(
            lines[1].starts_with("  platform active        unit 3: max |stroke| 0.300 m"),
            "{t}"
        );
    }

    #[test]
    fn pianc_measures_and_exceedance() {
        let mut r = ModeRecord::default();
        for i in 0..100 {
            let t = i as f64 * 0.1;
            r.time.push(t);
            // sway: 1.0 m for the second half; roll: ±1.5 deg square wave.
            let sway = if i >= 50 { 2.5 } else { 0.0 };
            let roll = if i % 2 == 0 { 1.5 } else { -1.5 };
            r.motion.push([0.0, sway, 0.0, roll, 0.0, 0.0]);
        }
        let p = pianc(&r, 0, 0.1, &Limits::default());
        let sway = p["sway"];
        assert_eq!(sway.measure, "zero-to-peak");
        assert!((sway.value - 2.5).abs() < 1e-12 && (sway.percent_of_limit - 125.0).abs() < 1e-9);
        assert!((sway.exceedance_time - 5.0).abs() < 1e-9);
        let roll = p["roll"];
        assert!((roll.value - 3.0).abs() < 1e-12 && (roll.percent_of_limit - 150.0).abs() < 1e-9);
        assert!((roll.exceedance_time - 10.0).abs() < 1e-9);
        assert!(!p.contains_key("heave"));
    }
}
