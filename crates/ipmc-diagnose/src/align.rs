//! The first stage of a diagnosis or a calibration: the record flattened into
//! observations, split into training and held-out blocks, its noise level per channel, and
//! the recorder's clock offset (`t_record = t_sim + offset`).
//!
//! The offset must not depend on the model being right. A raw least-squares alignment of
//! a model that is, say, half as fast as the vehicle prefers a time shift that makes the
//! slow simulated position curve meet the fast measured one, and with minima a drive
//! period apart it can converge several periods off (issue 10, failure (a): +1.4 s for a
//! true -0.1 s). The **robust offset** compares each channel with the simulation up to a
//! free gain and a free linear trend, `y_c(t) ~ a_c s_c(t - d) + b_c + c_c t`, solved in
//! closed form for every trial `d`: a wrong speed, a wrong stroke or a drifting mean
//! changes `a_c`, `b_c`, `c_c` and not `d`, while what pins `d` is what the dynamics'
//! mismatch does not move: the motion onset at the drive's start, the phase of the
//! (aliased) flapping, the instants of the input's steps, and a voltage or current channel
//! when the rig records one (the drive itself). Its uncertainty is the curvature of that
//! cost, a profile `-2 ln L` with the misfit variance estimated per channel:
//! `sigma_d^2 = 2 / cost''`.
//!
//! The scenario's own offset and every candidate's are then searched (raw least squares)
//! only in a window. In the calibration: three quarters of a drive period around the
//! onset's offset when the record's first seconds pick, decisively, another drive period
//! than the robust offset (`onset`), otherwise one and a quarter drive periods around the
//! robust offset (wider if its uncertainty is larger). In the diagnosis the window is the whole search range and the
//! robust and onset offsets are reported (confined to either window, two of the proof's
//! records, `supply_sag` and `fin_stiffness_scale`, are named wrong). Each full fit
//! carries the offset as a nuisance parameter inside the window (`refine`).

use super::noise::{noise_sigma, noise_sigma_harmonic};
use super::observations::Observations;
use super::onset::{onset_offset, onset_window, EARLY_S};
use super::split::Split;
use super::{DiagnoseError, DiagnoseOptions};
use crate::measure::{MeasureError, MeasuredData, Trajectory};

/// The record prepared for comparison with simulations.
#[derive(Debug, Clone)]
pub struct Aligned {
    /// Every measured value, with its block.
    pub obs: Observations,
    /// Noise level per channel (index as in `obs.channels`), SI.
    pub sigma: Vec<f64>,
    /// The robust (gain- and trend-free) clock offset, s.
    pub robust_offset_s: f64,
    /// Its standard error, s.
    pub robust_offset_std_s: f64,
    /// The offset the record's first seconds prefer (`onset`), s; NaN when too few
    /// frames are early.
    pub onset_offset_s: f64,
    /// Its margin over the best offset at least half a drive period away (`-2 ln L`).
    pub onset_margin: f64,
    /// The offset window every candidate is aligned in, s.
    pub window_s: (f64, f64),
    /// The best raw least-squares offset of the scenario as given inside the window, s.
    pub offset_s: f64,
    /// Cautions.
    pub notes: Vec<String>,
}

/// Offset grid step for a drive at `f` Hz, s.
pub(crate) fn offset_step(f: f64) -> f64 {
    (0.04 / f).min(0.02)
}

