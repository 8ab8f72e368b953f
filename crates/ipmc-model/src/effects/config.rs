//! The `effects:` list of a scenario: one tagged entry per effect (`kind: yaw_damping`
//! plus that effect's fields), built into [`Effect`]s for the simulator.
//!
//! ```yaml
//! effects:
//!   - kind: yaw_damping
//!     linear_nms_per_rad: 4.0e-7
//!     quadratic_nms2_per_rad2: 1.0e-5
//!   - kind: pwm_drive
//!     update_rate_hz: 50
//! ```
//!
//! Some effects need the model they are added to (the strip's length and width, the
//! electrical constants, the quadrature points) and the run's duration (the PWM
//! staircase's breakpoints); [`BuildContext`] carries both.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{
    AddedMass, CurrentLimit, Effect, EffectKind, FinDragScale, FinStiffnessScale, HeadDragLaw,
    HeadDragScale, MomentGain, PwmDrive, ReactiveThrust, RelaxationTime, SupplySag,
    SurfaceResistance, TetherDrag, WallEffect, YawDamping,
};
use crate::dynamics::ModelConfig;
use crate::error::ModelError;
use crate::input::VoltageSource;

/// One entry of a scenario's `effects:` list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EffectConfig {
    /// Linear plus quadratic yaw damping on the head (ch 4.6).
    YawDamping(YawDamping),
    /// Drag and pull of the power cable on the head (ch 4.3.1, 4.7).
    TetherDrag(TetherDrag),
    /// Lateral force and yaw moment of a tank wall (ch 4.6).
    WallEffect(WallEffect),
    /// Voltage decaying along the electrodes (Chen and Tan).
    SurfaceResistance(SurfaceResistance),
    /// Water moving with the fin's normal acceleration.
    AddedMass(AddedMass),
    /// Lighthill's elongated-body thrust at the trailing edge.
    ReactiveThrust(ReactiveThrust),
    /// Drive voltage dropping with current and time (battery).
    SupplySag(SupplySag),
    /// The firmware's 8-bit PWM sample-and-hold of the sine (ch 4.5).
    PwmDrive(PwmDrive),
    /// A driver current limit.
    CurrentLimit(CurrentLimit),
    /// A factor on the moment per volt `K_u` (eq 2.6).
    MomentGain(MomentGain),
    /// A factor on the fin's drag and lift coefficients (eq 4.17-4.19).
    FinDragScale(FinDragScale),
    /// A factor on the head's drag coefficient (eq 4.20).
    HeadDragScale(HeadDragScale),
    /// Eq 4.20's head drag coefficient blended with a speed-independent one.
    HeadDragLaw(HeadDragLaw),
    /// A factor on the relaxation time constant `tau_u2` (eq 2.5).
    RelaxationTime(RelaxationTime),
    /// A factor on the strip's bending stiffness (eq 3.14).
    FinStiffnessScale(FinStiffnessScale),
}

/// What building an effect needs to know.
#[derive(Debug, Clone, Copy)]
pub struct BuildContext<'a> {
    /// The model the effect is added to (before any effect adjusts it).
    pub model: &'a ModelConfig,
    /// The run's duration, s (the last time the PWM staircase declares breakpoints).
    pub horizon_s: f64,
}

impl EffectConfig {
    /// The catalog entry of this effect.
    pub fn kind(&self) -> EffectKind {
        match self {
            EffectConfig::YawDamping(_) => EffectKind::YawDamping,
            EffectConfig::TetherDrag(_) => EffectKind::TetherDrag,
            EffectConfig::WallEffect(_) => EffectKind::WallEffect,
            EffectConfig::SurfaceResistance(_) => EffectKind::SurfaceResistance,
            EffectConfig::AddedMass(_) => EffectKind::AddedMass,
            EffectConfig::ReactiveThrust(_) => EffectKind::ReactiveThrust,
            EffectConfig::SupplySag(_) => EffectKind::SupplySag,
            EffectConfig::PwmDrive(_) => EffectKind::PwmDrive,
            EffectConfig::CurrentLimit(_) => EffectKind::CurrentLimit,
            EffectConfig::MomentGain(_) => EffectKind::MomentGain,
            EffectConfig::FinDragScale(_) => EffectKind::FinDragScale,
            EffectConfig::HeadDragScale(_) => EffectKind::HeadDragScale,
            EffectConfig::HeadDragLaw(_) => EffectKind::HeadDragLaw,
            EffectConfig::RelaxationTime(_) => EffectKind::RelaxationTime,
            EffectConfig::FinStiffnessScale(_) => EffectKind::FinStiffnessScale,
        }
    }

