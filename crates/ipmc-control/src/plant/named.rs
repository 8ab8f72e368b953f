//! The seed's printed plants, as named plants a scenario can refer to.
//!
//! - `seed-eq-8.2`: eq 8.2-8.4 (the same entries as eq 6.1, 6.3, 6.5), the plant chapters 6
//!   and 8 design for: `G11 = 0.002176/(12.3 s^2 + 7.8955 s + 1)`,
//!   `G12 = -0.00094248 s/(s^2 + 0.5 s + 0.3948)`, `G21 = 0`,
//!   `G22 = (0.1098 s + 0.03278)/(s^2 + 0.5738 s + 0.08212)`.
//! - `seed-eq-6.2`: the same with G11 identified at 3.5 V (eq 6.2),
//!   `0.0023827/(0.005 s^2 + 5.03 s + 1)`.
//! - `seed-eq-8.6`: the plant the printed realization of eq 8.6 actually encodes. Its first
//!   block, `[[-1006, -1.25], [160, 0]]` with `B = 4`, `C = 0.68012` (the printed `-12.5` and
//!   `6.8012` are off by a factor of ten, as the printed `B_o11 = 435.28 = 0.68012 * 160 * 4`
//!   shows), is `435.2/(s^2 + 1006 s + 200)` in mm/s per volt, that is eq 6.1's gain 0.002176
//!   over eq 6.2's denominator `0.005 s^2 + 5.03 s + 1`. Chapter 8's simulation (fig 8.1)
//!   ran on this faster G11; G12 and G22 are those of eq 8.3-8.4.
//!
//! Units: speed in m/s, heading in rad, amplitude and bias in volts.

use super::linear::{LinearPlant, LinearPlantConfig, TfConfig};
use crate::error::ControlError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A plant printed in the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NamedPlant {
    /// Eq 8.2-8.4 (= eq 6.1, 6.3, 6.5).
    #[serde(rename = "seed-eq-8.2")]
    SeedEq8_2,
    /// Eq 8.2-8.4 with G11 at 3.5 V amplitude (eq 6.2).
    #[serde(rename = "seed-eq-6.2")]
    SeedEq6_2,
    /// The plant behind the printed realization of eq 8.6 (eq 6.1's gain, eq 6.2's poles).
    #[serde(rename = "seed-eq-8.6")]
    SeedEq8_6,
}

impl NamedPlant {
    /// Every named plant.
    pub const ALL: [NamedPlant; 3] = [
        NamedPlant::SeedEq8_2,
        NamedPlant::SeedEq6_2,
        NamedPlant::SeedEq8_6,
    ];

    /// The name used in scenarios.
    pub fn name(self) -> &'static str {
        match self {
            NamedPlant::SeedEq8_2 => "seed-eq-8.2",
            NamedPlant::SeedEq6_2 => "seed-eq-6.2",
            NamedPlant::SeedEq8_6 => "seed-eq-8.6",
        }
    }

    /// Looks a name up.
    pub fn from_name(name: &str) -> Option<NamedPlant> {
        NamedPlant::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The names, for error messages.
    pub fn known() -> String {
        NamedPlant::ALL
            .iter()
            .map(|p| format!("`{}`", p.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The plant file form.
    pub fn config(self) -> LinearPlantConfig {
        let g11 = match self {
            NamedPlant::SeedEq8_2 => TfConfig {
                num: vec![0.002176],
                den: vec![12.3, 7.8955, 1.0],
            },
            NamedPlant::SeedEq6_2 => TfConfig {
                num: vec![0.0023827],
                den: vec![0.005, 5.03, 1.0],
            },
            NamedPlant::SeedEq8_6 => TfConfig {
                num: vec![0.002176],
                den: vec![0.005, 5.03, 1.0],
            },
        };
        let description = match self {
            NamedPlant::SeedEq8_2 => "seed eq 8.2-8.4 (eq 6.1, 6.3, 6.5): G11 identified at 2.5 V",
            NamedPlant::SeedEq6_2 => "seed eq 6.2 (G11 at 3.5 V) with eq 6.3 and 6.5",
            NamedPlant::SeedEq8_6 => {
                "plant behind the seed's printed realization eq 8.6: eq 6.1 gain over eq 6.2 poles"
            }
        };
        LinearPlantConfig {
            description: description.to_string(),
            g11,
            g12: TfConfig {
                num: vec![-0.00094248, 0.0],
                den: vec![1.0, 0.5, 0.3948],
            },
            g21: TfConfig::zero(),
            g22: TfConfig {
                num: vec![0.1098, 0.03278],
                den: vec![1.0, 0.5738, 0.08212],
            },
            identification: None,
        }
    }

    /// The validated plant.
    pub fn plant(self) -> LinearPlant {
        // The built-in coefficients are valid by construction (checked by a test).
        match LinearPlant::from_config(&self.config(), self.name()) {
            Ok(p) => p,
            Err(e) => unreachable!("built-in plant {} is invalid: {e}", self.name()),
        }
    }
}

/// Where a controller's design plant comes from: a built-in name or a plant file.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantSpec {
    /// One of the seed's printed plants.
    Named(NamedPlant),
    /// A plant YAML file (as written by `ipmc identify plant`), relative to the scenario.
    File(PathBuf),
}

impl PlantSpec {
    /// Parses the `plant:` field of a controller: a built-in name, or a path ending in
    /// `.yaml`/`.yml`; anything else is an unknown plant.
    pub fn parse(text: &str) -> Result<PlantSpec, ControlError> {
        if let Some(p) = NamedPlant::from_name(text) {
            return Ok(PlantSpec::Named(p));
        }
        let lower = text.to_ascii_lowercase();
        if lower.ends_with(".yaml") || lower.ends_with(".yml") {
            return Ok(PlantSpec::File(PathBuf::from(text)));
        }
        Err(ControlError::UnknownPlant {
            name: text.to_string(),
            known: NamedPlant::known(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_plants_are_valid_and_match_the_seed() {
        for p in NamedPlant::ALL {
            let plant = p.plant();
            assert!(plant.entry(1, 0).is_zero());
        }
        let g = NamedPlant::SeedEq8_2.plant();
        // Steady-state gains quoted after eq 6.2 and eq 6.4 (G12(0) = 0).
        assert!((g.entry(0, 0).dc_gain() - 0.002176).abs() < 1e-12);
        assert_eq!(g.entry(0, 1).dc_gain(), 0.0);
        assert!((g.entry(1, 1).dc_gain() - 0.03278 / 0.08212).abs() < 1e-12);
        assert!((NamedPlant::SeedEq6_2.plant().entry(0, 0).dc_gain() - 0.0023827).abs() < 1e-12);
        // Minimal order 6 (eq 8.5: X in R^6).
        assert_eq!(g.state_space().unwrap().order(), 6);
    }

    #[test]
    fn plant_spec_parsing() {
        assert_eq!(
            PlantSpec::parse("seed-eq-8.2").unwrap(),
            PlantSpec::Named(NamedPlant::SeedEq8_2)
        );
        assert_eq!(
            PlantSpec::parse("runs/plant.yaml").unwrap(),
            PlantSpec::File("runs/plant.yaml".into())
        );
        let err = PlantSpec::parse("seed-eq-9.9").unwrap_err().to_string();
        assert!(
            err.contains("unknown plant `seed-eq-9.9`") && err.contains("seed-eq-8.2"),
            "{err}"
        );
    }
}
