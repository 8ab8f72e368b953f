//! [`Canvas`]: drawings in data units (metres) with an equal aspect ratio, for maps of the
//! tank with obstacles, paths and vehicle outlines, and the [`Paint`] of each shape.

use std::fmt::Write as _;

use crate::svg::render::{legend_corner_and_cover, points_attr, sample_path};
use crate::svg::ticks::{format_ticks, nice_ticks, widen};
use crate::svg::{escape, text_width, FONT};

/// Fill and stroke of a shape drawn on a [`Canvas`].
#[derive(Debug, Clone, PartialEq)]
pub struct Paint {
    /// Fill colour; `None` for no fill.
    pub fill: Option<String>,
    /// Fill opacity, 0 to 1 (default 1).
    pub fill_opacity: f64,
    /// Outline colour; `None` for no outline.
    pub stroke: Option<String>,
    /// Outline width in pixels (default 1.5).
    pub stroke_width_px: f64,
    /// Dashed outline.
    pub dashed: bool,
}

impl Paint {
    /// A filled shape with a thin darker outline.
    pub fn fill(color: &str) -> Self {
        Paint {
            fill: Some(color.to_string()),
            fill_opacity: 1.0,
            stroke: None,
            stroke_width_px: 1.5,
            dashed: false,
        }
    }

    /// An outline only.
    pub fn stroke(color: &str, width_px: f64) -> Self {
        Paint {
            fill: None,
            fill_opacity: 1.0,
            stroke: Some(color.to_string()),
            stroke_width_px: width_px,
            dashed: false,
        }
    }

    /// Adds an outline.
    pub fn with_stroke(mut self, color: &str, width_px: f64) -> Self {
        self.stroke = Some(color.to_string());
        self.stroke_width_px = width_px;
        self
    }

    /// Sets the fill opacity (dilated obstacles, safety margins).
    pub fn with_opacity(mut self, opacity: f64) -> Self {
        self.fill_opacity = opacity.clamp(0.0, 1.0);
        self
    }

    /// Makes the outline dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    fn attrs(&self) -> String {
        let mut s = String::new();
        match &self.fill {
            Some(c) => {
                let _ = write!(s, " fill=\"{}\"", escape(c));
                if self.fill_opacity < 1.0 {
                    let _ = write!(s, " fill-opacity=\"{:.3}\"", self.fill_opacity);
                }
            }
            None => s.push_str(" fill=\"none\""),
        }
        if let Some(c) = &self.stroke {
            let _ = write!(
                s,
                " stroke=\"{}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\"",
                escape(c),
                self.stroke_width_px
            );
            if self.dashed {
                s.push_str(" stroke-dasharray=\"6 4\"");
            }
        }
        s
    }
}

/// A drawing in data units (metres) with equal aspect ratio, for maps of the tank,
/// obstacles, planned paths and vehicle poses. The y axis points up.
#[derive(Debug, Clone)]
pub struct Canvas {
    title: String,
    x: (f64, f64),
    y: (f64, f64),
    scale_px_per_unit: f64,
    width_px: f64,
    height_px: f64,
    margin_left: f64,
    margin_top: f64,
    elements: String,
    legend: Vec<(String, Paint)>,
    unit_label: String,
    /// Pixels covered by drawn shapes, so the legend can avoid them.
    occupied: Vec<(f64, f64)>,
}

impl Canvas {
    /// A canvas showing `[x_min, x_max] x [y_min, y_max]` whose longer side is
    /// `max_side_px` pixels; `unit_label` names the axes' unit (`m`).
    pub fn new(
        title: &str,
        x: (f64, f64),
        y: (f64, f64),
        max_side_px: f64,
        unit_label: &str,
    ) -> Self {
        let x = widen(x.0, x.1);
        let y = widen(y.0, y.1);
        let side = max_side_px.max(100.0);
        let scale = side / (x.1 - x.0).max(y.1 - y.0);
        let margin_left = 62.0;
        let margin_top = if title.is_empty() { 14.0 } else { 36.0 };
        Canvas {
            title: title.to_string(),
            x,
            y,
            scale_px_per_unit: scale,
            width_px: margin_left + scale * (x.1 - x.0) + 20.0,
            height_px: margin_top + scale * (y.1 - y.0) + 46.0,
            margin_left,
            margin_top,
            elements: String::new(),
            legend: Vec::new(),
            unit_label: unit_label.to_string(),
            occupied: Vec::new(),
        }
    }

    /// Pixels per data unit (the same on both axes).
    pub fn scale(&self) -> f64 {
        self.scale_px_per_unit
    }

