//! Moment identification: `K_u`, `tau_u` and the relaxation constant `tau_u2` of the
//! charge-to-moment models (eq 2.3 and eq 2.5) from the blocking force at the tip
//! (seed ch 3.2, Fig. 3.5-3.6 and Table 3.2; ch 4.3.4, Fig. 4.18 and Table 4.3).
//!
//! The force becomes a moment by eq 3.21, `u = 2 L f / 3`. The charge follows from the
//! voltage through the RC constants (given, or identified from the current by
//! [`super::identify_electrical`]), and the whole chain
//! `u/V = K_u C (tau_u2 s + 1) / ((tau_Q s + 1)(tau_u s + 1))` (eq 2.6) is simulated by
//! [`simulate_strip`] and fitted by output error, with a constant offset of the force
//! transducer.
//!
//! Both models are fitted: eq 2.3 (first order, `tau_u2 = 0`) is nested in eq 2.5, so
//! the evidence for relaxation is an F-test of the extra parameter, the BIC difference
//! and the drop in the residual sum of squares, next to the overshoot ratio (peak over
//! final moment under a step) that relaxation produces. In the relaxation fit `tau_u2` is
//! free in sign (the moment is linear in it), which keeps eq 2.3 an interior point and
//! the test regular.
//!
//! For a fixed `tau_u` the moment is linear in `K_u` and `K_u tau_u2`, so a scan over
//! `tau_u` with linear least squares at each point gives the starting values.

use super::data::{check_excitation, check_series, check_time_constants, check_varies, log_grid};
use super::error::IdentifyError;
use super::estimate::Estimate;
use crate::electro::simulate_strip;
use crate::error::ModelError;
use crate::math::DMat;
use crate::params::ElectricalParams;
use ipmc_fit::{
    f_test_nested, fit_percent, linear_least_squares, multi_start_with, FTest, FitError, FitReport,
    LmOptions, OnUnidentifiable, Param,
};

/// Which charge-to-moment model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MomentModel {
    /// Eq 2.3: `u/Q = K_u / (tau_u s + 1)`, no relaxation (Table 3.2).
    FirstOrder,
    /// Eq 2.5: `u/Q = K_u (tau_u2 s + 1) / (tau_u s + 1)`, with back-relaxation (Table 4.3).
    Relaxation,
}

impl MomentModel {
    /// The seed's equation number and a short name.
    pub fn label(self) -> &'static str {
        match self {
            MomentModel::FirstOrder => "first order (eq 2.3)",
            MomentModel::Relaxation => "relaxation (eq 2.5)",
        }
    }
}

/// Options of [`identify_moment`].
#[derive(Debug, Clone, PartialEq)]
pub struct MomentOptions {
    /// Length `L` of the strip from the clamp to the force transducer, metre (eq 3.21).
    /// No default: 0.045 in ch 3 (Table 3.1), 0.043 in ch 4 (Table 4.2).
    pub length_m: f64,
    /// Fit a constant offset of the force transducer, newton. Default true.
    pub fit_offset: bool,
    /// Impose a model instead of choosing by the evidence. Default `None` (choose).
    pub model: Option<MomentModel>,
}

impl MomentOptions {
    /// Defaults for a strip of `length_m`: offset fitted, model chosen by the evidence.
    pub fn new(length_m: f64) -> Self {
        Self {
            length_m,
            fit_offset: true,
            model: None,
        }
    }
}

/// One fitted moment model.
#[derive(Debug, Clone)]
pub struct MomentModelFit {
    /// Which model.
    pub model: MomentModel,
    /// `K_u`, N m per coulomb.
    pub k_u_nm_per_c: Estimate,
    /// `tau_u`, seconds.
    pub tau_u_s: Estimate,
    /// `tau_u2`, seconds (relaxation model only).
    pub tau_u2_s: Option<Estimate>,
    /// Offset of the force transducer, newton (when fitted).
    pub force_offset_n: Option<Estimate>,
    /// NRMSE fit of the moment, percent.
    pub fit_percent: f64,
    /// Fitted moment including the offset, N m.
    pub fitted_moment_nm: Vec<f64>,
    /// Fitted blocking force including the offset, newton (eq 3.21 inverted).
    pub fitted_force_n: Vec<f64>,
    /// Peak over steady-state moment of the fitted model under a step (1 for eq 2.3).
    pub step_overshoot_ratio: f64,
    /// The least-squares report.
    pub report: FitReport,
}

