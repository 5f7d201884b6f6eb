//! SVG pictures of a model, as `fis plot` writes them: its membership functions (MATLAB
//! `plotmf`) and its control surfaces (MATLAB `gensurf`). Plain SVG from a small hand-written
//! writer (`svg.rs`); no fonts or plotting crates needed.
//!
//! [`write_all`] writes every picture of a model into a folder; [`mf_plot`], [`surface_plot`]
//! and [`curve_plot`] return one picture as SVG text.

use std::path::{Path, PathBuf};

use super::svg::{self, Svg, colormap, n, palette, simplify, text_width, tick_label, ticks};
use super::{Evaluator, Fis, FisType, Variable};

/// Default surface grid points per axis (MATLAB `gensurf` uses 15; 31 shows the rule cells).
pub const DEFAULT_GRID: usize = 31;
/// Default number of points of a one-input model's output curve.
pub const DEFAULT_CURVE_POINTS: usize = 201;
/// Samples per membership-function curve before simplification.
const MF_SAMPLES: usize = 1201;

/// What [`write_all`] wrote: the files, and notes about pictures a model has no use for.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Plots {
    /// Paths of the SVG files written, in writing order (inputs, outputs, surfaces).
    pub files: Vec<PathBuf>,
    /// Why a picture was not drawn (a Sugeno output has no fuzzy sets; a model without inputs
    /// or outputs has no surface), one sentence each.
    pub notes: Vec<String>,
}

/// A picture that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct PlotError {
    /// The file that could not be written.
    pub path: PathBuf,
    /// The operating system's error.
    #[source]
    pub source: std::io::Error,
}

pub use super::summary::fmt_short;

/// `[lo hi]` as MATLAB's `mat2str` writes a range, in [`fmt_short`] form.
pub use super::summary::range_text as range_str;

/// Writes every picture of `fis` into the existing folder `dir`, as `fis plot` does:
/// `STEM_input<k>_<name>.svg` per input, `STEM_output<k>_<name>.svg` per Mamdani output and
/// `STEM_surface<k>_<name>.svg` per output (a surface over the 0-based inputs `pair`, the
/// others held at their range midpoints, on a `grid` × `grid` grid, default [`DEFAULT_GRID`];
/// a curve of `grid` points, default [`DEFAULT_CURVE_POINTS`], for one-input models).
/// An existing file of the same name is replaced.
pub fn write_all(
    fis: &Fis,
    stem: &str,
    dir: &Path,
    pair: (usize, usize),
    grid: Option<usize>,
) -> Result<Plots, PlotError> {
    let mut plots = Plots::default();
    let mut put = |name: String, text: String| -> Result<(), PlotError> {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| PlotError {
            path: path.clone(),
            source,
        })?;
        plots.files.push(path);
        Ok(())
    };
    for (i, v) in fis.inputs().iter().enumerate() {
        let label = format!("Input {}", i + 1);
        put(
            format!("{stem}_input{}_{}.svg", i + 1, sanitize(&v.name)),
            mf_plot(fis.name(), &label, v),
        )?;
    }
    let sugeno = matches!(fis.fis_type(), FisType::Sugeno);
    let mut notes = Vec::new();
    for (j, v) in fis.outputs().iter().enumerate() {
        if sugeno {
            notes.push(format!(
                "output {} ({}) is a Sugeno output: its MFs are constants/linear functions of \
                 the inputs, not fuzzy sets, so it has no plotmf picture",
                j + 1,
                v.name
            ));
            continue;
        }
        let label = format!("Output {}", j + 1);
        put(
            format!("{stem}_output{}_{}.svg", j + 1, sanitize(&v.name)),
            mf_plot(fis.name(), &label, v),
        )?;
    }
    if fis.num_inputs() == 0 || fis.num_outputs() == 0 {
        notes.push("the model has no inputs or no outputs: no control surface".to_string());
        plots.notes = notes;
        return Ok(plots);
    }
    let mut ev = Evaluator::new(fis);
    for j in 0..fis.num_outputs() {
        let name = sanitize(&fis.outputs()[j].name);
        let text = if fis.num_inputs() == 1 {
            curve_plot(fis, &mut ev, j, grid.unwrap_or(DEFAULT_CURVE_POINTS))
        } else {
            surface_plot(fis, &mut ev, j, pair, grid.unwrap_or(DEFAULT_GRID))
        };
        put(format!("{stem}_surface{}_{name}.svg", j + 1), text)?;
    }
    plots.notes = notes;
    Ok(plots)
}

