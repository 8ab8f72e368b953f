//! The figure model: [`Series`] in a [`Plot`] panel, [`BarChart`] rankings, and the
//! [`Figure`] that stacks panels with aligned plot areas and writes them as one SVG document.

use std::fmt::Write as _;
use std::path::Path;

use crate::svg::render::{render_bars, render_plot, Layout};
use crate::svg::{escape, save_svg, text_width, SvgError, FONT, PALETTE};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (models, references, limits).
    Dashed,
    /// Markers only (measurements).
    Markers,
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
    pub(super) fn forward(self, v: f64) -> f64 {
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

    /// Sets the axis scales (Bode plots: `Scale::Log, Scale::Linear`).
    pub fn with_scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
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

    /// Adds a bar.
    pub fn push(&mut self, label: &str, value: f64) {
        self.bars.push(Bar {
            label: label.to_string(),
            value,
            color: None,
        });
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
pub(super) const TOP: f64 = 30.0;
pub(super) const BOTTOM: f64 = 46.0;
pub(super) const RIGHT: f64 = 24.0;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svg::tests::{count, texts, well_formed};

    /// One plot alone as an SVG document.
    fn plot_svg(plot: &Plot) -> String {
        Figure::new("").with(plot.clone()).to_svg()
    }

    #[test]
    fn the_x_axis_ends_with_the_data() {
        let t: Vec<f64> = (0..=3000).map(|k| f64::from(k) * 0.02).collect();
        let plot = Plot::new("p", "t (s)", "v").with(Series::from_xy("v", &t, &t, Style::Line));
        let svg = plot_svg(&plot);
        assert!(svg.contains(">60<"), "a tick at the data's end");
        assert!(!svg.contains(">70<"), "no axis beyond the data");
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
            .with({
                let mut ranking = BarChart::new("Ranking", "speed (mm/s)");
                ranking.push("4 V, 1 Hz", 7.2);
                ranking.push("2 V, 0.5 Hz", -1.5);
                ranking
            });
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
    fn log_axis_has_decade_ticks() {
        let pts: Vec<(f64, f64)> = (0..50)
            .map(|i| (0.01 * 10f64.powf(i as f64 / 10.0), -(i as f64)))
            .collect();
        let plot = Plot::new("Bode", "frequency (Hz)", "gain (dB)")
            .with(Series::line("G", pts))
            .with_scales(Scale::Log, Scale::Linear);
        let svg = plot_svg(&plot);
        let doc = well_formed(&svg);
        let all = texts(&doc);
        for label in ["0.01", "0.1", "1", "10", "100"] {
            assert!(all.iter().any(|t| t == label), "missing {label} in {all:?}");
        }
    }

    #[test]
    fn empty_plot_says_no_data() {
        let svg = plot_svg(&Plot::new("empty", "x", "y"));
        let doc = well_formed(&svg);
        assert!(texts(&doc).contains(&"no data".to_string()));
    }
}
