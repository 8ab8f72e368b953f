//! What a calibration takes and gives: its options, the catalog's parameter mismatches,
//! each calibrated parameter with its status, the calibration report, and the merge of
//! calibrated factors into a scenario's effects.

use serde::Serialize;

use crate::report::ChannelNoise;
use ipmc_model::effects::{EffectConfig, EffectKind, EnergyClass, ParameterScale};

/// The catalog's parameter mismatches: the effects with one fitted parameter that is a
/// factor on a base parameter of the model (off at 1), or that changes a base parameter's
/// law (the energetic class `Parameter`, e.g. `head_drag_law`'s blend of eq 4.20 with a
/// constant, off at 0).
pub fn parameter_mismatches() -> Vec<EffectKind> {
    EffectKind::ALL
        .iter()
        .copied()
        .filter(|k| {
            let p = k.fit_parameters();
            p.len() == 1
                && ((p[0].scale == ParameterScale::Log && p[0].null == 1.0)
                    || (k.energy_class() == EnergyClass::Parameter
                        && p[0].scale == ParameterScale::Linear))
        })
        .collect()
}

/// How a calibration is run (the alignment, solvers and threads come from
/// [`DiagnoseOptions`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// Parameter mismatches to fit; empty = every applicable one of
    /// [`parameter_mismatches`]. Default empty.
    pub kinds: Vec<EffectKind>,
    /// Largest standard error of `ln(factor)` for a parameter to be fitted (0.15: a factor
    /// known to about +-15 %). Default 0.15.
    pub max_std_ln: f64,
    /// Largest number of Levenberg-Marquardt iterations. Default 12.
    pub max_iterations: usize,
    /// Forward-difference step in `ln(factor)`. Default 0.03.
    pub step_ln: f64,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            kinds: Vec::new(),
            max_std_ln: 0.15,
            max_iterations: 12,
            step_ln: 0.03,
        }
    }
}

/// What calibration concluded about one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterStatus {
    /// Fitted; the value is the calibrated one.
    Fitted,
    /// Fitted, and ended at its physical bound.
    AtBound,
    /// The record moves it and another parameter alike; left at the scenario's value.
    NotSeparable,
    /// The record hardly depends on it; left at the scenario's value.
    NotMeasurable,
    /// The effect cannot act on this model (see the note).
    NotApplicable,
}

impl ParameterStatus {
    /// A short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            ParameterStatus::Fitted => "fitted",
            ParameterStatus::AtBound => "at bound",
            ParameterStatus::NotSeparable => "not separable",
            ParameterStatus::NotMeasurable => "not measurable",
            ParameterStatus::NotApplicable => "not applicable",
        }
    }
}

/// One calibrated parameter.
#[derive(Debug, Clone, Serialize)]
pub struct CalibratedParameter {
    /// The catalog effect (`moment_gain`, ...).
    pub effect: String,
    /// Its field (`factor`).
    pub field: String,
    /// Calibrated value relative to the scenario (its null = unchanged: 1 for a factor,
    /// 0 for `head_drag_law`'s fraction).
    pub value: f64,
    /// Standard error of `value` (for a factor by the delta method from `ln`), NaN when
    /// not fitted.
    pub std_error: f64,
    /// Standard error it would have alone with the clock offset (its sensitivity), same
    /// units as `value`.
    pub marginal_std_error: f64,
    /// Fitted or why not.
    pub status: ParameterStatus,
    /// The parameter it trades off against most (`effect.field`), with the correlation of
    /// their signatures.
    pub partner: Option<(String, f64)>,
    /// Explanation.
    pub note: String,
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The scenario's name.
    pub scenario: String,
    /// Every candidate parameter, fitted or not.
    pub parameters: Vec<CalibratedParameter>,
    /// Names (`effect.field`) of the fitted parameters, the order of `correlation`.
    pub fitted_names: Vec<String>,
    /// Correlation matrix of the fitted parameters (clock offset projected out).
    pub correlation: Vec<Vec<f64>>,
    /// Condition number of the column-scaled Jacobian of the fitted parameters.
    pub condition_number: f64,
    /// Clock offset fitted jointly, s.
    pub offset_s: f64,
    /// Its standard error, s.
    pub offset_std_s: f64,
    /// Held-out gap of the scenario as given, noise units (RMS).
    pub gap_before: f64,
    /// Held-out gap of the calibrated scenario (tight run), noise units.
    pub gap_after: f64,
    /// Whether the calibrated gap is within the noise bound.
    pub within_noise: bool,
    /// The calibrated entries to add to the scenario's `effects:` (on top of its own).
    pub effects: Vec<EffectConfig>,
    /// Noise level per channel.
    pub noise: Vec<ChannelNoise>,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Simulations run.
    pub simulations: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Cautions.
    pub notes: Vec<String>,
}

/// Merges calibrated factor entries into a scenario's own `effects:` list: a factor the
/// scenario already has is multiplied (the model applies factors multiplicatively), any
/// other entry is appended.
pub fn merge_effects(existing: &[EffectConfig], calibrated: &[EffectConfig]) -> Vec<EffectConfig> {
    let mut out = existing.to_vec();
    for c in calibrated {
        match out
            .iter_mut()
            .find(|e| e.kind() == c.kind() && e.get("factor").is_some())
        {
            Some(e) => {
                let f = e.get("factor").unwrap_or(1.0) * c.get("factor").unwrap_or(1.0);
                e.set("factor", f);
            }
            None => out.push(c.clone()),
        }
    }
    out
}
