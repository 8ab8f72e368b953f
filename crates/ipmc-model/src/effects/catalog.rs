//! The catalog the diagnosis searches: every effect by name, with the physics it adds, the
//! generalized coordinates it acts on, whether it applies to a given model, and the
//! parameters a fit adjusts (with their "off" value, a probe strength and bounds).
//!
//! A fitted parameter has one of three scales:
//! - [`ParameterScale::Linear`]: a strength that is off at `null` (0), such as a damping
//!   coefficient; the fit moves it linearly.
//! - [`ParameterScale::Log`]: a factor that is off at 1; the fit moves its logarithm, so
//!   halving and doubling are equally far from the model.
//! - [`ParameterScale::Reciprocal`]: a limit that is off at infinity (an update rate, a
//!   current limit); the fit's linear coordinate is its reciprocal (the hold time, the
//!   inverse limit), which is 0 when the effect is off.

use super::{
    AddedMass, CurrentLimit, EffectConfig, FinDragScale, FinStiffnessScale, HeadDragLaw,
    HeadDragScale, MomentGain, PwmDrive, ReactiveThrust, RelaxationTime, SupplySag,
    SurfaceResistance, TetherDrag, WallEffect, YawDamping,
};
use crate::dynamics::{Medium, ModelConfig, ModelKind};

/// How a fitted parameter departs from "effect off".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterScale {
    /// Off at `null`; coordinate `x - null`.
    Linear,
    /// Off at `null` (1 for a factor); coordinate `ln(x / null)`.
    Log,
    /// Off at infinity; coordinate `1 / x`.
    Reciprocal,
}

/// A parameter the diagnosis fits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitParameter {
    /// The field of the effect's [`EffectConfig`] entry.
    pub field: &'static str,
    /// How it departs from "off".
    pub scale: ParameterScale,
    /// The value at which the effect is off (unused for `Reciprocal`).
    pub null: f64,
    /// A value with a clearly visible but moderate effect on the seed's vehicle (the
    /// screening's probe).
    pub probe: f64,
    /// Smallest physically sensible value (in the field's unit).
    pub lower: f64,
    /// Largest physically sensible value.
    pub upper: f64,
}

impl FitParameter {
    /// The linear coordinate of `value` (0 = effect off).
    pub fn coordinate(&self, value: f64) -> f64 {
        match self.scale {
            ParameterScale::Linear => value - self.null,
            ParameterScale::Log => (value / self.null).ln(),
            ParameterScale::Reciprocal => 1.0 / value,
        }
    }

    /// The field value at linear coordinate `s`.
    pub fn value(&self, s: f64) -> f64 {
        match self.scale {
            ParameterScale::Linear => self.null + s,
            ParameterScale::Log => self.null * s.exp(),
            ParameterScale::Reciprocal => 1.0 / s,
        }
    }

    /// Whether the coordinate may take either sign around the null (a wall force may
    /// attract or repel and a factor may be below or above 1; a damping coefficient and a
    /// limit cannot go below "off").
    pub fn signed(&self) -> bool {
        self.scale != ParameterScale::Reciprocal && self.lower < self.null
    }
}

/// How an effect exchanges energy with the vehicle, and so what the energetics tests
/// (`crates/ipmc-model/tests/energetics.rs`) check for it. Every catalog entry declares
/// one; a new entry must pass its class's tests to enter the catalog.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnergyClass {
    /// Adds to the mass matrix (the kinetic energy of entrained water): its
    /// velocity-product terms are the Christoffel symbols of its mass matrix, and it does
    /// no work (the conservative system conserves energy and momentum with it).
    Inertial,
    /// Adds a position-dependent force that is minus the gradient of its
    /// [`super::Effect::potential_energy_j`]: it does no net work, energy including the
    /// potential is conserved.
    Potential,
    /// Removes energy: its power, less the rate of its potential (a tether's pull), is
    /// never positive.
    Dissipative,
    /// Acts on the drive chain only (the voltages, the moment path): it adds no force at
    /// a mechanical state; its energy enters through the electrical model.
    Drive,
    /// Changes a constant of the base model (a stiffness, a drag coefficient): the base
    /// model's own energetics must hold with the changed constant.
    Parameter,
    /// None of these, with the reason.
    NonConservative(&'static str),
}

