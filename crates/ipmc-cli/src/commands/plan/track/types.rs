//! The data of a tracking run: the `--track-out` columns, the options, one output row and
//! the whole run's result (rows, controller steps, cross-track and clearance measures).

use std::path::PathBuf;
use std::time::Duration;

use ipmc_control::closed_loop::ClosedLoopRecord;
use ipmc_plan::{PathClearance, SpeedProfile, SpeedSchedule, TrackingConfig};

/// Columns of the `--track-out` CSV.
pub const TRACK_COLUMNS: [&str; 12] = [
    "t_s",
    "x_m",
    "y_m",
    "heading_rad",
    "speed_mps",
    "x_ref_m",
    "y_ref_m",
    "heading_ref_rad",
    "speed_ref_mps",
    "amplitude_v",
    "bias_v",
    "cross_track_m",
];

/// What a tracking run needs besides the world and the references.
#[derive(Debug, Clone)]
pub struct TrackOptions {
    /// Tracking mode and line-of-sight parameters.
    pub tracking: TrackingConfig,
    /// Simulated time, s.
    pub duration_s: f64,
    /// CSV output and its row rate (Hz).
    pub out: Option<PathBuf>,
    /// Row rate of the CSV and of the drawn actual path, Hz.
    pub rate_hz: f64,
    /// The map file, for CSV comments.
    pub map_path: PathBuf,
    /// The planned pace along the path (ch 7.2), without an envelope.
    pub profile: Option<SpeedProfile>,
    /// The speeds inside the vehicle's envelope, by arc length; `los` mode follows them by
    /// the vehicle's progress along the path instead of by time.
    pub schedule: Option<SpeedSchedule>,
    /// Reachable speed range (the map's timing), m/s.
    pub speed_range_mps: (f64, f64),
    /// Where the vehicle is placed (default the map's start pose).
    pub start: Option<ipmc_plan::Pose>,
    /// `--replan`: plan again from the actual pose when off the path.
    pub replan: Option<super::ReplanSetup>,
    /// `--track-camera`: the camera spec and its latency (s) in the loop.
    pub camera: Option<(ipmc_diagnose::measure::MeasureSpec, f64)>,
}

/// One output row (the columns of [`TRACK_COLUMNS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackRow {
    /// Time, s.
    pub t_s: f64,
    /// Head centre of mass, m.
    pub x_m: f64,
    /// Head centre of mass, m.
    pub y_m: f64,
    /// Head yaw `Phi_1`, rad.
    pub heading_rad: f64,
    /// Speed of the centre of mass `v_h` (eq 5.1, instantaneous), m/s.
    pub speed_mps: f64,
    /// Planned position at this time (ch 7.2 references), m.
    pub x_ref_m: f64,
    /// Planned position at this time, m.
    pub y_ref_m: f64,
    /// The heading reference the controller followed, rad.
    pub heading_ref_rad: f64,
    /// The speed reference, m/s.
    pub speed_ref_mps: f64,
    /// Commanded amplitude, V.
    pub amplitude_v: f64,
    /// Commanded bias, V.
    pub bias_v: f64,
    /// Signed distance from the planned path (positive to its left), m.
    pub cross_track_m: f64,
}

impl TrackRow {
    pub(super) fn values(&self) -> [f64; 12] {
        [
            self.t_s,
            self.x_m,
            self.y_m,
            self.heading_rad,
            self.speed_mps,
            self.x_ref_m,
            self.y_ref_m,
            self.heading_ref_rad,
            self.speed_ref_mps,
            self.amplitude_v,
            self.bias_v,
            self.cross_track_m,
        ]
    }
}

/// The result of a tracking run (complete, or cut short by Ctrl-C).
#[derive(Debug, Clone)]
pub struct TrackRun {
    /// Rows at the output rate.
    pub rows: Vec<TrackRow>,
    /// One row per controller step, with the reference actually followed.
    pub record: ClosedLoopRecord,
    /// The planned references at the controller's instants (time-indexed heading), for the
    /// plots of `los` mode.
    pub planned_heading: Vec<(f64, f64)>,
    /// Largest and RMS `|cross-track|` over every vehicle sample, m.
    pub max_cross_track_m: f64,
    /// RMS cross-track distance, m.
    pub rms_cross_track_m: f64,
    /// When the largest deviation occurred, s.
    pub max_cross_track_t_s: f64,
    /// Final position (mean over the last drive period), m.
    pub final_xy_m: (f64, f64),
    /// Final heading (mean over the last drive period), rad.
    pub final_heading_rad: f64,
    /// Simulated time reached, s.
    pub t_end_s: f64,
    /// Wall-clock time of the run.
    pub wall: Duration,
    /// Clearance of the actual path from the original obstacles.
    pub clearance: PathClearance,
    /// Whether Ctrl-C stopped the run.
    pub interrupted: bool,
    /// When the head crossed the goal line (`los` mode ends there), s.
    pub arrived_t_s: Option<f64>,
    /// Arc length of the last nearest path point, m (how far along the plan it got).
    pub progress_m: f64,
    /// Length of the path followed last (the last replan's, if any), m.
    pub path_length_m: f64,
    /// `--replan`: every replan tried (`None` without `--replan`).
    pub replans: Option<Vec<super::ReplanEvent>>,
    /// `--track-camera`: rate, latency and frame counts, for the report.
    pub camera: Option<String>,
    /// Controller kind, for reports.
    pub controller: String,
    /// Scenario name.
    pub scenario: String,
    /// Tracking settings used.
    pub tracking: TrackingConfig,
}