/// File-name-safe form of a variable or model name.
pub fn sanitize(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() { "_".to_string() } else { t }
}

/// The plotted x interval of a variable: its range, widened when degenerate.
fn plot_range(r: [f64; 2]) -> (f64, f64) {
    if r[1] > r[0] {
        (r[0], r[1])
    } else {
        (r[0] - 1.0, r[0] + 1.0)
    }
}

/// Membership functions of one variable over its range (MATLAB `plotmf`).
pub fn mf_plot(model_name: &str, label: &str, v: &Variable) -> String {
    let (lo, hi) = plot_range(v.range);
    let xs: Vec<f64> = (0..MF_SAMPLES)
        .map(|k| lo + (hi - lo) * k as f64 / (MF_SAMPLES - 1) as f64)
        .collect();
    let curves: Vec<Vec<f64>> = v
        .mfs
        .iter()
        .map(|mf| xs.iter().map(|&x| mf.kind.eval(x)).collect())
        .collect();
    let ymax = curves
        .iter()
        .flatten()
        .copied()
        .filter(|y| y.is_finite())
        .fold(1.0_f64, f64::max);

    // Label placement: each MF's name above its peak, stacked on up to 4 rows to avoid overlap.
    let (w, h, left, right) = (780.0, 440.0, 78.0, 750.0);
    let font = 12.0;
    let peak_x: Vec<f64> = curves.iter().map(|c| peak(&xs, c)).collect();
    let mut order: Vec<usize> = (0..curves.len()).collect();
    order.sort_by(|&a, &b| peak_x[a].total_cmp(&peak_x[b]));
    let to_px = |x: f64| left + (x - lo) / (hi - lo) * (right - left);
    let mut row_end: Vec<f64> = Vec::new();
    let mut level = vec![0usize; curves.len()];
    let mut label_x = vec![0.0; curves.len()];
    for &k in &order {
        let tw = text_width(&v.mfs[k].name, font) + 10.0;
        let cx = to_px(peak_x[k]).clamp(left + tw / 2.0, right - tw / 2.0);
        label_x[k] = cx;
        let lv = row_end
            .iter()
            .position(|&end| end <= cx - tw / 2.0)
            .unwrap_or_else(|| {
                if row_end.len() < 4 {
                    row_end.push(f64::NEG_INFINITY);
                    row_end.len() - 1
                } else {
                    // All rows full: the row whose last label ends first.
                    (0..row_end.len())
                        .min_by(|&a, &b| row_end[a].total_cmp(&row_end[b]))
                        .unwrap_or(0)
                }
            });
        row_end[lv] = cx + tw / 2.0;
        level[k] = lv;
    }
    let rows = row_end.len().max(1) as f64;
    let top = 62.0 + rows * 16.0;
    let bottom = h - 60.0;
    let to_py = |y: f64| bottom - y / ymax * (bottom - top);

    let title = format!("{label}: {}", v.name);
    let mut s = Svg::new(
        w,
        h,
        &format!("{model_name} - {title} membership functions"),
    );
    s.text(
        left,
        26.0,
        17.0,
        "start",
        "font-weight=\"bold\" fill=\"#222\"",
        &title,
    );
    s.text(
        left,
        45.0,
        12.0,
        "start",
        "fill=\"#666\"",
        &format!(
            "{model_name}  \u{b7}  range {}  \u{b7}  {} membership function{}",
            range_str(v.range),
            v.mfs.len(),
            if v.mfs.len() == 1 { "" } else { "s" }
        ),
    );
    axes_2d(
        &mut s,
        (left, right, top, bottom),
        (lo, hi),
        (0.0, ymax),
        &v.name,
        "Degree of membership",
        true,
    );
    if v.mfs.is_empty() {
        s.text(
            (left + right) / 2.0,
            (top + bottom) / 2.0,
            14.0,
            "middle",
            "fill=\"#999\"",
            "no membership functions (NumMFs=0)",
        );
    }
    let clip = format!(
        "<clipPath id=\"plotarea\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n<g clip-path=\"url(#plotarea)\">\n",
        n(left),
        n(top - 2.0),
        n(right - left),
        n(bottom - top + 4.0)
    );
    s.raw(&clip);
    for (k, c) in curves.iter().enumerate() {
        let pts: Vec<(f64, f64)> = xs
            .iter()
            .zip(c)
            .map(|(&x, &y)| (to_px(x), to_py(if y.is_finite() { y } else { 0.0 })))
            .collect();
        let pts = simplify(&pts, 0.05);
        let mut area = pts.clone();
        area.push((right, bottom));
        area.push((left, bottom));
        s.path(
            &area,
            true,
            &format!(
                "fill=\"{}\" fill-opacity=\"0.08\" stroke=\"none\"",
                palette(k)
            ),
        );
        s.path(
            &pts,
            false,
            &format!(
                "fill=\"none\" stroke=\"{}\" stroke-width=\"2.2\" stroke-linejoin=\"round\"",
                palette(k)
            ),
        );
    }
    s.raw("</g>\n");
    for (k, mf) in v.mfs.iter().enumerate() {
        let ly = top - 8.0 - level[k] as f64 * 16.0;
        let px = to_px(peak_x[k]).clamp(left, right);
        // A faint leader from the label row down to the curve's peak.
        s.raw(&format!(
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"0.8\" stroke-dasharray=\"2,2\" stroke-opacity=\"0.6\"/>\n",
            n(px),
            n(ly + 3.0),
            n(px),
            n(top),
            palette(k)
        ));
        s.text(
            label_x[k],
            ly,
            font,
            "middle",
            &format!("fill=\"{}\" font-weight=\"bold\"", palette(k)),
            &mf.name,
        );
    }
    s.finish()
}

