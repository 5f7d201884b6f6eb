//! SVG plots (plotters, SVG backend only, no system fonts: text is emitted as SVG `<text>`).
//!
//! One file per sea state: a grid with one row per DOF and one column per mode, the same y range in
//! every row so the modes compare at a glance — the layout of the seed paper's Fig. 8.

use std::path::Path;

use plotters::prelude::*;

use super::{DOF, DOF_UNIT, ModeRecord};

/// Largest number of points drawn per series.
const MAX_POINTS: usize = 3000;

const COLOURS: [RGBColor; 4] = [
    RGBColor(120, 120, 120),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// Draws the motions of every record side by side into `path`.
pub fn motions_svg(path: &Path, title: &str, records: &[ModeRecord]) -> anyhow::Result<()> {
    let cols = records.len().max(1);
    let (w, h) = (360 * cols as u32 + 40, 6 * 170 + 60);
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(plot_err)?;
    let cells = root.split_evenly((6, cols));
    for d in 0..6 {
        // Common y range for the row.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in records {
            for m in &r.motion {
                lo = lo.min(m[d]);
                hi = hi.max(m[d]);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        for (c, r) in records.iter().enumerate() {
            let area = &cells[d * cols + c];
            let t0 = r.time.first().copied().unwrap_or(0.0);
            let t1 = r.time.last().copied().unwrap_or(1.0).max(t0 + 1e-6);
            let mode = r.mode.map(|m| m.name()).unwrap_or("?");
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{mode}: {} ({})", DOF[d], DOF_UNIT[d]),
                    ("sans-serif", 13),
                )
                .margin(6)
                .x_label_area_size(22)
                .y_label_area_size(52)
                .build_cartesian_2d(t0..t1, lo..hi)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .y_labels(5)
                .label_style(("sans-serif", 10))
                .draw()
                .map_err(plot_err)?;
            // At most ~MAX_POINTS points per series keep the SVG small (every k-th sample).
            let stride = r.time.len().div_ceil(MAX_POINTS).max(1);
            let colour = COLOURS[r.mode.map(|m| m as usize).unwrap_or(0) % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    r.time
                        .iter()
                        .zip(&r.motion)
                        .step_by(stride)
                        .map(|(t, m)| (*t, m[d])),
                    colour.stroke_width(1),
                ))
                .map_err(plot_err)?;
        }
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plotting failed: {e:?}")
}
