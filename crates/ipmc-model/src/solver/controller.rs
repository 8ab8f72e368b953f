//! The local-error norm and the step-size controllers shared by all schemes.
//!
//! The error of a step is the weighted RMS norm of the embedded error estimate `e`,
//! `err = sqrt(1/N sum (e_i / sc_i)^2)` with `sc_i = atol + rtol max(|y_i|, |y_new_i|)`
//! (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed., sec II.4). A step is
//! accepted when `err <= 1`. `k` below is the order of the error estimate plus one.
//!
//! - Dormand-Prince and ROS34PW2 use the PI controller of K. Gustafsson ("Control theoretic techniques
//!   for stepsize selection in explicit Runge-Kutta methods", ACM TOMS 17 (1991) 533-554),
//!   `h_new = h * safety * err_n^(-0.7/k) * err_(n-1)^(0.4/k)`.
//! - Rodas5P uses Gustafsson's predictive controller for stiff problems
//!   (K. Gustafsson, "Control-theoretic techniques for stepsize selection in implicit
//!   Runge-Kutta methods", ACM TOMS 20 (1994) 496-517; the form of Hairer & Wanner's
//!   RODAS and RADAU5): the smaller of the plain proposal `safety * err_n^(-1/k)` and the
//!   prediction `safety * (h_n / h_(n-1)) * (err_(n-1) / err_n^2)^(1/k)`. On the fin the
//!   step has to change tenfold within a quarter stroke (about 1 ms at the stroke
//!   reversals, 8 ms in between); the PI controller's integral gain (0.3/k = 0.06 for
//!   Rodas5P) follows such changes too slowly and left the fin's steps at errors of 0.01 to
//!   0.3 of the tolerance: 41 078 steps for the 60 s default run at rtol 1e-6 (n = 2),
//!   against 19 903 with the predictive controller (measured in `docs/solver.md`).

/// Weighted RMS norm of the error estimate `err` for a step from `y0` to `y1`.
pub(crate) fn error_norm(err: &[f64], y0: &[f64], y1: &[f64], rtol: f64, atol: f64) -> f64 {
    let mut sum = 0.0;
    for ((e, a), b) in err.iter().zip(y0).zip(y1) {
        let sc = atol + rtol * a.abs().max(b.abs());
        let r = e / sc;
        sum += r * r;
    }
    let norm = (sum / err.len().max(1) as f64).sqrt();
    // A NaN anywhere (a stage that left the model's domain) counts as an infinitely large
    // error, so the step is rejected and retried smaller instead of being accepted.
    if norm.is_nan() {
        f64::INFINITY
    } else {
        norm
    }
}

/// Weighted RMS norm of a vector `v` with weights `atol + rtol |y_i|` (initial-step guess).
pub(crate) fn weighted_norm(v: &[f64], y: &[f64], rtol: f64, atol: f64) -> f64 {
    let mut sum = 0.0;
    for (vi, yi) in v.iter().zip(y) {
        let r = vi / (atol + rtol * yi.abs());
        sum += r * r;
    }
    (sum / v.len().max(1) as f64).sqrt()
}

/// Which step-size rule a [`PiController`] applies to accepted steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rule {
    /// Gustafsson's PI controller (1991).
    Pi,
    /// Gustafsson's predictive controller (1994).
    Predictive,
}

/// Gustafsson's PI or predictive step-size controller with safety factor and bounds.
#[derive(Debug, Clone)]
pub(crate) struct PiController {
    rule: Rule,
    /// Exponent of the proportional-integral term, 0.7 / k.
    alpha: f64,
    /// Exponent of the previous error, 0.4 / k.
    beta: f64,
    /// Exponent of a rejection (pure I control), 1 / k.
    inv_k: f64,
    /// Error of the previous accepted step (1e-4 at most weight).
    err_prev: f64,
    /// True right after a rejection: the next accepted step must not grow.
    after_rejection: bool,
    /// Size and error (at least 1e-2) of the previous accepted step, for the predictive
    /// rule; `h_prev = 0` when there is none since the start or the last reset.
    h_prev: f64,
    err_prev_pred: f64,
}

/// Safety factor applied to every proposal.
const SAFETY: f64 = 0.9;
/// Largest growth of one step to the next.
const FAC_MAX: f64 = 5.0;
/// Largest shrink of one step to the next.
const FAC_MIN: f64 = 0.2;

impl PiController {
    /// The PI controller; `k` is the order of the local error estimate, i.e. embedded
    /// order + 1.
    pub(crate) fn new(k: usize) -> Self {
        let k = k as f64;
        Self {
            rule: Rule::Pi,
            alpha: 0.7 / k,
            beta: 0.4 / k,
            inv_k: 1.0 / k,
            err_prev: 1.0,
            after_rejection: false,
            h_prev: 0.0,
            err_prev_pred: 1.0,
        }
    }

    /// The predictive controller for the stiff (Rosenbrock) schemes; `k` as in
    /// [`PiController::new`].
    pub(crate) fn predictive(k: usize) -> Self {
        Self {
            rule: Rule::Predictive,
            ..Self::new(k)
        }
    }

