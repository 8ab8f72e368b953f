//! End-of-run numbers a researcher reads first: the steady mean speed (the seed's maps of
//! fig 5.2 and eq 5.3 use it), heading rate (fig 4.26, 5.5), tip amplitude, speed ripple
//! (fig 5.3), wall time and real-time factor.

use std::time::Duration;

use crate::dynamics::Sample;
use crate::solver::SolverStats;

/// Steady-state numbers over the last whole drive periods of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Length of the averaging window at the end of the run, s.
    pub window_s: f64,
    /// Time average of the speed `v_h` (eq 5.1) over the window, m/s.
    pub mean_speed_mps: f64,
    /// Distance between the centre of mass at the window's start and end over the window's
    /// length, m/s: the forward progress, without the sway that `v_h` also counts.
    pub net_speed_mps: f64,
    /// The same progress projected on the mean heading over the window, m/s: positive
    /// when the vehicle swims head first, negative when it goes tail first (a fin that
    /// drags, docs/model.md "Thrust of a resistive fin"), which `net_speed_mps` hides.
    pub surge_speed_mps: f64,
    /// Half the peak-to-peak speed over the window, m/s (the ripple of fig 5.3).
    pub speed_ripple_mps: f64,
    /// Mean yaw rate over the window, rad/s.
    pub heading_rate_rad_s: f64,
    /// Heading at the end, rad.
    pub final_heading_rad: f64,
    /// Half the peak-to-peak lateral tip excursion in the head's frame, m.
    pub tip_amplitude_m: f64,
    /// Distance travelled by the head's centre of mass from start to end, m.
    pub displacement_m: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Accepted integrator steps.
    pub steps: usize,
}

impl Summary {
    /// Computes the summary from samples on a uniform grid.
    pub fn from_samples(
        samples: &[Sample],
        frequency_hz: f64,
        wall: Duration,
        stats: &SolverStats,
    ) -> Self {
        let duration_s = samples.last().map(|s| s.t_s).unwrap_or(0.0);
        let period = 1.0 / frequency_hz.max(1e-6);
        // The last fifth of the run, at least one period, rounded to whole periods.
        let periods = ((0.2 * duration_s / period).floor()).max(1.0);
        let window_s = (periods * period).min(duration_s);
        let start = duration_s - window_s;
        let win: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= start - 1e-9).collect();
        let mean = |f: &dyn Fn(&Sample) -> f64| -> f64 {
            if win.is_empty() {
                0.0
            } else {
                win.iter().map(|s| f(s)).sum::<f64>() / win.len() as f64
            }
        };
        let half_range = |f: &dyn Fn(&Sample) -> f64| -> f64 {
            let (lo, hi) = win
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                    (lo.min(f(s)), hi.max(f(s)))
                });
            if lo.is_finite() {
                0.5 * (hi - lo)
            } else {
                0.0
            }
        };
        let heading_rate_rad_s = match (win.first(), win.last()) {
            (Some(a), Some(b)) if b.t_s > a.t_s => {
                (b.heading_rad - a.heading_rad) / (b.t_s - a.t_s)
            }
            _ => 0.0,
        };
        let net_speed_mps = match (win.first(), win.last()) {
            (Some(a), Some(b)) if b.t_s > a.t_s => {
                ((b.x_m - a.x_m).powi(2) + (b.y_m - a.y_m).powi(2)).sqrt() / (b.t_s - a.t_s)
            }
            _ => 0.0,
        };
        let surge_speed_mps = match (win.first(), win.last()) {
            (Some(a), Some(b)) if b.t_s > a.t_s => {
                let (c, sn) = win.iter().fold((0.0, 0.0), |(c, sn), s| {
                    (c + s.heading_rad.cos(), sn + s.heading_rad.sin())
                });
                let norm = c.hypot(sn).max(1e-300);
                ((b.x_m - a.x_m) * c + (b.y_m - a.y_m) * sn) / norm / (b.t_s - a.t_s)
            }
            _ => 0.0,
        };
        let displacement_m = match (samples.first(), samples.last()) {
            (Some(a), Some(b)) => ((b.x_m - a.x_m).powi(2) + (b.y_m - a.y_m).powi(2)).sqrt(),
            _ => 0.0,
        };
        let wall_s = wall.as_secs_f64();
        Self {
            window_s,
            mean_speed_mps: mean(&|s| s.speed_mps),
            net_speed_mps,
            surge_speed_mps,
            speed_ripple_mps: half_range(&|s| s.speed_mps),
            heading_rate_rad_s,
            final_heading_rad: samples.last().map(|s| s.heading_rad).unwrap_or(0.0),
            tip_amplitude_m: half_range(&|s| s.tip_body.y),
            displacement_m,
            duration_s,
            wall_s,
            real_time_factor: if wall_s > 0.0 {
                duration_s / wall_s
            } else {
                f64::INFINITY
            },
            steps: stats.steps,
        }
    }
}
