//! Moment identification: `K_u`, `tau_u` and the relaxation constant `tau_u2` of the
//! charge-to-moment models (eq 2.3 and eq 2.5) from the blocking force at the tip
//! (seed ch 3.2, Fig. 3.5-3.6 and Table 3.2; ch 4.3.4, Fig. 4.18 and Table 4.3).
//!
//! The force becomes a moment by eq 3.21, `u = 2 L f / 3`. The charge follows from the
//! voltage through the RC constants (given, or identified from the current by
//! [`super::identify_electrical`]), and the whole chain
//! `u/V = K_u C (tau_u2 s + 1) / ((tau_Q s + 1)(tau_u s + 1))` (eq 2.6) is simulated by
//! [`simulate_strip`] and fitted by output error, with a constant offset of the force
//! transducer.
//!
//! Both models are fitted: eq 2.3 (first order, `tau_u2 = 0`) is nested in eq 2.5, so
//! the evidence for relaxation is an F-test of the extra parameter, the BIC difference
//! and the drop in the residual sum of squares, next to the overshoot ratio (peak over
//! final moment under a step) that relaxation produces. In the relaxation fit `tau_u2` is
//! free in sign (the moment is linear in it), which keeps eq 2.3 an interior point and
//! the test regular.
//!
//! For a fixed `tau_u` the moment is linear in `K_u` and `K_u tau_u2`, so a scan over
//! `tau_u` with linear least squares at each point gives the starting values.//!
//! The files: this one holds the results and options, `fit` the scan and the output-error
//! fits of both models, `evidence` the measured overshoot and the decision rule between
//! eq 2.3 and eq 2.5.

mod evidence;
mod fit;
#[cfg(test)]
mod tests;

pub use fit::identify_moment;

use super::estimate::Estimate;
use crate::params::ElectricalParams;
use ipmc_fit::{FTest, FitReport};

/// Which charge-to-moment model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MomentModel {
    /// Eq 2.3: `u/Q = K_u / (tau_u s + 1)`, no relaxation (Table 3.2).
    FirstOrder,
    /// Eq 2.5: `u/Q = K_u (tau_u2 s + 1) / (tau_u s + 1)`, with back-relaxation (Table 4.3).
    Relaxation,
}

impl MomentModel {
    /// The seed's equation number and a short name.
    pub fn label(self) -> &'static str {
        match self {
            MomentModel::FirstOrder => "first order (eq 2.3)",
            MomentModel::Relaxation => "relaxation (eq 2.5)",
        }
    }
}

/// Options of [`identify_moment`].
#[derive(Debug, Clone, PartialEq)]
pub struct MomentOptions {
    /// Length `L` of the strip from the clamp to the force transducer, metre (eq 3.21).
    /// No default: 0.045 in ch 3 (Table 3.1), 0.043 in ch 4 (Table 4.2).
    pub length_m: f64,
    /// Fit a constant offset of the force transducer, newton. Default true.
    pub fit_offset: bool,
    /// Impose a model instead of choosing by the evidence. Default `None` (choose).
    pub model: Option<MomentModel>,
}

impl MomentOptions {
    /// Defaults for a strip of `length_m`: offset fitted, model chosen by the evidence.
    pub fn new(length_m: f64) -> Self {
        Self {
            length_m,
            fit_offset: true,
            model: None,
        }
    }
}

/// One fitted moment model.
#[derive(Debug, Clone)]
pub struct MomentModelFit {
    /// Which model.
    pub model: MomentModel,
    /// `K_u`, N m per coulomb.
    pub k_u_nm_per_c: Estimate,
    /// `tau_u`, seconds.
    pub tau_u_s: Estimate,
    /// `tau_u2`, seconds (relaxation model only).
    pub tau_u2_s: Option<Estimate>,
    /// Offset of the force transducer, newton (when fitted).
    pub force_offset_n: Option<Estimate>,
    /// NRMSE fit of the moment, percent.
    pub fit_percent: f64,
    /// Fitted moment including the offset, N m.
    pub fitted_moment_nm: Vec<f64>,
    /// Fitted blocking force including the offset, newton (eq 3.21 inverted).
    pub fitted_force_n: Vec<f64>,
    /// Peak over steady-state moment of the fitted model under a step (1 for eq 2.3).
    pub step_overshoot_ratio: f64,
    /// The least-squares report.
    pub report: FitReport,
}

impl MomentModelFit {
    /// Every estimate of this model.
    pub fn estimates(&self) -> Vec<Estimate> {
        let mut v = vec![self.k_u_nm_per_c.clone(), self.tau_u_s.clone()];
        v.extend(self.tau_u2_s.clone());
        v.extend(self.force_offset_n.clone());
        v
    }
}

/// The evidence for or against relaxation.
#[derive(Debug, Clone)]
pub struct ModelEvidence {
    /// F-test of eq 2.3 nested in eq 2.5 (one extra parameter).
    pub f_test: Option<FTest>,
    /// `BIC(eq 2.5) - BIC(eq 2.3)`: below -10 is very strong evidence for relaxation.
    pub delta_bic: Option<f64>,
    /// How much the relaxation model lowers the residual sum of squares, percent.
    pub ssr_reduction_percent: Option<f64>,
    /// Peak over final measured moment (offset removed, lightly smoothed), when the input
    /// is a single step and the record is long enough to judge.
    pub measured_overshoot_ratio: Option<f64>,
    /// The model the evidence (or the options) selected.
    pub chosen: MomentModel,
    /// Whether the choice was imposed by [`MomentOptions::model`].
    pub imposed: bool,
    /// The criteria, one sentence each.
    pub reasons: Vec<String>,
}

/// The result of [`identify_moment`].
#[derive(Debug, Clone)]
pub struct MomentFit {
    /// Strip length used in eq 3.21, metre.
    pub length_m: f64,
    /// The RC constants the charge was computed with.
    pub electrical: ElectricalParams,
    /// The measured moment `2 L f / 3`, N m.
    pub measured_moment_nm: Vec<f64>,
    /// Eq 2.3 fit.
    pub first_order: MomentModelFit,
    /// Eq 2.5 fit, or why it could not be made.
    pub relaxation: Result<MomentModelFit, String>,
    /// Model choice and its evidence.
    pub evidence: ModelEvidence,
    /// Cautions about the data or the fits.
    pub warnings: Vec<String>,
}

impl MomentFit {
    /// The chosen model's fit.
    pub fn chosen(&self) -> &MomentModelFit {
        match (&self.evidence.chosen, &self.relaxation) {
            (MomentModel::Relaxation, Ok(r)) => r,
            _ => &self.first_order,
        }
    }

    /// The RC constants used, with `K_u`, `tau_u` and `tau_u2` of the chosen model
    /// (`tau_u2 = 0` for eq 2.3): a complete electrical block.
    pub fn params(&self) -> ElectricalParams {
        let c = self.chosen();
        ElectricalParams {
            k_u_nm_per_c: c.k_u_nm_per_c.value,
            tau_u_s: c.tau_u_s.value,
            tau_u2_s: c.tau_u2_s.as_ref().map(|e| e.value).unwrap_or(0.0),
            ..self.electrical
        }
    }
}