/// The x of a curve's maximum: the middle of its first plateau of maximal value.
fn peak(xs: &[f64], ys: &[f64]) -> f64 {
    let m = ys
        .iter()
        .copied()
        .filter(|y| y.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() || m <= 0.0 {
        return (xs[0] + xs[xs.len() - 1]) / 2.0;
    }
    let tol = m * 1e-9;
    let first = ys.iter().position(|&y| y >= m - tol).unwrap_or(0);
    let mut last = first;
    while last + 1 < ys.len() && ys[last + 1] >= m - tol {
        last += 1;
    }
    (xs[first] + xs[last]) / 2.0
}

/// Grid lines, frame, ticks and axis titles of a 2-D plot area `(left, right, top, bottom)`.
#[allow(clippy::too_many_arguments)]
fn axes_2d(
    s: &mut Svg,
    (left, right, top, bottom): (f64, f64, f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    xlabel: &str,
    ylabel: &str,
    grid: bool,
) {
    let px = |x: f64| left + (x - x0) / (x1 - x0) * (right - left);
    let py = |y: f64| bottom - (y - y0) / (y1 - y0) * (bottom - top);
    let xt = ticks(x0, x1, ((right - left) / 80.0).round() as usize);
    let yt = ticks(y0, y1, ((bottom - top) / 60.0).round().max(2.0) as usize);
    if grid {
        for &x in &xt {
            s.line(px(x), top, px(x), bottom, "#e6e6e6", 1.0);
        }
        for &y in &yt {
            s.line(left, py(y), right, py(y), "#e6e6e6", 1.0);
        }
    }
    s.rect(left, top, right - left, bottom - top, "none", "#444", 1.0);
    for &x in &xt {
        s.line(px(x), bottom, px(x), bottom + 5.0, "#444", 1.0);
        s.text(
            px(x),
            bottom + 19.0,
            12.0,
            "middle",
            "fill=\"#333\"",
            &tick_label(x),
        );
    }
    for &y in &yt {
        s.line(left - 5.0, py(y), left, py(y), "#444", 1.0);
        s.text(
            left - 8.0,
            py(y) + 4.0,
            12.0,
            "end",
            "fill=\"#333\"",
            &tick_label(y),
        );
    }
    s.text(
        (left + right) / 2.0,
        bottom + 42.0,
        14.0,
        "middle",
        "fill=\"#222\"",
        xlabel,
    );
    let (cx, cy) = (left - 52.0, (top + bottom) / 2.0);
    s.text(
        cx,
        cy,
        13.0,
        "middle",
        &format!(
            "fill=\"#222\" transform=\"rotate(-90 {} {})\"",
            n(cx),
            n(cy)
        ),
        ylabel,
    );
}

/// Evaluates output `j` on a `g` x `g` grid over inputs `pair`, the others at their midpoints.
/// Returns the x and y sample values and `z[ix][iy]`.
fn surface_grid(
    fis: &Fis,
    ev: &mut Evaluator,
    j: usize,
    pair: (usize, usize),
    g: usize,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let ins = fis.inputs();
    let mut x: Vec<f64> = ins
        .iter()
        .map(|v| (v.range[0] + v.range[1]) / 2.0)
        .collect();
    let axis = |v: &Variable| -> Vec<f64> {
        let (lo, hi) = plot_range(v.range);
        (0..g)
            .map(|k| lo + (hi - lo) * k as f64 / (g - 1) as f64)
            .collect()
    };
    let xs = axis(&ins[pair.0]);
    let ys = axis(&ins[pair.1]);
    let mut out = vec![0.0; fis.num_outputs()];
    let mut z = vec![vec![0.0; g]; g];
    for (ix, &a) in xs.iter().enumerate() {
        for (iy, &b) in ys.iter().enumerate() {
            x[pair.0] = a;
            x[pair.1] = b;
            z[ix][iy] = match ev.eval(&x, &mut out) {
                Ok(_) | Err(super::EvalError::Rejected(_)) => out[j],
                Err(_) => f64::NAN,
            };
        }
    }
    (xs, ys, z)
}

/// Axis limits for values `z`: nice-rounded outward, the output range when `z` is constant.
fn z_limits(z: impl Iterator<Item = f64>, fallback: [f64; 2]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in z.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo >= hi {
        let (a, b) = plot_range(fallback);
        return if lo.is_finite() && (lo < a || lo > b) {
            (lo - 1.0, lo + 1.0)
        } else {
            (a, b)
        };
    }
    let t = ticks(lo, hi, 5);
    let step = if t.len() >= 2 { t[1] - t[0] } else { hi - lo };
    (
        (lo / step + 1e-9).floor() * step,
        (hi / step - 1e-9).ceil() * step,
    )
}

/// The subtitle line of a surface picture: model, held inputs, grid.
fn surface_subtitle(fis: &Fis, held: &[usize], g: usize) -> String {
    let mut s = format!(
        "{}  \u{b7}  grid {g}\u{d7}{g}  \u{b7}  evalfis with 101 output points",
        fis.name()
    );
    if !held.is_empty() {
        let parts: Vec<String> = held
            .iter()
            .map(|&i| {
                let v = &fis.inputs()[i];
                format!(
                    "{} = {}",
                    v.name,
                    fmt_short((v.range[0] + v.range[1]) / 2.0)
                )
            })
            .collect();
        s.push_str(&format!(
            "  \u{b7}  held at mid-range: {}",
            parts.join(", ")
        ));
    }
    s
}

/// Control surface of output `j` over two inputs: a 3-D view (MATLAB's default view, azimuth
/// -37.5 deg, elevation 30 deg) and a colour map with contour lines and a colour bar.
pub fn surface_plot(
    fis: &Fis,
    ev: &mut Evaluator,
    j: usize,
    pair: (usize, usize),
    g: usize,
) -> String {
    let (xs, ys, z) = surface_grid(fis, ev, j, pair, g);
    let out = &fis.outputs()[j];
    let (vx, vy) = (&fis.inputs()[pair.0], &fis.inputs()[pair.1]);
    let (zlo, zhi) = z_limits(z.iter().flatten().copied(), out.range);
    let (w, h) = (1240.0, 600.0);
    let title = format!(
        "Output {}: {} = f({}, {})",
        j + 1,
        out.name,
        vx.name,
        vy.name
    );
    let mut s = Svg::new(w, h, &format!("{} - {title}", fis.name()));
    s.text(
        30.0,
        28.0,
        17.0,
        "start",
        "font-weight=\"bold\" fill=\"#222\"",
        &title,
    );
    let held: Vec<usize> = (0..fis.num_inputs())
        .filter(|&i| i != pair.0 && i != pair.1)
        .collect();
    s.text(
        30.0,
        47.0,
        12.0,
        "start",
        "fill=\"#666\"",
        &surface_subtitle(fis, &held, g),
    );

    draw_3d(
        &mut s,
        (20.0, 640.0, 70.0, 580.0),
        &xs,
        &ys,
        &z,
        (zlo, zhi),
        (vx, vy, out),
    );
    draw_map(
        &mut s,
        (740.0, 1120.0, 110.0, 490.0),
        &xs,
        &ys,
        &z,
        (zlo, zhi),
        (vx, vy, out),
    );
    s.finish()
}

/// Projection of MATLAB's default 3-D view: screen (u right, v up) and depth toward the viewer.
struct View {
    /// Rows of MATLAB's `viewmtx(az, el)` (azimuth -37.5 deg, elevation 30 deg).
    m: [[f64; 3]; 3],
}

impl View {
    fn matlab_default() -> Self {
        let (az, el) = ((-37.5f64).to_radians(), 30f64.to_radians());
        View {
            m: [
                [az.cos(), az.sin(), 0.0],
                [-el.sin() * az.sin(), el.sin() * az.cos(), el.cos()],
                [el.cos() * az.sin(), -el.cos() * az.cos(), el.sin()],
            ],
        }
    }
    fn apply(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let r = |k: usize| self.m[k][0] * p[0] + self.m[k][1] * p[1] + self.m[k][2] * p[2];
        (r(0), r(1), r(2))
    }
}

/// The 3-D surface panel inside `(left, right, top, bottom)`.
#[allow(clippy::too_many_arguments)]
fn draw_3d(
    s: &mut Svg,
    (left, right, top, bottom): (f64, f64, f64, f64),
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    (zlo, zhi): (f64, f64),
    (vx, vy, vz): (&Variable, &Variable, &Variable),
) {
    const ZH: f64 = 0.8; // half height of the box; x and y span [-1, 1]
    let view = View::matlab_default();
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let nx = |x: f64| 2.0 * (x - x0) / (x1 - x0) - 1.0;
    let ny = |y: f64| 2.0 * (y - y0) / (y1 - y0) - 1.0;
    let nz = |v: f64| ZH * (2.0 * (v - zlo) / (zhi - zlo) - 1.0);
    // Fit the projected box (plus room for labels) into the panel.
    let mut bounds = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &a in &[-1.35, 1.35] {
        for &b in &[-1.35, 1.35] {
            for &c in &[-ZH, ZH] {
                let (u, v, _) = view.apply([a, b, c]);
                bounds = (
                    bounds.0.min(u),
                    bounds.1.max(u),
                    bounds.2.min(v),
                    bounds.3.max(v),
                );
            }
        }
    }
    let scale =
        ((right - left) / (bounds.1 - bounds.0)).min((bottom - top) / (bounds.3 - bounds.2));
    let cx = (left + right) / 2.0 - scale * (bounds.0 + bounds.1) / 2.0;
    let cy = (top + bottom) / 2.0 + scale * (bounds.2 + bounds.3) / 2.0;
    let proj = |p: [f64; 3]| -> (f64, f64) {
        let (u, v, _) = view.apply(p);
        (cx + scale * u, cy - scale * v)
    };
    let d = view.m[2];

    // Back walls (faces whose outward normal points away from the viewer) with grid lines.
    let zt = ticks(zlo, zhi, 5);
    let xt = ticks(x0, x1, 5);
    let yt = ticks(y0, y1, 5);
    let faces: [([f64; 3], usize, f64); 6] = [
        ([1.0, 0.0, 0.0], 0, 1.0),
        ([-1.0, 0.0, 0.0], 0, -1.0),
        ([0.0, 1.0, 0.0], 1, 1.0),
        ([0.0, -1.0, 0.0], 1, -1.0),
        ([0.0, 0.0, 1.0], 2, ZH),
        ([0.0, 0.0, -1.0], 2, -ZH),
    ];
    for (normal, axis, at) in faces {
        let dot = normal[0] * d[0] + normal[1] * d[1] + normal[2] * d[2];
        if dot >= 0.0 {
            continue;
        }
        let corner = |a: f64, b: f64| -> [f64; 3] {
            match axis {
                0 => [at, a, b],
                1 => [a, at, b],
                _ => [a, b, at],
            }
        };
        let (ha, hb) = if axis == 2 { (1.0, 1.0) } else { (1.0, ZH) };
        let quad = [
            proj(corner(-ha, -hb)),
            proj(corner(ha, -hb)),
            proj(corner(ha, hb)),
            proj(corner(-ha, hb)),
        ];
        s.path(
            &quad,
            true,
            "fill=\"#f7f7f7\" stroke=\"#999\" stroke-width=\"0.8\"",
        );
        // Grid lines of the two axes lying in this wall.
        let mut lines: Vec<([f64; 3], [f64; 3])> = Vec::new();
        let (ua, ub) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        for (ax, other) in [(ua, ub), (ub, ua)] {
            let vals: Vec<f64> = match ax {
                0 => xt.iter().map(|&t| nx(t)).collect(),
                1 => yt.iter().map(|&t| ny(t)).collect(),
                _ => zt.iter().map(|&t| nz(t)).collect(),
            };
            let span = if other == 2 { ZH } else { 1.0 };
            for val in vals {
                let mut p = [0.0; 3];
                let mut q = [0.0; 3];
                p[axis] = at;
                q[axis] = at;
                p[ax] = val;
                q[ax] = val;
                p[other] = -span;
                q[other] = span;
                lines.push((p, q));
            }
        }
        for (p, q) in lines {
            let (a, b) = (proj(p), proj(q));
            s.line(a.0, a.1, b.0, b.1, "#dddddd", 0.8);
        }
    }

    // Surface quads, far to near (painter's algorithm).
    // (depth toward the viewer, projected corners, colour parameter in [0, 1])
    type Quad = (f64, [(f64, f64); 4], f64);
    let mut quads: Vec<Quad> = Vec::new();
    for i in 0..xs.len() - 1 {
        for k in 0..ys.len() - 1 {
            let c = [(i, k), (i + 1, k), (i + 1, k + 1), (i, k + 1)];
            let p3: Vec<[f64; 3]> = c
                .iter()
                .map(|&(a, b)| [nx(xs[a]), ny(ys[b]), nz(clampz(z[a][b], zlo, zhi))])
                .collect();
            let mean = c.iter().map(|&(a, b)| z[a][b]).sum::<f64>() / 4.0;
            let centre = [
                p3.iter().map(|p| p[0]).sum::<f64>() / 4.0,
                p3.iter().map(|p| p[1]).sum::<f64>() / 4.0,
                p3.iter().map(|p| p[2]).sum::<f64>() / 4.0,
            ];
            let depth = d[0] * centre[0] + d[1] * centre[1] + d[2] * centre[2];
            let pts = [proj(p3[0]), proj(p3[1]), proj(p3[2]), proj(p3[3])];
            quads.push((depth, pts, (mean - zlo) / (zhi - zlo)));
        }
    }
    quads.sort_by(|a, b| a.0.total_cmp(&b.0));
    s.raw("<g stroke=\"#1b1b1b\" stroke-width=\"0.35\" stroke-opacity=\"0.55\" stroke-linejoin=\"round\">\n");
    for (_, pts, t) in &quads {
        s.path(pts, true, &format!("fill=\"{}\"", colormap(*t)));
    }
    s.raw("</g>\n");

    // Tick labels on the front edges: x along y = -1, y along x = -1 (the floor's front edges),
    // z on the vertical edge at the far left (x = -1, y = 1).
    let floor = -ZH;
    for &t in &xt {
        let (a, b) = (proj([nx(t), -1.0, floor]), proj([nx(t), -1.08, floor]));
        s.line(a.0, a.1, b.0, b.1, "#444", 1.0);
        let l = proj([nx(t), -1.24, floor]);
        s.text(
            l.0,
            l.1 + 4.0,
            11.0,
            "middle",
            "fill=\"#333\"",
            &tick_label(t),
        );
    }
    for &t in &yt {
        let (a, b) = (proj([-1.0, ny(t), floor]), proj([-1.08, ny(t), floor]));
        s.line(a.0, a.1, b.0, b.1, "#444", 1.0);
        let l = proj([-1.24, ny(t), floor]);
        s.text(
            l.0,
            l.1 + 4.0,
            11.0,
            "middle",
            "fill=\"#333\"",
            &tick_label(t),
        );
    }
    for &t in &zt {
        let a = proj([-1.0, 1.0, nz(t)]);
        s.line(a.0 - 5.0, a.1, a.0, a.1, "#444", 1.0);
        s.text(
            a.0 - 8.0,
            a.1 + 4.0,
            11.0,
            "end",
            "fill=\"#333\"",
            &tick_label(t),
        );
    }
    let (a, b) = (proj([-1.0, -1.0, floor]), proj([1.0, -1.0, floor]));
    s.line(a.0, a.1, b.0, b.1, "#444", 1.0);
    let c = proj([-1.0, 1.0, floor]);
    s.line(a.0, a.1, c.0, c.1, "#444", 1.0);
    let (zt0, zt1) = (proj([-1.0, 1.0, -ZH]), proj([-1.0, 1.0, ZH]));
    s.line(zt0.0, zt0.1, zt1.0, zt1.1, "#444", 1.0);
    let lx = proj([0.0, -1.5, floor]);
    s.text(lx.0, lx.1 + 6.0, 14.0, "middle", "fill=\"#222\"", &vx.name);
    let ly = proj([-1.5, 0.0, floor]);
    s.text(ly.0, ly.1 + 6.0, 14.0, "middle", "fill=\"#222\"", &vy.name);
    let lz = ((zt0.0 + zt1.0) / 2.0 - 48.0, (zt0.1 + zt1.1) / 2.0);
    s.text(
        lz.0,
        lz.1,
        14.0,
        "middle",
        &format!(
            "fill=\"#222\" transform=\"rotate(-90 {} {})\"",
            n(lz.0),
            n(lz.1)
        ),
        &vz.name,
    );
}

fn clampz(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_finite() { v.clamp(lo, hi) } else { lo }
}

/// The colour-map panel (with contour lines and colour bar) inside `(left, right, top, bottom)`.
#[allow(clippy::too_many_arguments)]
fn draw_map(
    s: &mut Svg,
    (left, right, top, bottom): (f64, f64, f64, f64),
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    (zlo, zhi): (f64, f64),
    (vx, vy, vz): (&Variable, &Variable, &Variable),
) {
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let px = |x: f64| left + (x - x0) / (x1 - x0) * (right - left);
    let py = |y: f64| bottom - (y - y0) / (y1 - y0) * (bottom - top);
    // Cells centred on the grid points, clipped to the axes.
    let edges = |v: &[f64]| -> Vec<f64> {
        let mut e = vec![v[0]];
        for k in 0..v.len() - 1 {
            e.push((v[k] + v[k + 1]) / 2.0);
        }
        e.push(v[v.len() - 1]);
        e
    };
    let (ex, ey) = (edges(xs), edges(ys));
    s.raw("<g shape-rendering=\"crispEdges\">\n");
    for i in 0..xs.len() {
        for k in 0..ys.len() {
            let (xa, xb) = (px(ex[i]), px(ex[i + 1]));
            let (ya, yb) = (py(ey[k + 1]), py(ey[k]));
            let t = (z[i][k] - zlo) / (zhi - zlo);
            s.raw(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
                n(xa),
                n(ya),
                n(xb - xa + 0.6),
                n(yb - ya + 0.6),
                colormap(t)
            ));
        }
    }
    s.raw("</g>\n");
    // Contour lines at the colour bar's ticks (marching squares on the grid).
    let levels: Vec<f64> = ticks(zlo, zhi, 10)
        .into_iter()
        .filter(|&l| l > zlo && l < zhi)
        .collect();
    s.raw("<g fill=\"none\" stroke=\"#ffffff\" stroke-width=\"1\" stroke-opacity=\"0.75\">\n");
    for &l in &levels {
        let segs = contour_segments(xs, ys, z, l);
        if segs.is_empty() {
            continue;
        }
        let mut d = String::new();
        for ((xa, ya), (xb, yb)) in segs {
            d.push_str(&format!(
                "M{},{} L{},{} ",
                n(px(xa)),
                n(py(ya)),
                n(px(xb)),
                n(py(yb))
            ));
        }
        s.raw(&format!("<path d=\"{}\"/>\n", d.trim_end()));
    }
    s.raw("</g>\n");
    axes_2d(
        s,
        (left, right, top, bottom),
        (x0, x1),
        (y0, y1),
        &vx.name,
        &vy.name,
        false,
    );

    // Colour bar.
    let (bl, bw) = (right + 30.0, 18.0);
    let steps = 64;
    for k in 0..steps {
        let t0 = k as f64 / steps as f64;
        let ya = bottom - (t0 + 1.0 / steps as f64) * (bottom - top);
        let hgt = (bottom - top) / steps as f64 + 0.6;
        s.raw(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" shape-rendering=\"crispEdges\"/>\n",
            n(bl),
            n(ya),
            n(bw),
            n(hgt),
            colormap(t0 + 0.5 / steps as f64)
        ));
    }
    s.rect(bl, top, bw, bottom - top, "none", "#444", 1.0);
    for &t in &ticks(zlo, zhi, 8) {
        let y = bottom - (t - zlo) / (zhi - zlo) * (bottom - top);
        s.line(bl + bw, y, bl + bw + 5.0, y, "#444", 1.0);
        s.text(
            bl + bw + 8.0,
            y + 4.0,
            12.0,
            "start",
            "fill=\"#333\"",
            &tick_label(t),
        );
    }
    s.text(
        bl + bw / 2.0,
        top - 12.0,
        13.0,
        "middle",
        "fill=\"#222\"",
        &vz.name,
    );
}

