//! The randomized validation's measures, per family, against the targets of issue 10:
//! top-1, truth named or in the flagged confusable group, wrong name without a flag, the
//! weakest strengths separately, effects named on records without one, `unexplained`
//! for out-of-catalog disturbances, pairs, the clock offset within 0.1 s and the shrink
//! against the true effect's. Nothing here is tuned: it counts.

use std::collections::BTreeMap;

use super::randomized::{Family, RandomResult};
use super::Truth;

/// `k` of `n`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Count {
    /// Successes.
    pub k: usize,
    /// Trials.
    pub n: usize,
}

impl Count {
    /// Counts `pred` over `items`.
    pub fn of<T>(items: &[&T], pred: impl Fn(&T) -> bool) -> Self {
        Self {
            k: items.iter().filter(|x| pred(x)).count(),
            n: items.len(),
        }
    }

    /// The rate in percent (NaN when empty).
    pub fn pct(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            100.0 * self.k as f64 / self.n as f64
        }
    }
}

/// Whether a verdict names a catalog effect.
fn names_effect(r: &RandomResult) -> bool {
    !matches!(r.result.verdict.as_str(), "none" | "unexplained" | "error")
}

/// A wrong name without a flag: an effect named, the truth neither named nor flagged.
pub fn wrong_unflagged(r: &RandomResult) -> bool {
    names_effect(r) && !r.result.correct_group()
}

/// The measures of one family of single-effect records.
#[derive(Debug, Clone, Default)]
pub struct SingleMeasures {
    /// Top-1 correct.
    pub top1: Count,
    /// Truth named or in the flagged group.
    pub group: Count,
    /// Wrong name without a flag.
    pub wrong_unflagged: Count,
    /// A second effect named beside the one the record holds (the verdict names a pair on
    /// a single-effect record): whatever the first name, the second is a wrong claim.
    pub extra_named: Count,
    /// Top-1 on the weakest strengths (below 0.6 probe).
    pub weak_top1: Count,
    /// Group on the weakest strengths.
    pub weak_group: Count,
    /// Shrink within 10 points of the true effect's (over records named or grouped).
    pub shrink_within_10: Count,
    /// Mean and largest shrink error, points.
    pub shrink_error: (f64, f64),
    /// Records on which the true effect at its true value removes less than
    /// [`INVISIBLE_SHRINK_PCT`] of the held-out gap: the record carries no trace of it, and
    /// `none` is the right answer (k of all records).
    pub invisible: Count,
    /// Top-1 over the other (visible) records.
    pub visible_top1: Count,
    /// Truth named or in the flagged group over the visible records.
    pub visible_group: Count,
}

/// Below this shrink (%) of the held-out gap, the true effect is not visible in a record.
/// Fixed before any record was drawn: 5 % of the gap is a tenth of the smallest change
/// the noise bound of a 30 s record lets through.
pub const INVISIBLE_SHRINK_PCT: f64 = 5.0;

/// The truth leaves no trace in the record.
pub fn invisible(r: &RandomResult) -> bool {
    r.result.true_shrink_pct.is_finite() && r.result.true_shrink_pct < INVISIBLE_SHRINK_PCT
}

