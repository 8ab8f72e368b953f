//! The speed along a planned path, inside the vehicle's envelope (ch 7.2 with the turn
//! limits of [`TurnLimits`]): cruise where the path is easy, slower where it turns sharply
//! or holds a heading far from where the bias-free heading has crept to, ramps at both
//! ends, and the whole path covered in the map's time span when the limits allow it.
//!
//! The bias-free heading `psi_n` follows the planned heading `psi` as a first-order lag,
//! `d psi_n / dt = (psi - psi_n) / T_c(v)`, with the envelope's catch-up time constant
//! `T_c = lead / creep` at the planned speed; the offset `psi - psi_n` is what the bias
//! has to hold, so it must stay within the usable lead at that speed. Speeds and times
//! depend on each other, so the schedule is iterated (the offset only grows when the speed
//! drops, because `T_c` grows, so a few rounds settle it). With the hold rule of
//! [`crate::HoldConfig`] an offset beyond the steady hold may only be held for a while:
//! the lead it needs grows with the time it has been held, so a long hold slows the
//! schedule to where a bias buys more, or is refused with how long it was held. The final
//! speeds and offsets are checked once more against both limits.

use crate::error::PlanError;
use crate::geometry::unwrap_angles;
use crate::map::{TimingConfig, TurnLimits};
use crate::path::Path;
use crate::timing::Reference;

/// Half-width of the window over which the path's curvature is taken at its largest, m:
/// the vehicle swims about this far while its course settles after a bias step.
const CURVATURE_WINDOW_M: f64 = 0.010;

/// A speed for every path sample, and when the vehicle gets there.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSchedule {
    /// Arc length of each path sample, m.
    pub s_m: Vec<f64>,
    /// Planned speed there, m/s.
    pub speed_mps: Vec<f64>,
    /// Planned time of arrival there, s.
    pub t_s: Vec<f64>,
    /// Unwrapped planned heading there, rad.
    pub heading_rad: Vec<f64>,
    /// Offset of the planned heading from the modelled bias-free heading, rad.
    pub offset_rad: Vec<f64>,
    /// Cruise speed, m/s.
    pub cruise_mps: f64,
    /// Why the schedule is longer than the map's time span, if it is.
    pub stretched: Option<String>,
}

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs.partition_point(|v| *v <= x);
    if k == 0 {
        return ys[0];
    }
    if k == xs.len() {
        return ys[ys.len() - 1];
    }
    let (x0, x1) = (xs[k - 1], xs[k]);
    let f = if x1 > x0 { (x - x0) / (x1 - x0) } else { 1.0 };
    ys[k - 1] + f * (ys[k] - ys[k - 1])
}

/// The planned heading's offset from the modelled bias-free heading along a schedule,
/// and how long it has been beyond the steady hold at each sample.
struct Offsets {
    /// Offset, rad.
    offset: Vec<f64>,
    /// Time the offset has been beyond the steady hold without a break, s.
    above_s: Vec<f64>,
    /// Sample where that stretch began.
    above_from: Vec<usize>,
}

impl Offsets {
    /// The bias-free heading `psi_n` follows the planned heading `psi` with the catch-up
    /// time constant at each speed.
    fn along(psi: &[f64], t: &[f64], v: &[f64], limits: &TurnLimits) -> Self {
        let n = psi.len();
        let steady = limits.hold.map(|h| h.steady_rad);
        let mut o = Offsets {
            offset: vec![0.0; n],
            above_s: vec![0.0; n],
            above_from: (0..n).collect(),
        };
        let mut psi_n = psi[0];
        for i in 1..n {
            let dt = t[i] - t[i - 1];
            let (_, tc) = limits.lead_at(v[i]);
            let a = if tc.is_finite() {
                (-dt / tc).exp()
            } else {
                1.0
            };
            psi_n = psi[i - 1] + (psi_n - psi[i - 1]) * a;
            o.offset[i] = psi[i] - psi_n;
            if steady.is_some_and(|h| o.offset[i].abs() > h && o.offset[i - 1].abs() > h) {
                o.above_s[i] = o.above_s[i - 1] + dt;
                o.above_from[i] = o.above_from[i - 1];
            }
        }
        o
    }
}

