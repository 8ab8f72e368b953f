//! Font-free SVG figures: line plots, stacked panels, bar charts and map drawings.
//!
//! The plots of `ipmc` (tip displacement against time, speed and yaw maps, Bode plots,
//! sweep rankings, obstacle maps with a planned path) are written as plain SVG built from
//! scratch. SVG `<text>` needs no font files on the machine that writes the file, so the
//! output works on a headless lab computer and opens in any browser.
//!
//! - [`Plot`]: one panel of [`Series`] (line, markers, dashed) with axis ticks on the
//!   1-2-5 rule ([`nice_ticks`]), optional log axes, a legend and labels.
//! - [`Figure`]: panels ([`Plot`] or [`BarChart`]) stacked vertically with aligned axes.
//! - [`BarChart`]: horizontal bars for rankings (largest first if the caller sorts them).
//! - [`Canvas`]: a drawing in data units (metres) with equal aspect ratio for maps:
//!   polygons, polylines, circles, rotated rectangles, arrows and text.
//!
//! Long simulation series are thinned to at most four points per horizontal pixel
//! (first, minimum, maximum and last of each pixel column), which keeps files small
//! without changing what is drawn.

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The colour cycle for series without an explicit colour (Tableau 10).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

const FONT: &str = "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"";

/// A problem saving a figure.
#[derive(Debug, thiserror::Error)]
pub enum SvgError {
    /// The file could not be written.
    #[error("cannot write `{}`: {reason}", path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// The operating system's description.
        reason: String,
    },
}

/// Writes SVG text to a file.
pub fn save_svg(path: &Path, svg: &str) -> Result<(), SvgError> {
    std::fs::write(path, svg).map_err(|e| SvgError::Write {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

/// Escapes text for SVG content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Approximate width of a text in pixels for a sans-serif font.
fn text_width(text: &str, size_px: f64) -> f64 {
    text.chars().count() as f64 * size_px * 0.6
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (models, references, limits).
    Dashed,
    /// Markers only (measurements).
    Markers,
    /// A solid line with markers.
    LineMarkers,
}

/// One named data series of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry; an empty name is left out of the legend.
    pub name: String,
    /// Points in data units; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Line, dashed or markers.
    pub style: Style,
    /// CSS colour; `None` takes the next colour of [`PALETTE`].
    pub color: Option<String>,
}

impl Series {
    /// A solid line.
    pub fn line(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.to_string(),
            points,
            style: Style::Line,
            color: None,
        }
    }

    /// A dashed line.
    pub fn dashed(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            style: Style::Dashed,
            ..Series::line(name, points)
        }
    }

    /// Markers only.
    pub fn markers(name: &str, points: Vec<(f64, f64)>) -> Self {
        Series {
            style: Style::Markers,
            ..Series::line(name, points)
        }
    }

    /// A line from separate x and y slices (the shorter one sets the length).
    pub fn from_xy(name: &str, x: &[f64], y: &[f64], style: Style) -> Self {
        Series {
            style,
            ..Series::line(name, x.iter().copied().zip(y.iter().copied()).collect())
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: &str) -> Self {
        self.color = Some(color.to_string());
        self
    }
}

/// Linear or logarithmic axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear axis.
    #[default]
    Linear,
    /// Base-10 logarithmic axis; non-positive values are not drawn.
    Log,
}

impl Scale {
    fn forward(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => {
                if v > 0.0 {
                    v.log10()
                } else {
                    f64::NAN
                }
            }
        }
    }
}

/// One panel: a titled x-y plot of several series.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Panel title (may be empty).
    pub title: String,
    /// X axis label with unit, e.g. `time (s)`.
    pub x_label: String,
    /// Y axis label with unit, e.g. `tip displacement (mm)`.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Fixed x range in data units; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range in data units; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// X axis scale.
    pub x_scale: Scale,
    /// Y axis scale.
    pub y_scale: Scale,
}

impl Plot {
    /// An empty plot with a title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Plot {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
        }
    }

    /// Adds a series (builder style).
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a series.
    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }

    /// Fixes the x range.
    pub fn with_x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    /// Fixes the y range.
    pub fn with_y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }

    /// Sets the axis scales (Bode plots: `Scale::Log, Scale::Linear`).
    pub fn with_scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }

    /// This plot alone as an SVG document.
    pub fn to_svg(&self) -> String {
        Figure::new("").with(self.clone()).to_svg()
    }
}

