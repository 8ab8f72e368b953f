//! The map drawing of `ipmc plan --svg`: workspace, original obstacles (filled) and their
//! grown outlines (dashed), the vehicle rectangle at a few poses, the path (and, when the
//! fallback made it, the greedy attempt dotted in purple), and the start
//! and goal placements. Plain SVG without text, so it renders the same everywhere; the
//! obstacle names are in `<title>` tooltips.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use ipmc_plan::{Pose, PlanReport, World};

const WIDTH_PX: f64 = 1200.0;
const MARGIN_PX: f64 = 20.0;

struct Frame {
    x0: f64,
    y1: f64,
    scale: f64,
}

impl Frame {
    fn x(&self, x: f64) -> f64 {
        MARGIN_PX + (x - self.x0) * self.scale
    }
    fn y(&self, y: f64) -> f64 {
        MARGIN_PX + (self.y1 - y) * self.scale
    }
    fn pts(&self, pts: impl Iterator<Item = (f64, f64)>) -> String {
        let mut s = String::new();
        for (x, y) in pts {
            let _ = write!(s, "{:.2},{:.2} ", self.x(x), self.y(y));
        }
        s.trim_end().to_string()
    }
}

fn vehicle_rect(f: &Frame, pose: &Pose, length: f64, width: f64, style: &str) -> String {
    let d = pose.dir();
    let n = ipmc_plan::Vec2::new(-d.y, d.x) * (0.5 * width);
    let com = pose.com();
    let tail = pose.tail(length);
    let corners = [com + n, com - n, tail - n, tail + n];
    format!(
        "<polygon points=\"{}\" {style}/>\n",
        f.pts(corners.iter().map(|p| (p.x, p.y)))
    )
}

fn arrow(f: &Frame, pose: &Pose, len: f64, color: &str) -> String {
    let a = pose.com();
    let b = a + pose.dir() * len;
    format!(
        "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{color}\" stroke-width=\"2\"/>\n<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"4\" fill=\"{color}\"/>\n",
        f.x(a.x),
        f.y(a.y),
        f.x(b.x),
        f.y(b.y),
        f.x(a.x),
        f.y(a.y)
    )
}

/// The SVG document for `world` and, if given, the planned path.
pub fn render(world: &World, report: Option<&PlanReport>) -> String {
    let ws = world.problem.workspace;
    let (w_m, h_m) = (ws.max.x - ws.min.x, ws.max.y - ws.min.y);
    let scale = (WIDTH_PX - 2.0 * MARGIN_PX) / w_m;
    let f = Frame {
        x0: ws.min.x,
        y1: ws.max.y,
        scale,
    };
    let height = h_m * scale + 2.0 * MARGIN_PX;
    let v = world.problem.vehicle;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH_PX:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {WIDTH_PX:.0} {height:.0}\">"
    );
    let _ = writeln!(s, "<title>ipmc plan: workspace {w_m:.3} m x {h_m:.3} m</title>");
    let _ = writeln!(
        s,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#f4f8fb\" stroke=\"#333\" stroke-width=\"2\"/>",
        f.x(ws.min.x),
        f.y(ws.max.y),
        w_m * scale,
        h_m * scale
    );
    // The region the vehicle line must stay in (walls grown by half the width).
    let fb = world.free_box;
    let _ = writeln!(
        s,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>",
        f.x(fb.min.x),
        f.y(fb.max.y),
        (fb.max.x - fb.min.x) * scale,
        (fb.max.y - fb.min.y) * scale
    );
    for (o, orig) in world.obstacles.iter().zip(&world.problem.obstacles) {
        let _ = writeln!(s, "<g><title>obstacle {}</title>", o.label);
        for part in &o.parts {
            let _ = writeln!(
                s,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"#c0392b\" stroke-dasharray=\"5 3\" stroke-width=\"1\"/>",
                f.pts(part.approx.iter().map(|p| (p.x, p.y)))
            );
        }
        let _ = writeln!(
            s,
            "<polygon points=\"{}\" fill=\"#7f8c8d\" stroke=\"#2c3e50\" stroke-width=\"1.5\"/></g>",
            f.pts(orig.vertices.iter().map(|p| (p.x, p.y)))
        );
    }
    if let Some(g) = report.and_then(|r| r.greedy_attempt.as_ref()) {
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#8e44ad\" stroke-width=\"1.5\" stroke-dasharray=\"3 3\"><title>greedy attempt (stalled), {:.3} m</title></polyline>",
            f.pts(g.samples.iter().map(|x| (x.pose.x_m, x.pose.y_m))),
            g.length_m()
        );
    }
    if let Some(r) = report {
        let samples = &r.path.samples;
        let n = samples.len();
        let poses = 10usize.min(n);
        for k in 0..poses {
            let idx = if poses > 1 { k * (n - 1) / (poses - 1) } else { 0 };
            s.push_str(&vehicle_rect(
                &f,
                &samples[idx].pose,
                v.length_m,
                v.width_m,
                "fill=\"#3498db\" fill-opacity=\"0.25\" stroke=\"#2471a3\" stroke-width=\"1\"",
            ));
        }
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#1f618d\" stroke-width=\"2\"><title>path ({}), {:.3} m</title></polyline>",
            f.pts(samples.iter().map(|x| (x.pose.x_m, x.pose.y_m))),
            r.path.planner.name(),
            r.path.length_m()
        );
    }
    let start = world.problem.start;
    let goal = world.problem.goal;
    s.push_str(&vehicle_rect(
        &f,
        &start,
        v.length_m,
        v.width_m,
        "fill=\"#27ae60\" fill-opacity=\"0.35\" stroke=\"#1e8449\" stroke-width=\"1.5\"",
    ));
    s.push_str(&arrow(&f, &start, 0.04, "#1e8449"));
    s.push_str(&vehicle_rect(
        &f,
        &goal,
        v.length_m,
        v.width_m,
        "fill=\"none\" stroke=\"#e67e22\" stroke-width=\"2\" stroke-dasharray=\"6 3\"",
    ));
    s.push_str(&arrow(&f, &goal, 0.04, "#e67e22"));
    s.push_str("</svg>\n");
    s
}

/// Writes the drawing to `path`.
pub fn write_svg(path: &Path, world: &World, report: Option<&PlanReport>) -> anyhow::Result<()> {
    std::fs::write(path, render(world, report))
        .with_context(|| format!("writing the map drawing to {}", path.display()))
}
