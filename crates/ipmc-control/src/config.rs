//! The `controller:` section of a scenario: one typed configuration per controller family,
//! selected by `kind:`.
//!
//! ```yaml
//! controller:
//!   kind: proportional        # ch 5 (eq 5.2-5.5); or pi (ch 7), decoupling (ch 6), mrac (ch 8)
//!   speed_gain_v_per_mps: 1100
//!   heading_gain_v_per_rad: 50
//! ```

use crate::controller::Controller;
use crate::decoupling::{DecouplingConfig, DecouplingController};
use crate::error::ControlError;
use crate::mrac::{MracConfig, MracController};
use crate::plant::{LinearPlant, NamedPlant, PlantSpec};
use crate::speed_yaw::{PiConfig, ProportionalConfig, SpeedYawController};
use serde::{Deserialize, Serialize};

/// A controller configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerConfig {
    /// Ch 5: `A = K_v e_v + A_ss(v_ref)`, `B = -K_phi e_phi`.
    Proportional(ProportionalConfig),
    /// Ch 7: the ch 5 laws with integral action.
    Pi(PiConfig),
    /// Ch 6: `D = G^{-1} Q (I - Q)^{-1}` from a linear plant.
    Decoupling(DecouplingConfig),
    /// Ch 8: MIMO output-feedback MRAC.
    Mrac(MracConfig),
}

impl ControllerConfig {
    /// The `kind:` tag.
    pub fn kind(&self) -> &'static str {
        match self {
            ControllerConfig::Proportional(_) => "proportional",
            ControllerConfig::Pi(_) => "pi",
            ControllerConfig::Decoupling(_) => "decoupling",
            ControllerConfig::Mrac(_) => "mrac",
        }
    }

    /// The design plant this controller names, parsed (`None` for the ch 5 laws, which need
    /// no plant).
    pub fn plant_spec(&self) -> Option<Result<PlantSpec, ControlError>> {
        match self {
            ControllerConfig::Decoupling(c) => Some(PlantSpec::parse(&c.plant)),
            ControllerConfig::Mrac(c) => Some(PlantSpec::parse(&c.plant)),
            _ => None,
        }
    }

    /// Builds the controller; `field` is the section's path for errors (`controller`) and
    /// `resolve` turns a plant file name into a plant (the command-line tool reads the YAML;
    /// built-in names are resolved here).
    pub fn build_with<E: From<ControlError>>(
        &self,
        field: &str,
        resolve_file: impl FnOnce(&std::path::Path) -> Result<LinearPlant, E>,
    ) -> Result<Box<dyn Controller>, E> {
        let plant = match self.plant_spec() {
            None => None,
            Some(spec) => Some(match spec.map_err(E::from)? {
                PlantSpec::Named(n) => n.plant(),
                PlantSpec::File(p) => resolve_file(&p)?,
            }),
        };
        Ok(self.build(plant.as_ref(), field)?)
    }

    /// Builds the controller with an already resolved plant.
    pub fn build(
        &self,
        plant: Option<&LinearPlant>,
        field: &str,
    ) -> Result<Box<dyn Controller>, ControlError> {
        let need = |kind: &str| {
            plant.ok_or_else(|| ControlError::MissingPlant {
                controller: kind.to_string(),
                known: NamedPlant::known(),
            })
        };
        Ok(match self {
            ControllerConfig::Proportional(c) => {
                Box::new(SpeedYawController::new(c.into(), "proportional", field)?)
            }
            ControllerConfig::Pi(c) => Box::new(SpeedYawController::new(c.into(), "pi", field)?),
            ControllerConfig::Decoupling(c) => {
                Box::new(DecouplingController::new(c, need("decoupling")?, field)?)
            }
            ControllerConfig::Mrac(c) => Box::new(MracController::new(c, need("mrac")?, field)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Measurement, Reference};

    fn parse(text: &str) -> Result<ControllerConfig, serde_yaml::Error> {
        serde_yaml::from_str(text)
    }

    #[test]
    fn every_kind_parses_with_defaults_and_builds() {
        for text in [
            "kind: proportional",
            "kind: pi",
            "kind: decoupling\nplant: seed-eq-8.2",
            "kind: mrac\nplant: seed-eq-8.6",
        ] {
            let cfg = parse(text).unwrap();
            let mut c = cfg
                .build_with::<ControlError>("controller", |_| unreachable!())
                .unwrap();
            let cmd = c
                .step(
                    &Reference {
                        speed_ref_mps: 5e-3,
                        heading_ref_rad: 0.0,
                    },
                    &Measurement::default(),
                    0.01,
                )
                .unwrap();
            assert!(
                cmd.amplitude_v.is_finite() && cmd.frequency_hz == 2.0,
                "{text}"
            );
            assert_eq!(c.name(), cfg.kind());
        }
        let p =
            parse("kind: proportional\nspeed_gain_v_per_mps: 900\nlimits: { amplitude_max_v: 4 }")
                .unwrap();
        match p {
            ControllerConfig::Proportional(c) => {
                assert_eq!(c.speed_gain_v_per_mps, 900.0);
                assert_eq!(c.heading_gain_v_per_rad, 50.0);
                assert_eq!(c.limits.amplitude_max_v, 4.0);
                assert_eq!(c.limits.peak_max_v, Some(5.0));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_configurations_get_clear_errors() {
        let e = parse("kind: proportional\nspeed_gain: 3")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `speed_gain`"), "{e}");
        let e = parse("kind: pid").unwrap_err().to_string();
        assert!(e.contains("unknown variant `pid`"), "{e}");
        let cfg = parse("kind: decoupling\nplant: seed-eq-9").unwrap();
        let e = cfg
            .build_with::<ControlError>("controller", |_| unreachable!())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("unknown plant `seed-eq-9`") && e.contains("seed-eq-8.2"),
            "{e}"
        );
        let cfg = parse("kind: decoupling\nplant: seed-eq-8.2\nspeed_response: { transfer_function: { num: [1], den: [1, 1] } }").unwrap();
        let e = cfg
            .build_with::<ControlError>("controller", |_| unreachable!())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("d11") && e.contains("not proper"), "{e}");
        let cfg = parse("kind: mrac\nplant: seed-eq-8.2\ngamma_speed: -1").unwrap();
        let e = cfg
            .build_with::<ControlError>("controller", |_| unreachable!())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("controller.gamma_speed"), "{e}");
        let cfg = parse("kind: mrac\nplant: seed-eq-8.2\nnormalization: -0.3").unwrap();
        let e = cfg
            .build_with::<ControlError>("controller", |_| unreachable!())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("controller.normalization"), "{e}");
        let e = parse("kind: mrac").unwrap_err().to_string();
        assert!(e.contains("missing field `plant`"), "{e}");
        let cfg = parse("kind: proportional\nlimits: { amplitude_min_v: 2, amplitude_max_v: 1 }")
            .unwrap();
        let e = cfg
            .build(None, "controller")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("controller.limits.amplitude_max_v"), "{e}");
    }
}
