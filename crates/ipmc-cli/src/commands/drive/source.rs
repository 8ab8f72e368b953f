//! Where the setpoints of `ipmc drive` come from: the scenario's input (open loop), or a
//! controller of `ipmc-control` closing the loop over the tracked pose.
//!
//! Open loop, the scenario's `input:` is turned into a schedule of setpoints (amplitude, bias,
//! frequency), the quantities the vehicle protocol carries: `kind: sine` is one setpoint from
//! `start_s` on, `kind: step` is a bias with no amplitude, `kind: schedule` is its segments.
//! Chirps and sampled series have no amplitude/bias description and are refused with a hint.
//! Every setpoint is checked against the drive limits when the scenario is loaded, so a bad
//! scenario fails before the port is opened.
//!
//! Closed loop, [`ClosedLoop`] runs any [`ipmc_control::controller::Controller`] on the same
//! code as in simulation: the measurement is the tracker's heading and the speed estimated
//! from its positions (eq 5.1), and the controller's command is saturated to the limits.

use anyhow::anyhow;
use ipmc_control::controller::{Controller, Measurement, Reference};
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
    /// Whether the output must be saturated to the limits (controllers) rather than checked
    /// (open-loop inputs, checked when loaded).
    fn saturates(&self) -> bool;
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

    fn saturates(&self) -> bool {
        false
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

/// A controller of `ipmc-control` closing the loop over the tracked pose.
///
/// The scenario format does not name a controller yet; when it does, `drive` builds this from
/// the scenario exactly as `ipmc simulate` builds its controller, and nothing else changes.
/// Until then only the tests construct it.
#[cfg_attr(not(test), allow(dead_code))]
pub struct ClosedLoop {
    controller: Box<dyn Controller>,
    reference: Box<dyn FnMut(f64) -> Reference + Send>,
    frequency_hz: f64,
    period_s: f64,
    last_update_s: Option<f64>,
    last: Setpoint,
}

impl std::fmt::Debug for ClosedLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosedLoop")
            .field("controller", &self.controller.name())
            .field("period_s", &self.period_s)
            .finish()
    }
}

#[cfg_attr(not(test), allow(dead_code))]
impl ClosedLoop {
    /// Runs `controller` every `period_s` against `reference(t)`; its frequency is used until
    /// the first update.
    pub fn new(
        controller: Box<dyn Controller>,
        reference: Box<dyn FnMut(f64) -> Reference + Send>,
        period_s: f64,
        frequency_hz: f64,
    ) -> Self {
        ClosedLoop {
            controller,
            reference,
            frequency_hz,
            period_s,
            last_update_s: None,
            last: Setpoint {
                frequency_hz,
                ..Setpoint::OFF
            },
        }
    }
}

impl SetpointSource for ClosedLoop {
    fn setpoint_at(&mut self, t_s: f64, pose: Option<&PoseEstimate>) -> anyhow::Result<Setpoint> {
        // Without a pose there is nothing to feed back; the supervisor's pose timeout stops
        // the run if the tracker stays silent.
        let Some(pose) = pose else {
            return Ok(self.last);
        };
        if self.last_update_s.is_some_and(|t| t_s - t < self.period_s) {
            return Ok(self.last);
        }
        let dt = self.last_update_s.map_or(self.period_s, |t| t_s - t);
        self.last_update_s = Some(t_s);
        let measurement = Measurement {
            t_s,
            speed_mps: pose.speed_mps,
            heading_rad: pose.heading_rad,
        };
        let reference = (self.reference)(t_s);
        let cmd = self
            .controller
            .step(&reference, &measurement, dt)
            .map_err(|e| anyhow!("controller `{}`: {e}", self.controller.name()))?;
        self.last = Setpoint {
            amplitude_v: cmd.amplitude_v,
            bias_v: cmd.bias_v,
            frequency_hz: if cmd.frequency_hz > 0.0 {
                cmd.frequency_hz
            } else {
                self.frequency_hz
            },
        };
        Ok(self.last)
    }

    fn saturates(&self) -> bool {
        true
    }

    fn describe(&self) -> String {
        format!(
            "closed loop ({} every {} s)",
            self.controller.name(),
            self.period_s
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_control::controller::{Command, Saturation};
    use ipmc_model::input::ScheduleSegment;

    #[test]
    fn sine_and_schedule_inputs() {
        let limits = DriveLimits::default();
        let sine = InputConfig::sine(3.5, 0.0, 2.0);
        let ol = OpenLoop::from_input(&sine, &limits).unwrap();
        assert_eq!(ol.at(5.0).amplitude_v, 3.5);
        let sched = InputConfig::Schedule {
            segments: vec![
                ScheduleSegment {
                    t_s: 1.0,
                    amplitude_v: 3.0,
                    bias_v: 0.0,
                    frequency_hz: 2.0,
                },
                ScheduleSegment {
                    t_s: 10.0,
                    amplitude_v: 3.0,
                    bias_v: 0.5,
                    frequency_hz: 2.0,
                },
            ],
            limit_v: 5.0,
        };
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

    /// A proportional speed law `A = 1000 e_v` (the shape of eq 5.2 without feed-forward).
    struct Proportional;

    impl Controller for Proportional {
        fn step(
            &mut self,
            r: &Reference,
            m: &Measurement,
            _dt_s: f64,
        ) -> Result<Command, ipmc_control::ControlError> {
            Ok(Command {
                amplitude_v: 1000.0 * (r.speed_ref_mps - m.speed_mps),
                bias_v: 0.0,
                frequency_hz: 2.0,
                saturated: Saturation::default(),
                reference_clamped: false,
            })
        }
        fn reset(&mut self) {}
        fn name(&self) -> &'static str {
            "test-proportional"
        }
    }

    #[test]
    fn closed_loop_runs_a_controller_on_the_pose() {
        let mut cl = ClosedLoop::new(
            Box::new(Proportional),
            Box::new(|_| Reference {
                speed_ref_mps: 0.005,
                heading_ref_rad: 0.0,
            }),
            0.5,
            2.0,
        );
        assert!(cl.saturates());
        assert_eq!(cl.setpoint_at(0.0, None).unwrap().amplitude_v, 0.0);
        let pose = PoseEstimate {
            t_s: 1.0,
            speed_mps: 0.002,
            heading_rad: 0.0,
        };
        assert!((cl.setpoint_at(1.0, Some(&pose)).unwrap().amplitude_v - 3.0).abs() < 1e-9);
        // Within the period the command holds.
        let faster = PoseEstimate {
            speed_mps: 0.004,
            ..pose
        };
        assert!((cl.setpoint_at(1.2, Some(&faster)).unwrap().amplitude_v - 3.0).abs() < 1e-9);
        assert!((cl.setpoint_at(1.6, Some(&faster)).unwrap().amplitude_v - 1.0).abs() < 1e-9);
    }
}
