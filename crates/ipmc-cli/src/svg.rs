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

use std::path::{Path, PathBuf};

mod canvas;
mod plot;
mod render;
mod stroke;
mod ticks;

pub use canvas::{Canvas, Paint};
pub use plot::{BarChart, Figure, Plot, Scale, Series, Style};
pub use stroke::stroke_stats;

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

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn well_formed(svg: &str) -> roxmltree::Document<'_> {
        match roxmltree::Document::parse(svg) {
            Ok(doc) => doc,
            Err(e) => panic!("invalid XML: {e}\n{svg}"),
        }
    }

    pub(super) fn count(doc: &roxmltree::Document<'_>, tag: &str) -> usize {
        doc.descendants().filter(|n| n.has_tag_name(tag)).count()
    }

    pub(super) fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text().map(str::to_string))
            .collect()
    }

    #[test]
    fn escape_makes_text_safe() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
    }
}
