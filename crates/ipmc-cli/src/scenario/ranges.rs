//! Physical ranges of a scenario's drive and timing, checked before a run starts.
//!
//! The model validates signs and finiteness; this adds the ranges outside of which a run
//! is meaningless or would not finish: a drive frequency of `1e300` Hz makes the integrator
//! take steps of `1e-301` s forever, a `duration_s: 1e200` never ends. The bounds are
//! generous around the seed's experiments (0.01-10 Hz drives, eq 3.22's 1000 s chirp,
//! 5 V limits) so that no real experiment is refused. A drive beyond its `limit_v` is
//! accepted (the seed's saturation, ch 5) but reported as clipped, since a typo such as
//! `amplitude_v: 40` would otherwise silently run at 5 V.

use ipmc_model::InputConfig;

use crate::csv_meta::fmt_f64 as num;

/// Longest simulated time accepted, s (a day of tank time).
pub const MAX_DURATION_S: f64 = 86_400.0;
/// Highest drive frequency accepted, Hz: IPMC strips respond up to a few tens of Hz.
pub const MAX_FREQUENCY_HZ: f64 = 100.0;
/// Highest output sample rate accepted, Hz.
pub const MAX_SAMPLE_RATE_HZ: f64 = 10_000.0;
/// Largest saturation limit accepted, V: an IPMC strip in water electrolyses above a few volts.
pub const MAX_LIMIT_V: f64 = 50.0;

/// A value outside its physical range: the field path and a plain sentence.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeIssue {
    /// Dotted field path, e.g. `input.frequency_hz`.
    pub field: String,
    /// What is wrong and what is accepted.
    pub message: String,
}

fn issue(field: String, message: String) -> RangeIssue {
    RangeIssue { field, message }
}

/// Checks a duration (from the file or `--duration`).
pub fn check_duration(field: &str, d: f64) -> Result<(), RangeIssue> {
    if d > MAX_DURATION_S {
        return Err(issue(
            field.to_string(),
            format!(
                "{} s is longer than the {MAX_DURATION_S} s (one day) a simulation may run; the seed's longest experiment is the 1000 s chirp of Table 3.3",
                num(d)
            ),
        ));
    }
    Ok(())
}

/// Checks the output rate.
pub fn check_sample_rate(field: &str, rate_hz: f64, duration_s: f64) -> Result<(), RangeIssue> {
    if rate_hz > MAX_SAMPLE_RATE_HZ {
        return Err(issue(
            field.to_string(),
            format!("{} Hz is above the {MAX_SAMPLE_RATE_HZ} Hz a record may be sampled at; a camera records at 20-100 Hz", num(rate_hz)),
        ));
    }
    let samples = rate_hz * duration_s;
    if samples > 5e7 {
        return Err(issue(
            field.to_string(),
            format!("{} Hz over {} s makes {samples:.3e} samples, more than the 5e7 a run keeps in memory; lower the rate or the duration", num(rate_hz), num(duration_s)),
        ));
    }
    Ok(())
}

fn frequency(field: String, f: f64) -> Result<(), RangeIssue> {
    if f > MAX_FREQUENCY_HZ {
        return Err(issue(
            field,
            format!("{} Hz is above the {MAX_FREQUENCY_HZ} Hz an IPMC strip can follow; the seed drives its fins at 0.01-10 Hz", num(f)),
        ));
    }
    Ok(())
}

fn clipped(field: String, peak_v: f64, limit_v: f64, prefix: &str) -> Option<RangeIssue> {
    (peak_v > limit_v).then(|| {
        issue(
            field,
            format!(
                "the drive reaches {} V, beyond the limit of {limit_v} V (`{prefix}.limit_v`): it is clipped to +/-{limit_v} V",
                num(peak_v)
            ),
        )
    })
}

