//! Performance of a closed-loop run, per channel (speed and heading): for every step of the
//! reference the rise time (10 % to 90 %), the 2 % settling time, the overshoot and the steady
//! error; over the whole run the RMS tracking error, the control effort (RMS and total
//! variation of the amplitude or bias) and the time spent in saturation. The coupling the
//! decoupling controller of ch 6 is meant to remove is measured as the largest speed
//! deviation after each heading step.

use crate::closed_loop::ClosedLoopRecord;
use serde::Serialize;
use std::fmt::Write as _;

/// Width of the settling band, as a fraction of the step.
pub const SETTLING_BAND: f64 = 0.02;

/// The response to one step of the reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepMetrics {
    /// Time of the step, s.
    pub t_step_s: f64,
    /// Output at the step (start value).
    pub from: f64,
    /// Reference after the step (target).
    pub to: f64,
    /// Time from 10 % to 90 % of the step, s (`None` if 90 % was never reached).
    pub rise_time_s: Option<f64>,
    /// Time after the step from which the output stays within 2 % of the step around the
    /// target, s (`None` if it never settles before the next step or the end).
    pub settling_time_s: Option<f64>,
    /// Largest excursion beyond the target, percent of the step.
    pub overshoot_percent: f64,
    /// Mean of `target - output` over the last 20 % of the segment (units of the channel).
    pub steady_error: f64,
    /// The steady error in percent of the target (or of the step when the target is 0).
    pub steady_error_percent: f64,
}

/// One channel of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelMetrics {
    /// `speed` (m/s) or `heading` (rad).
    pub channel: String,
    /// The steps of this channel's reference (the first at t = 0 when it is nonzero).
    pub steps: Vec<StepMetrics>,
    /// RMS of `reference - output` over the run.
    pub rms_error: f64,
    /// RMS of the command that drives this channel (amplitude for speed, bias for heading), V.
    pub effort_rms_v: f64,
    /// Total variation of that command, V.
    pub effort_variation_v: f64,
    /// Time that command spent clipped by a limit, s.
    pub saturation_time_s: f64,
}

/// Both channels, and the speed disturbance caused by heading steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMetrics {
    /// The controller's name.
    pub controller: String,
    /// Speed channel.
    pub speed: ChannelMetrics,
    /// Heading channel.
    pub heading: ChannelMetrics,
    /// For each heading step at constant speed reference: the largest `|v - v_ref|` from the
    /// step to the next change, m/s, minus the one just before the step (the coupling).
    pub speed_deviation_after_heading_steps_mps: Vec<(f64, f64)>,
}

struct Series<'a> {
    t: &'a [f64],
    r: &'a [f64],
    y: &'a [f64],
}

fn change_times(t: &[f64], r: &[f64]) -> Vec<usize> {
    let scale = r.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    let mut idx = Vec::new();
    if r.first().is_some_and(|&x| x.abs() > 1e-12 * scale) {
        idx.push(0);
    }
    for k in 1..t.len() {
        if (r[k] - r[k - 1]).abs() > 1e-9 * scale {
            idx.push(k);
        }
    }
    idx
}

