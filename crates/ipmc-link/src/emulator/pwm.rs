//! The 8-bit PWM approximation of the drive sine, as the vehicle's ATmega328 produces it.
//!
//! The firmware (seed ch 4.5.2) has no DAC: a timer interrupt updates the duty cycle of an 8-bit
//! PWM output at a fixed sample rate from a sine computed with a phase accumulator, and an
//! H-bridge switches the fin between `+V_s` and `-V_s`. Averaged over one PWM period (tens of
//! kilohertz, far above the fin's RC corner) the fin sees
//!
//! ```text
//! v = V_s (2 d / 255 - 1),   d = round((v_target / V_s + 1) 255 / 2),   d in 0 ..= 255
//! ```
//!
//! held constant between sample instants: a staircase with steps of `2 V_s / 255` (47 mV from
//! the seed vehicle's 6 V of batteries). The target is saturated at the IPMC limit before quantising, and a level
//! that rounds past the limit is moved one step towards zero.

/// The PWM output stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pwm8 {
    /// Supply (H-bridge) voltage, V.
    pub supply_v: f64,
    /// Duty-cycle update rate, Hz.
    pub sample_rate_hz: f64,
    /// Largest output magnitude, V (5 for the IPMC).
    pub max_output_v: f64,
}

impl Pwm8 {
    /// The duty code (0 ..= 255) for a target voltage.
    pub fn duty(&self, target_v: f64) -> u8 {
        if self.supply_v.is_nan() || self.supply_v <= 0.0 || !target_v.is_finite() {
            return 128;
        }
        let limit = self.max_output_v.min(self.supply_v);
        let v = target_v.clamp(-limit, limit);
        let mut d = ((v / self.supply_v + 1.0) * 127.5)
            .round()
            .clamp(0.0, 255.0) as u8;
        // Rounding may land one step beyond the limit; step back towards zero.
        let level = |d: u8| self.supply_v * (2.0 * f64::from(d) / 255.0 - 1.0);
        if level(d) > limit + 1e-12 {
            d -= 1;
        } else if level(d) < -limit - 1e-12 {
            d += 1;
        }
        d
    }

    /// The averaged output voltage of a duty code.
    pub fn level_v(&self, duty: u8) -> f64 {
        self.supply_v * (2.0 * f64::from(duty) / 255.0 - 1.0)
    }

    /// The staircase: the instant of the sample in force at `t_s`.
    pub fn sample_instant(&self, t_s: f64) -> f64 {
        if self.sample_rate_hz > 0.0 {
            (t_s * self.sample_rate_hz).floor() / self.sample_rate_hz
        } else {
            t_s
        }
    }

    /// The quantisation step, V.
    pub fn step_v(&self) -> f64 {
        2.0 * self.supply_v / 255.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pwm() -> Pwm8 {
        Pwm8 {
            supply_v: 7.4,
            sample_rate_hz: 500.0,
            max_output_v: 5.0,
        }
    }

    #[test]
    fn quantisation_error_is_at_most_half_a_step() {
        let p = pwm();
        for k in -500..=500 {
            let v = f64::from(k) * 0.01;
            let out = p.level_v(p.duty(v));
            // Near the 5 V limit a level that rounds past it is moved one step inwards.
            let tolerance = if v.abs() > 5.0 - p.step_v() / 2.0 {
                p.step_v()
            } else {
                p.step_v() / 2.0
            };
            assert!((out - v).abs() <= tolerance + 1e-9, "{v} -> {out}");
            assert!(out.abs() <= 5.0 + 1e-12);
        }
    }

    #[test]
    fn saturates_at_the_ipmc_limit_and_the_supply() {
        let p = pwm();
        assert!(p.level_v(p.duty(9.0)) <= 5.0);
        assert!(p.level_v(p.duty(9.0)) > 5.0 - p.step_v());
        let weak = Pwm8 { supply_v: 3.7, ..p };
        assert!((weak.level_v(weak.duty(5.0)) - 3.7).abs() < 1e-12);
        assert_eq!(p.duty(f64::NAN), 128);
    }

    #[test]
    fn staircase_holds_between_samples() {
        let p = pwm();
        assert_eq!(p.sample_instant(0.0031), 0.002);
        assert_eq!(p.sample_instant(0.004), 0.004);
    }
}
