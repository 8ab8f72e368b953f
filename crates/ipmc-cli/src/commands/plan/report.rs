//! What `ipmc plan` prints and writes: the speed schedule, the report with its clearances,
//! the planning benchmark, the path CSV and the YAML error with its location.

use super::*;

pub(super) fn print_schedule(s: &SpeedSchedule) {
    println!(
        "speeds:        cruise {:.2} mm/s, slowest {:.2} mm/s inside the envelope; heading held up to {:.1} deg from the bias-free heading; {:.1} s",
        s.cruise_mps * 1e3,
        s.slowest_mps() * 1e3,
        s.max_offset_rad().to_degrees(),
        s.duration_s()
    );
    if let Some(why) = &s.stretched {
        println!("               longer than the span: {why}");
    }
}

/// Turns a library error into one that names the map file, line and field.
pub(super) fn located(file: &YamlFile<MapConfig>, e: PlanError) -> anyhow::Error {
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

pub(super) fn print_report(map_path: &Path, map: &MapConfig, world: &World, r: &PlanReport) {
    let v = world.problem.vehicle;
    println!("map:           {}", map_path.display());
    if let Some(d) = &map.description {
        println!("               {d}");
    }
    println!(
        "vehicle:       {:.3} m x {:.3} m + {:.1} mm margin, min turning radius {:.3} m{} (heading search +/-{:.2} deg per {:.3} m step)",
        v.length_m,
        v.width_m,
        v.safety_margin_m * 1e3,
        v.min_turn_radius_m,
        match (&world.problem.turn_limits, map.vehicle.min_turn_radius_m) {
            (Some(_), Some(_)) => " (map's floor; the envelope allows as tight or tighter)",
            (Some(_), None) => " (envelope at the mean speed)",
            (None, _) => " (map, no envelope)",
        },
        map.planner.search_half_angle_rad(v.min_turn_radius_m).to_degrees(),
        map.planner.step_m
    );
    if let Some(h) = world.head_lead() {
        let kmax = v.max_curvature_per_m();
        println!(
            "body yaw:      swept from the path's tangent to the head's lead into turns, v x lag x curvature + steady slip = {:.1} deg at 1/R_min, {:.1} deg at half of it, decaying over {:.0} mm after a turn, +/-{:.1} deg stroke wobble (envelope)",
            h.lead_for(kmax).to_degrees(),
            h.lead_for(0.5 * kmax).to_degrees(),
            h.decay_m * 1e3,
            h.wobble_rad.to_degrees()
        );
        if h.limit_lead_rad > 0.0 {
            println!(
                "               and, while a course offset is held, the head's lead at the bias limit: {:.1} deg (the largest established lead minus the {:.1} deg steady hold), in proportion to the offset up to that hold",
                h.limit_lead_rad.to_degrees(),
                h.limit_offset_rad.to_degrees()
            );
        }
    }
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

pub(super) fn bench(world: &World, map: &MapConfig, runs: usize) -> anyhow::Result<()> {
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

pub(super) fn write_csv(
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
