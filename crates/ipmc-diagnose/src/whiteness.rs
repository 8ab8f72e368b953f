//! Residual tests of the scenario as given (Ljung 1999, ch 16.6; MATLAB's `resid`): is the
//! residual white (the model captures the dynamics), and is it uncorrelated with the
//! input (the model captures the input's effect)?
//!
//! - Ljung-Box: `Q = n (n + 2) sum_{k=1}^{m} rho_k^2 / (n - k)` over `m = min(20, n/5)`
//!   lags, chi-square with `m` degrees of freedom under whiteness.
//! - Input-residual cross-correlation: `r_k = sum e_i u_{i-k} / n` of the standardized
//!   residual and an input feature at lags `0..=m` (residual after input). Under
//!   independence each `r_k` is about normal with variance `1/n`; the largest over lags and
//!   features is tested with a Bonferroni correction. Features, sampled at the
//!   observations: the commanded voltage itself, its local mean over one period (the bias,
//!   which steers) and its local RMS deviation (the amplitude, which sets the speed).

use super::report::WhitenessLocation;
use super::stats::chi2_survival;

/// Tests one channel's normalized residual `e` (time order) against `features`.
pub fn whiteness(channel: &str, e: &[f64], features: &[(&str, Vec<f64>)]) -> WhitenessLocation {
    let n = e.len();
    let m = (n / 5).clamp(1, 20);
    let std = standardize(e);
    let mut q = 0.0;
    if n > m + 1 {
        for k in 1..=m {
            let rho: f64 = (k..n).map(|i| std[i] * std[i - k]).sum::<f64>() / n as f64;
            q += rho * rho / (n - k) as f64;
        }
        q *= n as f64 * (n as f64 + 2.0);
    }
    let mut best = (0.0_f64, String::from("none"), 0usize);
    for (name, u) in features {
        if u.len() != n {
            continue;
        }
        let su = standardize(u);
        if su.iter().all(|v| *v == 0.0) {
            continue;
        }
        for k in 0..=m.min(n.saturating_sub(1)) {
            let r: f64 = (k..n).map(|i| std[i] * su[i - k]).sum::<f64>() / n as f64;
            if r.abs() > best.0.abs() {
                best = (r, name.to_string(), k);
            }
        }
    }
    let tests = (m + 1) * features.len().max(1);
    let p_single = chi2_survival(best.0 * best.0 * n as f64, 1.0);
    WhitenessLocation {
        channel: channel.to_string(),
        ljung_box_q: q,
        lags: m,
        p_value: chi2_survival(q, m as f64),
        input_correlation: best.0.abs(),
        input_feature: best.1,
        input_lag: best.2,
        input_p_value: (p_single * tests as f64).min(1.0),
    }
}

fn standardize(x: &[f64]) -> Vec<f64> {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let sd = (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt();
    if sd > 0.0 {
        x.iter().map(|v| (v - mean) / sd).collect()
    } else {
        vec![0.0; x.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::SplitMix64;

    #[test]
    fn white_noise_passes_and_a_drift_fails() {
        let mut g = SplitMix64::new(9);
        let noise: Vec<f64> = (0..300).map(|_| g.normal()).collect();
        let u: Vec<f64> = (0..300).map(|k| (k as f64 * 0.1).sin()).collect();
        let w = whiteness("x_m", &noise, &[("voltage", u.clone())]);
        assert!(w.p_value > 0.01, "{}", w.p_value);
        assert!(w.input_p_value > 0.05, "{}", w.input_p_value);
        let drift: Vec<f64> = (0..300)
            .map(|k| (k as f64 * 0.02).sin() + 0.3 * g.normal())
            .collect();
        let w = whiteness("x_m", &drift, &[]);
        assert!(w.p_value < 1e-6);
        // A residual that follows the input.
        let follow: Vec<f64> = u.iter().map(|v| v + 0.5 * g.normal()).collect();
        let w = whiteness("x_m", &follow, &[("bias", u)]);
        assert_eq!(w.input_feature, "bias");
        assert!(w.input_p_value < 1e-6 && w.input_correlation > 0.7);
    }
}
