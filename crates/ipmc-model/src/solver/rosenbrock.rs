//! The linearly implicit Rosenbrock step and its Jacobian bookkeeping.
//!
//! The stage equations are those of [`super::tableau`]. The matrix `W` is an analytic or
//! finite-difference Jacobian that is *reused* over several steps: it is replaced after
//! `jacobian_max_age` accepted steps, after a rejected step that used an older one, and
//! once the steps taken with it have cost [`JACOBIAN_WORK_RATIO`] times its own price.
//! `f_t` is the last column of the Jacobian of the autonomous form `(y, t)' = (f, 1)`:
//!
//! - for the W-method ROS34PW2 it is evaluated with `W` and may be just as stale (its order
//!   holds for any matrix in place of the augmented Jacobian);
//! - for Rodas5P, whose full order needs an accurate `f_t` (a stale one costs it most of
//!   its efficiency on the periodically driven fin, measured in `docs/solver.md`), it is
//!   re-evaluated at every new step for one right-hand side.
//!
//! One factorization of `I / (h gamma) - W` (dense, or by blocks for the second-order
//! structure of a mechanical model, `linear.rs`) is kept as long as `h` and `W` stay the
//! same.

use super::jacobian::FiniteDifference;
use super::linear::StepMatrix;
use super::lu::LuFailure;
use super::tableau::RosenbrockTableau;
use super::{JacobianStructure, OdeSystem, SolverStats};
use crate::math::DMat;
use crate::{format_state, ModelError};

/// A Jacobian is also replaced once the steps taken with it have cost this many times
/// the `dim` right-hand sides of a finite-difference Jacobian. This keeps the Jacobian
/// share of the work near 1/4 whatever the size of the system: on a 2-state problem (Van
/// der Pol, mu = 1000) a fresh Jacobian at every step pays off tenfold, while on the
/// 18..42-state fin it is re-evaluated every 7..16 steps (measured in `docs/solver.md`).
const JACOBIAN_WORK_RATIO: usize = 3;

/// Longest run of steps with a fresh Jacobian imposed after reused Jacobians kept failing.
/// On the fin, whose Jacobian changes within a step (quadratic drag, stroke reversals
/// every 0.25 s), a Jacobian reused for a single step is rejected in about 70% of the
/// attempts and a rejection costs a whole step: the run grows to this length, so reuse is
/// tried once in 64 steps (1.5% of the steps) and the work rule above stays in force for
/// the problems where reuse pays.
const MAX_FRESH_RUN: usize = 64;

/// Why an attempted step could not produce an error estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum AttemptFailure {
    /// `I / (h gamma) - W` was singular: retry with a smaller step.
    Singular,
}

/// Work space and Jacobian bookkeeping of a Rosenbrock scheme.
#[derive(Debug, Clone)]
pub(crate) struct Rosenbrock {
    tab: RosenbrockTableau,
    dim: usize,
    /// The current `W ~ df/dy`.
    jac: DMat,
    /// The current `f_t ~ df/dt`.
    dfdt: Vec<f64>,
    /// The factorized `I / (h gamma) - W`, dense or by blocks (`linear.rs`).
    lu: StepMatrix,
    /// The structure `lu` was built for (the system's, learnt at its first step).
    structure: JacobianStructure,
    fd: FiniteDifference,
    /// Stage vectors `u_i`, stage after stage.
    u: Vec<f64>,
    ystage: Vec<f64>,
    /// Is `jac` usable at all?
    jac_valid: bool,
    /// Was `jac` evaluated at the current `(t, y)`?
    jac_fresh: bool,
    /// Was `dfdt` evaluated at the current `(t, y)` (with the current input)?
    dfdt_fresh: bool,
    /// Re-evaluate `dfdt` at every step (schemes that are not full-order W-methods).
    dfdt_every_step: bool,
    /// Accepted steps since `jac` was evaluated.
    jac_age: usize,
    max_age: usize,
    /// The step size `lu` was factorized for, if it matches the current `jac`.
    lu_h: Option<f64>,
    /// Right-hand sides spent in steps since `jac` was evaluated.
    rhs_since_jac: usize,
    /// Work (right-hand sides) a Jacobian may serve before it is replaced: at most
    /// [`JACOBIAN_WORK_RATIO`] dim, cut by 4 after each rejection with an old Jacobian
    /// and regrown by 10% per accepted step. `f64::INFINITY` freezes it in tests.
    jac_budget: f64,
    jac_budget_max: f64,
    /// Accepted steps still to be taken with a fresh Jacobian at every step, after a
    /// reused one failed.
    fresh_steps_left: usize,
    /// How many fresh-Jacobian steps the next failure of a reused Jacobian imposes:
    /// doubled at each failure (up to [`MAX_FRESH_RUN`]), halved at each success.
    fresh_run: usize,
}

