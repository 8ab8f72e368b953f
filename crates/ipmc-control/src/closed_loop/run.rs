//! A closed loop on a vehicle (the nonlinear simulator, or a real one): the controller runs
//! every `control_period_s`, the vehicle is sampled at `measurement_rate_hz` in between, and
//! the controller sees those samples through a measurement filter.
//!
//! The filter matters on the nonlinear model: the head surges with every stroke, so the
//! instantaneous speed of eq 5.1 carries a ripple at twice the 2 Hz drive frequency that the
//! linear models of ch 6 and 8 average away. `period_average` feeds the controller the mean
//! over the last drive period (a moving average that removes the ripple and its harmonics
//! exactly, at the price of a half-period delay); by default the speed is averaged and the
//! heading is not.

use super::record::{ClosedLoopRecord, LoopSample};
use super::vehicle::Vehicle;
use crate::controller::{
    Command, Controller, HeadingUnwrapper, Measurement, Reference, Saturation,
};
use crate::error::{require_positive, ControlError};
use crate::reference::ReferenceSchedule;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

fn period() -> f64 {
    0.05
}

fn rate() -> f64 {
    100.0
}

/// How the controller sees the vehicle's speed and heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementFilter {
    /// The mean over the last drive period (1/f of the current command). Default.
    #[default]
    PeriodAverage,
    /// The latest sample as it is.
    None,
    /// The controller's preference ([`Controller::prefers_averaged_heading`]).
    Auto,
}

/// Timing of a closed loop (the `closed_loop:` section of a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosedLoopConfig {
    /// Controller period, s. Default 0.05 (20 Hz, a camera's rate).
    #[serde(default = "period")]
    pub control_period_s: f64,
    /// Rate at which the vehicle is sampled for the measurement filter, Hz. Default 100.
    #[serde(default = "rate")]
    pub measurement_rate_hz: f64,
    /// The filter on the speed. Default `period_average` (removes the stroke ripple).
    #[serde(default)]
    pub speed_filter: MeasurementFilter,
    /// The filter on the heading. Default `auto`: averaged for the decoupling controller and
    /// the MRAC (designed on linear models of the averaged motion), not for the ch 5 laws,
    /// whose K_phi = 50 V/rad loop the half-period delay of the average destabilizes.
    #[serde(default = "auto_filter")]
    pub heading_filter: MeasurementFilter,
}

fn auto_filter() -> MeasurementFilter {
    MeasurementFilter::Auto
}

impl Default for ClosedLoopConfig {
    fn default() -> Self {
        ClosedLoopConfig {
            control_period_s: period(),
            measurement_rate_hz: rate(),
            speed_filter: MeasurementFilter::PeriodAverage,
            heading_filter: MeasurementFilter::Auto,
        }
    }
}

impl ClosedLoopConfig {
    /// Checks the values; `field` is the section path.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        require_positive(&format!("{field}.control_period_s"), self.control_period_s)?;
        require_positive(
            &format!("{field}.measurement_rate_hz"),
            self.measurement_rate_hz,
        )?;
        if self.measurement_rate_hz * self.control_period_s < 1.0 - 1e-9 {
            return Err(ControlError::invalid(
                format!("{field}.measurement_rate_hz"),
                self.measurement_rate_hz,
                format!(
                    "must give at least one sample per control period of {} s",
                    self.control_period_s
                ),
            ));
        }
        Ok(())
    }
}

/// The moving average over one drive period (or the latest sample).
#[derive(Debug, Clone)]
struct Filter {
    speed: MeasurementFilter,
    heading: MeasurementFilter,
    window: VecDeque<(f64, f64, f64)>,
    unwrap: HeadingUnwrapper,
}

impl Filter {
    fn push(&mut self, t: f64, v: f64, h: f64, period_s: f64) {
        let h = self.unwrap.unwrap(h);
        self.window.push_back((t, v, h));
        // Keep samples in (t - period, t]: exactly one period of the stroke.
        while self
            .window
            .front()
            .is_some_and(|s| s.0 <= t - period_s + 1e-9)
        {
            self.window.pop_front();
        }
    }

    fn value(&self) -> Option<(f64, f64, f64)> {
        let last = *self.window.back()?;
        let n = self.window.len() as f64;
        let v = match self.speed {
            MeasurementFilter::None => last.1,
            _ => self.window.iter().map(|s| s.1).sum::<f64>() / n,
        };
        let h = match self.heading {
            MeasurementFilter::None => last.2,
            _ => self.window.iter().map(|s| s.2).sum::<f64>() / n,
        };
        Some((last.0, v, h))
    }
}

