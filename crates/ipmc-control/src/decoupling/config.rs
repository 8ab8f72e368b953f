//! Configuration of the decoupling controller (`kind: decoupling`, ch 6).

use super::design::DesiredResponseConfig;
use crate::controller::LimitsConfig;
use crate::error::{require_finite, require_positive, ControlError};
use crate::lti::Discretization;
use serde::{Deserialize, Serialize};

fn limits() -> LimitsConfig {
    LimitsConfig::decoupling_default()
}

fn yes() -> bool {
    true
}

fn two_hz() -> f64 {
    2.0
}

/// `kind: decoupling`: `D = G^{-1} Q (I - Q)^{-1}` designed from a plant (eq 6.13).
///
/// ```yaml
/// controller:
///   kind: decoupling
///   plant: seed-eq-8.2            # or plant.yaml from `ipmc identify plant`
///   speed_response: { second_order: { omega_n_sq_rad2_per_s2: 2, damping_ratio: 1 } }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecouplingConfig {
    /// The design plant: a built-in name (`seed-eq-8.2`, `seed-eq-6.2`, `seed-eq-8.6`) or a
    /// plant YAML file relative to the scenario. Required.
    pub plant: String,
    /// Desired closed loop of the speed, `q11`. Default eq 6.17 (`omega_n^2 = 2`, `zeta = 1`).
    #[serde(default)]
    pub speed_response: DesiredResponseConfig,
    /// Desired closed loop of the heading, `q22`. Default eq 6.17.
    #[serde(default)]
    pub heading_response: DesiredResponseConfig,
    /// Voltage limits. Default ch 6.3: amplitude 0..4 V, bias within 0.5 V.
    #[serde(default = "limits")]
    pub limits: LimitsConfig,
    /// Discretization of D at the sample period: `tustin` (default) or `zoh`.
    #[serde(default)]
    pub discretization: Discretization,
    /// Observer-form anti-windup under saturation. Default true.
    #[serde(default = "yes")]
    pub anti_windup: bool,
    /// Frequency of the fin voltage, Hz. Default 2.
    #[serde(default = "two_hz")]
    pub frequency_hz: f64,
}

impl DecouplingConfig {
    /// A configuration with the seed's defaults for the given plant.
    pub fn for_plant(plant: &str) -> Self {
        DecouplingConfig {
            plant: plant.to_string(),
            speed_response: DesiredResponseConfig::default(),
            heading_response: DesiredResponseConfig::default(),
            limits: limits(),
            discretization: Discretization::default(),
            anti_windup: true,
            frequency_hz: 2.0,
        }
    }

    /// Checks the scalar fields.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        require_positive(&format!("{field}.frequency_hz"), self.frequency_hz)?;
        require_finite(&format!("{field}.frequency_hz"), self.frequency_hz)?;
        self.limits.validate(&format!("{field}.limits"))
    }
}