impl Rosenbrock {
    pub(crate) fn new(tab: RosenbrockTableau, dim: usize, jacobian_max_age: usize) -> Self {
        Self {
            dim,
            jac: DMat::zeros(dim, dim),
            dfdt: vec![0.0; dim],
            lu: StepMatrix::new(dim, JacobianStructure::Dense),
            structure: JacobianStructure::Dense,
            fd: FiniteDifference::new(dim),
            u: vec![0.0; tab.stages * dim],
            ystage: vec![0.0; dim],
            jac_valid: false,
            jac_fresh: false,
            dfdt_fresh: false,
            dfdt_every_step: tab.w_order < tab.order,
            jac_age: 0,
            max_age: jacobian_max_age,
            lu_h: None,
            rhs_since_jac: 0,
            jac_budget: (JACOBIAN_WORK_RATIO * dim) as f64,
            jac_budget_max: (JACOBIAN_WORK_RATIO * dim) as f64,
            fresh_steps_left: 0,
            fresh_run: 1,
            tab,
        }
    }

    /// Keeps the Jacobian for `jacobian_max_age` steps whatever their cost (tests of the
    /// W-method property).
    #[cfg(test)]
    pub(crate) fn disable_work_rule(&mut self) {
        self.jac_budget = f64::INFINITY;
        self.jac_budget_max = f64::INFINITY;
    }

