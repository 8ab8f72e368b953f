//! Local polynomial regression of irregularly sampled data: a weighted least-squares line
//! or parabola around each evaluation time with a Gaussian kernel of bandwidth `h`, which
//! gives the smoothed value and its first two derivatives, and the weights that map the
//! data to them (so the noise of the estimate is `sigma sqrt(sum w_i^2)`).
//!
//! Applied to the record and to the simulation sampled at the same instants with the same
//! bandwidth, it filters both alike: a difference of the smoothed curves is a difference
//! of the dynamics, not of the filter.

use nalgebra::{Matrix3, Vector3};

/// A smoothed estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Local {
    /// Value.
    pub value: f64,
    /// First derivative, per second.
    pub rate: f64,
    /// Second derivative, per second squared (0 for a local line).
    pub accel: f64,
    /// `sqrt(sum w_i^2)` of the value's weights (the noise gain).
    pub value_gain: f64,
}

/// Local regression of degree `degree` (1 or 2) at `at_s` with bandwidth `h_s`, using the
/// samples within `3 h` (sorted times `t`). `None` when fewer than `degree + 2` samples or
/// no spread.
pub fn local_fit(t: &[f64], y: &[f64], at_s: f64, h_s: f64, degree: usize) -> Option<Local> {
    let lo = t.partition_point(|&x| x < at_s - 3.0 * h_s);
    let hi = t.partition_point(|&x| x <= at_s + 3.0 * h_s);
    if hi - lo < degree + 2 {
        return None;
    }
    let p = degree.clamp(1, 2) + 1;
    let mut a = Matrix3::<f64>::zeros();
    let mut b = Vector3::<f64>::zeros();
    let basis = |x: f64| [1.0, x, x * x];
    for k in lo..hi {
        let x = (t[k] - at_s) / h_s;
        let w = (-0.5 * x * x).exp();
        let phi = basis(x);
        for i in 0..p {
            for j in 0..p {
                a[(i, j)] += w * phi[i] * phi[j];
            }
            b[i] += w * phi[i] * y[k];
        }
    }
    if p == 2 {
        a[(2, 2)] = 1.0;
    }
    let inv = a.try_inverse()?;
    let c = inv * b;
    // Weights of the value: w_k e_0^T A^-1 phi_k.
    let mut g2 = 0.0;
    for k in lo..hi {
        let x = (t[k] - at_s) / h_s;
        let w = (-0.5 * x * x).exp();
        let phi = basis(x);
        let mut e = 0.0;
        for j in 0..p {
            e += inv[(0, j)] * phi[j];
        }
        g2 += (w * e) * (w * e);
    }
    Some(Local {
        value: c[0],
        rate: c[1] / h_s,
        accel: if p == 3 {
            2.0 * c[2] / (h_s * h_s)
        } else {
            0.0
        },
        value_gain: g2.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_parabola_and_its_derivatives() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 / 3.0).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 + 0.5 * t + 0.02 * t * t).collect();
        let l = local_fit(&t, &y, 10.1, 1.0, 2).unwrap();
        assert!((l.value - (1.0 + 5.05 + 0.02 * 10.1 * 10.1)).abs() < 1e-9);
        assert!((l.rate - (0.5 + 0.04 * 10.1)).abs() < 1e-9);
        assert!((l.accel - 0.04).abs() < 1e-9);
        // About sqrt(1 / N_eff): a 1 s Gaussian window at 3 samples/s.
        assert!(l.value_gain > 0.2 && l.value_gain < 0.6, "{}", l.value_gain);
        assert!(local_fit(&t[..2], &y[..2], 0.3, 1.0, 2).is_none());
    }
}