/// The effects of the catalog.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EffectKind {
    /// `yaw_damping`.
    YawDamping,
    /// `tether_drag`.
    TetherDrag,
    /// `wall_effect`.
    WallEffect,
    /// `surface_resistance`.
    SurfaceResistance,
    /// `added_mass`.
    AddedMass,
    /// `reactive_thrust`.
    ReactiveThrust,
    /// `supply_sag`.
    SupplySag,
    /// `pwm_drive`.
    PwmDrive,
    /// `current_limit`.
    CurrentLimit,
    /// `moment_gain`.
    MomentGain,
    /// `fin_drag_scale`.
    FinDragScale,
    /// `head_drag_scale`.
    HeadDragScale,
    /// `head_drag_law`.
    HeadDragLaw,
    /// `relaxation_time`.
    RelaxationTime,
    /// `fin_stiffness_scale`.
    FinStiffnessScale,
}

impl EffectKind {
    /// Every catalog effect.
    pub const ALL: [EffectKind; 15] = [
        EffectKind::YawDamping,
        EffectKind::TetherDrag,
        EffectKind::WallEffect,
        EffectKind::SurfaceResistance,
        EffectKind::AddedMass,
        EffectKind::ReactiveThrust,
        EffectKind::SupplySag,
        EffectKind::PwmDrive,
        EffectKind::CurrentLimit,
        EffectKind::MomentGain,
        EffectKind::FinDragScale,
        EffectKind::HeadDragScale,
        EffectKind::HeadDragLaw,
        EffectKind::RelaxationTime,
        EffectKind::FinStiffnessScale,
    ];

