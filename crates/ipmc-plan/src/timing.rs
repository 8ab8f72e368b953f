//! Time discretization of a path (ch 7.2): the path becomes reference position, heading
//! and speed samples over a time span (300 s in the seed's example). The speed is steady
//! for most of the path and ramps linearly from the slowest reachable speed at the start
//! and back to it at the end (fig 7.5(a)); every reference speed lies in the reachable
//! range (eq 5.3 is valid for 1.86e-3 to 10.6e-3 m/s).
//!
//! With ramps of duration t_r from v_min to the cruise speed v_c, the distance covered in
//! the span T is L = v_c (T - t_r) + v_min t_r, so v_c = (L - v_min t_r) / (T - t_r).
//!
//! These references are what a closed-loop tracking simulation feeds the ch 5 speed and
//! yaw controllers (eq 5.2, 5.4); the headings are unwrapped so they never jump by 2 pi.

use crate::error::PlanError;
use crate::geometry::unwrap_angles;
use crate::map::TimingConfig;
use crate::path::Path;

/// One reference sample (the CSV row `t_s, x_ref_m, y_ref_m, heading_ref_rad, speed_ref_mps`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Time from the start (s).
    pub t_s: f64,
    /// Reference centre-of-mass x (m).
    pub x_ref_m: f64,
    /// Reference centre-of-mass y (m).
    pub y_ref_m: f64,
    /// Reference heading (rad), continuous (not wrapped).
    pub heading_ref_rad: f64,
    /// Reference speed (m/s).
    pub speed_ref_mps: f64,
}

/// The speed profile chosen for a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    /// Time span (s).
    pub time_span_s: f64,
    /// Ramp duration (s).
    pub ramp_s: f64,
    /// Speed at the start and the end (m/s).
    pub end_speed_mps: f64,
    /// Steady cruise speed (m/s).
    pub cruise_speed_mps: f64,
}

impl SpeedProfile {
    /// Speed (m/s) at time `t` (s).
    pub fn speed_at(&self, t: f64) -> f64 {
        let (v0, vc, tr, tt) = (
            self.end_speed_mps,
            self.cruise_speed_mps,
            self.ramp_s,
            self.time_span_s,
        );
        if tr <= 0.0 {
            return vc;
        }
        if t < tr {
            v0 + (vc - v0) * t / tr
        } else if t > tt - tr {
            v0 + (vc - v0) * (tt - t) / tr
        } else {
            vc
        }
    }

    /// Distance (m) covered by time `t` (s).
    pub fn distance_at(&self, t: f64) -> f64 {
        let (v0, vc, tr, tt) = (
            self.end_speed_mps,
            self.cruise_speed_mps,
            self.ramp_s,
            self.time_span_s,
        );
        let t = t.clamp(0.0, tt);
        if tr <= 0.0 {
            return vc * t;
        }
        let ramp = |t: f64| v0 * t + (vc - v0) * t * t / (2.0 * tr);
        if t <= tr {
            ramp(t)
        } else if t <= tt - tr {
            ramp(tr) + vc * (t - tr)
        } else {
            let total = ramp(tr) + vc * (tt - 2.0 * tr) + ramp(tr);
            total - ramp(tt - t)
        }
    }
}

