//! The bounded fixed-point encodings of the vehicle protocol.
//!
//! Voltages are signed 16-bit integers with full scale at the IPMC rating: `raw * 5 V / 32767`,
//! raw in `-32767 ..= 32767` (`-32768` is invalid). No encoded voltage can therefore exceed
//! +/-5 V, the saturation the seed applies to the IPMC (ch 5.1.1: "voltage applied to the IPMC
//! is saturated between 5 V"). A drive command carries the waveform's two extremes, `bias +
//! amplitude` and `bias - amplitude`, rather than amplitude and bias: the voltage the fin can
//! ever see is bounded by the encoding itself, whatever the two numbers are.
//!
//! Frequencies are unsigned 16-bit millihertz, at most [`MAX_FREQUENCY_HZ`].

use crate::error::LinkError;

/// The IPMC voltage rating: full scale of the voltage encoding, in volts.
pub const FULL_SCALE_V: f64 = 5.0;
/// The raw value of +full scale.
pub const FULL_SCALE_RAW: i16 = 32767;
/// One least significant bit of the voltage encoding, in volts (about 152.6 uV).
pub const VOLT_LSB_V: f64 = FULL_SCALE_V / FULL_SCALE_RAW as f64;
/// The highest drive frequency the protocol allows, in hertz. IPMC fins are driven near their
/// first bending mode (2 Hz in the seed); 20 Hz is far above any useful stroke.
pub const MAX_FREQUENCY_HZ: f64 = 20.0;
/// [`MAX_FREQUENCY_HZ`] in the raw millihertz unit.
pub const MAX_FREQUENCY_RAW: u16 = 20_000;

/// A voltage in the protocol's bounded fixed-point encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FixedVolts(i16);

impl FixedVolts {
    /// Zero volts.
    pub const ZERO: FixedVolts = FixedVolts(0);

    /// Rounds `volts` to the nearest code; `volts` must lie within +/-5 V (with half an LSB
    /// of tolerance for rounding).
    pub fn from_volts(field: &'static str, volts: f64) -> Result<Self, LinkError> {
        let raw = (volts / VOLT_LSB_V).round();
        if !raw.is_finite() || raw.abs() > f64::from(FULL_SCALE_RAW) {
            return Err(LinkError::OutOfRange {
                field,
                value: volts,
                min: -FULL_SCALE_V,
                max: FULL_SCALE_V,
                unit: "V",
            });
        }
        Ok(FixedVolts(raw as i16))
    }

    /// From the raw wire value; `-32768` is invalid.
    pub fn from_raw(raw: i16) -> Option<Self> {
        (raw != i16::MIN).then_some(FixedVolts(raw))
    }

    /// The raw wire value.
    pub fn raw(self) -> i16 {
        self.0
    }

    /// The voltage in volts.
    pub fn volts(self) -> f64 {
        f64::from(self.0) * VOLT_LSB_V
    }
}

/// A frequency in the protocol's encoding: millihertz, 0 ..= 20 000.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FixedHertz(u16);

impl FixedHertz {
    /// Rounds `hz` to the nearest millihertz; `hz` must lie in 0 ..= 20 Hz.
    pub fn from_hz(field: &'static str, hz: f64) -> Result<Self, LinkError> {
        let raw = (hz * 1000.0).round();
        if !raw.is_finite() || !(0.0..=f64::from(MAX_FREQUENCY_RAW)).contains(&raw) {
            return Err(LinkError::OutOfRange {
                field,
                value: hz,
                min: 0.0,
                max: MAX_FREQUENCY_HZ,
                unit: "Hz",
            });
        }
        Ok(FixedHertz(raw as u16))
    }

    /// From the raw wire value; values above 20 000 are invalid.
    pub fn from_raw(raw: u16) -> Option<Self> {
        (raw <= MAX_FREQUENCY_RAW).then_some(FixedHertz(raw))
    }

    /// The raw wire value in millihertz.
    pub fn raw(self) -> u16 {
        self.0
    }

    /// The frequency in hertz.
    pub fn hz(self) -> f64 {
        f64::from(self.0) / 1000.0
    }
}

/// A biased sine `v(t) = bias + amplitude sin(2 pi f t)` in the protocol's encoding: its two
/// extremes and its frequency. Invariant: `low <= high`, both within +/-5 V.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Waveform {
    high: FixedVolts,
    low: FixedVolts,
    frequency: FixedHertz,
}

impl Waveform {
    /// Zero volts.
    pub const OFF: Waveform = Waveform {
        high: FixedVolts::ZERO,
        low: FixedVolts::ZERO,
        frequency: FixedHertz(0),
    };