    /// The pixel position of a data point.
    pub fn to_px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            self.margin_left + (x - self.x.0) * self.scale_px_per_unit,
            self.margin_top + (self.y.1 - y) * self.scale_px_per_unit,
        )
    }

    fn pts(&mut self, points: &[(f64, f64)], closed: bool) -> String {
        let mut px: Vec<(f64, f64)> = points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&p| self.to_px(p))
            .collect();
        let attr = points_attr(&px);
        if closed {
            px.extend(px.first().copied());
        }
        self.occupied.extend(sample_path(&px, 8.0));
        attr
    }

    /// Marks the inside of a filled polygon on a 10-pixel grid (even-odd rule).
    fn occupy_polygon(&mut self, points: &[(f64, f64)]) {
        let px: Vec<(f64, f64)> = points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&p| self.to_px(p))
            .collect();
        if px.len() < 3 {
            return;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in &px {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        let step = 10f64.max((x1 - x0).max(y1 - y0) / 200.0);
        let mut y = y0;
        while y <= y1 {
            let mut x = x0;
            while x <= x1 {
                let mut inside = false;
                for i in 0..px.len() {
                    let (a, b) = (px[i], px[(i + 1) % px.len()]);
                    if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0) {
                        inside = !inside;
                    }
                }
                if inside {
                    self.occupied.push((x, y));
                }
                x += step;
            }
            y += step;
        }
    }

    fn occupy_disk(&mut self, (cx, cy): (f64, f64), r: f64) {
        let n = (r / 6.0).ceil().clamp(1.0, 60.0) as i32;
        for i in -n..=n {
            for j in -n..=n {
                let (dx, dy) = (r * i as f64 / n as f64, r * j as f64 / n as f64);
                if dx.hypot(dy) <= r {
                    self.occupied.push((cx + dx, cy + dy));
                }
            }
        }
    }

    /// A closed polygon (obstacle, tank wall).
    pub fn polygon(&mut self, points: &[(f64, f64)], paint: &Paint) {
        if paint.fill.is_some() {
            self.occupy_polygon(points);
        }
        let pts = self.pts(points, true);
        let _ = writeln!(
            self.elements,
            "<polygon points=\"{pts}\"{}/>",
            paint.attrs()
        );
    }

    /// An open line (path, trajectory); only the stroke of `paint` is used.
    pub fn polyline(&mut self, points: &[(f64, f64)], paint: &Paint) {
        let paint = Paint {
            fill: None,
            ..paint.clone()
        };
        let pts = self.pts(points, false);
        let _ = writeln!(
            self.elements,
            "<polyline points=\"{pts}\"{}/>",
            paint.attrs()
        );
    }

    /// A circle of radius `radius` in data units.
    pub fn circle(&mut self, center: (f64, f64), radius: f64, paint: &Paint) {
        let (cx, cy) = self.to_px(center);
        let r = (radius * self.scale_px_per_unit).abs();
        self.occupy_disk((cx, cy), r);
        let _ = writeln!(
            self.elements,
            "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{r:.2}\"{}/>",
            paint.attrs()
        );
    }

    /// A rectangle `length` by `width` (data units) centred at `center` with its length
    /// along `angle_rad` (counter-clockwise from +x): a vehicle body at its heading.
    pub fn rotated_rect(
        &mut self,
        center: (f64, f64),
        length: f64,
        width: f64,
        angle_rad: f64,
        paint: &Paint,
    ) {
        let (c, s) = (angle_rad.cos(), angle_rad.sin());
        let (hl, hw) = (length / 2.0, width / 2.0);
        let corners: Vec<(f64, f64)> = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .iter()
            .map(|&(u, v)| (center.0 + u * c - v * s, center.1 + u * s + v * c))
            .collect();
        self.polygon(&corners, paint);
    }

    /// An arrow from `from` to `to` (data units) with a head of `head_px` pixels.
    pub fn arrow(
        &mut self,
        from: (f64, f64),
        to: (f64, f64),
        color: &str,
        width_px: f64,
        head_px: f64,
    ) {
        let (x0, y0) = self.to_px(from);
        let (x1, y1) = self.to_px(to);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len = dx.hypot(dy);
        if len.is_nan() || len <= 0.0 {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = head_px.min(len);
        let (bx, by) = (x1 - ux * head, y1 - uy * head);
        let (nx, ny) = (-uy * head * 0.45, ux * head * 0.45);
        self.occupied
            .extend(sample_path(&[(x0, y0), (x1, y1)], 8.0));
        let color = escape(color);
        let _ = writeln!(
            self.elements,
            "<line x1=\"{x0:.2}\" y1=\"{y0:.2}\" x2=\"{bx:.2}\" y2=\"{by:.2}\" stroke=\"{color}\" stroke-width=\"{width_px:.2}\"/>\n<polygon points=\"{x1:.2},{y1:.2} {:.2},{:.2} {:.2},{:.2}\" fill=\"{color}\"/>",
            bx + nx,
            by + ny,
            bx - nx,
            by - ny
        );
    }

    /// Text at a data position, `size_px` high, left-aligned.
    pub fn text(&mut self, at: (f64, f64), text: &str, size_px: f64, color: &str) {
        let (x, y) = self.to_px(at);
        let w = text_width(text, size_px);
        self.occupied.extend(sample_path(
            &[(x, y - size_px / 2.0), (x + w, y - size_px / 2.0)],
            6.0,
        ));
        let _ = writeln!(
            self.elements,
            "<text x=\"{x:.2}\" y=\"{y:.2}\" font-size=\"{size_px:.1}\" fill=\"{}\">{}</text>",
            escape(color),
            escape(text)
        );
    }

    /// Adds a legend entry drawn as a swatch of `paint`.
    pub fn legend_entry(&mut self, label: &str, paint: &Paint) {
        self.legend.push((label.to_string(), paint.clone()));
    }

    /// The drawing as an SVG document, with metric axes, a grid and the legend.
    pub fn to_svg(&self) -> String {
        let (mut w, mut h) = (self.width_px, self.height_px);
        let pw = self.scale_px_per_unit * (self.x.1 - self.x.0);
        let ph = self.scale_px_per_unit * (self.y.1 - self.y.0);
        let (px0, py0) = (self.margin_left, self.margin_top);
        // The legend goes into an empty corner of the map, or, when every corner has
        // something drawn in it (an obstacle, the path), beside the map.
        let lw = 40.0
            + self
                .legend
                .iter()
                .map(|(l, _)| text_width(l, 11.0))
                .fold(0.0, f64::max);
        let lh = 8.0 + 18.0 * self.legend.len() as f64;
        let (corner, covered) = legend_corner_and_cover((px0, py0, pw, ph), lw, lh, &self.occupied);
        let legend_at = if covered == 0 {
            corner
        } else if !self.legend.is_empty() {
            w += lw + 12.0;
            h = h.max(py0 + lh + 10.0);
            (px0 + pw + 12.0, py0)
        } else {
            corner
        };
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" {FONT}>"
        );
        let _ = writeln!(out, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
        if !self.title.is_empty() {
            let _ = writeln!(
                out,
                "<text x=\"{:.2}\" y=\"24\" font-size=\"15\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
                px0 + pw / 2.0,
                escape(&self.title)
            );
        }
        // One tick step for both axes keeps the grid square.
        let target = ((pw.max(ph)) / 80.0).clamp(2.0, 12.0) as usize;
        let longer = if self.x.1 - self.x.0 >= self.y.1 - self.y.0 {
            self.x
        } else {
            self.y
        };
        let ticks = nice_ticks(longer.0, longer.1, target);
        let step = if ticks.len() > 1 {
            ticks[1] - ticks[0]
        } else {
            1.0
        };
        let axis_ticks = |(lo, hi): (f64, f64)| -> Vec<f64> {
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            (first..=last.min(first + 400))
                .map(|k| k as f64 * step)
                .collect()
        };
        let xt = axis_ticks(self.x);
        let yt = axis_ticks(self.y);
        out.push_str("<g stroke=\"#ececec\">\n");
        for &t in &xt {
            let (x, _) = self.to_px((t, 0.0));
            let _ = writeln!(
                out,
                "<line x1=\"{x:.2}\" y1=\"{py0:.2}\" x2=\"{x:.2}\" y2=\"{:.2}\"/>",
                py0 + ph
            );
        }
        for &t in &yt {
            let (_, y) = self.to_px((0.0, t));
            let _ = writeln!(
                out,
                "<line x1=\"{px0:.2}\" y1=\"{y:.2}\" x2=\"{:.2}\" y2=\"{y:.2}\"/>",
                px0 + pw
            );
        }
        out.push_str("</g>\n<g font-size=\"11\" fill=\"#333\">\n");
        for (t, label) in xt.iter().zip(format_ticks(&xt)) {
            let (x, _) = self.to_px((*t, 0.0));
            let _ = writeln!(
                out,
                "<text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
                py0 + ph + 15.0,
                escape(&label)
            );
        }
        for (t, label) in yt.iter().zip(format_ticks(&yt)) {
            let (_, y) = self.to_px((0.0, *t));
            let _ = writeln!(
                out,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
                px0 - 5.0,
                y + 4.0,
                escape(&label)
            );
        }
        out.push_str("</g>\n");
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"middle\">x ({})</text>",
            px0 + pw / 2.0,
            py0 + ph + 34.0,
            escape(&self.unit_label)
        );
        let (lx, ly) = (14.0, py0 + ph / 2.0);
        let _ = writeln!(
            out,
            "<text x=\"{lx:.2}\" y=\"{ly:.2}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 {lx:.2} {ly:.2})\">y ({})</text>",
            escape(&self.unit_label)
        );
        let _ = writeln!(
            out,
            "<defs><clipPath id=\"canvas\"><rect x=\"{px0:.2}\" y=\"{py0:.2}\" width=\"{pw:.2}\" height=\"{ph:.2}\"/></clipPath></defs>\n<g clip-path=\"url(#canvas)\">"
        );
        out.push_str(&self.elements);
        out.push_str("</g>\n");
        let _ = writeln!(
            out,
            "<rect x=\"{px0:.2}\" y=\"{py0:.2}\" width=\"{pw:.2}\" height=\"{ph:.2}\" fill=\"none\" stroke=\"#444\"/>"
        );
        if !self.legend.is_empty() {
            let (x, y) = legend_at;
            let _ = writeln!(
                out,
                "<g font-size=\"11\"><rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{lw:.2}\" height=\"{lh:.2}\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbb\"/>"
            );
            for (i, (label, paint)) in self.legend.iter().enumerate() {
                let cy = y + 13.0 + 18.0 * i as f64;
                if paint.fill.is_some() {
                    let _ = writeln!(
                        out,
                        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"20\" height=\"10\"{}/>",
                        x + 7.0,
                        cy - 5.0,
                        paint.attrs()
                    );
                } else {
                    let _ = writeln!(
                        out,
                        "<line x1=\"{:.2}\" y1=\"{cy:.2}\" x2=\"{:.2}\" y2=\"{cy:.2}\"{}/>",
                        x + 6.0,
                        x + 28.0,
                        paint.attrs()
                    );
                }
                let _ = writeln!(
                    out,
                    "<text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
                    x + 34.0,
                    cy + 4.0,
                    escape(label)
                );
            }
            out.push_str("</g>\n");
        }
        out.push_str("</svg>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svg::tests::{count, texts, well_formed};

    #[test]
    fn canvas_has_equal_aspect_and_flips_y() {
        let mut c = Canvas::new("Tank", (0.0, 2.0), (0.0, 1.0), 800.0, "m");
        assert_eq!(c.scale(), 400.0);
        let (x0, y0) = c.to_px((0.0, 0.0));
        let (x1, y1) = c.to_px((1.0, 1.0));
        assert!((x1 - x0 - 400.0).abs() < 1e-9);
        assert!((y0 - y1 - 400.0).abs() < 1e-9, "y grows upwards");
        c.polygon(
            &[(0.2, 0.2), (0.5, 0.2), (0.4, 0.6)],
            &Paint::fill("#888").with_stroke("#333", 1.0),
        );
        c.circle(
            (1.5, 0.5),
            0.1,
            &Paint::fill("#f00").with_opacity(0.3).dashed(),
        );
        c.rotated_rect(
            (1.0, 0.5),
            0.2,
            0.1,
            std::f64::consts::FRAC_PI_2,
            &Paint::fill("#00f"),
        );
        c.polyline(
            &[(0.0, 0.0), (1.0, 0.5), (2.0, 1.0)],
            &Paint::stroke("#0a0", 2.0),
        );
        c.arrow((1.0, 0.5), (1.2, 0.5), "#000", 1.5, 8.0);
        c.text((0.1, 0.9), "start & goal", 12.0, "#000");
        c.legend_entry("obstacle", &Paint::fill("#888"));
        c.legend_entry("path", &Paint::stroke("#0a0", 2.0));
        let svg = c.to_svg();
        let doc = well_formed(&svg);
        assert!(texts(&doc).contains(&"start & goal".to_string()));
        // The rotated rectangle at 90 degrees is 0.1 m wide in x and 0.2 m tall in y.
        let rect = doc
            .descendants()
            .find(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some("#00f"))
            .unwrap();
        let pts: Vec<(f64, f64)> = rect
            .attribute("points")
            .unwrap()
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        let span = |f: fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = pts.iter().map(f).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert!((span(|p| p.0) - 40.0).abs() < 0.02);
        assert!((span(|p| p.1) - 80.0).abs() < 0.02);
        assert_eq!(count(&doc, "polyline"), 1);
        assert!(texts(&doc).iter().any(|t| t == "x (m)"));
    }
}