    /// The catalog name (`yaw_damping`, ...).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Checks every field; `prefix` is the entry's path (`effects[2]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        match self {
            EffectConfig::YawDamping(e) => e.validate(prefix),
            EffectConfig::TetherDrag(e) => e.validate(prefix),
            EffectConfig::WallEffect(e) => e.validate(prefix),
            EffectConfig::SurfaceResistance(e) => e.validate(prefix),
            EffectConfig::AddedMass(e) => e.validate(prefix),
            EffectConfig::ReactiveThrust(e) => e.validate(prefix),
            EffectConfig::SupplySag(e) => e.validate(prefix),
            EffectConfig::PwmDrive(e) => e.validate(prefix),
            EffectConfig::CurrentLimit(e) => e.validate(prefix),
            EffectConfig::MomentGain(e) => e.validate(prefix),
            EffectConfig::FinDragScale(e) => e.validate(prefix),
            EffectConfig::HeadDragScale(e) => e.validate(prefix),
            EffectConfig::HeadDragLaw(e) => e.validate(prefix),
            EffectConfig::RelaxationTime(e) => e.validate(prefix),
            EffectConfig::FinStiffnessScale(e) => e.validate(prefix),
        }
    }

    /// The numeric fields of the entry, by name (what the diagnosis fits and reports).
    pub fn fields(&self) -> Vec<(&'static str, f64)> {
        let mut c = self.clone();
        c.fields_mut().into_iter().map(|(n, v)| (n, *v)).collect()
    }

    /// The value of the numeric field `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.fields()
            .into_iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v)
    }

    /// Sets the numeric field `name`; `false` when the effect has no such field.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match self.fields_mut().into_iter().find(|(n, _)| *n == name) {
            Some((_, slot)) => {
                *slot = value;
                true
            }
            None => false,
        }
    }

    fn fields_mut(&mut self) -> Vec<(&'static str, &mut f64)> {
        match self {
            EffectConfig::YawDamping(e) => vec![
                ("linear_nms_per_rad", &mut e.linear_nms_per_rad),
                ("quadratic_nms2_per_rad2", &mut e.quadratic_nms2_per_rad2),
            ],
            EffectConfig::TetherDrag(e) => vec![
                ("linear_n_per_mps", &mut e.linear_n_per_mps),
                ("tension_n", &mut e.tension_n),
                ("anchor_x_m", &mut e.anchor_x_m),
                ("anchor_y_m", &mut e.anchor_y_m),
            ],
            EffectConfig::WallEffect(e) => vec![
                ("normal_deg", &mut e.normal_deg),
                ("offset_m", &mut e.offset_m),
                ("decay_length_m", &mut e.decay_length_m),
                ("force_n", &mut e.force_n),
                ("moment_nm", &mut e.moment_nm),
            ],
            EffectConfig::SurfaceResistance(e) => {
                vec![("electrode_resistance_ohm", &mut e.electrode_resistance_ohm)]
            }
            EffectConfig::AddedMass(e) => vec![("coefficient", &mut e.coefficient)],
            EffectConfig::ReactiveThrust(e) => vec![("coefficient", &mut e.coefficient)],
            EffectConfig::SupplySag(e) => vec![
                ("source_resistance_ohm", &mut e.source_resistance_ohm),
                ("droop_pct_per_min", &mut e.droop_pct_per_min),
            ],
            EffectConfig::PwmDrive(e) => vec![
                ("supply_v", &mut e.supply_v),
                ("update_rate_hz", &mut e.update_rate_hz),
                ("carrier_hz", &mut e.carrier_hz),
            ],
            EffectConfig::CurrentLimit(e) => vec![("max_current_a", &mut e.max_current_a)],
            EffectConfig::MomentGain(e) => vec![("factor", &mut e.factor)],
            EffectConfig::FinDragScale(e) => vec![("factor", &mut e.factor)],
            EffectConfig::HeadDragScale(e) => vec![("factor", &mut e.factor)],
            EffectConfig::HeadDragLaw(e) => vec![
                ("fraction", &mut e.fraction),
                ("constant_cdh", &mut e.constant_cdh),
            ],
            EffectConfig::RelaxationTime(e) => vec![("factor", &mut e.factor)],
            EffectConfig::FinStiffnessScale(e) => vec![("factor", &mut e.factor)],
        }
    }

    /// Builds the effect for the model and run in `ctx` (validates first; `effects[?]` in
    /// messages, see [`build_effects`] for located ones).
    pub fn build(&self, ctx: &BuildContext<'_>) -> Result<Arc<dyn Effect>, ModelError> {
        self.validate("effects[?]")?;
        Ok(self.build_unchecked(ctx))
    }

    fn build_unchecked(&self, ctx: &BuildContext<'_>) -> Arc<dyn Effect> {
        match self {
            EffectConfig::YawDamping(e) => Arc::new(*e),
            EffectConfig::TetherDrag(e) => Arc::new(*e),
            EffectConfig::WallEffect(e) => Arc::new(*e),
            EffectConfig::SurfaceResistance(e) => e.build(ctx.model),
            EffectConfig::AddedMass(e) => e.build(ctx.model),
            EffectConfig::ReactiveThrust(e) => e.build(ctx.model),
            EffectConfig::SupplySag(e) => Arc::new(*e),
            EffectConfig::PwmDrive(e) => Arc::new(*e),
            EffectConfig::CurrentLimit(e) => Arc::new(*e),
            EffectConfig::MomentGain(e) => Arc::new(*e),
            EffectConfig::FinDragScale(e) => Arc::new(*e),
            EffectConfig::HeadDragScale(e) => Arc::new(*e),
            EffectConfig::HeadDragLaw(e) => Arc::new(*e),
            EffectConfig::RelaxationTime(e) => Arc::new(*e),
            EffectConfig::FinStiffnessScale(e) => Arc::new(*e),
        }
    }
}

