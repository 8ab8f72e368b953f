//! Fitting the steady-amplitude map `A_ss(v_ref)` the way eq 5.3 was obtained: the amplitude
//! as a polynomial (cubic by default) in the steady speed, from the zero-bias row of a
//! simulated speed map (fig 5.2, 5.6), valid over the speeds the points span.

use super::steady_amplitude::SteadyAmplitudeConfig;
use crate::error::ControlError;
use ipmc_fit::polyfit;

/// A fitted map with its quality.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyAmplitudeFit {
    /// The map, ready for a controller's `steady_amplitude:` section.
    pub config: SteadyAmplitudeConfig,
    /// RMS of the amplitude residuals, V.
    pub rms_residual_v: f64,
    /// The `(speed m/s, amplitude V)` points used (increasing speed).
    pub points: Vec<(f64, f64)>,
}

/// Fits `A_ss(v)` of `degree` to `(amplitude V, steady speed m/s)` pairs. Only the points
/// where the speed increases with the amplitude are kept (a map must be invertible there).
pub fn fit_steady_amplitude(
    map: &[(f64, f64)],
    degree: usize,
) -> Result<SteadyAmplitudeFit, ControlError> {
    let mut pts: Vec<(f64, f64)> = map
        .iter()
        .copied()
        .filter(|(a, v)| a.is_finite() && v.is_finite() && *v > 0.0)
        .collect();
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for (a, v) in pts {
        if kept.last().is_none_or(|&(vl, _)| v > vl) {
            kept.push((v, a));
        }
    }
    if kept.len() < degree + 1 {
        return Err(ControlError::InvalidSignal {
            name: "speed map".into(),
            reason: format!("only {} points with increasing speed; a degree-{degree} fit of A_ss(v) needs at least {} (widen --amplitude or add points)", kept.len(), degree + 1),
        });
    }
    let v: Vec<f64> = kept.iter().map(|p| p.0).collect();
    let a: Vec<f64> = kept.iter().map(|p| p.1).collect();
    let fit =
        polyfit(&v, &a, degree).map_err(|e| ControlError::design("A_ss fit", e.to_string()))?;
    let rms = (v
        .iter()
        .zip(&a)
        .map(|(vi, ai)| (fit.eval(*vi) - ai).powi(2))
        .sum::<f64>()
        / v.len() as f64)
        .sqrt();
    let config = SteadyAmplitudeConfig {
        coefficients: fit.coefficients.iter().rev().copied().collect(),
        speed_min_mps: fit.x_min,
        speed_max_mps: fit.x_max,
    };
    Ok(SteadyAmplitudeFit {
        config,
        rms_residual_v: rms,
        points: kept,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_eq_5_3_from_its_own_points() {
        let eq = SteadyAmplitudeConfig::default();
        // Points generated from eq 5.3 over its valid range, as (A, v) pairs.
        let map: Vec<(f64, f64)> = (0..12)
            .map(|k| 1.86e-3 + k as f64 * (10.6e-3 - 1.86e-3) / 11.0)
            .map(|v| (eq.polynomial(v), v))
            .collect();
        let fit = fit_steady_amplitude(&map, 3).unwrap();
        for (c, want) in fit.config.coefficients.iter().zip(&eq.coefficients) {
            assert!(
                (c - want).abs() < 1e-6 * want.abs().max(1.0),
                "{c} vs {want}"
            );
        }
        assert!(
            (fit.config.speed_min_mps - 1.86e-3).abs() < 1e-12
                && (fit.config.speed_max_mps - 10.6e-3).abs() < 1e-12
        );
        assert!(fit.rms_residual_v < 1e-9);
        assert!(fit_steady_amplitude(&map[..3], 3)
            .unwrap_err()
            .to_string()
            .contains("needs at least 4"));
    }
}
