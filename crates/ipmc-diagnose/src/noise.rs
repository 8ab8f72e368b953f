//! The noise level of a channel, estimated from the data, and the effective number of
//! independent residuals.
//!
//! Noise: the residual between the record and the simulation sampled at the same instants
//! contains the instrument noise plus the model's gap, which varies slowly (a drift in
//! position, a lag of the speed). The second difference of the residual at three
//! consecutive samples `r_i - (w_- r_{i-1} + w_+ r_{i+1})`, with the weights of linear
//! interpolation for irregular spacing, cancels any locally linear gap and has variance
//! `sigma^2 (1 + w_-^2 + w_+^2)` for white noise. The median absolute value of the
//! standardized differences, times 1.4826, estimates `sigma` robustly (an outlier does not
//! inflate it); the RMS of the differences within four such standard deviations then
//! refines it efficiently.
//!
//! At low frame rates the second difference sees more than noise: a 2 Hz flapping sampled
//! at 3 fps aliases to 1 Hz, a third of the sampling rate, where the second difference
//! amplifies by 3. A gap in the flapping (a stiffer fin, added mass) would then pass for
//! noise. For channels sampled at fewer than eight frames per drive period,
//! [`noise_sigma_harmonic`] instead fits, in windows of at least 8 s and 20 samples, a
//! quadratic trend plus sinusoids at the drive frequency and those of its harmonics that
//! alias elsewhere, and pools the residual variance over the windows' degrees of freedom
//! (one 4-sigma clipping pass for glitches).
//!
//! Effective sample size: residuals of a model with a gap are serially correlated and
//! count as fewer independent samples. `n_eff = n / tau` with the integrated
//! autocorrelation time `tau = 1 + 2 sum rho_k`, summed by Geyer's initial positive
//! sequence (pairs `rho_2m + rho_2m+1` while positive), which is what keeps a BIC from
//! rewarding a parameter that fits a slow drift sample by sample.

/// Robust white-noise level of residuals `r` sampled at times `t` (sorted), or `None` with
/// fewer than 5 samples.
pub fn noise_sigma(t: &[f64], r: &[f64]) -> Option<f64> {
    if r.len() < 5 {
        return None;
    }
    let mut d: Vec<f64> = (1..r.len() - 1)
        .filter_map(|i| {
            let (h1, h2) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            if h1 <= 0.0 || h2 <= 0.0 {
                return None;
            }
            let wm = h2 / (h1 + h2);
            let wp = h1 / (h1 + h2);
            let e = r[i] - (wm * r[i - 1] + wp * r[i + 1]);
            Some((e / (1.0 + wm * wm + wp * wp).sqrt()).abs())
        })
        .collect();
    if d.is_empty() {
        return None;
    }
    d.sort_by(f64::total_cmp);
    let mad = 1.4826 * d[d.len() / 2];
    // The median is robust but wasteful (37 % efficiency); the RMS of the differences
    // within four robust standard deviations keeps the robustness against outliers and
    // dropped-frame glitches at nearly the efficiency of the plain RMS.
    let kept: Vec<f64> = d.iter().copied().filter(|x| *x <= 4.0 * mad).collect();
    if mad > 0.0 && kept.len() >= 3 {
        Some((kept.iter().map(|x| x * x).sum::<f64>() / kept.len() as f64).sqrt())
    } else {
        Some(mad)
    }
}