/// Runs `controller` on `vehicle` for `duration_s` following `reference`. `on_sample`
/// receives every vehicle sample with the reference and command in force (for logs with
/// `speed_ref_mps, heading_ref_rad, amplitude_v, bias_v` columns); the returned record has
/// one row per controller step with the filtered measurement.
pub fn run<V: Vehicle>(
    vehicle: &mut V,
    controller: &mut dyn Controller,
    reference: &ReferenceSchedule,
    cfg: &ClosedLoopConfig,
    duration_s: f64,
    on_sample: &mut dyn FnMut(&V::Sample, &Reference, &Command),
) -> Result<ClosedLoopRecord, ControlError> {
    cfg.validate("closed_loop")?;
    require_positive("duration_s", duration_s)?;
    let mut filter = Filter {
        speed: cfg.speed_filter,
        heading: match cfg.heading_filter {
            MeasurementFilter::Auto if !controller.prefers_averaged_heading() => {
                MeasurementFilter::None
            }
            f => f,
        },
        window: VecDeque::new(),
        unwrap: HeadingUnwrapper::default(),
    };
    let mut command = Command {
        amplitude_v: 0.0,
        bias_v: 0.0,
        frequency_hz: 2.0,
        saturated: Saturation::default(),
        reference_clamped: false,
    };
    let mut r = reference.at(0.0);
    let steps = (duration_s / cfg.control_period_s).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    let t0 = vehicle.t_s();
    for k in 0..=steps {
        let t_k = t0 + k as f64 * cfg.control_period_s;
        let period_s = 1.0 / command.frequency_hz.max(1e-6);
        vehicle.advance(t_k, cfg.measurement_rate_hz, &mut |s| {
            let (t, v, h) = V::observe(s);
            filter.push(t, v, h, period_s);
            on_sample(s, &r, &command);
        })?;
        let (t_m, v, h) = filter.value().ok_or_else(|| ControlError::InvalidSignal {
            name: "vehicle samples".into(),
            reason: format!("no sample reached the controller by t = {t_k} s"),
        })?;
        if !(v.is_finite() && h.is_finite()) {
            return Err(ControlError::Diverged {
                t_s: t_m,
                state: format!("speed {v}, heading {h}"),
            });
        }
        let measurement = Measurement {
            t_s: t_k,
            speed_mps: v,
            heading_rad: h,
        };
        r = reference.at(t_k - t0);
        command = controller.step(&r, &measurement, cfg.control_period_s)?;
        samples.push(LoopSample {
            t_s: t_k,
            reference: r,
            measurement,
            command,
            telemetry: controller.telemetry(),
        });
        if k < steps {
            vehicle.apply(&command)?;
        }
    }
    Ok(ClosedLoopRecord {
        controller: controller.name().to_string(),
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::super::vehicle::LinearVehicle;
    use super::*;
    use crate::plant::NamedPlant;
    use crate::speed_yaw::{ProportionalConfig, SpeedYawController};

    #[test]
    fn period_average_removes_the_stroke_ripple() {
        let plant = NamedPlant::SeedEq8_2.plant();
        let r = ReferenceSchedule::speed_and_heading_step(5e-3, 0.0, 0.1, 10.0);
        let mut results = Vec::new();
        for filter in [MeasurementFilter::PeriodAverage, MeasurementFilter::None] {
            // A ripple of 1 mm/s per volt, about 2.3 mm/s at the operating point.
            let mut v = LinearVehicle::new(&plant, 1e-3).unwrap();
            let mut c = SpeedYawController::new(
                (&ProportionalConfig::default()).into(),
                "proportional",
                "controller",
            )
            .unwrap();
            let cfg = ClosedLoopConfig {
                control_period_s: 0.05,
                measurement_rate_hz: 100.0,
                speed_filter: filter,
                heading_filter: MeasurementFilter::None,
            };
            let mut raw = 0usize;
            let rec = run(&mut v, &mut c, &r, &cfg, 60.0, &mut |_, _, _| raw += 1).unwrap();
            assert_eq!(raw, 6001);
            assert_eq!(rec.samples.len(), 1201);
            let a: Vec<f64> = rec
                .window(40.0, 60.0)
                .map(|s| s.command.amplitude_v)
                .collect();
            let spread = a.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - a.iter().cloned().fold(f64::INFINITY, f64::min);
            results.push(spread);
        }
        // Filtered, the amplitude command is steady; unfiltered it chases the ripple by volts.
        assert!(results[0] < 0.05, "filtered spread {} V", results[0]);
        assert!(results[1] > 1.0, "unfiltered spread {} V", results[1]);
    }

    #[test]
    fn measurement_rate_must_cover_the_control_period() {
        let cfg = ClosedLoopConfig {
            control_period_s: 0.05,
            measurement_rate_hz: 10.0,
            ..Default::default()
        };
        assert!(cfg
            .validate("closed_loop")
            .unwrap_err()
            .to_string()
            .contains("closed_loop.measurement_rate_hz"));
    }
}
