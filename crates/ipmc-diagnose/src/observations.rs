//! The measured values flattened into one list of observations (channel, time, value), the
//! split into training and held-out blocks, the bootstrap blocks, and the comparison of a
//! simulated trajectory with them at a clock offset.
//!
//! A value stamped `t` on the recorder's clock is compared with the simulation at
//! `t - offset`, so the simulation is sampled at exactly the instants the instrument
//! sampled the real vehicle: a 2 Hz flapping seen by a 3 fps camera aliases to 1 Hz in
//! both alike. The offset is found by a grid search over the allowed range (the cost is
//! multimodal in the offset, with minima a drive period apart) refined by golden-section
//! search.

use super::split::Split;
use crate::measure::{Channel, MeasuredData, Trajectory};

/// Every measured value as one observation.
#[derive(Debug, Clone)]
pub struct Observations {
    /// The distinct channels, in [`Channel::ALL`] order.
    pub channels: Vec<Channel>,
    /// Channel index (into `channels`) of each observation.
    pub ch: Vec<usize>,
    /// Recorder time of each observation, s.
    pub t: Vec<f64>,
    /// Measured value, SI.
    pub y: Vec<f64>,
    /// Whether the observation is in a training block.
    pub train: Vec<bool>,
    /// Bootstrap block of each observation.
    pub boot_block: Vec<usize>,
    /// Number of bootstrap blocks.
    pub boot_blocks: usize,
}

impl Observations {
    /// Flattens `data` (channel by channel, in time order) and assigns the blocks.
    pub fn new(data: &MeasuredData, split: &Split) -> Self {
        let mut o = Observations {
            channels: data.channels(),
            ch: Vec::new(),
            t: Vec::new(),
            y: Vec::new(),
            train: Vec::new(),
            boot_block: Vec::new(),
            boot_blocks: split.boot_blocks,
        };
        for (ci, ch) in o.channels.clone().into_iter().enumerate() {
            let (t, v) = data.points(ch);
            for (ti, vi) in t.into_iter().zip(v) {
                o.ch.push(ci);
                o.t.push(ti);
                o.y.push(vi);
                o.train.push(split.is_train(ti));
                o.boot_block.push(split.boot_block(ti));
            }
        }
        o
    }

    /// Number of observations.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Indices of the training (`true`) or held-out (`false`) observations.
    pub fn indices(&self, train: bool) -> Vec<usize> {
        (0..self.len())
            .filter(|&i| self.train[i] == train)
            .collect()
    }

    /// Indices of the observations of channel `ci`, in time order.
    pub fn of_channel(&self, ci: usize) -> Vec<usize> {
        (0..self.len()).filter(|&i| self.ch[i] == ci).collect()
    }

    /// The simulated value of every observation at clock offset `offset_s`.
    pub fn predict(&self, traj: &Trajectory, offset_s: f64) -> Vec<f64> {
        (0..self.len())
            .map(|i| traj.value(self.channels[self.ch[i]], self.t[i] - offset_s))
            .collect()
    }

    /// Raw residuals `y - y_sim` (SI) at `offset_s`.
    pub fn raw_residual(&self, traj: &Trajectory, offset_s: f64) -> Vec<f64> {
        self.predict(traj, offset_s)
            .iter()
            .zip(&self.y)
            .map(|(p, y)| y - p)
            .collect()
    }

    /// Noise-normalized residuals `(y - y_sim) / sigma_channel`.
    pub fn normalized(&self, raw: &[f64], sigma: &[f64]) -> Vec<f64> {
        raw.iter()
            .zip(&self.ch)
            .map(|(r, &c)| r / sigma[c])
            .collect()
    }

    /// Normalized sum of squares at `offset_s` over all observations.
    fn cost(&self, traj: &Trajectory, sigma: &[f64], offset_s: f64) -> f64 {
        let mut s = 0.0;
        for i in 0..self.len() {
            let c = self.ch[i];
            let r = (self.y[i] - traj.value(self.channels[c], self.t[i] - offset_s)) / sigma[c];
            s += r * r;
        }
        s
    }

    /// The offset in `[center - half_range, center + half_range]` that minimizes the
    /// normalized sum of squares: a grid of `step_s`, then golden-section search around
    /// the best grid point.
    pub fn best_offset(
        &self,
        traj: &Trajectory,
        sigma: &[f64],
        center_s: f64,
        half_range_s: f64,
        step_s: f64,
    ) -> f64 {
        let n = ((2.0 * half_range_s / step_s).ceil() as usize).max(1);
        let mut best = (center_s, f64::INFINITY);
        for k in 0..=n {
            let d = center_s - half_range_s + 2.0 * half_range_s * k as f64 / n as f64;
            let c = self.cost(traj, sigma, d);
            if c < best.1 {
                best = (d, c);
            }
        }
        if half_range_s == 0.0 {
            return best.0;
        }
        let h = 2.0 * half_range_s / n as f64;
        let (lo, hi) = (center_s - half_range_s, center_s + half_range_s);
        let (mut a, mut b) = ((best.0 - h).max(lo), (best.0 + h).min(hi));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = b - g * (b - a);
        let mut x2 = a + g * (b - a);
        let mut f1 = self.cost(traj, sigma, x1);
        let mut f2 = self.cost(traj, sigma, x2);
        for _ in 0..30 {
            if f1 < f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - g * (b - a);
                f1 = self.cost(traj, sigma, x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (b - a);
                f2 = self.cost(traj, sigma, x2);
            }
        }
        let x = 0.5 * (a + b);
        if self.cost(traj, sigma, x) <= best.1 {
            x
        } else {
            best.0
        }
    }
}
