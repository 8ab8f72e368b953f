//! Calibration: the base parameters a real vehicle always differs in, fitted jointly on a
//! baseline record before any diagnosis.
//!
//! No tank matches the seed's numbers: the moment per volt `K_u` (eq 2.6), the fin's
//! `C_D`, `C_L` (eq 4.17-4.19), the head's `C_dh` (eq 4.20), the back-relaxation time
//! `tau_u2` (eq 2.5) and the strip's `EI` (eq 3.14) are each a few percent to tens of
//! percent off. The catalog models each as a factor (its *parameter mismatches*,
//! [`parameter_mismatches`]); calibration fits all of them together on one record, with
//! the clock offset as a nuisance parameter, and says which of them that record cannot
//! separate.
//!
//! Method. With `u_j = ln(factor_j)` and `d` the clock offset, the training residuals
//! `r = (y - s(t - d; u)) / sigma` are minimized by Levenberg-Marquardt whose Jacobian
//! columns are forward differences of 3 % in `u_j`, one simulation each, run in parallel
//! (the offset column is the trajectory's time derivative, no simulation). Before the fit
//! the Jacobian at the scenario as given decides what the record can tell:
//!
//! - a parameter whose **marginal** standard error (alone with the offset,
//!   `1/|J_j|` scaled by the residual variance) exceeds `max_std_ln` is *not measurable*
//!   (a relaxation time on a record without a bias step);
//! - among the rest, while the **joint** standard error of some parameter
//!   (`sqrt((J^T J)^-1)_jj`) exceeds `max_std_ln`, the worst is set aside as *not
//!   separable* and named with its most correlated partner (the cosine of their
//!   Jacobian columns after projecting out the offset): the data move both alike.
//!
//! The kept parameters are fitted; their standard errors and correlations come from
//! `s^2 (J^T J)^-1` at the solution, with the condition number of the column-scaled
//! Jacobian. The calibrated model is checked on the held-out blocks with a tight run:
//! the gap before and after, in noise units.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::align::{align, noise_bound};
use super::context::Context;
use super::engine::{base_runs, with_pool};
use super::experiment::Experiment;
use super::screen::null_config;
use super::{DiagnoseError, DiagnoseOptions, Progress};
use crate::measure::MeasuredData;
use ipmc_model::effects::{EffectConfig, EffectKind, FitParameter, ParameterScale};

mod covariance;
mod types;

use covariance::{covariance, joint_std, project_out_last};
pub use types::{
    merge_effects, parameter_mismatches, CalibrateOptions, CalibratedParameter, Calibration,
    ParameterStatus,
};

/// One candidate parameter.
struct Candidate {
    kind: EffectKind,
    param: FitParameter,
}

impl Candidate {
    fn name(&self) -> String {
        format!("{}.{}", self.kind.name(), self.param.field)
    }

    /// The fit's coordinate range: `ln(factor)` for a factor, the value less its null
    /// for a linear parameter (`head_drag_law`'s fraction).
    fn bounds(&self) -> (f64, f64) {
        (
            self.param.coordinate(self.param.lower),
            self.param.coordinate(self.param.upper),
        )
    }

    /// The field's value at coordinate `u`, inside its physical range.
    fn value_at(&self, u: f64) -> f64 {
        self.param
            .value(u)
            .clamp(self.param.lower, self.param.upper)
    }

    /// The standard error of the value from that of the coordinate (the delta method
    /// for a factor).
    fn value_std(&self, u: f64, se_u: f64) -> f64 {
        match self.param.scale {
            ParameterScale::Log => self.value_at(u) * se_u,
            _ => se_u,
        }
    }
}

