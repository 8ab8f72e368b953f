//! The map drawing of `ipmc plan --svg`, on the shared metric [`Canvas`]: workspace walls,
//! original obstacles (filled, labelled with their names) and their grown outlines
//! (dashed), the vehicle rectangle at a few poses along the path, the path itself (and,
//! when the fallback made it, the greedy attempt that stalled), and the start and goal
//! placements with heading arrows. After `--track`, the path the simulated vehicle actually
//! swam is drawn over the planned one with its body at a few instants, as in fig 7.6, and
//! the first collision (if any) is marked.

use std::path::Path;

use ipmc_plan::{PlanReport, Pose, TrackMode, World};

use super::track::TrackRun;

use crate::svg::{Canvas, Paint};

const GREY: &str = "#7f8c8d";
const GROWN: &str = "#c0392b";
const PATH: &str = "#1f618d";
const BODY: &str = "#3498db";
const GREEDY: &str = "#8e44ad";
const START: &str = "#1e8449";
const GOAL: &str = "#e67e22";
const ACTUAL: &str = "#c0392b";
const ACTUAL_BODY: &str = "#e74c3c";

fn body_center(pose: &Pose, length_m: f64) -> (f64, f64) {
    let c = pose.com() - pose.dir() * (0.5 * length_m);
    (c.x, c.y)
}

fn heading_arrow(canvas: &mut Canvas, pose: &Pose, color: &str) {
    let tip = pose.com() + pose.dir() * 0.04;
    canvas.arrow((pose.x_m, pose.y_m), (tip.x, tip.y), color, 2.0, 9.0);
}

/// The SVG document for `world` and, if given, the planned path and the tracked one.
pub fn render(world: &World, report: Option<&PlanReport>, track: Option<&TrackRun>) -> String {
    let ws = world.problem.workspace;
    let v = world.problem.vehicle;
    let title = match report {
        Some(r) => format!(
            "ipmc plan: {} ({:.3} m)",
            r.path.planner.name(),
            r.path.length_m()
        ),
        None => "ipmc plan: no path found".to_string(),
    };
    let title = match track {
        Some(t) => format!(
            "{title}; tracked in {} mode (fig 7.6)",
            match t.tracking.mode {
                TrackMode::Seed => "seed",
                TrackMode::Los => "line-of-sight",
            }
        ),
        None => title,
    };
    let mut c = Canvas::new(
        &title,
        (ws.min.x, ws.max.x),
        (ws.min.y, ws.max.y),
        1100.0,
        "m",
    );
    let walls = [
        (ws.min.x, ws.min.y),
        (ws.max.x, ws.min.y),
        (ws.max.x, ws.max.y),
        (ws.min.x, ws.max.y),
    ];
    c.polygon(&walls, &Paint::stroke("#333333", 2.0));
    let fb = world.free_box;
    let free = [
        (fb.min.x, fb.min.y),
        (fb.max.x, fb.min.y),
        (fb.max.x, fb.max.y),
        (fb.min.x, fb.max.y),
    ];
    c.polygon(&free, &Paint::stroke("#999999", 1.0).dashed());
    let grown = Paint::stroke(GROWN, 1.0).dashed();
    let solid = Paint::fill(GREY).with_stroke("#2c3e50", 1.2);
    for (o, orig) in world.obstacles.iter().zip(&world.problem.obstacles) {
        for part in &o.parts {
            let pts: Vec<(f64, f64)> = part.approx.iter().map(|p| (p.x, p.y)).collect();
            c.polygon(&pts, &grown);
        }
        let pts: Vec<(f64, f64)> = orig.vertices.iter().map(|p| (p.x, p.y)).collect();
        c.polygon(&pts, &solid);
        // The label sits at the vertex average, inside the obstacle for the usual shapes.
        let n = orig.vertices.len() as f64;
        let mid = orig
            .vertices
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p.x / n, y + p.y / n));
        let label = orig
            .name
            .clone()
            .unwrap_or_else(|| format!("#{}", orig.index));
        // Centre the 11 px text (about 6.6 px per character) on that point.
        let half_width_m = 3.3 * label.chars().count() as f64 / c.scale();
        c.text((mid.0 - half_width_m, mid.1), &label, 11.0, "#1b2631");
    }
    c.legend_entry("obstacle", &solid);
    c.legend_entry("grown by half the width (+ margin)", &grown);
    if let Some(g) = report.and_then(|r| r.greedy_attempt.as_ref()) {
        let pts: Vec<(f64, f64)> = g.samples.iter().map(|s| (s.pose.x_m, s.pose.y_m)).collect();
        let paint = Paint::stroke(GREEDY, 1.5).dashed();
        c.polyline(&pts, &paint);
        c.legend_entry("greedy attempt (stalled)", &paint);
    }
    if let Some(r) = report {
        let samples = &r.path.samples;
        let n = samples.len();
        let poses = 10usize.min(n);
        let body = Paint::fill(BODY)
            .with_opacity(0.25)
            .with_stroke("#2471a3", 1.0);
        for k in 0..poses {
            let idx = if poses > 1 {
                k * (n - 1) / (poses - 1)
            } else {
                0
            };
            let p = &samples[idx].pose;
            c.rotated_rect(
                body_center(p, v.length_m),
                v.length_m,
                v.width_m,
                p.heading_rad,
                &body,
            );
        }
        let pts: Vec<(f64, f64)> = samples.iter().map(|s| (s.pose.x_m, s.pose.y_m)).collect();
        let path = Paint::stroke(PATH, 2.0);
        c.polyline(&pts, &path);
        c.legend_entry("path of the centre of mass", &path);
        c.legend_entry("vehicle rectangle R x w", &body);
    }
    if let Some(t) = track {
        draw_track(&mut c, t, v.length_m, v.width_m);
    }
    let start = world.problem.start;
    let goal = world.problem.goal;
    let start_paint = Paint::fill(START)
        .with_opacity(0.35)
        .with_stroke(START, 1.5);
    c.rotated_rect(
        body_center(&start, v.length_m),
        v.length_m,
        v.width_m,
        start.heading_rad,
        &start_paint,
    );
    heading_arrow(&mut c, &start, START);
    let goal_paint = Paint::stroke(GOAL, 2.0).dashed();
    c.rotated_rect(
        body_center(&goal, v.length_m),
        v.length_m,
        v.width_m,
        goal.heading_rad,
        &goal_paint,
    );
    heading_arrow(&mut c, &goal, GOAL);
    c.legend_entry("start", &start_paint);
    c.legend_entry("goal", &goal_paint);
    c.to_svg()
}

