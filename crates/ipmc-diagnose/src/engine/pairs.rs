//! The joint pair search: two effects are chosen together among the leading fitted
//! candidates, not one after the other.
//!
//! The greedy search (`second`) keeps the best single and adds to it; when the two true
//! effects overlap (two drive-chain losses, a drag and a stiffness), the best single is
//! often a look-alike that has absorbed part of each, and the greedy then either stops
//! (the look-alike leaves little) or adds the wrong partner. Here every pair among the
//! leading `pair_leading` fitted singles is fitted jointly from the two singles' fitted
//! values, together with the greedy's own proposals, and the choice among {best single,
//! pairs} is made with the same evidence as everywhere else in the engine: a pair replaces
//! the single only when its BIC gain over the single (effective sample size, its extra
//! parameters) exceeds the threshold, the block bootstrap of the held-out blocks says it
//! improves on the single (p below the threshold) and its held-out sum of squares is lower;
//! the best such pair wins, and the pairs within the bootstrap's spread of it
//! (`within_evidence`) are its alternatives, reported as confusable.
//!
//! A joint fit costs a few dozen simulations, so pairs are first screened without any:
//! each fitted single `i` changes the residual by `d_i = r_0 - r_i`; the pair's residual is
//! approximated by `r_0 - a d_i - b d_j` with `a, b` fitted on the training blocks (linear
//! superposition of the two fitted signatures, each rescaled, as two small effects add).
//! Only pairs whose approximation beats the best single on the held-out blocks, by more
//! than the confusability margin, are fitted in full.

use rayon::prelude::*;

use super::possible::PairEvidence;
use super::scoring::{bound, run_bootstrap, score, within_evidence, Scored};
use crate::context::{Context, Evaluated};
use crate::refine::{refine, FitSpec, Fitted};
use crate::DiagnoseError;
use ipmc_model::effects::EffectKind;

/// What the pair search starts from.
pub(super) struct PairInputs<'a, 'c> {
    pub ctx: &'a Context<'c>,
    /// The fitted single candidates, best held-out first.
    pub scored: &'a [Scored],
    /// Index into `scored` of the selected single.
    pub best: usize,
    /// The scenario as given, compared with the record.
    pub base_eval: &'a Evaluated,
    /// Joint fits of two effects already made (the greedy's proposals).
    pub proposals: &'a [Fitted],
}

/// The pair the search chose over the single.
#[derive(Debug, Clone)]
pub(super) struct PairChoice {
    /// The two effects at their jointly fitted values (the better single first).
    pub fitted: Fitted,
    /// Names in pairs that fit as well (held-out difference within the evidence).
    pub alternatives: Vec<String>,
}

/// A pair of leading singles whose linear approximation beats the best single: indices
/// into `scored` (better single first) and the approximation's held-out sum of squares.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PairProposal {
    pub first: usize,
    pub second: usize,
    pub heldout_ssr: f64,
}

/// The pairs among the leading singles worth a joint fit (see the module docs), best
/// approximation first. `r0` and `singles` are residuals in noise units, `train` marks
/// the training observations, `best` indexes the selected single in `singles`, `margin`
/// is the held-out improvement (noise units) the approximation must bring over it.
pub(super) fn linear_proposals(
    r0: &[f64],
    singles: &[&[f64]],
    train: &[bool],
    best: usize,
    margin: f64,
) -> Vec<PairProposal> {
    let held_ssr = |r: &dyn Fn(usize) -> f64| -> (f64, f64) {
        let (mut t, mut h) = (0.0, 0.0);
        for (i, &tr) in train.iter().enumerate() {
            let e = r(i);
            if tr {
                t += e * e;
            } else {
                h += e * e;
            }
        }
        (t, h)
    };
    let best_held = held_ssr(&|i| singles[best][i]).1;
    let mut out = Vec::new();
    for a in 0..singles.len() {
        for b in a + 1..singles.len() {
            let d = |k: usize, i: usize| r0[i] - singles[k][i];
            let (mut gaa, mut gab, mut gbb, mut ha, mut hb) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (i, &tr) in train.iter().enumerate() {
                if !tr {
                    continue;
                }
                let (da, db) = (d(a, i), d(b, i));
                gaa += da * da;
                gab += da * db;
                gbb += db * db;
                ha += da * r0[i];
                hb += db * r0[i];
            }
            let det = gaa * gbb - gab * gab;
            // Two signatures that are the same up to a scale add nothing to each other.
            if det.is_nan() || det <= 1e-9 * gaa * gbb {
                continue;
            }
            let ca = (gbb * ha - gab * hb) / det;
            let cb = (gaa * hb - gab * ha) / det;
            let (_, h) = held_ssr(&|i| r0[i] - ca * d(a, i) - cb * d(b, i));
            if h < best_held - margin {
                out.push(PairProposal {
                    first: a,
                    second: b,
                    heldout_ssr: h,
                });
            }
        }
    }
    out.sort_by(|x, y| x.heldout_ssr.total_cmp(&y.heldout_ssr));
    out
}

