//! Integrator settings as they appear under `solver:` in a scenario file.
//!
//! Every field has a default, so a scenario may give none, some or all of them; unknown
//! keys are rejected. [`SolverOptions::validate`] names the offending field as
//! `solver.<field>`.

use serde::{Deserialize, Serialize};

use crate::ModelError;

/// The integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Rodas5P (Steinebach 2023): an eight-stage, fifth-order, L-stable, stiffly accurate
    /// Rosenbrock method with an L-stable fourth-order error estimate. Linearly implicit,
    /// so the stiff top beam mode does not limit the step; it stays second-order accurate
    /// with a reused Jacobian, so one finite-difference Jacobian serves up to
    /// `jacobian_max_age` steps. The default: the fastest scheme here on the fin at
    /// rtol 1e-4..1e-8 (see `docs/solver.md`).
    #[default]
    Rosenbrock,
    /// ROS34PW2 (Rang & Angermann 2005): a four-stage, third-order, L-stable Rosenbrock-W
    /// method, third order for *any* Jacobian approximation. About 2.5 times more work
    /// than `rosenbrock` on the fin at rtol 1e-6 (its error estimate is only second order),
    /// but the safer choice when the Jacobian is very inaccurate or changes quickly.
    Ros34pw2,
    /// Dormand-Prince 5(4) with its fourth-order dense output: explicit, for non-stiff
    /// problems and for cross-checking the Rosenbrock results. Its step is limited by the
    /// stability of the highest beam mode (about 3.3 / omega_top).
    Dopri5,
}

/// Tolerances, step bounds and budgets of the error-controlled integrators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    /// Integration scheme, `rosenbrock` (Rodas5P), `ros34pw2` or `dopri5`. Default
    /// `rosenbrock`.
    #[serde(default)]
    pub method: Method,
    /// Relative tolerance of the local error (dimensionless). Default 1e-6.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance of the local error, in the units of each state entry (metres,
    /// radians, metres per second, ...). Default 1e-9.
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// First step, seconds. Default: estimated from the initial derivative (and after
    /// every restart).
    #[serde(default)]
    pub initial_step_s: Option<f64>,
    /// Largest step, seconds. Default 0.01.
    #[serde(default = "default_max_step_s")]
    pub max_step_s: f64,
    /// Smallest step, seconds: when the error control asks for less, the run stops with a
    /// step-size-collapse error naming the time and the state. Default 1e-12.
    #[serde(default = "default_min_step_s")]
    pub min_step_s: f64,
    /// Largest number of attempted steps (accepted plus rejected) over the integrator's
    /// life. Default 50 000 000.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
    /// Rosenbrock schemes only: the Jacobian `df/dy` is re-evaluated at the latest after
    /// this many accepted steps (1 = every step), after a rejected step computed with an
    /// older Jacobian, and after `set_state`. Both Rosenbrock schemes stay convergent with a
    /// reused Jacobian (Rodas5P with order 2, ROS34PW2 with its full order 3), so the age
    /// trades Jacobian evaluations (dim right-hand sides each, by finite differences)
    /// against smaller steps. Default 20 (measured best on the fin-like reference problem,
    /// `docs/solver.md`); use 1 with an analytic Jacobian that is cheap.
    #[serde(default = "default_jacobian_max_age")]
    pub jacobian_max_age: usize,
}

fn default_rtol() -> f64 {
    1e-6
}
fn default_atol() -> f64 {
    1e-9
}
fn default_max_step_s() -> f64 {
    0.01
}
fn default_min_step_s() -> f64 {
    1e-12
}
fn default_max_steps() -> usize {
    50_000_000
}
fn default_jacobian_max_age() -> usize {
    20
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::default(),
            rtol: default_rtol(),
            atol: default_atol(),
            initial_step_s: None,
            max_step_s: default_max_step_s(),
            min_step_s: default_min_step_s(),
            max_steps: default_max_steps(),
            jacobian_max_age: default_jacobian_max_age(),
        }
    }
}

