//! The possible second effect: when the named single already leaves only noise on the
//! held-out blocks, a pair that extends it may still fit better without the evidence to
//! be named (its BIC gain below the threshold, or its held-out improvement within the
//! block bootstrap's spread). Two overlapping effects are often explained to within the
//! noise bound by the larger one alone; the verdict then says "A, possibly also B" instead
//! of dropping B silently.
//!
//! The rule: among the jointly fitted pairs of the pair search (`pairs`) that contain the
//! named single (or a member of its confusable group) and add an effect outside that
//! group, the one with the lowest held-out sum of squares is the possible second when its
//! held-out improvement over the single is positive, its one-sided bootstrap p-value of
//! no improvement is below [`DiagnoseOptions::possible_p`] (the improvement is not ruled
//! out by the bootstrap's spread) and its BIC gain over the single (with the parameters
//! it adds) is above [`DiagnoseOptions::possible_bic`]. It never changes the verdict's
//! `effect`, `effects` or `confusable_with`.
//!
//! [`DiagnoseOptions::possible_p`]: crate::DiagnoseOptions::possible_p
//! [`DiagnoseOptions::possible_bic`]: crate::DiagnoseOptions::possible_bic

use std::collections::BTreeMap;

use crate::refine::Fitted;
use crate::report::PossibleSecond;
use crate::DiagnoseOptions;

/// A jointly fitted pair of the pair search, with its evidence against the single it
/// would extend.
#[derive(Debug, Clone)]
pub(super) struct PairEvidence {
    /// The two effects at their jointly fitted values.
    pub fitted: Fitted,
    /// Held-out sum of squares, noise units.
    pub heldout_ssr: f64,
    /// BIC gain over the single (its added parameters counted).
    pub delta_bic: f64,
    /// One-sided block-bootstrap p-value that the pair does not improve on the single.
    pub p_no_improvement: f64,
}

