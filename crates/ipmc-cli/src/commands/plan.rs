//! `ipmc plan`: obstacle-avoiding path planning on a map (seed ch 7).
//!
//! Loads a map file, validates it (errors point at the file, line and field), plans with
//! the seed's greedy angular search (eq 7.1-7.6) and, when that stalls, with the hybrid-A*
//! fallback; every path is verified collision-free with parry2d before anything is
//! written. Prints length, clearance, planning time, the planner used and the final
//! errors; writes the ch 7.2 time references as CSV and a drawing of the map as SVG.
//!
//! Seam for later: `ipmc plan --track SCENARIO` will feed [`ipmc_plan::discretize`]'s
//! references to the ch 5 controller in `ipmc-control` and draw the tracked path too
//! (fig 7.6); the references it needs are exactly the CSV rows written here.

mod svg;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use ipmc_plan::{discretize, plan, MapConfig, PlanError, PlanReport, PlannerKind, World};

use crate::table::TableWriter;
use crate::yaml::{load_yaml_file, YamlFile};

/// Columns of the reference CSV (ch 7.2).
pub const CSV_COLUMNS: [&str; 5] = [
    "t_s",
    "x_ref_m",
    "y_ref_m",
    "heading_ref_rad",
    "speed_ref_mps",
];

/// Options of `ipmc plan`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc plan scenarios/maps/table-7-1.yaml
  ipmc plan scenarios/maps/table-7-1.yaml --out refs.csv --svg map.svg
  ipmc plan scenarios/maps/dead-end.yaml --svg dead-end.svg   # fallback
  ipmc plan scenarios/maps/obstacles-100.yaml --bench 20       # timing

Exit status: 0 with a verified path, 1 when no path exists (unreachable goal or search
budget exhausted), 2 for a bad map or option.")]
pub struct Args {
    /// Map file (YAML): workspace, obstacles, start, goal, vehicle; see scenarios/maps/.
    pub map: PathBuf,
    /// Write the time references (t_s, x_ref_m, y_ref_m, heading_ref_rad, speed_ref_mps) here.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Draw the workspace, obstacles (original and grown), vehicle poses and path here.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
    /// Time to cover the path (s); overrides timing.time_span_s of the map (default 300).
    #[arg(long, value_name = "SECONDS")]
    pub time_span_s: Option<f64>,
    /// Reference sample period (s); overrides timing.sample_period_s (default 0.5).
    #[arg(long, value_name = "SECONDS")]
    pub sample_period_s: Option<f64>,
    /// Plan this many times and print planning-time statistics (min, median, max).
    #[arg(long, value_name = "RUNS")]
    pub bench: Option<usize>,
}

