//! Integrator settings as they appear under `solver:` in a scenario file.
//!
//! Every field has a default, so a scenario may give none, some or all of them; unknown
//! keys are rejected. [`SolverOptions::validate`] names the offending field as
//! `solver.<field>`.
//!
//! The tolerances are normally picked by an [`Accuracy`] target in physical units (the
//! vehicle's position and heading error over a 60 s run, `solver.accuracy`), not given as
//! solver knobs: [`Accuracy::tolerances`] maps the target to `rtol`, `atol` and
//! `max_step_s`, calibrated by `ipmc bench --work-precision` (`docs/solver.md`). An
//! explicit `rtol`, `atol` or `max_step_s` overrides what the target picks.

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
    /// Rodas4 (Hairer & Wanner, the code RODAS): a six-stage, fourth-order, L-stable,
    /// stiffly accurate Rosenbrock method with a third-order error estimate. Two stages
    /// fewer than `rosenbrock` per step; measured against it on the fin in
    /// `docs/solver.md` ("Work-precision").
    Rodas4,
    /// Dormand-Prince 5(4) with its fourth-order dense output: explicit, for non-stiff
    /// problems and for cross-checking the Rosenbrock results. Its step is limited by the
    /// stability of the highest beam mode (about 3.3 / omega_top).
    Dopri5,
}

impl Method {
    /// The scheme's published name, for reports and benchmark tables (`rodas5p`,
    /// `ros34pw2`, `rodas4`, `dopri5`); the scenario key is the serde name.
    pub fn scheme_name(self) -> &'static str {
        match self {
            Method::Rosenbrock => "rodas5p",
            Method::Ros34pw2 => "ros34pw2",
            Method::Rodas4 => "rodas4",
            Method::Dopri5 => "dopri5",
        }
    }
}

/// Tolerances, step bounds and budgets of the error-controlled integrators.
///
/// Built from an accuracy target ([`SolverOptions::from_accuracy`]; the default is
/// [`Accuracy::default`], 0.1 mm and 1e-4 rad over 60 s). In a scenario,
/// `solver.accuracy` picks `rtol`, `atol` and `max_step_s`; each of these three given
/// explicitly overrides the pick. A scenario that gives `rtol` but no `accuracy` gets the
/// fixed settings of the tolerance-driven API (`atol` 1e-9, `max_step_s` 0.01 unless
/// given), so files written before the accuracy target keep their meaning. In Rust,
/// `SolverOptions { rtol: 1e-5, ..SolverOptions::default() }` overrides `rtol` and keeps
/// the other two picks of the default target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverOptions {
    /// Integration scheme, `rosenbrock` (Rodas5P), `ros34pw2`, `rodas4` or `dopri5`. Default
    /// `rosenbrock`.
    pub method: Method,
    /// The accuracy target the tolerances were picked for; `None` when they were all given
    /// explicitly (a scenario with `rtol` and no `accuracy`). Default
    /// [`Accuracy::default`]. Changing this field afterwards does not change the
    /// tolerances: use [`SolverOptions::from_accuracy`] or [`SolverOptions::with_accuracy`].
    pub accuracy: Option<Accuracy>,
    /// Relative tolerance of the local error (dimensionless). Default: picked by
    /// `accuracy` ([`Accuracy::tolerances`]).
    pub rtol: f64,
    /// Absolute tolerance of the local error, in the units of each state entry (metres,
    /// radians, metres per second, ...). Default: picked by `accuracy`; 1e-9 when
    /// tolerances are given without `accuracy`.
    pub atol: f64,
    /// First step, seconds. Default: estimated from the initial derivative (and after
    /// every restart).
    pub initial_step_s: Option<f64>,
    /// Largest step, seconds. Default: picked by `accuracy`; 0.01 when tolerances are
    /// given without `accuracy`.
    pub max_step_s: f64,
    /// Smallest step, seconds: when the error control asks for less, the run stops with a
    /// step-size-collapse error naming the time and the state. Default 1e-12.
    pub min_step_s: f64,
    /// Largest number of attempted steps (accepted plus rejected) over the integrator's
    /// life. Default 50 000 000.
    pub max_steps: usize,
    /// Rosenbrock schemes only: the Jacobian `df/dy` is re-evaluated at the latest after
    /// this many accepted steps (1 = every step), after a rejected step computed with an
    /// older Jacobian, and after `set_state`. Both Rosenbrock schemes stay convergent with a
    /// reused Jacobian (Rodas5P with order 2, ROS34PW2 with its full order 3), so the age
    /// trades Jacobian evaluations (dim right-hand sides each, by finite differences)
    /// against smaller steps. Default 20 (measured best on the fin-like reference problem,
    /// `docs/solver.md`); use 1 with an analytic Jacobian that is cheap.
    pub jacobian_max_age: usize,
    /// The weight of the fin's top elastic modes in the error norm (dimensionless, in
    /// (0, 1]): the local error of the beam coordinates and rates is measured in the
    /// modes of the clamped fin at rest, and those above [`SolverOptions::top_mode_above_hz`]
    /// count with this factor; 1 weighs every state alike (the plain norm). Default `None`:
    /// 1 in open loop (what the accuracy targets are calibrated with) and
    /// [`CLOSED_LOOP_TOP_MODE_WEIGHT`] where a controller replaces the drive at every
    /// update (`Simulator::weigh_top_modes_for_closed_loop`; measured in `docs/solver.md`,
    /// "Where the closed loop's steps go"). [`SolverOptions::tight`] and tolerance-driven
    /// scenarios give 1.
    pub top_mode_weight: Option<f64>,
    /// Frequency above which a mode of the clamped fin counts as a top mode, Hz. Default
    /// 50 (25 drive periods of the 2 Hz stroke; the fin's first two modes, about 5 and 30 Hz,
    /// stay fully weighted, at n = 2 the 103 and 299 Hz modes are weighted down).
    pub top_mode_above_hz: f64,
}

