//! The drive period of the clock offset from the record's first seconds (issue 10,
//! "alignment that does not depend on the model being right": the motion onset).
//!
//! The robust offset (`align`) pins the phase of the (aliased) flapping, but over a whole
//! record its choice between offsets a drive period apart is decided by what the
//! dynamics' mismatch leaves: a model a few percent slow misfits the later travel by more
//! than the onset's few frames tell, so the offset can land a period off (the validation's
//! misses). The first seconds after the drive starts are where the vehicle has barely
//! moved, so a wrong speed, drag or gain has had no time to accumulate, while the onset
//! (rest, then the first strokes) and the flapping's phase are there. So the same gain-,
//! intercept- and trend-free cost (`align::robust_cost`) is evaluated on a fixed set of
//! early frames only, those stamped before `max_offset + EARLY_S` on the recorder's clock
//! (the latest the drive can start plus a few seconds): the same frames for every trial
//! offset, so the costs compare. Its minimum `d_on` and its **margin**, the cost of the
//! best offset at least half a drive period away minus the minimum (a `-2 ln L`
//! difference), say which period the record's onset prefers and how strongly.
//!
//! When the margin is at least [`ONSET_MARGIN`] and `d_on` lies half a drive period or
//! more from the robust offset (the two disagree on the period), the calibration confines
//! every clock offset (the scenario's, each fit's nuisance offset and its period-alias
//! tries) to `d_on` +- 0.75 drive periods instead of the robust offset's window: the phase
//! is still fitted jointly with the parameters, but no fit can move to another period.
//! Where the two agree the robust window stays, so the calibration changes only on the
//! records whose period the onset corrects: the smallest change that fixes the period
//! (tuning seed 4's mismatch-world verdict, `pwm_drive + fin_stiffness_scale` on the base,
//! is a wrong `supply_sag` with either rule; the cause is not separated,
//! docs/diagnose-validation-tuning.md). Below the
//! margin the onset says nothing decisive (a record started with the drive at high noise,
//! where the first strokes are within the noise) and the robust window stays. The
//! diagnosis reports `d_on` and the margin but does not confine its candidates yet:
//! confined, two of its proof records (`supply_sag`, `fin_stiffness_scale`) were named
//! wrong, the scenario's own offset held in the window changing what the screening fits.

use crate::align::robust_cost;
use crate::measure::Trajectory;
use crate::observations::Observations;

/// Seconds of record after the latest possible drive start that the onset cost uses.
pub(crate) const EARLY_S: f64 = 8.0;

/// Smallest margin (`-2 ln L`) at which the onset's period confines the offset.
pub(crate) const ONSET_MARGIN: f64 = 6.0;

/// Half width of the onset's window, in drive periods.
pub(crate) const ONSET_HALF_PERIODS: f64 = 0.75;

/// The onset's choice of the clock offset.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Onset {
    /// The offset minimizing the early cost, s.
    pub offset_s: f64,
    /// The early cost of the best offset at least half a drive period away, minus the
    /// minimum (`-2 ln L`).
    pub margin: f64,
}

/// The onset's offset over the grid `[-max, max]` (step `step`) for a drive of period
/// `period`, from the frames up to `early_s` seconds after the latest drive start
/// ([`EARLY_S`] in the alignment); `None` when fewer than eight frames of a channel are
/// early.
pub(crate) fn onset_offset(
    obs: &Observations,
    traj: &Trajectory,
    sigma: &[f64],
    max: f64,
    step: f64,
    period: f64,
    early_s: f64,
) -> Option<Onset> {
    let t_max = max + early_s;
    let early = (0..obs.len()).filter(|&i| obs.t[i] <= t_max).count();
    if early < 8 * obs.channels.len().max(1) {
        return None;
    }
    let n = (((2.0 * max) / step).ceil() as usize).max(2);
    let h = 2.0 * max / n as f64;
    let costs: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let d = -max + h * k as f64;
            (d, robust_cost(obs, traj, sigma, d, t_max).0)
        })
        .collect();
    let &(d_best, c_best) = costs.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let c_other = costs
        .iter()
        .filter(|(d, _)| (d - d_best).abs() >= 0.5 * period)
        .map(|(_, c)| *c)
        .fold(f64::INFINITY, f64::min);
    Some(Onset {
        offset_s: d_best,
        margin: c_other - c_best,
    })
}

/// Whether the reported offset's drive period is uncertain: the whole-record fit (`offset_s`)
/// and the robust offset pick periods half a period or more apart, and the onset does not
/// decide between them (its margin below [`ONSET_MARGIN`], or no onset). On the tuning
/// records (26, docs/diagnose-validation-tuning.md) every offset without this caution was
/// within 0.1 s (14 of 14) and 4 of the 11 with it were a drive period or more off: the
/// period then rests on the model's transient, which a model-form mismatch shifts.
pub(crate) fn period_uncertain(
    offset_s: f64,
    robust_s: f64,
    onset_margin: f64,
    period: f64,
) -> bool {
    let onset_silent = onset_margin.is_nan() || onset_margin < ONSET_MARGIN;
    (offset_s - robust_s).abs() >= 0.5 * period && onset_silent
}

/// The report's note when [`period_uncertain`], with what to record next; `None` otherwise.
pub(crate) fn period_caution(
    offset_s: f64,
    robust_s: f64,
    onset_margin: f64,
    period: f64,
) -> Option<String> {
    if !period_uncertain(offset_s, robust_s, onset_margin, period) {
        return None;
    }
    let onset = if onset_margin.is_nan() {
        "the record has too few early frames for the onset".to_string()
    } else {
        format!("the onset's margin is {onset_margin:.1}, below {ONSET_MARGIN}")
    };
    Some(format!(
        "the clock offset's drive period is uncertain: the fit puts the offset at {offset_s:.2} s, the model-independent robust offset at {robust_s:.2} s (one drive period is {period:.2} s), and {onset}; a model-form mismatch can shift the period: start the camera a few seconds before the drive, or record the drive voltage"
    ))
}

/// The offset window the onset sets, inside `[-max, max]`, when its margin is decisive.
pub(crate) fn onset_window(onset: Option<Onset>, period: f64, max: f64) -> Option<(f64, f64)> {
    let o = onset.filter(|o| o.margin >= ONSET_MARGIN)?;
    let half = ONSET_HALF_PERIODS * period;
    Some(((o.offset_s - half).max(-max), (o.offset_s + half).min(max)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_period_is_uncertain_only_when_fit_and_robust_offset_disagree_and_the_onset_is_silent() {
        let t = 0.5;
        // The fit and the robust offset agree (within a quarter period): no caution.
        assert!(!period_uncertain(0.42, 0.30, 0.5, t));
        // A period apart, the onset silent or absent: the caution.
        assert!(period_uncertain(-0.46, -1.44, 0.6, t));
        assert!(period_uncertain(-0.46, -1.44, f64::NAN, t));
        // A period apart, but the onset decides: no caution.
        assert!(!period_uncertain(-0.01, 1.02, 10.6, t));
        // The note says what decided it and what to record next.
        let note = period_caution(-0.46, -1.44, 0.6, t).expect("a caution");
        assert!(
            note.contains("-0.46 s") && note.contains("-1.44 s") && note.contains("0.6, below 6")
        );
        assert!(note.contains("before the drive"));
        assert!(period_caution(0.42, 0.30, 0.5, t).is_none());
    }
}