/// After the greedy search: when the selected single leaves a significant gap (or always,
/// with `pairs_when_explained`), the jointly fitted pair that beats it takes the second
/// place in `selected` (unless the greedy already chose the same two, whose confusable
/// names then stay), and the pairs that fit as well add their names to `confusable`; the
/// fits' notes go to `notes`. Returns every jointly fitted pair with its evidence against
/// the single (for the possible second effect, `possible`).
pub(super) fn choose_pair(
    inputs: &PairInputs<'_, '_>,
    selected: &mut Vec<Fitted>,
    confusable: &mut Vec<String>,
    notes: &mut Vec<String>,
) -> Result<Vec<PairEvidence>, DiagnoseError> {
    let ctx = inputs.ctx;
    let single = &inputs.scored[inputs.best];
    let n_held = ctx.count(Some(false)) as f64;
    let f_eff = ctx.effective_fraction(&single.fitted.eval.raw, Some(false));
    let single_explains = single.heldout_ssr / n_held - 1.0
        <= bound(ctx.options, f_eff * n_held, ctx.obs.len() as f64);
    if single_explains && !ctx.options.pairs_when_explained {
        return Ok(Vec::new());
    }
    let (choice, evidence) = search_pairs(inputs, single_explains, notes)?;
    let Some(choice) = choice else {
        return Ok(evidence);
    };
    let greedy_same = selected
        .get(1)
        .is_some_and(|g| sorted_kinds(g) == sorted_kinds(&choice.fitted));
    if !greedy_same {
        selected.truncate(1);
        selected.push(choice.fitted);
        confusable.clear();
    }
    for a in choice.alternatives {
        if !confusable.contains(&a) {
            confusable.push(a);
        }
    }
    Ok(evidence)
}