/// Marching-squares segments of the level set `z = level` in data coordinates.
#[allow(clippy::type_complexity)]
fn contour_segments(
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    level: f64,
) -> Vec<((f64, f64), (f64, f64))> {
    let mut segs = Vec::new();
    for i in 0..xs.len() - 1 {
        for k in 0..ys.len() - 1 {
            // Corners: a (i,k), b (i+1,k), c (i+1,k+1), d (i,k+1).
            let cs = [
                (xs[i], ys[k], z[i][k]),
                (xs[i + 1], ys[k], z[i + 1][k]),
                (xs[i + 1], ys[k + 1], z[i + 1][k + 1]),
                (xs[i], ys[k + 1], z[i][k + 1]),
            ];
            if cs.iter().any(|c| !c.2.is_finite()) {
                continue;
            }
            let above: Vec<bool> = cs.iter().map(|c| c.2 >= level).collect();
            // Crossing point on edge e (between corner e and e+1), if the edge crosses.
            let cross = |e: usize| -> Option<(f64, f64)> {
                let (p, q) = (cs[e], cs[(e + 1) % 4]);
                if above[e] == above[(e + 1) % 4] {
                    return None;
                }
                let t = (level - p.2) / (q.2 - p.2);
                Some((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)))
            };
            let e: Vec<Option<(f64, f64)>> = (0..4).map(cross).collect();
            let pts: Vec<(usize, (f64, f64))> = e
                .iter()
                .enumerate()
                .filter_map(|(k, p)| p.map(|p| (k, p)))
                .collect();
            match pts.len() {
                2 => segs.push((pts[0].1, pts[1].1)),
                4 => {
                    let centre = cs.iter().map(|c| c.2).sum::<f64>() / 4.0 >= level;
                    let (e0, e1, e2, e3) = (pts[0].1, pts[1].1, pts[2].1, pts[3].1);
                    // Saddle: pair edges so the region of the centre's side stays connected.
                    if above[0] == centre {
                        segs.push((e0, e1));
                        segs.push((e2, e3));
                    } else {
                        segs.push((e3, e0));
                        segs.push((e1, e2));
                    }
                }
                _ => {}
            }
        }
    }
    segs
}