    /// Forgets the error history (after a restart).
    pub(crate) fn reset(&mut self) {
        self.err_prev = 1.0;
        self.after_rejection = false;
        self.h_prev = 0.0;
        self.err_prev_pred = 1.0;
    }

    /// Factor for the next step after an accepted step of size `h` with error `err <= 1`:
    /// the rule this controller was built with.
    pub(crate) fn accept_step(&mut self, err: f64, h: f64) -> f64 {
        match self.rule {
            Rule::Pi => self.accept(err),
            Rule::Predictive => self.accept_predictive(err, h),
        }
    }

    /// The predictive rule: the smaller of `safety err^(-1/k)` and Gustafsson's
    /// prediction from the previous accepted step, which shrinks the step before the error
    /// reaches the tolerance when it is growing from step to step.
    fn accept_predictive(&mut self, err: f64, h: f64) -> f64 {
        let err = err.max(1e-10);
        let plain = SAFETY * err.powf(-self.inv_k);
        let mut fac = if self.h_prev > 0.0 {
            let predicted =
                SAFETY * (h / self.h_prev) * (self.err_prev_pred / (err * err)).powf(self.inv_k);
            plain.min(predicted)
        } else {
            plain
        };
        fac = fac.clamp(FAC_MIN, FAC_MAX);
        if self.after_rejection {
            fac = fac.min(1.0);
        }
        self.h_prev = h;
        self.err_prev_pred = err.max(1e-2);
        self.after_rejection = false;
        fac
    }

    /// Factor of the PI rule for the next step after an accepted step with error
    /// `err <= 1`.
    pub(crate) fn accept(&mut self, err: f64) -> f64 {
        // A tiny error must not produce an unbounded factor; the floor also keeps the
        // power finite when the estimate is exactly zero (a linear problem solved exactly).
        let err = err.max(1e-10);
        let mut fac = SAFETY * err.powf(-self.alpha) * self.err_prev.powf(self.beta);
        fac = fac.clamp(FAC_MIN, FAC_MAX);
        if self.after_rejection {
            fac = fac.min(1.0);
        }
        self.err_prev = err.max(1e-4);
        self.after_rejection = false;
        fac
    }

    /// Factor for retrying a rejected step with error `err > 1` (possibly infinite).
    pub(crate) fn reject(&mut self, err: f64) -> f64 {
        self.after_rejection = true;
        if err.is_finite() {
            (SAFETY * err.powf(-self.inv_k)).clamp(FAC_MIN, 1.0)
        } else {
            FAC_MIN
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_is_weighted_rms_with_the_larger_magnitude() {
        // sc = 1e-3 + 1e-2 * max(|y0|, |y1|) = 1e-3 + 1e-2 * 2 = 0.021 for the first entry,
        // 1e-3 + 1e-2 * 0 = 1e-3 for the second.
        let e = [0.021, 0.001];
        let n = error_norm(&e, &[2.0, 0.0], &[-1.0, 0.0], 1e-2, 1e-3);
        assert!((n - 1.0).abs() < 1e-12, "{n}");
        let n = error_norm(&[f64::NAN, 0.0], &[1.0, 1.0], &[1.0, 1.0], 1e-2, 1e-3);
        assert!(n.is_infinite());
    }

    #[test]
    fn controller_grows_on_small_errors_and_respects_its_bounds() {
        let mut c = PiController::new(3);
        assert_eq!(c.accept(0.0), FAC_MAX);
        let f = c.accept(1.0);
        assert!((FAC_MIN..1.0).contains(&f), "{f}");
        assert_eq!(c.reject(f64::INFINITY), FAC_MIN);
        // After a rejection the next accepted step does not grow.
        assert!(c.accept(1e-6) <= 1.0);
        let r = c.reject(8.0);
        assert!((r - SAFETY * 0.5).abs() < 1e-12, "{r}");
    }

    #[test]
    fn predictive_controller_follows_the_error_trend() {
        // k = 5 (Rodas5P). First step: the plain proposal 0.9 err^(-1/5).
        let mut c = PiController::predictive(5);
        let f = c.accept_step(0.5f64.powi(5), 1e-3);
        assert!((f - SAFETY * 2.0).abs() < 1e-12, "{f}");
        // Same step, error grown 32-fold: the prediction
        // (h_n/h_(n-1)) (err_(n-1)/err_n^2)^(1/5) is smaller than the plain proposal and wins.
        let e1 = 0.5f64.powi(5);
        let e2 = 32.0 * e1;
        let f = c.accept_step(e2, 1e-3);
        let plain = SAFETY * e2.powf(-0.2);
        let predicted = SAFETY * (e1.max(1e-2) / (e2 * e2)).powf(0.2);
        assert!((f - plain.min(predicted)).abs() < 1e-12, "{f}");
        assert!(f < plain);
        // A tiny error is capped at the largest growth; after a rejection there is no growth.
        assert_eq!(c.accept_step(0.0, 1e-3), FAC_MAX);
        c.reject(4.0);
        assert!(c.accept_step(1e-6, 1e-3) <= 1.0);
        // A reset forgets the previous step.
        c.reset();
        let f = c.accept_step(0.5f64.powi(5), 1e-3);
        assert!((f - SAFETY * 2.0).abs() < 1e-12, "{f}");
    }
}
