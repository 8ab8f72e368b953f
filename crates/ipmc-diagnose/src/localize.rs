//! Where the gap of the scenario as given lies: per channel, per regime (the transient
//! after each change of the drive, and the steady state), per frequency band (trend, drive
//! harmonics), per input segment (mean forward speed), in the residual tests (whiteness,
//! input correlation), and per generalized coordinate (the missing force of `forces`, the
//! flapping mismatch for fin bending, the electrical channels for the drive).

use super::context::{Context, Evaluated};
use super::forces::{missing_forces, Linearization};
use super::report::{
    ChannelLocation, CoordinateLocation, Localization, RegimeLocation, SegmentSpeed,
};
use super::smooth::local_fit;
use super::spectrum::frequency_bands;
use super::whiteness::whiteness;
use crate::measure::{Channel, MeasuredData, Trajectory};

/// The localization of `eval` (the scenario as given, on `traj`).
pub fn localize(
    ctx: &Context<'_>,
    data: &MeasuredData,
    traj: &Trajectory,
    eval: &Evaluated,
    transient_s: f64,
    lin: Option<&Linearization>,
) -> Localization {
    let obs = &ctx.obs;
    let exp = ctx.exp;
    let f = exp.frequency_hz();
    let offset = eval.offset_s;
    let changes = exp.input_changes();
    let mut loc = Localization::default();
    let mut excess_total = 0.0;
    let mut per_channel = Vec::new();
    for (ci, &ch) in obs.channels.iter().enumerate() {
        let idx = obs.of_channel(ci);
        let (unit, scale) = ch.display_unit();
        let sigma = ctx.sigma[ci];
        let raw: Vec<f64> = idx.iter().map(|&i| eval.raw[i]).collect();
        let t: Vec<f64> = idx.iter().map(|&i| obs.t[i]).collect();
        let e: Vec<f64> = raw.iter().map(|r| r / sigma).collect();
        let n = e.len().max(1) as f64;
        let ms = e.iter().map(|x| x * x).sum::<f64>() / n;
        let excess = (e.iter().map(|x| x * x).sum::<f64>() - n).max(0.0);
        excess_total += excess;
        let rms = (raw.iter().map(|x| x * x).sum::<f64>() / n).sqrt() * scale;
        per_channel.push((ch, unit, rms, ms.sqrt(), excess));
        // Regimes.
        let in_transient = |t_data: f64| {
            let ts = t_data - offset;
            changes.iter().any(|&b| ts >= b && ts < b + transient_s)
        };
        for (name, want) in [("transient", true), ("steady", false)] {
            let sel: Vec<usize> = (0..t.len())
                .filter(|&k| in_transient(t[k]) == want)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let m = sel.len() as f64;
            loc.regimes.push(RegimeLocation {
                channel: ch.column().into(),
                regime: name.into(),
                samples: sel.len(),
                rms: (sel.iter().map(|&k| raw[k] * raw[k]).sum::<f64>() / m).sqrt() * scale,
                normalized: (sel.iter().map(|&k| e[k] * e[k]).sum::<f64>() / m).sqrt(),
            });
        }
        loc.frequencies
            .extend(frequency_bands(ch.column(), scale, &t, &raw, sigma, f, 3));
        // Residual tests against the drive's features at the simulation's instants.
        let period = 1.0 / f;
        let mut buf = vec![0.0; exp.model.elements.max(1)];
        let mut volt = |ts: f64| {
            exp.input.voltages(ts, &mut buf);
            buf[0]
        };
        let mut voltage = Vec::with_capacity(t.len());
        let mut bias = Vec::with_capacity(t.len());
        let mut amplitude = Vec::with_capacity(t.len());
        for &td in &t {
            let ts = td - offset;
            voltage.push(volt(ts));
            let vs: Vec<f64> = (0..16)
                .map(|k| volt(ts - 0.5 * period + period * (k as f64 + 0.5) / 16.0))
                .collect();
            let m = vs.iter().sum::<f64>() / 16.0;
            let rmsd = (vs.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / 16.0).sqrt();
            bias.push(m);
            amplitude.push(rmsd * std::f64::consts::SQRT_2);
        }
        loc.whiteness.push(whiteness(
            ch.column(),
            &e,
            &[
                ("voltage", voltage),
                ("bias", bias),
                ("amplitude", amplitude),
            ],
        ));
    }
    for (ch, unit, rms, normalized, excess) in per_channel {
        loc.channels.push(ChannelLocation {
            channel: ch.column().into(),
            unit: unit.into(),
            rms,
            normalized,
            share_pct: if excess_total > 0.0 {
                100.0 * excess / excess_total
            } else {
                0.0
            },
        });
    }
    // Mean forward speed of each input segment's steady part.
    if exp.is_vehicle() && data.get(Channel::X).is_some() && data.get(Channel::Y).is_some() {
        let (tx, x) = data.points(Channel::X);
        let (ty, y) = data.points(Channel::Y);
        let sx: Vec<f64> = tx
            .iter()
            .map(|t| traj.value(Channel::X, t - offset))
            .collect();
        let sy: Vec<f64> = ty
            .iter()
            .map(|t| traj.value(Channel::Y, t - offset))
            .collect();
        let h = 1.0 / f;
        let (t_first, t_last) = (tx[0] - offset, tx[tx.len() - 1] - offset);
        for (k, &b) in changes.iter().enumerate() {
            let end = changes
                .get(k + 1)
                .copied()
                .unwrap_or(f64::INFINITY)
                .min(t_last - h);
            let start = (b + transient_s).max(t_first + h);
            if end - start < 2.0 * h.max(1.0) {
                continue;
            }
            let at = |tt: &[f64], v: &[f64], ts: f64| {
                local_fit(tt, v, ts + offset, h, 1).map(|l| l.value)
            };
            let speed = |xs: &[f64], ys: &[f64]| -> Option<f64> {
                let (x0, x1) = (at(&tx, xs, start)?, at(&tx, xs, end)?);
                let (y0, y1) = (at(&ty, ys, start)?, at(&ty, ys, end)?);
                Some((x1 - x0).hypot(y1 - y0) / (end - start))
            };
            if let (Some(real), Some(sim)) = (speed(&x, &y), speed(&sx, &sy)) {
                loc.segments.push(SegmentSpeed {
                    start_s: start,
                    end_s: end,
                    real_mps: real,
                    simulated_mps: sim,
                    gap_pct: if sim > 0.0 {
                        100.0 * (real - sim) / sim
                    } else {
                        0.0
                    },
                });
            }
        }
    }
    // Coordinates.
    if let (true, Some(lin)) = (exp.is_vehicle(), lin) {
        let sigma_of = |ch: Channel| {
            obs.channels
                .iter()
                .position(|c| *c == ch)
                .map(|i| ctx.sigma[i])
                .unwrap_or(ch.noise_floor())
        };
        let sim = |ch: Channel, t: f64| traj.value(ch, t - offset);
        loc.coordinates.extend(missing_forces(
            data,
            &sim,
            &sigma_of,
            lin,
            f,
            ctx.options.seed,
        ));
    }
    let flapping_channels = [
        Channel::Heading,
        Channel::Y,
        Channel::TipX,
        Channel::TipY,
        Channel::Force,
    ];
    let fin = loc
        .frequencies
        .iter()
        .filter(|b| b.band != "trend")
        .filter(|b| {
            Channel::from_column(&b.channel).is_some_and(|c| flapping_channels.contains(&c))
        })
        .max_by(|a, b| a.z.total_cmp(&b.z));
    if let Some(b) = fin {
        let unit = Channel::from_column(&b.channel)
            .map(|c| c.display_unit().0)
            .unwrap_or("");
        loc.coordinates.push(CoordinateLocation {
            coordinate: "fin bending".into(),
            z: b.z,
            rms: b.amplitude,
            mean: 0.0,
            unit: unit.into(),
            note: format!(
                "flapping mismatch in {} at {:.2} Hz ({}{})",
                b.channel,
                b.alias_hz,
                b.band,
                if b.aliased {
                    ", aliased by the frame rate"
                } else {
                    ""
                }
            ),
        });
    }
    let drive: Vec<&ChannelLocation> = loc
        .channels
        .iter()
        .filter(|c| c.channel == "current_a" || c.channel == "voltage_v")
        .collect();
    if let Some(c) = drive
        .iter()
        .max_by(|a, b| a.normalized.total_cmp(&b.normalized))
    {
        loc.coordinates.push(CoordinateLocation {
            coordinate: "drive".into(),
            z: c.normalized,
            rms: c.rms,
            mean: 0.0,
            unit: c.unit.clone(),
            note: format!("gap of the electrical record {}", c.channel),
        });
    }
    loc.coordinates.sort_by(|a, b| b.z.total_cmp(&a.z));
    loc.summary = summarize(&loc);
    loc
}