/// One-input models: the output as a curve over the input (MATLAB `gensurf` for one input).
pub fn curve_plot(fis: &Fis, ev: &mut Evaluator, j: usize, g: usize) -> String {
    let vin = &fis.inputs()[0];
    let out = &fis.outputs()[j];
    let (lo, hi) = plot_range(vin.range);
    let mut y = vec![0.0; fis.num_outputs()];
    let pts: Vec<(f64, f64)> = (0..g)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / (g - 1) as f64;
            let v = match ev.eval(&[x], &mut y) {
                Ok(_) | Err(super::EvalError::Rejected(_)) => y[j],
                Err(_) => f64::NAN,
            };
            (x, v)
        })
        .collect();
    let (zlo, zhi) = z_limits(pts.iter().map(|p| p.1), out.range);
    let (w, h, left, right, top, bottom) = (780.0, 440.0, 78.0, 750.0, 70.0, 380.0);
    let title = format!("Output {}: {} = f({})", j + 1, out.name, vin.name);
    let mut s = Svg::new(w, h, &format!("{} - {title}", fis.name()));
    s.text(
        left,
        26.0,
        17.0,
        "start",
        "font-weight=\"bold\" fill=\"#222\"",
        &title,
    );
    s.text(
        left,
        45.0,
        12.0,
        "start",
        "fill=\"#666\"",
        &format!("{}  \u{b7}  {g} points", fis.name()),
    );
    axes_2d(
        &mut s,
        (left, right, top, bottom),
        (lo, hi),
        (zlo, zhi),
        &vin.name,
        &out.name,
        true,
    );
    let px = |x: f64| left + (x - lo) / (hi - lo) * (right - left);
    let py = |v: f64| bottom - (clampz(v, zlo, zhi) - zlo) / (zhi - zlo) * (bottom - top);
    let spts: Vec<(f64, f64)> = pts.iter().map(|&(x, v)| (px(x), py(v))).collect();
    s.path(
        &simplify(&spts, 0.05),
        false,
        &format!(
            "fill=\"none\" stroke=\"{}\" stroke-width=\"2.2\"",
            svg::PALETTE[0]
        ),
    );
    s.finish()
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_file_safe() {
        assert_eq!(sanitize("R1-In1 Out/1"), "R1-In1_Out_1");
        assert_eq!(sanitize(""), "_");
    }

    #[test]
    fn contours_of_a_plane() {
        // z = x on a 3x3 grid: the level 0.5 is the vertical line x = 0.5.
        let v = [0.0, 1.0, 2.0];
        let z: Vec<Vec<f64>> = v.iter().map(|&x| vec![x; 3]).collect();
        let segs = contour_segments(&v, &v, &z, 0.5);
        assert_eq!(segs.len(), 2);
        for (a, b) in segs {
            assert_eq!(a.0, 0.5);
            assert_eq!(b.0, 0.5);
        }
    }

    #[test]
    fn peak_of_plateau_is_its_middle() {
        let xs: Vec<f64> = (0..11).map(|k| k as f64).collect();
        let ys = [0.0, 0.5, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(peak(&xs, &ys), 3.0);
        assert_eq!(peak(&xs, &[0.0; 11]), 5.0);
    }
}
