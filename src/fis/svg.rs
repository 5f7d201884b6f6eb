//! A tiny hand-written SVG writer for [`super::plot`]: shapes, text (generic `sans-serif`, so no font
//! files are needed), axis ticks and a perceptually uniform colour map.

use std::fmt::Write as _;

use super::plot::fmt_short;

/// An SVG document being built, in pixel units with y pointing down.
pub struct Svg {
    buf: String,
}

impl Svg {
    /// Starts a `width` x `height` px document on a white background.
    pub fn new(width: f64, height: f64, title: &str) -> Self {
        let mut buf = String::with_capacity(64 * 1024);
        let _ = write!(
            buf,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\">\n\
             <title>{t}</title>\n\
             <rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            w = n(width),
            h = n(height),
            t = esc(title)
        );
        Svg { buf }
    }

    /// Appends raw SVG markup.
    pub fn raw(&mut self, s: &str) {
        self.buf.push_str(s);
    }

    /// A straight line.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, stroke: &str, width: f64) {
        let _ = writeln!(
            self.buf,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\" stroke-width=\"{}\"/>",
            n(x1),
            n(y1),
            n(x2),
            n(y2),
            n(width)
        );
    }

    /// A rectangle; `stroke` may be `"none"`.
    #[allow(clippy::too_many_arguments)]
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: &str, stroke: &str, sw: f64) {
        let _ = writeln!(
            self.buf,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{}\"/>",
            n(x),
            n(y),
            n(w),
            n(h),
            n(sw)
        );
    }

    /// A path through `pts` (`close` joins the last point to the first); extra attributes verbatim.
    pub fn path(&mut self, pts: &[(f64, f64)], close: bool, attrs: &str) {
        if pts.is_empty() {
            return;
        }
        self.buf.push_str("<path d=\"");
        for (i, &(x, y)) in pts.iter().enumerate() {
            let _ = write!(
                self.buf,
                "{}{},{}",
                if i == 0 { "M" } else { " L" },
                n(x),
                n(y)
            );
        }
        if close {
            self.buf.push_str(" Z");
        }
        let _ = writeln!(self.buf, "\" {attrs}/>");
    }

    /// Text at (x, y) (baseline), `anchor` = start | middle | end; extra attributes verbatim.
    pub fn text(&mut self, x: f64, y: f64, size: f64, anchor: &str, attrs: &str, content: &str) {
        let _ = writeln!(
            self.buf,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" {attrs}>{}</text>",
            n(x),
            n(y),
            n(size),
            esc(content)
        );
    }

    /// Closes the document and returns its text.
    pub fn finish(mut self) -> String {
        self.buf.push_str("</svg>\n");
        self.buf
    }
}

/// A pixel coordinate with at most 2 decimals (keeps files small; 0.01 px is invisible).
pub fn n(x: f64) -> String {
    if !x.is_finite() {
        return "0".to_string();
    }
    let r = (x * 100.0).round() / 100.0;
    let s = format!("{r:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Escapes text for XML content and attribute values.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => o.push('?'),
            c => o.push(c),
        }
    }
    o
}

/// Approximate width in px of `s` at font size `size` (average sans-serif glyph ~0.58 em).
pub fn text_width(s: &str, size: f64) -> f64 {
    s.chars().count() as f64 * size * 0.58
}

/// "Nice" tick values (1, 2, 2.5, 5 x 10^k steps) covering `[lo, hi]`, about `target` of them.
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw * 0.999)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            // Snap to the shortest decimal so labels read "0.3", not "0.30000000000000004".
            let s = format!("{:.10}", v);
            s.parse::<f64>().unwrap_or(v)
        })
        .collect()
}

/// A tick label.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        fmt_short(v)
    }
}

/// Line colours of MATLAB's default `lines` colour order (R2014b+), then a few more.
pub const PALETTE: [&str; 10] = [
    "#0072BD", "#D95319", "#EDB120", "#7E2F8E", "#77AC30", "#4DBEEE", "#A2142F", "#555555",
    "#E377C2", "#17BECF",
];

/// Colour `i` of [`PALETTE`], cycling.
pub fn palette(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// The viridis colour map (matplotlib, CC0) sampled at 0, 1/8, ..., 1; linear in between.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2d, 0x7b),
    (0x3b, 0x52, 0x8b),
    (0x2c, 0x72, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x28, 0xae, 0x80),
    (0x5e, 0xc9, 0x62),
    (0xad, 0xdc, 0x30),
    (0xfd, 0xe7, 0x25),
];

/// Colour of `t` in [0, 1] (clamped; NaN is grey) on the viridis map, as `#rrggbb`.
pub fn colormap(t: f64) -> String {
    if t.is_nan() {
        return "#bbbbbb".to_string();
    }
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * f).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// Drops points of a polyline that lie within `tol` px of the straight line through their kept
/// neighbours (lossless at screen resolution; turns a sampled trimf back into 3–5 points).
pub fn simplify(pts: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if pts.len() <= 2 {
        return pts.to_vec();
    }
    let mut out = vec![pts[0]];
    let mut anchor = 0;
    let mut i = 1;
    while i < pts.len() - 1 {
        // Can the segment anchor -> i+1 replace all points anchor+1 ..= i?
        let (ax, ay) = pts[anchor];
        let (bx, by) = pts[i + 1];
        let (dx, dy) = (bx - ax, by - ay);
        let len = (dx * dx + dy * dy).sqrt();
        let ok = (anchor + 1..=i).all(|k| {
            let (px, py) = pts[k];
            let d = if len == 0.0 {
                ((px - ax).powi(2) + (py - ay).powi(2)).sqrt()
            } else {
                ((px - ax) * dy - (py - ay) * dx).abs() / len
            };
            d <= tol
        });
        if !ok {
            out.push(pts[i]);
            anchor = i;
        }
        i += 1;
    }
    out.push(pts[pts.len() - 1]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        assert_eq!(ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(
            ticks(0.0, 1.5, 6),
            vec![0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5]
        );
        assert_eq!(ticks(-1.0, 1.0, 4), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(0.3, 0.3, 4), vec![0.3]);
        assert_eq!(tick_label(0.30000000000000004), "0.30000000000000004");
        assert_eq!(tick_label(ticks(0.0, 1.0, 10)[3]), "0.3");
    }

    #[test]
    fn colormap_ends_and_escape() {
        assert_eq!(colormap(0.0), "#440154");
        assert_eq!(colormap(1.0), "#fde725");
        assert_eq!(colormap(2.0), "#fde725");
        assert_eq!(colormap(0.5), "#21918c");
        assert_eq!(esc("a<b & 'c'"), "a&lt;b &amp; &apos;c&apos;");
        assert_eq!(n(1.004), "1");
        assert_eq!(n(-0.001), "0");
        assert_eq!(n(2.5), "2.5");
    }

    #[test]
    fn simplify_keeps_corners_only() {
        let pts: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let x = k as f64;
                (x, if x <= 50.0 { x } else { 100.0 - x })
            })
            .collect();
        assert_eq!(
            simplify(&pts, 0.05),
            vec![(0.0, 0.0), (50.0, 50.0), (100.0, 0.0)]
        );
    }
}