/// The search itself (see the module docs); `single_explains`: the selected single
/// already leaves only noise on the held-out blocks. Returns the choice and every joint
/// fit's evidence against the single.
fn search_pairs(
    inputs: &PairInputs<'_, '_>,
    single_explains: bool,
    notes: &mut Vec<String>,
) -> Result<(Option<PairChoice>, Vec<PairEvidence>), DiagnoseError> {
    let PairInputs {
        ctx,
        scored,
        best,
        base_eval,
        proposals,
    } = *inputs;
    let options = ctx.options;
    if options.max_effects < 2 || options.pair_leading < 2 {
        return Ok((None, Vec::new()));
    }
    let single = &scored[best];
    let base_held = ctx.ssr(&base_eval.raw, Some(false));
    // The leading fitted singles that improve on the scenario (the selected one first).
    let mut leading: Vec<usize> = vec![best];
    leading.extend(
        (0..scored.len())
            .filter(|&i| {
                i != best
                    && scored[i].delta_bic.is_finite()
                    && scored[i].heldout_ssr < base_held
                    && scored[i].fitted.configs.len() == 1
            })
            .take(options.pair_leading - 1),
    );
    let normalized = |raw: &[f64]| -> Vec<f64> {
        raw.iter()
            .enumerate()
            .map(|(i, r)| r / ctx.sigma[ctx.obs.ch[i]])
            .collect()
    };
    let r0 = normalized(&base_eval.raw);
    let rs: Vec<Vec<f64>> = leading
        .iter()
        .map(|&i| normalized(&scored[i].fitted.eval.raw))
        .collect();
    let views: Vec<&[f64]> = rs.iter().map(Vec::as_slice).collect();
    let f_eff = ctx.effective_fraction(&single.fitted.eval.raw, Some(false));
    // On a record the single already explains, a pair must first look clearly better
    // (the margin of confusability, in effective samples); on a gap left, any promising
    // pair is tried.
    let margin = if single_explains {
        options.confusable_margin / f_eff.max(1e-3)
    } else {
        0.0
    };
    let all = linear_proposals(&r0, &views, &ctx.obs.train, 0, f64::NEG_INFINITY);
    let best_held_n: f64 = views[0]
        .iter()
        .zip(&ctx.obs.train)
        .filter(|(_, &t)| !t)
        .map(|(r, _)| r * r)
        .sum();
    let n_held = ctx.count(Some(false)) as f64;
    // Why a pair is fitted or not, for the tuning (which shape of pair the search misses).
    notes.push(format!(
        "pair search: single {} ({}), leading {}; linearized pairs (held-out gap, the single's {:.2}): {}; margin {:.1}",
        names(&single.fitted.kinds()),
        if single_explains { "within the noise bound" } else { "gap left" },
        leading
            .iter()
            .map(|&i| names(&scored[i].fitted.kinds()))
            .collect::<Vec<_>>()
            .join(", "),
        (best_held_n / n_held).sqrt(),
        all.iter()
            .take(4)
            .map(|p| format!(
                "{} + {} {:.2}",
                names(&scored[leading[p.first]].fitted.kinds()),
                names(&scored[leading[p.second]].fitted.kinds()),
                (p.heldout_ssr / n_held).sqrt()
            ))
            .collect::<Vec<_>>()
            .join(", "),
        margin
    ));
    let proposed: Vec<PairProposal> = all
        .into_iter()
        .filter(|p| p.heldout_ssr < best_held_n - margin)
        .collect();
    let proposal_kinds: Vec<Vec<EffectKind>> = proposals.iter().map(sorted_kinds).collect();
    let specs: Vec<FitSpec> = proposed
        .iter()
        .map(|p| {
            let (a, b) = (&scored[leading[p.first]], &scored[leading[p.second]]);
            let mut configs = a.fitted.configs.clone();
            configs.extend(b.fitted.configs.iter().cloned());
            let mut params = a.fitted.params.clone();
            params.extend(b.fitted.params.iter().map(|(_, q)| (1usize, *q)));
            FitSpec { configs, params }
        })
        .filter(|s| {
            let mut k: Vec<EffectKind> = s.configs.iter().map(|c| c.kind()).collect();
            k.sort();
            !proposal_kinds.contains(&k)
        })
        .collect();
    if specs.is_empty() && proposals.is_empty() {
        return Ok((None, Vec::new()));
    }
    ctx.progress.stage("pairs", specs.len() * 12);
    let fits: Vec<Result<Fitted, DiagnoseError>> =
        specs.par_iter().map(|s| refine(ctx, s)).collect();
    let mut pairs: Vec<Scored> = Vec::new();
    for (s, r) in specs.iter().zip(fits) {
        match r {
            Ok(f) => pairs.push(pair_score(ctx, f, single)),
            Err(e) => notes.push(format!(
                "the joint fit of {} failed: {e}",
                names(&s.configs.iter().map(|c| c.kind()).collect::<Vec<_>>())
            )),
        }
    }
    pairs.extend(proposals.iter().map(|f| pair_score(ctx, f.clone(), single)));
    if pairs.is_empty() {
        return Ok((None, Vec::new()));
    }
    pairs.sort_by(|a, b| a.heldout_ssr.total_cmp(&b.heldout_ssr));
    let boot = run_bootstrap(
        ctx,
        &single.fitted.eval.raw,
        &pairs
            .iter()
            .map(|s| s.fitted.eval.raw.as_slice())
            .collect::<Vec<_>>(),
    );
    let significant = |j: usize| {
        pairs[j].delta_bic > options.bic_threshold
            && boot.p_no_improvement[j + 1] < options.p_threshold
            && pairs[j].heldout_ssr < single.heldout_ssr
    };
    for (j, p) in pairs.iter().enumerate() {
        notes.push(format!(
            "pair {}: held-out gap {:.2} -> {:.2} against the single {}, delta BIC {:.1}, p = {:.3}{}",
            names(&p.fitted.kinds()),
            (single.heldout_ssr / n_held).sqrt(),
            (p.heldout_ssr / n_held).sqrt(),
            names(&single.fitted.kinds()),
            p.delta_bic,
            boot.p_no_improvement[j + 1],
            if significant(j) { "" } else { " (not significant)" }
        ));
    }
    let evidence: Vec<PairEvidence> = pairs
        .iter()
        .enumerate()
        .map(|(j, p)| PairEvidence {
            fitted: p.fitted.clone(),
            heldout_ssr: p.heldout_ssr,
            delta_bic: p.delta_bic,
            p_no_improvement: boot.p_no_improvement[j + 1],
        })
        .collect();
    let Some(w) = (0..pairs.len()).find(|&j| significant(j)) else {
        return Ok((None, evidence));
    };
    let winner = &pairs[w];
    let f_eff = ctx.effective_fraction(&winner.fitted.eval.raw, Some(false));
    let winner_kinds = winner.fitted.kinds();
    let mut alternatives: Vec<String> = Vec::new();
    for (j, other) in pairs.iter().enumerate() {
        let diff = other.heldout_ssr - winner.heldout_ssr;
        if j != w && within_evidence(options, diff, f_eff, boot.sd_between(j + 1, w + 1)) {
            for k in other.fitted.kinds() {
                if !winner_kinds.contains(&k) && !alternatives.iter().any(|a| a == k.name()) {
                    alternatives.push(k.name().to_string());
                }
            }
        }
    }
    // The member whose single fits better first: it is `verdict.effect`.
    let mut fitted = winner.fitted.clone();
    let single_rank = |k: EffectKind| {
        scored
            .iter()
            .position(|s| s.fitted.kinds() == [k])
            .unwrap_or(usize::MAX)
    };
    if fitted.configs.len() == 2 && single_rank(winner_kinds[1]) < single_rank(winner_kinds[0]) {
        fitted.configs.swap(0, 1);
        for (ci, _) in fitted.params.iter_mut() {
            *ci = 1 - *ci;
        }
    }
    Ok((
        Some(PairChoice {
            fitted,
            alternatives,
        }),
        evidence,
    ))
}