fn single_measures(rs: &[&RandomResult]) -> SingleMeasures {
    let weak: Vec<&RandomResult> = rs
        .iter()
        .copied()
        .filter(|r| {
            r.random
                .multiples
                .first()
                .map(|m| m.abs() < 0.6)
                .unwrap_or(false)
        })
        .collect();
    let errs: Vec<f64> = rs
        .iter()
        .filter(|r| r.result.correct_group() && r.result.true_shrink_pct.is_finite())
        .map(|r| (r.result.shrink_pct - r.result.true_shrink_pct).abs())
        .collect();
    let visible: Vec<&RandomResult> = rs.iter().copied().filter(|r| !invisible(r)).collect();
    SingleMeasures {
        invisible: Count::of(rs, invisible),
        visible_top1: Count::of(&visible, |r| r.result.correct_strict()),
        visible_group: Count::of(&visible, |r| r.result.correct_group()),
        top1: Count::of(rs, |r| r.result.correct_strict()),
        group: Count::of(rs, |r| r.result.correct_group()),
        wrong_unflagged: Count::of(rs, wrong_unflagged),
        extra_named: Count::of(rs, |r| r.result.effects.len() > 1),
        weak_top1: Count::of(&weak, |r| r.result.correct_strict()),
        weak_group: Count::of(&weak, |r| r.result.correct_group()),
        shrink_within_10: Count {
            k: errs.iter().filter(|e| **e <= 10.0).count(),
            n: errs.len(),
        },
        shrink_error: (
            errs.iter().sum::<f64>() / errs.len().max(1) as f64,
            errs.iter().cloned().fold(0.0, f64::max),
        ),
    }
}

/// Every measure of a randomized run.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Records per family.
    pub records: BTreeMap<Family, usize>,
    /// Single effects, ipmc's model.
    pub single: SingleMeasures,
    /// Single effects, mismatch world after calibration.
    pub mismatch: SingleMeasures,
    /// An effect named on records without one (both worlds).
    pub none_named: Count,
    /// Of which in the mismatch world.
    pub mismatch_none_named: Count,
    /// Out-of-catalog records called `unexplained`.
    pub unexplained: Count,
    /// Out-of-catalog records given a catalog name.
    pub withheld_named: Count,
    /// Out-of-catalog records whose frame the frame check found turned (`frame.turned`).
    pub withheld_turned: Count,
    /// Records whose truth is in the catalog or none (every other family) whose frame it
    /// found turned: the check's cost.
    pub catalog_turned: Count,
    /// Pairs: both named, or in their flagged groups.
    pub pairs_group: Count,
    /// Pairs: both named.
    pub pairs_both: Count,
    /// Pairs whose two members are both visible beside each other (k of all pairs).
    pub pairs_visible: Count,
    /// Over the pairs with both members visible: both named or in their groups.
    pub visible_pairs_group: Count,
    /// Over the pairs with a member the record does not show: what it shows is named or
    /// in the flagged group (`none` when it shows neither).
    pub hidden_pairs_found: Count,
    /// Pairs: both named, in their flagged groups, or one as the possible second effect.
    pub pairs_possible: Count,
    /// Over the pairs with both members visible: both named, in their groups, or as the
    /// possible second effect.
    pub visible_pairs_possible: Count,
    /// Pairs given a possible second effect.
    pub pairs_with_possible: Count,
    /// Single-effect records (both worlds) given a possible second effect: its cost.
    pub single_possible: Count,
    /// Records without effect (both worlds) given a possible second effect.
    pub none_possible: Count,
    /// Clock offset within 0.1 s (every record but the out-of-catalog ones).
    pub offset_within: Count,
    /// The same over the records whose camera started before the drive (rest frames).
    pub offset_within_lead: Count,
    /// The same over the records whose camera started with the drive.
    pub offset_within_no_lead: Count,
    /// Clock offset within 0.1 s on the records without the drive-period caution
    /// (`alignment.period_uncertain`).
    pub offset_within_uncautioned: Count,
    /// The same on the records with it.
    pub offset_within_cautioned: Count,
    /// Diagnoses that failed with an error.
    pub errors: Count,
    /// Mean wall time per record, s.
    pub mean_wall_s: f64,
    /// Confusion counts per family: (truth, verdict) -> records.
    pub confusion: BTreeMap<Family, BTreeMap<(String, String), usize>>,
}

/// The row name of a record in a confusion matrix.
pub fn truth_row(r: &RandomResult) -> String {
    match &r.result.case.truth {
        Truth::Effects(e) => e
            .iter()
            .map(|c| c.name().to_string())
            .collect::<Vec<_>>()
            .join(" + "),
        Truth::None => "none".into(),
        Truth::Withheld(w) => w.name().to_string(),
    }
}