/// Checks one drive; returns the warnings (clipping) or the first range error.
pub fn check_input(prefix: &str, input: &InputConfig) -> Result<Vec<RangeIssue>, RangeIssue> {
    let limit = input.limit_v();
    if limit > MAX_LIMIT_V {
        return Err(issue(
            format!("{prefix}.limit_v"),
            format!("{} V is above the {MAX_LIMIT_V} V accepted; the seed limits its drives to 5 V (ch 5)", num(limit)),
        ));
    }
    let mut warnings = Vec::new();
    match input {
        InputConfig::Sine {
            amplitude_v,
            bias_v,
            frequency_hz,
            ..
        } => {
            frequency(format!("{prefix}.frequency_hz"), *frequency_hz)?;
            let field = if amplitude_v.abs() >= bias_v.abs() {
                "amplitude_v"
            } else {
                "bias_v"
            };
            warnings.extend(clipped(
                format!("{prefix}.{field}"),
                amplitude_v.abs() + bias_v.abs(),
                limit,
                prefix,
            ));
        }
        InputConfig::Step { voltage_v, .. } => {
            warnings.extend(clipped(
                format!("{prefix}.voltage_v"),
                voltage_v.abs(),
                limit,
                prefix,
            ));
        }
        InputConfig::Chirp {
            amplitude_v,
            f0_hz,
            f1_hz,
            ..
        } => {
            frequency(format!("{prefix}.f0_hz"), *f0_hz)?;
            frequency(format!("{prefix}.f1_hz"), *f1_hz)?;
            warnings.extend(clipped(
                format!("{prefix}.amplitude_v"),
                amplitude_v.abs(),
                limit,
                prefix,
            ));
        }
        InputConfig::Schedule { segments, .. } => {
            for (k, s) in segments.iter().enumerate() {
                let p = format!("{prefix}.segments[{k}]");
                frequency(format!("{p}.frequency_hz"), s.frequency_hz)?;
                warnings.extend(clipped(
                    format!("{p}.amplitude_v"),
                    s.amplitude_v.abs() + s.bias_v.abs(),
                    limit,
                    prefix,
                ));
            }
        }
        InputConfig::Series { voltage_v, .. } => {
            let peak = voltage_v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            warnings.extend(clipped(format!("{prefix}.voltage_v"), peak, limit, prefix));
        }
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(amplitude_v: f64, bias_v: f64, frequency_hz: f64) -> InputConfig {
        InputConfig::Sine {
            amplitude_v,
            bias_v,
            frequency_hz,
            start_s: 0.0,
            limit_v: 5.0,
        }
    }

    #[test]
    fn the_seed_drives_pass_without_a_word() {
        assert_eq!(check_input("input", &sine(4.0, 0.0, 2.0)), Ok(vec![]));
        assert_eq!(check_input("input", &sine(3.0, 2.0, 10.0)), Ok(vec![]));
        assert!(check_duration("duration_s", 1000.0).is_ok());
        assert!(check_sample_rate("output.sample_rate_hz", 50.0, 1000.0).is_ok());
    }

    #[test]
    fn absurd_frequencies_and_durations_are_refused() {
        let e = check_input("input", &sine(4.0, 0.0, 1e300)).unwrap_err();
        assert_eq!(e.field, "input.frequency_hz");
        assert!(
            e.message.contains("1e300 Hz is above the 100 Hz"),
            "{}",
            e.message
        );
        let e = check_duration("duration_s", 1e200).unwrap_err();
        assert!(
            e.message.contains("longer than the 86400 s"),
            "{}",
            e.message
        );
        let e = check_sample_rate("output.sample_rate_hz", 1e6, 10.0).unwrap_err();
        assert_eq!(e.field, "output.sample_rate_hz");
        let e = check_sample_rate("output.sample_rate_hz", 5000.0, 80_000.0).unwrap_err();
        assert!(e.message.contains("samples"), "{}", e.message);
    }

    #[test]
    fn a_clipped_drive_is_a_warning_naming_the_field() {
        let w = check_input("input", &sine(1e308, 0.0, 2.0)).unwrap();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].field, "input.amplitude_v");
        assert!(
            w[0].message.contains("clipped to +/-5 V"),
            "{}",
            w[0].message
        );
        let w = check_input("segments[1]", &sine(1.0, 4.5, 2.0)).unwrap();
        assert_eq!(w[0].field, "segments[1].bias_v");
    }
}
