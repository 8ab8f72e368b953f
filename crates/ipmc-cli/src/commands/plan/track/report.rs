//! The tracking report of `ipmc plan --track` (ch 7.3): cross-track deviation from the
//! planned path, final errors to the goal, the controller's RMS errors, effort and
//! saturation (`ipmc_control::metrics`), a stall diagnosis, and the clearance of the
//! actual path from the original obstacles.

use ipmc_control::closed_loop::ClosedLoopRecord;
use ipmc_plan::{wrap_angle, TrackMode, World};

use super::{ReplanEvent, TrackRun};

/// Prints the tracking report: cross-track deviation, final errors, the controller's
/// metrics and the clearance of the actual path (a collision is a warning, not an error).
pub fn print_report(run: &TrackRun, world: &World) {
    let goal = world.problem.goal;
    let (fx, fy) = run.final_xy_m;
    let pos_err = ((fx - goal.x_m).powi(2) + (fy - goal.y_m).powi(2)).sqrt();
    let head_err = wrap_angle(run.final_heading_rad - goal.heading_rad);
    println!(
        "tracking:      {} on {}, controller {}",
        run.tracking.mode.name(),
        run.scenario,
        run.controller
    );
    if run.tracking.mode == TrackMode::Los {
        println!(
            "               line-of-sight look-ahead {:.3} m ({:.3} m at the goal, blended over the last {:.3} m), along-track gain {} 1/s",
            run.tracking.lookahead_m,
            run.tracking.goal_lookahead_m,
            run.tracking.goal_zone_m,
            run.tracking.along_track_gain_per_s
        );
    }
    println!(
        "               {:.1} s simulated in {:.1} s{}",
        run.t_end_s,
        run.wall.as_secs_f64(),
        if run.interrupted {
            " (stopped by Ctrl-C: the results below cover the part computed)"
        } else {
            ""
        }
    );
    if let Some(c) = &run.camera {
        println!("camera:        {c} (the loop sees only the delivered frames)");
    }
    println!(
        "cross-track:   max {:.2} mm at t = {:.1} s, RMS {:.2} mm (distance of the head's centre of mass from the planned path)",
        run.max_cross_track_m * 1e3,
        run.max_cross_track_t_s,
        run.rms_cross_track_m * 1e3
    );
    println!(
        "final pose:    ({:.4}, {:.4}) m, {:.2} deg (mean over the last stroke); to the goal {:.4} m, {:+.2} deg",
        fx,
        fy,
        run.final_heading_rad.to_degrees(),
        pos_err,
        head_err.to_degrees()
    );
    let within = pos_err <= 0.02 && head_err.abs() <= 10f64.to_radians();
    match run.arrived_t_s {
        Some(t) => println!(
            "goal:          reached the goal line at t = {t:.1} s; {} (2 cm and 10 deg)",
            if within { "within" } else { "OUTSIDE" }
        ),
        None if run.tracking.mode == TrackMode::Los => println!(
            "goal:          NOT reached: got {:.3} of {:.3} m along the path by t = {:.1} s, {:.4} m from the goal{}",
            run.progress_m,
            run.path_length_m,
            run.t_end_s,
            pos_err,
            if run.max_cross_track_m > 0.05 { ", having left the path" } else { ", too slow for the time given (--track-duration)" }
        ),
        None => {}
    }
    if let Some(events) = &run.replans {
        print_replans(events, run.tracking.replan_cross_track_m);
    }
    let m = ipmc_control::metrics::compute(&run.record);
    println!(
        "controller:    {} steps; the references vary continuously, so per-step rise and settling times do not apply",
        run.record.samples.len()
    );
    for (ch, scale, unit) in [
        (&m.speed, 1e3, "mm/s"),
        (&m.heading, 180.0 / std::f64::consts::PI, "deg"),
    ] {
        println!(
            "  {:<7} rms error {:.4} {unit}, effort rms {:.3} V, variation {:.2} V, saturated {:.2} s",
            ch.channel,
            ch.rms_error * scale,
            ch.effort_rms_v,
            ch.effort_variation_v,
            ch.saturation_time_s
        );
    }
    if let Some((t0, t1)) = first_stall(&run.record, STALL_MIN_S) {
        println!(
            "stall:         from t = {t0:.1} s to {t1:.1} s the bias sat at its limit with no amplitude left (|A| + |B| <= peak, bias first): the fin stopped beating and the vehicle coasted; a controller `amplitude_reserve_v` above 0 (the `pi` default is 1 V) keeps it beating"
        );
    }
    let c = &run.clearance;
    if c.min_body_m.is_finite() {
        println!(
            "clearance:     actual path: body {:.4} m from {} at t = {:.1} s (centre line {:.4} m), walls {:.4} m ({} poses checked with parry2d against the original obstacles)",
            c.min_body_m,
            c.nearest.as_ref().map_or("-".to_string(), |n| n.describe()),
            c.min_body_t_s,
            c.min_line_m,
            c.min_wall_m,
            c.poses
        );
    } else {
        println!(
            "clearance:     actual path: no obstacles; walls {:.4} m",
            c.min_wall_m
        );
    }
    if let Some((t, what)) = &c.first_collision {
        eprintln!(
            "warning: the actual path collides: the vehicle body touches {} at t = {t:.1} s ({} of {} poses in contact); {}",
            what.describe(),
            c.colliding_poses,
            c.poses,
            match run.tracking.mode {
                TrackMode::Seed => "try --track-mode los or a larger vehicle.safety_margin_m",
                TrackMode::Los => "a larger vehicle.safety_margin_m keeps the plan farther from it",
            }
        );
        println!(
            "collision:     yes, first at t = {t:.1} s with {}",
            what.describe()
        );
    } else {
        println!(
            "collision:     none: the actual path stays clear of the original obstacles and walls"
        );
    }
}

