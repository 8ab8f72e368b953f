//! Full nonlinear fits of candidate effects with the shared Levenberg-Marquardt
//! (`fit::levenberg_marquardt_par`, the Jacobian's columns simulated in parallel): every
//! residual evaluation is a simulation of the scenario with the candidate (loose
//! tolerances, bias-corrected, see `context`), compared with the training blocks; the
//! clock offset is fitted with the parameters as a nuisance parameter (its Jacobian
//! column shifts the cached trajectory in time, which costs no simulation).
//!
//! Parameters are fitted in units of their probe strength (`x / probe`), so every internal
//! coordinate is of order one and a forward-difference step of 3 % is a 3 % change of the
//! effect: large enough to stand above the loose integrator's step-to-step noise, small
//! enough for a derivative. Strengths that cannot change sign, factors and limits are
//! fitted as logarithms and clamped to their physical bounds. The fit stops at a 0.1 % relative
//! change of the cost or after a few iterations: the diagnosis needs the minimum to the
//! precision of the noise, not of the arithmetic.

use std::collections::BTreeMap;

use super::context::{Context, Evaluated};
use super::DiagnoseError;
use crate::measure::Trajectory;
use std::sync::Mutex;

use ipmc_fit::{levenberg_marquardt_par, Difference, FitError, LmOptions, Param};
use ipmc_model::effects::{EffectConfig, EffectKind, FitParameter, ParameterScale};

/// What to fit: effects with starting entries, and which of their fields move.
#[derive(Debug, Clone)]
pub struct FitSpec {
    /// The effects' starting entries (all are simulated together).
    pub configs: Vec<EffectConfig>,
    /// Fitted fields: (index into `configs`, parameter).
    pub params: Vec<(usize, FitParameter)>,
}

/// A fitted combination of effects.
#[derive(Debug, Clone)]
pub struct Fitted {
    /// The effects at their fitted values.
    pub configs: Vec<EffectConfig>,
    /// The fitted fields.
    pub params: Vec<(usize, FitParameter)>,
    /// The comparison with the record at the fitted values.
    pub eval: Evaluated,
    /// Standard errors of the fitted fields (`kind.field` keys); empty when the fit
    /// could not compute them.
    pub std_errors: BTreeMap<String, f64>,
    /// Standard error of the clock offset fitted with the parameters (a nuisance
    /// parameter), s; NaN when the fit could not compute it.
    pub offset_std_s: f64,
    /// Cautions of the fit.
    pub notes: Vec<String>,
}

impl Fitted {
    /// The catalog entries of the fitted effects.
    pub fn kinds(&self) -> Vec<EffectKind> {
        self.configs.iter().map(|c| c.kind()).collect()
    }

    /// Number of fitted parameters.
    pub fn k(&self) -> usize {
        self.params.len()
    }
}

fn param_name(kind: EffectKind, p: &FitParameter) -> String {
    format!("{}.{}", kind.name(), p.field)
}

/// The fit's parameter for field `p` starting at value `start`, in the units described in
/// the module docs, and the factor from those units back to the field's. Factors and
/// limits are fitted as logarithms (a forward step of 3 % is a 3 % change whatever the
/// value) and clamped to their physical bounds when applied: a logistic transform would
/// scale the finite-difference step with the logit's magnitude, which near a bound is
/// several times the intended step.
fn fit_param(kind: EffectKind, p: &FitParameter, start: f64) -> (Param, f64) {
    let name = param_name(kind, p);
    match p.scale {
        ParameterScale::Linear if p.lower < p.null => (Param::free(name, start / p.probe), p.probe),
        ParameterScale::Linear => (Param::positive(name, (start / p.probe).max(1e-3)), p.probe),
        ParameterScale::Log => (Param::positive(name, start.clamp(p.lower, p.upper)), 1.0),
        ParameterScale::Reciprocal => (
            Param::positive(name, start.clamp(p.lower, p.upper) / p.probe),
            p.probe,
        ),
    }
}

/// Trajectories of recent evaluations, keyed by the effect parameters, so that a
/// Jacobian column of the clock offset costs no simulation.
struct TrajectoryCache {
    entries: Vec<(Vec<f64>, std::sync::Arc<Trajectory>)>,
}

impl TrajectoryCache {
    fn get(&self, x: &[f64]) -> Option<std::sync::Arc<Trajectory>> {
        self.entries
            .iter()
            .rev()
            .find(|(k, _)| k.as_slice() == x)
            .map(|(_, t)| t.clone())
    }

    fn put(&mut self, x: Vec<f64>, t: std::sync::Arc<Trajectory>) {
        if self.entries.len() >= 8 {
            self.entries.remove(0);
        }
        self.entries.push((x, t));
    }
}