fn step_metrics(s: &Series<'_>, k0: usize, k1: usize) -> StepMetrics {
    let (t, r, y) = (s.t, s.r, s.y);
    let from = y[k0];
    let to = r[k0];
    let delta = to - from;
    let dir = if delta >= 0.0 { 1.0 } else { -1.0 };
    let mag = delta.abs().max(1e-300);
    let frac = |k: usize| (y[k] - from) * dir / mag;
    let t10 = (k0..k1).find(|&k| frac(k) >= 0.1).map(|k| t[k]);
    let t90 = (k0..k1).find(|&k| frac(k) >= 0.9).map(|k| t[k]);
    let rise_time_s = match (t10, t90) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let band = SETTLING_BAND * mag;
    let last_out = (k0..k1).rev().find(|&k| (y[k] - to).abs() > band);
    let settling_time_s = match last_out {
        None => Some(0.0),
        Some(k) if k + 1 < k1 => Some(t[k + 1] - t[k0]),
        Some(_) => None,
    };
    let peak = (k0..k1).map(|k| (y[k] - to) * dir).fold(0.0_f64, f64::max);
    let tail0 = k0 + ((k1 - k0) as f64 * 0.8) as usize;
    let tail: Vec<f64> = (tail0..k1).map(|k| to - y[k]).collect();
    let steady_error = if tail.is_empty() {
        0.0
    } else {
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    let base = if to.abs() > 1e-12 { to.abs() } else { mag };
    StepMetrics {
        t_step_s: t[k0],
        from,
        to,
        rise_time_s,
        settling_time_s,
        overshoot_percent: 100.0 * peak / mag,
        steady_error,
        steady_error_percent: 100.0 * steady_error.abs() / base,
    }
}

fn channel(name: &str, t: &[f64], r: &[f64], y: &[f64], u: &[f64], sat: &[bool]) -> ChannelMetrics {
    let s = Series { t, r, y };
    let changes = change_times(t, r);
    let mut steps = Vec::new();
    for (n, &k0) in changes.iter().enumerate() {
        let k1 = changes.get(n + 1).copied().unwrap_or(t.len());
        if k1 > k0 + 1 {
            steps.push(step_metrics(&s, k0, k1));
        }
    }
    let n = t.len().max(1) as f64;
    let rms_error = (r.iter().zip(y).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
    let effort_rms_v = (u.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let effort_variation_v = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let dt = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    } else {
        0.0
    };
    let saturation_time_s = sat.iter().filter(|&&b| b).count() as f64 * dt;
    ChannelMetrics {
        channel: name.to_string(),
        steps,
        rms_error,
        effort_rms_v,
        effort_variation_v,
        saturation_time_s,
    }
}

/// Computes the metrics of a run.
pub fn compute(record: &ClosedLoopRecord) -> RunMetrics {
    let s = &record.samples;
    let t: Vec<f64> = s.iter().map(|x| x.t_s).collect();
    let rv: Vec<f64> = s.iter().map(|x| x.reference.speed_ref_mps).collect();
    let yv: Vec<f64> = s.iter().map(|x| x.measurement.speed_mps).collect();
    let rh: Vec<f64> = s.iter().map(|x| x.reference.heading_ref_rad).collect();
    let yh: Vec<f64> = s.iter().map(|x| x.measurement.heading_rad).collect();
    let ua: Vec<f64> = s.iter().map(|x| x.command.amplitude_v).collect();
    let ub: Vec<f64> = s.iter().map(|x| x.command.bias_v).collect();
    let sa: Vec<bool> = s.iter().map(|x| x.command.saturated.amplitude).collect();
    let sb: Vec<bool> = s.iter().map(|x| x.command.saturated.bias).collect();
    let speed = channel("speed", &t, &rv, &yv, &ua, &sa);
    let heading = channel("heading", &t, &rh, &yh, &ub, &sb);
    let mut coupling = Vec::new();
    let hc = change_times(&t, &rh);
    for (n, &k0) in hc.iter().enumerate() {
        if k0 == 0 {
            continue;
        }
        let k1 = hc.get(n + 1).copied().unwrap_or(t.len());
        if rv[k0..k1].iter().any(|&v| v != rv[k0]) {
            continue;
        }
        let dev_after = (k0..k1)
            .map(|k| (yv[k] - rv[k]).abs())
            .fold(0.0_f64, f64::max);
        let before0 = k0.saturating_sub((k1 - k0).min(k0) / 4);
        let dev_before = (before0..k0)
            .map(|k| (yv[k] - rv[k]).abs())
            .fold(0.0_f64, f64::max);
        coupling.push((t[k0], (dev_after - dev_before).max(0.0)));
    }
    RunMetrics {
        controller: record.controller.clone(),
        speed,
        heading,
        speed_deviation_after_heading_steps_mps: coupling,
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.2}"))
}

impl RunMetrics {
    /// A plain-text table for the terminal (speed in mm/s, heading in degrees).
    pub fn table(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "closed-loop metrics ({})", self.controller);
        let _ = writeln!(out, "  channel  step_t_s      from        to  rise_s  settle_s  overshoot_%  steady_err  steady_err_%");
        for (ch, scale, unit) in [
            (&self.speed, 1e3, "mm/s"),
            (&self.heading, 180.0 / std::f64::consts::PI, "deg"),
        ] {
            for st in &ch.steps {
                let _ = writeln!(
                    out,
                    "  {:<7} {:>9.2} {:>9.3} {:>9.3}  {:>6}  {:>8}  {:>11.2}  {:>10.4}  {:>12.3}   ({unit})",
                    ch.channel,
                    st.t_step_s,
                    st.from * scale,
                    st.to * scale,
                    opt(st.rise_time_s),
                    opt(st.settling_time_s),
                    st.overshoot_percent,
                    st.steady_error * scale,
                    st.steady_error_percent
                );
            }
            let _ = writeln!(
                out,
                "  {:<7} rms error {:.4} {unit}, effort rms {:.3} V, variation {:.2} V, saturated {:.2} s",
                ch.channel,
                ch.rms_error * scale,
                ch.effort_rms_v,
                ch.effort_variation_v,
                ch.saturation_time_s
            );
        }
        for (t, d) in &self.speed_deviation_after_heading_steps_mps {
            let _ = writeln!(
                out,
                "  coupling: heading step at {t:.2} s moves the speed by up to {:.4} mm/s",
                d * 1e3
            );
        }
        out
    }
}
