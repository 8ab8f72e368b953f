//! The `model:` section of a scenario: which body, how many elements, and every constant,
//! with the seed's tables as named presets.

use serde::{Deserialize, Serialize};

use crate::error::{require_positive, ModelError};
use crate::params::{ElectricalParams, FinParams, HeadParams, HydroParams};

/// What is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The free-swimming vehicle of ch 4 (head plus fin).
    #[default]
    Vehicle,
    /// The strip clamped at the origin along +x (ch 3).
    Cantilever,
}

/// The fluid around the strip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Medium {
    /// Resistive fin forces and head drag (ch 4.2).
    Water,
    /// No fluid forces (the bench experiments of ch 3 were done in air).
    Air,
}

/// Named parameter sets from the seed's tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The tethered vehicle: head Table 4.1, fin Table 4.2, electrics Table 4.3, 2 elements.
    Tethered,
    /// The autonomous vehicle: head Table 4.4, fin Table 4.2, electrics Table 4.3.
    Autonomous,
    /// The 4.5 cm bench strip clamped in air: Table 3.1, Tables 3.2/3.4, 4 elements.
    BenchStrip,
    /// The bench strip with the vehicle's relaxing electrics of Table 4.3 (fig 3.9-3.12's
    /// relaxation behaviour).
    BenchStripRelaxing,
    /// The 1 cm strip of ch 3.5 (Table 3.5) with C = 3.8e-5 F/m and tau_u = 0.05 s.
    Strip35,
}

impl Preset {
    /// All presets with their scenario names.
    pub const ALL: [(&'static str, Preset); 5] = [
        ("tethered", Preset::Tethered),
        ("autonomous", Preset::Autonomous),
        ("bench-strip", Preset::BenchStrip),
        ("bench-strip-relaxing", Preset::BenchStripRelaxing),
        ("strip-3-5", Preset::Strip35),
    ];

    /// The configuration of this preset.
    pub fn config(self) -> ModelConfig {
        let base = ModelConfig::default();
        match self {
            Preset::Tethered => base,
            Preset::Autonomous => ModelConfig {
                head: HeadParams::table_4_4(),
                ..base
            },
            Preset::BenchStrip => ModelConfig {
                kind: ModelKind::Cantilever,
                elements: 4,
                fin: FinParams::table_3_1(),
                electrical: ElectricalParams::table_3_2_3_4(),
                medium: Some(Medium::Air),
                moment_scale: 1.0,
                ..base
            },
            Preset::BenchStripRelaxing => ModelConfig {
                electrical: ElectricalParams::vehicle_calibrated(),
                ..Preset::BenchStrip.config()
            },
            Preset::Strip35 => {
                let fin = FinParams::table_3_5();
                ModelConfig {
                    kind: ModelKind::Cantilever,
                    elements: 4,
                    fin,
                    electrical: ElectricalParams {
                        capacitance_f: 3.8e-5 * fin.length_m,
                        tau_u_s: 0.05,
                        ..ElectricalParams::table_3_2_3_4()
                    },
                    medium: Some(Medium::Air),
                    moment_scale: 1.0,
                    ..base
                }
            }
        }
    }
}

/// The default of `model.moment_scale`: 1, the constants are used as given (the seed's
/// `K_u` calibration lives in [`crate::params::K_U_CALIBRATION`], inside the default
/// electrical constants, so that a user's own identified `K_u` is not rescaled).
pub const DEFAULT_MOMENT_SCALE: f64 = 1.0;

fn default_elements() -> usize {
    2
}
fn default_true() -> bool {
    true
}
fn default_moment_scale() -> f64 {
    DEFAULT_MOMENT_SCALE
}
fn default_gauss_points() -> usize {
    4
}

/// Everything needed to build a [`crate::dynamics::VehicleModel`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    /// `vehicle` or `cantilever`. Default `vehicle`.
    #[serde(default)]
    pub kind: ModelKind,
    /// Number of finite elements `n`, at least 1. Default 2 (ch 4.4).
    #[serde(default = "default_elements")]
    pub elements: usize,
    /// The head (vehicle only). Default Table 4.1.
    #[serde(default)]
    pub head: HeadParams,
    /// The fin strip. Default Table 4.2.
    #[serde(default)]
    pub fin: FinParams,
    /// Electromechanical constants. Default Table 4.3.
    #[serde(default)]
    pub electrical: ElectricalParams,
    /// Hydrodynamic coefficients. Default eq 4.17-4.20 (resolved).
    #[serde(default)]
    pub hydro: HydroParams,
    /// `water` or `air`. Default: water for a vehicle, air for a cantilever.
    #[serde(default)]
    pub medium: Option<Medium>,
    /// Keep the velocity-product terms of the Lagrange equations (`true`), or drop them as
    /// the seed's eq 4.9 does (`false`, for comparison only: it breaks energy conservation).
    /// Default true.
    #[serde(default = "default_true")]
    pub velocity_terms: bool,
    /// Multiplies the moment path `K_u` of every element (a what-if knob; the diagnosis
    /// effect `moment_gain` uses it). Default 1.
    #[serde(default = "default_moment_scale")]
    pub moment_scale: f64,
    /// Gauss-Legendre points per element for the mass matrix and the fluid forces
    /// (eq 3.13, 4.13), 1 to 6. Default 4.
    #[serde(default = "default_gauss_points")]
    pub gauss_points: usize,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            kind: ModelKind::Vehicle,
            elements: default_elements(),
            head: HeadParams::default(),
            fin: FinParams::default(),
            electrical: ElectricalParams::default(),
            hydro: HydroParams::default(),
            medium: None,
            velocity_terms: true,
            moment_scale: DEFAULT_MOMENT_SCALE,
            gauss_points: default_gauss_points(),
        }
    }
}

impl ModelConfig {
    /// The medium in effect (the default depends on the kind).
    pub fn medium(&self) -> Medium {
        self.medium.unwrap_or(match self.kind {
            ModelKind::Vehicle => Medium::Water,
            ModelKind::Cantilever => Medium::Air,
        })
    }

    /// Checks every field; errors name the field's path under `model.`.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.elements == 0 || self.elements > 32 {
            return Err(ModelError::invalid(
                "model.elements",
                self.elements as f64,
                "must be between 1 and 32",
            ));
        }
        if !(1..=6).contains(&self.gauss_points) {
            return Err(ModelError::invalid(
                "model.gauss_points",
                self.gauss_points as f64,
                "must be between 1 and 6",
            ));
        }
        require_positive("model.moment_scale", self.moment_scale)?;
        self.head.validate("model.head")?;
        self.fin.validate("model.fin")?;
        self.electrical.validate("model.electrical")?;
        self.hydro.validate("model.hydro")?;
        Ok(())
    }
}
