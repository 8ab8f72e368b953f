//! Drawing of the panels of a [`Figure`](super::Figure): axis layout, series (thinned to at
//! most four points per pixel column), legends placed where they cover the least data, and
//! bar charts.

use std::fmt::Write as _;

use crate::svg::plot::{BarChart, Plot, Scale, Series, Style, BOTTOM, RIGHT, TOP};
use crate::svg::ticks::{format_ticks, log_ticks, nice_ticks, widen};
use crate::svg::{escape, text_width, PALETTE};

/// The computed axes of one x-y panel.
#[derive(Debug)]
pub(super) struct Layout {
    /// Tick positions in transformed units (log10 for log axes).
    x_ticks: Vec<f64>,
    x_labels: Vec<String>,
    y_ticks: Vec<f64>,
    y_labels: Vec<String>,
    /// Axis ranges in transformed units.
    x_range: (f64, f64),
    y_range: (f64, f64),
    pub(super) y_label_width: f64,
}

impl Layout {
    pub(super) fn of(plot: &Plot, width_px: f64, height_px: f64) -> Layout {
        let finite = |s: Scale, v: f64| s.forward(v).is_finite();
        let points = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| finite(plot.x_scale, *x) && finite(plot.y_scale, *y));
        let mut bx = (f64::INFINITY, f64::NEG_INFINITY);
        let mut by = (f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in points {
            let (x, y) = (plot.x_scale.forward(x), plot.y_scale.forward(y));
            bx = (bx.0.min(x), bx.1.max(x));
            by = (by.0.min(y), by.1.max(y));
        }
        // The x axis (time, mostly) ends where the data ends: 60 s of data on an axis to
        // 70 s looks like a run that stopped early. The y axis snaps to round ticks.
        let (x_ticks, x_labels, x_range) = axis(
            Some(widen(bx.0, bx.1)),
            bx,
            plot.x_scale,
            ((width_px - 200.0) / 90.0).clamp(3.0, 10.0) as usize,
        );
        let (y_ticks, y_labels, y_range) = axis(
            None,
            by,
            plot.y_scale,
            ((height_px - TOP - BOTTOM) / 45.0).clamp(2.0, 8.0) as usize,
        );
        let y_label_width = y_labels
            .iter()
            .map(|l| text_width(l, 11.0))
            .fold(0.0, f64::max);
        Layout {
            x_ticks,
            x_labels,
            y_ticks,
            y_labels,
            x_range,
            y_range,
            y_label_width,
        }
    }
}

pub(super) type Axis = (Vec<f64>, Vec<String>, (f64, f64));

pub(super) fn axis(
    fixed: Option<(f64, f64)>,
    data: (f64, f64),
    scale: Scale,
    target: usize,
) -> Axis {
    let (lo, hi) = fixed.unwrap_or(data);
    let (lo, hi) = widen(lo, hi);
    match scale {
        Scale::Linear => {
            let ticks = nice_ticks(lo, hi, target);
            let range = if fixed.is_some() {
                (lo, hi)
            } else {
                (ticks[0], ticks[ticks.len() - 1])
            };
            let ticks: Vec<f64> = ticks
                .into_iter()
                .filter(|t| {
                    *t >= range.0 - 1e-9 * (range.1 - range.0).abs()
                        && *t <= range.1 + 1e-9 * (range.1 - range.0).abs()
                })
                .collect();
            let labels = format_ticks(&ticks);
            (ticks, labels, range)
        }
        Scale::Log => {
            let (ticks, labels) = log_ticks(lo, hi);
            let range = if fixed.is_some() {
                (lo, hi)
            } else {
                (
                    lo.floor().min(ticks[0]),
                    hi.ceil().max(ticks[ticks.len() - 1]),
                )
            };
            let (ticks, labels): (Vec<f64>, Vec<String>) = ticks
                .into_iter()
                .zip(labels)
                .filter(|(t, _)| *t >= range.0 - 1e-9 && *t <= range.1 + 1e-9)
                .unzip();
            (ticks, labels, range)
        }
    }
}

/// Maps transformed data units to pixels inside a plot area.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frame {
    px0: f64,
    py0: f64,
    pw: f64,
    ph: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.px0 + (x - self.x.0) / (self.x.1 - self.x.0) * self.pw
    }
    fn py(&self, y: f64) -> f64 {
        self.py0 + self.ph - (y - self.y.0) / (self.y.1 - self.y.0) * self.ph
    }
}

