//! The fit of [`identify_moment`]: eq 3.21 turns the force into a moment, a scan over
//! `tau_u` with linear least squares in `K_u` and `K_u tau_u2` gives the starting values, and
//! an output-error Levenberg-Marquardt fit of the simulated eq 2.6 refines each model.

use super::evidence::{measured_overshoot, weigh};
use super::{MomentFit, MomentModel, MomentModelFit, MomentOptions};
use crate::electro::simulate_strip;
use crate::error::ModelError;
use crate::identify::data::{
    check_excitation, check_series, check_time_constants, check_varies, log_grid,
};
use crate::identify::error::IdentifyError;
use crate::identify::estimate::Estimate;
use crate::math::DMat;
use crate::params::ElectricalParams;
use ipmc_fit::{
    fit_percent, linear_least_squares, multi_start_with, FitError, LmOptions, OnUnidentifiable,
    Param,
};

/// `y0` (moment per unit `K_u` with `tau_u2 = 0`) and `y1` (its part per unit `tau_u2`),
/// so the moment of eq 2.6 is `K_u (y0 + tau_u2 y1)`.
fn basis(
    el: &ElectricalParams,
    t_s: &[f64],
    voltage_v: &[f64],
    tau_u_s: f64,
) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
    let mut p = ElectricalParams {
        k_u_nm_per_c: 1.0,
        tau_u_s,
        tau_u2_s: 0.0,
        ..*el
    };
    check_time_constants(el.tau_q_s, tau_u_s)?;
    let y0 = simulate_strip(&p, t_s, voltage_v)?.moment_nm;
    p.tau_u2_s = 1.0;
    let yb = simulate_strip(&p, t_s, voltage_v)?.moment_nm;
    let y1 = yb.iter().zip(&y0).map(|(b, a)| b - a).collect();
    Ok((y0, y1))
}

/// Peak over steady state of the model's step response (eq 2.6 with `K_u = 1`).
fn model_overshoot(el: &ElectricalParams, tau_u: f64, tau_u2: f64) -> Result<f64, ModelError> {
    let slow = el.tau_q_s.max(tau_u).max(tau_u2.abs());
    let dt = el.tau_q_s.min(tau_u) / 20.0;
    let n = ((12.0 * slow / dt) as usize).clamp(200, 200_000);
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 12.0 * slow / n as f64).collect();
    let (y0, y1) = basis(el, &t, &vec![1.0; n], tau_u)?;
    let steady = el.capacitance_f;
    let peak = y0
        .iter()
        .zip(&y1)
        .map(|(a, b)| (a + tau_u2 * b).abs())
        .fold(0.0_f64, f64::max);
    Ok(peak / steady)
}