impl SolverOptions {
    /// Checks every field; errors name the field as `solver.<field>` and say what is allowed.
    pub fn validate(&self) -> Result<(), ModelError> {
        // Below about 100 machine epsilons the local error cannot be resolved at all.
        if !(self.rtol.is_finite() && self.rtol >= 1e-14 && self.rtol < 1.0) {
            return Err(ModelError::invalid(
                "solver.rtol",
                self.rtol,
                "must be at least 1e-14 and below 1 (1e-6 is the default)",
            ));
        }
        // A zero absolute tolerance would make the error weight of a vanishing state entry
        // zero, and every step would be rejected.
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(ModelError::invalid(
                "solver.atol",
                self.atol,
                "must be a positive, finite number in the units of the state (1e-9 is the default)",
            ));
        }
        if self.max_step_s.is_nan() || self.max_step_s <= 0.0 {
            return Err(ModelError::invalid(
                "solver.max_step_s",
                self.max_step_s,
                "must be a positive number of seconds (0.01 is the default)",
            ));
        }
        if !(self.min_step_s.is_finite() && self.min_step_s >= 0.0) {
            return Err(ModelError::invalid(
                "solver.min_step_s",
                self.min_step_s,
                "must be zero or a positive, finite number of seconds (1e-12 is the default)",
            ));
        }
        if self.min_step_s >= self.max_step_s {
            return Err(ModelError::invalid(
                "solver.min_step_s",
                self.min_step_s,
                format!(
                    "must be smaller than solver.max_step_s = {}",
                    self.max_step_s
                ),
            ));
        }
        if let Some(h) = self.initial_step_s {
            if !(h.is_finite() && h > 0.0) {
                return Err(ModelError::invalid(
                    "solver.initial_step_s",
                    h,
                    "must be a positive, finite number of seconds, or left out to estimate it",
                ));
            }
            if h < self.min_step_s || h > self.max_step_s {
                return Err(ModelError::invalid(
                    "solver.initial_step_s",
                    h,
                    format!(
                        "must lie between solver.min_step_s = {} and solver.max_step_s = {}",
                        self.min_step_s, self.max_step_s
                    ),
                ));
            }
        }
        if self.max_steps == 0 {
            return Err(ModelError::invalid(
                "solver.max_steps",
                0.0,
                "must be at least 1 (50000000 is the default)",
            ));
        }
        if self.jacobian_max_age == 0 {
            return Err(ModelError::invalid(
                "solver.jacobian_max_age",
                0.0,
                "must be at least 1 (1 re-evaluates the Jacobian every step; 20 is the default)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::value::{Error as ValueError, MapDeserializer, StrDeserializer};
    use serde::de::IntoDeserializer;

    #[test]
    fn defaults_are_valid_and_documented_values() {
        let o = SolverOptions::default();
        o.validate().unwrap();
        assert_eq!(o.method, Method::Rosenbrock);
        assert_eq!(o.rtol, 1e-6);
        assert_eq!(o.atol, 1e-9);
        assert_eq!(o.initial_step_s, None);
        assert_eq!(o.max_step_s, 0.01);
        assert_eq!(o.min_step_s, 1e-12);
        assert_eq!(o.max_steps, 50_000_000);
        assert_eq!(o.jacobian_max_age, 20);
    }

    #[test]
    fn each_bad_field_is_named() {
        let cases: Vec<(SolverOptions, &str)> = vec![
            (
                SolverOptions {
                    rtol: 0.0,
                    ..Default::default()
                },
                "solver.rtol",
            ),
            (
                SolverOptions {
                    rtol: f64::NAN,
                    ..Default::default()
                },
                "solver.rtol",
            ),
            (
                SolverOptions {
                    atol: 0.0,
                    ..Default::default()
                },
                "solver.atol",
            ),
            (
                SolverOptions {
                    max_step_s: -1.0,
                    ..Default::default()
                },
                "solver.max_step_s",
            ),
            (
                SolverOptions {
                    min_step_s: 0.1,
                    ..Default::default()
                },
                "solver.min_step_s",
            ),
            (
                SolverOptions {
                    initial_step_s: Some(1.0),
                    ..Default::default()
                },
                "solver.initial_step_s",
            ),
            (
                SolverOptions {
                    max_steps: 0,
                    ..Default::default()
                },
                "solver.max_steps",
            ),
            (
                SolverOptions {
                    jacobian_max_age: 0,
                    ..Default::default()
                },
                "solver.jacobian_max_age",
            ),
        ];
        for (o, field) in cases {
            match o.validate() {
                Err(ModelError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected an invalid-parameter error, got {other:?}"),
            }
        }
    }

    #[test]
    fn method_names_are_snake_case() {
        let d: StrDeserializer<ValueError> = "dopri5".into_deserializer();
        assert_eq!(Method::deserialize(d).unwrap(), Method::Dopri5);
        let d: StrDeserializer<ValueError> = "rosenbrock".into_deserializer();
        assert_eq!(Method::deserialize(d).unwrap(), Method::Rosenbrock);
        let d: StrDeserializer<ValueError> = "ros34pw2".into_deserializer();
        assert_eq!(Method::deserialize(d).unwrap(), Method::Ros34pw2);
        let d: StrDeserializer<ValueError> = "rk45".into_deserializer();
        assert!(Method::deserialize(d).is_err());
    }

    #[test]
    fn missing_fields_take_defaults_and_unknown_fields_are_rejected() {
        let d: MapDeserializer<_, ValueError> =
            MapDeserializer::new(vec![("rtol", 1e-8_f64), ("max_step_s", 0.5)].into_iter());
        let o = SolverOptions::deserialize(d).unwrap();
        assert_eq!(o.rtol, 1e-8);
        assert_eq!(o.max_step_s, 0.5);
        assert_eq!(o.atol, 1e-9);
        assert_eq!(o.jacobian_max_age, 20);

        let d: MapDeserializer<_, ValueError> =
            MapDeserializer::new(vec![("rtol", 1e-8_f64), ("tolerance", 0.5)].into_iter());
        let err = SolverOptions::deserialize(d).unwrap_err().to_string();
        assert!(err.contains("tolerance"), "{err}");
    }
}
