//! Reference trajectories for the speed and heading loops: piecewise-constant steps from a
//! scenario's `reference:` section (fig 5.8, 6.10-6.11, 8.1: a speed command and a heading
//! change at a given time), or sampled trajectories such as the discretized path of ch 7
//! (fig 7.5), interpolated linearly.

use crate::controller::Reference;
use crate::error::ControlError;
use serde::{Deserialize, Serialize};

/// A speed command from `t_s` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedStep {
    /// Time the command starts, s.
    pub t_s: f64,
    /// Commanded speed, m/s.
    pub speed_mps: f64,
}

/// A heading command from `t_s` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingStep {
    /// Time the command starts, s.
    pub t_s: f64,
    /// Commanded heading, degrees (the seed's figures use degrees).
    pub heading_deg: f64,
}

/// The `reference:` section of a scenario.
///
/// ```yaml
/// reference:
///   speed:   [{ t_s: 0, speed_mps: 0.005 }]
///   heading: [{ t_s: 0, heading_deg: 0 }, { t_s: 15, heading_deg: 10 }]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConfig {
    /// Speed steps in time order; before the first one the command is 0. Default: none.
    #[serde(default)]
    pub speed: Vec<SpeedStep>,
    /// Heading steps in time order; before the first one the command is 0. Default: none.
    #[serde(default)]
    pub heading: Vec<HeadingStep>,
}

/// A validated reference trajectory.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceSchedule {
    /// Piecewise-constant commands: `(t_s, value)` in time order (speed m/s, heading rad).
    Steps {
        /// Speed steps.
        speed: Vec<(f64, f64)>,
        /// Heading steps.
        heading: Vec<(f64, f64)>,
    },
    /// Samples `(t_s, speed_mps, heading_rad)` in time order, linearly interpolated and
    /// held beyond the ends.
    Samples(Vec<(f64, f64, f64)>),
}

fn check_times(field: &str, times: impl Iterator<Item = f64>) -> Result<(), ControlError> {
    let mut last = f64::NEG_INFINITY;
    for (k, t) in times.enumerate() {
        if !t.is_finite() || t < 0.0 {
            return Err(ControlError::invalid(
                format!("{field}[{k}].t_s"),
                t,
                "times must be finite and not negative",
            ));
        }
        if t < last {
            return Err(ControlError::invalid(
                format!("{field}[{k}].t_s"),
                t,
                format!("steps must be in time order (the previous one is at {last} s)"),
            ));
        }
        last = t;
    }
    Ok(())
}

impl ReferenceSchedule {
    /// Validates a scenario's `reference:` section; `field` is its path.
    pub fn from_config(cfg: &ReferenceConfig, field: &str) -> Result<Self, ControlError> {
        check_times(&format!("{field}.speed"), cfg.speed.iter().map(|s| s.t_s))?;
        check_times(
            &format!("{field}.heading"),
            cfg.heading.iter().map(|s| s.t_s),
        )?;
        for (k, s) in cfg.speed.iter().enumerate() {
            if !s.speed_mps.is_finite() || s.speed_mps < 0.0 {
                return Err(ControlError::invalid(
                    format!("{field}.speed[{k}].speed_mps"),
                    s.speed_mps,
                    "must be finite and not negative (the vehicle cannot swim backwards, ch 7.1)",
                ));
            }
        }
        for (k, s) in cfg.heading.iter().enumerate() {
            if !s.heading_deg.is_finite() {
                return Err(ControlError::invalid(
                    format!("{field}.heading[{k}].heading_deg"),
                    s.heading_deg,
                    "must be finite",
                ));
            }
        }
        Ok(ReferenceSchedule::Steps {
            speed: cfg.speed.iter().map(|s| (s.t_s, s.speed_mps)).collect(),
            heading: cfg
                .heading
                .iter()
                .map(|s| (s.t_s, s.heading_deg.to_radians()))
                .collect(),
        })
    }