/// Noise level of residuals `r` at sorted times `t` with the drive-synchronous part and a
/// local quadratic trend removed window by window (see the module docs), or `None` when no
/// window has enough samples.
pub fn noise_sigma_harmonic(t: &[f64], r: &[f64], drive_hz: f64) -> Option<f64> {
    use ipmc_fit::linear_least_squares;
    use ipmc_model::math::DMat;
    let n = t.len();
    if n < 12 {
        return None;
    }
    let mut dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let dt = dts[dts.len() / 2];
    let fs = 1.0 / dt;
    let span = t[n - 1] - t[0];
    let width = 8.0_f64.max(20.0 * dt).min(span.max(dt));
    let windows = ((span / width).floor() as usize).max(1);
    let width = span / windows as f64 + 1e-9;
    // Harmonics whose aliases are distinct (and not at DC).
    let resolution = 1.0 / width;
    let mut freqs: Vec<f64> = Vec::new();
    let mut aliases: Vec<f64> = Vec::new();
    for k in 1..=3 {
        let f = k as f64 * drive_hz;
        let a = (f - fs * (f / fs).round()).abs();
        if a < resolution || aliases.iter().any(|b| (a - b).abs() < resolution) {
            continue;
        }
        freqs.push(f);
        aliases.push(a);
    }
    let fit_pass = |clip: Option<f64>| -> Option<(f64, usize)> {
        let mut ssr = 0.0;
        let mut dof = 0usize;
        for w in 0..windows {
            let lo = t[0] + w as f64 * width;
            let rows: Vec<usize> = (0..n)
                .filter(|&i| t[i] >= lo && t[i] < lo + width)
                .collect();
            let p = 3 + 2 * freqs.len();
            if rows.len() < p + 6 {
                continue;
            }
            let mid = lo + 0.5 * width;
            let design = DMat::from_fn(rows.len(), p, |a, c| {
                let x = t[rows[a]];
                let tau = (x - mid) / width;
                match c {
                    0 => 1.0,
                    1 => tau,
                    2 => tau * tau,
                    _ => {
                        let h = (c - 3) / 2;
                        let ph = std::f64::consts::TAU * freqs[h] * x;
                        if (c - 3) % 2 == 0 {
                            ph.cos()
                        } else {
                            ph.sin()
                        }
                    }
                }
            });
            let y: Vec<f64> = rows.iter().map(|&i| r[i]).collect();
            let names: Vec<String> = (0..p).map(|c| format!("c{c}")).collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let Ok(fit) = linear_least_squares(&design, &y, &refs) else {
                continue;
            };
            let mut kept = 0usize;
            for e in &fit.residuals {
                if clip.is_none_or(|c| e.abs() <= c) {
                    ssr += e * e;
                    kept += 1;
                }
            }
            dof += kept.saturating_sub(p);
        }
        (dof > 0).then(|| ((ssr / dof as f64).sqrt(), dof))
    };
    let (first, _) = fit_pass(None)?;
    fit_pass(Some(4.0 * first)).map(|(s, _)| s).or(Some(first))
}

/// `n_eff / n` of the residual series `r` (in time order), in `(0, 1]`.
pub fn effective_fraction(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 8 {
        return 1.0;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let var = r.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
    if var.is_nan() || var <= 0.0 {
        return 1.0;
    }
    let rho = |k: usize| -> f64 {
        (0..n - k)
            .map(|i| (r[i] - mean) * (r[i + k] - mean))
            .sum::<f64>()
            / (n as f64 * var)
    };
    let max_lag = (n / 3).min(200);
    let mut tau = -1.0;
    let mut m = 0;
    while 2 * m < max_lag {
        let gamma = if m == 0 {
            1.0 + rho(1)
        } else {
            rho(2 * m) + rho(2 * m + 1)
        };
        if gamma <= 0.0 {
            break;
        }
        tau += 2.0 * gamma;
        m += 1;
    }
    (1.0 / tau.max(1.0)).clamp(1.0 / n as f64, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::SplitMix64;

    #[test]
    fn noise_level_ignores_a_slow_gap_and_irregular_sampling() {
        let mut g = SplitMix64::new(3);
        let mut t = Vec::new();
        let mut r = Vec::new();
        let mut time: f64 = 0.0;
        for _ in 0..600 {
            time += if g.uniform() < 0.1 {
                2.0 / 3.0
            } else {
                1.0 / 3.0
            };
            t.push(time);
            // 0.5 mm noise on a slow 5 mm drift.
            r.push(5e-3 * (time / 30.0).sin() + 5e-4 * g.normal());
        }
        let s = noise_sigma(&t, &r).unwrap();
        assert!((s - 5e-4).abs() < 0.6e-4, "{s}");
    }

    #[test]
    fn harmonic_noise_level_ignores_an_aliased_flapping_gap() {
        let mut g = SplitMix64::new(11);
        let t: Vec<f64> = (0..120).map(|k| k as f64 / 3.0).collect();
        // 0.5 mm noise plus a 1 mm gap in the 2 Hz flapping and a slow drift.
        let r: Vec<f64> = t
            .iter()
            .map(|t| {
                1e-3 * (std::f64::consts::TAU * 2.0 * t).sin()
                    + 2e-3 * (t / 20.0).sin()
                    + 5e-4 * g.normal()
            })
            .collect();
        let plain = noise_sigma(&t, &r).unwrap();
        let harmonic = noise_sigma_harmonic(&t, &r, 2.0).unwrap();
        assert!(
            plain > 1.5 * 5e-4,
            "the second difference is fooled: {plain}"
        );
        assert!((harmonic - 5e-4).abs() < 1e-4, "{harmonic}");
    }

    #[test]
    fn effective_size_of_white_and_correlated_series() {
        let mut g = SplitMix64::new(5);
        let white: Vec<f64> = (0..2000).map(|_| g.normal()).collect();
        let f = effective_fraction(&white);
        assert!(f > 0.8, "{f}");
        // AR(1) with phi = 0.8: tau = (1 + phi) / (1 - phi) = 9.
        let mut x = 0.0;
        let ar: Vec<f64> = (0..20000)
            .map(|_| {
                x = 0.8 * x + g.normal();
                x
            })
            .collect();
        let f = effective_fraction(&ar);
        assert!((1.0 / f - 9.0).abs() < 1.5, "{}", 1.0 / f);
    }
}
