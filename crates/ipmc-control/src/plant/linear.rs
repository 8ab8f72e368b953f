//! The linear speed and heading plant `y = G u` of eq 6.6 and 8.1: inputs `u = [A, B]` (the
//! amplitude and bias of the fin voltage, volts), outputs `y = [v_h, phi]` (speed in m/s and
//! heading in rad), each entry a continuous-time transfer function.
//!
//! A plant is data: a [`LinearPlantConfig`] (the `plant.yaml` that `ipmc identify plant`
//! writes) or one of the seed's printed plants ([`NamedPlant`]); no controller carries a
//! plant of its own.

use crate::error::ControlError;
use crate::lti::{StateSpace, Tf, TfMatrix, MINREAL_TOL};
use serde::{Deserialize, Serialize};

/// One transfer function of a plant file, coefficients in descending powers of `s` as the
/// seed and MATLAB print them (`12.3 s^2 + 7.8955 s + 1` is `[12.3, 7.8955, 1.0]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TfConfig {
    /// Numerator coefficients, descending powers of s (`[0.0]` for a zero entry).
    pub num: Vec<f64>,
    /// Denominator coefficients, descending powers of s.
    pub den: Vec<f64>,
}

impl TfConfig {
    /// The zero transfer function, `0/1`.
    pub fn zero() -> Self {
        TfConfig {
            num: vec![0.0],
            den: vec![1.0],
        }
    }

    /// From a typed transfer function.
    pub fn from_tf(g: &Tf) -> Self {
        TfConfig {
            num: g.num().descending(),
            den: g.den().descending(),
        }
    }

    /// Checks the coefficients and builds the transfer function; `field` names it in errors.
    pub fn to_tf(&self, field: &str) -> Result<Tf, ControlError> {
        for (name, c) in [("num", &self.num), ("den", &self.den)] {
            if c.is_empty() {
                return Err(ControlError::invalid(
                    format!("{field}.{name}"),
                    "[]",
                    "give at least one coefficient (descending powers of s)",
                ));
            }
            if let Some(bad) = c.iter().find(|x| !x.is_finite()) {
                return Err(ControlError::invalid(
                    format!("{field}.{name}"),
                    bad,
                    "coefficients must be finite numbers",
                ));
            }
        }
        let g = Tf::from_descending(&self.num, &self.den).map_err(|_| {
            ControlError::invalid(
                format!("{field}.den"),
                format!("{:?}", self.den),
                "the denominator must not be zero",
            )
        })?;
        if !g.is_strictly_proper() {
            return Err(ControlError::invalid(
                format!("{field}.num"),
                format!("{:?}", self.num),
                format!(
                    "a plant entry must be strictly proper (numerator degree below the denominator's {}): a fin cannot change the speed or heading instantly",
                    g.den().degree().unwrap_or(0)
                ),
            ));
        }
        Ok(g)
    }
}

fn zero_tf() -> TfConfig {
    TfConfig::zero()
}

/// How well an identified entry reproduces the nonlinear model's step response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryFit {
    /// Normalized fit, `100 (1 - |y - y_hat| / |y - mean(y)|)`, percent (100 is perfect).
    pub fit_percent: f64,
    /// The step the entry was identified from, volts.
    pub step_v: f64,
}

/// What `ipmc identify plant` records about the experiments behind a plant file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentificationSummary {
    /// The scenario the nonlinear model came from.
    pub scenario: String,
    /// Fit of G11 (amplitude to speed).
    pub g11: EntryFit,
    /// Fit of G12 (bias to speed).
    pub g12: EntryFit,
    /// Fit of G22 (bias to heading).
    pub g22: EntryFit,
}

/// A plant file (`plant.yaml`): the four entries of eq 6.6 with their units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearPlantConfig {
    /// Where the plant came from (free text, shown in reports). Default: empty.
    #[serde(default)]
    pub description: String,
    /// Amplitude to speed, (m/s)/V (eq 6.1).
    pub g11: TfConfig,
    /// Bias to speed, (m/s)/V (eq 6.3).
    pub g12: TfConfig,
    /// Amplitude to heading, rad/V; zero in the seed (eq 6.6). Default: zero.
    #[serde(default = "zero_tf")]
    pub g21: TfConfig,
    /// Bias to heading, rad/V (eq 6.5).
    pub g22: TfConfig,
    /// The experiments and fit quality, when the plant was identified. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<IdentificationSummary>,
}

