//! The part of a scenario file that identification produces:
//! `model: { electrical: {...}, hydro: {...} }`, built from the real parameter structs so
//! the keys cannot drift from what a scenario accepts.
//!
//! The structs deliberately accept unknown keys when read, so a whole scenario file (with
//! `vehicle:`, `input:`, ... beside `model:`, and `fin:` or `head:` inside it) can serve
//! as the base of an identification.

use serde::{Deserialize, Serialize};

use crate::params::{ElectricalParams, HydroParams};

/// `model:` of a scenario, with the blocks identification fills.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelSnippet {
    /// RC and moment constants (eq 2.1-2.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub electrical: Option<ElectricalParams>,
    /// Fin coefficient fits and head drag (eq 4.17-4.20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hydro: Option<HydroParams>,
}

/// A scenario fragment holding only `model:`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ScenarioSnippet {
    /// The model block.
    #[serde(default)]
    pub model: ModelSnippet,
}

impl ScenarioSnippet {
    /// A snippet with an electrical block.
    pub fn electrical(p: ElectricalParams) -> Self {
        Self {
            model: ModelSnippet {
                electrical: Some(p),
                hydro: None,
            },
        }
    }

    /// A snippet with a hydro block.
    pub fn hydro(p: HydroParams) -> Self {
        Self {
            model: ModelSnippet {
                electrical: None,
                hydro: Some(p),
            },
        }
    }
}
