//! `report.md` and its SVG plots, rendered from `study.json` alone, so a committed study's report
//! can be re-rendered and checked (`aqwa-harness study-report DIR/study.json --check`).
//!
//! Reductions are printed in % (`100 × (1 − active/reference)`, positive = active moves less),
//! `± ci95` where there are at least two seeds. The plots show the reduction of active against
//! the study's reference (`plot_comparison`: conventional, else passive, else vented) with
//! its 95 % interval as a vertical bar: against Tp (one line per H4%), against H4% (one line
//! per Tp), and per frequency band against Tp; one column per variant and heading.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;

use super::REPORT_FILE;
use super::aggregate::{BANDS, COMPARISONS, ConditionResult, METRICS, StudyResult};
use super::stats::Reduction;
use crate::report::{DOF, DOF_UNIT};

/// The plot files next to `report.md`.
pub const PLOTS: [&str; 3] = [
    "reduction_vs_tp.svg",
    "reduction_vs_h4.svg",
    "reduction_by_band.svg",
];

/// Series colours (the run plots' palette plus two).
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(120, 120, 120),
];
/// Colour names in [`COLOURS`] order, for the legends.
const COLOUR_NAMES: [&str; 6] = ["blue", "red", "green", "purple", "orange", "grey"];

/// Every file of the report: (file name, content): `report.md` and [`PLOTS`].
pub fn render(result: &StudyResult) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = vec![(REPORT_FILE.to_string(), markdown(result))];
    for (name, svg) in PLOTS.iter().zip(plots(result)?) {
        files.push((name.to_string(), svg));
    }
    Ok(files)
}