/// Shortest stall worth reporting, s.
const STALL_MIN_S: f64 = 2.0;

/// The first interval of at least `min_s` during which the bias was clipped and the
/// amplitude zero: the ch 5 limits give the bias priority, so a large heading error can
/// take all the voltage and stop the strokes, which also stops the turning that would
/// reduce the error. Returns its start and end times.
fn first_stall(record: &ClosedLoopRecord, min_s: f64) -> Option<(f64, f64)> {
    let mut start: Option<f64> = None;
    let mut last_t = f64::NAN;
    for s in &record.samples {
        let stalled = s.command.saturated.bias && s.command.amplitude_v.abs() < 1e-9;
        match (stalled, start) {
            (true, None) => start = Some(s.t_s),
            (false, Some(t0)) => {
                if last_t - t0 >= min_s {
                    return Some((t0, last_t));
                }
                start = None;
            }
            _ => {}
        }
        last_t = s.t_s;
    }
    start
        .filter(|t0| last_t - t0 >= min_s)
        .map(|t0| (t0, last_t))
}

/// The `--replan` line: how many replans, and each one's time, pose and outcome.
fn print_replans(events: &[ReplanEvent], threshold_m: f64) {
    let done = events.iter().filter(|e| e.outcome.is_ok()).count();
    println!(
        "replans:       {done} ({} tried; off the path by more than {:.1} mm)",
        events.len(),
        threshold_m * 1e3
    );
    const SHOWN: usize = 8;
    for e in events.iter().take(SHOWN) {
        let what = match &e.outcome {
            Ok(len) => format!("new path {len:.3} m"),
            Err(why) => format!("no new path: {why}; kept the old one"),
        };
        println!(
            "               t = {:.1} s at ({:.3}, {:.3}) m, {:.1} deg, {:+.1} mm off: {what}",
            e.t_s,
            e.from.x_m,
            e.from.y_m,
            e.from.heading_rad.to_degrees(),
            e.cross_track_m * 1e3
        );
    }
    if events.len() > SHOWN {
        let failed = events[SHOWN..]
            .iter()
            .filter(|e| e.outcome.is_err())
            .count();
        println!(
            "               ... {} more ({failed} of them without a new path)",
            events.len() - SHOWN
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_control::closed_loop::LoopSample;
    use ipmc_control::controller::{Saturation, Telemetry};
    use ipmc_control::{Command, Measurement, Reference};

    fn step(t_s: f64, amplitude_v: f64, bias_clipped: bool) -> LoopSample {
        LoopSample {
            t_s,
            reference: Reference::default(),
            measurement: Measurement::default(),
            command: Command {
                amplitude_v,
                bias_v: 5.0,
                frequency_hz: 2.0,
                saturated: Saturation {
                    amplitude: false,
                    bias: bias_clipped,
                },
                reference_clamped: false,
            },
            telemetry: Telemetry::default(),
        }
    }

    #[test]
    fn stalls_are_found_only_when_long_enough() {
        // 1 s of stall at 10-11 s (too short), then one from 20 s to the end at 25 s.
        let samples = (0..=250)
            .map(|k| {
                let t = f64::from(k) * 0.1;
                let stalled = (100..=110).contains(&k) || k >= 200;
                step(t, if stalled { 0.0 } else { 1.5 }, stalled)
            })
            .collect();
        let rec = ClosedLoopRecord {
            controller: "pi".into(),
            samples,
        };
        let (t0, t1) = first_stall(&rec, 2.0).unwrap();
        assert!(
            (t0 - 20.0).abs() < 1e-9 && (t1 - 25.0).abs() < 1e-9,
            "{t0} {t1}"
        );
        assert!(first_stall(&rec, 6.0).is_none());
        let (t0, _) = first_stall(&rec, 0.5).unwrap();
        assert!((t0 - 10.0).abs() < 1e-9, "{t0}");
    }
}