    /// Steps built in code: a constant speed, and a heading step at `t_step_s`.
    pub fn speed_and_heading_step(
        speed_mps: f64,
        heading_from_rad: f64,
        heading_to_rad: f64,
        t_step_s: f64,
    ) -> Self {
        ReferenceSchedule::Steps {
            speed: vec![(0.0, speed_mps)],
            heading: vec![(0.0, heading_from_rad), (t_step_s, heading_to_rad)],
        }
    }

    /// A sampled trajectory (for example the reference of ch 7's fig 7.5).
    pub fn from_samples(samples: Vec<(f64, f64, f64)>, field: &str) -> Result<Self, ControlError> {
        if samples.is_empty() {
            return Err(ControlError::InvalidSignal {
                name: field.to_string(),
                reason: "the trajectory has no samples".into(),
            });
        }
        check_times(field, samples.iter().map(|s| s.0))?;
        if let Some((k, _)) = samples
            .iter()
            .enumerate()
            .find(|(_, s)| !s.1.is_finite() || !s.2.is_finite())
        {
            return Err(ControlError::InvalidSignal {
                name: format!("{field}[{k}]"),
                reason: "speed and heading must be finite".into(),
            });
        }
        Ok(ReferenceSchedule::Samples(samples))
    }

    /// The reference at time `t_s`.
    pub fn at(&self, t_s: f64) -> Reference {
        match self {
            ReferenceSchedule::Steps { speed, heading } => {
                let pick = |steps: &[(f64, f64)]| {
                    steps.iter().rev().find(|s| s.0 <= t_s).map_or(0.0, |s| s.1)
                };
                Reference {
                    speed_ref_mps: pick(speed),
                    heading_ref_rad: pick(heading),
                }
            }
            ReferenceSchedule::Samples(s) => {
                let k = s.partition_point(|p| p.0 <= t_s);
                if k == 0 {
                    return Reference {
                        speed_ref_mps: s[0].1,
                        heading_ref_rad: s[0].2,
                    };
                }
                if k == s.len() {
                    let l = s[s.len() - 1];
                    return Reference {
                        speed_ref_mps: l.1,
                        heading_ref_rad: l.2,
                    };
                }
                let (a, b) = (s[k - 1], s[k]);
                let w = if b.0 > a.0 {
                    (t_s - a.0) / (b.0 - a.0)
                } else {
                    1.0
                };
                Reference {
                    speed_ref_mps: a.1 + w * (b.1 - a.1),
                    heading_ref_rad: a.2 + w * (b.2 - a.2),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_samples() {
        let cfg = ReferenceConfig {
            speed: vec![SpeedStep {
                t_s: 0.0,
                speed_mps: 0.005,
            }],
            heading: vec![
                HeadingStep {
                    t_s: 0.0,
                    heading_deg: 0.0,
                },
                HeadingStep {
                    t_s: 15.0,
                    heading_deg: 10.0,
                },
            ],
        };
        let r = ReferenceSchedule::from_config(&cfg, "reference").unwrap();
        assert_eq!(r.at(14.99).heading_ref_rad, 0.0);
        assert!((r.at(15.0).heading_ref_rad - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(r.at(3.0).speed_ref_mps, 0.005);
        let s = ReferenceSchedule::from_samples(vec![(0.0, 0.0, 0.0), (10.0, 0.01, 1.0)], "path")
            .unwrap();
        assert!((s.at(5.0).speed_ref_mps - 0.005).abs() < 1e-15);
        assert_eq!(s.at(20.0).heading_ref_rad, 1.0);
        let bad = ReferenceConfig {
            speed: vec![
                SpeedStep {
                    t_s: 5.0,
                    speed_mps: 0.0,
                },
                SpeedStep {
                    t_s: 1.0,
                    speed_mps: 0.0,
                },
            ],
            heading: vec![],
        };
        let err = ReferenceSchedule::from_config(&bad, "reference")
            .unwrap_err()
            .to_string();
        assert!(err.contains("reference.speed[1].t_s"), "{err}");
        let neg = ReferenceConfig {
            speed: vec![SpeedStep {
                t_s: 0.0,
                speed_mps: -0.001,
            }],
            heading: vec![],
        };
        assert!(ReferenceSchedule::from_config(&neg, "reference")
            .unwrap_err()
            .to_string()
            .contains("backwards"));
    }
}
