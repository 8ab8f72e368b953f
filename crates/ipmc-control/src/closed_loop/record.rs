//! The record of a closed-loop run: one row per controller sample with the reference, the
//! measurement, the command and the controller's internal signals.

use crate::controller::{Command, Measurement, Reference, Telemetry};

/// One controller sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSample {
    /// Time of the sample, s.
    pub t_s: f64,
    /// The reference at that time.
    pub reference: Reference,
    /// The measurement the controller saw.
    pub measurement: Measurement,
    /// The command it returned (held until the next sample).
    pub command: Command,
    /// Its internal signals.
    pub telemetry: Telemetry,
}

/// A closed-loop run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClosedLoopRecord {
    /// The controller's name.
    pub controller: String,
    /// The samples in time order.
    pub samples: Vec<LoopSample>,
}

impl ClosedLoopRecord {
    /// The sample closest to `t_s`.
    pub fn at(&self, t_s: f64) -> Option<&LoopSample> {
        self.samples
            .iter()
            .min_by(|a, b| (a.t_s - t_s).abs().total_cmp(&(b.t_s - t_s).abs()))
    }

    /// The samples with `t0 <= t < t1`.
    pub fn window(&self, t0: f64, t1: f64) -> impl Iterator<Item = &LoopSample> {
        self.samples
            .iter()
            .filter(move |s| s.t_s >= t0 && s.t_s < t1)
    }

    /// Column names of [`ClosedLoopRecord::rows`].
    pub const COLUMNS: [&'static str; 12] = [
        "t_s",
        "speed_ref_mps",
        "heading_ref_rad",
        "speed_mps",
        "heading_rad",
        "amplitude_v",
        "bias_v",
        "frequency_hz",
        "amplitude_saturated",
        "bias_saturated",
        "model_speed_mps",
        "model_heading_rad",
    ];

    /// The record as numeric rows in the order of [`ClosedLoopRecord::COLUMNS`] (flags as 0/1,
    /// missing reference-model values as NaN), for CSV output.
    pub fn rows(&self) -> Vec<[f64; 12]> {
        self.samples
            .iter()
            .map(|s| {
                [
                    s.t_s,
                    s.reference.speed_ref_mps,
                    s.reference.heading_ref_rad,
                    s.measurement.speed_mps,
                    s.measurement.heading_rad,
                    s.command.amplitude_v,
                    s.command.bias_v,
                    s.command.frequency_hz,
                    f64::from(u8::from(s.command.saturated.amplitude)),
                    f64::from(u8::from(s.command.saturated.bias)),
                    s.telemetry.model_speed_mps.unwrap_or(f64::NAN),
                    s.telemetry.model_heading_rad.unwrap_or(f64::NAN),
                ]
            })
            .collect()
    }
}