/// A pair's scores against the single it would replace (the BIC counts the parameters it
/// adds to the single's).
fn pair_score(ctx: &Context<'_>, f: Fitted, single: &Scored) -> Scored {
    let extra = f.k() as isize - single.fitted.k() as isize;
    let mut s = score(ctx, f, single.train_ssr, 0);
    let n_train = ctx.count(Some(true)) as f64;
    let n_eff = (ctx.effective_fraction(&s.fitted.eval.raw, Some(true)) * n_train).max(2.0);
    s.delta_bic -= extra as f64 * n_eff.ln();
    s
}

fn sorted_kinds(f: &Fitted) -> Vec<EffectKind> {
    let mut k = f.kinds();
    k.sort();
    k
}

/// `a + b`, as verdicts and notes write a set of effects.
pub(super) fn names(kinds: &[EffectKind]) -> String {
    kinds
        .iter()
        .map(|k| k.name())
        .collect::<Vec<_>>()
        .join(" + ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two effects with independent signatures: the scenario's residual is their sum plus
    /// noise-free zeros; each fitted single removes its own share (and a little of the
    /// other's). The approximation of the pair removes both and is proposed; a third
    /// single that is a copy of the first adds nothing and is never paired with it.
    #[test]
    fn the_linear_approximation_proposes_the_pair_that_removes_both_shares() {
        let n = 200;
        let sa: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let sb: Vec<f64> = (0..n).map(|i| (i as f64 * 0.05).cos()).collect();
        let r0: Vec<f64> = (0..n).map(|i| 3.0 * sa[i] + 2.0 * sb[i]).collect();
        let train: Vec<bool> = (0..n).map(|i| (i / 20) % 2 == 0).collect();
        // Single A: removes A's share; single B: removes B's share; C: A again, scaled.
        let ra: Vec<f64> = (0..n).map(|i| r0[i] - 3.0 * sa[i]).collect();
        let rb: Vec<f64> = (0..n).map(|i| r0[i] - 2.0 * sb[i]).collect();
        let rc: Vec<f64> = (0..n).map(|i| r0[i] - 2.5 * sa[i]).collect();
        let singles: Vec<&[f64]> = vec![&ra, &rb, &rc];
        let p = linear_proposals(&r0, &singles, &train, 0, 1.0);
        assert_eq!(p[0].first, 0);
        assert_eq!(p[0].second, 1);
        assert!(p[0].heldout_ssr < 1e-9, "{p:?}");
        assert!(!p.iter().any(|q| q.first == 0 && q.second == 2), "{p:?}");
        // B with C is the same pair as B with A.
        assert!(p.iter().any(|q| q.first == 1 && q.second == 2), "{p:?}");
        // With a margin larger than what the pair brings over A, nothing is proposed.
        let best_held: f64 = (0..n).filter(|&i| !train[i]).map(|i| ra[i] * ra[i]).sum();
        assert!(linear_proposals(&r0, &singles, &train, 0, best_held + 1.0).is_empty());
    }
}
