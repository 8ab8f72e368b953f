//! `ipmc plan --track`: the planned path followed in closed loop by the nonlinear vehicle
//! (seed ch 7.3, fig 7.6-7.7).
//!
//! The ch 5 speed and yaw laws with the PI gains of ch 7 (or the scenario's own
//! `controller:`) follow the ch 7.2 references `speed_ref_mps(t)`, `heading_ref_rad(t)` on the
//! vehicle of ch 4 (eq 4.16, the tethered vehicle of Tables 4.1-4.3 by default), started at
//! the map's start pose. The run goes through `ipmc_control::closed_loop::run`, the same
//! loop `ipmc simulate` uses, with two adapters:
//!
//! - [`Guided`] wraps the controller. In `seed` mode it passes the time references on
//!   untouched, which is the seed's scheme: position is never fed back, so the actual path
//!   drifts. In `los` mode it replaces the heading reference by the line-of-sight heading
//!   toward the planned path, `gamma(s*) - atan(e / Delta)` (`ipmc_plan::los_heading`), from
//!   the latest vehicle position, and adds `along_track_gain_per_s * (s_plan(t) - s*)` to
//!   the speed reference (off by default). Either way it
//!   records every controller step with the reference the controller really followed, so
//!   the metrics survive a Ctrl-C.
//! - [`Stoppable`] wraps the simulated vehicle: it advances the progress bar and ends the
//!   run at the next control step after Ctrl-C.
//!
//! The printed report is in `report`, the fig 7.7 panels in `figure`.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::Context;
use ipmc_control::closed_loop::{self, ClosedLoopRecord, SimVehicle};
use ipmc_control::reference::ReferenceSchedule;
use ipmc_control::{ControlError, ControllerConfig};
use ipmc_model::{ModelKind, Sample};
use ipmc_plan::{actual_path_clearance, PathTrack, PathTracker, Pose, TrackMode, Vec2, World};

use crate::progress::Progress;
use crate::scenario::{self, Scenario};
use crate::table::TableWriter;

use adapters::{lock, Guided, Shared, Stoppable, ARRIVED, STOPPED};
use camera::LoopCamera;

mod adapters;
mod camera;
mod figure;
mod replan;
mod report;
mod types;

pub use figure::tracking_figure;
pub use replan::{ReplanEvent, ReplanSetup, Replanner};
pub use report::print_report;
pub use types::{TrackOptions, TrackRow, TrackRun, TRACK_COLUMNS};

/// Loads the scenario and checks it describes a vehicle.
pub fn load_scenario(path: Option<&Path>) -> anyhow::Result<Scenario> {
    let sc = scenario::load(path, &[])?;
    if sc.model.kind != ModelKind::Vehicle {
        anyhow::bail!(
            "{}: `--track` needs a free-swimming vehicle (`model.kind: vehicle`); a clamped strip cannot follow a path",
            sc.source
        );
    }
    Ok(sc)
}

/// The planned position at time `t_s`, interpolated in the reference samples.
fn planned_xy(refs: &[ipmc_plan::Reference], t_s: f64) -> (f64, f64) {
    let k = refs.partition_point(|r| r.t_s <= t_s);
    if k == 0 {
        return (refs[0].x_ref_m, refs[0].y_ref_m);
    }
    if k == refs.len() {
        let l = &refs[refs.len() - 1];
        return (l.x_ref_m, l.y_ref_m);
    }
    let (a, b) = (&refs[k - 1], &refs[k]);
    let w = if b.t_s > a.t_s {
        (t_s - a.t_s) / (b.t_s - a.t_s)
    } else {
        1.0
    };
    (
        a.x_ref_m + w * (b.x_ref_m - a.x_ref_m),
        a.y_ref_m + w * (b.y_ref_m - a.y_ref_m),
    )
}