pub(super) fn render_plot(
    out: &mut String,
    plot: &Plot,
    layout: &Layout,
    index: usize,
    left: f64,
    y0: f64,
    width: f64,
    height: f64,
) {
    let frame = Frame {
        px0: left,
        py0: y0 + TOP,
        pw: (width - left - RIGHT).max(10.0),
        ph: (height - TOP - BOTTOM).max(10.0),
        x: layout.x_range,
        y: layout.y_range,
    };
    let clip = format!("clip{index}");
    let _ = writeln!(
        out,
        "<defs><clipPath id=\"{clip}\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath></defs>",
        frame.px0, frame.py0, frame.pw, frame.ph
    );
    if !plot.title.is_empty() {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"14\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
            frame.px0 + frame.pw / 2.0,
            y0 + 19.0,
            escape(&plot.title)
        );
    }
    // Grid and ticks.
    out.push_str("<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n");
    for t in &layout.x_ticks {
        let x = frame.px(*t);
        let _ = writeln!(
            out,
            "<line x1=\"{x:.2}\" y1=\"{:.2}\" x2=\"{x:.2}\" y2=\"{:.2}\"/>",
            frame.py0,
            frame.py0 + frame.ph
        );
    }
    for t in &layout.y_ticks {
        let y = frame.py(*t);
        let _ = writeln!(
            out,
            "<line x1=\"{:.2}\" y1=\"{y:.2}\" x2=\"{:.2}\" y2=\"{y:.2}\"/>",
            frame.px0,
            frame.px0 + frame.pw
        );
    }
    out.push_str("</g>\n<g font-size=\"11\" fill=\"#333\">\n");
    for (t, label) in layout.x_ticks.iter().zip(&layout.x_labels) {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
            frame.px(*t),
            frame.py0 + frame.ph + 15.0,
            escape(label)
        );
    }
    for (t, label) in layout.y_ticks.iter().zip(&layout.y_labels) {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
            frame.px0 - 5.0,
            frame.py(*t) + 4.0,
            escape(label)
        );
    }
    out.push_str("</g>\n");
    let _ = writeln!(
        out,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" stroke=\"#444\"/>",
        frame.px0, frame.py0, frame.pw, frame.ph
    );
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"middle\">{}</text>",
        frame.px0 + frame.pw / 2.0,
        frame.py0 + frame.ph + 34.0,
        escape(&plot.x_label)
    );
    let ly = frame.py0 + frame.ph / 2.0;
    let lx = (frame.px0 - layout.y_label_width - 16.0).max(12.0);
    let _ = writeln!(
        out,
        "<text x=\"{lx:.2}\" y=\"{ly:.2}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 {lx:.2} {ly:.2})\">{}</text>",
        escape(&plot.y_label)
    );
    // Data.
    let mut any = false;
    let mut occupied: Vec<(f64, f64)> = Vec::new();
    let _ = writeln!(out, "<g clip-path=\"url(#{clip})\" fill=\"none\">");
    for (k, s) in plot.series.iter().enumerate() {
        let color = s
            .color
            .clone()
            .unwrap_or_else(|| PALETTE[k % PALETTE.len()].to_string());
        let pixels: Vec<Option<(f64, f64)>> = s
            .points
            .iter()
            .map(|&(x, y)| {
                let (tx, ty) = (plot.x_scale.forward(x), plot.y_scale.forward(y));
                (tx.is_finite() && ty.is_finite()).then(|| (frame.px(tx), frame.py(ty)))
            })
            .collect();
        any |= pixels.iter().any(Option::is_some);
        for run in pixels.split(Option::is_none) {
            let run: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
            occupied.extend(sample_path(&thin(&run), 8.0));
        }
        if matches!(s.style, Style::Line | Style::Dashed) {
            let dash = if s.style == Style::Dashed {
                " stroke-dasharray=\"7 4\""
            } else {
                ""
            };
            for run in pixels.split(Option::is_none) {
                let run: Vec<(f64, f64)> = thin(&run.iter().flatten().copied().collect::<Vec<_>>());
                if run.len() < 2 {
                    continue;
                }
                let _ = writeln!(
                    out,
                    "<polyline stroke=\"{}\" stroke-width=\"1.8\" stroke-linejoin=\"round\"{dash} points=\"{}\"/>",
                    escape(&color),
                    points_attr(&run)
                );
            }
        }
        if matches!(s.style, Style::Markers) {
            let _ = writeln!(out, "<g fill=\"{}\" fill-opacity=\"0.85\">", escape(&color));
            for (x, y) in pixels.iter().flatten() {
                let _ = writeln!(out, "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3\"/>");
            }
            out.push_str("</g>\n");
        }
    }
    out.push_str("</g>\n");
    if !any {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"13\" fill=\"#888\" text-anchor=\"middle\">no data</text>",
            frame.px0 + frame.pw / 2.0,
            frame.py0 + frame.ph / 2.0
        );
    }
    legend(out, plot, &frame, &occupied);
}