/// The weight of the fin's top modes where a controller updates the drive and the scenario
/// gives no `solver.top_mode_weight`: on the ch 5 loop over 300 s (`ipmc bench
/// --closed-loop`, tuning) 34 743 steps instead of 192 697 at the default accuracy, 0.009 mm
/// and 3.7e-5 rad from a tight reference; checked on other loops in `docs/solver.md`.
pub const CLOSED_LOOP_TOP_MODE_WEIGHT: f64 = 0.01;

/// An accuracy target in physical units: the largest error of the vehicle's head position
/// and heading over a 60 s run, against a tight reference. It picks the integrator's
/// tolerances ([`Accuracy::tolerances`]), calibrated on the default scenario at n = 2..4
/// by `ipmc bench --work-precision` with a safety factor (`docs/solver.md`). The error of
/// an error-controlled run grows roughly in proportion to its length: for a run much
/// longer than 60 s, give a proportionally smaller target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Accuracy {
    /// Largest position error of the head's centre of mass, m. Default 1e-4 (0.1 mm, a
    /// fifth of the overhead camera's noise).
    #[serde(default = "default_position_m")]
    pub position_m: f64,
    /// Largest heading error, rad. Default 1e-4.
    #[serde(default = "default_heading_rad")]
    pub heading_rad: f64,
}

fn default_position_m() -> f64 {
    1e-4
}
fn default_heading_rad() -> f64 {
    1e-4
}

impl Default for Accuracy {
    fn default() -> Self {
        Self {
            position_m: default_position_m(),
            heading_rad: default_heading_rad(),
        }
    }
}

/// The integrator settings an [`Accuracy`] picks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, in the units of each state entry.
    pub atol: f64,
    /// Largest step, s.
    pub max_step_s: f64,
}

/// Calibration of [`Accuracy::tolerances`], measured by `ipmc bench --work-precision
/// --targets-only` on the default scenario (Rodas5P, max step [`MAX_STEP_S`],
/// `atol = 1e-3 rtol`, 60 s, against Rodas5P at rtol 1e-10): per rtol, tightest first, the
/// largest head position error (m) and heading error (rad) over the run, the worst of
/// n = 2, 3, 4 elements (table in `docs/solver.md`). The rtol 4e-6, 4e-5, 1.2e-4, 4e-4,
/// 1.2e-3 and 4e-3 points are the rows of an earlier, provisional mapping (rtol = 4
/// position_m), measured in the same run. The errors scatter by up to 5x between
/// neighbouring tolerances (the pattern of rejected steps changes), hence the envelope
/// and the safety factor.
const CALIBRATION: [(f64, f64, f64); 15] = [
    (1e-6, 5.53e-7, 7.52e-8),
    (4e-6, 2.83e-6, 3.12e-7),
    (1e-5, 2.25e-6, 1.06e-6),
    (3e-5, 1.89e-5, 3.71e-6),
    (4e-5, 4.46e-6, 4.28e-6),
    (1e-4, 9.0e-6, 1.47e-5),
    (1.2e-4, 4.93e-5, 1.47e-5),
    (3e-4, 3.77e-5, 3.11e-5),
    (4e-4, 1.79e-4, 8.87e-5),
    (6e-4, 1.2e-4, 7.11e-5),
    (1e-3, 3.77e-4, 1.15e-4),
    (1.2e-3, 3.83e-4, 1.9e-4),
    (3e-3, 1.63e-3, 1.74e-3),
    (4e-3, 2.67e-3, 1.33e-3),
    (1e-2, 5.37e-3, 7.49e-3),
];
/// The calibrated errors are kept this many times below the target (the calibration is
/// one scenario; other drives and vehicles differ).
const SAFETY: f64 = 2.0;
/// `atol = ATOL_PER_RTOL rtol`: the state entries that matter are metres and radians of
/// order 1e-3..1e-1 (fin deflections, the head's progress), volts of order 1.
const ATOL_PER_RTOL: f64 = 1e-3;
/// Largest step the target picks, s: a tenth of the 2 Hz drive period. Below rtol 1e-4
/// the former fixed 0.01 s held the step, not the error (issue 12); a longer limit gives
/// the error control the choice.
const MAX_STEP_S: f64 = 0.05;