/// Aligns `data` with the scenario's tight run `tight` (drive at `f` Hz). With
/// `windowed`, the candidates' offsets are confined to the onset's window when it is
/// decisive and picks another drive period than the robust offset, else to the robust
/// offset's (the calibration); without, the window is the
/// whole search range and both offsets are only reported (the diagnosis, until its proof
/// tests are re-tuned to a window: with the robust window the proof's
/// `fin_stiffness_scale` record ended `unexplained`, with the onset's it and the
/// `supply_sag` record were named wrong).
pub fn align(
    data: &MeasuredData,
    tight: &Trajectory,
    f: f64,
    options: &DiagnoseOptions,
    windowed: bool,
) -> Result<Aligned, DiagnoseError> {
    let period = 1.0 / f;
    let (start, end) = data.span_s();
    if end + options.max_offset_s <= 0.0 {
        return Err(DiagnoseError::Data(MeasureError::data(
            Some("t_s"),
            None,
            format!("the record ends at {end} s, before the drive starts"),
            "check the time column's origin, or raise the offset search range",
        )));
    }
    let max_dt = data
        .channels()
        .iter()
        .filter_map(|c| data.median_interval_s(*c))
        .fold(0.0, f64::max);
    let split = Split::new(start, end, options.blocks, (2.0 * period).max(3.0 * max_dt));
    let obs = Observations::new(data, &split);
    if obs.is_empty() {
        return Err(DiagnoseError::Data(MeasureError::data(
            None,
            None,
            "the record has no values",
            "give at least one measured channel",
        )));
    }
    let mut notes = Vec::new();
    // First noise level: from the data alone.
    let mut sigma: Vec<f64> = (0..obs.channels.len())
        .map(|ci| {
            let idx = obs.of_channel(ci);
            let t: Vec<f64> = idx.iter().map(|&i| obs.t[i]).collect();
            let y: Vec<f64> = idx.iter().map(|&i| obs.y[i]).collect();
            let floor = obs.channels[ci].noise_floor();
            noise_sigma(&t, &y).unwrap_or(floor).max(floor)
        })
        .collect();
    let max = options.max_offset_s;
    let step = offset_step(f);
    let (robust, robust_std) = robust_offset(&obs, tight, &sigma, -max, max, step);
    let half = (1.25 * period).max(3.0 * robust_std).min(max.max(step));
    let onset = onset_offset(&obs, tight, &sigma, max, step, period, EARLY_S);
    let window_s = if !windowed {
        (-max, max)
    } else if let Some(w) = onset_window(onset, period, max)
        .filter(|_| onset.is_some_and(|o| (o.offset_s - robust).abs() >= 0.5 * period))
    {
        // The onset only overrides the robust offset's choice of the drive period; where
        // both agree the robust window stays, so the calibration changes only on records
        // whose period the onset corrects (docs/diagnose-validation-tuning.md, seed 4).
        w
    } else {
        ((robust - half).max(-max), (robust + half).min(max))
    };
    if robust_std > 0.5 * period {
        notes.push(format!(
            "the clock offset is poorly determined ({robust:.3} +- {robust_std:.3} s, more than half a drive period): record the drive voltage or start the record before the drive"
        ));
    }
    let mut offset_s = robust;
    for _ in 0..2 {
        offset_s = best_in(&obs, tight, &sigma, window_s, step);
        let raw = obs.raw_residual(tight, offset_s);
        sigma = (0..obs.channels.len())
            .map(|ci| channel_sigma(&obs, &raw, ci, f))
            .collect();
    }
    Ok(Aligned {
        obs,
        sigma,
        robust_offset_s: robust,
        robust_offset_std_s: robust_std,
        onset_offset_s: onset.map_or(f64::NAN, |o| o.offset_s),
        onset_margin: onset.map_or(f64::NAN, |o| o.margin),
        window_s,
        offset_s,
        notes,
    })
}

/// The raw least-squares offset of `traj` inside `window`.
pub(crate) fn best_in(
    obs: &Observations,
    traj: &Trajectory,
    sigma: &[f64],
    window: (f64, f64),
    step: f64,
) -> f64 {
    obs.best_offset(
        traj,
        sigma,
        0.5 * (window.0 + window.1),
        0.5 * (window.1 - window.0).max(0.0),
        step,
    )
}

/// The gain- and trend-free misfit of `traj` at offset `d`: per channel `c`, the residual
/// sum of squares `S_c` (noise units) of `y ~ a s(t - d) + b + c t`; the cost is the
/// profile log-likelihood `sum n_c ln(S_c / n_c)`. Returns it with the degrees of freedom.
/// Only the frames stamped at or before `t_max` count (the onset's early cost, `onset`).
pub(crate) fn robust_cost(
    obs: &Observations,
    traj: &Trajectory,
    sigma: &[f64],
    d: f64,
    t_max: f64,
) -> (f64, usize) {
    let mut total = 0.0;
    let mut dof = 0usize;
    let t_mid = obs.t.first().copied().unwrap_or(0.0);
    for ci in 0..obs.channels.len() {
        let ch = obs.channels[ci];
        // Two regressions on [s, 1, t]: of the values (the level: travel, turns) and of
        // the increments between consecutive frames (where the slow travel becomes a
        // nearly constant rate the intercept and trend absorb, and the flapping and the
        // turns at the input's steps keep their timing).
        let mut level = Normal3::default();
        let mut incr = Normal3::default();
        let mut prev: Option<(f64, f64, f64)> = None;
        for i in 0..obs.len() {
            if obs.ch[i] != ci || obs.t[i] > t_max {
                continue;
            }
            let s = traj.value(ch, obs.t[i] - d) / sigma[ci];
            let y = obs.y[i] / sigma[ci];
            let t = obs.t[i];
            level.add([s, 1.0, t - t_mid], y);
            if let Some((tp, sp, yp)) = prev {
                incr.add([s - sp, 1.0, 0.5 * (t + tp) - t_mid], y - yp);
            }
            prev = Some((t, s, y));
        }
        for nq in [&level, &incr] {
            if nq.n < 4 {
                continue;
            }
            total += nq.profile();
            dof += nq.n - 3;
        }
    }
    (total, dof)
}

/// Accumulated normal equations of a three-column regression.
#[derive(Default)]
struct Normal3 {
    ata: [[f64; 3]; 3],
    aty: [f64; 3],
    yy: f64,
    n: usize,
}