/// Computes the measures of `results`.
pub fn summarize(results: &[RandomResult]) -> Summary {
    let fam = |f: Family| -> Vec<&RandomResult> {
        results.iter().filter(|r| r.random.family == f).collect()
    };
    let mut s = Summary::default();
    for f in Family::ALL {
        s.records.insert(f, fam(f).len());
        let m = s.confusion.entry(f).or_default();
        for r in fam(f) {
            *m.entry((truth_row(r), r.result.verdict.clone()))
                .or_default() += 1;
        }
    }
    s.single = single_measures(&fam(Family::Single));
    s.mismatch = single_measures(&fam(Family::MismatchSingle));
    let nones: Vec<&RandomResult> = fam(Family::NoEffect)
        .into_iter()
        .chain(fam(Family::MismatchNone))
        .collect();
    s.none_named = Count::of(&nones, names_effect);
    s.mismatch_none_named = Count::of(&fam(Family::MismatchNone), names_effect);
    let ooc = fam(Family::OutOfCatalog);
    s.unexplained = Count::of(&ooc, |r| r.result.verdict == "unexplained");
    s.withheld_named = Count::of(&ooc, names_effect);
    s.withheld_turned = Count::of(&ooc, |r| r.result.frame.turned);
    let pairs = fam(Family::Pair);
    s.pairs_group = Count::of(&pairs, |r| r.result.correct_group());
    s.pairs_both = Count::of(&pairs, |r| r.result.correct_strict());
    let both_visible = |r: &RandomResult| {
        r.result.members_visible.len() == 2 && r.result.members_visible.iter().all(|v| *v)
    };
    s.pairs_visible = Count::of(&pairs, |r| both_visible(r));
    let (visible, hidden): (Vec<&RandomResult>, Vec<&RandomResult>) =
        pairs.iter().copied().partition(|r| both_visible(r));
    s.visible_pairs_group = Count::of(&visible, |r| r.result.correct_group());
    s.hidden_pairs_found = Count::of(&hidden, |r| r.result.visible_members_found());
    let possible = |r: &RandomResult| r.result.possible_second.is_some();
    s.pairs_possible = Count::of(&pairs, |r| r.result.correct_with_possible());
    s.visible_pairs_possible = Count::of(&visible, |r| r.result.correct_with_possible());
    s.pairs_with_possible = Count::of(&pairs, possible);
    let singles: Vec<&RandomResult> = fam(Family::Single)
        .into_iter()
        .chain(fam(Family::MismatchSingle))
        .collect();
    s.single_possible = Count::of(&singles, possible);
    s.none_possible = Count::of(&nones, possible);
    let aligned: Vec<&RandomResult> = results
        .iter()
        .filter(|r| r.random.family != Family::OutOfCatalog)
        .collect();
    s.offset_within = Count::of(&aligned, |r| r.offset_ok());
    s.catalog_turned = Count::of(&aligned, |r| r.result.frame.turned);
    // The offset rate on the records with and without a property.
    let offset_split = |has: fn(&RandomResult) -> bool| {
        let (yes, no): (Vec<&RandomResult>, Vec<&RandomResult>) =
            aligned.iter().copied().partition(|r| has(r));
        (
            Count::of(&yes, |r| r.offset_ok()),
            Count::of(&no, |r| r.offset_ok()),
        )
    };
    (s.offset_within_lead, s.offset_within_no_lead) =
        offset_split(|r| r.random.conditions.lead_s > 0.0);
    (s.offset_within_cautioned, s.offset_within_uncautioned) =
        offset_split(|r| r.result.period_uncertain);
    let all: Vec<&RandomResult> = results.iter().collect();
    s.errors = Count::of(&all, |r| r.error.is_some());
    s.mean_wall_s =
        results.iter().map(|r| r.result.wall_s).sum::<f64>() / results.len().max(1) as f64;
    s
}