    /// Name of the tableau.
    pub(crate) fn name(&self) -> &'static str {
        self.tab.name
    }

    /// Order of the local error estimate plus one, for the step-size controller.
    pub(crate) fn controller_k(&self) -> usize {
        self.tab.embedded_order + 1
    }

    /// Forgets the Jacobian (after a new state).
    pub(crate) fn invalidate(&mut self) {
        self.jac_valid = false;
        self.jac_fresh = false;
        self.dfdt_fresh = false;
        self.lu_h = None;
    }

    /// After a discontinuity of the input: `df/dy` is kept (a Rosenbrock-W step tolerates
    /// an older one, and a rejection replaces it), `df/dt` is evaluated anew.
    pub(crate) fn input_changed(&mut self) {
        self.dfdt_fresh = false;
        self.jac_fresh = false;
    }

    /// Bookkeeping after an accepted step: the Jacobian gets one step older.
    pub(crate) fn on_accept(&mut self) {
        if !self.jac_fresh {
            // A reused Jacobian served: the next failure imposes a shorter fresh run.
            self.fresh_run = (self.fresh_run / 2).max(1);
        }
        self.fresh_steps_left = self.fresh_steps_left.saturating_sub(1);
        self.jac_age += 1;
        self.jac_fresh = false;
        self.jac_budget = (self.jac_budget * 1.1).clamp(1.0, self.jac_budget_max);
        if self.dfdt_every_step {
            self.dfdt_fresh = false;
        }
    }

    /// Bookkeeping after a rejected step: a Jacobian from an earlier point is replaced
    /// before the retry, since it may be what made the step fail.
    pub(crate) fn on_reject(&mut self) {
        if !self.jac_fresh {
            // The old Jacobian may be what failed: serve less work with the next ones, and
            // take the next steps with fresh ones (a run that doubles at each failure).
            self.jac_budget = (self.jac_budget * 0.25).max(1.0);
            self.fresh_steps_left = self.fresh_run;
            self.fresh_run = (2 * self.fresh_run).min(MAX_FRESH_RUN);
            self.invalidate();
        }
    }

    /// Will the next attempt reuse the current Jacobian?
    fn reuses_jacobian(&self) -> bool {
        self.jac_valid
            && self.jac_age < self.max_age
            && (self.rhs_since_jac as f64) < self.jac_budget
            && self.fresh_steps_left == 0
    }

    /// Keeps the step size when the controller proposes only a small increase and the next
    /// step reuses the Jacobian, so that the factorization can be reused too (growth below
    /// 20% is not worth a new LU). With a new Jacobian there is a new LU anyway.
    pub(crate) fn hold_factor(&self, fac: f64) -> f64 {
        if self.reuses_jacobian() && (1.0..1.2).contains(&fac) {
            1.0
        } else {
            fac
        }
    }

    /// One attempted step of size `h` from `(t, y)` with `f0 = f(t, y)`: writes the new
    /// state into `y_new` and the embedded error estimate into `err`. `f` is never
    /// evaluated after `t_cap` (see [`super::Integrator::step`]).
    pub(crate) fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_cap: f64,
        y: &[f64],
        f0: &[f64],
        h: f64,
        y_new: &mut [f64],
        err: &mut [f64],
        stats: &mut SolverStats,
    ) -> Result<Result<(), AttemptFailure>, ModelError> {
        let n = self.dim;
        let structure = sys.jacobian_structure();
        if structure != self.structure {
            // Learnt at the first step (the integrator is built before it sees the system).
            self.lu = StepMatrix::new(n, structure);
            self.structure = structure;
            self.lu_h = None;
        }
        if !self.reuses_jacobian() {
            self.evaluate_jacobian(sys, t, t_cap, y, f0, stats)?;
            self.rhs_since_jac = 0;
        }
        self.rhs_since_jac += self.tab.stages;
        if !self.dfdt_fresh {
            stats.rhs_evals += self
                .fd
                .time_derivative(sys, t, y, f0, &mut self.dfdt, t_cap);
            check_finite_dfdt(&self.dfdt, t, y)?;
            self.dfdt_fresh = true;
        }
        if self.lu_h != Some(h) {
            let diag = 1.0 / (h * self.tab.gamma);
            stats.lu_factorizations += 1;
            match self.lu.factor(&self.jac, diag) {
                Ok(()) => self.lu_h = Some(h),
                Err(LuFailure::ZeroPivot | LuFailure::NonFinite) => {
                    self.lu_h = None;
                    return Ok(Err(AttemptFailure::Singular));
                }
            }
        }
        let tab = &self.tab;
        let inv_h = 1.0 / h;
        for i in 0..tab.stages {
            let (done, rest) = self.u.split_at_mut(i * n);
            let ui = &mut rest[..n];
            if i == 0 {
                ui.copy_from_slice(f0);
            } else {
                self.ystage.copy_from_slice(y);
                for j in 0..i {
                    let aij = tab.a[i][j];
                    if aij != 0.0 {
                        let uj = &done[j * n..(j + 1) * n];
                        for (ys, u) in self.ystage.iter_mut().zip(uj) {
                            *ys += aij * u;
                        }
                    }
                }
                sys.rhs((t + tab.alpha[i] * h).min(t_cap), &self.ystage, ui);
                stats.rhs_evals += 1;
            }
            for j in 0..i {
                let cij = tab.c[i][j] * inv_h;
                if cij != 0.0 {
                    let uj = &done[j * n..(j + 1) * n];
                    for (r, u) in ui.iter_mut().zip(uj) {
                        *r += cij * u;
                    }
                }
            }
            let gt = tab.gamma_sum[i] * h;
            if gt != 0.0 {
                for (r, d) in ui.iter_mut().zip(&self.dfdt) {
                    *r += gt * d;
                }
            }
            self.lu.solve_in_place(ui);
        }
        y_new.copy_from_slice(y);
        err.fill(0.0);
        for i in 0..tab.stages {
            let ui = &self.u[i * n..(i + 1) * n];
            let (mi, ei) = (tab.m[i], tab.e[i]);
            for ((yn, e), u) in y_new.iter_mut().zip(err.iter_mut()).zip(ui) {
                *yn += mi * u;
                *e += ei * u;
            }
        }
        Ok(Ok(()))
    }

    fn evaluate_jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        t_cap: f64,
        y: &[f64],
        f0: &[f64],
        stats: &mut SolverStats,
    ) -> Result<(), ModelError> {
        if sys.jacobian_at(t, y, f0, &mut self.jac) {
            self.jac_budget_max = JACOBIAN_WORK_RATIO as f64 * sys.jacobian_cost_rhs();
        } else {
            stats.rhs_evals += self.fd.jacobian(sys, t, y, f0, &mut self.jac);
            self.jac_budget_max = (JACOBIAN_WORK_RATIO * self.dim) as f64;
        }
        self.jac_budget = self.jac_budget.min(self.jac_budget_max);
        stats.jacobian_evals += 1;
        if self.jac.iter().any(|v| !v.is_finite()) {
            self.invalidate();
            return Err(non_finite(t, y));
        }
        stats.rhs_evals += self
            .fd
            .time_derivative(sys, t, y, f0, &mut self.dfdt, t_cap);
        check_finite_dfdt(&self.dfdt, t, y)?;
        self.jac_valid = true;
        self.jac_fresh = true;
        self.dfdt_fresh = true;
        self.jac_age = 0;
        self.lu_h = None;
        Ok(())
    }
}

/// A derivative (Jacobian column, `df/dt`) that is not finite at a finite state: the
/// model diverges or left its domain at `(t, y)`.
fn non_finite(t: f64, y: &[f64]) -> ModelError {
    ModelError::NonFinite {
        t_s: t,
        state: format_state(y),
    }
}

fn check_finite_dfdt(dfdt: &[f64], t: f64, y: &[f64]) -> Result<(), ModelError> {
    if dfdt.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(non_finite(t, y))
    }
}