/// Runs the closed loop on the planned path.
pub fn run_tracking(
    sc: &Scenario,
    world: &World,
    path: &ipmc_plan::Path,
    refs: &[ipmc_plan::Reference],
    opts: &TrackOptions,
) -> anyhow::Result<TrackRun> {
    // Without a `controller:` the ch 7 PI law; behind the camera's delay with softer
    // heading gains (`camera::camera_loop_pi`).
    let camera_gains = sc.file.controller.is_none() && opts.camera.is_some();
    let ctrl_cfg = match &sc.file.controller {
        Some(c) => c.clone(),
        None if camera_gains => ControllerConfig::Pi(camera::camera_loop_pi()),
        None => ControllerConfig::Pi(Default::default()),
    };
    let inner = sc.build_controller(&ctrl_cfg)?;
    if let Some(w) = sc.sampling_warning(&ctrl_cfg) {
        eprintln!("{w}");
    }
    let controller_name = inner.name().to_string();
    let schedule = ReferenceSchedule::from_samples(
        refs.iter()
            .map(|r| (r.t_s, r.speed_ref_mps, r.heading_ref_rad))
            .collect(),
        "planned references",
    )?;
    // The vehicle starts at rest at the map's start pose: the planner's pose is the head's
    // centre of mass and heading, which are the first three coordinates of eq 4.16's state.
    let effects = ipmc_model::effects::build_effects(
        &sc.file.effects,
        &ipmc_model::effects::BuildContext {
            model: &sc.model,
            horizon_s: opts.duration_s,
        },
    )?;
    let model = ipmc_model::VehicleModel::new(&sc.model, effects)
        .with_context(|| format!("building the vehicle of {}", sc.source))?;
    let start = opts.start.unwrap_or(world.problem.start);
    let mut y0 = model.rest_state();
    y0[0] = start.x_m;
    y0[1] = start.y_m;
    y0[2] = start.heading_rad;
    let limit_v = sc.file.input.limit_v();
    let rest = SimVehicle::rest_drive(limit_v);
    let sim = ipmc_model::sim::Simulator::from_state(model, &sc.file.solver, rest, 0.0, &y0)?;

    let shared = Arc::new(Mutex::new(Shared {
        tracker: PathTracker::new(PathTrack::from_path(path), opts.tracking.search_window_m),
        latest: None,
        in_force: schedule.at(0.0),
        steps: Vec::new(),
        arrived_t_s: None,
        schedule: opts.schedule.clone(),
        mean_pose: (start.x_m, start.y_m, start.heading_rad),
        camera: match &opts.camera {
            Some((spec, latency_s)) => Some(LoopCamera::new(spec.clone(), *latency_s)?),
            None => None,
        },
    }));
    let mut guided = Guided {
        inner,
        shared: shared.clone(),
        tracking: opts.tracking,
        profile: opts.profile,
        speed_range_mps: opts.speed_range_mps,
        replanner: opts.replan.clone().map(Replanner::new),
    };
    let progress = Progress::new(opts.duration_s.ceil() as u64, "tracking (s)");
    let mut vehicle = Stoppable {
        inner: SimVehicle::new(sim, limit_v),
        progress: &progress,
        shared: shared.clone(),
    };
    let goal = world.problem.goal;
    let ends_at_goal = opts.tracking.mode == TrackMode::Los;

    let comments = [
        format!(
            "ipmc plan {} --track {} (ipmc {})",
            opts.map_path.display(),
            sc.source,
            env!("CARGO_PKG_VERSION")
        ),
        format!(
            "controller: {controller_name}; tracking mode: {}; look-ahead {} m, along-track gain {} 1/s",
            opts.tracking.mode.name(),
            opts.tracking.lookahead_m,
            opts.tracking.along_track_gain_per_s
        ),
        "x_m, y_m, heading_rad, speed_mps: the simulated head (eq 4.16, 5.1); x_ref_m, y_ref_m: the planned position at t (ch 7.2)".to_string(),
        "heading_ref_rad: the heading reference the controller followed; cross_track_m: signed distance from the planned path, positive to its left".to_string(),
    ];
    let comment_refs: Vec<&str> = comments.iter().map(String::as_str).collect();
    let mut csv = match &opts.out {
        Some(p) => Some(
            TableWriter::create_with_comments(p, &comment_refs, &TRACK_COLUMNS)
                .with_context(|| format!("creating {}", p.display()))?,
        ),
        None => None,
    };

    let dt_out = 1.0 / opts.rate_hz;
    let mut next_out = 0.0;
    let mut rows = Vec::new();
    let mut write_err: Option<anyhow::Error> = None;
    let (mut sum_e2, mut n_e, mut max_e, mut max_e_t) = (0.0, 0usize, 0.0_f64, 0.0);
    // The last drive period of samples, for the final pose (the head wobbles with each
    // stroke; the mean over one period is the pose a camera averaging over it would give).
    let mut last_period: VecDeque<(f64, f64, f64, f64)> = VecDeque::new();
    let mut t_last = 0.0;
    let started = Instant::now();
    let result = closed_loop::run(
        &mut vehicle,
        &mut guided,
        &schedule,
        &sc.file.closed_loop,
        opts.duration_s,
        &mut |s: &Sample, _r, c| {
            let mut sh = lock(&shared);
            let here = Vec2::new(s.x_m, s.y_m);
            let p = match sh.camera.as_mut() {
                // The loop sees the latest delivered frame; the statistics stay true.
                Some(cam) => {
                    if cam.push(s.t_s, s.x_m, s.y_m, s.heading_rad) {
                        let f = cam.latest().expect("a frame was delivered");
                        sh.latest = sh.tracker.update(Vec2::new(f.x_m, f.y_m));
                        sh.mean_pose = (f.x_m, f.y_m, f.heading_rad);
                    }
                    let s0 = sh.tracker.s_m();
                    let w = opts.tracking.search_window_m;
                    sh.tracker.track().nearest(here, s0 - 0.25 * w, s0 + w)
                }
                None => {
                    let p = sh.tracker.update(here);
                    sh.latest = p;
                    p
                }
            };
            // The goal line: through the goal, across its heading. Path following ends when
            // the head crosses it near the goal (an operator stops the fin there).
            let to = Vec2::new(s.x_m, s.y_m) - goal.com();
            if ends_at_goal
                && sh.arrived_t_s.is_none()
                && to.length() < 0.05
                && to.dot(goal.dir()) >= 0.0
            {
                sh.arrived_t_s = Some(s.t_s);
            }
            let e = p.map_or(f64::NAN, |p| p.cross_track_m);
            sum_e2 += e * e;
            n_e += 1;
            if e.abs() > max_e {
                max_e = e.abs();
                max_e_t = s.t_s;
            }
            t_last = s.t_s;
            let period_s = 1.0 / c.frequency_hz.max(1e-6);
            last_period.push_back((s.t_s, s.x_m, s.y_m, s.heading_rad));
            while last_period
                .front()
                .is_some_and(|f| f.0 <= s.t_s - period_s + 1e-9)
            {
                last_period.pop_front();
            }
            if sh.camera.is_none() {
                let k = last_period.len() as f64;
                sh.mean_pose = last_period.iter().fold((0.0, 0.0, 0.0), |a, p| {
                    (a.0 + p.1 / k, a.1 + p.2 / k, a.2 + p.3 / k)
                });
            }
            if s.t_s + 1e-9 < next_out {
                return;
            }
            next_out += dt_out;
            let (x_ref_m, y_ref_m) = planned_xy(refs, s.t_s);
            let row = TrackRow {
                t_s: s.t_s,
                x_m: s.x_m,
                y_m: s.y_m,
                heading_rad: s.heading_rad,
                speed_mps: s.speed_mps,
                x_ref_m,
                y_ref_m,
                heading_ref_rad: sh.in_force.heading_ref_rad,
                speed_ref_mps: sh.in_force.speed_ref_mps,
                amplitude_v: c.amplitude_v,
                bias_v: c.bias_v,
                cross_track_m: e,
            };
            if let Some(w) = csv.as_mut() {
                if let Err(err) = w.write_row(&row.values()) {
                    write_err.get_or_insert(err.into());
                }
            }
            rows.push(row);
        },
    );
    progress.finish();
    let wall = started.elapsed();
    let csv_result = csv.map(|w| w.finish());
    let interrupted = match result {
        Ok(_) => false,
        Err(ControlError::Simulation { message, .. }) if message == ARRIVED => false,
        Err(ControlError::Simulation { message, .. }) if message == STOPPED => true,
        Err(e) => {
            // The rows so far were written (and flushed above) before reporting.
            return Err(anyhow::Error::new(e).context(format!(
                "tracking with {} failed; the rows up to t = {t_last:.3} s were written",
                sc.name()
            )));
        }
    };
    if let Some(e) = write_err {
        return Err(e);
    }
    if let Some(r) = csv_result {
        r?;
    }
    let steps = std::mem::take(&mut lock(&shared).steps);
    let arrived_t_s = lock(&shared).arrived_t_s;
    let progress_m = lock(&shared).latest.map_or(0.0, |p| p.s_m);
    let path_length_m = lock(&shared).tracker.track().length_m();
    let camera = lock(&shared).camera.as_ref().map(|c| {
        format!(
            "{} fps, {:.2} s latency: {} frames, {} lost{}",
            c.fps(),
            c.latency_s(),
            c.captured,
            c.lost,
            if camera_gains {
                format!(
                    "; the camera loop's heading gains {} V/rad, {} V/(rad s)",
                    camera::CAMERA_HEADING_GAIN_V_PER_RAD,
                    camera::CAMERA_HEADING_INTEGRAL_GAIN_V_PER_RAD_S
                )
            } else {
                String::new()
            }
        )
    });
    let replans = guided.replanner.take().map(|r| r.events);
    let planned_heading = steps
        .iter()
        .map(|s| (s.t_s, schedule.at(s.t_s).heading_ref_rad))
        .collect();
    let n = last_period.len().max(1) as f64;
    let fx = last_period.iter().map(|s| s.1).sum::<f64>() / n;
    let fy = last_period.iter().map(|s| s.2).sum::<f64>() / n;
    let fh = last_period.iter().map(|s| s.3).sum::<f64>() / n;
    let poses: Vec<(f64, Pose)> = rows
        .iter()
        .map(|r| (r.t_s, Pose::new(r.x_m, r.y_m, r.heading_rad)))
        .collect();
    let clearance = actual_path_clearance(world, &poses);
    Ok(TrackRun {
        rows,
        record: ClosedLoopRecord {
            controller: controller_name.clone(),
            samples: steps,
        },
        planned_heading,
        max_cross_track_m: max_e,
        rms_cross_track_m: (sum_e2 / n_e.max(1) as f64).sqrt(),
        max_cross_track_t_s: max_e_t,
        final_xy_m: (fx, fy),
        final_heading_rad: fh,
        t_end_s: t_last,
        wall,
        clearance,
        interrupted,
        arrived_t_s,
        progress_m,
        path_length_m,
        replans,
        camera,
        controller: controller_name,
        scenario: sc.name(),
        tracking: opts.tracking,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planned_position_interpolates_and_holds_at_the_ends() {
        let r = |t_s: f64, x: f64| ipmc_plan::Reference {
            t_s,
            x_ref_m: x,
            y_ref_m: 2.0 * x,
            heading_ref_rad: 0.0,
            speed_ref_mps: 0.005,
        };
        let refs = [r(0.0, 0.1), r(1.0, 0.2), r(2.0, 0.4)];
        assert_eq!(planned_xy(&refs, -1.0), (0.1, 0.2));
        let (x, y) = planned_xy(&refs, 1.5);
        assert!((x - 0.3).abs() < 1e-15 && (y - 0.6).abs() < 1e-15);
        assert_eq!(planned_xy(&refs, 5.0), (0.4, 0.8));
    }
}
