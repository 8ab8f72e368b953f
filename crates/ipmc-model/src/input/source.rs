//! The voltage source the simulator reads at every right-hand-side evaluation.
//!
//! A source writes one voltage per element, so a segmented actuator can drive each segment
//! with its own signal (ch 3.1). Controllers (ch 5, 6, 8) replace the source at each
//! control update with a [`SineDrive`] of the new amplitude and bias.

use super::InputConfig;

/// Anything that gives the element voltages at a time.
pub trait VoltageSource: std::fmt::Debug + Send + Sync {
    /// Writes the voltage of each element at `t_s` into `out` (length n), V.
    fn voltages(&self, t_s: f64, out: &mut [f64]);

    /// Times of discontinuities after which the integrator should restart.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The flapping frequency, where the source has one (used for averaging windows).
    fn frequency_hz(&self) -> Option<f64> {
        None
    }
}

impl VoltageSource for InputConfig {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        let v = self.voltage(t_s);
        out.iter_mut().for_each(|o| *o = v);
    }

    fn breakpoints(&self) -> Vec<f64> {
        InputConfig::breakpoints(self)
    }

    fn frequency_hz(&self) -> Option<f64> {
        match self {
            InputConfig::Sine { frequency_hz, .. } => Some(*frequency_hz),
            InputConfig::Schedule { segments, .. } => segments.last().map(|s| s.frequency_hz),
            _ => None,
        }
    }
}

/// One signal per element (a segmented actuator).
impl VoltageSource for Vec<InputConfig> {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(self) {
            *o = s.voltage(t_s);
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.iter().flat_map(|s| s.breakpoints()).collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    fn frequency_hz(&self) -> Option<f64> {
        self.iter().find_map(VoltageSource::frequency_hz)
    }
}

/// `V = B + A sin(2 pi f t + phase)` on every element, saturated (eq 5.5). The phase is kept
/// continuous across controller updates by the controller loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineDrive {
    /// Amplitude `A`, V.
    pub amplitude_v: f64,
    /// Bias `B`, V.
    pub bias_v: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Saturation limit, V.
    pub limit_v: f64,
}

impl VoltageSource for SineDrive {
    fn voltages(&self, t_s: f64, out: &mut [f64]) {
        let v = (self.bias_v
            + self.amplitude_v * (std::f64::consts::TAU * self.frequency_hz * t_s).sin())
        .clamp(-self.limit_v, self.limit_v);
        out.iter_mut().for_each(|o| *o = v);
    }

    fn frequency_hz(&self) -> Option<f64> {
        Some(self.frequency_hz)
    }
}

/// Fixed voltages per element (tests, the watchdog's 0 V).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantVoltages(pub Vec<f64>);

impl VoltageSource for ConstantVoltages {
    fn voltages(&self, _t_s: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = *self.0.get(k).or(self.0.last()).unwrap_or(&0.0);
        }
    }
}