/// The loosest rtol whose calibrated error, times [`SAFETY`], stays within `target` in
/// column `col` (1 = position, 2 = heading): log-log interpolation between the
/// calibration points of the monotone envelope (an error never counts as smaller than
/// that of a tighter rtol), proportional extrapolation beyond the tightest point.
fn rtol_for(target: f64, col: usize) -> f64 {
    let err = |k: usize| match col {
        1 => CALIBRATION[k].1,
        _ => CALIBRATION[k].2,
    };
    let allowed = target / SAFETY;
    let mut envelope = [0.0; CALIBRATION.len()];
    let mut m = 0.0f64;
    for (k, e) in envelope.iter_mut().enumerate() {
        m = m.max(err(k));
        *e = m;
    }
    if allowed < envelope[0] {
        return CALIBRATION[0].0 * allowed / envelope[0];
    }
    for k in 1..CALIBRATION.len() {
        if allowed < envelope[k] {
            let (r0, r1) = (CALIBRATION[k - 1].0.ln(), CALIBRATION[k].0.ln());
            let (e0, e1) = (envelope[k - 1].ln(), envelope[k].ln());
            if e1 <= e0 {
                return CALIBRATION[k - 1].0;
            }
            let w = (allowed.ln() - e0) / (e1 - e0);
            return (r0 + w * (r1 - r0)).exp();
        }
    }
    CALIBRATION[CALIBRATION.len() - 1].0
}

impl Accuracy {
    /// The tolerances and step limit that meet this target on the default scenario: the
    /// tighter of the rtol the position target and the heading target pick, limited to
    /// 1e-12..1e-2.
    pub fn tolerances(&self) -> Tolerances {
        let rtol = rtol_for(self.position_m, 1)
            .min(rtol_for(self.heading_rad, 2))
            .clamp(1e-12, 1e-2);
        Tolerances {
            rtol,
            atol: ATOL_PER_RTOL * rtol,
            max_step_s: MAX_STEP_S,
        }
    }

    /// Checks both fields; errors name them as `solver.accuracy.<field>`.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (field, v) in [
            ("solver.accuracy.position_m", self.position_m),
            ("solver.accuracy.heading_rad", self.heading_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::invalid(
                    field,
                    v,
                    "must be a positive, finite error (1e-4 is the default)",
                ));
            }
        }
        Ok(())
    }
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
fn default_top_mode_above_hz() -> f64 {
    50.0
}

impl Default for SolverOptions {
    /// The default accuracy target, [`Accuracy::default`].
    fn default() -> Self {
        Self::from_accuracy(Accuracy::default())
    }
}

/// `solver:` as written: every field optional, so that explicit tolerances can be told
/// from picked ones.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SolverOptionsFile {
    #[serde(default)]
    method: Method,
    #[serde(default)]
    accuracy: Option<Accuracy>,
    #[serde(default)]
    rtol: Option<f64>,
    #[serde(default)]
    atol: Option<f64>,
    #[serde(default)]
    initial_step_s: Option<f64>,
    #[serde(default)]
    max_step_s: Option<f64>,
    #[serde(default = "default_min_step_s")]
    min_step_s: f64,
    #[serde(default = "default_max_steps")]
    max_steps: usize,
    #[serde(default = "default_jacobian_max_age")]
    jacobian_max_age: usize,
    #[serde(default)]
    top_mode_weight: Option<f64>,
    #[serde(default = "default_top_mode_above_hz")]
    top_mode_above_hz: f64,
}

