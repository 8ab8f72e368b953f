//! What every stage of a diagnosis shares: the experiment, the observations with their
//! noise levels, the scenario's own runs, and the accounting of simulations.
//!
//! Fits integrate with loose tolerances (fast); a loose run's numerical error is removed
//! by adding the difference between a tight and a loose run of the scenario as given
//! (`Trajectory::corrected`). The error varies slowly with the parameters, so the
//! correction leaves the fits free of a systematic gap that a candidate effect could
//! otherwise "explain".

use std::sync::atomic::{AtomicUsize, Ordering};

use super::experiment::Experiment;
use super::observations::Observations;
use super::{DiagnoseError, DiagnoseOptions, Progress};
use crate::measure::Trajectory;
use ipmc_model::effects::EffectConfig;

/// A trajectory compared with the record.
#[derive(Debug, Clone)]
pub struct Evaluated {
    /// The clock offset that fits best, s.
    pub offset_s: f64,
    /// Raw residuals `y - y_sim` of every observation, SI.
    pub raw: Vec<f64>,
}

/// Shared state of one diagnosis.
pub struct Context<'a> {
    pub exp: &'a Experiment,
    pub obs: Observations,
    pub options: &'a DiagnoseOptions,
    pub progress: &'a dyn Progress,
    /// Noise level per channel (index as in `obs.channels`), SI.
    pub sigma: Vec<f64>,
    /// Simulation end, s.
    pub horizon_s: f64,
    /// The scenario as given, tight tolerances.
    pub tight_base: Trajectory,
    /// The scenario as given, loose tolerances.
    pub loose_base: Trajectory,
    /// Offset of the scenario as given, s.
    pub offset0_s: f64,
    /// The window every candidate's offset is searched in (around the robust offset of
    /// `align`), s.
    pub offset_window_s: (f64, f64),
    /// Simulations run so far.
    pub simulations: AtomicUsize,
}

impl std::fmt::Debug for Context<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("observations", &self.obs.len())
            .field("sigma", &self.sigma)
            .field("offset0_s", &self.offset0_s)
            .finish()
    }
}

impl Context<'_> {
    /// A loose run with `extra` effects, corrected by the scenario's tight-minus-loose
    /// difference.
    pub fn run_loose(&self, extra: &[EffectConfig]) -> Result<Trajectory, DiagnoseError> {
        self.simulations.fetch_add(1, Ordering::Relaxed);
        super::engine::corrected_run(
            self.exp,
            extra,
            self.options,
            self.horizon_s,
            &self.tight_base,
            &self.loose_base,
        )
    }

    /// A tight run with `extra` effects.
    pub fn run_tight(&self, extra: &[EffectConfig]) -> Result<Trajectory, DiagnoseError> {
        self.simulations.fetch_add(1, Ordering::Relaxed);
        self.exp.simulate(
            extra,
            &self.options.check_solver,
            self.horizon_s,
            self.options.trajectory_rate_hz,
        )
    }

    /// The noise level of every channel, in SI and display units, for the reports.
    pub fn channel_noise(&self) -> Vec<crate::report::ChannelNoise> {
        self.obs
            .channels
            .iter()
            .zip(&self.sigma)
            .map(|(c, s)| crate::report::ChannelNoise {
                channel: c.column().into(),
                sigma: *s,
                sigma_display: s * c.display_unit().1,
                unit: c.display_unit().0.into(),
            })
            .collect()
    }

    /// Compares `traj` with the record at its best clock offset within the alignment's
    /// window. Every candidate gets its own offset: a model with a gap (a vehicle too
    /// slow) is best aligned at a biased offset, and the right effect must not be judged
    /// at that bias; the window (a little over a drive period each side of the robust
    /// offset, see `align`) keeps a wrong model from choosing a basin periods away.
    pub fn evaluate(&self, traj: &Trajectory) -> Evaluated {
        let step = super::align::offset_step(self.exp.frequency_hz());
        let offset_s =
            super::align::best_in(&self.obs, traj, &self.sigma, self.offset_window_s, step);
        Evaluated {
            offset_s,
            raw: self.obs.raw_residual(traj, offset_s),
        }
    }

    /// Compares `traj` with the record at its best clock offset within `half_range_s` of
    /// `center_s` (clamped to the options' range).
    pub fn evaluate_near(&self, traj: &Trajectory, center_s: f64, half_range_s: f64) -> Evaluated {
        let step = (0.04 / self.exp.frequency_hz()).min(0.02);
        let lo = (center_s - half_range_s).max(self.offset_window_s.0);
        let hi = (center_s + half_range_s).min(self.offset_window_s.1);
        let offset_s = self.obs.best_offset(
            traj,
            &self.sigma,
            0.5 * (lo + hi),
            0.5 * (hi - lo).max(0.0),
            step,
        );
        Evaluated {
            offset_s,
            raw: self.obs.raw_residual(traj, offset_s),
        }
    }

    /// Noise-normalized sum of squares of `raw` over the training (`Some(true)`), held-out
    /// (`Some(false)`) or all (`None`) observations.
    pub fn ssr(&self, raw: &[f64], part: Option<bool>) -> f64 {
        raw.iter()
            .enumerate()
            .filter(|(i, _)| part.is_none_or(|p| self.obs.train[*i] == p))
            .map(|(i, r)| (r / self.sigma[self.obs.ch[i]]).powi(2))
            .sum()
    }

    /// Observations in a part.
    pub fn count(&self, part: Option<bool>) -> usize {
        self.obs
            .train
            .iter()
            .filter(|t| part.is_none_or(|p| **t == p))
            .count()
    }

    /// `n_eff / n` of the normalized residual over `part`, channel by channel in time
    /// order, weighted by each channel's count.
    pub fn effective_fraction(&self, raw: &[f64], part: Option<bool>) -> f64 {
        let mut total = 0.0;
        let mut n = 0usize;
        for ci in 0..self.obs.channels.len() {
            let e: Vec<f64> = self
                .obs
                .of_channel(ci)
                .into_iter()
                .filter(|&i| part.is_none_or(|p| self.obs.train[i] == p))
                .map(|i| raw[i] / self.sigma[ci])
                .collect();
            if e.is_empty() {
                continue;
            }
            total += super::noise::effective_fraction(&e) * e.len() as f64;
            n += e.len();
        }
        if n > 0 {
            total / n as f64
        } else {
            1.0
        }
    }

    /// Announces a simulation to the progress display.
    pub fn tick(&self) {
        self.progress.step();
    }
}