/// One bar of a [`BarChart`].
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Label shown left of the bar.
    pub label: String,
    /// Bar length in data units (may be negative).
    pub value: f64,
    /// CSS colour; `None` uses the chart's colour.
    pub color: Option<String>,
}

/// Horizontal bars, one per labelled value (rankings of sweep points or gaits).
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Panel title.
    pub title: String,
    /// Label of the value axis with unit, e.g. `speed (mm/s)`.
    pub value_label: String,
    /// Bars, drawn top to bottom in this order.
    pub bars: Vec<Bar>,
    /// Default bar colour.
    pub color: String,
}

impl BarChart {
    /// An empty bar chart.
    pub fn new(title: &str, value_label: &str) -> Self {
        BarChart {
            title: title.to_string(),
            value_label: value_label.to_string(),
            bars: Vec::new(),
            color: PALETTE[0].to_string(),
        }
    }

    /// Adds a bar (builder style).
    pub fn with_bar(mut self, label: &str, value: f64) -> Self {
        self.push(label, value);
        self
    }

    /// Adds a bar.
    pub fn push(&mut self, label: &str, value: f64) {
        self.bars.push(Bar {
            label: label.to_string(),
            value,
            color: None,
        });
    }

    /// This chart alone as an SVG document.
    pub fn to_svg(&self) -> String {
        Figure::new("").with(self.clone()).to_svg()
    }

    fn height(&self) -> f64 {
        TOP + 30.0 + 22.0 * self.bars.len().max(1) as f64 + BOTTOM
    }
}

/// One panel of a [`Figure`].
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// An x-y plot.
    Plot(Plot),
    /// A bar chart.
    Bars(BarChart),
}

impl From<Plot> for Panel {
    fn from(p: Plot) -> Self {
        Panel::Plot(p)
    }
}

impl From<BarChart> for Panel {
    fn from(b: BarChart) -> Self {
        Panel::Bars(b)
    }
}

/// Panels stacked vertically, with their plot areas aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title above all panels (may be empty).
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels (default 860).
    pub width_px: f64,
    /// Height of each x-y panel in pixels (default 300).
    pub panel_height_px: f64,
}

// Margins around a plot area, in pixels.
const TOP: f64 = 30.0;
const BOTTOM: f64 = 46.0;
const RIGHT: f64 = 24.0;

impl Figure {
    /// An empty figure.
    pub fn new(title: &str) -> Self {
        Figure {
            title: title.to_string(),
            panels: Vec::new(),
            width_px: 860.0,
            panel_height_px: 300.0,
        }
    }

    /// Adds a panel (builder style).
    pub fn with(mut self, panel: impl Into<Panel>) -> Self {
        self.panels.push(panel.into());
        self
    }

    /// Adds a panel.
    pub fn push(&mut self, panel: impl Into<Panel>) {
        self.panels.push(panel.into());
    }

    /// Writes the figure to a file.
    pub fn save(&self, path: &Path) -> Result<(), SvgError> {
        save_svg(path, &self.to_svg())
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        // Lay out every axis first, so that all panels share one left margin.
        let layouts: Vec<Option<Layout>> = self
            .panels
            .iter()
            .map(|p| match p {
                Panel::Plot(plot) => Some(Layout::of(plot, self.width_px, self.panel_height_px)),
                Panel::Bars(_) => None,
            })
            .collect();
        let mut left: f64 = 60.0;
        for (panel, layout) in self.panels.iter().zip(&layouts) {
            let need = match (panel, layout) {
                (Panel::Plot(_), Some(l)) => 34.0 + l.y_label_width,
                (Panel::Bars(b), _) => {
                    16.0 + b
                        .bars
                        .iter()
                        .map(|bar| text_width(&bar.label, 12.0))
                        .fold(0.0, f64::max)
                }
                _ => 0.0,
            };
            left = left.max(need);
        }
        left = left.min(self.width_px * 0.45);
        let title_h = if self.title.is_empty() { 0.0 } else { 34.0 };
        let heights: Vec<f64> = self
            .panels
            .iter()
            .map(|p| match p {
                Panel::Plot(_) => self.panel_height_px,
                Panel::Bars(b) => b.height(),
            })
            .collect();
        let total_h = title_h + heights.iter().sum::<f64>().max(60.0);
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" {FONT}>",
            w = self.width_px,
            h = total_h
        );
        let _ = writeln!(out, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
        if !self.title.is_empty() {
            let _ = writeln!(
                out,
                "<text x=\"{:.1}\" y=\"23\" font-size=\"17\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
                self.width_px / 2.0,
                escape(&self.title)
            );
        }
        let mut y0 = title_h;
        for (i, ((panel, layout), h)) in self.panels.iter().zip(&layouts).zip(&heights).enumerate()
        {
            match (panel, layout) {
                (Panel::Plot(plot), Some(layout)) => {
                    render_plot(&mut out, plot, layout, i, left, y0, self.width_px, *h)
                }
                (Panel::Bars(bars), _) => render_bars(&mut out, bars, left, y0, self.width_px),
                _ => {}
            }
            y0 += h;
        }
        out.push_str("</svg>\n");
        out
    }
}