/// Calibrates the parameter mismatches of `exp` on the baseline record `data`.
pub fn calibrate(
    exp: &Experiment,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    calib: &CalibrateOptions,
    progress: &dyn Progress,
) -> Result<Calibration, DiagnoseError> {
    options.validate()?;
    if !(calib.max_std_ln > 0.0 && calib.max_std_ln.is_finite()) {
        return Err(DiagnoseError::Option {
            field: "max_std_ln".into(),
            value: calib.max_std_ln,
            reason: "must be a positive number".into(),
        });
    }
    if !(calib.step_ln > 1e-4 && calib.step_ln < 0.5) {
        return Err(DiagnoseError::Option {
            field: "step_ln".into(),
            value: calib.step_ln,
            reason: "must be in (1e-4, 0.5)".into(),
        });
    }
    super::engine::check_channels(exp, data)?;
    let started = Instant::now();
    let horizon_s = super::engine::horizon_for(exp, data, options);
    with_pool(options, |_| {
        let mut c = run(exp, data, options, calib, progress, horizon_s)?;
        c.wall_s = started.elapsed().as_secs_f64();
        Ok(c)
    })
}

fn run(
    exp: &Experiment,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    calib: &CalibrateOptions,
    progress: &dyn Progress,
    horizon_s: f64,
) -> Result<Calibration, DiagnoseError> {
    let f = exp.frequency_hz();
    let (tight, loose) = base_runs(exp, options, horizon_s, progress)?;
    let aligned = align(data, &tight, f, options, true)?;
    let mut notes = aligned.notes.clone();
    let ctx = Context {
        exp,
        obs: aligned.obs.clone(),
        options,
        progress,
        sigma: aligned.sigma.clone(),
        horizon_s,
        tight_base: tight,
        loose_base: loose,
        offset0_s: aligned.offset_s,
        offset_window_s: aligned.window_s,
        simulations: std::sync::atomic::AtomicUsize::new(2),
    };
    let mismatches = parameter_mismatches();
    let kinds = if calib.kinds.is_empty() {
        mismatches.clone()
    } else {
        calib.kinds.clone()
    };
    let mut parameters: Vec<CalibratedParameter> = Vec::new();
    let mut cands: Vec<Candidate> = Vec::new();
    for k in kinds {
        let params = k.fit_parameters();
        let Some(p) = params.first().copied().filter(|_| mismatches.contains(&k)) else {
            return Err(DiagnoseError::Option {
                field: "kinds".into(),
                value: f64::NAN,
                reason: format!(
                    "`{}` is not a parameter mismatch (a factor on a base parameter, or a change of a base law); calibration fits {}",
                    k.name(),
                    mismatches
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        };
        match k.applicable(&exp.model) {
            Ok(()) => cands.push(Candidate { kind: k, param: p }),
            Err(why) => parameters.push(CalibratedParameter {
                effect: k.name().into(),
                field: p.field.into(),
                value: p.null,
                std_error: f64::NAN,
                marginal_std_error: f64::NAN,
                status: ParameterStatus::NotApplicable,
                partner: None,
                note: why.into(),
            }),
        }
    }
    let train = ctx.obs.indices(true);
    let held = ctx.obs.indices(false);
    let n_held = held.len().max(1) as f64;
    let configs_at = |set: &[usize], u: &[f64]| -> Vec<EffectConfig> {
        set.iter()
            .zip(u)
            .map(|(&j, &uj)| {
                let c = &cands[j];
                let mut cfg = null_config(c.kind, &c.kind.default_config());
                cfg.set(c.param.field, c.value_at(uj));
                cfg
            })
            .collect()
    };
    // Normalized training residuals of a run at offset d.
    let residual = |traj: &crate::measure::Trajectory, d: f64| -> Vec<f64> {
        train
            .iter()
            .map(|&i| {
                let c = ctx.obs.ch[i];
                (ctx.obs.y[i] - traj.value(ctx.obs.channels[c], ctx.obs.t[i] - d)) / ctx.sigma[c]
            })
            .collect()
    };
    let offset_column = |traj: &crate::measure::Trajectory, d: f64| -> Vec<f64> {
        train
            .iter()
            .map(|&i| {
                let c = ctx.obs.ch[i];
                traj.derivative(ctx.obs.channels[c], ctx.obs.t[i] - d) / ctx.sigma[c]
            })
            .collect()
    };
    // Jacobian of every candidate at u (parallel runs), plus the offset column.
    let jacobian =
        |set: &[usize], u: &[f64], d: f64, r0: &[f64]| -> Result<DMatrix<f64>, DiagnoseError> {
            let n = r0.len();
            let cols: Vec<Result<Vec<f64>, DiagnoseError>> = (0..set.len())
                .into_par_iter()
                .map(|j| {
                    let mut up = u.to_vec();
                    let (lo, hi) = cands[set[j]].bounds();
                    let h = if up[j] + calib.step_ln > hi {
                        -calib.step_ln
                    } else {
                        calib.step_ln
                    };
                    up[j] = (up[j] + h).clamp(lo, hi);
                    let traj = ctx.run_loose(&configs_at(set, &up))?;
                    ctx.tick();
                    let r = residual(&traj, d);
                    Ok(r.iter().zip(r0).map(|(a, b)| (a - b) / h).collect())
                })
                .collect();
            let mut jm = DMatrix::zeros(n, set.len() + 1);
            for (j, c) in cols.into_iter().enumerate() {
                let c = c?;
                for i in 0..n {
                    jm[(i, j)] = c[i];
                }
            }
            Ok(jm)
        };

    // Identifiability at the scenario as given.
    let all: Vec<usize> = (0..cands.len()).collect();
    progress.stage("calibrating: sensitivities", cands.len());
    let d0 = aligned.offset_s;
    let r0 = residual(&ctx.tight_base, d0);
    let mut j0 = jacobian(&all, &vec![0.0; all.len()], d0, &r0)?;
    let oc = offset_column(&ctx.tight_base, d0);
    for (i, v) in oc.iter().enumerate() {
        j0[(i, all.len())] = *v;
    }
    // What the record can tell is judged against its noise (the residuals are in noise
    // units), not against the misfit of the uncalibrated model, which calibration removes.
    let s2_0: f64 = 1.0;
    let projected = project_out_last(&j0);
    let marginal: Vec<f64> = (0..all.len())
        .map(|j| {
            let norm = projected.column(j).norm();
            if norm > 0.0 {
                (s2_0.sqrt() / norm).min(1e3)
            } else {
                1e3
            }
        })
        .collect();
    let cosine = |a: usize, b: usize| -> f64 {
        let (ca, cb) = (projected.column(a), projected.column(b));
        let den = ca.norm() * cb.norm();
        if den > 0.0 {
            ca.dot(&cb) / den
        } else {
            0.0
        }
    };
    let partner_of = |j: usize| -> Option<(String, f64)> {
        (0..all.len())
            .filter(|&o| o != j)
            .map(|o| (o, cosine(j, o)))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map(|(o, c)| (cands[o].name(), c))
    };
    let mut status: Vec<Option<(ParameterStatus, String)>> = vec![None; all.len()];
    let mut kept: Vec<usize> = Vec::new();
    for j in 0..all.len() {
        if marginal[j] > calib.max_std_ln {
            status[j] = Some((
                ParameterStatus::NotMeasurable,
                format!(
                    "the record hardly depends on it: alone it would be known to +-{:.0} % only",
                    100.0 * marginal[j]
                ),
            ));
        } else {
            kept.push(j);
        }
    }
    loop {
        let se = joint_std(&projected, &kept, s2_0);
        let worst = kept
            .iter()
            .zip(&se)
            .filter(|(_, s)| **s > calib.max_std_ln)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(j, s)| (*j, *s));
        let Some((worst_j, s)) = worst else { break };
        let partner = kept
            .iter()
            .filter(|&&o| o != worst_j)
            .map(|&o| (o, cosine(worst_j, o)))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        // Of the pair the record moves alike, the later in the candidates' order (the
        // catalog's: the moment gain first, the constant the seed identifies least
        // directly) is set aside: a relaxation time that acts like a gain on a short
        // record, not the gain.
        let (j, partner) = match partner {
            Some((o, c)) if o > worst_j => (o, Some((worst_j, c))),
            p => (worst_j, p),
        };
        let s = if j == worst_j {
            s
        } else {
            let se = joint_std(&projected, &kept, s2_0);
            kept.iter()
                .position(|&o| o == j)
                .map(|k| se[k])
                .unwrap_or(s)
        };
        status[j] = Some((
            ParameterStatus::NotSeparable,
            format!(
                "jointly known to +-{:.0} % only{}; left at the scenario's value",
                100.0 * s.min(10.0),
                partner
                    .map(|(o, c)| format!(
                        ": the record moves it like {} (signature correlation {c:.2})",
                        cands[o].name()
                    ))
                    .unwrap_or_default()
            ),
        ));
        kept.retain(|&o| o != j);
    }

    // Levenberg-Marquardt on the kept parameters and the offset; then the offset's
    // basins a drive period either side (no simulation), and the separability at the
    // solution: a parameter whose joint standard error there exceeds `max_std_ln` is set
    // aside with its most correlated partner and the rest refitted.
    let (wlo, whi) = (ctx.offset_window_s.0 - 0.25, ctx.offset_window_s.1 + 0.25);
    let period = 1.0 / f;
    let mut values: Vec<f64> = vec![0.0; cands.len()];
    // One Levenberg-Marquardt fit of the parameters `kept` from `u` and offset `d`, with
    // up to `max_it` iterations per round, then the offset's basins a drive period either
    // side (no simulation).
    let lm_fit = |kept: &[usize],
                  mut u: Vec<f64>,
                  mut d: f64,
                  max_it: usize|
     -> Result<LmOutcome, DiagnoseError> {
        let mut its = 0usize;
        let mut t = if u.iter().all(|v| *v == 0.0) {
            ctx.tight_base.clone()
        } else {
            let t = ctx.run_loose(&configs_at(kept, &u))?;
            ctx.tick();
            t
        };
        let mut r = residual(&t, d);
        let mut c: f64 = r.iter().map(|v| v * v).sum();
        let mut mu = 1e-2;
        for round in 0..3 {
            if !kept.is_empty() {
                progress.stage("calibrating: fit", max_it * (kept.len() + 1));
                for _ in 0..max_it {
                    its += 1;
                    let mut j = jacobian(kept, &u, d, &r)?;
                    let oc = offset_column(&t, d);
                    for (i, v) in oc.iter().enumerate() {
                        j[(i, kept.len())] = *v;
                    }
                    let jtj = j.transpose() * &j;
                    let g = j.transpose() * DVector::from_vec(r.clone());
                    let mut improved = false;
                    for _ in 0..4 {
                        let mut a = jtj.clone();
                        for k in 0..a.nrows() {
                            a[(k, k)] += mu * jtj[(k, k)].max(1e-12);
                        }
                        // J = d r / d p with r = y - s: the step is -(J^T J + mu D)^-1 J^T r.
                        let Some(step) = a.lu().solve(&(-&g)) else {
                            mu *= 4.0;
                            continue;
                        };
                        let mut ut = u.clone();
                        for (k, jj) in kept.iter().enumerate() {
                            let (lo, hi) = cands[*jj].bounds();
                            ut[k] = (u[k] + step[k].clamp(-0.7, 0.7)).clamp(lo, hi);
                        }
                        let dt = (d + step[kept.len()].clamp(-0.2, 0.2)).clamp(wlo, whi);
                        let tt = ctx.run_loose(&configs_at(kept, &ut))?;
                        ctx.tick();
                        let rt = residual(&tt, dt);
                        let ct: f64 = rt.iter().map(|v| v * v).sum();
                        if ct < c {
                            let rel = (c - ct) / c.max(1e-300);
                            u = ut;
                            d = dt;
                            t = tt;
                            r = rt;
                            c = ct;
                            mu = (mu / 3.0).max(1e-7);
                            improved = rel > 1e-4;
                            break;
                        }
                        mu *= 4.0;
                    }
                    if !improved {
                        break;
                    }
                }
            }
            // A drive period away may fit better once the parameters moved.
            let cost_at = |dd: f64| -> f64 { residual(&t, dd).iter().map(|v| v * v).sum() };
            let better = [-2.0, -1.0, 1.0, 2.0]
                .iter()
                .map(|k| d + k * period)
                .filter(|dd| *dd >= wlo && *dd <= whi)
                .map(|dd| (dd, cost_at(dd)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, cc)| *cc < 0.98 * c);
            match better {
                Some((dd, cc)) if round < 2 => {
                    d = dd;
                    r = residual(&t, d);
                    c = cc;
                    mu = 1e-2;
                }
                _ => break,
            }
        }
        Ok((u, d, t, r, c, its))
    };
    let mut d = d0;
    let mut iterations = 0;
    // Multi-start over the offset's period ambiguity: short fits from the robust offset
    // and a drive period either side, the best continued (a 3 fps record can be explained
    // nearly as well a period off with every factor compensating).
    if !kept.is_empty() {
        let mut best: Option<(Vec<f64>, f64, f64)> = None;
        for k in [0.0, -1.0, 1.0] {
            let ds = d0 + k * period;
            if ds < ctx.offset_window_s.0 || ds > ctx.offset_window_s.1 {
                continue;
            }
            let (u, dd, _, _, c, its) = lm_fit(&kept, vec![0.0; kept.len()], ds, 3)?;
            iterations += its;
            if best.as_ref().is_none_or(|b| c < b.2) {
                best = Some((u, dd, c));
            }
        }
        if let Some((u, dd, _)) = best {
            for (k, &j) in kept.iter().enumerate() {
                values[j] = u[k];
            }
            d = dd;
        }
    }
    let (traj, cost, jm, cov, condition_number);
    loop {
        let u: Vec<f64> = kept.iter().map(|&j| values[j]).collect();
        let (u, dd, t, r, c, its) = lm_fit(&kept, u, d, calib.max_iterations)?;
        d = dd;
        iterations += its;
        // The Jacobian at the solution (for the covariance).
        let mut j = if kept.is_empty() {
            DMatrix::zeros(train.len(), 1)
        } else {
            jacobian(&kept, &u, d, &r)?
        };
        let oc = offset_column(&t, d);
        for (i, v) in oc.iter().enumerate() {
            j[(i, kept.len())] = *v;
        }
        let dof = (train.len() as f64 - kept.len() as f64 - 1.0).max(1.0);
        let s2 = (c / dof).max(1.0);
        let (cv, cn) = covariance(&j, s2);
        for (k, &jj) in kept.iter().enumerate() {
            values[jj] = u[k];
        }
        // Separability at the solution.
        let se: Vec<f64> = (0..kept.len())
            .map(|k| {
                cv.as_ref()
                    .map(|m| m[(k, k)].max(0.0).sqrt())
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        let worst = (0..kept.len())
            .filter(|&k| se[k] > calib.max_std_ln)
            .max_by(|&a, &b| se[a].total_cmp(&se[b]));
        if let (Some(k), true) = (worst, kept.len() > 1) {
            let corr = |a: usize, b: usize| -> f64 {
                cv.as_ref()
                    .map(|m| m[(a, b)] / (m[(a, a)] * m[(b, b)]).sqrt())
                    .unwrap_or(1.0)
            };
            let (pk, pc) = (0..kept.len())
                .filter(|&o| o != k)
                .map(|o| (o, corr(k, o)))
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                .unwrap_or((k, 1.0));
            // The later of the pair in the candidates' order is set aside.
            let (drop_k, keep_k) = if kept[pk] > kept[k] { (pk, k) } else { (k, pk) };
            let jd = kept[drop_k];
            status[jd] = Some((
                ParameterStatus::NotSeparable,
                format!(
                    "jointly known to +-{:.0} % only: the record moves it like {} (correlation {pc:.2} at the fit); left at the scenario's value",
                    100.0 * se[drop_k].min(10.0),
                    cands[kept[keep_k]].name()
                ),
            ));
            values[jd] = 0.0;
            kept.retain(|&o| o != jd);
            continue;
        }
        traj = t;
        cost = c;
        jm = j;
        cov = cv;
        condition_number = cn;
        break;
    }
    let _ = (&traj, cost, &jm);
    let u: Vec<f64> = kept.iter().map(|&j| values[j]).collect();
    let offset_std_s = cov
        .as_ref()
        .map(|c| c[(kept.len(), kept.len())].max(0.0).sqrt())
        .unwrap_or(f64::NAN);
    let mut correlation = vec![vec![f64::NAN; kept.len()]; kept.len()];
    if let Some(c) = &cov {
        for a in 0..kept.len() {
            for b in 0..kept.len() {
                let den = (c[(a, a)] * c[(b, b)]).sqrt();
                correlation[a][b] = if den > 0.0 { c[(a, b)] / den } else { f64::NAN };
            }
        }
    }
    for j in 0..all.len() {
        let c = &cands[j];
        let (st, note, value, se) = match kept.iter().position(|&o| o == j) {
            Some(k) => {
                let v = c.value_at(u[k]);
                let se_ln = cov
                    .as_ref()
                    .map(|m| m[(k, k)].max(0.0).sqrt())
                    .unwrap_or(f64::NAN);
                let (lo, hi) = c.bounds();
                let at_bound = u[k] <= lo + 0.01 || u[k] >= hi - 0.01;
                if at_bound {
                    notes.push(format!(
                        "{} ended at its bound {v}: the baseline differs from the scenario by more than a factor can say; check the scenario",
                        c.name()
                    ));
                }
                (
                    if at_bound {
                        ParameterStatus::AtBound
                    } else {
                        ParameterStatus::Fitted
                    },
                    c.kind.summary().to_string(),
                    v,
                    c.value_std(u[k], se_ln),
                )
            }
            None => {
                let (st, note) = status[j]
                    .clone()
                    .unwrap_or((ParameterStatus::NotMeasurable, String::new()));
                (st, note, c.param.null, f64::NAN)
            }
        };
        parameters.push(CalibratedParameter {
            effect: c.kind.name().into(),
            field: c.param.field.into(),
            value,
            std_error: se,
            marginal_std_error: marginal[j],
            status: st,
            partner: partner_of(j),
            note,
        });
    }
    let effects = configs_at(&kept, &u);

    // The held-out check with a tight run.
    progress.stage("checking", 1);
    let heldout = |traj: &crate::measure::Trajectory, d: f64| -> (f64, Vec<f64>) {
        let raw = ctx.obs.raw_residual(traj, d);
        (ctx.ssr(&raw, Some(false)), raw)
    };
    let (before, _) = heldout(&ctx.tight_base, d0);
    let checked = if effects.is_empty() {
        ctx.tight_base.clone()
    } else {
        let t = ctx.run_tight(&effects)?;
        ctx.tick();
        t
    };
    let (after, raw_after) = heldout(&checked, d);
    let f_eff = ctx.effective_fraction(&raw_after, Some(false));
    let within_noise = after / n_held - 1.0 <= noise_bound(f_eff * n_held, ctx.obs.len() as f64);
    if !within_noise {
        notes.push(format!(
            "the calibrated model still leaves {:.2}x the noise on the held-out blocks: something other than the base parameters differs; diagnose the baseline (`ipmc diagnose`) before using it as one",
            (after / n_held).sqrt()
        ));
    }
    let fitted_names: Vec<String> = kept.iter().map(|&j| cands[j].name()).collect();
    Ok(Calibration {
        scenario: exp.name.clone(),
        parameters,
        fitted_names,
        correlation,
        condition_number,
        offset_s: d,
        offset_std_s,
        gap_before: (before / n_held).sqrt(),
        gap_after: (after / n_held).sqrt(),
        within_noise,
        effects,
        noise: ctx.channel_noise(),
        iterations,
        simulations: ctx.simulations.load(std::sync::atomic::Ordering::Relaxed),
        wall_s: 0.0,
        notes,
    })
}

/// A fit's outcome: parameters, offset, trajectory, residuals, cost, iterations.
type LmOutcome = (
    Vec<f64>,
    f64,
    crate::measure::Trajectory,
    Vec<f64>,
    f64,
    usize,
);