/// Fits `spec` on the training blocks.
///
/// The clock offset is fitted with the effect's parameters (relative to the best offset of
/// the starting point, found over the whole search range): inside the fit the residuals
/// are then smooth in every parameter, where re-optimizing the offset at each evaluation
/// would let it jump between the minima a drive period apart and ruin the
/// finite-difference Jacobian.
pub fn refine(ctx: &Context<'_>, spec: &FitSpec) -> Result<Fitted, DiagnoseError> {
    let train = ctx.obs.indices(true);
    let kinds: Vec<EffectKind> = spec.configs.iter().map(|c| c.kind()).collect();
    let mut params = Vec::new();
    let mut units = Vec::new();
    for (ci, p) in &spec.params {
        let start = spec.configs[*ci].get(p.field).unwrap_or(p.probe);
        let (param, unit) = fit_param(kinds[*ci], p, start);
        params.push(param);
        units.push(unit);
    }
    let k = params.len();
    let apply = |x: &[f64]| -> Vec<EffectConfig> {
        let mut c = spec.configs.clone();
        for (j, (ci, p)) in spec.params.iter().enumerate() {
            c[*ci].set(p.field, (x[j] * units[j]).clamp(p.lower, p.upper));
        }
        c
    };
    let start_x: Vec<f64> = params.iter().map(|p| p.initial).collect();
    let start_traj = std::sync::Arc::new(ctx.run_loose(&apply(&start_x))?);
    ctx.tick();
    let start_eval = ctx.evaluate(&start_traj);
    if k == 0 {
        // A hypothesis with nothing to fit (a drive chain configured as the firmware is).
        return Ok(Fitted {
            configs: spec.configs.clone(),
            params: Vec::new(),
            eval: start_eval,
            std_errors: BTreeMap::new(),
            offset_std_s: f64::NAN,
            notes: Vec::new(),
        });
    }
    // The offset is a nuisance parameter of the fit, kept a little beyond the alignment's
    // window (so that a start at its edge keeps a measurable derivative).
    let (wlo, whi) = (ctx.offset_window_s.0 - 0.5, ctx.offset_window_s.1 + 0.5);
    params.push(Param::free("clock_offset_s", 0.0).with_scale(0.05));
    // Shared by the Jacobian's columns, which are simulated in parallel.
    let cache = Mutex::new(TrajectoryCache {
        entries: vec![(start_x.clone(), start_traj)],
    });
    let last_failure: Mutex<Option<DiagnoseError>> = Mutex::new(None);
    let options = LmOptions {
        max_iterations: 8,
        ftol: 1e-3,
        xtol: 1e-3,
        gtol: 1e-3,
        difference: Difference::Forward,
        relative_step: Some(0.03),
        initial_damping: 1e-2,
    };
    let trajectory_at = |x: &[f64]| -> Result<std::sync::Arc<Trajectory>, DiagnoseError> {
        if let Some(t) = cache.lock().ok().and_then(|c| c.get(x)) {
            return Ok(t);
        }
        let t = std::sync::Arc::new(ctx.run_loose(&apply(x))?);
        ctx.tick();
        if let Ok(mut c) = cache.lock() {
            c.put(x.to_vec(), t.clone());
        }
        Ok(t)
    };
    let fit_from = |x0: &[f64], offset0: f64, options: &LmOptions| {
        let mut ps = params.clone();
        for (p, v) in ps.iter_mut().zip(x0) {
            p.initial = *v;
        }
        let out = levenberg_marquardt_par(&ps, train.len(), options, |x, r| {
            let traj = match trajectory_at(&x[..k]) {
                Ok(t) => t,
                Err(e) => {
                    let msg = e.to_string();
                    if let Ok(mut f) = last_failure.lock() {
                        *f = Some(e);
                    }
                    return Err(msg);
                }
            };
            let offset = (offset0 + x[k]).clamp(wlo, whi);
            for (j, &i) in train.iter().enumerate() {
                let c = ctx.obs.ch[i];
                let v = traj.value(ctx.obs.channels[c], ctx.obs.t[i] - offset);
                r[j] = (ctx.obs.y[i] - v) / ctx.sigma[c];
            }
            Ok(())
        });
        (out, offset0)
    };
    // Fit; then look for a better offset basin at the fitted values (a start far from the
    // truth may align a drive period or more away) and fit again from there.
    let mut start = (start_x.clone(), start_eval.offset_s);
    let (mut outcome, mut offset0) = fit_from(&start.0, start.1, &options);
    for _ in 0..2 {
        let Ok(report) = &outcome else { break };
        let xk = report.values[..k].to_vec();
        let fitted_offset = (offset0 + report.values[k]).clamp(wlo, whi);
        let traj = trajectory_at(&xk)?;
        let global = ctx.evaluate(&traj);
        let ssr_at = |off: f64| ctx.ssr(&ctx.obs.raw_residual(&traj, off), Some(true));
        if (global.offset_s - fitted_offset).abs() > 0.05
            && ssr_at(global.offset_s) < 0.98 * ssr_at(fitted_offset)
        {
            start = (xk, global.offset_s);
            let again = fit_from(&start.0, start.1, &options);
            outcome = again.0;
            offset0 = again.1;
        } else {
            break;
        }
    }
    // Period aliases. The flapping repeats every drive period, so a fit can settle a
    // period off the recording's clock while the effect's parameters absorb the rest (on
    // the validation's tuning records four of five clock-offset errors were one period,
    // the fifth two). Short fits from one period either side of the fitted offset; the
    // better one on the training blocks is kept, and the search repeats once from there.
    let period = 1.0 / ctx.exp.frequency_hz();
    let alias_options = LmOptions {
        max_iterations: 4,
        ..options.clone()
    };
    for _ in 0..2 {
        let Ok(report) = &outcome else { break };
        let xk = report.values[..k].to_vec();
        let fitted_offset = (offset0 + report.values[k]).clamp(wlo, whi);
        let mut better_ssr = 0.98 * report.ssr;
        let mut better = None;
        for alias in [fitted_offset - period, fitted_offset + period] {
            if alias < ctx.offset_window_s.0 || alias > ctx.offset_window_s.1 {
                continue;
            }
            let (o, off0) = fit_from(&xk, alias, &alias_options);
            if let Ok(r) = &o {
                if r.ssr < better_ssr {
                    better_ssr = r.ssr;
                    better = Some((o, off0));
                }
            }
        }
        let Some((o, off0)) = better else { break };
        start = (xk, off0);
        outcome = o;
        offset0 = off0;
    }
    let last_failure = last_failure.into_inner().ok().flatten();
    let mut notes = Vec::new();
    let mut offset_std_s = f64::NAN;
    let (x, std_errors) = match outcome {
        Ok(report) => {
            offset_std_s = report.std_errors.get(k).copied().unwrap_or(f64::NAN);
            let se: BTreeMap<String, f64> = report
                .names
                .iter()
                .take(k)
                .zip(&report.std_errors)
                .zip(&units)
                .map(|((n, s), u)| (n.clone(), s * u))
                .collect();
            notes.extend(report.warnings.iter().cloned());
            (report.values.clone(), se)
        }
        Err(FitError::NoProgress { .. }) => {
            notes.push("no step improved on the screening estimate; it is kept".into());
            let mut x = start.0.clone();
            x.push(0.0);
            (x, BTreeMap::new())
        }
        Err(FitError::Unidentifiable { names, .. }) if spec.params.len() > 1 => {
            // Keep the primary parameter of each effect and fit again.
            let mut reduced = spec.clone();
            let mut seen = Vec::new();
            reduced.params.retain(|(ci, _)| {
                if seen.contains(ci) {
                    false
                } else {
                    seen.push(*ci);
                    true
                }
            });
            if reduced.params.len() == spec.params.len() {
                reduced.params.truncate(1);
            }
            let mut f = refine(ctx, &reduced)?;
            f.notes.push(format!(
                "{} could not be told apart; fitted the primary parameter only",
                names.join(" and ")
            ));
            return Ok(f);
        }
        Err(FitError::Unidentifiable { names, .. }) => {
            notes.push(format!(
                "{} has no measurable effect on these data; kept at its screening estimate",
                names.join(" and ")
            ));
            let mut x = start.0.clone();
            x.push(0.0);
            (x, BTreeMap::new())
        }
        Err(e) => {
            return Err(match last_failure {
                Some(sim) => sim,
                None => DiagnoseError::Fit(e),
            })
        }
    };
    let configs = apply(&x[..k]);
    let offset = (offset0 + x[k]).clamp(wlo, whi);
    let traj = trajectory_at(&x[..k])?;
    let eval = Evaluated {
        offset_s: offset,
        raw: ctx.obs.raw_residual(&traj, offset),
    };
    for (j, (ci, p)) in spec.params.iter().enumerate() {
        let v = x[j] * units[j];
        if v <= p.lower + 0.02 * p.lower.abs() || v >= p.upper - 0.02 * p.upper.abs() {
            notes.push(format!(
                "{} ended at its bound {}",
                param_name(kinds[*ci], p),
                v
            ));
        }
    }
    Ok(Fitted {
        configs,
        params: spec.params.clone(),
        eval,
        std_errors,
        offset_std_s,
        notes,
    })
}
