//! Finite-difference Jacobian of the residuals with respect to the internal coordinates.
//!
//! The step of parameter j is `h_j = eps_rel * max(|p_j|, scale_j)`; forward differences
//! use `eps_rel = sqrt(machine epsilon)` (~1.5e-8, error O(h)), central differences
//! `eps_rel = machine epsilon^(1/3)` (~6e-6, error O(h^2), twice the evaluations). For
//! positive parameters `p = ln x`, so the step is relative to the parameter's value.

use super::error::{format_params, BoxedError, FitError};
use super::param::Param;
use crate::DMat;

/// How the Jacobian is approximated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Difference {
    /// `(r(p + h e_j) - r(p)) / h`: n extra evaluations per Jacobian.
    Forward,
    /// `(r(p + h e_j) - r(p - h e_j)) / 2h`: 2n evaluations, more accurate. The default.
    #[default]
    Central,
}

impl Difference {
    /// Default relative step for this scheme.
    pub fn default_relative_step(self) -> f64 {
        match self {
            Difference::Forward => f64::EPSILON.sqrt(),
            Difference::Central => f64::EPSILON.cbrt(),
        }
    }
}

/// Evaluates the residual closure at internal coordinates `p`, mapping them to physical
/// values first. Returns the closure's error boxed.
pub(crate) fn eval_internal<E, F>(
    params: &[Param],
    p: &[f64],
    x_buf: &mut [f64],
    out: &mut [f64],
    residual: &mut F,
) -> Result<(), BoxedError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    for ((x, pi), spec) in x_buf.iter_mut().zip(p).zip(params) {
        *x = spec.to_external(*pi);
    }
    residual(x_buf, out).map_err(Into::into)
}

/// Finite-difference Jacobian `J[i][j] = d r_i / d p_j` at `p`, where `r0 = r(p)`.
/// Returns the Jacobian and the number of residual evaluations spent.
pub(crate) fn jacobian<E, F>(
    params: &[Param],
    p: &[f64],
    r0: &[f64],
    scheme: Difference,
    relative_step: f64,
    residual: &mut F,
) -> Result<(DMat, usize), FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    let m = r0.len();
    let n = p.len();
    let mut jac = DMat::zeros(m, n);
    let mut x_buf = vec![0.0; n];
    let mut rp = vec![0.0; m];
    let mut rm = vec![0.0; m];
    let mut pt = p.to_vec();
    let mut evals = 0;
    let names: Vec<String> = params.iter().map(|s| s.name.clone()).collect();
    let fail = |pt: &[f64], source: BoxedError| {
        let x: Vec<f64> = pt
            .iter()
            .zip(params)
            .map(|(q, s)| s.to_external(*q))
            .collect();
        FitError::Residual {
            params: format_params(&names, &x),
            source,
        }
    };
    for j in 0..n {
        let h = relative_step * p[j].abs().max(params[j].internal_scale());
        pt[j] = p[j] + h;
        // The step actually taken, after rounding, gives the most accurate quotient.
        let hp = pt[j] - p[j];
        eval_internal(params, &pt, &mut x_buf, &mut rp, residual).map_err(|e| fail(&pt, e))?;
        evals += 1;
        match scheme {
            Difference::Forward => {
                for i in 0..m {
                    jac[(i, j)] = (rp[i] - r0[i]) / hp;
                }
            }
            Difference::Central => {
                pt[j] = p[j] - h;
                let hm = p[j] - pt[j];
                eval_internal(params, &pt, &mut x_buf, &mut rm, residual)
                    .map_err(|e| fail(&pt, e))?;
                evals += 1;
                for i in 0..m {
                    jac[(i, j)] = (rp[i] - rm[i]) / (hp + hm);
                }
            }
        }
        pt[j] = p[j];
    }
    Ok((jac, evals))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_differences_are_second_order_accurate() {
        // r(x) = [x0^2 x1, sin(x1)] with x1 positive (log coordinates).
        let params = [Param::free("a", 1.3), Param::positive("b", 0.7)];
        let p = [1.3, 0.7_f64.ln()];
        let mut f = |x: &[f64], r: &mut [f64]| -> Result<(), BoxedError> {
            r[0] = x[0] * x[0] * x[1];
            r[1] = x[1].sin();
            Ok(())
        };
        let r0 = [1.3 * 1.3 * 0.7, 0.7_f64.sin()];
        for scheme in [Difference::Forward, Difference::Central] {
            let (j, evals) = jacobian(
                &params,
                &p,
                &r0,
                scheme,
                scheme.default_relative_step(),
                &mut f,
            )
            .unwrap();
            // d/dp1 with x1 = exp(p1) is x1 * d/dx1.
            let exact = [2.0 * 1.3 * 0.7, 1.3 * 1.3 * 0.7, 0.0, 0.7 * 0.7_f64.cos()];
            let tol = if scheme == Difference::Central {
                1e-9
            } else {
                1e-6
            };
            assert!((j[(0, 0)] - exact[0]).abs() < tol);
            assert!((j[(0, 1)] - exact[1]).abs() < tol);
            assert!((j[(1, 0)] - exact[2]).abs() < tol);
            assert!((j[(1, 1)] - exact[3]).abs() < tol);
            assert_eq!(evals, if scheme == Difference::Central { 4 } else { 2 });
        }
    }
}
