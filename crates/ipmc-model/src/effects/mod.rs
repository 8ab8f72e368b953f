//! The seam for unmodelled physical effects: terms that add generalized forces, fin forces,
//! added mass, or transform the drive voltages, without touching the core model.
//!
//! The core equations (eq 4.15-4.16) are
//! `M(q) q'' + h(q, q') + K q + D q' = B_e u + Q_fin + F_de`; an [`Effect`] may add to each
//! of the force terms, to the mass matrix through a normal added mass per unit length of
//! fin, transform the element voltages before the electrical model (eq 2.11), or adjust the
//! configuration before the model is built (parameter mismatches), or wrap the drive's
//! voltage source (the firmware's PWM staircase, which needs integrator breakpoints that
//! only a source can declare). Each catalog effect is one file in this folder, named after
//! its physics; [`EffectConfig`] is the `effects:` list entry of a scenario (`kind:
//! yaw_damping`, ...) and [`EffectKind`] the catalog the diagnosis searches
//! (docs/diagnose.md lists every effect with its equation and parameters).
//!
//! Every effect is off unless a scenario lists it; its fields' defaults are typical
//! magnitudes for the seed's vehicle, so `- kind: yaw_damping` alone adds a plausible term.

use std::fmt::Debug;
use std::sync::Arc;

use crate::beam::PointKinematics;
use crate::dynamics::ModelConfig;
use crate::input::VoltageSource;
use crate::math::Vec2;

mod added_mass;
mod catalog;
mod coefficient_law;
mod config;
mod current_limit;
mod drive_chain;
mod fin_drag_scale;
mod fin_stiffness_scale;
mod head_drag_law;
mod head_drag_scale;
mod moment_gain;
mod pwm_drive;
mod reactive_thrust;
mod relaxation_time;
mod supply_sag;
mod surface_resistance;
mod tether_drag;
mod wall_effect;
mod yaw_damping;

pub use added_mass::AddedMass;
pub use catalog::{EffectKind, EnergyClass, FitParameter, ParameterScale};
pub use config::{build_effects, wrap_source, BuildContext, EffectConfig};
pub use current_limit::CurrentLimit;
pub use drive_chain::TerminalLoad;
pub use fin_drag_scale::FinDragScale;
pub use fin_stiffness_scale::FinStiffnessScale;
pub use head_drag_law::{HeadDragLaw, CONSTANT_CDH_SPEED_MPS};
pub use head_drag_scale::HeadDragScale;
pub use moment_gain::MomentGain;
pub use pwm_drive::{PwmDrive, PwmSource, ATMEGA_CARRIER_HZ};
pub use reactive_thrust::ReactiveThrust;
pub use relaxation_time::RelaxationTime;
pub use supply_sag::SupplySag;
pub use surface_resistance::SurfaceResistance;
pub use tether_drag::TetherDrag;
pub use wall_effect::WallEffect;
pub use yaw_damping::YawDamping;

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

    /// The potential energy of the position-dependent forces this effect adds, J, for
    /// coordinates `q` with `head_dofs` head entries (0 when it adds none). An effect whose
    /// generalized force depends on the configuration must derive that part from this
    /// potential (the energetics tests check that the conservative system conserves
    /// `T + V` with it) or say why it cannot in its [`EnergyClass`].
    fn potential_energy_j(&self, _q: &[f64], _head_dofs: usize) -> f64 {
        0.0
    }

    /// Whether [`Effect::fin_point`] does anything (lets the model skip the calls).
    fn uses_fin_points(&self) -> bool {
        false
    }

    /// Wraps the drive's voltage source before the simulator reads it (a drive-chain
    /// effect that holds or quantizes the commanded voltage, and must declare its
    /// discontinuities as integrator breakpoints). The default returns `source` unchanged.
    /// The simulator does not call this hook itself: build the source with
    /// [`wrap_source`] before `Simulator::new` and before every `Simulator::set_input`.
    fn wrap_source(&self, source: Arc<dyn VoltageSource>) -> Arc<dyn VoltageSource> {
        source
    }
}