    /// The name used in scenarios and reports.
    pub fn name(self) -> &'static str {
        match self {
            EffectKind::YawDamping => "yaw_damping",
            EffectKind::TetherDrag => "tether_drag",
            EffectKind::WallEffect => "wall_effect",
            EffectKind::SurfaceResistance => "surface_resistance",
            EffectKind::AddedMass => "added_mass",
            EffectKind::ReactiveThrust => "reactive_thrust",
            EffectKind::SupplySag => "supply_sag",
            EffectKind::PwmDrive => "pwm_drive",
            EffectKind::CurrentLimit => "current_limit",
            EffectKind::MomentGain => "moment_gain",
            EffectKind::FinDragScale => "fin_drag_scale",
            EffectKind::HeadDragScale => "head_drag_scale",
            EffectKind::HeadDragLaw => "head_drag_law",
            EffectKind::RelaxationTime => "relaxation_time",
            EffectKind::FinStiffnessScale => "fin_stiffness_scale",
        }
    }

    /// The effect called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name)
    }

    /// One line of physics, for reports.
    pub fn summary(self) -> &'static str {
        match self {
            EffectKind::YawDamping => "water resisting the head's rotation, N = -(c1 r + c2 r|r|)",
            EffectKind::TetherDrag => "the power cable's drag and pull on the head",
            EffectKind::WallEffect => "lateral force and moment of a nearby tank wall",
            EffectKind::SurfaceResistance => "electrode voltage decaying along the strip",
            EffectKind::AddedMass => "water moving with the fin's normal acceleration",
            EffectKind::ReactiveThrust => "Lighthill's reactive thrust at the trailing edge",
            EffectKind::SupplySag => "drive voltage sagging with current and time",
            EffectKind::PwmDrive => "the firmware's sample-and-hold PWM staircase",
            EffectKind::CurrentLimit => "a driver current limit clipping current peaks",
            EffectKind::MomentGain => "moment per volt K_u off by a factor",
            EffectKind::FinDragScale => "fin drag and lift coefficients off by a factor",
            EffectKind::HeadDragScale => "head drag coefficient off by a factor",
            EffectKind::HeadDragLaw => {
                "head drag coefficient between eq 4.20 and a speed-independent value"
            }
            EffectKind::RelaxationTime => "relaxation time constant tau_u2 off by a factor",
            EffectKind::FinStiffnessScale => "strip bending stiffness EI off by a factor",
        }
    }

    /// The effect's energetics (what the energetics tests check).
    pub fn energy_class(self) -> EnergyClass {
        match self {
            EffectKind::YawDamping | EffectKind::TetherDrag => EnergyClass::Dissipative,
            EffectKind::WallEffect => EnergyClass::Potential,
            EffectKind::AddedMass => EnergyClass::Inertial,
            EffectKind::ReactiveThrust => EnergyClass::NonConservative(
                "Lighthill's force is the momentum flux of the wake the trailing edge sheds: \
                 its power C_r m w^2 u / 2 (u the tip's tangential speed, towards the tip) \
                 takes energy out into the wake while the fin moves forward (u < 0) and \
                 would feed it back if the fin moved tip-first; it is no potential and no \
                 damping",
            ),
            EffectKind::SurfaceResistance
            | EffectKind::SupplySag
            | EffectKind::PwmDrive
            | EffectKind::CurrentLimit
            | EffectKind::MomentGain
            | EffectKind::RelaxationTime => EnergyClass::Drive,
            EffectKind::FinDragScale
            | EffectKind::HeadDragScale
            | EffectKind::HeadDragLaw
            | EffectKind::FinStiffnessScale => EnergyClass::Parameter,
        }
    }

    /// The generalized coordinates (`surge`, `sway`, `yaw`, `fin bending`, `drive`) on
    /// which the effect's force acts first.
    pub fn coordinates(self) -> &'static [&'static str] {
        match self {
            EffectKind::YawDamping => &["yaw"],
            EffectKind::TetherDrag => &["surge", "sway"],
            EffectKind::WallEffect => &["sway", "yaw"],
            EffectKind::SurfaceResistance => &["fin bending", "drive"],
            EffectKind::AddedMass => &["fin bending"],
            EffectKind::ReactiveThrust => &["surge", "fin bending"],
            EffectKind::SupplySag => &["drive", "fin bending"],
            EffectKind::PwmDrive => &["drive", "fin bending"],
            EffectKind::CurrentLimit => &["drive", "fin bending"],
            EffectKind::MomentGain => &["fin bending"],
            EffectKind::FinDragScale => &["fin bending", "surge"],
            EffectKind::HeadDragScale => &["surge"],
            EffectKind::HeadDragLaw => &["surge"],
            EffectKind::RelaxationTime => &["fin bending"],
            EffectKind::FinStiffnessScale => &["fin bending"],
        }
    }

    /// The entry with the catalog's default values.
    pub fn default_config(self) -> EffectConfig {
        match self {
            EffectKind::YawDamping => EffectConfig::YawDamping(YawDamping::default()),
            EffectKind::TetherDrag => EffectConfig::TetherDrag(TetherDrag::default()),
            EffectKind::WallEffect => EffectConfig::WallEffect(WallEffect::default()),
            EffectKind::SurfaceResistance => {
                EffectConfig::SurfaceResistance(SurfaceResistance::default())
            }
            EffectKind::AddedMass => EffectConfig::AddedMass(AddedMass::default()),
            EffectKind::ReactiveThrust => EffectConfig::ReactiveThrust(ReactiveThrust::default()),
            EffectKind::SupplySag => EffectConfig::SupplySag(SupplySag::default()),
            EffectKind::PwmDrive => EffectConfig::PwmDrive(PwmDrive::default()),
            EffectKind::CurrentLimit => EffectConfig::CurrentLimit(CurrentLimit::default()),
            EffectKind::MomentGain => EffectConfig::MomentGain(MomentGain::default()),
            EffectKind::FinDragScale => EffectConfig::FinDragScale(FinDragScale::default()),
            EffectKind::HeadDragScale => EffectConfig::HeadDragScale(HeadDragScale::default()),
            EffectKind::HeadDragLaw => EffectConfig::HeadDragLaw(HeadDragLaw::default()),
            EffectKind::RelaxationTime => EffectConfig::RelaxationTime(RelaxationTime::default()),
            EffectKind::FinStiffnessScale => {
                EffectConfig::FinStiffnessScale(FinStiffnessScale::default())
            }
        }
    }

    /// The parameters a diagnosis fits, primary first. The others keep the values of the
    /// base entry (the catalog default or the user's `--effect-param`). An effect without
    /// fitted parameters (`pwm_drive`) is tested as configured.
    pub fn fit_parameters(self) -> Vec<FitParameter> {
        let lin = |field, probe, upper| FitParameter {
            field,
            scale: ParameterScale::Linear,
            null: 0.0,
            probe,
            lower: 0.0,
            upper,
        };
        let signed = |field, probe: f64, upper: f64| FitParameter {
            field,
            scale: ParameterScale::Linear,
            null: 0.0,
            probe,
            lower: -upper,
            upper,
        };
        let factor = |probe, lower, upper| FitParameter {
            field: "factor",
            scale: ParameterScale::Log,
            null: 1.0,
            probe,
            lower,
            upper,
        };
        let recip = |field, probe, lower, upper| FitParameter {
            field,
            scale: ParameterScale::Reciprocal,
            null: f64::INFINITY,
            probe,
            lower,
            upper,
        };
        match self {
            EffectKind::YawDamping => vec![
                lin("quadratic_nms2_per_rad2", 4.0e-5, 1e-2),
                lin("linear_nms_per_rad", 1.0e-5, 1e-3),
            ],
            EffectKind::TetherDrag => vec![
                lin("linear_n_per_mps", 5.0e-4, 1.0),
                lin("tension_n", 3.0e-6, 1e-3),
            ],
            EffectKind::WallEffect => vec![
                signed("force_n", 1.5e-5, 1e-3),
                signed("moment_nm", 3.0e-7, 1e-4),
            ],
            EffectKind::SurfaceResistance => vec![lin("electrode_resistance_ohm", 3.0, 1e3)],
            EffectKind::AddedMass => vec![lin("coefficient", 0.05, 3.0)],
            EffectKind::ReactiveThrust => vec![lin("coefficient", 0.02, 3.0)],
            EffectKind::SupplySag => vec![
                lin("source_resistance_ohm", 0.8, 1e3),
                lin("droop_pct_per_min", 30.0, 100.0),
            ],
            // The firmware's update rate and supply are known to whoever wrote it; the
            // staircase's signature is not smooth in the rate (the samples beat with the
            // drive), so the diagnosis tests the PWM as configured instead of fitting it.
            EffectKind::PwmDrive => vec![],
            EffectKind::CurrentLimit => vec![recip("max_current_a", 0.35, 0.01, 10.0)],
            EffectKind::MomentGain => vec![factor(1.1, 0.2, 5.0)],
            EffectKind::FinDragScale => vec![factor(1.3, 0.1, 10.0)],
            EffectKind::HeadDragScale => vec![factor(1.5, 0.1, 10.0)],
            // From eq 4.20 (0) toward the constant (1); the constant stays at eq 4.20's
            // value at 10 mm/s (a free constant would duplicate `head_drag_scale`). The
            // probe times the validation's largest multiple (3) stays below 1.
            EffectKind::HeadDragLaw => vec![lin("fraction", 0.3, 1.0)],
            EffectKind::RelaxationTime => vec![factor(1.15, 0.1, 10.0)],
            EffectKind::FinStiffnessScale => vec![factor(1.2, 0.05, 20.0)],
        }
    }

    /// Whether the effect can act on `model`; the reason when it cannot.
    pub fn applicable(self, model: &ModelConfig) -> Result<(), &'static str> {
        let vehicle = model.kind == ModelKind::Vehicle;
        let water = model.medium() == Medium::Water;
        match self {
            EffectKind::YawDamping
            | EffectKind::TetherDrag
            | EffectKind::WallEffect
            | EffectKind::HeadDragScale
            | EffectKind::HeadDragLaw
                if !vehicle =>
            {
                Err("acts on the head, and a clamped strip has none")
            }
            EffectKind::AddedMass | EffectKind::ReactiveThrust | EffectKind::FinDragScale
                if !water =>
            {
                Err("acts through the water, and the model runs in air")
            }
            EffectKind::RelaxationTime if !model.electrical.has_relaxation() => {
                Err("the moment model has no relaxation (tau_u2 = 0)")
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_fit_fields_exist() {
        for k in EffectKind::ALL {
            assert_eq!(EffectKind::from_name(k.name()), Some(k));
            let c = k.default_config();
            assert_eq!(c.kind(), k);
            for p in k.fit_parameters() {
                assert!(c.get(p.field).is_some(), "{} has no {}", k.name(), p.field);
                assert!(p.probe > p.lower && p.probe < p.upper, "{}", p.field);
                let s = p.coordinate(p.probe);
                assert!((p.value(s) - p.probe).abs() < 1e-12 * p.probe.abs().max(1.0));
            }
        }
        assert!(EffectKind::YawDamping
            .applicable(&crate::dynamics::Preset::BenchStrip.config())
            .is_err());
        assert!(EffectKind::MomentGain
            .applicable(&crate::dynamics::Preset::BenchStrip.config())
            .is_ok());
    }
}
