//! Least-squares fitting shared by every identification in ipmc: bench calibration of a
//! strip (seed ch 3.2, 4.3.2-4.3.4, `ipmc identify`), plant identification from the
//! nonlinear model, and sim-to-real diagnosis.
//!
//! # Nonlinear least squares
//! [`levenberg_marquardt`] minimizes `sum r_i(x)^2` over named [`Param`]s from a residual
//! closure `FnMut(&[f64], &mut [f64]) -> Result<(), E>` that receives the physical values
//! and writes the residuals. The Jacobian is by finite differences
//! ([`Difference::Central`] by default, steps scaled to each parameter); bounds are
//! realized by reparameterization ([`Bound::Positive`] fits `ln x`, [`Bound::Interval`] a
//! logistic), so the closure never sees a value outside its bound. The damping follows
//! Nielsen's update with Moré's scaling. The [`FitReport`] carries the values, standard
//! errors and covariance `s^2 (J^T J)^-1` with `s^2 = SSR/(n - k)`, confidence intervals
//! (Student's t), AIC/BIC, the condition number and warnings.
//! [`multi_start`] runs several starts (see [`grid_starts`]) and keeps the best. The
//! `_with` variants take [`OnUnidentifiable::Hold`] to report parameters the data cannot
//! determine (NaN standard errors, a warning) instead of failing. Build [`LmOptions`]
//! with `..LmOptions::default()` so that new settings do not break your code.
//!
//! # Linear least squares
//! [`linear_least_squares`] (any design matrix) and [`polyfit`] (ascending powers, the
//! layout of `HydroParams`) solve by SVD of the column-scaled design, with standard errors
//! and a warning when the condition number is high.
//!
//! # Statistics
//! [`fit_percent`] is MATLAB's NRMSE fit, `100 (1 - ||y - yhat|| / ||y - mean y||)`;
//! [`aic`], [`bic`] and [`f_test_nested`] compare nested models; [`student_t_quantile`]
//! and [`f_survival`] are the distributions behind them.
//!
//! # Errors
//! [`FitError`] names the problem: non-finite residuals at the start, a failing closure,
//! no progress, too few observations, and singular `J^T J` naming the parameters that
//! cannot be told apart (`FitError::Unidentifiable`).

/// Dense matrix of the fits (column-major, `f64`).
pub type DMat = nalgebra::DMatrix<f64>;
/// Dense vector of the fits.
pub type DVec = nalgebra::DVector<f64>;

mod error;
mod jacobian;
mod linear;
mod lm;
mod multistart;
mod param;
mod report;
mod special;
mod stats;

pub use error::{BoxedError, FitError};
pub use jacobian::Difference;
pub use linear::{linear_least_squares, poly_eval, polyfit, LinearFit, PolyFit};
pub use lm::{
    levenberg_marquardt, levenberg_marquardt_with, LmOptions, OnUnidentifiable, Termination,
};
pub use multistart::{grid_starts, multi_start, multi_start_with, MultiStartReport, StartOutcome};
pub use param::{Bound, Param};
pub use report::{FitReport, SINGULAR_RCOND, WARN_CONDITION};
pub use special::{f_survival, incomplete_beta, ln_gamma, student_t_cdf, student_t_quantile};
pub use stats::{aic, bic, f_test_nested, fit_percent, FTest};

#[cfg(test)]
mod tests;