/// Axis ticks at 1, 2 or 5 times a power of ten, covering `[min, max]` with about
/// `target` intervals. Returns the ticks from the first at or below `min` to the first at
/// or above `max`, so the axis ends on round numbers.
pub fn nice_ticks(min: f64, max: f64, target: usize) -> Vec<f64> {
    let (min, max) = widen(min, max);
    let raw = (max - min) / target.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude);
    let first = (min / step + 1e-9).floor();
    let last = (max / step - 1e-9).ceil();
    let n = ((last - first) as usize).min(1000);
    (0..=n)
        .map(|k| {
            let v = (first + k as f64) * step;
            // Snap values that should be zero but carry rounding noise.
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// Makes a degenerate or reversed range usable.
fn widen(min: f64, max: f64) -> (f64, f64) {
    let (min, max) = if min <= max { (min, max) } else { (max, min) };
    if !min.is_finite() || !max.is_finite() {
        return (0.0, 1.0);
    }
    if max - min <= f64::EPSILON * min.abs().max(max.abs()).max(1e-300) * 4.0 {
        let pad = if min == 0.0 { 1.0 } else { min.abs() * 0.1 };
        return (min - pad, max + pad);
    }
    (min, max)
}

/// Per-stroke statistics of a periodic signal: for each whole period of `period_s`, its
/// middle time, lowest, highest and mean value. 60 s of a 2 Hz drive is 120 strokes; drawn
/// sample by sample it is a solid block, drawn as its envelope and stroke average it shows
/// what changes from stroke to stroke.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StrokeStats {
    /// Middle of each stroke, s.
    pub t_s: Vec<f64>,
    /// Lowest value in each stroke.
    pub min: Vec<f64>,
    /// Highest value in each stroke.
    pub max: Vec<f64>,
    /// Time average over each stroke (trapezoidal, uniform samples assumed).
    pub mean: Vec<f64>,
}

/// [`StrokeStats`] of `y(t)`; strokes are `[k T, (k+1) T)` from `t[0]`, the last partial
/// one left out.
pub fn stroke_stats(t: &[f64], y: &[f64], period_s: f64) -> StrokeStats {
    let mut out = StrokeStats::default();
    if t.is_empty() || period_s.is_nan() || period_s <= 0.0 {
        return out;
    }
    let t0 = t[0];
    let mut k = 0usize;
    let mut bucket: Vec<f64> = Vec::new();
    for (&ti, &yi) in t.iter().zip(y) {
        let stroke = ((ti - t0) / period_s + 1e-9).floor() as usize;
        if stroke != k {
            if !bucket.is_empty() {
                out.t_s.push(t0 + (k as f64 + 0.5) * period_s);
                out.min
                    .push(bucket.iter().copied().fold(f64::INFINITY, f64::min));
                out.max
                    .push(bucket.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                out.mean
                    .push(bucket.iter().sum::<f64>() / bucket.len() as f64);
            }
            bucket.clear();
            k = stroke;
        }
        if yi.is_finite() {
            bucket.push(yi);
        }
    }
    out
}

/// Formats tick labels with just enough decimals for the step.
pub fn format_ticks(ticks: &[f64]) -> Vec<String> {
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let biggest = ticks.iter().map(|t| t.abs()).fold(0.0, f64::max);
    if !step.is_finite() || step == 0.0 {
        return ticks.iter().map(|t| format!("{t}")).collect();
    }
    if biggest >= 1e6 || step < 1e-4 {
        // Scientific notation with the mantissa precision the step needs.
        let digits = ((biggest.log10().floor() - step.log10().floor()).max(0.0) as usize).min(6);
        return ticks
            .iter()
            .map(|t| {
                if *t == 0.0 {
                    "0".to_string()
                } else {
                    format!("{t:.digits$e}")
                }
            })
            .collect();
    }
    let decimals = (-(step.log10() - 1e-9).floor()).max(0.0) as usize;
    ticks.iter().map(|t| format!("{t:.decimals$}")).collect()
}

/// Decade ticks of a log axis in log10 units, with 2 and 5 in between for short ranges.
fn log_ticks(min_log: f64, max_log: f64) -> (Vec<f64>, Vec<String>) {
    let (min_log, max_log) = widen(min_log, max_log);
    let lo = (min_log + 1e-9).floor() as i32;
    let hi = (max_log - 1e-9).ceil() as i32;
    let hi = hi.max(lo + 1).min(lo + 60);
    let dense = hi - lo <= 2;
    let mut ticks = Vec::new();
    for e in lo..=hi {
        for m in [1.0, 2.0, 5.0] {
            if m != 1.0 && (!dense || e == hi) {
                continue;
            }
            ticks.push((m * 10f64.powi(e)).log10());
        }
    }
    let labels = ticks
        .iter()
        .map(|t| {
            let v = 10f64.powf(*t);
            if (-3.0..=4.0).contains(t) {
                let decimals = (-(t.floor())).max(0.0) as usize;
                format!("{v:.decimals$}")
            } else {
                format!("{v:.0e}")
            }
        })
        .collect();
    (ticks, labels)
}

/// The computed axes of one x-y panel.
#[derive(Debug)]
struct Layout {
    /// Tick positions in transformed units (log10 for log axes).
    x_ticks: Vec<f64>,
    x_labels: Vec<String>,
    y_ticks: Vec<f64>,
    y_labels: Vec<String>,
    /// Axis ranges in transformed units.
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_label_width: f64,
}

impl Layout {
    fn of(plot: &Plot, width_px: f64, height_px: f64) -> Layout {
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
        let fixed = |r: Option<(f64, f64)>, s: Scale| {
            r.map(|(a, b)| (s.forward(a), s.forward(b)))
                .filter(|(a, b)| a.is_finite() && b.is_finite())
        };
        // The x axis (time, mostly) ends where the data ends: 60 s of data on an axis to
        // 70 s looks like a run that stopped early. The y axis snaps to round ticks.
        let (x_ticks, x_labels, x_range) = axis(
            fixed(plot.x_range, plot.x_scale).or(Some(widen(bx.0, bx.1))),
            bx,
            plot.x_scale,
            ((width_px - 200.0) / 90.0).clamp(3.0, 10.0) as usize,
        );
        let (y_ticks, y_labels, y_range) = axis(
            fixed(plot.y_range, plot.y_scale),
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

type Axis = (Vec<f64>, Vec<String>, (f64, f64));

fn axis(fixed: Option<(f64, f64)>, data: (f64, f64), scale: Scale, target: usize) -> Axis {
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
struct Frame {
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

fn render_plot(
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
        if matches!(s.style, Style::Line | Style::Dashed | Style::LineMarkers) {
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
        if matches!(s.style, Style::Markers | Style::LineMarkers) {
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
fn sample_path(points: &[(f64, f64)], spacing_px: f64) -> Vec<(f64, f64)> {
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
fn legend_corner(
    area: (f64, f64, f64, f64),
    w: f64,
    h: f64,
    occupied: &[(f64, f64)],
) -> (f64, f64) {
    legend_corner_and_cover(area, w, h, occupied).0
}

/// [`legend_corner`] and how many occupied pixels the legend would hide there.
fn legend_corner_and_cover(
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

fn legend(out: &mut String, plot: &Plot, frame: &Frame, occupied: &[(f64, f64)]) {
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
        if matches!(s.style, Style::Markers | Style::LineMarkers) {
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

fn points_attr(points: &[(f64, f64)]) -> String {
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
fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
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

fn render_bars(out: &mut String, chart: &BarChart, left: f64, y0: f64, width: f64) {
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

    /// A canvas fitted around `points` with a relative padding (0.05 = 5 % per side).
    pub fn fit<I: IntoIterator<Item = (f64, f64)>>(
        title: &str,
        points: I,
        padding: f64,
        max_side_px: f64,
        unit_label: &str,
    ) -> Self {
        let mut bx = (f64::INFINITY, f64::NEG_INFINITY);
        let mut by = (f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in points {
            if x.is_finite() && y.is_finite() {
                bx = (bx.0.min(x), bx.1.max(x));
                by = (by.0.min(y), by.1.max(y));
            }
        }
        let (bx, by) = (widen(bx.0, bx.1), widen(by.0, by.1));
        let pad = padding.max(0.0) * (bx.1 - bx.0).max(by.1 - by.0);
        Canvas::new(
            title,
            (bx.0 - pad, bx.1 + pad),
            (by.0 - pad, by.1 + pad),
            max_side_px,
            unit_label,
        )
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

    /// A dot of fixed pixel radius (waypoints, measured positions).
    pub fn dot(&mut self, center: (f64, f64), radius_px: f64, color: &str) {
        let (cx, cy) = self.to_px(center);
        self.occupy_disk((cx, cy), radius_px);
        let _ = writeln!(
            self.elements,
            "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"{radius_px:.2}\" fill=\"{}\"/>",
            escape(color)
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

    /// Writes the drawing to a file.
    pub fn save(&self, path: &Path) -> Result<(), SvgError> {
        save_svg(path, &self.to_svg())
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

    fn well_formed(svg: &str) -> roxmltree::Document<'_> {
        match roxmltree::Document::parse(svg) {
            Ok(doc) => doc,
            Err(e) => panic!("invalid XML: {e}\n{svg}"),
        }
    }

    fn count(doc: &roxmltree::Document<'_>, tag: &str) -> usize {
        doc.descendants().filter(|n| n.has_tag_name(tag)).count()
    }

    fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text().map(str::to_string))
            .collect()
    }

    #[test]
    fn stroke_stats_of_a_sine_are_its_envelope_and_bias() {
        let t: Vec<f64> = (0..=6000).map(|k| f64::from(k) * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 0.5 + 4.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin())
            .collect();
        let s = stroke_stats(&t, &y, 0.5);
        assert_eq!(s.t_s.len(), 120);
        assert!((s.t_s[0] - 0.25).abs() < 1e-12);
        for k in 0..120 {
            assert!((s.max[k] - 4.5).abs() < 1e-2, "{}", s.max[k]);
            assert!((s.min[k] + 3.5).abs() < 1e-2, "{}", s.min[k]);
            assert!((s.mean[k] - 0.5).abs() < 1e-9, "{}", s.mean[k]);
        }
    }

    #[test]
    fn the_x_axis_ends_with_the_data() {
        let t: Vec<f64> = (0..=3000).map(|k| f64::from(k) * 0.02).collect();
        let plot = Plot::new("p", "t (s)", "v").with(Series::from_xy("v", &t, &t, Style::Line));
        let svg = plot.to_svg();
        assert!(svg.contains(">60<"), "a tick at the data's end");
        assert!(!svg.contains(">70<"), "no axis beyond the data");
    }

    #[test]
    fn ticks_follow_the_1_2_5_rule() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(
            nice_ticks(0.0, 60.0, 6),
            vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
        );
        let t = nice_ticks(-0.0031, 0.0047, 4);
        assert_eq!(
            format_ticks(&t),
            ["-0.004", "-0.002", "0.000", "0.002", "0.004", "0.006"]
        );
        let t = nice_ticks(3.0, 3.0, 5);
        assert!(t.first().unwrap() <= &3.0 && t.last().unwrap() >= &3.0 && t.len() >= 2);
        // Every step is 1, 2 or 5 times a power of ten.
        for (lo, hi) in [(0.0, 7.3), (-120.0, 15.0), (1e-6, 3e-6), (0.5, 0.51)] {
            let t = nice_ticks(lo, hi, 6);
            let step = t[1] - t[0];
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6),
                "{lo}..{hi}: step {step}"
            );
            assert!(t[0] <= lo && *t.last().unwrap() >= hi);
            assert!(t.len() >= 3 && t.len() <= 13, "{t:?}");
        }
    }

    #[test]
    fn tick_labels_switch_to_scientific_for_tiny_steps() {
        let labels = format_ticks(&[0.0, 2e-6, 4e-6]);
        assert_eq!(labels, ["0", "2e-6", "4e-6"]);
        assert_eq!(format_ticks(&[0.0, 0.5, 1.0]), ["0.0", "0.5", "1.0"]);
        assert_eq!(format_ticks(&[0.0, 20.0, 40.0]), ["0", "20", "40"]);
    }

    #[test]
    fn escape_makes_text_safe() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
    }

    #[test]
    fn figure_is_valid_xml_with_panels_legend_and_labels() {
        let t: Vec<f64> = (0..10000).map(|i| i as f64 * 0.002).collect();
        let tip: Vec<f64> = t
            .iter()
            .map(|t| 3.0 * (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let measured: Vec<(f64, f64)> = t
            .iter()
            .step_by(500)
            .map(|&t| (t, 2.8 * (2.0 * std::f64::consts::PI * t).sin()))
            .collect();
        let fig = Figure::new("Cantilever <4 V & 1 Hz>")
            .with(
                Plot::new("Tip displacement", "time (s)", "tip (mm)")
                    .with(Series::from_xy("model", &t, &tip, Style::Line))
                    .with(Series::markers("laser", measured))
                    .with(Series::dashed("", vec![(0.0, 0.0), (20.0, 0.0)])),
            )
            .with(
                Plot::new("Current", "time (s)", "current (mA)").with(
                    Series::line(
                        "i",
                        vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (3.0, 4.0)],
                    )
                    .with_color("#000"),
                ),
            )
            .with(
                BarChart::new("Ranking", "speed (mm/s)")
                    .with_bar("4 V, 1 Hz", 7.2)
                    .with_bar("2 V, 0.5 Hz", -1.5),
            );
        let svg = fig.to_svg();
        let doc = well_formed(&svg);
        let all = texts(&doc);
        assert!(all.contains(&"Cantilever <4 V & 1 Hz>".to_string()));
        for label in [
            "Tip displacement",
            "time (s)",
            "tip (mm)",
            "model",
            "laser",
            "Current",
            "4 V, 1 Hz",
            "speed (mm/s)",
        ] {
            assert!(all.iter().any(|t| t == label), "missing {label}");
        }
        // The unnamed dashed series is drawn but has no legend entry.
        assert_eq!(all.iter().filter(|t| t.is_empty()).count(), 0);
        assert!(svg.contains("stroke-dasharray=\"7 4\""));
        // 20 markers + the legend's marker.
        assert!(count(&doc, "circle") >= 21);
        // The NaN point splits the current line into two polylines, one of which has a
        // single point and is therefore not drawn.
        assert_eq!(
            svg.matches("stroke=\"#000\"").count(),
            2,
            "one polyline + legend"
        );
        // The 10000-point series is thinned to at most 4 points per pixel column.
        let longest = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline"))
            .map(|n| n.attribute("points").unwrap().split(' ').count())
            .max()
            .unwrap();
        assert!(longest <= 4 * 860 && longest > 400, "{longest}");
        // Two bars, one to the left of zero.
        assert!(all.iter().any(|t| t == "-1.5"), "{all:?}");
    }

    #[test]
    fn plot_areas_of_stacked_panels_are_aligned() {
        let fig = Figure::new("")
            .with(Plot::new("a", "x", "y").with(Series::line("s", vec![(0.0, 0.0), (1.0, 1.0)])))
            .with(
                Plot::new("b", "x", "y").with(Series::line("s", vec![(0.0, -12345.0), (1.0, 0.0)])),
            );
        let svg = fig.to_svg();
        let doc = well_formed(&svg);
        let frames: Vec<f64> = doc
            .descendants()
            .filter(|n| n.has_tag_name("rect") && n.attribute("stroke") == Some("#444"))
            .map(|n| n.attribute("x").unwrap().parse().unwrap())
            .collect();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0], frames[1]);
    }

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

    #[test]
    fn log_axis_has_decade_ticks() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| (0.01 * 10f64.powf(i as f64 / 10.0), -(i as f64)))
            .collect();
        let plot = Plot::new("Bode", "frequency (Hz)", "gain (dB)")
            .with(Series::line("G", pts))
            .with_scales(Scale::Log, Scale::Linear);
        let svg = plot.to_svg();
        let doc = well_formed(&svg);
        let all = texts(&doc);
        for label in ["0.01", "0.1", "1", "10", "100"] {
            assert!(all.iter().any(|t| t == label), "missing {label} in {all:?}");
        }
    }

    #[test]
    fn empty_plot_says_no_data() {
        let svg = Plot::new("empty", "x", "y").to_svg();
        let doc = well_formed(&svg);
        assert!(texts(&doc).contains(&"no data".to_string()));
    }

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
        c.dot((0.1, 0.1), 3.0, "#000");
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

    #[test]
    fn canvas_fit_pads_around_points() {
        let c = Canvas::fit("", [(0.0, 0.0), (4.0, 1.0)], 0.05, 600.0, "m");
        let (x, _) = c.to_px((-0.2, 0.0));
        assert!((x - 62.0).abs() < 1e-6);
        assert!((c.scale() - 600.0 / 4.4).abs() < 1e-9);
    }
}
