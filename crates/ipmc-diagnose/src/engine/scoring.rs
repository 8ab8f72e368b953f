//! How fitted candidates are scored and compared: the noise bound above the model-form
//! floor, BIC with the effective sample size on the training blocks, the held-out sums of
//! squares and their moving-block bootstrap (`bootstrap`), and when two fits are
//! confusable.

use std::collections::BTreeMap;

use crate::bootstrap::{bootstrap, Bootstrap};
use crate::context::Context;
use crate::refine::Fitted;
use crate::DiagnoseOptions;

/// The excess held-out gap (mean squared, noise units, minus one) that counts as noise:
/// the statistical bound of `align::noise_bound` above the model-form floor
/// ([`DiagnoseOptions::floor_gap`], what the calibrated scenario leaves on a record
/// without change).
pub(super) fn bound(options: &DiagnoseOptions, n_eff: f64, n_sigma: f64) -> f64 {
    crate::align::noise_bound(n_eff, n_sigma)
        + (options.floor_gap * options.floor_gap - 1.0).max(0.0)
}

/// Whether a candidate whose held-out sum of squares exceeds the best's by `diff` (noise
/// units) is as good an explanation: within the fixed margin (scaled to the effective
/// sample size `f_eff`), or within `confusable_z` bootstrap standard deviations `sd` of
/// the paired difference (how much the comparison moves when the record's blocks are
/// resampled). The margin alone misjudged look-alikes on long, noisy records, where a
/// difference of several noise units is still a coin toss.
pub(super) fn within_evidence(options: &DiagnoseOptions, diff: f64, f_eff: f64, sd: f64) -> bool {
    diff * f_eff < options.confusable_margin || (sd.is_finite() && diff < options.confusable_z * sd)
}

/// Scores of one fitted candidate.
#[derive(Debug, Clone)]
pub(super) struct Scored {
    pub fitted: Fitted,
    /// Training sum of squares, noise units.
    pub train_ssr: f64,
    /// Held-out sum of squares, noise units.
    pub heldout_ssr: f64,
    /// BIC improvement over the reference, with the effective sample size.
    pub delta_bic: f64,
}

pub(super) fn score(
    ctx: &Context<'_>,
    f: Fitted,
    reference_train_ssr: f64,
    k_new: usize,
) -> Scored {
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

pub(super) fn run_bootstrap(ctx: &Context<'_>, reference: &[f64], cands: &[&[f64]]) -> Bootstrap {
    let mut sums = vec![block_sums(ctx, reference)];
    sums.extend(cands.iter().map(|r| block_sums(ctx, r)));
    bootstrap(&sums, ctx.options.bootstrap, ctx.options.seed)
}

pub(super) fn params_of(f: &Fitted, index: usize) -> BTreeMap<String, f64> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The tuning run's failure (c): an explanation that removed 97 % of a large gap but
    /// left 5.8x the noise was named. The bound does not depend on how much was removed:
    /// what is left must be noise.
    #[test]
    fn an_explanation_leaving_a_significant_rest_is_no_name() {
        let options = DiagnoseOptions::default();
        let (n_eff, n) = (400.0, 1500.0);
        let left = 5.8_f64 * 5.8 - 1.0;
        assert!(left > bound(&options, n_eff, n));
        // Within the noise: a gap of 1.05x on the same record.
        assert!(1.05_f64 * 1.05 - 1.0 < bound(&options, n_eff, n));
    }

    /// With `--baseline` the bound sits above what the calibrated scenario leaves on the
    /// baseline (the model-form floor): a 1.3x gap is noise above a 1.3x floor, not above
    /// the statistical bound alone.
    #[test]
    fn the_model_form_floor_raises_the_bound_by_its_excess() {
        let (n_eff, n) = (400.0, 1500.0);
        let plain = DiagnoseOptions::default();
        let floored = DiagnoseOptions {
            floor_gap: 1.3,
            ..DiagnoseOptions::default()
        };
        let gap = 1.3_f64 * 1.3 - 1.0;
        assert!(gap > bound(&plain, n_eff, n));
        assert!(gap < bound(&floored, n_eff, n));
        let d = bound(&floored, n_eff, n) - bound(&plain, n_eff, n);
        assert!((d - (1.69 - 1.0)).abs() < 1e-12);
        // A floor below the noise changes nothing.
        let below = DiagnoseOptions {
            floor_gap: 1.0,
            ..DiagnoseOptions::default()
        };
        assert_eq!(bound(&below, n_eff, n), bound(&plain, n_eff, n));
    }

    /// Failure (e) of the issue: two look-alikes that "lost by a hair" were not flagged.
    /// A difference of 20 noise units is beyond the fixed margin but within two bootstrap
    /// standard deviations of 15: confusable. With a tight spread (3) it is not.
    #[test]
    fn a_difference_within_the_bootstrap_spread_is_confusable() {
        let options = DiagnoseOptions::default();
        assert!(!within_evidence(&options, 20.0, 1.0, f64::NAN));
        assert!(within_evidence(&options, 20.0, 1.0, 15.0));
        assert!(!within_evidence(&options, 20.0, 1.0, 3.0));
        // The margin alone still flags near-ties whatever the spread.
        assert!(within_evidence(&options, 5.0, 1.0, 0.1));
    }
}
