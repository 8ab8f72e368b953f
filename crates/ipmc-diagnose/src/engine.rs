//! The diagnosis, stage by stage: check the data against the scenario; align (run the
//! scenario at tight and loose tolerances, estimate the clock offset and the noise);
//! screen every applicable catalog effect with one probe run per parameter; fit the most
//! promising in full, in parallel; score them on the held-out blocks (BIC with the
//! effective sample size on training, block bootstrap on held-out); select greedily (a
//! second effect is screened and fitted jointly with the first when a significant gap
//! remains); check the selection with a tight run; localize the gap; write the verdict.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::align::{align, channel_sigma, noise_bound};
use super::bootstrap::{bootstrap, Bootstrap};
use super::context::{Context, Evaluated};
use super::experiment::Experiment;
use super::forces::{linearize, Linearization};
use super::localize::{localize, summarize};
use super::refine::{refine, FitSpec, Fitted};
use super::report::{
    Alignment, ChannelGap, ChannelNoise, ChannelTrace, DataSummary, Diagnosis, RankedEffect,
    Report, Runtime, Traces, Verdict,
};
use super::screen::{probe_list, screen, Probe, Screened};
use super::{DiagnoseError, DiagnoseOptions};
use crate::measure::{Channel, MeasuredData, Trajectory};
use ipmc_model::effects::{EffectConfig, EffectKind};