    /// Encodes amplitude, bias and frequency. Fails if the amplitude is negative, the
    /// frequency is outside 0 ..= 20 Hz, or `|bias| + amplitude` exceeds 5 V.
    pub fn new(amplitude_v: f64, bias_v: f64, frequency_hz: f64) -> Result<Self, LinkError> {
        if !amplitude_v.is_finite() || amplitude_v < 0.0 {
            return Err(LinkError::OutOfRange {
                field: "amplitude_v",
                value: amplitude_v,
                min: 0.0,
                max: FULL_SCALE_V,
                unit: "V",
            });
        }
        if !bias_v.is_finite() || bias_v.abs() > FULL_SCALE_V {
            return Err(LinkError::OutOfRange {
                field: "bias_v",
                value: bias_v,
                min: -FULL_SCALE_V,
                max: FULL_SCALE_V,
                unit: "V",
            });
        }
        let high = FixedVolts::from_volts("bias_v + amplitude_v", bias_v + amplitude_v)?;
        let low = FixedVolts::from_volts("bias_v - amplitude_v", bias_v - amplitude_v)?;
        let frequency = FixedHertz::from_hz("frequency_hz", frequency_hz)?;
        Ok(Waveform {
            high,
            low,
            frequency,
        })
    }

    /// From the wire fields; `None` if `low > high` or a field is an invalid code.
    pub fn from_raw(high: i16, low: i16, frequency_mhz: u16) -> Option<Self> {
        let high = FixedVolts::from_raw(high)?;
        let low = FixedVolts::from_raw(low)?;
        let frequency = FixedHertz::from_raw(frequency_mhz)?;
        (low <= high).then_some(Waveform {
            high,
            low,
            frequency,
        })
    }

    /// The upper extreme `bias + amplitude`.
    pub fn high(&self) -> FixedVolts {
        self.high
    }

    /// The lower extreme `bias - amplitude`.
    pub fn low(&self) -> FixedVolts {
        self.low
    }

    /// The frequency.
    pub fn frequency(&self) -> FixedHertz {
        self.frequency
    }

    /// Amplitude in volts, `(high - low) / 2`.
    pub fn amplitude_v(&self) -> f64 {
        (f64::from(self.high.raw()) - f64::from(self.low.raw())) * 0.5 * VOLT_LSB_V
    }

    /// Bias in volts, `(high + low) / 2`.
    pub fn bias_v(&self) -> f64 {
        (f64::from(self.high.raw()) + f64::from(self.low.raw())) * 0.5 * VOLT_LSB_V
    }

    /// Frequency in hertz.
    pub fn frequency_hz(&self) -> f64 {
        self.frequency.hz()
    }

    /// The ideal (unquantised) voltage at `phase_s` seconds into the waveform.
    pub fn voltage_at(&self, phase_s: f64) -> f64 {
        self.bias_v()
            + self.amplitude_v()
                * (2.0 * std::f64::consts::PI * self.frequency_hz() * phase_s).sin()
    }

    /// Whether the waveform is zero volts everywhere.
    pub fn is_off(&self) -> bool {
        self.high.raw() == 0 && self.low.raw() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_scale_is_exactly_five_volts() {
        assert_eq!(FixedVolts::from_volts("v", 5.0).unwrap().raw(), 32767);
        assert_eq!(FixedVolts::from_volts("v", -5.0).unwrap().raw(), -32767);
        assert!(FixedVolts::from_volts("v", 5.0002).is_err());
        assert!(FixedVolts::from_volts("v", f64::NAN).is_err());
        assert!(FixedVolts::from_raw(i16::MIN).is_none());
        assert!((FixedVolts::from_raw(32767).unwrap().volts() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn seed_drive_values_round_trip_within_half_an_lsb() {
        // The seed's open-loop runs: 2.5 and 3.5 V amplitude at 2 Hz (eq 6.1, 6.2), 3 V with
        // 0.5 V and 1 V bias (Fig 6.6).
        for (a, b) in [(2.5, 0.0), (3.5, 0.0), (3.0, 0.5), (3.0, 1.0), (4.0, -0.5)] {
            let w = Waveform::new(a, b, 2.0).unwrap();
            assert!((w.amplitude_v() - a).abs() <= VOLT_LSB_V, "{a} {b}");
            assert!((w.bias_v() - b).abs() <= VOLT_LSB_V, "{a} {b}");
            assert_eq!(w.frequency().raw(), 2000);
        }
    }

    #[test]
    fn total_above_rating_is_not_encodable() {
        assert!(Waveform::new(4.6, 0.5, 2.0).is_err());
        assert!(Waveform::new(4.0, -1.2, 2.0).is_err());
        assert!(Waveform::new(-1.0, 0.0, 2.0).is_err());
        assert!(Waveform::new(1.0, 0.0, 20.001).is_err());
        assert!(Waveform::new(1.0, 0.0, -0.1).is_err());
        assert!(Waveform::new(4.5, 0.5, 2.0).is_ok());
        assert!(Waveform::from_raw(-10, 10, 2000).is_none());
        assert!(Waveform::from_raw(10, 10, 20_001).is_none());
    }

    #[test]
    fn voltage_at_quarter_period_is_high_extreme() {
        let w = Waveform::new(3.0, 0.5, 2.0).unwrap();
        assert!((w.voltage_at(0.125) - 3.5).abs() < 1e-3);
        assert!((w.voltage_at(0.375) + 2.5).abs() < 1e-3);
    }
}