impl MomentModelFit {
    /// Every estimate of this model.
    pub fn estimates(&self) -> Vec<Estimate> {
        let mut v = vec![self.k_u_nm_per_c.clone(), self.tau_u_s.clone()];
        v.extend(self.tau_u2_s.clone());
        v.extend(self.force_offset_n.clone());
        v
    }
}

/// The evidence for or against relaxation.
#[derive(Debug, Clone)]
pub struct ModelEvidence {
    /// F-test of eq 2.3 nested in eq 2.5 (one extra parameter).
    pub f_test: Option<FTest>,
    /// `BIC(eq 2.5) - BIC(eq 2.3)`: below -10 is very strong evidence for relaxation.
    pub delta_bic: Option<f64>,
    /// How much the relaxation model lowers the residual sum of squares, percent.
    pub ssr_reduction_percent: Option<f64>,
    /// Peak over final measured moment (offset removed, lightly smoothed), when the input
    /// is a single step and the record is long enough to judge.
    pub measured_overshoot_ratio: Option<f64>,
    /// The model the evidence (or the options) selected.
    pub chosen: MomentModel,
    /// Whether the choice was imposed by [`MomentOptions::model`].
    pub imposed: bool,
    /// The criteria, one sentence each.
    pub reasons: Vec<String>,
}

/// The result of [`identify_moment`].
#[derive(Debug, Clone)]
pub struct MomentFit {
    /// Strip length used in eq 3.21, metre.
    pub length_m: f64,
    /// The RC constants the charge was computed with.
    pub electrical: ElectricalParams,
    /// The measured moment `2 L f / 3`, N m.
    pub measured_moment_nm: Vec<f64>,
    /// Eq 2.3 fit.
    pub first_order: MomentModelFit,
    /// Eq 2.5 fit, or why it could not be made.
    pub relaxation: Result<MomentModelFit, String>,
    /// Model choice and its evidence.
    pub evidence: ModelEvidence,
    /// Cautions about the data or the fits.
    pub warnings: Vec<String>,
}

impl MomentFit {
    /// The chosen model's fit.
    pub fn chosen(&self) -> &MomentModelFit {
        match (&self.evidence.chosen, &self.relaxation) {
            (MomentModel::Relaxation, Ok(r)) => r,
            _ => &self.first_order,
        }
    }

    /// The RC constants used, with `K_u`, `tau_u` and `tau_u2` of the chosen model
    /// (`tau_u2 = 0` for eq 2.3): a complete electrical block.
    pub fn params(&self) -> ElectricalParams {
        let c = self.chosen();
        ElectricalParams {
            k_u_nm_per_c: c.k_u_nm_per_c.value,
            tau_u_s: c.tau_u_s.value,
            tau_u2_s: c.tau_u2_s.as_ref().map(|e| e.value).unwrap_or(0.0),
            ..self.electrical
        }
    }
}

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
        .take_while(|(v, _)| v.abs() <= super::data::MIN_EXCITATION_V)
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

/// Peak over final moment for a single-step input (offset removed, a moving average over
/// 1 % of the record against noise), or `None` for other inputs.
fn measured_overshoot(voltage_v: &[f64], u: &[f64], offset_nm: f64) -> Option<f64> {
    let n = u.len();
    let start = voltage_v
        .iter()
        .position(|v| v.abs() > super::data::MIN_EXCITATION_V)?;
    let level = voltage_v[start];
    let is_step = voltage_v[start..]
        .iter()
        .all(|v| (v - level).abs() <= 0.01 * level.abs());
    if !is_step || n - start < 20 {
        return None;
    }
    let w = (n / 100).max(1);
    let smooth: Vec<f64> = (start..n)
        .map(|k| {
            let lo = k.saturating_sub(w / 2).max(start);
            let hi = (k + w / 2 + 1).min(n);
            u[lo..hi].iter().map(|x| x - offset_nm).sum::<f64>() / (hi - lo) as f64
        })
        .collect();
    let tail = (smooth.len() / 20).max(1);
    let last = smooth[smooth.len() - tail..].iter().sum::<f64>() / tail as f64;
    let peak = smooth.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    (last.abs() > 0.0).then(|| peak / last.abs())
}