/// Validates and builds a scenario's `effects:` list; errors name the entry
/// (`effects[1].factor`).
pub fn build_effects(
    configs: &[EffectConfig],
    ctx: &BuildContext<'_>,
) -> Result<Vec<Arc<dyn Effect>>, ModelError> {
    configs
        .iter()
        .enumerate()
        .map(|(k, c)| {
            c.validate(&format!("effects[{k}]"))?;
            Ok(c.build_unchecked(ctx))
        })
        .collect()
}

/// The drive as the effects deliver it: `source` passed through every effect's
/// [`Effect::wrap_source`] in list order. Call it for the initial input and for every
/// input a controller sets later.
pub fn wrap_source(
    effects: &[Arc<dyn Effect>],
    source: Arc<dyn VoltageSource>,
) -> Arc<dyn VoltageSource> {
    effects.iter().fold(source, |s, e| e.wrap_source(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip_by_name() {
        let mut c = EffectConfig::WallEffect(WallEffect::default());
        assert_eq!(c.get("offset_m"), Some(0.05));
        assert!(c.set("force_n", -2e-6));
        assert_eq!(c.get("force_n"), Some(-2e-6));
        assert!(!c.set("factor", 1.0));
        assert_eq!(c.name(), "wall_effect");
        let bad = vec![
            EffectConfig::MomentGain(MomentGain { factor: 1.1 }),
            EffectConfig::MomentGain(MomentGain { factor: -1.0 }),
        ];
        let model = ModelConfig::default();
        let ctx = BuildContext {
            model: &model,
            horizon_s: 10.0,
        };
        let e = build_effects(&bad, &ctx).err().map(|e| e.to_string());
        assert!(e.unwrap_or_default().contains("effects[1].factor"));
    }
}
