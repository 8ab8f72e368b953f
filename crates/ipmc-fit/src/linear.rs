//! Linear least squares `min ||A c - y||` with standard errors, for polynomial fits
//! (C_D, C_L of eq 4.17-4.18, C_dh of eq 4.20) and any model linear in its coefficients.
//!
//! The columns of `A` are scaled to unit norm and the scaled matrix is decomposed by SVD,
//! so a Vandermonde matrix in small speeds (0.002-0.02 m/s raised to the 4th power) is
//! solved as accurately as one in O(1) values; the condition number reported is the
//! scaled one, which measures how strongly the coefficients trade off.

use nalgebra::SVD;

use super::error::FitError;
use super::report::{inverse_normal_matrix, UnidentifiableHint, WARN_CONDITION};
use super::stats::fit_percent;
use crate::{DMat, DVec};

/// The result of [`linear_least_squares`].
#[derive(Debug, Clone)]
pub struct LinearFit {
    /// Column names, as given.
    pub names: Vec<String>,
    /// Least-squares coefficients.
    pub coefficients: Vec<f64>,
    /// Their standard errors.
    pub std_errors: Vec<f64>,
    /// Their covariance `s^2 (A^T A)^-1`.
    pub covariance: DMat,
    /// `y - A c`.
    pub residuals: Vec<f64>,
    /// Sum of squared residuals.
    pub ssr: f64,
    /// Number of rows.
    pub n_obs: usize,
    /// `s^2 = SSR / (n_obs - n_coefficients)`.
    pub residual_variance: f64,
    /// Condition number of the column-scaled design matrix.
    pub condition_number: f64,
    /// MATLAB-style NRMSE fit of `A c` to `y`, percent.
    pub fit_percent: f64,
    /// Cautions, such as a high condition number.
    pub warnings: Vec<String>,
}

/// Solves `min ||A c - y||` for the coefficients `c` of the columns `names`.
///
/// Errors: mismatched sizes or non-finite entries ([`FitError::InvalidSetup`]), no more
/// rows than columns ([`FitError::TooFewObservations`]), collinear columns
/// ([`FitError::Unidentifiable`], naming them).
pub fn linear_least_squares(
    design: &DMat,
    y: &[f64],
    names: &[&str],
) -> Result<LinearFit, FitError> {
    let (m, n) = design.shape();
    if y.len() != m || names.len() != n {
        return Err(FitError::InvalidSetup(format!(
            "design matrix is {m} x {n} but there are {} observations and {} names",
            y.len(),
            names.len()
        )));
    }
    if n == 0 {
        return Err(FitError::InvalidSetup("no columns to fit".into()));
    }
    if m <= n {
        return Err(FitError::TooFewObservations {
            n_obs: m,
            n_params: n,
        });
    }
    if design.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(FitError::InvalidSetup(
            "the design matrix or the observations contain NaN or infinity".into(),
        ));
    }
    let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let (inv, condition) = inverse_normal_matrix(design, &names, UnidentifiableHint::Linear)?;
    let norms: Vec<f64> = (0..n).map(|j| design.column(j).norm()).collect();
    let scaled = DMat::from_fn(m, n, |i, j| design[(i, j)] / norms[j]);
    let svd = SVD::new(scaled, true, true);
    let yv = DVec::from_column_slice(y);
    let cs = svd
        .solve(&yv, 0.0)
        .map_err(|e| FitError::InvalidSetup(format!("least-squares solve failed: {e}")))?;
    let coefficients: Vec<f64> = (0..n).map(|j| cs[j] / norms[j]).collect();
    let fitted = design * DVec::from_column_slice(&coefficients);
    let residuals: Vec<f64> = (0..m).map(|i| y[i] - fitted[i]).collect();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let s2 = ssr / (m - n) as f64;
    let covariance = inv * s2;
    let std_errors = (0..n).map(|i| covariance[(i, i)].max(0.0).sqrt()).collect();
    let mut warnings = Vec::new();
    if condition > WARN_CONDITION {
        warnings.push(format!(
            "ill-conditioned fit (condition number {condition:.1e}): the coefficients are strongly correlated and individually uncertain; a lower degree may describe the data as well"
        ));
    }
    Ok(LinearFit {
        names,
        coefficients,
        std_errors,
        covariance,
        residuals,
        ssr,
        n_obs: m,
        residual_variance: s2,
        condition_number: condition,
        fit_percent: fit_percent(y, fitted.as_slice()),
        warnings,
    })
}

/// A polynomial fitted by [`polyfit`], in ascending powers (the layout of
/// `HydroParams::cd_poly` and friends).
#[derive(Debug, Clone)]
pub struct PolyFit {
    /// Coefficients `c_0 .. c_d` of `c_0 + c_1 x + ... + c_d x^d`.
    pub coefficients: Vec<f64>,
    /// Their standard errors.
    pub std_errors: Vec<f64>,
    /// Smallest `x` in the data: the fit is valid on `[x_min, x_max]`.
    pub x_min: f64,
    /// Largest `x` in the data.
    pub x_max: f64,
    /// The underlying linear fit (covariance, residuals, fit %, warnings).
    pub linear: LinearFit,
}

