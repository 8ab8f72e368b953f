//! Configuration of the speed and yaw controllers of ch 5 (`kind: proportional`) and of the
//! PI variant used for path following in ch 7 (`kind: pi`).

use super::steady_amplitude::SteadyAmplitudeConfig;
use crate::controller::LimitsConfig;
use crate::error::{require_finite, require_non_negative, require_positive, ControlError};
use serde::{Deserialize, Serialize};

/// The sign of the heading change that a positive bias produces on the vehicle.
///
/// Eq 5.4 writes `B = -K_phi e_phi`; with this library's `e = ref - y` (eq 6.8) the yaw law
/// is `B = sign * K_phi (phi_ref - phi)`, which is eq 5.4 with the seed's
/// `e_phi = phi - phi_ref` for a plant whose heading grows with the bias (`positive`, as the
/// identified G22 of eq 6.5 does).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HeadingResponse {
    /// A positive bias turns the vehicle to larger heading (eq 6.5: G22(0) > 0).
    #[default]
    Positive,
    /// A positive bias turns the vehicle to smaller heading.
    Negative,
}

impl HeadingResponse {
    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            HeadingResponse::Positive => 1.0,
            HeadingResponse::Negative => -1.0,
        }
    }
}

fn k_v() -> f64 {
    1100.0
}

fn k_phi() -> f64 {
    50.0
}

fn two_hz() -> f64 {
    2.0
}

fn ki_v() -> f64 {
    100.0
}

fn ki_phi() -> f64 {
    10.0
}

/// The PI law's amplitude reserve under the peak limit, V: about `A_ss` at the slowest speed
/// eq 5.3 covers (0.988 V at 1.86 mm/s), so a saturated bias never slows the fin below the
/// slowest swimming the seed's feed-forward describes (docs/control.md, "Voltage allocation").
pub const PI_AMPLITUDE_RESERVE_V: f64 = 1.0;

fn pi_reserve() -> f64 {
    PI_AMPLITUDE_RESERVE_V
}

fn tracking_time() -> Option<f64> {
    Some(1.0)
}

/// `kind: proportional`: eq 5.2 and 5.4 with the gains of ch 5.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProportionalConfig {
    /// Speed gain `K_v`, V per (m/s). Default 1100 (ch 5.2).
    #[serde(default = "k_v")]
    pub speed_gain_v_per_mps: f64,
    /// Heading gain `K_phi`, V per rad. Default 50 (ch 5.2).
    #[serde(default = "k_phi")]
    pub heading_gain_v_per_rad: f64,
    /// The steady-state amplitude map `A_ss(v_ref)`. Default eq 5.3.
    #[serde(default)]
    pub steady_amplitude: SteadyAmplitudeConfig,
    /// Which way a positive bias turns the vehicle. Default `positive` (eq 6.5).
    #[serde(default)]
    pub heading_response: HeadingResponse,
    /// Voltage limits. Default: amplitude 0..5 V, peak `|A| + |B|` 5 V (ch 5).
    #[serde(default)]
    pub limits: LimitsConfig,
    /// Amplitude the bias may not take from the speed law under the peak limit, V (up to
    /// what the speed law asks for). Default 0: the bias-first saturation of fig 5.7 as
    /// printed; the `pi` law of ch 7 keeps 1 V (docs/control.md, "Voltage allocation").
    #[serde(default)]
    pub amplitude_reserve_v: f64,
    /// Frequency of the fin voltage, Hz. Default 2.
    #[serde(default = "two_hz")]
    pub frequency_hz: f64,
}

impl Default for ProportionalConfig {
    fn default() -> Self {
        ProportionalConfig {
            speed_gain_v_per_mps: k_v(),
            heading_gain_v_per_rad: k_phi(),
            steady_amplitude: SteadyAmplitudeConfig::default(),
            heading_response: HeadingResponse::default(),
            limits: LimitsConfig::default(),
            amplitude_reserve_v: 0.0,
            frequency_hz: two_hz(),
        }
    }
}

/// `kind: pi`: the PI variant used for path following in ch 7 (same proportional gains and
/// feed-forward as ch 5, plus integral action with anti-windup against the allocated
/// voltages, and an amplitude reserve under the peak limit so the fin keeps beating while
/// the bias is saturated).
///
/// The seed does not print its integral gains. The defaults were chosen on the printed plant
/// (eq 8.2-8.4): they bring the speed error under 0.05 % and the heading error under 0.01 %
/// (from 0.5 % and 4.8 % with the P laws) and add about one point of speed overshoot (13 %
/// instead of 12 %); larger speed gains (300-500 V/m) push the overshoot to 17-22 %.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PiConfig {
    /// Speed gain `K_v`, V per (m/s). Default 1100.
    #[serde(default = "k_v")]
    pub speed_gain_v_per_mps: f64,
    /// Speed integral gain, V per m (V per (m/s) per s). Default 100.
    #[serde(default = "ki_v")]
    pub speed_integral_gain_v_per_m: f64,
    /// Heading gain `K_phi`, V per rad. Default 50.
    #[serde(default = "k_phi")]
    pub heading_gain_v_per_rad: f64,
    /// Heading integral gain, V per (rad s). Default 10.
    #[serde(default = "ki_phi")]
    pub heading_integral_gain_v_per_rad_s: f64,
    /// The steady-state amplitude map. Default eq 5.3.
    #[serde(default)]
    pub steady_amplitude: SteadyAmplitudeConfig,
    /// Which way a positive bias turns the vehicle. Default `positive`.
    #[serde(default)]
    pub heading_response: HeadingResponse,
    /// Voltage limits. Default: amplitude 0..5 V, peak 5 V.
    #[serde(default)]
    pub limits: LimitsConfig,
    /// Amplitude the bias may not take from the speed law under the peak limit, V (up to
    /// what the speed law asks for). Default 1, about `A_ss` at the slowest speed of eq 5.3
    /// (0.988 V at 1.86 mm/s): with the 5 V peak the bias saturates at 4 V while the vehicle
    /// swims, and the fin keeps beating, which it must to turn the vehicle (docs/control.md,
    /// "Voltage allocation"). 0 gives the bias-first order of fig 5.7.
    #[serde(default = "pi_reserve")]
    pub amplitude_reserve_v: f64,
    /// Tracking time constant `T_t` of the heading integrator's back-calculation, s: while
    /// the bias is clipped, the part of the request the integrator put above the allocated
    /// bias bleeds out at the rate `(requested - allocated) / T_t` (never past a zero
    /// integral). Default 1 s, shorter than the integral time `K_phi / K_iphi` = 5 s; `null`
    /// leaves conditional integration alone, the anti-windup before this option existed.
    #[serde(default = "tracking_time")]
    pub anti_windup_time_s: Option<f64>,
    /// Frequency of the fin voltage, Hz. Default 2.
    #[serde(default = "two_hz")]
    pub frequency_hz: f64,
}