/// Identifies the moment constants from `(t_s, voltage_v, force_n)` with the RC constants
/// `electrical` (its moment fields are ignored). See the module documentation.
pub fn identify_moment(
    t_s: &[f64],
    voltage_v: &[f64],
    force_n: &[f64],
    electrical: &ElectricalParams,
    options: &MomentOptions,
) -> Result<MomentFit, IdentifyError> {
    if !(options.length_m.is_finite() && options.length_m > 0.0) {
        return Err(IdentifyError::option(
            "length_m",
            options.length_m,
            "the strip length must be a positive number of metres (0.045 for Table 3.1)",
        ));
    }
    let n = check_series(t_s, &[("voltage_v", voltage_v), ("force_n", force_n)])?;
    check_excitation(voltage_v)?;
    check_varies("force_n", force_n, "force")?;
    electrical.validate("electrical")?;
    let el = ElectricalParams {
        k_u_nm_per_c: 0.0,
        tau_u2_s: 0.0,
        ..*electrical
    };
    let arm = 2.0 * options.length_m / 3.0; // eq 3.21
    let u: Vec<f64> = force_n.iter().map(|f| arm * f).collect();
    let duration = t_s[n - 1] - t_s[0];
    let min_dt = t_s
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);

    // Scan tau_u with the gains (and offset) by linear least squares.
    let (tau_lo, tau_hi) = ((0.2 * min_dt).max(1e-4 * duration), 3.0 * duration);
    let grid = log_grid(tau_lo, tau_hi, 40);
    struct Point {
        tau: f64,
        ssr_a: f64,
        coef_a: Vec<f64>,
        ssr_b: f64,
        coef_b: Vec<f64>,
    }
    let mut scan = Vec::new();
    for &tau in &grid {
        let (y0, y1) = basis(&el, t_s, voltage_v, tau)?;
        let solve = |with_y1: bool| -> Result<Option<(f64, Vec<f64>)>, IdentifyError> {
            let mut cols: Vec<(&str, &[f64])> = vec![("k_u", &y0)];
            if with_y1 {
                cols.push(("k_u_tau_u2", &y1));
            }
            let ones = vec![1.0; n];
            if options.fit_offset {
                cols.push(("offset", &ones));
            }
            let design = DMat::from_fn(n, cols.len(), |i, j| cols[j].1[i]);
            let names: Vec<&str> = cols.iter().map(|c| c.0).collect();
            match linear_least_squares(&design, &u, &names) {
                Ok(f) => Ok(Some((f.ssr, f.coefficients))),
                Err(FitError::Unidentifiable { .. }) => Ok(None),
                Err(e) => Err(e.into()),
            }
        };
        if let (Some(a), b) = (solve(false)?, solve(true)?) {
            let (ssr_b, coef_b) = b.unwrap_or((f64::INFINITY, vec![]));
            scan.push(Point {
                tau,
                ssr_a: a.0,
                coef_a: a.1,
                ssr_b,
                coef_b,
            });
        }
    }
    // The sign of the response decides the sign of K_u: judge it on the best model over
    // both scans (the relaxation scan nests the first-order one).
    let best = scan
        .iter()
        .map(|p| {
            if p.ssr_b <= p.ssr_a {
                (p.ssr_b, p.coef_b[0])
            } else {
                (p.ssr_a, p.coef_a[0])
            }
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .ok_or_else(|| {
            IdentifyError::data(
                "no moment response fits the data at any time constant",
                "check that force_n is the blocking force at the tip and voltage_v the voltage applied",
            )
        })?;
    if best.1 <= 0.0 {
        return Err(IdentifyError::column(
            "force_n",
            "the force has the opposite sign to the voltage",
            "multiply force_n by -1 (the model's moment is positive for a positive voltage), or swap the strip's electrodes",
        ));
    }
    let force_rms = (force_n.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    let offset_of = |coef: &[f64]| {
        if options.fit_offset {
            coef[coef.len() - 1] / arm
        } else {
            0.0
        }
    };

    // Output-error fit of one model from the best few scan points.
    let fit_model = |model: MomentModel| -> Result<MomentModelFit, IdentifyError> {
        let relax = model == MomentModel::Relaxation;
        // Starting points with a positive K_u; a strongly relaxing strip may have none
        // in the first-order scan, which then starts from the relaxation scan's gains.
        let valid = |p: &&Point, b: bool| {
            let (ssr, c) = if b {
                (p.ssr_b, &p.coef_b)
            } else {
                (p.ssr_a, &p.coef_a)
            };
            ssr.is_finite() && c[0] > 0.0
        };
        let mut from_b = relax;
        let mut order: Vec<&Point> = scan.iter().filter(|p| valid(p, from_b)).collect();
        if order.is_empty() && !relax {
            from_b = true;
            order = scan.iter().filter(|p| valid(p, true)).collect();
        }
        let key = |p: &Point| if from_b { p.ssr_b } else { p.ssr_a };
        order.sort_by(|a, b| key(a).total_cmp(&key(b)));
        order.truncate(3);
        if order.is_empty() {
            return Err(IdentifyError::data(
                format!(
                    "the {} model has no starting point with a positive K_u",
                    model.label()
                ),
                "check the sign and units of force_n",
            ));
        }
        let starts: Vec<Vec<f64>> = order
            .iter()
            .map(|p| {
                let c = if from_b { &p.coef_b } else { &p.coef_a };
                let mut s = vec![c[0], p.tau];
                if relax {
                    s.push(c[1] / c[0]);
                }
                if options.fit_offset {
                    s.push(offset_of(c));
                }
                s
            })
            .collect();
        let mut params = vec![
            Param::positive("k_u_nm_per_c", starts[0][0]),
            // tau_u stays within a decade beyond the scanned range, so the simulation
            // always runs; a value at the edge is flagged by its standard error.
            Param::log_interval("tau_u_s", starts[0][1], 0.1 * tau_lo, 10.0 * tau_hi),
        ];
        if relax {
            params.push(Param::free("tau_u2_s", starts[0][2]).with_scale(order[0].tau.max(1e-6)));
        }
        if options.fit_offset {
            params.push(Param::free("force_offset_n", 0.0).with_scale(force_rms));
        }
        let n_gain = if relax { 3 } else { 2 };
        let model_u = |x: &[f64]| -> Result<Vec<f64>, ModelError> {
            let (y0, y1) = basis(&el, t_s, voltage_v, x[1])?;
            let tau2 = if relax { x[2] } else { 0.0 };
            let off = if options.fit_offset {
                arm * x[n_gain]
            } else {
                0.0
            };
            Ok((0..n)
                .map(|k| x[0] * (y0[k] + tau2 * y1[k]) + off)
                .collect())
        };
        // Hold what the data cannot determine: the comparison of the two models needs
        // both sums of squares even when, say, eq 2.3's tau_u runs below the sample
        // interval on a strongly relaxing strip.
        let ms = multi_start_with(
            &params,
            n,
            &starts,
            &LmOptions::default(),
            OnUnidentifiable::Hold,
            |x, r| {
                let m = model_u(x)?;
                for k in 0..n {
                    r[k] = u[k] - m[k];
                }
                Ok::<(), ModelError>(())
            },
        )?;
        let rep = ms.best;
        let fitted = model_u(&rep.values)?;
        let tau2 = if relax { rep.values[2] } else { 0.0 };
        Ok(MomentModelFit {
            model,
            k_u_nm_per_c: Estimate::fitted("k_u_nm_per_c", rep.values[0], rep.std_errors[0]),
            tau_u_s: Estimate::fitted("tau_u_s", rep.values[1], rep.std_errors[1]),
            tau_u2_s: relax.then(|| Estimate::fitted("tau_u2_s", rep.values[2], rep.std_errors[2])),
            force_offset_n: options.fit_offset.then(|| {
                Estimate::fitted("force_offset_n", rep.values[n_gain], rep.std_errors[n_gain])
            }),
            fit_percent: fit_percent(&u, &fitted),
            fitted_force_n: fitted.iter().map(|m| m / arm).collect(),
            fitted_moment_nm: fitted,
            step_overshoot_ratio: model_overshoot(&el, rep.values[1], tau2)?,
            report: rep,
        })
    };

    let first_order = fit_model(MomentModel::FirstOrder)?;
    let relaxation = if options.model == Some(MomentModel::FirstOrder) {
        Err("not fitted: the first-order model was imposed".to_string())
    } else {
        match fit_model(MomentModel::Relaxation) {
            Ok(f) => Ok(f),
            Err(e) if options.model == Some(MomentModel::Relaxation) => return Err(e),
            Err(e) => Err(e.to_string()),
        }
    };

    // The baseline of the measured overshoot: the transducer's reading before the step
    // when the record has one, otherwise the offset of the better-fitting model.
    let pre: Vec<f64> = voltage_v
        .iter()
        .zip(&u)
        .take_while(|(v, _)| v.abs() <= crate::identify::data::MIN_EXCITATION_V)
        .map(|(_, u)| *u)
        .collect();
    let baseline = if pre.len() >= 5 {
        pre.iter().sum::<f64>() / pre.len() as f64
    } else {
        let better = match &relaxation {
            Ok(r) if r.report.ssr < first_order.report.ssr => r,
            _ => &first_order,
        };
        better
            .force_offset_n
            .as_ref()
            .map(|e| arm * e.value)
            .unwrap_or(0.0)
    };
    let measured_overshoot = measured_overshoot(voltage_v, &u, baseline);
    let evidence = weigh(
        &first_order,
        &relaxation,
        measured_overshoot,
        options.model,
        n,
    );
    if let (Some(MomentModel::Relaxation), Ok(r)) = (options.model, &relaxation) {
        if let Some(t2) = &r.tau_u2_s {
            if t2.value < 0.0 {
                return Err(IdentifyError::data(
                    format!("the relaxation model gives tau_u2 = {:.4} s < 0: the data show no relaxation", t2.value),
                    "use the first-order model (eq 2.3) for this strip",
                ));
            }
        }
    }
    let mut warnings = Vec::new();
    let chosen_fit = match (&evidence.chosen, &relaxation) {
        (MomentModel::Relaxation, Ok(r)) => r,
        _ => &first_order,
    };
    warnings.extend(chosen_fit.report.warnings.iter().cloned());
    let slowest = chosen_fit.tau_u_s.value.max(el.tau_q_s);
    if duration < 4.0 * slowest {
        warnings.push(format!(
            "the record ({duration:.2} s) is shorter than 4 time constants ({slowest:.2} s): the steady moment, hence K_u, is extrapolated; record longer"
        ));
    }
    if chosen_fit.fit_percent < 80.0 {
        warnings.push(format!(
            "the moment model explains the force only to {:.1} %: check the strip length, the clamp and the electrical constants",
            chosen_fit.fit_percent
        ));
    }
    Ok(MomentFit {
        length_m: options.length_m,
        electrical: el,
        measured_moment_nm: u,
        first_order,
        relaxation,
        evidence,
        warnings,
    })
}
