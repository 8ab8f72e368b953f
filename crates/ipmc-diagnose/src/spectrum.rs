//! Where in frequency a channel's gap lies: the trend (DC and slow drift: a wrong mean
//! speed shows as a growing position gap) and the drive frequency and its harmonics (the
//! flapping's amplitude and phase), with aliasing at low frame rates handled.
//!
//! A camera at `f_s` frames per second samples a component at `f` as if it were at the
//! alias `|f - f_s round(f / f_s)|`: at 3 fps the 2 Hz drive and its 4 Hz second
//! harmonic both appear at 1 Hz and the 6 Hz third harmonic at 0 Hz, indistinguishable from
//! a drift. With nearly uniform sampling the bands whose aliases coincide (within the
//! frequency resolution `1 / T` of the record) are merged and reported together, and a
//! band that aliases to DC is merged into the trend; with irregular sampling (jittered or
//! many dropped frames) aliasing is partly broken and every band is fitted at its true
//! frequency. Each band's amplitude is the least-squares sinusoid of the detrended
//! residual (fitted with the shared `fit::linear_least_squares`); under white noise of
//! level `sigma` its standard error is `sigma sqrt(2 / N)`, so `z = A / (sigma sqrt(2/N))`
//! and `p = exp(-z^2 / 2)` (a chi-square with two degrees of freedom).

use super::report::FrequencyLocation;
use super::smooth::local_fit;
use super::stats::chi2_survival;
use ipmc_fit::linear_least_squares;
use ipmc_model::math::DMat;

/// The frequency bands of one channel's raw residual `r` (SI) at sorted times `t`.
pub fn frequency_bands(
    channel: &str,
    display_scale: f64,
    t: &[f64],
    r: &[f64],
    sigma: f64,
    drive_hz: f64,
    harmonics: usize,
) -> Vec<FrequencyLocation> {
    let n = t.len();
    if n < 8 {
        return Vec::new();
    }
    let span = t[n - 1] - t[0];
    let mut dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let dt = dts[dts.len() / 2];
    let fs = 1.0 / dt;
    let uniform = dts.iter().filter(|d| (*d / dt - 1.0).abs() < 0.05).count() as f64
        >= 0.8 * dts.len() as f64;
    let resolution = 1.0 / span.max(1e-9);
    // Trend: local line over two drive periods (and at least three frames, one second).
    let h = (2.0 / drive_hz).max(3.0 * dt).max(1.0);
    let mut trend = vec![0.0; n];
    let mut z2 = 0.0;
    let mut count = 0usize;
    for i in 0..n {
        if let Some(l) = local_fit(t, r, t[i], h, 1) {
            trend[i] = l.value;
            let sd = sigma * l.value_gain.max(1e-12);
            z2 += (l.value / sd).powi(2);
            count += 1;
        }
    }
    let trend_rms = (trend.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let trend_z = if count > 0 {
        (z2 / count as f64).sqrt()
    } else {
        0.0
    };
    // The trend's independent values: about one per 2.5 bandwidths.
    let trend_dof = (span / (2.5 * h)).max(1.0);
    let mut trend_band = FrequencyLocation {
        channel: channel.to_string(),
        band: "trend".into(),
        frequencies_hz: vec![0.0],
        alias_hz: 0.0,
        aliased: false,
        amplitude: trend_rms * display_scale,
        z: trend_z,
        p_value: chi2_survival(trend_z * trend_z * trend_dof, trend_dof),
    };
    let detrended: Vec<f64> = r.iter().zip(&trend).map(|(a, b)| a - b).collect();
    let alias = |f: f64| {
        if uniform {
            (f - fs * (f / fs).round()).abs()
        } else {
            f
        }
    };
    // Group the harmonics by alias.
    let mut groups: Vec<(f64, Vec<usize>)> = Vec::new();
    for k in 1..=harmonics {
        let f = k as f64 * drive_hz;
        let a = alias(f);
        if a < resolution {
            trend_band.frequencies_hz.push(f);
            trend_band.aliased = true;
            continue;
        }
        match groups
            .iter_mut()
            .find(|(ga, _)| (ga - a).abs() < 0.5 * resolution)
        {
            Some(g) => g.1.push(k),
            None => groups.push((a, vec![k])),
        }
    }
    let mut out = vec![trend_band];
    for (a, ks) in groups {
        let f = ks[0] as f64 * drive_hz;
        let w = std::f64::consts::TAU * f;
        let design_full = DMat::from_fn(n, 3, |i, j| match j {
            0 => 1.0,
            1 => (w * t[i]).cos(),
            _ => (w * t[i]).sin(),
        });
        let amplitude = match linear_least_squares(&design_full, &detrended, &["c", "cos", "sin"]) {
            Ok(fit) => fit.coefficients[1].hypot(fit.coefficients[2]),
            Err(_) => {
                // At the Nyquist frequency the sine column vanishes: fit the cosine alone.
                let design =
                    DMat::from_fn(n, 2, |i, j| if j == 0 { 1.0 } else { (w * t[i]).cos() });
                linear_least_squares(&design, &detrended, &["c", "cos"])
                    .map(|fit| fit.coefficients[1].abs())
                    .unwrap_or(0.0)
            }
        };
        let z = amplitude / (sigma * (2.0 / n as f64).sqrt()).max(1e-300);
        let label = ks
            .iter()
            .map(|k| format!("drive x{k}"))
            .collect::<Vec<_>>()
            .join(" + ");
        out.push(FrequencyLocation {
            channel: channel.to_string(),
            band: label,
            frequencies_hz: ks.iter().map(|k| *k as f64 * drive_hz).collect(),
            alias_hz: a,
            aliased: uniform && ((a - f).abs() > 0.5 * resolution || ks.len() > 1),
            amplitude: amplitude * display_scale,
            z,
            p_value: (-0.5 * z * z).exp(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::SplitMix64;

    #[test]
    fn aliased_bands_at_three_frames_per_second() {
        let mut g = SplitMix64::new(2);
        let t: Vec<f64> = (0..180).map(|k| k as f64 / 3.0).collect();
        // A 2 Hz component of 1 mm in 0.5 mm noise, no trend.
        let r: Vec<f64> = t
            .iter()
            .map(|t| 1e-3 * (std::f64::consts::TAU * 2.0 * t + 0.3).sin() + 5e-4 * g.normal())
            .collect();
        let bands = frequency_bands("x_m", 1e3, &t, &r, 5e-4, 2.0, 3);
        // trend (+ the 6 Hz harmonic aliased to DC) and one band for 2 Hz + 4 Hz at 1 Hz.
        assert_eq!(bands.len(), 2, "{bands:?}");
        assert!(bands[0].aliased && bands[0].frequencies_hz.contains(&6.0));
        let b = &bands[1];
        assert_eq!(b.frequencies_hz, vec![2.0, 4.0]);
        assert!((b.alias_hz - 1.0).abs() < 1e-9);
        assert!((b.amplitude - 1.0).abs() < 0.2, "{}", b.amplitude);
        assert!(b.z > 10.0 && b.p_value < 1e-10);
        assert!(bands[0].z < 2.5, "{}", bands[0].z);
    }
}
