//! The record's frame against the explained model: the start check (`start_pose`: the
//! pose at the drive's start) and the whole-path turn (`frame`: a rigid turn and shift of
//! the camera's frame over the whole record). Either makes the verdict `unexplained`
//! whatever fits, since no dynamics effect of the catalog can make them.
//!
//! The turn is fitted twice: alone, against the scenario as given (a turned camera that
//! a look-alike mimicked in part: `wall_effect` pushes the vehicle sideways and turns it,
//! and fitted first it leaves no turn for the second fit to find), and on top of the
//! selected effects (a real effect recorded by a turned camera). It counts only where it
//! leaves no more than the noise bound, as an effect must to be named, where the path and
//! the heading give the same angle (within three standard errors), alone only where it
//! explains the held-out blocks better than the selection, and on top only where the
//! selection alone leaves more than the noise.

use super::scoring::bound;
use crate::context::{Context, Evaluated};
use crate::frame::frame_fit;
use crate::report::{FrameCheck, FrameTurn};
use crate::start_pose::start_errors;

/// What the frame checks found.
pub(super) struct FrameVerdict {
    /// The whole-path turn, for the report.
    pub check: FrameCheck,
    /// Why the frame is off (the verdict's sentence), or `None` when both checks pass.
    pub off: Option<String>,
}

/// What the verdict already knows of the selection the frame checks stand beside.
pub(super) struct Selection<'a> {
    /// Its tight run's residual (the scenario's when nothing is selected).
    pub eval: &'a Evaluated,
    /// The selected effects.
    pub names: &'a [String],
    /// The held-out gap it leaves (noise-normalized RMS).
    pub gap_after: f64,
    /// Whether what it leaves is within the noise bound.
    pub leaves_noise: bool,
}

/// The frame checks on the scenario's residual `base` and beside `selected`, at the drive
/// frequency `drive_hz`.
pub(super) fn check_frame(
    ctx: &Context,
    base: &Evaluated,
    selected: &Selection,
    drive_hz: f64,
) -> FrameVerdict {
    let names = selected.names;
    let selected_gap = selected.gap_after;
    let options = ctx.options;
    let start_off: Vec<String> = start_errors(
        &ctx.obs,
        &selected.eval.raw,
        &ctx.sigma,
        selected.eval.offset_s,
        drive_hz,
    )
    .into_iter()
    .filter(|e| e.chi2 > options.start_chi2)
    .map(|e| e.describe())
    .collect();
    let n_held = ctx.count(Some(false)) as f64;
    let scenario = turn(ctx, &base.raw, n_held);
    let selection = if names.is_empty() {
        None
    } else {
        turn(ctx, &selected.eval.raw, n_held)
    };
    let counts =
        |t: &FrameTurn| t.evidence > options.frame_evidence && t.within_noise && t.consistent;
    let alone = scenario
        .as_ref()
        .filter(|t| counts(t) && t.heldout_gap_after < selected_gap);
    // On top of a selection that already leaves only noise, a turn would overrule a name
    // for what the noise bound allows; it only says why a selection is not enough.
    let on_top = selection
        .as_ref()
        .filter(|t| counts(t) && !selected.leaves_noise);
    let rest = if names.is_empty() {
        String::new()
    } else {
        format!("; {} fits the rest", names.join(" + "))
    };
    let off = if !start_off.is_empty() {
        let turned = alone.or(on_top).map(|t| {
            format!(
                "; over the whole record its path and heading are turned by {:+.2} +- {:.2} deg (evidence {:.0})",
                t.rotation_deg, t.rotation_std_deg, t.evidence
            )
        });
        Some(format!(
            "the record does not start at the scenario's initial pose ({}): no dynamics effect moves the vehicle before the drive does, so the camera's frame (rotation, scale, origin) or the start pose is off; align the camera with the tank or set the scenario's initial pose{}{rest}",
            start_off.join(", "),
            turned.unwrap_or_default()
        ))
    } else if let Some(t) = alone {
        let versus = if names.is_empty() {
            String::new()
        } else {
            format!(
                "; {} explains the held-out blocks less well ({selected_gap:.2}x the noise)",
                names.join(" + "),
            )
        };
        Some(turned_sentence(t, &versus))
    } else {
        on_top.map(|t| turned_sentence(t, &rest))
    };
    FrameVerdict {
        check: FrameCheck {
            turned: alone.is_some() || on_top.is_some(),
            scenario: scenario.clone(),
            selection: selection.clone(),
        },
        off,
    }
}

/// The turn of the frame fitted to the residual `raw`, `None` with too few pose values.
fn turn(ctx: &Context, raw: &[f64], n_held: f64) -> Option<FrameTurn> {
    let fit = frame_fit(&ctx.obs, raw, &ctx.sigma)?;
    let held_after = ctx.ssr(&fit.raw_after, Some(false));
    // The effective fraction of what the turn leaves: a turned frame leaves noise
    // (fraction near 1); a residual the turn fits only in part stays correlated and its
    // gain counts for fewer independent values.
    let f_eff = ctx
        .effective_fraction(&fit.raw_after, Some(false))
        .max(1e-3);
    let n_all = ctx.obs.len() as f64;
    // A turned frame turns the path and the heading alike; a residual whose turn comes
    // from the positions alone (a sideways drift or push) is not one. The standard errors
    // are widened by the residual's effective sample size like the turn's.
    let widen = f_eff.sqrt().recip();
    let deg = |v: Option<(f64, f64)>| v.map(|(a, s)| (a.to_degrees(), widen * s.to_degrees()));
    let (path_deg, heading_deg) = (deg(fit.path_rad), deg(fit.heading_rad));
    let consistent = match (path_deg, heading_deg) {
        (Some((p, sp)), Some((h, sh))) => (p - h).abs() <= 3.0 * sp.hypot(sh),
        _ => false,
    };
    Some(FrameTurn {
        path_deg,
        heading_deg,
        consistent,
        rotation_deg: fit.rotation_rad.to_degrees(),
        rotation_std_deg: widen * fit.rotation_std_rad.to_degrees(),
        shift_mm: (1e3 * fit.shift_m.0, 1e3 * fit.shift_m.1),
        heldout_gain: fit.heldout_gain,
        evidence: fit.heldout_gain * f_eff,
        heldout_gap_after: (held_after / n_held).sqrt(),
        within_noise: held_after / n_held - 1.0 <= bound(ctx.options, f_eff * n_held, n_all),
    })
}

/// The verdict's sentence for a turned frame, ending with `tail`.
fn turned_sentence(t: &FrameTurn, tail: &str) -> String {
    format!(
        "the record's path and heading are turned by {:+.2} +- {:.2} deg against the model's over the whole record (a turn of the camera's frame, shifted by ({:+.1}, {:+.1}) mm, leaves {:.2}x the noise on the held-out blocks; evidence {:.0}): the vehicle is the same in every direction, so no dynamics effect turns its whole path and its heading from the start; the camera's frame is turned against the tank's, or the vehicle was put down turned: align the camera with the tank{tail}",
        t.rotation_deg,
        t.rotation_std_deg,
        t.shift_mm.0,
        t.shift_mm.1,
        t.heldout_gap_after,
        t.evidence
    )
}
