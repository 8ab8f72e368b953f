//! The step driver shared by both schemes: step-size selection, landing on requested
//! times, divergence detection, restarts and dense output.
//!
//! Every accepted step leaves a cubic (Rosenbrock: Hermite interpolation of the values and
//! derivatives at both ends, accurate to O(h^4) whatever the Jacobian) or quartic
//! (Dormand-Prince: its own dense output, Hairer's `CONTD5`) polynomial over `[t_prev, t]`,
//! so that outputs at a fixed sample rate never constrain the step. Both are stored as
//! `y(t_prev + theta h) = (1 - theta) y0 + theta y1 + theta (1 - theta) (K1 + theta (K2 +
//! theta K3))`. The derivative at the end of a step is also the first stage of the next
//! one, so the Hermite data cost nothing extra.

use serde::Serialize;

use super::controller::{error_norm, weighted_norm, PiController};
use super::dopri5::Dopri5;
use super::error_transform::ErrorTransform;
use super::rosenbrock::{AttemptFailure, Rosenbrock};
use super::tableau::RosenbrockTableau;
use super::{Method, OdeSystem, SolverOptions};
use crate::{format_state, ModelError};

/// Work counters of an integration.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (error too large, singular matrix, non-finite stage).
    pub rejected: usize,
    /// Right-hand-side evaluations, finite-difference Jacobians included.
    pub rhs_evals: usize,
    /// Jacobian evaluations (analytic or by finite differences).
    pub jacobian_evals: usize,
    /// LU factorizations of the Rosenbrock matrix `I / (h gamma) - J`.
    pub lu_factorizations: usize,
}

/// The scheme-specific part of the integrator.
#[derive(Debug, Clone)]
enum Scheme {
    Rosenbrock(Box<Rosenbrock>),
    Dopri5(Dopri5),
}

/// Consecutive singular Rosenbrock matrices tolerated (each retried with a 4x smaller step).
const MAX_SINGULAR_RETRIES: usize = 5;

/// An error-controlled integrator of `y' = f(t, y)`, forward in time.
#[derive(Debug, Clone)]
pub struct Integrator {
    options: SolverOptions,
    dim: usize,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    /// `f(t, y)` when `fy_valid`.
    fy: Vec<f64>,
    fy_valid: bool,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    err: Vec<f64>,
    /// Dense output of the last accepted step: `y0`, `y1`, `K1`, `K2`, `K3` of
    /// `y(theta) = (1 - theta) y0 + theta y1 + theta (1 - theta) (K1 + theta (K2 + theta K3))`.
    dense: Vec<f64>,
    /// Step to try next; `None` asks for an estimate.
    h_next: Option<f64>,
    controller: PiController,
    scheme: Scheme,
    stats: SolverStats,
    /// Applied to the error estimate before its norm (`error_transform`); `None`: the plain
    /// weighted RMS norm.
    error_transform: Option<ErrorTransform>,
}