/// The findings in words, most significant first.
pub fn summarize(loc: &Localization) -> Vec<String> {
    let mut out = Vec::new();
    let mut ch: Vec<&ChannelLocation> = loc.channels.iter().collect();
    ch.sort_by(|a, b| b.share_pct.total_cmp(&a.share_pct));
    if let Some(c) = ch.first() {
        if c.normalized > 1.2 {
            out.push(format!(
                "largest gap in {} ({:.3} {} RMS, {:.1}x the noise, {:.0} % of the excess)",
                c.channel, c.rms, c.unit, c.normalized, c.share_pct
            ));
            let reg: Vec<&RegimeLocation> = loc
                .regimes
                .iter()
                .filter(|r| r.channel == c.channel)
                .collect();
            if reg.len() == 2 {
                let (a, b) = (reg[0], reg[1]);
                let (hi, lo) = if a.normalized >= b.normalized {
                    (a, b)
                } else {
                    (b, a)
                };
                out.push(format!(
                    "in {}: larger in the {} regime ({:.1}x noise) than in the {} one ({:.1}x)",
                    c.channel, hi.regime, hi.normalized, lo.regime, lo.normalized
                ));
            }
            if let Some(band) = loc
                .frequencies
                .iter()
                .filter(|b| b.channel == c.channel)
                .max_by(|a, b| a.z.total_cmp(&b.z))
            {
                if band.p_value < 1e-3 {
                    out.push(format!(
                        "in {}: mostly in the {} band ({:.3} {} amplitude, z = {:.1})",
                        c.channel, band.band, band.amplitude, c.unit, band.z
                    ));
                }
            }
        }
    }
    for s in &loc.segments {
        if s.gap_pct.abs() > 5.0 {
            out.push(format!(
                "mean speed {:.2} mm/s measured vs {:.2} mm/s simulated ({:+.0} %) over {:.1}-{:.1} s",
                s.real_mps * 1e3,
                s.simulated_mps * 1e3,
                s.gap_pct,
                s.start_s,
                s.end_s
            ));
        }
    }
    for c in &loc.coordinates {
        if c.z > 3.0 {
            out.push(format!(
                "missing force on {} (z = {:.1}){}",
                c.coordinate,
                c.z,
                if c.note.is_empty() {
                    String::new()
                } else {
                    format!(": {}", c.note)
                }
            ));
        }
    }
    for w in &loc.whiteness {
        if w.p_value < 1e-3 {
            out.push(format!(
                "residual of {} is not white (Ljung-Box p = {:.1e})",
                w.channel, w.p_value
            ));
        }
        if w.input_p_value < 1e-3 {
            out.push(format!(
                "residual of {} correlates with the drive's {} ({:.2} at lag {})",
                w.channel, w.input_feature, w.input_correlation, w.input_lag
            ));
        }
    }
    if out.is_empty() {
        out.push("no channel, regime or band stands out of the noise".into());
    }
    out
}