/// Chooses the speed profile for a path of `length_m` under `timing`.
pub fn speed_profile(length_m: f64, timing: &TimingConfig) -> Result<SpeedProfile, PlanError> {
    let tt = timing.time_span_s;
    let tr = timing.ramp_duration_s();
    let (vmin, vmax) = (timing.speed_min_mps, timing.speed_max_mps);
    if !(tt.is_finite() && tt > 0.0) {
        return Err(PlanError::Timing {
            problem: format!("time span {tt} s is not a positive number"),
            fix: "use --time-span-s with a positive value (the seed's example uses 300)".into(),
        });
    }
    if !(0.0..=0.5 * tt).contains(&tr) {
        return Err(PlanError::Timing {
            problem: format!("ramp of {tr} s does not fit twice into the {tt} s span"),
            fix: "shorten timing.ramp_s or lengthen the span".into(),
        });
    }
    let vc = (length_m - vmin * tr) / (tt - tr);
    if vc > vmax * (1.0 + 1e-12) {
        let t_min = (length_m - vmin * tr) / vmax + tr;
        return Err(PlanError::Timing {
            problem: format!(
                "covering {length_m:.3} m in {tt} s needs a cruise speed of {:.2} mm/s, above the fastest reachable {:.2} mm/s",
                vc * 1e3,
                vmax * 1e3
            ),
            fix: format!("use a time span of at least {:.0} s (or raise timing.speed_max_mps)", t_min.ceil()),
        });
    }
    if vc < vmin * (1.0 - 1e-12) {
        let t_max = length_m / vmin;
        return Err(PlanError::Timing {
            problem: format!(
                "covering {length_m:.3} m in {tt} s needs a cruise speed of {:.2} mm/s, below the slowest reachable {:.2} mm/s",
                vc * 1e3,
                vmin * 1e3
            ),
            fix: format!("use a time span of at most {:.0} s (or lower timing.speed_min_mps)", t_max.floor()),
        });
    }
    Ok(SpeedProfile {
        time_span_s: tt,
        ramp_s: tr,
        end_speed_mps: vmin,
        cruise_speed_mps: vc,
    })
}

/// Discretizes `path` in time: reference samples every `timing.sample_period_s` from 0 to
/// the time span (the last sample exactly at the span, on the path's end).
pub fn discretize(path: &Path, timing: &TimingConfig) -> Result<Vec<Reference>, PlanError> {
    let length = path.length_m();
    if path.samples.len() < 2 || length <= 0.0 {
        return Err(PlanError::Timing {
            problem: "the path has zero length (the start already is the goal)".into(),
            fix: "move the goal away from the start".into(),
        });
    }
    let profile = speed_profile(length, timing)?;
    let headings = unwrap_angles(
        &path
            .samples
            .iter()
            .map(|s| s.pose.heading_rad)
            .collect::<Vec<_>>(),
    );
    let n = (profile.time_span_s / timing.sample_period_s).ceil() as usize;
    let mut out = Vec::with_capacity(n + 1);
    let mut k = 0usize;
    for i in 0..=n {
        let t = (i as f64 * timing.sample_period_s).min(profile.time_span_s);
        let s = profile.distance_at(t).min(length);
        while k + 2 < path.samples.len() && path.samples[k + 1].s_m < s {
            k += 1;
        }
        let (a, b) = (&path.samples[k], &path.samples[k + 1]);
        let f = ((s - a.s_m) / (b.s_m - a.s_m)).clamp(0.0, 1.0);
        out.push(Reference {
            t_s: t,
            x_ref_m: a.pose.x_m + f * (b.pose.x_m - a.pose.x_m),
            y_ref_m: a.pose.y_m + f * (b.pose.y_m - a.pose.y_m),
            heading_ref_rad: headings[k] + f * (headings[k + 1] - headings[k]),
            speed_ref_mps: profile.speed_at(t),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_covers_the_length_exactly() {
        let timing = TimingConfig::default();
        let p = speed_profile(1.35, &timing).unwrap();
        assert!((p.distance_at(300.0) - 1.35).abs() < 1e-12);
        // Cruise (L - vmin tr) / (T - tr) with tr = 30 s.
        let vc = (1.35 - 1.86e-3 * 30.0) / 270.0;
        assert!((p.cruise_speed_mps - vc).abs() < 1e-15);
        // Continuous at the ramp ends.
        assert!((p.speed_at(30.0 - 1e-9) - p.speed_at(30.0 + 1e-9)).abs() < 1e-9);
    }

    #[test]
    fn too_short_a_span_names_the_minimum() {
        let timing = TimingConfig {
            time_span_s: 60.0,
            ..TimingConfig::default()
        };
        let e = speed_profile(1.35, &timing).unwrap_err().to_string();
        assert!(e.contains("at least"), "{e}");
        let timing = TimingConfig {
            time_span_s: 3000.0,
            ..TimingConfig::default()
        };
        let e = speed_profile(1.35, &timing).unwrap_err().to_string();
        assert!(e.contains("at most"), "{e}");
    }
}
