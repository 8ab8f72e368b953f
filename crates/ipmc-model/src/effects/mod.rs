//! The seam for unmodelled physical effects: terms that add generalized forces, fin forces,
//! added mass, or transform the drive voltages, without touching the core model.
//!
//! The core equations (eq 4.15-4.16) are
//! `M(q) q'' + h(q, q') + K q + D q' = B_e u + Q_fin + F_de`; an [`Effect`] may add to each
//! of the force terms, to the mass matrix through a normal added mass per unit length of
//! fin, transform the element voltages before the electrical model (eq 2.11), or adjust the
//! configuration before the model is built (parameter mismatches). Each catalog effect is
//! one file in this folder, registered by name in `catalog.rs` (a later part of ipmc).

use std::fmt::Debug;

use crate::beam::PointKinematics;
use crate::dynamics::ModelConfig;
use crate::math::Vec2;

/// What an effect sees when it transforms the element voltages.
#[derive(Debug, Clone, Copy)]
pub struct VoltageContext<'a> {
    /// Time, s.
    pub t_s: f64,
    /// Electrical states `Z` of eq 2.11 (`[z_11..z_n1, z_12..z_n2]`).
    pub electrical_state: &'a [f64],
    /// The electrical model, to compute currents or charges from the state.
    pub electro: &'a crate::electro::ElectroStateSpace,
}

/// What an effect sees when it adds generalized forces.
#[derive(Debug, Clone, Copy)]
pub struct ForceContext<'a> {
    /// Time, s.
    pub t_s: f64,
    /// Generalized coordinates (eq 4.9 ordering; the clamped strip has no head entries).
    pub q: &'a [f64],
    /// Generalized velocities.
    pub qd: &'a [f64],
    /// Number of head coordinates before the beam's (3 on a vehicle, 0 when clamped).
    pub head_dofs: usize,
    /// Element voltages after all voltage transforms, V.
    pub voltages_v: &'a [f64],
}

/// Extra terms at one fin quadrature point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FinPointTerms {
    /// Extra force per unit length, N/m.
    pub force_n_per_m: Vec2,
    /// Added mass per unit length moving with the fin's normal acceleration, kg/m.
    pub normal_added_mass_kg_m: f64,
}

/// A pluggable physical term. Every method has a do-nothing default, so an effect only
/// implements the hooks its physics needs.
pub trait Effect: Debug + Send + Sync {
    /// The catalog name (`yaw_damping`, `tether_drag`, ...).
    fn name(&self) -> &str;

    /// Adjusts the configuration before the model is built (parameter mismatches).
    fn adjust_config(&self, _config: &mut ModelConfig) {}

    /// Transforms the element voltages before the electrical model.
    fn transform_voltages(&self, _ctx: &VoltageContext<'_>, _voltages_v: &mut [f64]) {}

    /// Adds terms at a fin quadrature point.
    fn fin_point(&self, _t_s: f64, _point: &PointKinematics, _terms: &mut FinPointTerms) {}

    /// Adds generalized forces (same ordering as the coordinates).
    fn generalized_forces(&self, _ctx: &ForceContext<'_>, _forces: &mut [f64]) {}

    /// Whether [`Effect::fin_point`] does anything (lets the model skip the calls).
    fn uses_fin_points(&self) -> bool {
        false
    }
}
