//! Where the setpoints of `ipmc drive` come from: the scenario's input (open loop).
//!
//! Open loop, the scenario's `input:` is turned into a schedule of setpoints (amplitude, bias,
//! frequency), the quantities the vehicle protocol carries: `kind: sine` is one setpoint from
//! `start_s` on, `kind: step` is a bias with no amplitude, `kind: schedule` is its segments.
//! Chirps and sampled series have no amplitude/bias description and are refused with a hint.
//! Every setpoint is checked against the drive limits when the scenario is loaded, so a bad
//! scenario fails before the port is opened.
//!
//! The drive loop asks a [`SetpointSource`] with the latest pose, so a source that closes
//! the loop over the tracked pose fits in without changing the loop.

use anyhow::anyhow;
use ipmc_link::{DriveLimits, Setpoint};
use ipmc_model::InputConfig;

/// What the tracker says about the vehicle now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEstimate {
    /// Tracker time of the latest pose, s.
    pub t_s: f64,
    /// Speed from the positions, m/s.
    pub speed_mps: f64,
    /// Heading, rad.
    pub heading_rad: f64,
}

/// A source of setpoints over drive time (seconds since the vehicle answered).
pub trait SetpointSource {
    /// The setpoint at `t_s`, given the latest pose estimate if there is one.
    fn setpoint_at(&mut self, t_s: f64, pose: Option<&PoseEstimate>) -> anyhow::Result<Setpoint>;
    /// A short description for logs.
    fn describe(&self) -> String;
}

/// The scenario's input as a piecewise-constant schedule of setpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    /// `(start time, setpoint)` in increasing time; 0 V before the first.
    segments: Vec<(f64, Setpoint)>,
}

impl OpenLoop {
    /// Builds the schedule from a scenario's `input:`; `limits` are checked for every
    /// segment and errors name the field.
    pub fn from_input(input: &InputConfig, limits: &DriveLimits) -> anyhow::Result<Self> {
        let mut segments = vec![(0.0, Setpoint::OFF)];
        let (fields, limit_v): (Vec<(String, f64, Setpoint)>, f64) = match input {
            InputConfig::Sine {
                amplitude_v,
                bias_v,
                frequency_hz,
                start_s,
                limit_v,
            } => (
                vec![(
                    "input".to_string(),
                    *start_s,
                    Setpoint {
                        amplitude_v: *amplitude_v,
                        bias_v: *bias_v,
                        frequency_hz: *frequency_hz,
                    },
                )],
                *limit_v,
            ),
            InputConfig::Step {
                voltage_v,
                start_s,
                limit_v,
            } => (
                vec![(
                    "input".to_string(),
                    *start_s,
                    Setpoint {
                        amplitude_v: 0.0,
                        bias_v: *voltage_v,
                        frequency_hz: Setpoint::OFF.frequency_hz,
                    },
                )],
                *limit_v,
            ),
            InputConfig::Schedule { segments: segs, limit_v } => (
                segs.iter()
                    .enumerate()
                    .map(|(k, s)| {
                        (
                            format!("input.segments[{k}]"),
                            s.t_s,
                            Setpoint {
                                amplitude_v: s.amplitude_v,
                                bias_v: s.bias_v,
                                frequency_hz: s.frequency_hz,
                            },
                        )
                    })
                    .collect(),
                *limit_v,
            ),
            InputConfig::Chirp { .. } | InputConfig::Series { .. } => {
                return Err(anyhow!(
                    "input: `ipmc drive` sends amplitude, bias and frequency to the vehicle, so it can drive `kind: sine`, `kind: step` and `kind: schedule` inputs; a chirp or a sampled series has no such description (approximate it with a schedule of sine segments)"
                ))
            }
        };
        for (field, t, sp) in fields {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(anyhow!(
                    "{field}: start time {t} s must be a non-negative number"
                ));
            }
            if let Some(&(prev, _)) = segments.last() {
                if t < prev {
                    return Err(anyhow!(
                        "{field}: starts at {t} s, before the previous segment ({prev} s); list segments in increasing time"
                    ));
                }
            }
            if sp.peak_v() > limit_v + 1e-12 {
                return Err(anyhow!(
                    "{field}: |bias_v| + amplitude_v = {:.3} V exceeds the scenario's limit_v = {limit_v} V; a clipped sine cannot be sent to the vehicle, lower the amplitude or bias",
                    sp.peak_v()
                ));
            }
            limits.check(&sp).map_err(|e| anyhow!("{field}: {e}"))?;
            segments.push((t, sp));
        }
        Ok(OpenLoop { segments })
    }

    /// The setpoint in force at `t_s`.
    pub fn at(&self, t_s: f64) -> Setpoint {
        self.segments
            .iter()
            .rev()
            .find(|(t0, _)| *t0 <= t_s)
            .map(|(_, sp)| *sp)
            .unwrap_or(Setpoint::OFF)
    }
}

impl SetpointSource for OpenLoop {
    fn setpoint_at(&mut self, t_s: f64, _pose: Option<&PoseEstimate>) -> anyhow::Result<Setpoint> {
        Ok(self.at(t_s))
    }

    fn describe(&self) -> String {
        let parts: Vec<String> = self
            .segments
            .iter()
            .skip(1)
            .map(|(t, s)| {
                format!(
                    "from {t} s: A = {} V, B = {} V, f = {} Hz",
                    s.amplitude_v, s.bias_v, s.frequency_hz
                )
            })
            .collect();
        format!("open loop ({})", parts.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_model::input::ScheduleSegment;

    #[test]
    fn sine_and_schedule_inputs() {
        let limits = DriveLimits::default();
        let sine = InputConfig::sine(3.5, 0.0, 2.0);
        let ol = OpenLoop::from_input(&sine, &limits).unwrap();
        assert_eq!(ol.at(5.0).amplitude_v, 3.5);
        let sched = InputConfig::bias_step(1.0, 10.0, 3.0, 0.5, 2.0);
        let ol = OpenLoop::from_input(&sched, &limits).unwrap();
        assert_eq!(ol.at(0.5), Setpoint::OFF);
        assert_eq!(ol.at(1.0).amplitude_v, 3.0);
        assert_eq!(ol.at(12.0).bias_v, 0.5);
        assert!(ol.describe().contains("from 10 s"));
    }

    #[test]
    fn inputs_beyond_the_limits_are_refused_with_the_field() {
        let limits = DriveLimits::default();
        let err = OpenLoop::from_input(&InputConfig::sine(4.5, 0.0, 2.0), &limits).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("input: setpoint rejected: amplitude_v"),
            "{err}"
        );
        let sched = InputConfig::Schedule {
            segments: vec![ScheduleSegment {
                t_s: 0.0,
                amplitude_v: 3.0,
                bias_v: 1.5,
                frequency_hz: 2.0,
            }],
            limit_v: 5.0,
        };
        let err = OpenLoop::from_input(&sched, &limits)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("input.segments[0]: setpoint rejected: bias_v"),
            "{err}"
        );
        let chirp = InputConfig::Chirp {
            amplitude_v: 1.0,
            f0_hz: 0.1,
            f1_hz: 1.0,
            sweep_s: 10.0,
            limit_v: 5.0,
        };
        assert!(OpenLoop::from_input(&chirp, &limits)
            .unwrap_err()
            .to_string()
            .contains("schedule"));
    }
}