/// The possible second effect of a verdict that names `group[0]` (with the confusable
/// `group[1..]`), whose fitted single has the held-out sum of squares `single_heldout_ssr`,
/// from the pair search's `pairs`; `n_held` held-out values.
pub(super) fn possible_second(
    options: &DiagnoseOptions,
    group: &[String],
    single_heldout_ssr: f64,
    pairs: &[PairEvidence],
    n_held: f64,
) -> Option<PossibleSecond> {
    let mut best: Option<(&PairEvidence, usize)> = None;
    for p in pairs {
        let names: Vec<&str> = p.fitted.configs.iter().map(|c| c.name()).collect();
        if names.len() != 2 {
            continue;
        }
        let in_group = |n: &str| group.iter().any(|g| g == n);
        // One member from the named group, the other outside it.
        let added = match (in_group(names[0]), in_group(names[1])) {
            (true, false) => 1,
            (false, true) => 0,
            _ => continue,
        };
        let ok = p.heldout_ssr < single_heldout_ssr
            && p.p_no_improvement < options.possible_p
            && p.delta_bic > options.possible_bic;
        if ok && best.is_none_or(|(b, _)| p.heldout_ssr < b.heldout_ssr) {
            best = Some((p, added));
        }
    }
    let (p, added) = best?;
    let config = &p.fitted.configs[added];
    let params: BTreeMap<String, f64> = p
        .fitted
        .params
        .iter()
        .filter(|(ci, _)| *ci == added)
        .map(|(_, q)| (q.field.to_string(), config.get(q.field).unwrap_or(f64::NAN)))
        .collect();
    Some(PossibleSecond {
        effect: config.name().to_string(),
        with: p.fitted.configs[1 - added].name().to_string(),
        params,
        heldout_gap_single: (single_heldout_ssr / n_held).sqrt(),
        heldout_gap_pair: (p.heldout_ssr / n_held).sqrt(),
        delta_bic: p.delta_bic,
        p_value: p.p_no_improvement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::context::Evaluated;
    use ipmc_model::effects::EffectKind;

    /// A joint fit of `kinds` (first one named) at `factor`s, as the pair search returns it.
    fn pair(kinds: [EffectKind; 2], heldout_ssr: f64, delta_bic: f64, p: f64) -> PairEvidence {
        let configs: Vec<_> = kinds.iter().map(|k| k.default_config()).collect();
        let params = kinds
            .iter()
            .enumerate()
            .flat_map(|(i, k)| k.fit_parameters().into_iter().map(move |q| (i, q)))
            .collect();
        PairEvidence {
            fitted: Fitted {
                configs,
                params,
                eval: Evaluated {
                    offset_s: 0.0,
                    raw: Vec::new(),
                },
                std_errors: BTreeMap::new(),
                offset_std_s: f64::NAN,
                notes: Vec::new(),
            },
            heldout_ssr,
            delta_bic,
            p_no_improvement: p,
        }
    }

    fn group(names: &[EffectKind]) -> Vec<String> {
        names.iter().map(|k| k.name().to_string()).collect()
    }

    /// The shape of the reporting run's pair misses (a pair named as its larger member
    /// alone, `fin_stiffness_scale` for `fin_stiffness_scale + pwm_drive`; here with
    /// `current_limit`, which has a fitted parameter, as the second member): the single
    /// leaves only noise, the pair with the second member improves the held-out gap
    /// without the evidence to be named. The
    /// verdict says "possibly also" the second member, with its fitted value; the
    /// look-alike pair that improves less is not the one reported.
    #[test]
    fn pair_within_evidence_of_the_named_single_is_its_possible_second() {
        let options = DiagnoseOptions::default();
        let (fs, second, tether) = (
            EffectKind::FinStiffnessScale,
            EffectKind::CurrentLimit,
            EffectKind::TetherDrag,
        );
        let pairs = vec![
            pair(
                [fs, tether],
                410.0,
                options.possible_bic + 1.0,
                0.5 * options.possible_p,
            ),
            pair(
                [second, fs],
                395.0,
                options.possible_bic + 2.0,
                0.5 * options.possible_p,
            ),
        ];
        let p = possible_second(&options, &group(&[fs]), 420.0, &pairs, 400.0)
            .expect("a possible second");
        assert_eq!(p.effect, second.name());
        assert_eq!(p.with, fs.name());
        assert!(!p.params.is_empty(), "{p:?}");
        assert!((p.heldout_gap_single - (420.0_f64 / 400.0).sqrt()).abs() < 1e-12);
        assert!(p.heldout_gap_pair < p.heldout_gap_single);
    }

    /// A clean single: the pairs that extend it fit worse on the held-out blocks, or
    /// improve by chance only (bootstrap p above the threshold), or do not pay for their
    /// parameters: no possible second.
    #[test]
    fn a_clean_single_gets_no_possible_second() {
        let options = DiagnoseOptions::default();
        let (yaw, wall, mg) = (
            EffectKind::YawDamping,
            EffectKind::WallEffect,
            EffectKind::MomentGain,
        );
        let g = group(&[yaw]);
        let worse = [pair([yaw, wall], 405.0, 3.0, 0.01)];
        assert!(possible_second(&options, &g, 400.0, &worse, 400.0).is_none());
        let chance = [pair(
            [yaw, wall],
            399.0,
            3.0,
            0.5 * (options.possible_p + 0.5) + 0.01,
        )];
        assert!(possible_second(&options, &g, 400.0, &chance, 400.0).is_none());
        let costly = [pair([yaw, wall], 399.0, options.possible_bic - 1.0, 0.01)];
        assert!(possible_second(&options, &g, 400.0, &costly, 400.0).is_none());
        // A pair of two other effects, or of the single and its own look-alike, is no
        // extension of the named group.
        let g2 = group(&[yaw, mg]);
        let other = [
            pair([wall, EffectKind::TetherDrag], 300.0, 40.0, 0.01),
            pair([yaw, mg], 300.0, 40.0, 0.01),
        ];
        assert!(possible_second(&options, &g2, 400.0, &other, 400.0).is_none());
        assert!(possible_second(&options, &g, 400.0, &[], 400.0).is_none());
    }
}