/// Receives the progress of a diagnosis (for a progress bar). Calls come from worker
/// threads.
pub trait Progress: Sync {
    /// A new stage with about `steps` simulations.
    fn stage(&self, _name: &str, _steps: usize) {}
    /// One simulation done.
    fn step(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// Diagnoses the gap between `exp` and the record `data`.
pub fn diagnose(
    exp: &Experiment,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Diagnosis, DiagnoseError> {
    options.validate()?;
    check_channels(exp, data)?;
    let horizon_s = horizon_for(exp, data, options);
    let started = Instant::now();
    with_pool(options, |_| {
        let prepared = prepare_in_pool(exp, horizon_s, options, progress)?;
        let mut d = run(exp, &prepared, data, options, progress)?;
        d.report.runtime.wall_s = started.elapsed().as_secs_f64();
        Ok(d)
    })
}

/// The simulations a diagnosis of `exp` needs whatever the record: the scenario at tight
/// and loose tolerances, one probe per catalog parameter, the linearization of the head's
/// dynamics. Many records of the same experiment (noise seeds, repeated runs) can share
/// them through [`diagnose_prepared`].
#[derive(Debug, Clone)]
pub struct Prepared {
    horizon_s: f64,
    tight: Trajectory,
    loose: Trajectory,
    probes: Vec<Probe>,
    notes: Vec<String>,
    linearization: Option<Linearization>,
    skipped: Vec<(EffectKind, String)>,
    simulations: usize,
    transient_s: f64,
    threads: usize,
}

impl Prepared {
    /// Simulation end, s.
    pub fn horizon_s(&self) -> f64 {
        self.horizon_s
    }

    /// Simulations run to prepare.
    pub fn simulations(&self) -> usize {
        self.simulations
    }
}

/// The simulation end a record needs: its last time plus the largest offset and a period.
pub fn horizon_for(exp: &Experiment, data: &MeasuredData, options: &DiagnoseOptions) -> f64 {
    data.span_s().1 + options.max_offset_s + 1.0 / exp.frequency_hz()
}

/// Runs the record-independent simulations of a diagnosis of `exp` up to `horizon_s`.
pub fn prepare(
    exp: &Experiment,
    horizon_s: f64,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Prepared, DiagnoseError> {
    options.validate()?;
    with_pool(options, |_| {
        prepare_in_pool(exp, horizon_s, options, progress)
    })
}

/// Diagnoses `data` with simulations prepared by [`prepare`] (whose horizon must cover
/// [`horizon_for`] of the record).
pub fn diagnose_prepared(
    exp: &Experiment,
    prepared: &Prepared,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Diagnosis, DiagnoseError> {
    options.validate()?;
    check_channels(exp, data)?;
    let need = horizon_for(exp, data, options);
    if need > prepared.horizon_s + 1e-9 {
        return Err(DiagnoseError::Option {
            field: "horizon_s".into(),
            value: prepared.horizon_s,
            reason: format!(
                "the prepared simulations end at {:.3} s but the record needs {need:.3} s; prepare with a longer horizon",
                prepared.horizon_s
            ),
        });
    }
    let started = Instant::now();
    with_pool(options, |_| {
        let mut d = run(exp, prepared, data, options, progress)?;
        d.report.runtime.wall_s = started.elapsed().as_secs_f64();
        Ok(d)
    })
}

pub(crate) fn with_pool<T: Send>(
    options: &DiagnoseOptions,
    f: impl FnOnce(usize) -> Result<T, DiagnoseError> + Send,
) -> Result<T, DiagnoseError> {
    let threads = if options.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        options.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| DiagnoseError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    pool.install(|| f(threads))
}

/// A loose run with `extra` effects, corrected by the scenario's tight-minus-loose
/// difference (see `context`).
pub(crate) fn corrected_run(
    exp: &Experiment,
    extra: &[EffectConfig],
    options: &DiagnoseOptions,
    horizon_s: f64,
    tight: &Trajectory,
    loose: &Trajectory,
) -> Result<Trajectory, DiagnoseError> {
    let t = exp.simulate(
        extra,
        &options.fit_solver,
        horizon_s,
        options.trajectory_rate_hz,
    )?;
    t.corrected(tight, loose).map_err(DiagnoseError::Data)
}

fn prepare_in_pool(
    exp: &Experiment,
    horizon_s: f64,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Prepared, DiagnoseError> {
    let threads = rayon::current_num_threads();
    let period = 1.0 / exp.frequency_hz();
    progress.stage("aligning", 2);
    let (tight, loose) = rayon::join(
        || {
            exp.simulate(
                &[],
                &options.check_solver,
                horizon_s,
                options.trajectory_rate_hz,
            )
        },
        || {
            exp.simulate(
                &[],
                &options.fit_solver,
                horizon_s,
                options.trajectory_rate_hz,
            )
        },
    );
    let (tight, loose) = (tight?, loose?);
    progress.step();
    progress.step();
    let transient_s = options
        .transient_s
        .unwrap_or_else(|| transient_estimate(exp, &tight));
    let kinds: Vec<EffectKind> = if options.candidates.is_empty() {
        EffectKind::ALL.to_vec()
    } else {
        options.candidates.clone()
    };
    let mut skipped: Vec<(EffectKind, String)> = Vec::new();
    let applicable: Vec<EffectKind> = kinds
        .into_iter()
        .filter(|k| match k.applicable(&exp.model) {
            Ok(()) => true,
            Err(why) => {
                skipped.push((*k, why.to_string()));
                false
            }
        })
        .collect();
    let planned = probe_list(&applicable, &|k| base_config(options, k));
    let lin_runs = if exp.is_vehicle() { 5 } else { 0 };
    progress.stage("screening", planned.len() + lin_runs);
    let (probes, lin) = rayon::join(
        || {
            planned
                .par_iter()
                .map(|(k, p, c, cfg)| {
                    let r = corrected_run(
                        exp,
                        std::slice::from_ref(cfg),
                        options,
                        horizon_s,
                        &tight,
                        &loose,
                    );
                    progress.step();
                    (*k, *p, *c, r)
                })
                .collect::<Vec<_>>()
        },
        || -> Option<Linearization> {
            if !exp.is_vehicle() {
                return None;
            }
            let last = exp.input_changes().last().copied().unwrap_or(0.0);
            let t_probe = (last + transient_s).min(0.7 * horizon_s).max(2.0 * period);
            let l = linearize(exp, &options.fit_solver, t_probe).ok();
            for _ in 0..lin_runs {
                progress.step();
            }
            l
        },
    );
    let mut notes = Vec::new();
    let mut probe_runs = Vec::new();
    for (k, p, c, r) in probes {
        match r {
            Ok(trajectory) => probe_runs.push(Probe {
                kind: k,
                param: p,
                coordinate: c,
                trajectory,
            }),
            Err(e) => notes.push(format!(
                "the probe of {}{} failed ({e}); it is not screened",
                k.name(),
                p.map(|p| format!(".{}", p.field)).unwrap_or_default()
            )),
        }
    }
    if exp.is_vehicle() && lin.is_none() {
        notes.push("the linearization of the head's dynamics failed; no coordinate forces".into());
    }
    Ok(Prepared {
        horizon_s,
        tight,
        loose,
        simulations: 2 + planned.len() + lin_runs,
        probes: probe_runs,
        notes,
        linearization: lin,
        skipped,
        transient_s,
        threads,
    })
}

fn base_config(options: &DiagnoseOptions, k: EffectKind) -> EffectConfig {
    options
        .candidate_bases
        .iter()
        .find(|c| c.kind() == k)
        .cloned()
        .unwrap_or_else(|| k.default_config())
}

/// Checks that every channel exists in the scenario's model.
pub fn check_channels(exp: &Experiment, data: &MeasuredData) -> Result<(), DiagnoseError> {
    for ch in data.channels() {
        if ch.needs_head() && !exp.is_vehicle() {
            return Err(DiagnoseError::Mismatch {
                channel: ch.column().into(),
                problem: "the scenario simulates a clamped strip (model kind `cantilever`), which has no free head".into(),
                fix: "drop the column, or diagnose with a vehicle scenario".into(),
            });
        }
        if ch == Channel::Force && exp.is_vehicle() {
            return Err(DiagnoseError::Mismatch {
                channel: ch.column().into(),
                problem: "`force_n` is the blocking force of a strip held at its tip (eq 3.21, fig 3.5), but the scenario is a free vehicle".into(),
                fix: "drop the column, or diagnose with a cantilever scenario".into(),
            });
        }
    }
    let (start, end) = data.span_s();
    let f = exp.frequency_hz();
    if end - start < 1.0 / f {
        return Err(DiagnoseError::TooShort {
            span_s: end - start,
            period_s: 1.0 / f,
            frequency_hz: f,
        });
    }
    Ok(())
}

/// Twice the 63 % rise time of the scenario's response to its first drive segment (the
/// period-mean speed of a vehicle, the tip deflection of a strip), at most half the
/// shortest drive segment so that every segment keeps a steady part.
fn transient_estimate(exp: &Experiment, traj: &Trajectory) -> f64 {
    let changes = exp.input_changes();
    let end = changes
        .get(1)
        .copied()
        .unwrap_or(traj.end_s())
        .min(traj.end_s());
    let shortest = changes.windows(2).map(|w| w[1] - w[0]).fold(
        traj.end_s() - changes.last().copied().unwrap_or(0.0),
        f64::min,
    );
    let ch = if exp.is_vehicle() {
        Channel::MeanSpeed
    } else {
        Channel::TipY
    };
    let v0 = traj.value(ch, 0.0);
    let target = (traj.value(ch, end) - v0).abs();
    if target.is_nan() || target <= 0.0 {
        return 5.0_f64.min(0.5 * shortest).max(1.0);
    }
    let dt = traj.step_s();
    let mut t = 0.0;
    while t < end {
        if (traj.value(ch, t) - v0).abs() >= 0.632 * target {
            break;
        }
        t += dt;
    }
    (2.0 * t).min(0.5 * shortest).clamp(1.0, 20.0)
}

/// Scores of one fitted candidate.
#[derive(Debug, Clone)]
struct Scored {
    fitted: Fitted,
    train_ssr: f64,
    heldout_ssr: f64,
    delta_bic: f64,
}

fn score(ctx: &Context<'_>, f: Fitted, reference_train_ssr: f64, k_new: usize) -> Scored {
    let train_ssr = ctx.ssr(&f.eval.raw, Some(true));
    let heldout_ssr = ctx.ssr(&f.eval.raw, Some(false));
    let n_train = ctx.count(Some(true)) as f64;
    let n_eff = (ctx.effective_fraction(&f.eval.raw, Some(true)) * n_train).max(2.0);
    let delta_bic =
        n_eff * (reference_train_ssr / train_ssr.max(1e-300)).ln() - k_new as f64 * n_eff.ln();
    Scored {
        fitted: f,
        train_ssr,
        heldout_ssr,
        delta_bic,
    }
}

fn block_sums(ctx: &Context<'_>, raw: &[f64]) -> Vec<Option<f64>> {
    let obs = &ctx.obs;
    let mut sums: Vec<Option<f64>> = vec![None; obs.boot_blocks];
    for i in 0..obs.len() {
        if obs.train[i] {
            continue;
        }
        let e = raw[i] / ctx.sigma[obs.ch[i]];
        let s = sums[obs.boot_block[i]].get_or_insert(0.0);
        *s += e * e;
    }
    sums
}

fn run_bootstrap(ctx: &Context<'_>, reference: &[f64], cands: &[&[f64]]) -> Bootstrap {
    let mut sums = vec![block_sums(ctx, reference)];
    sums.extend(cands.iter().map(|r| block_sums(ctx, r)));
    bootstrap(&sums, ctx.options.bootstrap, ctx.options.seed)
}

fn params_of(f: &Fitted, index: usize) -> BTreeMap<String, f64> {
    f.params
        .iter()
        .filter(|(ci, _)| *ci == index)
        .map(|(ci, p)| {
            (
                p.field.to_string(),
                f.configs[*ci].get(p.field).unwrap_or(f64::NAN),
            )
        })
        .collect()
}

fn run(
    exp: &Experiment,
    prepared: &Prepared,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Diagnosis, DiagnoseError> {
    let threads = prepared.threads;
    let f = exp.frequency_hz();
    let (start, end) = data.span_s();
    let horizon_s = prepared.horizon_s;
    let tight = prepared.tight.clone();
    let loose = prepared.loose.clone();
    let aligned = align(data, &tight, f, options, false)?;
    let obs = aligned.obs.clone();
    let sigma = aligned.sigma.clone();
    let offset0 = aligned.offset_s;
    let mut notes = prepared.notes.clone();
    notes.extend(aligned.notes.iter().cloned());
    if obs.indices(false).len() < 30 {
        notes.push(format!(
            "only {} held-out values: the scores are uncertain; record longer",
            obs.indices(false).len()
        ));
    }
    let mut ctx = Context {
        exp,
        obs,
        options,
        progress,
        sigma,
        horizon_s,
        tight_base: tight,
        loose_base: loose,
        offset0_s: offset0,
        offset_window_s: aligned.window_s,
        simulations: AtomicUsize::new(prepared.simulations),
    };
    let base_eval = Evaluated {
        offset_s: offset0,
        raw: ctx.obs.raw_residual(&ctx.tight_base, offset0),
    };
    let transient_s = prepared.transient_s;
    let lin = prepared.linearization.clone();
    let skipped = prepared.skipped.clone();
    let base_of = |k: EffectKind| base_config(options, k);
    let ctx_ref = &ctx;
    let probe_runs = &prepared.probes;
    let mut screened = screen(
        &ctx,
        &ctx.tight_base,
        &base_eval,
        probe_runs,
        &base_of,
        None,
    )?;

    // Full fits of the most promising, in batches. While the gap stays unexplained the
    // next candidates of the screening follow. Once a candidate explains it, the screening
    // is redone at that candidate's clock offset (the scenario's own offset is biased by
    // its gap, which distorts the first screening), and every candidate that then comes
    // close is fitted too, so that confusable effects are compared on equal terms.
    let base_train = ctx.ssr(&base_eval.raw, Some(true));
    let base_held = ctx.ssr(&base_eval.raw, Some(false));
    let n_held = ctx.count(Some(false)) as f64;
    let mut scored: Vec<Scored> = Vec::new();
    let mut rescreened = false;
    let base_significant = base_held / n_held - 1.0
        > noise_bound(
            ctx.effective_fraction(&base_eval.raw, Some(false)) * n_held,
            ctx.obs.len() as f64,
        );
    loop {
        let best = scored
            .iter()
            .min_by(|a, b| a.heldout_ssr.total_cmp(&b.heldout_ssr));
        let explains = best.is_some_and(|b| {
            let f_eff = ctx.effective_fraction(&b.fitted.eval.raw, Some(false));
            let excess0 = base_held / n_held - 1.0;
            let excess1 = b.heldout_ssr / n_held - 1.0;
            let bound = noise_bound(f_eff * n_held, ctx.obs.len() as f64);
            excess1 <= bound || excess1 <= (1.0 - options.explained_fraction) * excess0.max(0.0)
        });
        let fitted_kinds: Vec<EffectKind> = scored.iter().flat_map(|s| s.fitted.kinds()).collect();
        let limit = if explains {
            let b = best.map(|b| b.heldout_ssr).unwrap_or(base_held);
            if !rescreened {
                if let Some(bb) = best {
                    screened = screen(
                        &ctx,
                        &ctx.tight_base,
                        &base_eval,
                        probe_runs,
                        &base_of,
                        Some(bb.fitted.eval.offset_s),
                    )?;
                }
                rescreened = true;
            }
            1.5 * b + 3.0 * options.confusable_margin
        } else {
            base_held
        };
        // Look-alikes of the explaining effect (those acting first on the same
        // coordinate) are fitted from a wider margin: confusability is judged between
        // full fits only, and the interpolated screening can misjudge a look-alike by a
        // third of the noise when the scenario's own clock offset is biased (the
        // validation's `moment_gain` record with a 1.3 s offset was screened at 1.32x the
        // noise and fitted at 0.88x like the `relaxation_time` that was named alone).
        // Only for a real gap: on a record within the noise every candidate "explains",
        // and fitting more of them would only multiply the chances of a false name.
        let kin_limit = match best {
            Some(b) if explains && base_significant => b
                .fitted
                .kinds()
                .first()
                .and_then(|k| k.coordinates().first().copied())
                .map(|coord| (coord, 2.5 * b.heldout_ssr + 3.0 * options.confusable_margin)),
            _ => None,
        };
        let room = options.max_refined.saturating_sub(scored.len());
        let batch: Vec<&Screened> = screened
            .iter()
            .filter(|s| {
                let kin = kin_limit.is_some_and(|(coord, l)| {
                    s.kind.coordinates().first() == Some(&coord) && s.heldout_ssr < l
                });
                s.active && (s.heldout_ssr < limit || kin) && !fitted_kinds.contains(&s.kind)
            })
            .take(options.refined.min(room))
            .collect();
        if batch.is_empty() {
            break;
        }
        progress.stage("fitting", batch.len() * 8);
        let results: Vec<Result<Fitted, DiagnoseError>> = batch
            .par_iter()
            .map(|s| {
                let spec = FitSpec {
                    configs: vec![s.config.clone()],
                    params: s.params.iter().map(|p| (0usize, *p)).collect(),
                };
                refine(ctx_ref, &spec)
            })
            .collect();
        for (s, r) in batch.iter().zip(results) {
            match r {
                Ok(fit) => scored.push(score(&ctx, fit, base_train, s.params.len())),
                Err(e) => {
                    notes.push(format!("the fit of {} failed: {e}", s.kind.name()));
                    // Count it as tried, so the loop moves on.
                    scored.push(Scored {
                        fitted: Fitted {
                            configs: vec![s.config.clone()],
                            params: Vec::new(),
                            eval: base_eval.clone(),
                            std_errors: BTreeMap::new(),
                            offset_std_s: f64::NAN,
                            notes: vec!["the fit failed".into()],
                        },
                        train_ssr: base_train,
                        heldout_ssr: base_held,
                        delta_bic: f64::NEG_INFINITY,
                    });
                }
            }
        }
    }

    // Refine the noise estimate with the best candidate (a gap in the flapping inflates the
    // first estimate); the scores are recomputed from the stored residuals.
    if let Some(best) = scored
        .iter()
        .min_by(|a, b| a.heldout_ssr.total_cmp(&b.heldout_ssr))
    {
        let mut changed = false;
        for ci in 0..ctx.obs.channels.len() {
            let s = channel_sigma(&ctx.obs, &best.fitted.eval.raw, ci, f);
            if s < 0.85 * ctx.sigma[ci] {
                ctx.sigma[ci] = s;
                changed = true;
            }
        }
        if changed {
            notes
                .push("the noise level was re-estimated from the best candidate's residual".into());
            let best_offset_s = best.fitted.eval.offset_s;
            let fits: Vec<Scored> = std::mem::take(&mut scored);
            let base_train = ctx.ssr(&base_eval.raw, Some(true));
            for s in fits {
                let k = s.fitted.k();
                scored.push(score(&ctx, s.fitted, base_train, k));
            }
            // The screening estimates are sums of squares in units of the noise too: redo
            // them in the new units, so that the ranking's screened entries compare with
            // the fitted ones (the probes are reused, no new simulation).
            screened = screen(
                &ctx,
                &ctx.tight_base,
                &base_eval,
                probe_runs,
                &base_of,
                Some(best_offset_s),
            )?;
        }
    }
    let base_train = ctx.ssr(&base_eval.raw, Some(true));
    let base_held = ctx.ssr(&base_eval.raw, Some(false));
    scored.sort_by(|a, b| a.heldout_ssr.total_cmp(&b.heldout_ssr));
    let boot = run_bootstrap(
        &ctx,
        &base_eval.raw,
        &scored
            .iter()
            .map(|s| s.fitted.eval.raw.as_slice())
            .collect::<Vec<_>>(),
    );
    let significant = |i: usize| -> bool {
        let s = &scored[i];
        s.delta_bic > options.bic_threshold
            && boot.p_no_improvement[i + 1] < options.p_threshold
            && s.heldout_ssr < base_held
    };

    // Selection.
    let mut selected: Vec<Fitted> = Vec::new();
    let mut best_index: Option<usize> = None;
    let mut confusable: Vec<usize> = Vec::new();
    if let Some(b) = (0..scored.len()).find(|&i| significant(i)) {
        best_index = Some(b);
        let f_eff = ctx.effective_fraction(&scored[b].fitted.eval.raw, Some(false));
        for i in 0..scored.len() {
            if i != b
                && (scored[i].heldout_ssr - scored[b].heldout_ssr) * f_eff
                    < options.confusable_margin
                && scored[i].heldout_ssr < base_held
            {
                confusable.push(i);
            }
        }
        selected.push(scored[b].fitted.clone());
    }

    // Greedy: a second (third, ...) effect while a significant gap remains.
    let mut current_train = best_index
        .map(|b| scored[b].train_ssr)
        .unwrap_or(base_train);
    let mut current_held = best_index
        .map(|b| scored[b].heldout_ssr)
        .unwrap_or(base_held);
    let mut current_raw: Vec<f64> = best_index
        .map(|b| scored[b].fitted.eval.raw.clone())
        .unwrap_or_else(|| base_eval.raw.clone());
    let mut joint_notes = Vec::new();
    let mut second_confusable: Vec<String> = Vec::new();
    while !selected.is_empty() && selected.len() < options.max_effects {
        let ctx_ref = &ctx;
        let last = selected
            .last()
            .cloned()
            .ok_or_else(|| DiagnoseError::Option {
                field: "max_effects".into(),
                value: 0.0,
                reason: "internal: empty selection".into(),
            })?;
        let f_eff = ctx.effective_fraction(&current_raw, Some(false));
        let excess = current_held / n_held - 1.0;
        if excess <= noise_bound(f_eff * n_held, ctx.obs.len() as f64) {
            break;
        }
        let taken: Vec<EffectKind> = selected
            .iter()
            .flat_map(|s| s.kinds())
            .chain(confusable.iter().flat_map(|&i| scored[i].fitted.kinds()))
            .collect();
        // Every remaining candidate is screened again on top of the selection, not only
        // the best of the first screening: next to a large first effect a second one
        // removes little of the scenario's gap and ranks low there (a weak yaw damping
        // beside a large added mass), although it is what the remaining gap needs. The
        // probes cost one loose run each; the validation's pairs showed the difference.
        let pool: Vec<EffectKind> = screened
            .iter()
            .map(|s| s.kind)
            .filter(|k| !taken.contains(k))
            .collect();
        if pool.is_empty() {
            break;
        }
        let prior: Vec<EffectConfig> = last.configs.clone();
        let current = ctx.run_loose(&prior)?;
        let current_eval = ctx.evaluate(&current);
        let plist = probe_list(&pool, &base_of);
        progress.stage("second effect", plist.len() + 16);
        let runs: Vec<_> = plist
            .par_iter()
            .map(|(k, p, c, cfg)| {
                let mut all = prior.clone();
                all.push(cfg.clone());
                let r = ctx_ref.run_loose(&all);
                ctx_ref.tick();
                (*k, *p, *c, r)
            })
            .collect();
        let probes2: Vec<Probe> = runs
            .into_iter()
            .filter_map(|(k, p, c, r)| {
                r.ok().map(|trajectory| Probe {
                    kind: k,
                    param: p,
                    coordinate: c,
                    trajectory,
                })
            })
            .collect();
        let mut s2 = screen(
            &ctx,
            &current,
            &current_eval,
            &probes2,
            &base_of,
            Some(current_eval.offset_s),
        )?;
        s2.retain(|s| s.active);
        // Three joint fits, so that an effect the interpolated screening ranks just behind
        // another (two drive-chain effects, two drags on surge) is compared on equal terms
        // and named as confusable when it fits as well.
        let tries: Vec<&Screened> = s2.iter().take(3).collect();
        let joint: Vec<Result<Fitted, DiagnoseError>> = tries
            .par_iter()
            .map(|s| {
                let mut configs = prior.clone();
                configs.push(s.config.clone());
                let mut params = last.params.clone();
                params.extend(s.params.iter().map(|p| (prior.len(), *p)));
                refine(ctx_ref, &FitSpec { configs, params })
            })
            .collect();
        let mut joint_scored: Vec<(Scored, usize)> = Vec::new();
        for (s, r) in tries.iter().zip(joint) {
            match r {
                Ok(fit) => joint_scored.push((score(&ctx, fit, current_train, s.params.len()), 0)),
                Err(e) => notes.push(format!("the joint fit with {} failed: {e}", s.kind.name())),
            }
        }
        if joint_scored.is_empty() {
            break;
        }
        joint_scored.sort_by(|a, b| a.0.heldout_ssr.total_cmp(&b.0.heldout_ssr));
        let jb = run_bootstrap(
            &ctx,
            &current_raw,
            &joint_scored
                .iter()
                .map(|s| s.0.fitted.eval.raw.as_slice())
                .collect::<Vec<_>>(),
        );
        let (best_joint, _) = &joint_scored[0];
        let ok = best_joint.delta_bic > options.bic_threshold
            && jb.p_no_improvement[1] < options.p_threshold
            && best_joint.heldout_ssr < current_held;
        let names: Vec<&str> = best_joint.fitted.kinds().iter().map(|k| k.name()).collect();
        joint_notes.push(format!(
            "joint fit {}: held-out gap {:.2} -> {:.2}, delta BIC {:.1}, p = {:.3}{}",
            names.join(" + "),
            (current_held / n_held).sqrt(),
            (best_joint.heldout_ssr / n_held).sqrt(),
            best_joint.delta_bic,
            jb.p_no_improvement[1],
            if ok {
                " (selected)"
            } else {
                " (not significant)"
            }
        ));
        if !ok {
            break;
        }
        // Alternatives for the added effect that fit as well.
        let f_eff = ctx.effective_fraction(&best_joint.fitted.eval.raw, Some(false));
        for (other, _) in joint_scored.iter().skip(1) {
            if (other.heldout_ssr - best_joint.heldout_ssr) * f_eff < options.confusable_margin {
                if let Some(k) = other.fitted.kinds().last() {
                    second_confusable.push(k.name().to_string());
                }
            }
        }
        current_train = best_joint.train_ssr;
        current_held = best_joint.heldout_ssr;
        current_raw = best_joint.fitted.eval.raw.clone();
        selected.push(best_joint.fitted.clone());
    }
    notes.extend(joint_notes);

    // Check the selection with a tight run.
    let final_configs: Vec<EffectConfig> = selected
        .last()
        .map(|s| s.configs.clone())
        .unwrap_or_default();
    progress.stage("checking", 1);
    let (final_traj, final_eval) = if final_configs.is_empty() {
        (ctx.tight_base.clone(), base_eval.clone())
    } else {
        let t = ctx.run_tight(&final_configs)?;
        ctx.tick();
        let e = ctx.evaluate(&t);
        (t, e)
    };
    let final_held = ctx.ssr(&final_eval.raw, Some(false));

    // Verdict.
    let f_eff0 = ctx.effective_fraction(&base_eval.raw, Some(false));
    let f_eff1 = ctx.effective_fraction(&final_eval.raw, Some(false));
    let n_all = ctx.obs.len() as f64;
    let excess0 = base_held / n_held - 1.0;
    let excess1 = final_held / n_held - 1.0;
    let baseline_significant = excess0 > noise_bound(f_eff0 * n_held, n_all);
    let remaining_significant = excess1 > noise_bound(f_eff1 * n_held, n_all);
    let explained = if excess0 > 0.0 {
        (1.0 - excess1.max(0.0) / excess0).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let gap_before = (base_held / n_held).sqrt();
    let gap_after = (final_held / n_held).sqrt();
    let selected_names: Vec<String> = final_configs.iter().map(|c| c.name().to_string()).collect();
    let mut confusable_names: Vec<String> = confusable
        .iter()
        .flat_map(|&i| scored[i].fitted.kinds())
        .map(|k| k.name().to_string())
        .collect();
    for k in &second_confusable {
        if !confusable_names.contains(k) && !selected_names.contains(k) {
            confusable_names.push(k.clone());
        }
    }
    let confidence = best_index.map(|b| boot.p_best[b + 1]).unwrap_or(0.0);
    let partial = scored.first().map(|s| {
        format!(
            "{} removes {:.0} % of the excess held-out gap",
            s.fitted
                .kinds()
                .iter()
                .map(|k| k.name())
                .collect::<Vec<_>>()
                .join(" + "),
            100.0 * ((base_held - s.heldout_ssr) / (base_held - n_held).max(1e-9)).clamp(0.0, 1.0)
        )
    });
    let (effect, effects, summary, partial) = if selected.is_empty() {
        if baseline_significant {
            (
                "unexplained".to_string(),
                vec![],
                format!(
                    "the gap ({gap_before:.2}x the noise on the held-out blocks) is real, but no catalog effect explains it significantly"
                ),
                partial,
            )
        } else {
            (
                "none".to_string(),
                vec![],
                format!(
                    "the gap ({gap_before:.2}x the noise on the held-out blocks) is within the noise; no catalog effect improves it significantly"
                ),
                None,
            )
        }
    } else if remaining_significant && explained < options.explained_fraction {
        (
            "unexplained".to_string(),
            vec![],
            format!(
                "{} improves the fit but leaves {:.0} % of the excess gap; no catalog effect explains the rest",
                selected_names.join(" + "),
                100.0 * (1.0 - explained)
            ),
            partial,
        )
    } else {
        let shrink = 100.0 * (1.0 - gap_after / gap_before.max(1e-300));
        (
            selected_names[0].clone(),
            selected_names.clone(),
            format!(
                "{} shrinks the held-out gap by {shrink:.0} % ({gap_before:.2} -> {gap_after:.2} x noise){}",
                selected_names.join(" + "),
                if confusable_names.is_empty() {
                    String::new()
                } else {
                    format!("; the data cannot tell it from {}", confusable_names.join(", "))
                }
            ),
            None,
        )
    };
    let named = effects.is_empty().then_some(()).is_none();
    let shrink_pct = if named {
        100.0 * (1.0 - gap_after / gap_before.max(1e-300))
    } else {
        0.0
    };
    // The scenario's gap is localized at the clock offset of the explanation when there is
    // one (the offset is a property of the recording; the scenario's own best offset is
    // biased by its gap), else at its own.
    let loc_eval = if named {
        Evaluated {
            offset_s: final_eval.offset_s,
            raw: ctx.obs.raw_residual(&ctx.tight_base, final_eval.offset_s),
        }
    } else {
        base_eval.clone()
    };
    let localization = localize(
        &ctx,
        data,
        &ctx.tight_base,
        &loc_eval,
        transient_s,
        lin.as_ref(),
    );
    let final_localization = if final_configs.is_empty() {
        localization.clone()
    } else {
        localize(
            &ctx,
            data,
            &final_traj,
            &final_eval,
            transient_s,
            lin.as_ref(),
        )
    };
    let remaining = if named && !remaining_significant {
        Vec::new()
    } else {
        summarize(&final_localization)
    };
    let verdict = Verdict {
        effect: effect.clone(),
        effects: effects.clone(),
        shrink_pct,
        confusable: named && !confusable_names.is_empty(),
        confusable_with: if named {
            confusable_names.clone()
        } else {
            vec![]
        },
        confidence: if named { confidence } else { 0.0 },
        explained_excess_pct: if named { 100.0 * explained } else { 0.0 },
        gap_before,
        gap_after: if named { gap_after } else { gap_before },
        partial,
        remaining,
        summary,
    };

    // Ranking: fitted, then screened, then not applicable.
    let mut ranking: Vec<RankedEffect> = Vec::new();
    for (i, s) in scored.iter().enumerate() {
        let kind = s.fitted.kinds()[0];
        let mut note = kind.summary().to_string();
        if !s.fitted.notes.is_empty() {
            note = format!("{note}; {}", s.fitted.notes.join("; "));
        }
        ranking.push(RankedEffect {
            effect: kind.name().into(),
            params: params_of(&s.fitted, 0),
            std_errors: s
                .fitted
                .std_errors
                .iter()
                .map(|(k, v)| (k.split('.').nth(1).unwrap_or(k).to_string(), *v))
                .collect(),
            heldout_gap_before: gap_before,
            heldout_gap_after: (s.heldout_ssr / n_held).sqrt(),
            shrink_pct: 100.0 * (1.0 - (s.heldout_ssr / base_held).sqrt()),
            delta_bic: s.delta_bic,
            p_value: boot.p_no_improvement[i + 1],
            confidence: boot.p_best[i + 1],
            stage: "fitted".into(),
            selected: effects.iter().any(|e| e == kind.name()),
            confusable: named && confusable.contains(&i),
            coordinates: kind.coordinates().iter().map(|c| c.to_string()).collect(),
            note,
        });
    }
    let fitted_kinds: Vec<EffectKind> = scored.iter().map(|s| s.fitted.kinds()[0]).collect();
    for s in &screened {
        if fitted_kinds.contains(&s.kind) {
            continue;
        }
        ranking.push(RankedEffect {
            effect: s.kind.name().into(),
            params: s
                .params
                .iter()
                .map(|p| {
                    (
                        p.field.to_string(),
                        s.config.get(p.field).unwrap_or(f64::NAN),
                    )
                })
                .collect(),
            std_errors: BTreeMap::new(),
            heldout_gap_before: gap_before,
            heldout_gap_after: (s.heldout_ssr.max(0.0) / n_held).sqrt(),
            shrink_pct: 100.0 * (1.0 - (s.heldout_ssr.max(0.0) / base_held).sqrt()),
            delta_bic: {
                let n = ctx.count(Some(true)) as f64;
                n * (base_train / s.train_ssr.max(1e-300)).ln() - s.params.len() as f64 * n.ln()
            },
            p_value: f64::NAN,
            confidence: 0.0,
            stage: "screened".into(),
            selected: false,
            confusable: false,
            coordinates: s.kind.coordinates().iter().map(|c| c.to_string()).collect(),
            note: if s.active {
                format!("{} (linearized estimate)", s.kind.summary())
            } else {
                format!("{}; moves the record the wrong way", s.kind.summary())
            },
        });
    }
    for (k, why) in &skipped {
        ranking.push(RankedEffect {
            effect: k.name().into(),
            params: BTreeMap::new(),
            std_errors: BTreeMap::new(),
            heldout_gap_before: gap_before,
            heldout_gap_after: gap_before,
            shrink_pct: 0.0,
            delta_bic: f64::NAN,
            p_value: f64::NAN,
            confidence: 0.0,
            stage: "not applicable".into(),
            selected: false,
            confusable: false,
            coordinates: k.coordinates().iter().map(|c| c.to_string()).collect(),
            note: why.clone(),
        });
    }

    // Held-out gaps per channel, and the traces.
    let mut heldout = Vec::new();
    let mut traces = Traces {
        channels: Vec::new(),
        input_changes_s: exp.input_changes(),
    };
    let before_pred = ctx.obs.predict(&ctx.tight_base, base_eval.offset_s);
    let after_pred = ctx.obs.predict(&final_traj, final_eval.offset_s);
    for (ci, &ch) in ctx.obs.channels.iter().enumerate() {
        let idx = ctx.obs.of_channel(ci);
        let held: Vec<usize> = idx.iter().copied().filter(|&i| !ctx.obs.train[i]).collect();
        let (unit, scale) = ch.display_unit();
        let rms = |raw: &[f64]| -> f64 {
            (held.iter().map(|&i| raw[i] * raw[i]).sum::<f64>() / held.len().max(1) as f64).sqrt()
        };
        let (b, a) = (rms(&base_eval.raw), rms(&final_eval.raw));
        heldout.push(ChannelGap {
            channel: ch.column().into(),
            unit: unit.into(),
            samples: held.len(),
            before: b * scale,
            after: a * scale,
            before_normalized: b / ctx.sigma[ci],
            after_normalized: a / ctx.sigma[ci],
            shrink_pct: if b > 0.0 { 100.0 * (1.0 - a / b) } else { 0.0 },
        });
        traces.channels.push(ChannelTrace {
            channel: ch,
            t_s: idx.iter().map(|&i| ctx.obs.t[i]).collect(),
            real: idx.iter().map(|&i| ctx.obs.y[i]).collect(),
            before: idx.iter().map(|&i| before_pred[i]).collect(),
            after: idx.iter().map(|&i| after_pred[i]).collect(),
            train: idx.iter().map(|&i| ctx.obs.train[i]).collect(),
            sigma: ctx.sigma[ci],
        });
    }
    let mut rates = BTreeMap::new();
    for ch in data.channels() {
        if let Some(dt) = data.median_interval_s(ch) {
            rates.insert(ch.column().to_string(), 1.0 / dt);
        }
    }
    let report = Report {
        scenario: exp.name.clone(),
        data: DataSummary {
            channels: data
                .channels()
                .iter()
                .map(|c| c.column().to_string())
                .collect(),
            ignored: data.ignored.clone(),
            samples: ctx.obs.len(),
            train_samples: ctx.count(Some(true)),
            heldout_samples: ctx.count(Some(false)),
            blocks: options.blocks,
            start_s: start,
            end_s: end,
            rates_hz: rates,
        },
        alignment: Alignment {
            offset_s: base_eval.offset_s,
            offset_after_s: final_eval.offset_s,
            offset_after_std_s: selected.last().map(|s| s.offset_std_s).unwrap_or(f64::NAN),
            robust_offset_s: aligned.robust_offset_s,
            robust_offset_std_s: aligned.robust_offset_std_s,
            window_s: aligned.window_s,
            max_offset_s: options.max_offset_s,
            noise: ctx
                .obs
                .channels
                .iter()
                .zip(&ctx.sigma)
                .map(|(c, s)| ChannelNoise {
                    channel: c.column().into(),
                    sigma: *s,
                    sigma_display: s * c.display_unit().1,
                    unit: c.display_unit().0.into(),
                })
                .collect(),
        },
        verdict,
        ranking,
        heldout,
        localization,
        fitted_effects: if named { final_configs } else { Vec::new() },
        runtime: Runtime {
            wall_s: 0.0,
            simulations: ctx.simulations.load(Ordering::Relaxed),
            threads,
        },
        notes,
    };
    Ok(Diagnosis { report, traces })
}