/// Points every `spacing_px` along a polyline, to test what a legend box would hide.
pub(super) fn sample_path(points: &[(f64, f64)], spacing_px: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len());
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / spacing_px)
            .ceil()
            .clamp(1.0, 500.0) as usize;
        for k in 0..n {
            let f = k as f64 / n as f64;
            out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }
    out.extend(points.last().copied());
    out
}

/// The top-left corner for a `w` by `h` legend inside the area `(x0, y0, pw, ph)` that
/// hides the fewest of the `occupied` pixels; ties prefer top right, top left, bottom
/// right, bottom left.
pub(super) fn legend_corner(
    area: (f64, f64, f64, f64),
    w: f64,
    h: f64,
    occupied: &[(f64, f64)],
) -> (f64, f64) {
    legend_corner_and_cover(area, w, h, occupied).0
}

/// [`legend_corner`] and how many occupied pixels the legend would hide there.
pub(super) fn legend_corner_and_cover(
    area: (f64, f64, f64, f64),
    w: f64,
    h: f64,
    occupied: &[(f64, f64)],
) -> ((f64, f64), usize) {
    let (x0, y0, pw, ph) = area;
    let pad = 8.0;
    let corners = [
        (x0 + pw - w - pad, y0 + pad),
        (x0 + pad, y0 + pad),
        (x0 + pw - w - pad, y0 + ph - h - pad),
        (x0 + pad, y0 + ph - h - pad),
    ];
    let hidden = |(cx, cy): (f64, f64)| {
        occupied
            .iter()
            .filter(|(x, y)| {
                *x >= cx - 3.0 && *x <= cx + w + 3.0 && *y >= cy - 3.0 && *y <= cy + h + 3.0
            })
            .count()
    };
    let mut best = corners[0];
    let mut best_hidden = hidden(best);
    for &c in &corners[1..] {
        let n = hidden(c);
        if n < best_hidden {
            best = c;
            best_hidden = n;
        }
    }
    (best, best_hidden)
}

pub(super) fn legend(out: &mut String, plot: &Plot, frame: &Frame, occupied: &[(f64, f64)]) {
    let entries: Vec<(usize, &Series)> = plot
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.name.is_empty())
        .collect();
    if entries.is_empty() {
        return;
    }
    let w = 40.0
        + entries
            .iter()
            .map(|(_, s)| text_width(&s.name, 11.0))
            .fold(0.0, f64::max);
    let h = 8.0 + 16.0 * entries.len() as f64;
    let (x, y) = legend_corner((frame.px0, frame.py0, frame.pw, frame.ph), w, h, occupied);
    let _ = writeln!(
        out,
        "<g font-size=\"11\"><rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbb\"/>"
    );
    for (row, (k, s)) in entries.iter().enumerate() {
        let color = s
            .color
            .clone()
            .unwrap_or_else(|| PALETTE[k % PALETTE.len()].to_string());
        let color = escape(&color);
        let cy = y + 12.0 + 16.0 * row as f64;
        if s.style != Style::Markers {
            let dash = if s.style == Style::Dashed {
                " stroke-dasharray=\"7 4\""
            } else {
                ""
            };
            let _ = writeln!(
                out,
                "<line x1=\"{:.2}\" y1=\"{cy:.2}\" x2=\"{:.2}\" y2=\"{cy:.2}\" stroke=\"{color}\" stroke-width=\"1.8\"{dash}/>",
                x + 6.0,
                x + 28.0
            );
        }
        if matches!(s.style, Style::Markers) {
            let _ = writeln!(
                out,
                "<circle cx=\"{:.2}\" cy=\"{cy:.2}\" r=\"3\" fill=\"{color}\"/>",
                x + 17.0
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
            x + 34.0,
            cy + 4.0,
            escape(&s.name)
        );
    }
    out.push_str("</g>\n");
}

pub(super) fn points_attr(points: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(points.len() * 16);
    for (i, (x, y)) in points.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.2},{y:.2}");
    }
    s
}

/// Keeps the first, lowest, highest and last point of each pixel column when a run of
/// points moving left to right has more than four per pixel; other runs are kept whole.
pub(super) fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let monotone = points.windows(2).all(|w| w[1].0 >= w[0].0);
    let span = points.last().map_or(0.0, |l| l.0) - points.first().map_or(0.0, |f| f.0);
    if !monotone || points.len() as f64 <= 4.0 * span.max(1.0) {
        return points.to_vec();
    }
    let mut out = Vec::new();
    let mut start = 0;
    while start < points.len() {
        let column = points[start].0.floor();
        let mut end = start;
        while end < points.len() && points[end].0.floor() == column {
            end += 1;
        }
        let bucket = &points[start..end];
        let lowest = bucket
            .iter()
            .enumerate()
            .fold(0, |b, (i, p)| if p.1 < bucket[b].1 { i } else { b });
        let highest = bucket
            .iter()
            .enumerate()
            .fold(0, |b, (i, p)| if p.1 > bucket[b].1 { i } else { b });
        let mut keep = vec![0, lowest, highest, bucket.len() - 1];
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|i| bucket[i]));
        start = end;
    }
    out
}