/// Writes the report's files into `dir`.
pub fn write(dir: &Path, result: &StudyResult) -> anyhow::Result<()> {
    for (name, text) in render(result)? {
        let p = dir.join(&name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

/// The report files of `dir` that differ from a fresh render of `result` (missing ones too).
pub fn check(dir: &Path, result: &StudyResult) -> anyhow::Result<Vec<String>> {
    let mut stale = Vec::new();
    for (name, text) in render(result)? {
        if std::fs::read_to_string(dir.join(&name)).ok().as_deref() != Some(text.as_str()) {
            stale.push(name);
        }
    }
    Ok(stale)
}

/// A reduction in % with its interval: `+5.3 ± 2.1`, `+5.3` (one seed), `n/a` (no moving DOF).
fn pct(r: &Reduction) -> String {
    match (r.mean, r.ci95) {
        (Some(m), Some(c)) => format!("{:+.1} ± {:.1}", 100.0 * m, 100.0 * c),
        (Some(m), None) => format!("{:+.1}", 100.0 * m),
        _ => "n/a".into(),
    }
}

/// The DOF list of a reduction, or `none`.
fn dof_list(r: &Reduction) -> String {
    if r.dofs.is_empty() {
        "none".into()
    } else {
        r.dofs.join(", ")
    }
}

/// The report's Markdown.
pub fn markdown(s: &StudyResult) -> String {
    let mut o = String::new();
    let g = &s.grid;
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(o, "# Study: {}\n", s.study);
    let _ = writeln!(
        o,
        "Rendered from `study.json` by `aqwa-harness study-report`; do not edit by hand.\n"
    );
    let _ = writeln!(
        o,
        "- Grid: H4% {} m; Tp {} s; headings {}°; JONSWAP γ = {}.",
        list(&g.h4),
        list(&g.tp),
        list(&g.heading),
        g.gamma
    );
    if !g.variants.is_empty() {
        let _ = writeln!(o, "- Variants of the case (each runs the whole grid):\n");
        let _ = writeln!(o, "  | variant | what differs |\n  |---|---|");
        for v in &g.variants {
            let _ = writeln!(o, "  | {} | {} |", v.name, v.description);
        }
        let _ = writeln!(o);
    }
    if !g.wind.is_empty() || !g.current.is_empty() {
        let labels = |v: Vec<String>| v.join(", ");
        let _ = writeln!(
            o,
            "- Wind and current axes (speed m/s toward direction °, the `heading` convention): \
winds {}; currents {}.",
            labels(g.wind.iter().map(|w| w.label()).collect()),
            labels(g.current.iter().map(|c| c.label()).collect())
        );
    }
    let _ = writeln!(
        o,
        "- Seeds {} ({} per condition; every mode of a seed sees the same waves), {} s per \
record at Δt = {} s, statistics after a {} s start transient.",
        g.seeds
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        g.seeds.len(),
        s.duration,
        s.dt,
        s.transient
    );
    let _ = writeln!(o, "- Modes: {}.", s.modes.join(", "));
    // The moving DOFs are judged by the conventional mode when it ran, else by the reference
    // (aggregate.rs).
    let mover = if s.modes.iter().any(|m| m == "conventional") {
        "conventional"
    } else {
        "reference"
    };
    let _ = writeln!(
        o,
        "- Reduction = the mean over the moving DOFs of 1 − active/reference, taken on the seed \
means, in % (positive: active moves less). A DOF moves when the {mover} mode's std, \
averaged over the seeds, is ≥ {} m (translations) or {}° (rotations); for a band, when its \
{mover} band std is. ± is the Student-t 95 % confidence half-width over the seeds, from the \
per-seed reductions.",
        s.moving_threshold, s.moving_threshold
    );
    let _ = writeln!(
        o,
        "- Metrics: `std` (standard deviation), `range` (max − min), `max_abs` (largest |x| from \
the berth position), `significant` (2 std).\n"
    );
    checks(&mut o, s);
    for (key, title) in [
        ("active_vs_conventional", "Active against conventional"),
        ("active_vs_passive", "Active against passive"),
        ("active_vs_vented", "Active against vented"),
    ] {
        if !s.conditions.iter().any(|c| c.reduction.contains_key(key)) {
            continue;
        }
        let _ = writeln!(o, "## {title} (reduction, %)\n");
        head(&mut o, s);
        for m in METRICS {
            let _ = write!(o, " {m} |");
        }
        let _ = writeln!(o, " moving DOFs |");
        let _ = writeln!(o, "{}{}---|", rule(s), "---|".repeat(METRICS.len()));
        for c in &s.conditions {
            let Some(r) = c.reduction.get(key) else {
                continue;
            };
            cells(&mut o, s, c);
            for m in METRICS {
                let _ = write!(o, " {} |", r.metric(m).map(pct).unwrap_or_default());
            }
            let _ = writeln!(o, " {} |", dof_list(&r.std));
        }
        let _ = writeln!(o);
    }
    if s.conditions
        .iter()
        .any(|c| c.reduction.contains_key("active_vs_conventional"))
    {
        let _ = writeln!(
            o,
            "## By frequency band: std, active against conventional (reduction, %)\n"
        );
        let _ = writeln!(
            o,
            "Slow ω < 0.3 rad/s, resonant 0.3 ≤ ω < 0.5 rad/s (roll resonance 0.42 rad/s), wave \
ω ≥ 0.5 rad/s; the moving DOFs of each band in brackets.\n"
        );
        head(&mut o, s);
        let _ = writeln!(o, " slow | resonant | wave |");
        let _ = writeln!(o, "{}---|---|---|", rule(s));
        for c in &s.conditions {
            let Some(r) = c.reduction.get("active_vs_conventional") else {
                continue;
            };
            cells(&mut o, s, c);
            for b in BANDS {
                let band = &r.bands[b];
                let _ = write!(o, " {} ({}) |", pct(band), dof_list(band));
            }
            let _ = writeln!(o);
        }
        let _ = writeln!(o);
    }
    motions(&mut o, s);
    let _ = writeln!(o, "## Plots\n");
    match plot_comparison(s) {
        Some((_, reference)) => {
            let _ = writeln!(
                o,
                "Active against {reference}, mean reduction over the moving DOFs with its 95 % \
interval; one column per {}heading.\n",
                if s.grid.variants.is_empty() {
                    ""
                } else {
                    "variant and "
                }
            );
        }
        None => {
            let _ = writeln!(
                o,
                "This study has active without a conventional, passive or vented mode to compare \
it with, so the plots are empty.\n"
            );
        }
    }
    for (p, what) in PLOTS
        .iter()
        .zip(["against Tp", "against H4%", "by band, against Tp"])
    {
        let _ = writeln!(o, "![reduction {what}]({p})\n");
    }
    o
}

/// Whether the study's conditions have a wind axis and a current axis.
fn axes(s: &StudyResult) -> (bool, bool) {
    (
        s.conditions.iter().any(|c| c.wind.is_some()),
        s.conditions.iter().any(|c| c.current.is_some()),
    )
}

/// Whether the study's conditions have a variant axis.
fn has_variants(s: &StudyResult) -> bool {
    s.conditions.iter().any(|c| c.variant.is_some())
}

/// A condition table's leading header cells: the variant, H4%, Tp, heading, and wind and
/// current, each when the grid has that axis.
fn head(o: &mut String, s: &StudyResult) {
    if has_variants(s) {
        let _ = write!(o, "| variant ");
    }
    let _ = write!(o, "| H4% (m) | Tp (s) | heading (°) |");
    let (w, c) = axes(s);
    if w {
        let _ = write!(o, " wind |");
    }
    if c {
        let _ = write!(o, " current |");
    }
}

/// The separator cells under [`head`].
fn rule(s: &StudyResult) -> String {
    let (w, c) = axes(s);
    format!(
        "{}|---|---|---|{}{}",
        if has_variants(s) { "|---" } else { "" },
        if w { "---|" } else { "" },
        if c { "---|" } else { "" }
    )
}

/// A condition's leading cells, as [`head`].
fn cells(o: &mut String, s: &StudyResult, c: &ConditionResult) {
    if has_variants(s) {
        let _ = write!(o, "| {} ", c.variant.as_deref().unwrap_or("–"));
    }
    let _ = write!(o, "| {} | {} | {} |", c.h4, c.tp, c.heading);
    let (w, cu) = axes(s);
    if w {
        let _ = write!(o, " {} |", c.wind.map_or("–".into(), |x| x.describe()));
    }
    if cu {
        let _ = write!(o, " {} |", c.current.map_or("–".into(), |x| x.describe()));
    }
}

/// The acceptance figures per mode over every condition and seed.
fn checks(o: &mut String, s: &StudyResult) {
    let _ = writeln!(o, "## Checks over every condition and seed\n");
    let _ = writeln!(
        o,
        "| mode | steps with a pad released | max quay penetration (m) | quay contacts | max quay \
contact force (MN) | max pad holding utilisation (%) | max leg stroke utilisation (%) |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|");
    for m in &s.modes {
        let ex: Vec<_> = s
            .conditions
            .iter()
            .filter_map(|c| c.extremes.get(m))
            .collect();
        let detached: u64 = ex.iter().map(|e| e.pad_detached_steps).sum();
        let pen = ex
            .iter()
            .map(|e| e.max_quay_penetration)
            .fold(f64::NEG_INFINITY, f64::max);
        let contacts: u64 = ex.iter().map(|e| e.quay_contact_events).sum();
        let force = ex
            .iter()
            .map(|e| e.max_quay_contact_force)
            .fold(0.0, f64::max);
        let opt = |f: &dyn Fn(&super::aggregate::Extremes) -> Option<f64>| {
            ex.iter()
                .filter_map(|e| f(e))
                .reduce(f64::max)
                .map(|v| format!("{:.0}", 100.0 * v))
                .unwrap_or_else(|| "–".into())
        };
        let pen = if pen > 0.0 {
            format!("{pen:.3}")
        } else {
            format!("none (min gap {:.2})", -pen)
        };
        let _ = writeln!(
            o,
            "| {m} | {detached} | {pen} | {contacts} | {:.2} | {} | {} |",
            force / 1e6,
            opt(&|e| e.max_util_holding),
            opt(&|e| e.max_util_stroke)
        );
    }
    let _ = writeln!(o);
}

/// Seed means of the std per DOF and mode.
fn motions(o: &mut String, s: &StudyResult) {
    let _ = writeln!(o, "## Motions: std, mean over the seeds\n");
    head(o, s);
    let _ = write!(o, " mode |");
    for (d, u) in DOF.iter().zip(DOF_UNIT) {
        let _ = write!(o, " {d} ({u}) |");
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "{}---|{}", rule(s), "---|".repeat(DOF.len()));
    for c in &s.conditions {
        for m in &s.modes {
            let Some(dofs) = c.modes.get(m) else { continue };
            cells(o, s, c);
            let _ = write!(o, " {m} |");
            for d in DOF {
                let _ = write!(o, " {:.4} |", dofs[d].std.mean);
            }
            let _ = writeln!(o);
        }
    }
    let _ = writeln!(o);
}

/// The reduction a panel row shows for a condition.
type Pick<'a> = Box<dyn Fn(&ConditionResult) -> Option<&Reduction> + 'a>;
/// One panel row of a plot: its label and the reduction it shows per condition.
type RowPick<'a> = (&'a str, Pick<'a>);

/// The comparison the plots show, as its `reduction` key and reference mode: the first of
/// [`COMPARISONS`] (active against conventional, passive, vented) that the study has.
fn plot_comparison(s: &StudyResult) -> Option<(&'static str, &'static str)> {
    COMPARISONS
        .into_iter()
        .find(|(key, _, _)| s.conditions.iter().any(|c| c.reduction.contains_key(*key)))
        .map(|(key, _, reference)| (key, reference))
}

/// The three plots' SVG text, in [`PLOTS`] order.
fn plots(s: &StudyResult) -> anyhow::Result<Vec<String>> {
    // Without a comparison the panels stay empty; they are titled as the first one.
    let (key, _, reference) = COMPARISONS[0];
    let (key, reference) = plot_comparison(s).unwrap_or((key, reference));
    let metric_rows = || -> Vec<RowPick<'_>> {
        ["std", "range", "max_abs"]
            .into_iter()
            .map(|m| {
                let f: Pick<'_> = Box::new(move |c| c.reduction.get(key).and_then(|r| r.metric(m)));
                (m, f)
            })
            .collect()
    };
    let band_rows: Vec<RowPick<'_>> = BANDS
        .into_iter()
        .map(|b| {
            let f: Pick<'_> = Box::new(move |c| c.reduction.get(key).and_then(|r| r.bands.get(b)));
            (b, f)
        })
        .collect();
    Ok(vec![
        grid_plot(
            s,
            &format!("Reduction (%), active vs {reference}, against Tp"),
            &metric_rows(),
            Axis::Tp,
        )?,
        grid_plot(
            s,
            &format!("Reduction (%), active vs {reference}, against H4%"),
            &metric_rows(),
            Axis::H4,
        )?,
        grid_plot(
            s,
            &format!("Band std reduction (%), active vs {reference}, against Tp"),
            &band_rows,
            Axis::Tp,
        )?,
    ])
}

/// The x axis of a plot; the series are the other of H4% and Tp.
#[derive(Clone, Copy)]
enum Axis {
    Tp,
    H4,
}

impl Axis {
    fn x(self, c: &ConditionResult) -> f64 {
        match self {
            Axis::Tp => c.tp,
            Axis::H4 => c.h4,
        }
    }
    fn series(self, c: &ConditionResult) -> f64 {
        match self {
            Axis::Tp => c.h4,
            Axis::H4 => c.tp,
        }
    }
    fn x_label(self) -> &'static str {
        match self {
            Axis::Tp => "Tp (s)",
            Axis::H4 => "H4% (m)",
        }
    }
    fn series_label(self, v: f64) -> String {
        match self {
            Axis::Tp => format!("H4% {v} m"),
            Axis::H4 => format!("Tp {v} s"),
        }
    }
}

/// The plots' columns: one per variant (in the grid's order; one column without variants) and
/// heading.
fn panel_columns(s: &StudyResult) -> Vec<(Option<&str>, f64)> {
    let variants: Vec<Option<&str>> = if s.grid.variants.is_empty() {
        vec![None]
    } else {
        s.grid
            .variants
            .iter()
            .map(|v| Some(v.name.as_str()))
            .collect()
    };
    variants
        .into_iter()
        .flat_map(|v| s.grid.heading.iter().map(move |&h| (v, h)))
        .collect()
}

/// A grid of panels: one row per `rows` entry, one column per variant and heading
/// ([`panel_columns`]); in each, one line per series value with 95 % bars.
fn grid_plot(
    s: &StudyResult,
    title: &str,
    rows: &[RowPick<'_>],
    axis: Axis,
) -> anyhow::Result<String> {
    let columns = panel_columns(s);
    let series: Vec<f64> = match axis {
        Axis::Tp => s.grid.h4.clone(),
        Axis::H4 => s.grid.tp.clone(),
    };
    let legend: Vec<String> = series
        .iter()
        .enumerate()
        .map(|(i, v)| {
            format!(
                "{} {}",
                axis.series_label(*v),
                COLOUR_NAMES[i % COLOUR_NAMES.len()]
            )
        })
        .collect();
    let plotted = &s.conditions;
    let xs: Vec<f64> = plotted.iter().map(|c| axis.x(c)).collect();
    let (x0, x1) = span(&xs, 0.05);
    let cols = columns.len().max(1);
    let (w, h) = (340 * cols as u32 + 40, 230 * rows.len() as u32 + 70);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!("{title}; {}", legend.join(", ")),
                ("sans-serif", 16),
            )
            .map_err(plot_err)?;
        let cells = root.split_evenly((rows.len(), cols));
        for (r, (row_label, pick)) in rows.iter().enumerate() {
            // One y range per row, 0 included.
            let mut ys = vec![0.0];
            for c in plotted {
                if let Some(red) = pick(c)
                    && let Some(m) = red.mean
                {
                    let e = red.ci95.unwrap_or(0.0);
                    ys.extend([100.0 * (m - e), 100.0 * (m + e)]);
                }
            }
            let (y0, y1) = span(&ys, 0.08);
            for (k, &(variant, heading)) in columns.iter().enumerate() {
                let area = &cells[r * cols + k];
                let caption = match variant {
                    Some(v) => format!("{row_label}, {v}, heading {heading}°"),
                    None => format!("{row_label}, heading {heading}°"),
                };
                let mut chart = ChartBuilder::on(area)
                    .caption(caption, ("sans-serif", 13))
                    .margin(6)
                    .x_label_area_size(24)
                    .y_label_area_size(44)
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(plot_err)?;
                chart
                    .configure_mesh()
                    .x_labels(6)
                    .y_labels(5)
                    .x_desc(axis.x_label())
                    .label_style(("sans-serif", 10))
                    .draw()
                    .map_err(plot_err)?;
                chart
                    .draw_series(LineSeries::new(
                        [(x0, 0.0), (x1, 0.0)],
                        BLACK.stroke_width(1),
                    ))
                    .map_err(plot_err)?;
                for (i, &sv) in series.iter().enumerate() {
                    let colour = COLOURS[i % COLOURS.len()];
                    let mut pts: Vec<(f64, f64, Option<f64>)> = plotted
                        .iter()
                        .filter(|c| {
                            c.variant.as_deref() == variant
                                && c.heading == heading
                                && axis.series(c) == sv
                        })
                        .filter_map(|c| {
                            let red = pick(c)?;
                            Some((axis.x(c), 100.0 * red.mean?, red.ci95.map(|e| 100.0 * e)))
                        })
                        .collect();
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    chart
                        .draw_series(LineSeries::new(
                            pts.iter().map(|p| (p.0, p.1)),
                            colour.stroke_width(2),
                        ))
                        .map_err(plot_err)?;
                    chart
                        .draw_series(
                            pts.iter()
                                .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
                        )
                        .map_err(plot_err)?;
                    chart
                        .draw_series(pts.iter().filter_map(|p| {
                            let e = p.2?;
                            Some(PathElement::new(
                                vec![(p.0, p.1 - e), (p.0, p.1 + e)],
                                colour.stroke_width(1),
                            ))
                        }))
                        .map_err(plot_err)?;
                }
            }
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// `[lo, hi]` of `v` widened by `pad` of its span (a unit span around a single value).
fn span(v: &[f64], pad: f64) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let d = if hi > lo { (hi - lo) * pad } else { 0.5 };
    (lo - d, hi + d)
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plotting failed: {e:?}")
}