impl<'de> Deserialize<'de> for SolverOptions {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let f = SolverOptionsFile::deserialize(d)?;
        let tolerance_driven = f.accuracy.is_none() && f.rtol.is_some();
        let mut o = if tolerance_driven {
            Self::tight()
        } else {
            Self::from_accuracy(f.accuracy.unwrap_or_default())
        };
        o.method = f.method;
        o.rtol = f.rtol.unwrap_or(o.rtol);
        o.atol = f.atol.unwrap_or(o.atol);
        o.max_step_s = f.max_step_s.unwrap_or(o.max_step_s);
        o.initial_step_s = f.initial_step_s;
        o.min_step_s = f.min_step_s;
        o.max_steps = f.max_steps;
        o.jacobian_max_age = f.jacobian_max_age;
        o.top_mode_weight = f.top_mode_weight.or(o.top_mode_weight);
        o.top_mode_above_hz = f.top_mode_above_hz;
        Ok(o)
    }
}

impl SolverOptions {
    /// The default scheme with the tolerances and step limit `accuracy` picks
    /// ([`Accuracy::tolerances`]).
    pub fn from_accuracy(accuracy: Accuracy) -> Self {
        let t = accuracy.tolerances();
        Self {
            method: Method::default(),
            accuracy: Some(accuracy),
            rtol: t.rtol,
            atol: t.atol,
            initial_step_s: None,
            max_step_s: t.max_step_s,
            min_step_s: default_min_step_s(),
            max_steps: default_max_steps(),
            jacobian_max_age: default_jacobian_max_age(),
            top_mode_weight: None,
            top_mode_above_hz: default_top_mode_above_hz(),
        }
    }

    /// These options with the tolerances and step limit of `accuracy` (the scheme and the
    /// budgets stay).
    pub fn with_accuracy(mut self, accuracy: Accuracy) -> Self {
        let t = accuracy.tolerances();
        self.accuracy = Some(accuracy);
        self.rtol = t.rtol;
        self.atol = t.atol;
        self.max_step_s = t.max_step_s;
        self
    }

    /// The tolerance-driven settings of the earlier API (rtol 1e-6, atol 1e-9, max step
    /// 0.01 s, every state weighed alike): about 200 times tighter than the default accuracy target, for references
    /// and for checks that compare against the seed's numbers to many digits.
    pub fn tight() -> Self {
        Self {
            accuracy: None,
            rtol: default_rtol(),
            atol: default_atol(),
            max_step_s: default_max_step_s(),
            top_mode_weight: Some(1.0),
            ..Self::default()
        }
    }

    /// An explicit Dormand-Prince run at `rtol` and `atol` with no step limit: a reference
    /// solution that shares no code path with the Rosenbrock schemes it checks.
    pub fn dopri5_reference(rtol: f64, atol: f64) -> Self {
        Self {
            method: Method::Dopri5,
            rtol,
            atol,
            max_step_s: f64::INFINITY,
            ..Self::tight()
        }
    }

    /// Checks every field; errors name the field as `solver.<field>` and say what is allowed.
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(a) = &self.accuracy {
            a.validate()?;
        }
        // Below about 100 machine epsilons the local error cannot be resolved at all.
        if !(self.rtol.is_finite() && self.rtol >= 1e-14 && self.rtol < 1.0) {
            return Err(ModelError::invalid(
                "solver.rtol",
                self.rtol,
                "must be at least 1e-14 and below 1 (the default accuracy target picks about 3e-4; 1e-6 is the tight setting)",
            ));
        }
        // A zero absolute tolerance would make the error weight of a vanishing state entry
        // zero, and every step would be rejected.
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(ModelError::invalid(
                "solver.atol",
                self.atol,
                "must be a positive, finite number in the units of the state (the default accuracy target picks about 3e-7; 1e-9 is the tight setting)",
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
        if let Some(w) = self.top_mode_weight {
            if !(w > 0.0 && w <= 1.0) {
                return Err(ModelError::invalid(
                    "solver.top_mode_weight",
                    w,
                    "must lie in (0, 1] (1 weighs every state alike; left out: 1 in open loop, 0.01 in closed loop)",
                ));
            }
        }
        if !(self.top_mode_above_hz.is_finite() && self.top_mode_above_hz > 0.0) {
            return Err(ModelError::invalid(
                "solver.top_mode_above_hz",
                self.top_mode_above_hz,
                "must be a positive, finite frequency in Hz (50 is the default)",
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
mod tests;
