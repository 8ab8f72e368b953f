//! The report's ranking: every fitted candidate with its scores, then the screened ones
//! with their linearized estimates, then those not applicable to the scenario.

use std::collections::BTreeMap;

use super::scoring::{params_of, Scored};
use crate::bootstrap::Bootstrap;
use crate::report::RankedEffect;
use crate::screen::Screened;
use ipmc_model::effects::EffectKind;

/// What the ranking is made from.
pub(super) struct RankingInputs<'a> {
    pub scored: &'a [Scored],
    pub boot: &'a Bootstrap,
    pub screened: &'a [Screened],
    pub skipped: &'a [(EffectKind, String)],
    /// The verdict's effects.
    pub effects: &'a [String],
    /// Indices into `scored` flagged confusable with the selection.
    pub confusable: &'a [usize],
    /// Whether the verdict names effects.
    pub named: bool,
    /// Held-out gap of the scenario, noise units.
    pub gap_before: f64,
    /// Held-out observations.
    pub n_held: f64,
    /// Held-out and training sums of squares of the scenario (noise units).
    pub base_held: f64,
    pub base_train: f64,
    /// Training observations.
    pub n_train: f64,
}

/// The ranking: fitted, then screened, then not applicable.
pub(super) fn ranking(inputs: &RankingInputs<'_>) -> Vec<RankedEffect> {
    let RankingInputs {
        scored,
        boot,
        screened,
        skipped,
        effects,
        confusable,
        named,
        gap_before,
        n_held,
        base_held,
        base_train,
        n_train,
    } = *inputs;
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
    for s in screened {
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
                let n = n_train;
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
    for (k, why) in skipped {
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

    ranking
}
