//! The greedy search for further effects: while a significant held-out gap remains after
//! the selection, every remaining candidate is screened again on top of it (one probe
//! run each), the leading three are fitted jointly with the selection, and the best is
//! added when it is significant (BIC and the block bootstrap); the others that fit as well
//! are returned as confusable with it.

use rayon::prelude::*;

use super::pairs::names;
use super::prepare::base_config;
use super::scoring::{bound, run_bootstrap, score, within_evidence, Scored};
use crate::context::{Context, Evaluated};
use crate::refine::{refine, FitSpec, Fitted};
use crate::screen::{probe_list, screen, Probe, Screened};
use crate::DiagnoseError;
use ipmc_model::effects::{EffectConfig, EffectKind};

/// What the greedy search starts from.
pub(super) struct GreedyInputs<'a, 'c> {
    pub ctx: &'a Context<'c>,
    /// The fitted single candidates, best held-out first.
    pub scored: &'a [Scored],
    /// Indices into `scored` confusable with the first selection.
    pub confusable: &'a [usize],
    /// The screening of every applicable candidate.
    pub screened: &'a [Screened],
    /// Index into `scored` of the first selection.
    pub best_index: Option<usize>,
    /// The scenario as given, compared with the record.
    pub base_eval: &'a Evaluated,
    /// Training and held-out sums of squares of the scenario, noise units.
    pub base_train: f64,
    pub base_held: f64,
    /// Held-out observations.
    pub n_held: f64,
}

/// What the greedy search found.
pub(super) struct Greedy {
    /// Names that fit as well as an added effect.
    pub confusable: Vec<String>,
    /// The joint fits of its first step (the selection with one more effect each): the
    /// pair search's proposals.
    pub first_step: Vec<Fitted>,
}

/// Adds effects to `selected` (which holds the first) while a significant gap remains;
/// the joint fits' notes go to `notes`.
pub(super) fn add_effects(
    inputs: &GreedyInputs<'_, '_>,
    selected: &mut Vec<Fitted>,
    notes: &mut Vec<String>,
) -> Result<Greedy, DiagnoseError> {
    let GreedyInputs {
        ctx,
        scored,
        confusable,
        screened,
        best_index,
        base_eval,
        base_train,
        base_held,
        n_held,
    } = *inputs;
    let options = ctx.options;
    let progress = ctx.progress;
    let base_of = |k: EffectKind| base_config(options, k);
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
    let mut first_step: Vec<Fitted> = Vec::new();
    while !selected.is_empty() && selected.len() < options.max_effects {
        let ctx_ref = ctx;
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
        if excess <= bound(options, f_eff * n_held, ctx.obs.len() as f64) {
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
            ctx,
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
                Ok(fit) => joint_scored.push((score(ctx, fit, current_train, s.params.len()), 0)),
                Err(e) => notes.push(format!("the joint fit with {} failed: {e}", s.kind.name())),
            }
        }
        if joint_scored.is_empty() {
            break;
        }
        joint_scored.sort_by(|a, b| a.0.heldout_ssr.total_cmp(&b.0.heldout_ssr));
        if selected.len() == 1 {
            first_step = joint_scored.iter().map(|s| s.0.fitted.clone()).collect();
        }
        let jb = run_bootstrap(
            ctx,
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
        joint_notes.push(format!(
            "joint fit {}: held-out gap {:.2} -> {:.2}, delta BIC {:.1}, p = {:.3}{}",
            names(&best_joint.fitted.kinds()),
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
        for (j, (other, _)) in joint_scored.iter().enumerate().skip(1) {
            let diff = other.heldout_ssr - best_joint.heldout_ssr;
            if within_evidence(options, diff, f_eff, jb.sd_between(j + 1, 1)) {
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
    Ok(Greedy {
        confusable: second_confusable,
        first_step,
    })
}