impl PolyFit {
    /// The polynomial's value at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        poly_eval(&self.coefficients, x)
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.coefficients.len() - 1
    }

    /// Standard error of the fitted curve at `x` (of the mean response, not of a new
    /// observation): `sqrt(v^T cov v)` with `v = [1, x, x^2, ...]`.
    pub fn std_error_at(&self, x: f64) -> f64 {
        let n = self.coefficients.len();
        let v: Vec<f64> = (0..n).map(|k| x.powi(k as i32)).collect();
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                s += v[i] * self.linear.covariance[(i, j)] * v[j];
            }
        }
        s.max(0.0).sqrt()
    }
}

/// Fits a polynomial of `degree` to `(x, y)` by least squares, with standard errors and
/// the valid range. Needs more points than coefficients.
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Result<PolyFit, FitError> {
    if x.len() != y.len() {
        return Err(FitError::InvalidSetup(format!(
            "{} x values but {} y values",
            x.len(),
            y.len()
        )));
    }
    let n = degree + 1;
    let design = DMat::from_fn(x.len(), n, |i, k| x[i].powi(k as i32));
    let names: Vec<String> = (0..n).map(|k| format!("c{k}")).collect();
    let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let linear = linear_least_squares(&design, y, &name_refs)?;
    let x_min = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let x_max = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok(PolyFit {
        coefficients: linear.coefficients.clone(),
        std_errors: linear.std_errors.clone(),
        x_min,
        x_max,
        linear,
    })
}

/// Evaluates a polynomial with ascending coefficients (`c0 + c1 x + ...`) by Horner's rule.
/// Inline across crates: the model calls it per fin point in every right-hand side.
#[inline]
pub fn poly_eval(ascending: &[f64], x: f64) -> f64 {
    ascending.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_matches_closed_form_errors() {
        // y = 1 + 2 x + e with known residuals: the textbook formulas
        // se(b) = s / sqrt(Sxx), se(a) = s sqrt(1/n + xbar^2 / Sxx).
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let e = [0.1, -0.2, 0.05, 0.15, -0.1];
        let y: Vec<f64> = x.iter().zip(&e).map(|(x, e)| 1.0 + 2.0 * x + e).collect();
        let f = polyfit(&x, &y, 1).unwrap();
        let n = 5.0;
        let xbar = 2.0;
        let sxx: f64 = x.iter().map(|x| (x - xbar) * (x - xbar)).sum();
        let sxy: f64 = x.iter().zip(&y).map(|(x, y)| (x - xbar) * y).sum();
        let b = sxy / sxx;
        let a = y.iter().sum::<f64>() / n - b * xbar;
        assert!((f.coefficients[1] - b).abs() < 1e-12 && (f.coefficients[0] - a).abs() < 1e-12);
        let s2 = f.linear.ssr / (n - 2.0);
        assert!((f.std_errors[1] - (s2 / sxx).sqrt()).abs() < 1e-12);
        assert!((f.std_errors[0] - (s2 * (1.0 / n + xbar * xbar / sxx)).sqrt()).abs() < 1e-12);
        assert_eq!((f.x_min, f.x_max), (0.0, 4.0));
    }

    #[test]
    fn recovers_the_seed_head_drag_polynomial_exactly() {
        // Eq 4.20 (typo resolved) on 0.002-0.02 m/s: raw powers of small speeds are
        // badly scaled, the column scaling makes them exact to rounding.
        let c = [0.3, -37.25, 2270.0, -63990.0, 664360.0];
        let v: Vec<f64> = (1..=10).map(|k| 0.002 * k as f64).collect();
        let y: Vec<f64> = v.iter().map(|v| poly_eval(&c, *v)).collect();
        let f = polyfit(&v, &y, 4).unwrap();
        for k in 0..5 {
            assert!((f.coefficients[k] - c[k]).abs() < 1e-8 * c[k].abs(), "c{k}");
        }
        assert!(f.linear.fit_percent > 99.999_999);
    }

    #[test]
    fn collinear_columns_are_named() {
        let design = DMat::from_fn(6, 3, |i, j| match j {
            0 => 1.0,
            1 => i as f64,
            _ => 2.0 * i as f64 + 3.0,
        });
        let y = [1.0, 2.0, 3.0, 5.0, 4.0, 6.0];
        let e = linear_least_squares(&design, &y, &["a", "b", "c"]).unwrap_err();
        match e {
            FitError::Unidentifiable { names, .. } => assert_eq!(names, ["a", "b", "c"]),
            other => panic!("unexpected {other}"),
        }
        let e = polyfit(&[1.0, 2.0], &[1.0, 2.0], 3).unwrap_err();
        assert!(matches!(e, FitError::TooFewObservations { .. }));
    }
}
