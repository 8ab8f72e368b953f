//! The two adapters of the closed loop (seed ch 7.3): [`Guided`] wraps the controller
//! (the line-of-sight heading of `los` mode and the planned speed at the vehicle's
//! progress, and the step log), [`Stoppable`] wraps the simulated vehicle (progress bar,
//! Ctrl-C, the end at the goal line). They meet in [`Shared`].

use std::sync::{Arc, Mutex, MutexGuard};

use ipmc_control::closed_loop::{LoopSample, SimVehicle, Vehicle};
use ipmc_control::controller::Telemetry;
use ipmc_control::{Command, ControlError, Controller, Measurement, Reference};
use ipmc_model::Sample;
use ipmc_plan::{
    los_heading, PathTrack, PathTracker, Projection, SpeedProfile, SpeedSchedule, TrackMode,
    TrackingConfig,
};

use super::camera::LoopCamera;
use super::replan::Replanner;
use crate::progress::Progress;
use crate::shutdown;

/// The state shared by the controller adapter and the sample callback. The closed loop
/// borrows both at once, so they meet here rather than through references.
#[derive(Debug)]
pub(super) struct Shared {
    pub(super) tracker: PathTracker,
    /// The latest projection of the vehicle on the planned path.
    pub(super) latest: Option<ipmc_plan::Projection>,
    /// The reference in force (what the controller followed at its last step).
    pub(super) in_force: Reference,
    /// Every controller step.
    pub(super) steps: Vec<LoopSample>,
    /// When the head crossed the goal line (`los` mode ends the run there), s.
    pub(super) arrived_t_s: Option<f64>,
    /// The speeds by arc length inside the envelope (replaced by a replan).
    pub(super) schedule: Option<SpeedSchedule>,
    /// The head's pose averaged over the last stroke (x, y, heading), what a replan
    /// starts from.
    pub(super) mean_pose: (f64, f64, f64),
    /// `--track-camera`: the loop sees the camera's frames instead of the true pose.
    pub(super) camera: Option<LoopCamera>,
}

pub(super) fn lock(shared: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    // A panic elsewhere cannot leave the data half-written in a way that matters for a
    // report, so a poisoned lock is simply taken over.
    shared
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The controller adapter: line-of-sight heading in `los` mode, and the step log.
pub(super) struct Guided {
    pub(super) inner: Box<dyn Controller>,
    pub(super) shared: Arc<Mutex<Shared>>,
    pub(super) tracking: TrackingConfig,
    /// The planned pace: arc length reached at each time (no envelope).
    pub(super) profile: Option<SpeedProfile>,
    /// Reachable speed range, m/s.
    pub(super) speed_range_mps: (f64, f64),
    /// `--replan`: plans again from the actual pose when the vehicle is off the path.
    pub(super) replanner: Option<Replanner>,
}

impl Guided {
    /// The `los` references at a control instant, given the vehicle's projection on the path.
    fn los_reference(
        &self,
        schedule: Option<&SpeedSchedule>,
        length_m: f64,
        reference: &Reference,
        m: &Measurement,
        p: &Projection,
    ) -> Reference {
        let cfg = &self.tracking;
        let heading_ref_rad = los_heading(p, cfg.lookahead_at(p.s_m, length_m));
        if let Some(s) = schedule {
            // Path following: the speed planned where the vehicle is, not where the plan
            // says it should be by now, so a slow vehicle still slows for the tight parts.
            return Reference {
                speed_ref_mps: s.speed_at_distance(p.s_m),
                heading_ref_rad,
            };
        }
        let lag_m = self.profile.map_or(0.0, |pr| pr.distance_at(m.t_s)) - p.s_m;
        let (v_lo, v_hi) = self.speed_range_mps;
        Reference {
            speed_ref_mps: (reference.speed_ref_mps + cfg.along_track_gain_per_s * lag_m)
                .clamp(v_lo, v_hi),
            heading_ref_rad,
        }
    }
}

impl Controller for Guided {
    fn step(
        &mut self,
        reference: &Reference,
        measurement: &Measurement,
        dt_s: f64,
    ) -> Result<Command, ControlError> {
        let mut sh = lock(&self.shared);
        // With the camera in the loop the controller sees its frames: the latest heading and
        // the speed over the last second of frames (at rest until two have arrived).
        let seen = match sh.camera.as_ref() {
            Some(cam) => Measurement {
                t_s: measurement.t_s,
                speed_mps: cam.speed_mps().unwrap_or(0.0),
                heading_rad: cam.latest().map_or(sh.mean_pose.2, |f| f.heading_rad),
            },
            None => *measurement,
        };
        let measurement = &seen;
        if let (Some(rp), Some(p)) = (self.replanner.as_mut(), sh.latest) {
            if let Some((path, schedule)) = rp.check(measurement.t_s, &p, sh.mean_pose) {
                sh.tracker =
                    PathTracker::new(PathTrack::from_path(&path), self.tracking.search_window_m);
                let here = ipmc_plan::Vec2::new(sh.mean_pose.0, sh.mean_pose.1);
                sh.latest = sh.tracker.update(here);
                sh.schedule = Some(schedule);
            }
        }
        let r = match (self.tracking.mode, sh.latest) {
            (TrackMode::Los, Some(p)) => {
                let length_m = sh.tracker.track().length_m();
                self.los_reference(sh.schedule.as_ref(), length_m, reference, measurement, &p)
            }
            _ => *reference,
        };
        let command = self.inner.step(&r, measurement, dt_s)?;
        sh.in_force = r;
        sh.steps.push(LoopSample {
            t_s: measurement.t_s,
            reference: r,
            measurement: *measurement,
            command,
            telemetry: self.inner.telemetry(),
        });
        Ok(command)
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn prefers_averaged_heading(&self) -> bool {
        self.inner.prefers_averaged_heading()
    }

    fn telemetry(&self) -> Telemetry {
        self.inner.telemetry()
    }
}

/// The vehicle adapter: progress, Ctrl-C, and the end at the goal.
pub(super) struct Stoppable<'a> {
    pub(super) inner: SimVehicle,
    pub(super) progress: &'a Progress,
    pub(super) shared: Arc<Mutex<Shared>>,
}

/// The message the vehicle adapter stops the loop with.
pub(super) const STOPPED: &str = "stopped by Ctrl-C";
/// The message the vehicle adapter ends the loop with at the goal.
pub(super) const ARRIVED: &str = "arrived at the goal";

impl Vehicle for Stoppable<'_> {
    type Sample = Sample;

    fn t_s(&self) -> f64 {
        self.inner.t_s()
    }

    fn apply(&mut self, command: &Command) -> Result<(), ControlError> {
        self.inner.apply(command)
    }

    fn advance(
        &mut self,
        t_end_s: f64,
        rate_hz: f64,
        on_sample: &mut dyn FnMut(&Sample),
    ) -> Result<(), ControlError> {
        if shutdown::requested() {
            return Err(ControlError::Simulation {
                t_s: self.inner.t_s(),
                message: STOPPED.into(),
            });
        }
        if lock(&self.shared).arrived_t_s.is_some() {
            return Err(ControlError::Simulation {
                t_s: self.inner.t_s(),
                message: ARRIVED.into(),
            });
        }
        self.inner.advance(t_end_s, rate_hz, on_sample)?;
        self.progress.set_position(t_end_s.floor() as u64);
        Ok(())
    }

    fn observe(s: &Sample) -> (f64, f64, f64) {
        SimVehicle::observe(s)
    }
}