/// The actual path of a tracking run, its body at a few instants and the first collision.
fn draw_track(c: &mut Canvas, t: &TrackRun, length_m: f64, width_m: f64) {
    let n = t.rows.len();
    if n == 0 {
        return;
    }
    let body = Paint::stroke(ACTUAL_BODY, 1.0).dashed();
    let poses = 8usize.min(n);
    for k in 0..poses {
        let idx = if poses > 1 {
            k * (n - 1) / (poses - 1)
        } else {
            0
        };
        let r = &t.rows[idx];
        let p = Pose::new(r.x_m, r.y_m, r.heading_rad);
        c.rotated_rect(
            body_center(&p, length_m),
            length_m,
            width_m,
            p.heading_rad,
            &body,
        );
    }
    let pts: Vec<(f64, f64)> = t.rows.iter().map(|r| (r.x_m, r.y_m)).collect();
    let path = Paint::stroke(ACTUAL, 1.6);
    c.polyline(&pts, &path);
    c.legend_entry(
        &format!(
            "actual path (max cross-track {:.1} mm)",
            t.max_cross_track_m * 1e3
        ),
        &path,
    );
    c.legend_entry("actual body", &body);
    if let Some((tc, _)) = &t.clearance.first_collision {
        if let Some(r) = t.rows.iter().find(|r| r.t_s >= *tc) {
            let mark = Paint::stroke(ACTUAL, 2.5);
            c.circle((r.x_m, r.y_m), 0.012, &mark);
            c.legend_entry(&format!("first collision, t = {tc:.1} s"), &mark);
        }
    }
}

/// Writes the drawing to `path`.
pub fn write_svg(
    path: &Path,
    world: &World,
    report: Option<&PlanReport>,
    track: Option<&TrackRun>,
) -> anyhow::Result<()> {
    crate::svg::save_svg(path, &render(world, report, track))?;
    Ok(())
}