pub(super) fn render_bars(out: &mut String, chart: &BarChart, left: f64, y0: f64, width: f64) {
    let px0 = left;
    let pw = (width - left - RIGHT - 50.0).max(10.0);
    let top = y0 + TOP + 10.0;
    let row_h = 22.0;
    let ph = row_h * chart.bars.len().max(1) as f64;
    if !chart.title.is_empty() {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"14\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
            px0 + pw / 2.0,
            y0 + 19.0,
            escape(&chart.title)
        );
    }
    let finite: Vec<f64> = chart
        .bars
        .iter()
        .map(|b| b.value)
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(0.0, f64::min);
    let hi = finite.iter().copied().fold(0.0, f64::max);
    let ticks = nice_ticks(lo, hi, ((pw / 90.0) as usize).clamp(2, 10));
    let (t0, t1) = (ticks[0], ticks[ticks.len() - 1]);
    let px = |v: f64| px0 + (v - t0) / (t1 - t0) * pw;
    out.push_str("<g stroke=\"#e3e3e3\">\n");
    for t in &ticks {
        let _ = writeln!(
            out,
            "<line x1=\"{x:.2}\" y1=\"{top:.2}\" x2=\"{x:.2}\" y2=\"{:.2}\"/>",
            top + ph,
            x = px(*t)
        );
    }
    out.push_str("</g>\n<g font-size=\"11\" fill=\"#333\" text-anchor=\"middle\">\n");
    for (t, label) in ticks.iter().zip(format_ticks(&ticks)) {
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
            px(*t),
            top + ph + 15.0,
            escape(&label)
        );
    }
    out.push_str("</g>\n");
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"middle\">{}</text>",
        px0 + pw / 2.0,
        top + ph + 34.0,
        escape(&chart.value_label)
    );
    let zero = px(0.0);
    for (i, bar) in chart.bars.iter().enumerate() {
        let cy = top + row_h * i as f64;
        let color = escape(bar.color.as_deref().unwrap_or(&chart.color));
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"end\">{}</text>",
            px0 - 8.0,
            cy + row_h / 2.0 + 4.0,
            escape(&bar.label)
        );
        if !bar.value.is_finite() {
            let _ = writeln!(
                out,
                "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"11\" fill=\"#888\">n/a</text>",
                zero + 4.0,
                cy + row_h / 2.0 + 4.0
            );
            continue;
        }
        let end = px(bar.value);
        let (x, w) = if end >= zero {
            (zero, end - zero)
        } else {
            (end, zero - end)
        };
        let _ = writeln!(
            out,
            "<rect x=\"{x:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{color}\"/>",
            cy + 3.0,
            w.max(0.5),
            row_h - 6.0
        );
        let label = format_ticks(&[bar.value, bar.value + (ticks[1] - ticks[0]) / 10.0])
            .into_iter()
            .next()
            .unwrap_or_default();
        // A label that would run into the names on the left (or off the right edge) goes
        // on the other side of the zero line instead.
        let label_w = text_width(&label, 11.0);
        let (tx, anchor) = if end >= zero {
            if end + 4.0 + label_w > px0 + pw + 45.0 {
                (zero - 4.0, "end")
            } else {
                (end + 4.0, "start")
            }
        } else if end - 4.0 - label_w < px0 {
            (zero + 4.0, "start")
        } else {
            (end - 4.0, "end")
        };
        let _ = writeln!(
            out,
            "<text x=\"{tx:.2}\" y=\"{:.2}\" font-size=\"11\" fill=\"#333\" text-anchor=\"{anchor}\">{}</text>",
            cy + row_h / 2.0 + 4.0,
            escape(&label)
        );
    }
    let _ = writeln!(
        out,
        "<line x1=\"{zero:.2}\" y1=\"{top:.2}\" x2=\"{zero:.2}\" y2=\"{:.2}\" stroke=\"#444\"/>",
        top + ph
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_extremes() {
        let pts: Vec<(f64, f64)> = (0..1000)
            .map(|i| (i as f64 / 100.0, if i == 537 { 9.0 } else { 0.0 }))
            .collect();
        let thinned = thin(&pts);
        assert!(thinned.len() <= 40, "{}", thinned.len());
        assert!(thinned.contains(&(5.37, 9.0)));
        assert_eq!(thinned.first(), pts.first());
        assert_eq!(thinned.last(), pts.last());
    }
}
