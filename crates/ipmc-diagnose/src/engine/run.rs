//! One diagnosis, stage by stage, on prepared simulations: align; screen; fit the most
//! promising candidates in full (batches, widening while the gap stays unexplained);
//! re-estimate the noise; select (the first significant candidate, confusable ones from
//! the bootstrap); add a second effect jointly while a significant gap remains; check the
//! selection with a tight run; the verdict; localize; assemble the report.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::batch::{next_batch, Batch};
use super::frame_check::{check_frame, Selection};
use super::pairs::{choose_pair, names, PairInputs};
use super::possible::possible_second;
use super::prepare::base_config;
use super::ranking::{ranking, RankingInputs};
use super::scoring::*;
use super::second::{add_effects, GreedyInputs};
use super::traces::channel_views;
use super::{Prepared, Progress};
use crate::align::{align, channel_sigma};
use crate::context::{Context, Evaluated};
use crate::experiment::Experiment;
use crate::localize::{localize, summarize};
use crate::measure::MeasuredData;
use crate::onset::period_caution;
use crate::refine::{refine, FitSpec, Fitted};
use crate::report::{Alignment, DataSummary, Diagnosis, Report, Runtime, Verdict};
use crate::screen::screen;
use crate::{DiagnoseError, DiagnoseOptions};
use ipmc_model::effects::{EffectConfig, EffectKind};

pub(super) fn run(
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
        > bound(
            options,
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
            let bound = bound(options, f_eff * n_held, ctx.obs.len() as f64);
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
                .map(|&k| (k, 2.5 * b.heldout_ssr + 3.0 * options.confusable_margin)),
            _ => None,
        };
        let batch = next_batch(&Batch {
            screened: &screened,
            fitted: &fitted_kinds,
            n_fitted: scored.len(),
            limit,
            kin_limit,
            options,
        });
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
            let diff = scored[i].heldout_ssr - scored[b].heldout_ssr;
            if i != b
                && within_evidence(options, diff, f_eff, boot.sd_between(i + 1, b + 1))
                && scored[i].heldout_ssr < base_held
            {
                confusable.push(i);
            }
        }
        selected.push(scored[b].fitted.clone());
    }

    // Greedy: a second (third, ...) effect while a significant gap remains.
    let greedy = add_effects(
        &GreedyInputs {
            ctx: &ctx,
            scored: &scored,
            confusable: &confusable,
            screened: &screened,
            best_index,
            base_eval: &base_eval,
            base_train,
            base_held,
            n_held,
        },
        &mut selected,
        &mut notes,
    )?;
    let mut second_confusable = greedy.confusable;

    // Joint pair search among the leading singles and the greedy's proposals (`pairs`):
    // the chosen pair takes the greedy's second place unless the greedy chose the same two.
    let pair_evidence = match best_index {
        Some(b) => choose_pair(
            &PairInputs {
                ctx: &ctx,
                scored: &scored,
                best: b,
                base_eval: &base_eval,
                proposals: &greedy.first_step,
            },
            &mut selected,
            &mut second_confusable,
            &mut notes,
        )?,
        None => Vec::new(),
    };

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
    let caution = period_caution(
        final_eval.offset_s,
        aligned.robust_offset_s,
        aligned.onset_margin,
        1.0 / f,
    );
    let period_uncertain = caution.is_some();
    notes.extend(caution);

    // Verdict.
    let f_eff0 = ctx.effective_fraction(&base_eval.raw, Some(false));
    let f_eff1 = ctx.effective_fraction(&final_eval.raw, Some(false));
    let n_all = ctx.obs.len() as f64;
    let excess0 = base_held / n_held - 1.0;
    let excess1 = final_held / n_held - 1.0;
    let baseline_significant = excess0 > bound(options, f_eff0 * n_held, n_all);
    let remaining_significant = excess1 > bound(options, f_eff1 * n_held, n_all);
    let explained = if excess0 > 0.0 {
        (1.0 - excess1.max(0.0) / excess0).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let gap_before = (base_held / n_held).sqrt();
    let gap_after = (final_held / n_held).sqrt();
    let selected_names: Vec<String> = final_configs.iter().map(|c| c.name().to_string()).collect();
    // A single confusable with the first effect may be the pair's second member.
    let mut confusable_names: Vec<String> = Vec::new();
    let first_confusable = confusable
        .iter()
        .flat_map(|&i| scored[i].fitted.kinds())
        .map(|k| k.name().to_string());
    for k in first_confusable.chain(second_confusable) {
        if !confusable_names.contains(&k) && !selected_names.contains(&k) {
            confusable_names.push(k);
        }
    }
    let confidence = best_index.map(|b| boot.p_best[b + 1]).unwrap_or(0.0);
    let partial = scored.first().map(|s| {
        format!(
            "{} removes {:.0} % of the excess held-out gap",
            names(&s.fitted.kinds()),
            100.0 * ((base_held - s.heldout_ssr) / (base_held - n_held).max(1e-9)).clamp(0.0, 1.0)
        )
    });
    // The record's frame against what the selection (or the scenario) leaves: a start
    // pose or a turn of the whole path no dynamics effect can make (`frame_check`).
    let selection = Selection {
        eval: &final_eval,
        names: &selected_names,
        gap_after,
        leaves_noise: !remaining_significant,
    };
    let frame = check_frame(&ctx, &base_eval, &selection, f);
    let (effect, effects, summary, partial) = if let Some(off) = &frame.off {
        ("unexplained".to_string(), vec![], off.clone(), partial)
    } else if selected.is_empty() {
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
    } else if remaining_significant {
        // A name only when what it leaves is noise: an effect that removes most of a large
        // gap but leaves a significant rest is a hint (reported as partial), since an
        // effect outside the catalog (a camera scale error, a stalling fin) is often
        // mimicked in part by a catalog effect.
        (
            "unexplained".to_string(),
            vec![],
            format!(
                "{} improves the fit but leaves {gap_after:.2}x the noise ({:.0} % of the excess gap), above the noise bound; no catalog effect explains the rest",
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
    let mut verdict = Verdict {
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
        possible_second: None,
    };
    if let (Some(b), true) = (best_index, named && effects.len() == 1) {
        let group: Vec<String> = effects.iter().chain(&confusable_names).cloned().collect();
        let p = possible_second(
            options,
            &group,
            scored[b].heldout_ssr,
            &pair_evidence,
            n_held,
        );
        verdict.set_possible_second(p);
    }

    let ranking = ranking(&RankingInputs {
        scored: &scored,
        boot: &boot,
        screened: &screened,
        skipped: &skipped,
        effects: &effects,
        confusable: &confusable,
        named,
        gap_before,
        n_held,
        base_held,
        base_train,
        n_train: ctx.count(Some(true)) as f64,
    });

    // Held-out gaps per channel, and the traces.
    let (heldout, traces) = channel_views(
        &ctx,
        (&ctx.tight_base, &base_eval),
        (&final_traj, &final_eval),
    );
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
            onset_offset_s: aligned.onset_offset_s,
            onset_margin: aligned.onset_margin,
            period_uncertain,
            window_s: aligned.window_s,
            max_offset_s: options.max_offset_s,
            noise: ctx.channel_noise(),
        },
        frame: frame.check,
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
