//! The isolability matrix of structured residuals, in the form fault-isolability analysis
//! gives it (Frisk, Krysander and Jung's Fault Diagnosis Toolbox; the model detection of
//! Varga's FDITools): effect `A` is isolable from `B` in an experiment when `A`'s
//! signature leaves a residual after the best fit of `B`. Here the residual is measured
//! as a noncentrality in noise units,
//!
//! `lambda_AB = (1 - drop) |(I - P_[N, J_B]) d_A|^2`,
//!
//! with `P` the orthogonal projection on the clock-offset nuisance `N` and `B`'s fit
//! columns, and turned into a probability with the diagnosis's own decision rules: the
//! candidates are compared on the held-out half of the record, where the gap between the
//! wrong and the true explanation is about `N(lambda/2, 4 lambda/2)` (the cross term of
//! the residual with the noise), and the engine calls two candidates confusable when
//! their held-out sums of squares are within `margin` (default 6), so
//!
//! `P(tell A from B) = Phi((lambda_AB/2 - margin) / sqrt(2 lambda_AB + 2))`.
//!
//! Detection is the same with `B` = nothing and the engine's BIC threshold on the
//! training half: `P(detect A) = Phi((lambda_A0/2 - bic - p ln(n/2)) / sqrt(2 lambda_A0 + 2 p))`.

use nalgebra::{DMatrix, DVector};

use crate::stats::gamma_q;

/// Standard normal distribution function.
pub fn normal_cdf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    let q = gamma_q(0.5, 0.5 * x * x);
    if x >= 0.0 {
        1.0 - 0.5 * q
    } else {
        0.5 * q
    }
}

/// `|(I - P_cols) v|^2`: the squared residual of the least-squares fit of `columns` to
/// `v` (columns of zero norm are ignored; near-dependent ones are handled by the SVD's
/// cut-off).
pub fn residual_norm2(v: &DVector<f64>, columns: &[&DVector<f64>]) -> f64 {
    let cols: Vec<DVector<f64>> = columns
        .iter()
        .filter_map(|c| {
            let n = c.norm();
            (n > 0.0 && n.is_finite()).then(|| *c / n)
        })
        .collect();
    if cols.is_empty() {
        return v.norm_squared();
    }
    let a = DMatrix::from_columns(&cols);
    let svd = a.clone().svd(true, true);
    match svd.solve(v, 1e-10) {
        Ok(x) => (v - &a * x).norm_squared(),
        Err(_) => v.norm_squared(),
    }
}

/// The probability that the diagnosis tells `A` from `B` (see the module docs).
pub fn p_isolate(lambda: f64, margin: f64) -> f64 {
    let h = 0.5 * lambda.max(0.0);
    normal_cdf((h - margin) / (4.0 * h + 2.0).sqrt())
}

/// The probability that the diagnosis detects an effect of noncentrality `lambda` with
/// `params` fitted parameters on `n` recorded values (see the module docs).
pub fn p_detect(lambda: f64, params: usize, n: usize, bic_threshold: f64) -> f64 {
    let h = 0.5 * lambda.max(0.0);
    let p = params.max(1) as f64;
    let t = bic_threshold + p * (0.5 * n.max(2) as f64).ln();
    normal_cdf((h - t) / (4.0 * h + 2.0 * p).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_matches_tabulated_values() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-12);
        assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 1e-8);
        assert!((normal_cdf(-1.96) - 0.024_997_895).abs() < 1e-8);
        assert!((normal_cdf(3.0) - 0.998_650_102).abs() < 1e-8);
    }

    #[test]
    fn residual_of_a_vector_in_the_span_is_zero_and_orthogonal_part_remains() {
        let a = DVector::from_vec(vec![1.0, 0.0, 0.0, 1.0]);
        let b = DVector::from_vec(vec![0.0, 1.0, 0.0, 0.0]);
        let v = &a * 3.0 + &b * -2.0;
        assert!(residual_norm2(&v, &[&a, &b]) < 1e-20);
        let w = DVector::from_vec(vec![0.0, 0.0, 2.0, 0.0]);
        let r = residual_norm2(&(&v + &w), &[&a, &b]);
        assert!((r - 4.0).abs() < 1e-12, "{r}");
        // A zero column is ignored rather than making the solve fail.
        let z = DVector::zeros(4);
        assert!((residual_norm2(&w, &[&z]) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn probabilities_rise_with_the_noncentrality() {
        assert!(p_isolate(0.0, 6.0) < 0.01);
        assert!(p_isolate(12.0, 6.0) > 0.4 && p_isolate(12.0, 6.0) < 0.6);
        assert!(p_isolate(200.0, 6.0) > 0.999);
        assert!(p_detect(10.0, 1, 180, 10.0) < p_detect(100.0, 1, 180, 10.0));
    }
}