impl Normal3 {
    fn add(&mut self, row: [f64; 3], y: f64) {
        for a in 0..3 {
            for b in 0..3 {
                self.ata[a][b] += row[a] * row[b];
            }
            self.aty[a] += row[a] * y;
        }
        self.yy += y * y;
        self.n += 1;
    }

    /// `n ln(S / n)` of the least-squares fit: the profile `-2 ln L` with an unknown
    /// misfit variance, so a channel the model gets badly wrong (the forward travel of a
    /// vehicle twice as fast) weighs by its own misfit, not by the noise.
    fn profile(&self) -> f64 {
        let coef = solve3(self.ata, self.aty);
        let fitted: f64 = (0..3).map(|a| coef[a] * self.aty[a]).sum();
        let n = self.n as f64;
        let ssr = (self.yy - fitted).max(1e-9 * n);
        n * (ssr / n).ln()
    }
}

/// Solves the 3x3 normal equations (with a tiny ridge, so that a channel the simulation
/// leaves flat gets gain 0 instead of a singular system).
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    let scale = (0..3)
        .map(|i| a[i][i].abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += 1e-12 * scale;
    }
    for k in 0..3 {
        let p = (k..3)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap_or(k);
        a.swap(k, p);
        b.swap(k, p);
        if a[k][k].abs() < 1e-300 {
            continue;
        }
        for i in (k + 1)..3 {
            let m = a[i][k] / a[k][k];
            for j in k..3 {
                a[i][j] -= m * a[k][j];
            }
            b[i] -= m * b[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let s: f64 = ((k + 1)..3).map(|j| a[k][j] * x[j]).sum();
        x[k] = if a[k][k].abs() < 1e-300 {
            0.0
        } else {
            (b[k] - s) / a[k][k]
        };
    }
    x
}

/// The robust offset in `[lo, hi]` and its standard error: a grid of `step`, a parabola
/// through the best grid point and its neighbours.
pub(crate) fn robust_offset(
    obs: &Observations,
    traj: &Trajectory,
    sigma: &[f64],
    lo: f64,
    hi: f64,
    step: f64,
) -> (f64, f64) {
    let n = (((hi - lo) / step).ceil() as usize).max(2);
    let h = (hi - lo) / n as f64;
    let costs: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let d = lo + h * k as f64;
            (d, robust_cost(obs, traj, sigma, d, f64::INFINITY).0)
        })
        .collect();
    let (kb, _) = costs
        .iter()
        .enumerate()
        .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map(|(k, c)| (k, c.1))
        .unwrap_or((0, 0.0));
    // Finer parabola around the grid minimum.
    let d0 = costs[kb].0;
    let hf = 0.25 * h;
    let c = |d: f64| robust_cost(obs, traj, sigma, d, f64::INFINITY);
    let (cm, _) = c(d0);
    let (c_lo, _) = c(d0 - hf);
    let (c_hi, _) = c(d0 + hf);
    let curv = (c_lo - 2.0 * cm + c_hi) / (hf * hf);
    let mut d = d0;
    if curv > 0.0 {
        let shift = -0.5 * (c_hi - c_lo) / (hf * curv);
        if shift.abs() <= hf {
            d = d0 + shift;
        }
    }
    let d = d.clamp(lo, hi);
    // The cost is -2 ln L up to a constant: sigma_d^2 = 2 / cost''.
    let std = if curv > 0.0 {
        (2.0 / curv).sqrt()
    } else {
        hi - lo
    };
    (d, std)
}

/// The noise level of channel `ci` from residuals `raw`, at least the channel's floor:
/// the drive-harmonic window estimate for channels sampled at fewer than eight frames per
/// drive period, the robust second difference otherwise (see `noise`).
pub(crate) fn channel_sigma(obs: &Observations, raw: &[f64], ci: usize, drive_hz: f64) -> f64 {
    let idx = obs.of_channel(ci);
    let t: Vec<f64> = idx.iter().map(|&i| obs.t[i]).collect();
    let r: Vec<f64> = idx.iter().map(|&i| raw[i]).collect();
    let floor = obs.channels[ci].noise_floor();
    let mut dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let sparse = dts
        .get(dts.len() / 2)
        .is_some_and(|dt| *dt * drive_hz > 1.0 / 8.0);
    let est = if sparse {
        noise_sigma_harmonic(&t, &r, drive_hz).or_else(|| noise_sigma(&t, &r))
    } else {
        noise_sigma(&t, &r)
    };
    est.unwrap_or(floor).max(floor)
}

/// Threshold on the held-out excess `SSR/n - 1` for "above noise": three standard
/// deviations of a chi-square with the effective sample size, widened by the uncertainty
/// of the estimated noise level.
pub(crate) fn noise_bound(n_eff: f64, n_sigma: f64) -> f64 {
    3.0 * (2.0 / n_eff.max(1.0) + 3.9 / n_sigma.max(1.0)).sqrt()
}