/// Why sample `i` cannot be flown: a turn tighter than the envelope, a held offset
/// beyond what a bias buys, or one held longer than the vehicle holds it.
fn refusal(
    path: &Path,
    s: &[f64],
    kappa: &[f64],
    off: &Offsets,
    i: usize,
    limits: &TurnLimits,
    speed_mps: Option<f64>,
) -> PlanError {
    let p = path.samples[i].pose;
    let (kmax, lmax) = limits.extremes();
    let o = off.offset[i].abs();
    let why = if kappa[i] > kmax {
        format!(
            "the path turns on a radius of {:.3} m, tighter than the {:.3} m the envelope allows even at the slowest speed",
            1.0 / kappa[i].max(1e-12),
            1.0 / kmax.max(1e-12)
        )
    } else if let Some(h) = limits.hold.filter(|h| o > h.steady_rad && o <= lmax) {
        let from = off.above_from[i];
        let at = speed_mps.map_or(String::new(), |v| format!(" at {:.2} mm/s", v * 1e3));
        format!(
            "the path holds the course {:.1} deg from where the bias-free heading has crept to for {:.0} s ({:.3} m{at}); this vehicle holds at most {:.1} deg for good (the course lead a bias buys at the {:.1} V amplitude left at the bias limit) and more only for a while: {:.1} deg for {:.1} s at most (the largest usable lead, {:.0} deg, decays toward {:.1} deg with a time constant of {:.1} s)",
            o.to_degrees(),
            off.above_s[i],
            s[i] - s[from],
            h.steady_rad.to_degrees(),
            h.amplitude_v,
            o.to_degrees(),
            h.time_allowed_s(o, lmax),
            lmax.to_degrees(),
            h.steady_rad.to_degrees(),
            h.settle_s
        )
    } else {
        format!(
            "the path holds the course {:.0} deg away from where the bias-free heading has crept to, more than the {:.0} deg the largest usable bias buys",
            o.to_degrees(),
            lmax.to_degrees()
        )
    };
    PlanError::NoPath {
        reason: format!(
            "infeasible for this vehicle at ({:.3}, {:.3}) m, {:.3} m along the path: {why}",
            p.x_m, p.y_m, s[i]
        ),
    }
}

impl SpeedSchedule {
    /// Total time, s.
    pub fn duration_s(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(0.0)
    }

    /// Path length, m.
    pub fn length_m(&self) -> f64 {
        self.s_m.last().copied().unwrap_or(0.0)
    }

    /// Planned speed at arc length `s`, m/s.
    pub fn speed_at_distance(&self, s_m: f64) -> f64 {
        interp(&self.s_m, &self.speed_mps, s_m)
    }

    /// Arc length planned to be reached at time `t`, m.
    pub fn distance_at(&self, t_s: f64) -> f64 {
        interp(&self.t_s, &self.s_m, t_s)
    }

