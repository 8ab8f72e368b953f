//! Fin coefficient identification from a CFD or water-tunnel table (seed ch 4.3.2,
//! Fig. 4.9-4.10): the polynomials `C_D(theta)` and `C_L(theta)` of eq 4.17-4.18 with their
//! valid angle range, and the tangential and normal coefficients `C_t`, `C_n` they give
//! through eq 4.19 (as resolved in [`crate::hydro::FinCoefficients`]: the flat-plate
//! projection `C_n = C_D sin + C_L cos`, `C_t = C_D cos - C_L sin`, `C_t` held at 0 or
//! above).
//!
//! The degree is given (the seed uses 4) or chosen by BIC up to `max_degree`, separately
//! for each coefficient.

use super::data::check_columns;
use super::error::IdentifyError;
use crate::hydro::FinCoefficients;
use crate::params::HydroParams;
use ipmc_fit::{bic, polyfit, FitError, PolyFit};

/// Options of [`identify_hydro`].
#[derive(Debug, Clone, PartialEq)]
pub struct HydroOptions {
    /// Polynomial degree of both fits; `None` chooses each by BIC. Default `Some(4)`
    /// (eq 4.17-4.18).
    pub degree: Option<usize>,
    /// Highest degree the automatic choice considers. Default 6.
    pub max_degree: usize,
}

impl Default for HydroOptions {
    fn default() -> Self {
        Self {
            degree: Some(4),
            max_degree: 6,
        }
    }
}

/// The coefficients at one angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoefficientPoint {
    /// Angle of attack, rad.
    pub angle_rad: f64,
    /// Fitted drag coefficient (eq 4.17).
    pub cd: f64,
    /// Fitted lift coefficient (eq 4.18).
    pub cl: f64,
    /// Tangential coefficient of eq 4.19, as the model uses it.
    pub ct: f64,
    /// Normal coefficient of eq 4.19.
    pub cn: f64,
}

/// The result of [`identify_hydro`].
#[derive(Debug, Clone)]
pub struct HydroFit {
    /// `C_D(theta)`, ascending powers of the angle in rad.
    pub cd: PolyFit,
    /// `C_L(theta)`, ascending powers of the angle in rad.
    pub cl: PolyFit,
    /// Smallest angle in the table, rad.
    pub angle_min_rad: f64,
    /// Largest angle in the table, rad: the fits' limit (`angle_max_rad`).
    pub angle_max_rad: f64,
    /// `C_D`, `C_L`, `C_t`, `C_n` on 91 angles over the valid range.
    pub curves: Vec<CoefficientPoint>,
    /// Cautions.
    pub warnings: Vec<String>,
}

impl HydroFit {
    /// `base` with the two polynomials and the angle limit replaced.
    pub fn hydro_params(&self, base: &HydroParams) -> HydroParams {
        HydroParams {
            cd_poly: self.cd.coefficients.clone(),
            cl_poly: self.cl.coefficients.clone(),
            angle_max_rad: self.angle_max_rad,
            ..base.clone()
        }
    }
}

fn choose(
    angle: &[f64],
    y: &[f64],
    column: &str,
    options: &HydroOptions,
    max_possible: usize,
) -> Result<PolyFit, IdentifyError> {
    if let Some(d) = options.degree {
        if d > max_possible {
            return Err(IdentifyError::option(
                "degree",
                d as f64,
                format!(
                    "a degree-{d} fit of `{column}` needs at least {} distinct angles; the table has {}",
                    d + 2,
                    max_possible + 1
                ),
            ));
        }
        return Ok(polyfit(angle, y, d)?);
    }
    let mut best: Option<(f64, PolyFit)> = None;
    for d in 0..=options.max_degree.min(max_possible) {
        let f = match polyfit(angle, y, d) {
            Ok(f) => f,
            Err(FitError::Unidentifiable { .. }) => continue,
            Err(e) => return Err(e.into()),
        };
        let b = if f.linear.ssr > 0.0 {
            bic(f.linear.ssr, angle.len(), d + 1)
        } else {
            f64::NEG_INFINITY
        };
        if best.as_ref().is_none_or(|(bb, _)| b < *bb) {
            best = Some((b, f));
        }
    }
    best.map(|(_, f)| f).ok_or_else(|| {
        IdentifyError::column(
            column,
            "no polynomial could be fitted",
            "add more angles to the table",
        )
    })
}

