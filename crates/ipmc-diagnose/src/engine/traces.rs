//! The report's per-channel view of a verdict: the held-out gap of every channel before
//! and after the selected effects (RMS in the channel's display unit and in units of its
//! noise), and the traces a plot draws (record, scenario, selection, training blocks).

use crate::context::{Context, Evaluated};
use crate::measure::Trajectory;
use crate::report::{ChannelGap, ChannelTrace, Traces};

/// Held-out gaps per channel and the traces, for the scenario's run `base` at its offset
/// and the selection's run `after` at its own.
pub(super) fn channel_views(
    ctx: &Context<'_>,
    base: (&Trajectory, &Evaluated),
    after: (&Trajectory, &Evaluated),
) -> (Vec<ChannelGap>, Traces) {
    let mut heldout = Vec::new();
    let mut traces = Traces {
        channels: Vec::new(),
        input_changes_s: ctx.exp.input_changes(),
    };
    let before_pred = ctx.obs.predict(base.0, base.1.offset_s);
    let after_pred = ctx.obs.predict(after.0, after.1.offset_s);
    for (ci, &ch) in ctx.obs.channels.iter().enumerate() {
        let idx = ctx.obs.of_channel(ci);
        let held: Vec<usize> = idx.iter().copied().filter(|&i| !ctx.obs.train[i]).collect();
        let (unit, scale) = ch.display_unit();
        let rms = |raw: &[f64]| -> f64 {
            (held.iter().map(|&i| raw[i] * raw[i]).sum::<f64>() / held.len().max(1) as f64).sqrt()
        };
        let (b, a) = (rms(&base.1.raw), rms(&after.1.raw));
        heldout.push(ChannelGap {
            channel: ch.column().into(),
            unit: unit.into(),
            samples: held.len(),
            before: b * scale,
            after: a * scale,
            before_normalized: b / ctx.sigma[ci],
            after_normalized: a / ctx.sigma[ci],
            shrink_pct: if b > 0.0 { 100.0 * (1.0 - a / b) } else { 0.0 },
        });
        traces.channels.push(ChannelTrace {
            channel: ch,
            t_s: idx.iter().map(|&i| ctx.obs.t[i]).collect(),
            real: idx.iter().map(|&i| ctx.obs.y[i]).collect(),
            before: idx.iter().map(|&i| before_pred[i]).collect(),
            after: idx.iter().map(|&i| after_pred[i]).collect(),
            train: idx.iter().map(|&i| ctx.obs.train[i]).collect(),
            sigma: ctx.sigma[ci],
        });
    }
    (heldout, traces)
}
