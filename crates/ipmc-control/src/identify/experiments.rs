//! The step experiments of ch 6.1 on the nonlinear vehicle model:
//!
//! - amplitude steps from rest, bias 0 (fig 6.3: 2.5 V and 3.5 V) for G11 (eq 6.1, 6.2);
//! - bias steps of 0.5 V and 1 V at a constant 3 V amplitude (fig 6.5, 6.6), compared with
//!   the unbiased run, for G12 (eq 6.3) and G22 (eq 6.5).
//!
//! Each run is sampled at a fixed rate and the speed and heading are averaged over one drive
//! period, centred, so the stroke ripple does not enter the fits and no delay is added.

use crate::error::{require_positive, ControlError};
use ipmc_model::sim;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{InputConfig, ModelConfig};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

fn amp_steps() -> Vec<f64> {
    vec![2.5, 3.5]
}

fn bias_steps() -> Vec<f64> {
    vec![0.5, 1.0]
}

fn three() -> f64 {
    3.0
}

fn twenty() -> f64 {
    20.0
}

fn sixty() -> f64 {
    60.0
}

fn ten_hz() -> f64 {
    10.0
}

fn two_hz() -> f64 {
    2.0
}

/// The experiments of ch 6.1 (the `identify:` options of `ipmc identify plant`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantExperimentsConfig {
    /// Amplitude steps from rest at zero bias, V; the first one is used for G11. Default
    /// [2.5, 3.5] (fig 6.3).
    #[serde(default = "amp_steps")]
    pub amplitude_steps_v: Vec<f64>,
    /// Amplitude held during the bias steps, V. Default 3 (ch 6.1.3).
    #[serde(default = "three")]
    pub bias_amplitude_v: f64,
    /// Bias steps, V. Default [0.5, 1.0] (fig 6.6).
    #[serde(default = "bias_steps")]
    pub bias_steps_v: Vec<f64>,
    /// Time of the bias step, after the speed has settled, s. Default 20.
    #[serde(default = "twenty")]
    pub bias_step_time_s: f64,
    /// Length of every run, s. Default 60.
    #[serde(default = "sixty")]
    pub duration_s: f64,
    /// Sample rate of the records the fits use, Hz. Default 10.
    #[serde(default = "ten_hz")]
    pub sample_rate_hz: f64,
    /// Drive frequency, Hz. Default 2.
    #[serde(default = "two_hz")]
    pub frequency_hz: f64,
}

impl Default for PlantExperimentsConfig {
    fn default() -> Self {
        PlantExperimentsConfig {
            amplitude_steps_v: amp_steps(),
            bias_amplitude_v: three(),
            bias_steps_v: bias_steps(),
            bias_step_time_s: twenty(),
            duration_s: sixty(),
            sample_rate_hz: ten_hz(),
            frequency_hz: two_hz(),
        }
    }
}

/// One simulation of the experiment set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Experiment {
    /// Amplitude step from rest at `t = 0`, zero bias.
    AmplitudeStep {
        /// Step height, V.
        amplitude_v: f64,
    },
    /// Constant amplitude with a bias step (`bias_v = 0` is the reference run).
    BiasStep {
        /// Amplitude, V.
        amplitude_v: f64,
        /// Bias after the step, V.
        bias_v: f64,
        /// Time of the step, s.
        t_step_s: f64,
    },
}

/// The period-averaged record of one experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentRecord {
    /// What was run.
    pub experiment: Experiment,
    /// Sample times, s.
    pub t_s: Vec<f64>,
    /// Speed averaged over one drive period, m/s.
    pub speed_mps: Vec<f64>,
    /// Heading averaged over one drive period, rad.
    pub heading_rad: Vec<f64>,
}

