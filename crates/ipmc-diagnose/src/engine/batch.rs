//! Which screened candidates are fitted in full next: those whose screening estimate is
//! below the current limit, the explaining effect's look-alikes from a wider margin, up
//! to [`DiagnoseOptions::max_refined`] fits; and then, beyond that cap, the look-alikes
//! the cap left unfitted, so that confusability is judged between full fits.

use crate::screen::Screened;
use crate::DiagnoseOptions;
use ipmc_model::effects::EffectKind;

/// Full fits of look-alikes allowed beyond [`DiagnoseOptions::max_refined`].
pub(super) const LOOKALIKES_BEYOND_CAP: usize = 4;

/// What the next batch is chosen from.
pub(super) struct Batch<'a> {
    /// The screening, best first.
    pub screened: &'a [Screened],
    /// Effects already fitted in full.
    pub fitted: &'a [EffectKind],
    /// Full fits made so far (failed ones included).
    pub n_fitted: usize,
    /// Screened held-out sum of squares below which a candidate is fitted (noise units).
    pub limit: f64,
    /// The explaining effect and the wider limit for its look-alikes, when a candidate
    /// explains a significant gap.
    pub kin_limit: Option<(EffectKind, f64)>,
    pub options: &'a DiagnoseOptions,
}

/// A close look-alike of the explaining effect `best`: `other`'s first coordinate is
/// `best`'s first (fitted within the cap from the wider margin).
fn shares_first_coordinate(best: EffectKind, other: EffectKind) -> bool {
    let (a, b) = (best.coordinates(), other.coordinates());
    !a.is_empty() && a.first() == b.first()
}

/// A look-alike of the explaining effect `best` in the wider sense: `other` acts on any
/// coordinate `best` acts on (fitted beyond the cap).
fn shares_a_coordinate(best: EffectKind, other: EffectKind) -> bool {
    let (a, b) = (best.coordinates(), other.coordinates());
    b.iter().any(|c| a.contains(c))
}

/// The next candidates to fit in full (empty: the fitting is done).
pub(super) fn next_batch<'a>(b: &Batch<'a>) -> Vec<&'a Screened> {
    let options = b.options;
    let candidate = |s: &&Screened| s.active && !b.fitted.contains(&s.kind);
    let kin = |s: &&Screened, alike: fn(EffectKind, EffectKind) -> bool| {
        b.kin_limit
            .is_some_and(|(k, l)| s.heldout_ssr < l && alike(k, s.kind))
    };
    let room = options.max_refined.saturating_sub(b.n_fitted);
    let batch: Vec<&Screened> = b
        .screened
        .iter()
        .filter(|s| candidate(s) && (s.heldout_ssr < b.limit || kin(s, shares_first_coordinate)))
        .take(options.refined.min(room))
        .collect();
    if !batch.is_empty() {
        return batch;
    }
    // The cap on full fits must not decide a near-tie: the drive chain's look-alikes (an
    // effect acting on any coordinate the explaining one acts on: a surface resistance or
    // a supply sag beside a moment gain) are fitted beyond it, since the linearized
    // screening misjudges them by far more than their fitted differences (tuning seed 64,
    // `surface_resistance` x0.65: six fits of 169-198 held, the truth screened at 245 and
    // never fitted, `moment_gain` named and its group without the truth).
    let room = (options.max_refined + LOOKALIKES_BEYOND_CAP).saturating_sub(b.n_fitted);
    b.screened
        .iter()
        .filter(|s| candidate(s) && kin(s, shares_a_coordinate))
        .take(options.refined.min(room))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screened(kind: EffectKind, heldout_ssr: f64) -> Screened {
        Screened {
            kind,
            config: kind.default_config(),
            params: kind.fit_parameters(),
            train_ssr: heldout_ssr,
            heldout_ssr,
            active: true,
        }
    }

    /// Tuning seed 64 (`surface_resistance` x0.65 at 2-4 fps): the cap of six full fits
    /// was used up by `moment_gain` and five others, the truth was screened at 245 beside
    /// fits of 169-170 and never fitted, so the verdict named `moment_gain` with a group
    /// that did not hold it. The screening of that record, as the diagnosis saw it.
    #[test]
    fn a_lookalike_the_fit_cap_left_unfitted_is_fitted_beyond_it() {
        use EffectKind::*;
        let options = DiagnoseOptions::default();
        let list: Vec<Screened> = [
            (MomentGain, 170.0),
            (FinDragScale, 171.0),
            (FinStiffnessScale, 172.0),
            (SupplySag, 173.0),
            (TetherDrag, 200.0),
            (HeadDragScale, 220.0),
            (RelaxationTime, 244.1),
            (SurfaceResistance, 245.0),
            (CurrentLimit, 247.1),
            (YawDamping, 368.9),
            (WallEffect, 2222.6),
        ]
        .into_iter()
        .map(|(k, v)| screened(k, v))
        .collect();
        let fitted = [
            MomentGain,
            FinDragScale,
            FinStiffnessScale,
            SupplySag,
            TetherDrag,
            HeadDragScale,
        ];
        let kin_limit = Some((MomentGain, 2.5 * 169.0 + 3.0 * options.confusable_margin));
        let b = Batch {
            screened: &list,
            fitted: &fitted,
            n_fitted: fitted.len(),
            limit: 1.5 * 169.0 + 3.0 * options.confusable_margin,
            kin_limit,
            options: &options,
        };
        let next: Vec<EffectKind> = next_batch(&b).iter().map(|s| s.kind).collect();
        assert!(next.contains(&SurfaceResistance), "{next:?}");
        assert!(next.contains(&CurrentLimit), "{next:?}");
        // Not the yaw damping (another coordinate) nor the wall (far off).
        assert!(!next.contains(&YawDamping) && !next.contains(&WallEffect));
        // The extra room is bounded: with it used up, nothing more.
        let full = Batch {
            n_fitted: options.max_refined + LOOKALIKES_BEYOND_CAP,
            ..b
        };
        assert!(next_batch(&full).is_empty());
    }

    /// Without a candidate that explains a significant gap there is no look-alike to
    /// fit: on a record within the noise fitting more would only multiply the chances of
    /// a false name.
    #[test]
    fn no_fits_beyond_the_cap_without_an_explanation() {
        let options = DiagnoseOptions::default();
        let list = vec![screened(EffectKind::SupplySag, 250.0)];
        let b = Batch {
            screened: &list,
            fitted: &[],
            n_fitted: options.max_refined,
            limit: 300.0,
            kin_limit: None,
            options: &options,
        };
        assert!(next_batch(&b).is_empty());
        // And below the cap the ordinary limit applies.
        let b = Batch { n_fitted: 0, ..b };
        assert_eq!(next_batch(&b).len(), 1);
    }
}
