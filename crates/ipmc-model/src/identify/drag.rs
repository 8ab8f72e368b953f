//! Head drag identification from a towing rig (seed ch 4.3.3, Fig. 4.14-4.16): the drag
//! coefficient per speed by eq 4.14, `C_dh = 2 F_d / (rho_w V |V| S)`, and the polynomial
//! `C_dh(V)` of eq 4.20 with its valid speed range.
//!
//! The polynomial is fitted in force space, `F = rho_w S V |V| / 2 * sum c_k |V|^k`, which is
//! linear in the coefficients: the measured quantity is the force, whose noise does not
//! depend on the speed, whereas a coefficient computed from a slow run divides that noise
//! by `V^2`. Repeated rows at one speed (a run recorded several times, or samples of one
//! run) are grouped to give the mean coefficient and its spread, the error bars of
//! Fig. 4.16. The degree is given or chosen by BIC among 0..=`max_degree`.

use super::data::check_columns;
use super::error::IdentifyError;
use crate::math::DMat;
use crate::params::{poly_eval, HydroParams};
use ipmc_fit::{bic, linear_least_squares, FitError, LinearFit};

/// Options of [`identify_drag`].
#[derive(Debug, Clone, PartialEq)]
pub struct DragOptions {
    /// Wetted surface area `S` of the head, m^2 (eq 4.14). No default: 2.571e-3 for the
    /// vehicle of Table 4.1.
    pub area_m2: f64,
    /// Water density `rho_w`, kg/m^3. Default 1000.
    pub water_density_kg_m3: f64,
    /// Polynomial degree; `None` chooses by BIC. Default `None`.
    pub degree: Option<usize>,
    /// Highest degree the choice considers. Default 4 (the seed's eq 4.20).
    pub max_degree: usize,
}

impl DragOptions {
    /// Defaults for a head of wetted area `area_m2`.
    pub fn new(area_m2: f64) -> Self {
        Self {
            area_m2,
            water_density_kg_m3: 1000.0,
            degree: None,
            max_degree: 4,
        }
    }
}

/// The rows at one towing speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedPoint {
    /// Towing speed, m/s.
    pub speed_mps: f64,
    /// Number of rows at this speed.
    pub rows: usize,
    /// Mean drag force, newton.
    pub force_mean_n: f64,
    /// `C_dh` of the mean force by eq 4.14.
    pub cdh: f64,
    /// Standard deviation of `C_dh` over the rows (0 for a single row).
    pub cdh_spread: f64,
}

/// One candidate degree of the automatic choice.
#[derive(Debug, Clone, PartialEq)]
pub struct DegreeCandidate {
    /// Polynomial degree.
    pub degree: usize,
    /// BIC of the force fit.
    pub bic: f64,
    /// NRMSE fit of the force, percent.
    pub fit_percent: f64,
}

/// The result of [`identify_drag`].
#[derive(Debug, Clone)]
pub struct DragFit {
    /// `C_dh` per distinct speed (eq 4.14), ascending speed.
    pub points: Vec<SpeedPoint>,
    /// Coefficients of `C_dh(|V|)`, ascending powers of the speed in m/s (eq 4.20).
    pub coefficients: Vec<f64>,
    /// Their standard errors.
    pub std_errors: Vec<f64>,
    /// Lowest speed in the data, m/s.
    pub speed_min_mps: f64,
    /// Highest speed in the data, m/s: the fit's upper limit (`head_speed_max_mps`).
    pub speed_max_mps: f64,
    /// The linear fit in force space (covariance, residuals, fit %).
    pub force_fit: LinearFit,
    /// The degrees considered (empty when the degree was given).
    pub candidates: Vec<DegreeCandidate>,
    /// Cautions.
    pub warnings: Vec<String>,
}

impl DragFit {
    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.coefficients.len() - 1
    }

    /// `C_dh` of the fitted polynomial at `speed_mps`.
    pub fn cdh_at(&self, speed_mps: f64) -> f64 {
        poly_eval(&self.coefficients, speed_mps.abs())
    }

    /// Standard error of the fitted `C_dh` at `speed_mps`.
    pub fn cdh_std_error_at(&self, speed_mps: f64) -> f64 {
        let v = speed_mps.abs();
        let n = self.coefficients.len();
        let g: Vec<f64> = (0..n).map(|k| v.powi(k as i32)).collect();
        let c = &self.force_fit.covariance;
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                s += g[i] * c[(i, j)] * g[j];
            }
        }
        s.max(0.0).sqrt()
    }

    /// `base` with the head drag polynomial and its range replaced.
    pub fn hydro_params(&self, base: &HydroParams) -> HydroParams {
        HydroParams {
            head_cd_poly: self.coefficients.clone(),
            head_speed_max_mps: self.speed_max_mps,
            ..base.clone()
        }
    }
}