/// Runs `ipmc plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let file: YamlFile<MapConfig> = load_yaml_file(&args.map)?;
    let mut map = file.value.clone();
    if let Some(t) = args.time_span_s {
        if !t.is_finite() || t <= 0.0 {
            anyhow::bail!("--time-span-s {t}: must be a positive number of seconds (the seed's example uses 300)");
        }
        map.timing.time_span_s = t;
    }
    if let Some(p) = args.sample_period_s {
        if !p.is_finite() || p <= 0.0 {
            anyhow::bail!(
                "--sample-period-s {p}: must be a positive number of seconds (default 0.5)"
            );
        }
        map.timing.sample_period_s = p;
    }
    if args.bench == Some(0) {
        anyhow::bail!("--bench 0: give the number of planning runs, at least 1");
    }
    let problem = map.to_problem().map_err(|e| located(&file, e))?;
    let world = World::new(problem, map.planner.edge_error_m).map_err(|e| located(&file, e))?;

    let report = match plan(&world, &map.planner) {
        Ok(r) => r,
        Err(PlanError::NoPath { reason }) => {
            eprintln!("{}: no path found: {reason}", args.map.display());
            if let Some(svg_path) = &args.svg {
                svg::write_svg(svg_path, &world, None)?;
                eprintln!("drew the map without a path: {}", svg_path.display());
            }
            return Ok(ExitCode::from(1));
        }
        Err(e) => return Err(e.into()),
    };

    let refs = discretize(&report.path, &map.timing).map_err(|e| located(&file, e))?;
    print_report(&args.map, &map, &world, &report);
    if let Some(runs) = args.bench {
        bench(&world, &map, runs)?;
    }
    let cruise = refs.iter().map(|r| r.speed_ref_mps).fold(0.0, f64::max);
    println!(
        "references:    {} samples over {} s, cruise {:.2} mm/s (reachable {:.2} to {:.2} mm/s)",
        refs.len(),
        map.timing.time_span_s,
        cruise * 1e3,
        map.timing.speed_min_mps * 1e3,
        map.timing.speed_max_mps * 1e3
    );
    if let Some(out) = &args.out {
        write_csv(out, &args.map, &report, &refs)?;
        println!("csv:           {}", out.display());
    }
    if let Some(svg_path) = &args.svg {
        svg::write_svg(svg_path, &world, Some(&report))?;
        println!("svg:           {}", svg_path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Turns a library error into one that names the map file, line and field.
fn located(file: &YamlFile<MapConfig>, e: PlanError) -> anyhow::Error {
    let (field, message, fix) = match &e {
        PlanError::Config {
            field,
            problem,
            fix,
        } => (field.clone(), problem.clone(), fix.clone()),
        PlanError::Obstacle {
            index,
            label,
            problem,
            fix,
        } => (
            format!("obstacles[{index}]"),
            format!("obstacle {label} {problem}"),
            fix.clone(),
        ),
        PlanError::Pose { which, .. } => {
            let text = e.to_string();
            let (msg, fix) = text.rsplit_once("; ").unwrap_or((&text, ""));
            (which.to_string(), msg.to_string(), fix.to_string())
        }
        PlanError::Timing { problem, fix } => ("timing".to_string(), problem.clone(), fix.clone()),
        _ => return e.into(),
    };
    file.field_error(&field, &message).with_hint(fix).into()
}

fn print_report(map_path: &Path, map: &MapConfig, world: &World, r: &PlanReport) {
    let v = world.problem.vehicle;
    println!("map:           {}", map_path.display());
    if let Some(d) = &map.description {
        println!("               {d}");
    }
    println!(
        "vehicle:       {:.3} m x {:.3} m, min turning radius {:.3} m (heading search +/-{:.2} deg per {:.3} m step)",
        v.length_m,
        v.width_m,
        v.min_turn_radius_m,
        map.planner.search_half_angle_rad(v.min_turn_radius_m).to_degrees(),
        map.planner.step_m
    );
    println!("planner:       {}", r.path.planner.name());
    if r.path.planner != PlannerKind::Greedy {
        if let Some(why) = &r.fallback_reason {
            println!("               fallback because {why}");
        }
    }
    println!(
        "path length:   {:.4} m ({} samples, max curvature {:.2} 1/m, limit {:.2} 1/m)",
        r.path.length_m(),
        r.path.samples.len(),
        r.max_curvature_per_m,
        v.max_curvature_per_m()
    );
    if r.clearance_m.is_finite() {
        println!(
            "clearance:     {:.4} m from the vehicle rectangle to the original obstacles, {:.4} m to the walls",
            r.clearance_m, r.wall_clearance_m
        );
    } else {
        println!(
            "clearance:     no obstacles; {:.4} m to the walls",
            r.wall_clearance_m
        );
    }
    let end = r.path.end();
    println!(
        "final pose:    ({:.4}, {:.4}) m, {:.2} deg; error {:.4} m, {:+.2} deg (tolerances {} m, {} deg)",
        end.x_m,
        end.y_m,
        end.heading_rad.to_degrees(),
        r.final_position_error_m,
        r.final_heading_error_rad.to_degrees(),
        map.planner.goal_tolerance_m,
        map.planner.goal_heading_tolerance_deg
    );
    println!(
        "planning time: {} (greedy {} steps; path verified collision-free with parry2d)",
        fmt_duration(r.planning_time),
        r.greedy_steps
    );
}

fn fmt_duration(d: Duration) -> String {
    format!("{:.2} ms", d.as_secs_f64() * 1e3)
}

fn bench(world: &World, map: &MapConfig, runs: usize) -> anyhow::Result<()> {
    let mut times = Vec::with_capacity(runs);
    let mut planner = None;
    for _ in 0..runs {
        let r = plan(world, &map.planner)?;
        times.push(r.planning_time);
        planner = Some(r.path.planner);
    }
    times.sort();
    println!(
        "bench:         {runs} runs: min {}, median {}, max {} ({})",
        fmt_duration(times[0]),
        fmt_duration(times[times.len() / 2]),
        fmt_duration(times[times.len() - 1]),
        planner.map_or("", |p| p.name())
    );
    Ok(())
}

fn write_csv(
    out: &Path,
    map_path: &Path,
    r: &PlanReport,
    refs: &[ipmc_plan::Reference],
) -> anyhow::Result<()> {
    let comments = [
        format!(
            "ipmc plan {} (ipmc {})",
            map_path.display(),
            env!("CARGO_PKG_VERSION")
        ),
        format!("planner: {}", r.path.planner.name()),
        format!(
            "path length {:.4} m, clearance {:.4} m, final error {:.4} m / {:.2} deg",
            r.path.length_m(),
            r.clearance_m,
            r.final_position_error_m,
            r.final_heading_error_rad.to_degrees()
        ),
        "heading_ref_rad is continuous (unwrapped); speeds stay within the map's reachable range"
            .to_string(),
    ];
    let comment_refs: Vec<&str> = comments.iter().map(String::as_str).collect();
    let mut w = TableWriter::create_with_comments(out, &comment_refs, &CSV_COLUMNS)
        .with_context(|| format!("writing the references to {}", out.display()))?;
    for x in refs {
        w.write_row(&[
            x.t_s,
            x.x_ref_m,
            x.y_ref_m,
            x.heading_ref_rad,
            x.speed_ref_mps,
        ])?;
    }
    w.finish()?;
    Ok(())
}