    /// Slowest planned speed, m/s.
    pub fn slowest_mps(&self) -> f64 {
        self.speed_mps.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Largest heading offset from the bias-free heading, rad.
    pub fn max_offset_rad(&self) -> f64 {
        self.offset_rad.iter().map(|o| o.abs()).fold(0.0, f64::max)
    }

    /// The references every `period_s` from 0 to the end (ch 7.2's CSV).
    pub fn references(&self, path: &Path, period_s: f64) -> Vec<Reference> {
        let end = self.duration_s();
        let n = (end / period_s).ceil() as usize;
        let xs: Vec<f64> = path.samples.iter().map(|p| p.pose.x_m).collect();
        let ys: Vec<f64> = path.samples.iter().map(|p| p.pose.y_m).collect();
        (0..=n)
            .map(|i| {
                let t = (i as f64 * period_s).min(end);
                let s = self.distance_at(t);
                Reference {
                    t_s: t,
                    x_ref_m: interp(&self.s_m, &xs, s),
                    y_ref_m: interp(&self.s_m, &ys, s),
                    heading_ref_rad: interp(&self.s_m, &self.heading_rad, s),
                    speed_ref_mps: self.speed_at_distance(s),
                }
            })
            .collect()
    }

    /// Schedules `path` within `limits` (speeds also within `timing`'s range).
    pub fn new(path: &Path, timing: &TimingConfig, limits: &TurnLimits) -> Result<Self, PlanError> {
        let n = path.samples.len();
        let length = path.length_m();
        if n < 2 || length <= 0.0 {
            return Err(PlanError::Timing {
                problem: "the path has zero length (the start already is the goal)".into(),
                fix: "move the goal away from the start".into(),
            });
        }
        let s: Vec<f64> = path.samples.iter().map(|p| p.s_m).collect();
        let psi = unwrap_angles(
            &path
                .samples
                .iter()
                .map(|p| p.pose.heading_rad)
                .collect::<Vec<_>>(),
        );
        let v_lo = timing.speed_min_mps.max(limits.speed_min_mps);
        let v_hi = timing.speed_max_mps.min(limits.speed_max_mps);
        if v_hi < v_lo {
            return Err(PlanError::Timing {
                problem: format!(
                    "the map's speeds {:.2}-{:.2} mm/s and the vehicle's {:.2}-{:.2} mm/s do not overlap",
                    timing.speed_min_mps * 1e3,
                    timing.speed_max_mps * 1e3,
                    limits.speed_min_mps * 1e3,
                    limits.speed_max_mps * 1e3
                ),
                fix: "set timing.speed_min_mps / speed_max_mps inside the vehicle's range".into(),
            });
        }
        // Local curvature, taken at its largest over the settling window.
        let local: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let ds = s[b] - s[a];
                if ds > 0.0 {
                    (psi[b] - psi[a]).abs() / ds
                } else {
                    0.0
                }
            })
            .collect();
        let kappa: Vec<f64> = (0..n)
            .map(|i| {
                let lo = s.partition_point(|x| *x < s[i] - CURVATURE_WINDOW_M);
                let hi = s.partition_point(|x| *x <= s[i] + CURVATURE_WINDOW_M);
                local[lo..hi.max(lo + 1).min(n)]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max)
            })
            .collect();
        let tt = timing.time_span_s;
        let ramp = timing.ramp_duration_s();
        let mut off = Offsets {
            offset: vec![0.0; n],
            above_s: vec![0.0; n],
            above_from: (0..n).collect(),
        };
        let mut caps = vec![v_hi; n];
        let mut sched = None;
        for _round in 0..8 {
            for i in 0..n {
                let o = off.offset[i].abs();
                let needed = limits
                    .hold
                    .map_or(o, |h| h.lead_needed_rad(o, off.above_s[i]));
                caps[i] = match limits.speed_for(kappa[i], needed) {
                    Some(v) => v.clamp(v_lo, v_hi),
                    None => return Err(refusal(path, &s, &kappa, &off, i, limits, None)),
                };
            }
            let sc = Self::fit_span(&s, &caps, v_lo, v_hi, tt, ramp);
            let done =
                sched
                    .as_ref()
                    .is_some_and(|old: &(Vec<f64>, Vec<f64>, f64, Option<String>)| {
                        old.1.iter().zip(&sc.1).all(|(a, b)| (a - b).abs() <= 1e-9)
                    });
            off = Offsets::along(&psi, &sc.0, &sc.1, limits);
            sched = Some(sc);
            if done {
                break;
            }
        }
        // Verification: the offsets along the final times are within what the vehicle
        // holds at the final speeds (the rounds may stop before the speeds settle).
        {
            let (_, v, _, _) = sched.as_ref().expect("at least one round");
            for i in 0..n {
                let (lead, _) = limits.lead_at(v[i]);
                let o = off.offset[i].abs();
                let allowed = limits
                    .hold
                    .map_or(lead, |h| h.allowed_rad(lead, off.above_s[i]));
                if o > allowed + 1e-9 {
                    return Err(refusal(path, &s, &kappa, &off, i, limits, Some(v[i])));
                }
            }
        }
        let offset = off.offset;
        let (t, v, cruise, stretched) = sched.expect("at least one round");
        Ok(SpeedSchedule {
            s_m: s,
            speed_mps: v,
            t_s: t,
            heading_rad: psi,
            offset_rad: offset,
            cruise_mps: cruise,
            stretched,
        })
    }

    /// Speeds under the caps with acceleration-limited ramps from `v_lo` at both ends,
    /// the cruise chosen by bisection so the path takes `span_s` (or as short as the caps
    /// allow). Returns times, speeds, cruise, and the reason when longer than the span.
    fn fit_span(
        s: &[f64],
        caps: &[f64],
        v_lo: f64,
        v_hi: f64,
        span_s: f64,
        ramp_s: f64,
    ) -> (Vec<f64>, Vec<f64>, f64, Option<String>) {
        let length = s[s.len() - 1];
        let profile = |vc: f64| -> (Vec<f64>, Vec<f64>) {
            // The ramps of ch 7.2: v_lo to cruise in ramp_s, as an acceleration.
            let acc = if ramp_s > 0.0 {
                ((vc - v_lo) / ramp_s).max(1e-9)
            } else {
                f64::INFINITY
            };
            let n = s.len();
            let mut v: Vec<f64> = caps.iter().map(|c| c.min(vc)).collect();
            v[0] = v[0].min(v_lo);
            v[n - 1] = v[n - 1].min(v_lo);
            for i in 1..n {
                let lim = (v[i - 1].powi(2) + 2.0 * acc * (s[i] - s[i - 1])).sqrt();
                v[i] = v[i].min(lim);
            }
            for i in (0..n - 1).rev() {
                let lim = (v[i + 1].powi(2) + 2.0 * acc * (s[i + 1] - s[i])).sqrt();
                v[i] = v[i].min(lim);
            }
            let mut t = vec![0.0; n];
            for i in 1..n {
                t[i] = t[i - 1] + 2.0 * (s[i] - s[i - 1]) / (v[i] + v[i - 1]);
            }
            (t, v)
        };
        let fastest = profile(v_hi);
        if fastest.0[s.len() - 1] > span_s {
            let d = fastest.0[s.len() - 1];
            let why = format!(
                "{length:.3} m at up to {:.2} mm/s, slower where the envelope says so, takes {d:.0} s, longer than the {span_s:.0} s span",
                v_hi * 1e3
            );
            return (fastest.0, fastest.1, v_hi, Some(why));
        }
        let (mut lo, mut hi) = (v_lo, v_hi);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if profile(mid).0[s.len() - 1] > span_s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (mut t, v) = profile(hi);
        // The bisection leaves the end a few ulps short of the span; the span is the
        // user's number, so end exactly on it (a relative change of ~1e-15).
        let k = span_s / t[s.len() - 1];
        t.iter_mut().for_each(|x| *x *= k);
        (t, v, hi, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{HoldConfig, Pose, TurnLimitPoint, TurnLimitsConfig};
    use crate::path::{PathSample, PlannerKind};

    /// A path that turns to `offset_rad` within 10 mm and then holds it for `hold_m`.
    fn held_path(offset_rad: f64, hold_m: f64) -> Path {
        let ds = 0.005;
        let (mut x, mut y, mut h, mut s) = (0.0, 0.0, 0.0, 0.0);
        let mut samples = vec![PathSample {
            pose: Pose::new(x, y, h),
            s_m: 0.0,
        }];
        let n = ((0.02 + hold_m) / ds).ceil() as usize;
        for k in 1..=n {
            if k <= 2 {
                h += offset_rad / 2.0;
            }
            x += ds * h.cos();
            y += ds * h.sin();
            s += ds;
            samples.push(PathSample {
                pose: Pose::new(x, y, h),
                s_m: s,
            });
        }
        Path {
            samples,
            planner: PlannerKind::HybridAStar,
        }
    }

    fn limits(hold: bool) -> TurnLimits {
        TurnLimitsConfig {
            source: None,
            points: vec![TurnLimitPoint {
                speed_mps: 0.004,
                curvature_per_m: 200.0,
                lead_rad: 0.5,
                // No creep: the bias-free heading stays where the turn began.
                creep_rad_s: 0.0,
            }],
            straight_speed_range_mps: [0.001, 0.01],
            use_fraction: 1.0,
            lead_use_fraction: 1.0,
            head_lead: None,
            hold: hold.then_some(HoldConfig {
                steady_rad: 0.3,
                amplitude_v: 1.0,
                settle_s: 2.0,
            }),
        }
        .validate()
        .unwrap()
    }

    #[test]
    fn an_offset_beyond_the_steady_hold_is_refused_when_held_too_long() {
        let timing = TimingConfig::default();
        // 0.4 rad is within the 0.5 rad a bias buys: held for 0.2 m (50 s at 4 mm/s)
        // it passes without the hold rule and is refused with it, with how long.
        let long = held_path(0.4, 0.2);
        assert!(SpeedSchedule::new(&long, &timing, &limits(false)).is_ok());
        let err = SpeedSchedule::new(&long, &timing, &limits(true))
            .unwrap_err()
            .to_string();
        assert!(err.contains("holds at most 17.2 deg for good"), "{err}");
        assert!(err.contains("22.9 deg for 1.4 s at most"), "{err}");
        // Below the steady hold it may be held for good.
        assert!(SpeedSchedule::new(&held_path(0.25, 0.2), &timing, &limits(true)).is_ok());
    }
}
