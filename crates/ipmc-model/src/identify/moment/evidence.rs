//! The evidence for relaxation: the overshoot of a measured step response and the decision
//! rule between eq 2.3 and eq 2.5 (F-test of the nested models, BIC difference, the sign
//! and significance of `tau_u2`), each criterion stated as a sentence for the report.

use super::{ModelEvidence, MomentModel, MomentModelFit};
use crate::identify::data::MIN_EXCITATION_V;
use crate::identify::estimate::Estimate;
use ipmc_fit::f_test_nested;

/// Peak over final moment for a single-step input (offset removed, a moving average over
/// 1 % of the record against noise), or `None` for other inputs.
pub(super) fn measured_overshoot(voltage_v: &[f64], u: &[f64], offset_nm: f64) -> Option<f64> {
    let n = u.len();
    let start = voltage_v.iter().position(|v| v.abs() > MIN_EXCITATION_V)?;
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
pub(super) fn weigh(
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