/// Identifies `C_dh(V)` from towing rows `(speed_mps, force_n)` (see the module
/// documentation). Speeds may be negative (the tank moved the other way) when the force
/// has the same sign.
pub fn identify_drag(
    speed_mps: &[f64],
    force_n: &[f64],
    options: &DragOptions,
) -> Result<DragFit, IdentifyError> {
    if !(options.area_m2.is_finite() && options.area_m2 > 0.0) {
        return Err(IdentifyError::option(
            "area_m2",
            options.area_m2,
            "the wetted area of the head must be a positive number of m^2 (2.571e-3 for Table 4.1)",
        ));
    }
    let rho = options.water_density_kg_m3;
    if !(rho.is_finite() && rho > 0.0) {
        return Err(IdentifyError::option(
            "water_density_kg_m3",
            rho,
            "must be a positive density (1000 for fresh water)",
        ));
    }
    let n = check_columns(&[("speed_mps", speed_mps), ("force_n", force_n)])?;
    if let Some(k) = speed_mps.iter().position(|v| *v == 0.0) {
        return Err(IdentifyError::at(
            "speed_mps",
            k,
            "speed 0 gives no drag coefficient (eq 4.14 divides by V^2)",
            "remove the rows recorded at rest",
        ));
    }
    // Group rows by speed (exactly equal speeds, as a stepper-driven slide gives).
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|a, b| speed_mps[*a].abs().total_cmp(&speed_mps[*b].abs()));
    let q = |k: usize| 0.5 * rho * speed_mps[k] * speed_mps[k].abs() * options.area_m2;
    let mut points: Vec<SpeedPoint> = Vec::new();
    let mut i = 0;
    while i < n {
        let v = speed_mps[order[i]].abs();
        let mut j = i;
        while j < n && speed_mps[order[j]].abs() == v {
            j += 1;
        }
        let cd: Vec<f64> = order[i..j].iter().map(|&k| force_n[k] / q(k)).collect();
        let mean = cd.iter().sum::<f64>() / cd.len() as f64;
        let spread = if cd.len() > 1 {
            (cd.iter().map(|c| (c - mean) * (c - mean)).sum::<f64>() / (cd.len() - 1) as f64).sqrt()
        } else {
            0.0
        };
        let f_mean = order[i..j]
            .iter()
            .map(|&k| force_n[k] * speed_mps[k].signum())
            .sum::<f64>()
            / (j - i) as f64;
        points.push(SpeedPoint {
            speed_mps: v,
            rows: j - i,
            force_mean_n: f_mean,
            cdh: mean,
            cdh_spread: spread,
        });
        i = j;
    }
    let distinct = points.len();
    let max_possible = distinct.saturating_sub(1).min(n.saturating_sub(2));
    let degrees: Vec<usize> = match options.degree {
        Some(d) => {
            if d > max_possible {
                return Err(IdentifyError::option(
                    "degree",
                    d as f64,
                    format!(
                        "a degree-{d} polynomial needs at least {} distinct speeds and {} rows; the data have {distinct} and {n}",
                        d + 1,
                        d + 2
                    ),
                ));
            }
            vec![d]
        }
        None => {
            if distinct < 2 || n < 3 {
                return Err(IdentifyError::data(
                    format!("too few speeds: {distinct} distinct speeds in {n} rows"),
                    "tow the head at several speeds covering the vehicle's range (the seed uses 0.002-0.02 m/s)",
                ));
            }
            (0..=options.max_degree.min(max_possible)).collect()
        }
    };
    let mut candidates = Vec::new();
    let mut best: Option<LinearFit> = None;
    let mut best_bic = f64::INFINITY;
    for &d in &degrees {
        let design = DMat::from_fn(n, d + 1, |r, k| q(r) * speed_mps[r].abs().powi(k as i32));
        let names: Vec<String> = (0..=d).map(|k| format!("c{k}")).collect();
        let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let fit = match linear_least_squares(&design, force_n, &refs) {
            Ok(f) => f,
            Err(FitError::Unidentifiable { .. }) if options.degree.is_none() => continue,
            Err(e) => return Err(e.into()),
        };
        let b = if fit.ssr > 0.0 {
            bic(fit.ssr, n, d + 1)
        } else {
            f64::NEG_INFINITY
        };
        candidates.push(DegreeCandidate {
            degree: d,
            bic: b,
            fit_percent: fit.fit_percent,
        });
        if b < best_bic || best.is_none() {
            best_bic = b;
            best = Some(fit);
        }
    }
    let force_fit = best.ok_or_else(|| {
        IdentifyError::data(
            "no polynomial degree could be fitted",
            "tow the head at more distinct speeds",
        )
    })?;
    if options.degree.is_some() {
        candidates.clear();
    }
    let speed_min = points.first().map(|p| p.speed_mps).unwrap_or(0.0);
    let speed_max = points.last().map(|p| p.speed_mps).unwrap_or(0.0);
    let mut warnings = force_fit.warnings.clone();
    let coefficients = force_fit.coefficients.clone();
    let cd_at = |v: f64| poly_eval(&coefficients, v);
    let steps = 200;
    if (0..=steps)
        .any(|k| cd_at(speed_min + (speed_max - speed_min) * k as f64 / steps as f64) <= 0.0)
    {
        warnings.push(
            "the fitted C_dh(V) is not positive over the whole speed range: the model clips it at 0 there; choose a lower degree".into(),
        );
    }
    if speed_min > 0.2 * speed_max {
        warnings.push(format!(
            "no data below {speed_min:.4} m/s: the polynomial is extrapolated there, while a vehicle starting from rest passes through those speeds"
        ));
    }
    Ok(DragFit {
        points,
        std_errors: force_fit.std_errors.clone(),
        coefficients,
        speed_min_mps: speed_min,
        speed_max_mps: speed_max,
        force_fit,
        candidates,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::synth::Rng;

    /// Towing rows from eq 4.14 with the seed's C_dh(V) of eq 4.20 (typo resolved) for the
    /// head of Table 4.1 (S = 2.571e-3 m^2): `repeats` rows at each of 10 speeds from
    /// 0.002 to 0.02 m/s, with force noise `noise_n`.
    fn towing(repeats: usize, noise_n: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let h = HydroParams::default();
        let mut rng = Rng::new(seed);
        let mut v = Vec::new();
        let mut f = Vec::new();
        for k in 1..=10 {
            let s = 0.002 * k as f64;
            for _ in 0..repeats {
                v.push(s);
                let cdh = poly_eval(&h.head_cd_poly, s);
                f.push(0.5 * cdh * 1000.0 * s * s * 2.571e-3 + noise_n * rng.normal());
            }
        }
        (v, f)
    }

    #[test]
    fn eq_4_14_per_speed_and_eq_4_20_exactly_without_noise() {
        let (v, f) = towing(1, 0.0, 1);
        let mut opts = DragOptions::new(2.571e-3);
        opts.degree = Some(4);
        let fit = identify_drag(&v, &f, &opts).unwrap();
        let seed = HydroParams::default().head_cd_poly;
        for k in 0..5 {
            assert!(
                (fit.coefficients[k] - seed[k]).abs() < 1e-6 * seed[k].abs(),
                "c{k}"
            );
        }
        // Eq 4.14 at 0.01 m/s: C_dh = 0.09714 (the value the seed plots in Fig. 4.16).
        let p = fit
            .points
            .iter()
            .find(|p| (p.speed_mps - 0.01).abs() < 1e-12)
            .unwrap();
        assert!((p.cdh - 0.09714).abs() < 1e-4, "{}", p.cdh);
        assert_eq!((fit.speed_min_mps, fit.speed_max_mps), (0.002, 0.02));
        let h = fit.hydro_params(&HydroParams::default());
        assert_eq!(h.head_speed_max_mps, 0.02);
    }

    #[test]
    fn noisy_repeated_runs_give_the_curve_within_its_error() {
        // 5 rows per speed, 0.2 uN force noise (about 1 % of the 0.01 m/s force, 20 % of
        // the 0.002 m/s one).
        let (v, f) = towing(5, 2e-7, 9);
        let fit = identify_drag(&v, &f, &DragOptions::new(2.571e-3)).unwrap();
        assert!(!fit.candidates.is_empty());
        let seed = HydroParams::default().head_cd_poly;
        for s in [0.004, 0.01, 0.016, 0.02] {
            let truth = poly_eval(&seed, s);
            let got = fit.cdh_at(s);
            let se = fit.cdh_std_error_at(s);
            assert!(
                (got - truth).abs() < 4.0 * se + 1e-3,
                "V={s}: {got} vs {truth} (se {se})"
            );
            assert!(
                (got - truth).abs() < 0.05 * truth,
                "V={s}: {got} vs {truth}"
            );
        }
        assert!(fit.points.iter().all(|p| p.rows == 5 && p.cdh_spread > 0.0));
        assert!(fit.force_fit.fit_percent > 95.0);
    }

    #[test]
    fn bad_rows_are_named() {
        let e = identify_drag(
            &[0.01, 0.0, 0.02],
            &[1e-6, 0.0, 2e-6],
            &DragOptions::new(2.571e-3),
        )
        .unwrap_err();
        assert_eq!(e.sample_index(), Some(1));
        let e = identify_drag(
            &[0.01, 0.01, 0.01],
            &[1e-6, 1e-6, 1e-6],
            &DragOptions::new(2.571e-3),
        )
        .unwrap_err();
        assert!(e.to_string().contains("too few speeds"), "{e}");
        let e = identify_drag(&[0.01, 0.02], &[1e-6, 2e-6], &DragOptions::new(-1.0)).unwrap_err();
        assert!(e.to_string().contains("area_m2"), "{e}");
    }
}