impl Integrator {
    /// Prepares an integration from `y0` at `t0_s`, allocating all work space.
    pub fn new(options: &SolverOptions, t0_s: f64, y0: &[f64]) -> Result<Self, ModelError> {
        options.validate()?;
        if !t0_s.is_finite() {
            return Err(ModelError::InvalidInput(format!(
                "the initial time must be finite, got {t0_s}"
            )));
        }
        if y0.is_empty() {
            return Err(ModelError::InvalidInput(
                "the initial state is empty: the system needs at least one state".into(),
            ));
        }
        if y0.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                t_s: t0_s,
                state: format_state(y0),
            });
        }
        let dim = y0.len();
        let rosenbrock = |tab| {
            Scheme::Rosenbrock(Box::new(Rosenbrock::new(
                tab,
                dim,
                options.jacobian_max_age,
            )))
        };
        let scheme = match options.method {
            Method::Rosenbrock => rosenbrock(RosenbrockTableau::rodas5p()),
            Method::Ros34pw2 => rosenbrock(RosenbrockTableau::ros34pw2()),
            Method::Rodas4 => rosenbrock(RosenbrockTableau::rodas4()),
            Method::Dopri5 => Scheme::Dopri5(Dopri5::new(dim)),
        };
        let k = match &scheme {
            Scheme::Rosenbrock(r) => r.controller_k(),
            Scheme::Dopri5(d) => d.controller_k(),
        };
        let mut dense = vec![0.0; 5 * dim];
        dense[..dim].copy_from_slice(y0);
        dense[dim..2 * dim].copy_from_slice(y0);
        Ok(Self {
            options: options.clone(),
            dim,
            t: t0_s,
            t_prev: t0_s,
            y: y0.to_vec(),
            fy: vec![0.0; dim],
            fy_valid: false,
            y_new: vec![0.0; dim],
            f_new: vec![0.0; dim],
            err: vec![0.0; dim],
            dense,
            h_next: options.initial_step_s,
            // The predictive controller for Rodas5P (measured on the fin, see
            // `controller`); ROS34PW2 and Dormand-Prince keep the PI controller they were
            // measured with.
            controller: match options.method {
                Method::Rosenbrock | Method::Rodas4 => PiController::predictive(k),
                Method::Ros34pw2 | Method::Dopri5 => PiController::new(k),
            },
            scheme,
            stats: SolverStats::default(),
            error_transform: None,
        })
    }

    /// Measures the local error as `T e` on the transform's blocks from the next step on
    /// (see [`ErrorTransform`]); `None` restores the plain norm.
    pub fn set_error_transform(
        &mut self,
        transform: Option<ErrorTransform>,
    ) -> Result<(), ModelError> {
        if let Some(t) = &transform {
            if t.extent() > self.dim {
                return Err(ModelError::InvalidInput(format!(
                    "the error transform reaches state entry {} of a system with {}",
                    t.extent(),
                    self.dim
                )));
            }
        }
        self.install_error_transform(transform);
        Ok(())
    }

    /// [`Integrator::set_error_transform`] for a transform known to fit the state.
    pub(crate) fn install_error_transform(&mut self, transform: Option<ErrorTransform>) {
        debug_assert!(transform.as_ref().is_none_or(|t| t.extent() <= self.dim));
        self.error_transform = transform;
    }

    /// Current time, seconds.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start of the last accepted step (equal to [`Integrator::t`] before the first step
    /// and after [`Integrator::set_state`]).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Work counters so far.
    pub fn stats(&self) -> &SolverStats {
        &self.stats
    }

    /// Name of the scheme in use: `Rodas5P`, `ROS34PW2` or `Dopri5`.
    pub fn scheme_name(&self) -> &'static str {
        match &self.scheme {
            Scheme::Rosenbrock(r) => r.name(),
            Scheme::Dopri5(_) => "Dopri5",
        }
    }

    /// Test hook: the Rosenbrock Jacobian is kept for `jacobian_max_age` steps, whatever
    /// they cost.
    #[cfg(test)]
    pub(crate) fn freeze_jacobian_age_rule(&mut self) {
        if let Scheme::Rosenbrock(r) = &mut self.scheme {
            r.disable_work_rule();
        }
    }

    /// The options the integrator was built with.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// The step size the controller proposes next, if it has one (none right after the
    /// start or a restart, when it will be estimated).
    pub fn next_step_s(&self) -> Option<f64> {
        self.h_next
    }

    /// Call after a discontinuity of the input at the current time (a voltage step, a
    /// controller update): forgets the cached derivative, `df/dt` and the step history, and
    /// restarts with a cautious (estimated) step. The Jacobian `df/dy` is kept (it is
    /// replaced at the first rejected step). The dense output of the last step stays valid.
    pub fn restart(&mut self) {
        self.fy_valid = false;
        self.h_next = self.options.initial_step_s;
        self.controller.reset();
        if let Scheme::Rosenbrock(r) = &mut self.scheme {
            r.input_changed();
        }
    }

    /// Replaces the state at the current time (a reset); implies [`Integrator::restart`]
    /// and also forgets the Jacobian. The dense-output window collapses to the current
    /// instant.
    pub fn set_state(&mut self, y: &[f64]) {
        assert_eq!(
            y.len(),
            self.dim,
            "Integrator::set_state: state of length {} for a system of dimension {}",
            y.len(),
            self.dim
        );
        self.y.copy_from_slice(y);
        self.t_prev = self.t;
        self.dense.fill(0.0);
        self.dense[..self.dim].copy_from_slice(y);
        self.dense[self.dim..2 * self.dim].copy_from_slice(y);
        self.restart();
        if let Scheme::Rosenbrock(r) = &mut self.scheme {
            r.invalidate();
        }
    }

    /// Dense output inside the last accepted step `[t_prev, t]`: writes `y(t_s)` into `out`
    /// (third-order accurate for Rosenbrock, fourth-order for Dormand-Prince). Outside the
    /// window the polynomial is extrapolated, with no accuracy guarantee.
    pub fn interpolate(&self, t_s: f64, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.dim,
            "Integrator::interpolate: output of length {} for a system of dimension {}",
            out.len(),
            self.dim
        );
        let n = self.dim;
        let h = self.t - self.t_prev;
        let theta = if h > 0.0 {
            (t_s - self.t_prev) / h
        } else {
            0.0
        };
        let th1 = 1.0 - theta;
        let (y0, rest) = self.dense.split_at(n);
        let (y1, rest) = rest.split_at(n);
        let (k1, rest) = rest.split_at(n);
        let (k2, k3) = rest.split_at(n);
        for i in 0..n {
            out[i] = th1 * y0[i]
                + theta * y1[i]
                + theta * th1 * (k1[i] + theta * (k2[i] + theta * k3[i]));
        }
    }

    /// Advances until `t_end_s` exactly, calling `on_step` after each accepted step (for
    /// sampling the dense output).
    pub fn advance_to<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_end_s: f64,
        on_step: &mut dyn FnMut(&Integrator),
    ) -> Result<(), ModelError> {
        if !t_end_s.is_finite() || t_end_s < self.t {
            return Err(ModelError::InvalidInput(format!(
                "cannot advance from t = {} s to t = {t_end_s} s: the end time must be finite and not before the current time",
                self.t
            )));
        }
        while self.t < t_end_s {
            self.step(sys, t_end_s)?;
            on_step(self);
        }
        Ok(())
    }

    /// One accepted step, never past `t_limit_s`; it lands exactly on `t_limit_s` when that
    /// is within reach.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t_limit_s: f64,
    ) -> Result<(), ModelError> {
        if !t_limit_s.is_finite() || t_limit_s <= self.t {
            return Err(ModelError::InvalidInput(format!(
                "cannot step from t = {} s towards t = {t_limit_s} s: the limit must be finite and after the current time",
                self.t
            )));
        }
        if sys.dim() != self.dim {
            return Err(ModelError::InvalidInput(format!(
                "the system has dimension {} but the integrator was built for {}",
                sys.dim(),
                self.dim
            )));
        }
        if !self.fy_valid {
            sys.rhs(self.t, &self.y, &mut self.fy);
            self.stats.rhs_evals += 1;
            if self.fy.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite {
                    t_s: self.t,
                    state: format_state(&self.y),
                });
            }
            self.fy_valid = true;
        }
        let mut h = match self.h_next {
            Some(h) => h,
            None => self.initial_step(sys, t_limit_s),
        };
        let mut singular_retries = 0;
        loop {
            if self.stats.steps + self.stats.rejected >= self.options.max_steps {
                return Err(ModelError::TooManySteps {
                    t_s: self.t,
                    max_steps: self.options.max_steps,
                });
            }
            h = h.min(self.options.max_step_s);
            let remaining = t_limit_s - self.t;
            // Stretch by up to 1% rather than leave a sliver of a step before the limit.
            let lands = h * 1.01 >= remaining;
            let h_try = if lands { remaining } else { h };
            let t_end = if lands { t_limit_s } else { self.t + h_try };
            // The right-hand side is never evaluated at t_limit itself but one ulp before:
            // a caller stops at t_limit because the input jumps there, and the usual
            // right-continuous input (the new voltage from t_limit on) must not leak into
            // the stages of the step that ends there.
            let t_cap = t_limit_s.next_down();

            let attempt = match &mut self.scheme {
                Scheme::Rosenbrock(r) => r.attempt(
                    sys,
                    self.t,
                    t_cap,
                    &self.y,
                    &self.fy,
                    h_try,
                    &mut self.y_new,
                    &mut self.err,
                    &mut self.stats,
                )?,
                Scheme::Dopri5(d) => {
                    d.attempt(
                        sys,
                        self.t,
                        t_cap,
                        &self.y,
                        &self.fy,
                        h_try,
                        &mut self.y_new,
                        &mut self.err,
                        &mut self.stats,
                    );
                    Ok(())
                }
            };
            if let (Ok(()), Some(t)) = (&attempt, &mut self.error_transform) {
                t.apply(&mut self.err);
            }
            let err = match attempt {
                Ok(()) => error_norm(
                    &self.err,
                    &self.y,
                    &self.y_new,
                    self.options.rtol,
                    self.options.atol,
                ),
                Err(AttemptFailure::Singular) => {
                    singular_retries += 1;
                    self.stats.rejected += 1;
                    if singular_retries > MAX_SINGULAR_RETRIES {
                        return Err(ModelError::Singular {
                            what: "Rosenbrock matrix I/(h gamma) - J",
                            t_s: self.t,
                        });
                    }
                    h = h_try * 0.25;
                    self.check_min_step(h, false)?;
                    continue;
                }
            };

            if err <= 1.0 {
                // The derivative at the new point: stage 7 for Dormand-Prince, one more
                // evaluation for Rosenbrock. It is also the first stage of the next step.
                match &mut self.scheme {
                    Scheme::Rosenbrock(_) => {
                        sys.rhs(t_end.min(t_cap), &self.y_new, &mut self.f_new);
                        self.stats.rhs_evals += 1;
                    }
                    Scheme::Dopri5(d) => self.f_new.copy_from_slice(d.end_derivative()),
                }
                if self.f_new.iter().any(|v| !v.is_finite()) {
                    return Err(ModelError::NonFinite {
                        t_s: t_end,
                        state: format_state(&self.y_new),
                    });
                }
                if let Scheme::Rosenbrock(r) = &mut self.scheme {
                    r.on_accept();
                }
                self.store_dense(h_try);
                self.t_prev = self.t;
                self.t = t_end;
                std::mem::swap(&mut self.y, &mut self.y_new);
                std::mem::swap(&mut self.fy, &mut self.f_new);
                // After landing, the derivative in hand is the left limit at t_limit; the
                // next step starts from the value there (the input may have jumped).
                if lands {
                    self.fy_valid = false;
                }
                self.stats.steps += 1;

                let mut fac = self.controller.accept_step(err, h_try);
                if let Scheme::Rosenbrock(r) = &mut self.scheme {
                    fac = r.hold_factor(fac);
                }
                let mut h_next = h_try * fac;
                // A step shortened to land on the limit says little about the step the
                // solution allows: keep the earlier proposal if it was larger.
                if lands && h_try < h {
                    h_next = h_next.max(h);
                }
                self.h_next = Some(h_next.min(self.options.max_step_s));
                return Ok(());
            }

            self.stats.rejected += 1;
            if let Scheme::Rosenbrock(r) = &mut self.scheme {
                r.on_reject();
            }
            h = h_try * self.controller.reject(err);
            self.check_min_step(h, !err.is_finite())?;
        }
    }

    /// Fails with the time and state when the error control asks for a step below
    /// `min_step_s`; `non_finite` tells that the last attempt produced NaN or infinity.
    fn check_min_step(&self, h: f64, non_finite: bool) -> Result<(), ModelError> {
        if h >= self.options.min_step_s {
            return Ok(());
        }
        if non_finite {
            Err(ModelError::NonFinite {
                t_s: self.t,
                state: format_state(&self.y),
            })
        } else {
            Err(ModelError::StepSizeTooSmall {
                t_s: self.t,
                step_s: h,
                state: format_state(&self.y),
            })
        }
    }

    /// Stores the dense-output coefficients of the step of size `h` from `(y, fy)` to
    /// `(y_new, f_new)`.
    fn store_dense(&mut self, h: f64) {
        let n = self.dim;
        let (y0, rest) = self.dense.split_at_mut(n);
        let (y1, k) = rest.split_at_mut(n);
        y0.copy_from_slice(&self.y);
        y1.copy_from_slice(&self.y_new);
        let own = match &self.scheme {
            // The stiff-aware interpolant of Rodas5P assumes the exact Jacobian; with a
            // reused one it drops to second order, so the Rosenbrock schemes use the cubic
            // Hermite interpolant, whose accuracy does not depend on the Jacobian.
            Scheme::Rosenbrock(_) => false,
            Scheme::Dopri5(d) => {
                // Hairer's CONTD5 form r1 + theta (r2 + (1 - theta) (r3 + theta (r4 +
                // (1 - theta) r5))) rewritten in the common form.
                let (k1, rest) = k.split_at_mut(n);
                let (k2, k3) = rest.split_at_mut(n);
                d.dense_quartic(h, k3);
                for i in 0..n {
                    let dy = self.y_new[i] - self.y[i];
                    let r3 = h * self.fy[i] - dy;
                    let r4 = dy - h * self.f_new[i] - r3;
                    k1[i] = r3;
                    k2[i] = r4 + k3[i];
                    k3[i] = -k3[i];
                }
                true
            }
        };
        if !own {
            // Cubic Hermite interpolation of the values and derivatives at both ends.
            let (k1, rest) = k.split_at_mut(n);
            let (k2, k3) = rest.split_at_mut(n);
            for i in 0..n {
                let dy = self.y_new[i] - self.y[i];
                k1[i] = h * self.fy[i] - dy;
                k2[i] = 2.0 * dy - h * self.fy[i] - h * self.f_new[i];
            }
            k3.fill(0.0);
        }
    }

    /// Initial step from the derivative and one trial Euler step (Hairer, Norsett & Wanner,
    /// Solving ODEs I, sec II.4, "starting step size"), bounded by the step options.
    fn initial_step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_limit_s: f64) -> f64 {
        let (rtol, atol) = (self.options.rtol, self.options.atol);
        let order = match &self.scheme {
            Scheme::Rosenbrock(r) => r.controller_k(),
            Scheme::Dopri5(d) => d.controller_k(),
        } as f64;
        let d0 = weighted_norm(&self.y, &self.y, rtol, atol);
        let d1 = weighted_norm(&self.fy, &self.y, rtol, atol);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.options.max_step_s).min(t_limit_s - self.t);
        // One explicit Euler step estimates the second derivative.
        for i in 0..self.dim {
            self.y_new[i] = self.y[i] + h0 * self.fy[i];
        }
        sys.rhs(
            (self.t + h0).min(t_limit_s.next_down()),
            &self.y_new,
            &mut self.f_new,
        );
        self.stats.rhs_evals += 1;
        for i in 0..self.dim {
            self.err[i] = self.f_new[i] - self.fy[i];
        }
        let d2 = weighted_norm(&self.err, &self.y, rtol, atol) / h0;
        let dmax = d1.max(d2);
        let h1 = if dmax.is_finite() && dmax > 1e-15 {
            (0.01 / dmax).powf(1.0 / order)
        } else {
            (h0 * 1e-3).max(1e-6)
        };
        let h = (100.0 * h0).min(h1).min(self.options.max_step_s);
        if h.is_finite() {
            h.max(self.options.min_step_s)
        } else {
            h0.max(self.options.min_step_s)
        }
    }
}