/// The decision rule: relaxation needs p < 0.001 in the F-test, a BIC drop of more than
/// 10, and `tau_u2` positive by more than two standard errors.
fn weigh(
    first: &MomentModelFit,
    relax: &Result<MomentModelFit, String>,
    measured_overshoot: Option<f64>,
    imposed: Option<MomentModel>,
    n: usize,
) -> ModelEvidence {
    let mut reasons = Vec::new();
    let mut ev = ModelEvidence {
        f_test: None,
        delta_bic: None,
        ssr_reduction_percent: None,
        measured_overshoot_ratio: measured_overshoot,
        chosen: MomentModel::FirstOrder,
        imposed: imposed.is_some(),
        reasons: Vec::new(),
    };
    if let Some(r) = measured_overshoot {
        reasons.push(format!(
            "measured step response: peak / final moment = {r:.2} ({})",
            if r > 1.05 {
                "overshoot, the signature of relaxation"
            } else {
                "no overshoot"
            }
        ));
    }
    match relax {
        Err(why) => {
            reasons.push(format!("relaxation model: {why}"));
        }
        Ok(b) => {
            let a_rep = &first.report;
            let b_rep = &b.report;
            let ft = f_test_nested(a_rep.ssr, a_rep.n_params(), b_rep.ssr, b_rep.n_params(), n);
            let dbic = b_rep.bic() - a_rep.bic();
            let red = 100.0 * (1.0 - b_rep.ssr / a_rep.ssr);
            let t2 = b
                .tau_u2_s
                .clone()
                .unwrap_or_else(|| Estimate::fitted("tau_u2_s", 0.0, 0.0));
            ev.f_test = ft;
            ev.delta_bic = Some(dbic);
            ev.ssr_reduction_percent = Some(red);
            let p = ft.map(|f| f.p_value).unwrap_or(1.0);
            reasons.push(format!(
                "F-test of eq 2.3 against eq 2.5: F = {:.4e}, p = {:.3e} ({})",
                ft.map(|f| f.f_statistic).unwrap_or(f64::NAN),
                p,
                if p < 1e-3 {
                    "significant"
                } else {
                    "not significant"
                }
            ));
            reasons.push(format!(
                "BIC(eq 2.5) - BIC(eq 2.3) = {dbic:.1} ({})",
                if dbic < -10.0 {
                    "very strong evidence for relaxation"
                } else if dbic < 0.0 {
                    "weak evidence for relaxation"
                } else {
                    "favours eq 2.3"
                }
            ));
            reasons.push(format!(
                "residual sum of squares lower by {red:.2} % with eq 2.5 (fit {:.2} % vs {:.2} %)",
                b.fit_percent, first.fit_percent
            ));
            reasons.push(format!(
                "tau_u2 = {:.4} +- {:.2e} s{}; fitted peak / steady moment {:.2}",
                t2.value,
                t2.std_error,
                if t2.value > b.tau_u_s.value {
                    " > tau_u (relaxation)"
                } else {
                    ""
                },
                b.step_overshoot_ratio
            ));
            let supported = p < 1e-3 && dbic < -10.0 && t2.value > 2.0 * t2.std_error;
            if supported {
                ev.chosen = MomentModel::Relaxation;
            }
            if t2.value < -2.0 * t2.std_error {
                reasons.push(
                    "tau_u2 is significantly negative: the moment rises more slowly than a first-order lag, which is not relaxation".into(),
                );
            }
        }
    }
    if let Some(m) = imposed {
        ev.chosen = m;
        reasons.push(format!("model imposed by the options: {}", m.label()));
    } else {
        reasons.push(format!("chosen: {}", ev.chosen.label()));
    }
    ev.reasons = reasons;
    ev
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::synth::{step_record, Rng};

    fn force(
        p: &ElectricalParams,
        t: &[f64],
        v: &[f64],
        length_m: f64,
        noise_frac: f64,
        offset_n: f64,
        seed: u64,
    ) -> Vec<f64> {
        let f = simulate_strip(p, t, v).unwrap().blocking_force_n(length_m);
        let peak = f.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut rng = Rng::new(seed);
        f.iter()
            .map(|x| x + offset_n + noise_frac * peak * rng.normal())
            .collect()
    }

    fn close(e: &Estimate, truth: f64, rel: f64) {
        let err = (e.value - truth).abs();
        assert!(
            err < rel * truth.abs(),
            "{}: {} vs {truth}",
            e.name,
            e.value
        );
        assert!(
            err < 5.0 * e.std_error,
            "{}: error {err} vs se {}",
            e.name,
            e.std_error
        );
    }

    /// Table 3.2 (with the RC of Table 3.4): the 4 V step of Fig. 3.6 on the 45 mm strip,
    /// 20 Hz for 30 s after 1 s at rest, 1 % noise and a 0.02 mN offset. No relaxation:
    /// eq 2.3 must be chosen.
    #[test]
    fn table_3_2_from_a_4_v_step_chooses_first_order() {
        let p = ElectricalParams::table_3_2_3_4();
        let (t, v) = step_record(4.0, 1.0, 31.0, 0.05);
        let f = force(&p, &t, &v, 0.045, 0.01, 2e-5, 32);
        let fit = identify_moment(&t, &v, &f, &p, &MomentOptions::new(0.045)).unwrap();
        assert_eq!(
            fit.evidence.chosen,
            MomentModel::FirstOrder,
            "{:#?}",
            fit.evidence.reasons
        );
        let c = fit.chosen();
        close(&c.k_u_nm_per_c, 3.6e-4, 0.02);
        close(&c.tau_u_s, 2.371, 0.02);
        close(c.force_offset_n.as_ref().unwrap(), 2e-5, 0.5);
        assert!(c.fit_percent > 95.0);
        assert_eq!(fit.params().tau_u2_s, 0.0);
        let r = fit.evidence.measured_overshoot_ratio.unwrap();
        assert!(r < 1.05, "{r}");
    }

    /// Table 4.3: the 4 V step of Fig. 4.18 on the 43 mm strip, 20 Hz for 40 s after 1 s
    /// at rest, 1 % noise, -0.5 mN offset. Strong relaxation: eq 2.5 must be chosen and
    /// tau_u2 = 57.38 s recovered.
    #[test]
    fn table_4_3_from_a_4_v_step_chooses_relaxation() {
        let p = ElectricalParams::table_4_3();
        let (t, v) = step_record(4.0, 1.0, 41.0, 0.05);
        let f = force(&p, &t, &v, 0.043, 0.01, -5e-4, 43);
        let fit = identify_moment(&t, &v, &f, &p, &MomentOptions::new(0.043)).unwrap();
        assert_eq!(
            fit.evidence.chosen,
            MomentModel::Relaxation,
            "{:#?}",
            fit.evidence.reasons
        );
        let c = fit.chosen();
        close(&c.k_u_nm_per_c, 3.3012e-4, 0.03);
        close(&c.tau_u_s, 1.5129, 0.03);
        close(c.tau_u2_s.as_ref().unwrap(), 57.3786, 0.03);
        assert!(fit.evidence.f_test.unwrap().p_value < 1e-10);
        assert!(fit.evidence.delta_bic.unwrap() < -100.0);
        // The overshoot of Table 4.3: peak about 13 times the final moment.
        let r = fit.evidence.measured_overshoot_ratio.unwrap();
        assert!(r > 8.0, "{r}");
        assert!(
            (c.step_overshoot_ratio - r).abs() < 0.15 * r,
            "{} vs {r}",
            c.step_overshoot_ratio
        );
        let out = fit.params();
        assert_eq!(out.capacitance_f, p.capacitance_f);
        assert!(out.has_relaxation());
    }

    #[test]
    fn bad_options_and_signs_are_explained() {
        let p = ElectricalParams::table_3_2_3_4();
        let (t, v) = step_record(4.0, 1.0, 20.0, 0.05);
        let f = force(&p, &t, &v, 0.045, 0.01, 0.0, 1);
        let e = identify_moment(&t, &v, &f, &p, &MomentOptions::new(0.0)).unwrap_err();
        assert!(e.to_string().contains("length_m"), "{e}");
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let e = identify_moment(&t, &v, &neg, &p, &MomentOptions::new(0.045)).unwrap_err();
        assert!(e.to_string().contains("opposite sign"), "{e}");
        // Imposing relaxation on data without it is refused or gives tau_u2 ~ 0.
        let opts = MomentOptions {
            model: Some(MomentModel::Relaxation),
            ..MomentOptions::new(0.045)
        };
        match identify_moment(&t, &v, &f, &p, &opts) {
            Ok(fit) => {
                let t2 = fit.chosen().tau_u2_s.clone().unwrap();
                assert!(t2.value.abs() < 3.0 * t2.std_error + 0.1, "{t2:?}");
            }
            Err(e) => assert!(e.to_string().contains("no relaxation"), "{e}"),
        }
    }
}