/// Fits eq 4.17-4.18 to a table `(angle_rad, cd, cl)` (see the module documentation).
pub fn identify_hydro(
    angle_rad: &[f64],
    cd: &[f64],
    cl: &[f64],
    options: &HydroOptions,
) -> Result<HydroFit, IdentifyError> {
    let n = check_columns(&[("angle_rad", angle_rad), ("cd", cd), ("cl", cl)])?;
    if let Some(k) = angle_rad
        .iter()
        .position(|a| *a < 0.0 || *a > std::f64::consts::FRAC_PI_2)
    {
        return Err(IdentifyError::at(
            "angle_rad",
            k,
            format!("angle {} rad is outside 0..pi/2", angle_rad[k]),
            "give the angle of attack in radians between 0 and 1.5708 (the model uses its magnitude; mirror negative angles)",
        ));
    }
    let mut distinct: Vec<f64> = angle_rad.to_vec();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if distinct.len() < 3 || n < 4 {
        return Err(IdentifyError::data(
            format!("too few angles: {} distinct angles in {n} rows", distinct.len()),
            "tabulate C_D and C_L at several angles of attack over the fin's range (the seed covers 0-0.9 rad)",
        ));
    }
    let max_possible = (distinct.len() - 1).min(n - 2);
    let cd_fit = choose(angle_rad, cd, "cd", options, max_possible)?;
    let cl_fit = choose(angle_rad, cl, "cl", options, max_possible)?;
    let amin = distinct[0];
    let amax = distinct[distinct.len() - 1];
    let mut warnings: Vec<String> = Vec::new();
    for (name, f) in [("C_D", &cd_fit), ("C_L", &cl_fit)] {
        for w in &f.linear.warnings {
            warnings.push(format!("{name}: {w}"));
        }
    }
    if amin > 0.05 {
        warnings.push(format!(
            "the table starts at {amin:.3} rad: below it the polynomials are extrapolated, yet a fin passes through small angles twice per stroke"
        ));
    }
    let base = HydroParams {
        cd_poly: cd_fit.coefficients.clone(),
        cl_poly: cl_fit.coefficients.clone(),
        angle_max_rad: amax,
        ..HydroParams::default()
    };
    let curves: Vec<CoefficientPoint> = (0..=90)
        .map(|k| {
            let a = amin + (amax - amin) * k as f64 / 90.0;
            let c = FinCoefficients::exact(&base, a);
            CoefficientPoint {
                angle_rad: a,
                cd: cd_fit.eval(a),
                cl: cl_fit.eval(a),
                ct: c.tangential,
                cn: c.normal,
            }
        })
        .collect();
    if curves.iter().any(|p| p.cd <= 0.0) {
        warnings.push("the fitted C_D is not positive everywhere in the range: a drag coefficient must be; choose another degree".into());
    }
    if curves.iter().any(|p| p.cn < 0.0) {
        warnings.push("the resulting C_n is negative somewhere in the range: the fin would be pushed the wrong way there".into());
    }
    Ok(HydroFit {
        cd: cd_fit,
        cl: cl_fit,
        angle_min_rad: amin,
        angle_max_rad: amax,
        curves,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::synth::Rng;
    use crate::params::poly_eval;

    /// A CFD-like table from the seed's eq 4.17-4.18 (resolved) at 0, 0.05, ..., 0.9 rad.
    fn table(noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let h = HydroParams::default();
        let mut rng = Rng::new(seed);
        let a: Vec<f64> = (0..=18).map(|k| k as f64 * 0.05).collect();
        let cd = a
            .iter()
            .map(|t| poly_eval(&h.cd_poly, *t) + noise * rng.normal())
            .collect();
        let cl = a
            .iter()
            .map(|t| poly_eval(&h.cl_poly, *t) + noise * rng.normal())
            .collect();
        (a, cd, cl)
    }

    #[test]
    fn recovers_eq_4_17_and_4_18_and_maps_them_by_eq_4_19() {
        let (a, cd, cl) = table(0.0, 1);
        let fit = identify_hydro(&a, &cd, &cl, &HydroOptions::default()).unwrap();
        let h = HydroParams::default();
        for k in 0..5 {
            assert!(
                (fit.cd.coefficients[k] - h.cd_poly[k]).abs() < 1e-9,
                "cd c{k}"
            );
            assert!(
                (fit.cl.coefficients[k] - h.cl_poly[k]).abs() < 1e-9,
                "cl c{k}"
            );
        }
        assert_eq!((fit.angle_min_rad, fit.angle_max_rad), (0.0, 0.9));
        // At 0.9 rad: C_n = C_D sin + C_L cos = 1.665 (flat plate past stall).
        let last = fit.curves.last().unwrap();
        let expect =
            poly_eval(&h.cd_poly, 0.9) * 0.9f64.sin() + poly_eval(&h.cl_poly, 0.9) * 0.9f64.cos();
        assert!(
            (last.cn - expect).abs() < 1e-9 && (last.cn - 1.665).abs() < 0.01,
            "{}",
            last.cn
        );
        let merged = fit.hydro_params(&HydroParams::default());
        assert_eq!(merged.angle_max_rad, 0.9);
    }

    #[test]
    fn noisy_table_gives_curves_within_their_errors_and_bic_choice() {
        let (a, cd, cl) = table(0.01, 5);
        let fit = identify_hydro(&a, &cd, &cl, &HydroOptions::default()).unwrap();
        let h = HydroParams::default();
        for t in [0.1, 0.45, 0.8] {
            let truth = poly_eval(&h.cd_poly, t);
            let se = fit.cd.std_error_at(t);
            assert!((fit.cd.eval(t) - truth).abs() < 4.0 * se, "C_D({t})");
        }
        assert!(fit.cd.linear.fit_percent > 95.0 && fit.cl.linear.fit_percent > 95.0);
        let auto = identify_hydro(
            &a,
            &cd,
            &cl,
            &HydroOptions {
                degree: None,
                max_degree: 6,
            },
        )
        .unwrap();
        assert!((2..=6).contains(&auto.cd.degree()), "{}", auto.cd.degree());
    }

    #[test]
    fn angles_out_of_range_are_named() {
        let e = identify_hydro(
            &[0.0, 0.1, -0.2, 0.3],
            &[0.2; 4],
            &[0.1; 4],
            &HydroOptions::default(),
        )
        .unwrap_err();
        assert_eq!(e.sample_index(), Some(2));
        let e = identify_hydro(
            &[0.0, 0.1, 0.2, 0.3],
            &[0.2; 4],
            &[0.1; 4],
            &HydroOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("degree"), "{e}");
    }
}