impl PlantExperimentsConfig {
    /// Checks the values; `field` is the section path.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        if self.amplitude_steps_v.is_empty() || self.bias_steps_v.is_empty() {
            return Err(ControlError::invalid(
                format!("{field}.amplitude_steps_v"),
                "[]",
                "give at least one amplitude step and one bias step",
            ));
        }
        for (k, a) in self.amplitude_steps_v.iter().enumerate() {
            require_positive(&format!("{field}.amplitude_steps_v[{k}]"), *a)?;
        }
        for (k, b) in self.bias_steps_v.iter().enumerate() {
            if !(b.is_finite() && *b != 0.0) {
                return Err(ControlError::invalid(
                    format!("{field}.bias_steps_v[{k}]"),
                    b,
                    "must be a nonzero, finite voltage",
                ));
            }
        }
        require_positive(&format!("{field}.bias_amplitude_v"), self.bias_amplitude_v)?;
        require_positive(&format!("{field}.sample_rate_hz"), self.sample_rate_hz)?;
        require_positive(&format!("{field}.frequency_hz"), self.frequency_hz)?;
        require_positive(&format!("{field}.bias_step_time_s"), self.bias_step_time_s)?;
        if self.duration_s < self.bias_step_time_s + 10.0 {
            return Err(ControlError::invalid(
                format!("{field}.duration_s"),
                self.duration_s,
                format!(
                    "must leave at least 10 s after the bias step at {} s",
                    self.bias_step_time_s
                ),
            ));
        }
        Ok(())
    }

    /// Every simulation the identification needs (the unbiased reference run included).
    pub fn experiments(&self) -> Vec<Experiment> {
        let mut e: Vec<Experiment> = self
            .amplitude_steps_v
            .iter()
            .map(|&a| Experiment::AmplitudeStep { amplitude_v: a })
            .collect();
        for &b in std::iter::once(&0.0).chain(self.bias_steps_v.iter()) {
            e.push(Experiment::BiasStep {
                amplitude_v: self.bias_amplitude_v,
                bias_v: b,
                t_step_s: self.bias_step_time_s,
            });
        }
        e
    }
}

/// Centred moving average over `w` samples (shorter near the ends).
fn centred_average(x: &[f64], w: usize) -> Vec<f64> {
    let h = w / 2;
    (0..x.len())
        .map(|k| {
            let a = k.saturating_sub(h);
            let b = (k + h + 1).min(x.len());
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Runs one experiment on the nonlinear model.
pub fn run_experiment(
    model: &ModelConfig,
    solver: &SolverOptions,
    cfg: &PlantExperimentsConfig,
    experiment: Experiment,
) -> Result<ExperimentRecord, ControlError> {
    let f = cfg.frequency_hz;
    let input = match experiment {
        Experiment::AmplitudeStep { amplitude_v } => InputConfig::sine(amplitude_v, 0.0, f),
        Experiment::BiasStep {
            amplitude_v,
            bias_v,
            t_step_s,
        } => InputConfig::Schedule {
            segments: vec![
                ipmc_model::input::ScheduleSegment {
                    t_s: 0.0,
                    amplitude_v,
                    bias_v: 0.0,
                    frequency_hz: f,
                },
                ipmc_model::input::ScheduleSegment {
                    t_s: t_step_s,
                    amplitude_v,
                    bias_v,
                    frequency_hz: f,
                },
            ],
            limit_v: 5.0,
        },
    };
    // Sample at a whole number of samples per drive period so the average is exact.
    let per_period = ((4.0 * cfg.sample_rate_hz / f).ceil() as usize).max(4);
    let fine_rate = per_period as f64 * f;
    let run = sim::run(
        model,
        vec![],
        solver,
        Arc::new(input),
        cfg.duration_s,
        fine_rate,
        &mut |_| {},
    )
    .map_err(|e| ControlError::Simulation {
        t_s: cfg.duration_s,
        message: format!("{experiment:?}: {e}"),
    })?;
    let t: Vec<f64> = run.samples.iter().map(|s| s.t_s).collect();
    let v = centred_average(
        &run.samples.iter().map(|s| s.speed_mps).collect::<Vec<_>>(),
        per_period,
    );
    let h = centred_average(
        &run.samples
            .iter()
            .map(|s| s.heading_rad)
            .collect::<Vec<_>>(),
        per_period,
    );
    // Decimate to the requested rate.
    let step = ((fine_rate / cfg.sample_rate_hz).round() as usize).max(1);
    let pick = |x: &[f64]| x.iter().step_by(step).copied().collect::<Vec<_>>();
    Ok(ExperimentRecord {
        experiment,
        t_s: pick(&t),
        speed_mps: pick(&v),
        heading_rad: pick(&h),
    })
}
