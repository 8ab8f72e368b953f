//! Goodness of fit and model comparison: MATLAB's NRMSE fit percentage, information
//! criteria for Gaussian errors, and the F-test of nested models.

use super::special::f_survival;

/// MATLAB's normalized fit (`compare`, `goodnessOfFit` with NRMSE):
/// `100 (1 - ||y - yhat|| / ||y - mean(y)||)`, in percent. 100 is a perfect fit, 0 is no
/// better than the mean, negative is worse than the mean. NaN when `y` is constant or
/// the lengths differ.
pub fn fit_percent(y: &[f64], yhat: &[f64]) -> f64 {
    if y.len() != yhat.len() || y.is_empty() {
        return f64::NAN;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let err: f64 = y.iter().zip(yhat).map(|(a, b)| (a - b) * (a - b)).sum();
    let spread: f64 = y.iter().map(|a| (a - mean) * (a - mean)).sum();
    if spread.is_nan() || spread <= 0.0 {
        return f64::NAN;
    }
    100.0 * (1.0 - (err / spread).sqrt())
}

/// Akaike's information criterion for `n` Gaussian residuals and `k` parameters:
/// `n ln(SSR/n) + 2k` (constant terms dropped; only differences matter).
pub fn aic(ssr: f64, n: usize, k: usize) -> f64 {
    n as f64 * (ssr / n as f64).ln() + 2.0 * k as f64
}

/// The Bayesian information criterion `n ln(SSR/n) + k ln n`. A difference of more than
/// 10 is conventionally "very strong" evidence for the model with the lower value.
pub fn bic(ssr: f64, n: usize, k: usize) -> f64 {
    n as f64 * (ssr / n as f64).ln() + k as f64 * (n as f64).ln()
}

/// The F-test of a restricted model (`k_restricted` parameters, sum of squares
/// `ssr_restricted`) nested in a full model (`k_full > k_restricted`, `ssr_full`), both
/// fitted to the same `n` residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FTest {
    /// `((SSR_r - SSR_f) / (k_f - k_r)) / (SSR_f / (n - k_f))`.
    pub f_statistic: f64,
    /// Numerator degrees of freedom `k_f - k_r`.
    pub df_numerator: usize,
    /// Denominator degrees of freedom `n - k_f`.
    pub df_denominator: usize,
    /// Probability of an F at least this large if the restricted model were true.
    pub p_value: f64,
}

/// Runs the nested-model F-test (see [`FTest`]). Returns `None` for inconsistent
/// arguments (no extra parameters, no degrees of freedom).
pub fn f_test_nested(
    ssr_restricted: f64,
    k_restricted: usize,
    ssr_full: f64,
    k_full: usize,
    n: usize,
) -> Option<FTest> {
    if k_full <= k_restricted || n <= k_full {
        return None;
    }
    let d1 = k_full - k_restricted;
    let d2 = n - k_full;
    let f = if ssr_full > 0.0 {
        ((ssr_restricted - ssr_full).max(0.0) / d1 as f64) / (ssr_full / d2 as f64)
    } else {
        f64::INFINITY
    };
    Some(FTest {
        f_statistic: f,
        df_numerator: d1,
        df_denominator: d2,
        p_value: f_survival(f, d1 as f64, d2 as f64),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_percent_follows_matlab_definition() {
        let y = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(fit_percent(&y, &y), 100.0);
        // The mean as prediction scores exactly 0 %.
        assert!(fit_percent(&y, &[2.5; 4]).abs() < 1e-12);
        // ||e|| = 0.5 * ||y - mean||  ->  50 %.
        let spread = (1.5f64 * 1.5 * 2.0 + 0.25 * 2.0).sqrt();
        let e = 0.5 * spread / 2.0; // equal error on all four samples
        let yhat: Vec<f64> = y.iter().map(|v| v + e).collect();
        assert!((fit_percent(&y, &yhat) - 50.0).abs() < 1e-12);
        assert!(fit_percent(&[1.0, 1.0], &[1.0, 1.0]).is_nan());
    }

    #[test]
    fn f_test_detects_a_real_improvement() {
        // Halving the SSR with one extra parameter over 100 samples is decisive ...
        let t = f_test_nested(2.0, 2, 1.0, 3, 100).unwrap();
        assert!((t.f_statistic - 97.0).abs() < 1e-12);
        assert!(t.p_value < 1e-10);
        // ... while a 0.1 % reduction is noise.
        let t = f_test_nested(1.001, 2, 1.0, 3, 100).unwrap();
        assert!(t.p_value > 0.5);
        assert!(f_test_nested(1.0, 3, 1.0, 3, 100).is_none());
        // BIC prefers the bigger model only when the SSR drop pays for ln(n).
        assert!(bic(1.0, 100, 3) < bic(2.0, 100, 2));
        assert!(bic(0.999, 100, 3) > bic(1.0, 100, 2));
    }
}