/// A validated 2x2 linear plant.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlant {
    /// Where the plant came from.
    pub description: String,
    g: TfMatrix,
}

impl LinearPlant {
    /// Validates a plant file; `field` is the prefix for error paths (`plant` or
    /// `controller.plant`).
    pub fn from_config(cfg: &LinearPlantConfig, field: &str) -> Result<Self, ControlError> {
        let p = |name: &str| {
            if field.is_empty() {
                name.to_string()
            } else {
                format!("{field}.{name}")
            }
        };
        let g11 = cfg.g11.to_tf(&p("g11"))?;
        let g12 = cfg.g12.to_tf(&p("g12"))?;
        let g21 = cfg.g21.to_tf(&p("g21"))?;
        let g22 = cfg.g22.to_tf(&p("g22"))?;
        LinearPlant::new(cfg.description.clone(), [g11, g12, g21, g22])
    }

    /// Builds from the entries `[G11, G12, G21, G22]`.
    pub fn new(description: String, entries: [Tf; 4]) -> Result<Self, ControlError> {
        for (k, e) in entries.iter().enumerate() {
            if !e.is_strictly_proper() {
                return Err(ControlError::invalid(
                    format!("g{}{}", k / 2 + 1, k % 2 + 1),
                    e.pretty(),
                    "a plant entry must be strictly proper",
                ));
            }
        }
        let g = TfMatrix::new(2, 2, entries.to_vec())?;
        Ok(LinearPlant { description, g })
    }

    /// The transfer matrix `G(s)`.
    pub fn tf(&self) -> &TfMatrix {
        &self.g
    }

    /// Entry `(i, j)`, zero-based (output i: 0 speed, 1 heading; input j: 0 amplitude, 1 bias).
    pub fn entry(&self, i: usize, j: usize) -> &Tf {
        self.g.get(i, j)
    }

    /// The plant file form.
    pub fn to_config(&self) -> LinearPlantConfig {
        LinearPlantConfig {
            description: self.description.clone(),
            g11: TfConfig::from_tf(self.entry(0, 0)),
            g12: TfConfig::from_tf(self.entry(0, 1)),
            g21: TfConfig::from_tf(self.entry(1, 0)),
            g22: TfConfig::from_tf(self.entry(1, 1)),
            identification: None,
        }
    }

    /// A minimal state-space realization (eq 8.5).
    pub fn state_space(&self) -> Result<StateSpace, ControlError> {
        Ok(StateSpace::from_tf_matrix(&self.g, "G")?.minimal(MINREAL_TOL))
    }

    /// The same plant with each entry's gain multiplied (`[k11, k12, k21, k22]`), for
    /// robustness studies (MRAC with the plant's gains off by 50 %).
    pub fn with_gains_scaled(&self, k: [f64; 4]) -> Result<LinearPlant, ControlError> {
        let e = [0, 1, 2, 3].map(|n| self.g.entries()[n].scale(k[n]));
        LinearPlant::new(format!("{} (gains scaled by {:?})", self.description, k), e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_entries_are_named() {
        let mut cfg = super::super::named::NamedPlant::SeedEq8_2.config();
        cfg.g22.num = vec![1.0, 0.0, 0.0];
        let err = LinearPlant::from_config(&cfg, "plant").unwrap_err();
        assert!(err.to_string().contains("plant.g22.num"), "{err}");
        cfg.g22.num = vec![f64::NAN];
        assert!(LinearPlant::from_config(&cfg, "plant")
            .unwrap_err()
            .to_string()
            .contains("finite"));
        cfg.g22 = TfConfig {
            num: vec![1.0],
            den: vec![0.0],
        };
        assert!(LinearPlant::from_config(&cfg, "plant")
            .unwrap_err()
            .to_string()
            .contains("plant.g22.den"));
    }
}