impl Default for PiConfig {
    fn default() -> Self {
        PiConfig {
            speed_gain_v_per_mps: k_v(),
            speed_integral_gain_v_per_m: ki_v(),
            heading_gain_v_per_rad: k_phi(),
            heading_integral_gain_v_per_rad_s: ki_phi(),
            steady_amplitude: SteadyAmplitudeConfig::default(),
            heading_response: HeadingResponse::default(),
            limits: LimitsConfig::default(),
            amplitude_reserve_v: pi_reserve(),
            anti_windup_time_s: tracking_time(),
            frequency_hz: two_hz(),
        }
    }
}

/// The gains both kinds reduce to.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedYawGains {
    /// `K_v`, V/(m/s).
    pub kp_speed: f64,
    /// Integral speed gain, V/m.
    pub ki_speed: f64,
    /// `K_phi`, V/rad.
    pub kp_heading: f64,
    /// Integral heading gain, V/(rad s).
    pub ki_heading: f64,
    /// The feed-forward map.
    pub steady: SteadyAmplitudeConfig,
    /// +1 or -1.
    pub heading_sign: f64,
    /// Limits.
    pub limits: LimitsConfig,
    /// Amplitude reserve under the peak limit, V.
    pub amplitude_reserve_v: f64,
    /// Back-calculation tracking time `T_t`, s, or none (conditional integration only).
    pub anti_windup_time_s: Option<f64>,
    /// Fin frequency, Hz.
    pub frequency_hz: f64,
}

impl SpeedYawGains {
    /// Validates; `field` is the section path (`controller`).
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        require_non_negative(&format!("{field}.speed_gain_v_per_mps"), self.kp_speed)?;
        require_non_negative(
            &format!("{field}.speed_integral_gain_v_per_m"),
            self.ki_speed,
        )?;
        require_non_negative(&format!("{field}.heading_gain_v_per_rad"), self.kp_heading)?;
        require_non_negative(
            &format!("{field}.heading_integral_gain_v_per_rad_s"),
            self.ki_heading,
        )?;
        require_non_negative(
            &format!("{field}.amplitude_reserve_v"),
            self.amplitude_reserve_v,
        )?;
        if let Some(p) = self.limits.peak_max_v {
            if self.amplitude_reserve_v >= p {
                return Err(ControlError::invalid(
                    format!("{field}.amplitude_reserve_v"),
                    self.amplitude_reserve_v,
                    format!(
                        "must be below limits.peak_max_v = {p} V, or the heading law has no bias left"
                    ),
                ));
            }
        }
        if let Some(t) = self.anti_windup_time_s {
            require_positive(&format!("{field}.anti_windup_time_s"), t)?;
            require_finite(&format!("{field}.anti_windup_time_s"), t)?;
        }
        require_positive(&format!("{field}.frequency_hz"), self.frequency_hz)?;
        require_finite(&format!("{field}.frequency_hz"), self.frequency_hz)?;
        self.steady.validate(&format!("{field}.steady_amplitude"))?;
        self.limits.validate(&format!("{field}.limits"))
    }
}

impl From<&ProportionalConfig> for SpeedYawGains {
    fn from(c: &ProportionalConfig) -> Self {
        SpeedYawGains {
            kp_speed: c.speed_gain_v_per_mps,
            ki_speed: 0.0,
            kp_heading: c.heading_gain_v_per_rad,
            ki_heading: 0.0,
            steady: c.steady_amplitude.clone(),
            heading_sign: c.heading_response.sign(),
            limits: c.limits,
            amplitude_reserve_v: c.amplitude_reserve_v,
            anti_windup_time_s: None,
            frequency_hz: c.frequency_hz,
        }
    }
}

impl From<&PiConfig> for SpeedYawGains {
    fn from(c: &PiConfig) -> Self {
        SpeedYawGains {
            kp_speed: c.speed_gain_v_per_mps,
            ki_speed: c.speed_integral_gain_v_per_m,
            kp_heading: c.heading_gain_v_per_rad,
            ki_heading: c.heading_integral_gain_v_per_rad_s,
            steady: c.steady_amplitude.clone(),
            heading_sign: c.heading_response.sign(),
            limits: c.limits,
            amplitude_reserve_v: c.amplitude_reserve_v,
            anti_windup_time_s: c.anti_windup_time_s,
            frequency_hz: c.frequency_hz,
        }
    }
}
