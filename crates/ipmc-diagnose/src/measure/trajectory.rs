//! A simulation's output on a uniform time grid, as a function of time for every channel.
//!
//! Instruments sample at their own instants (a 3 fps camera, a 50 Hz ammeter) shifted by
//! an unknown clock offset, so the trajectory is interpolated: the head's position and
//! heading by cubic Hermite polynomials through the values and the simulated velocities
//! (`x'`, `y'`, `Phi_1'`; fourth-order accurate, a relative error below 1e-4 for the 2 Hz
//! flapping at a 50 Hz grid), everything else linearly. Before the first sample (a record
//! that starts before the drive) the vehicle is at rest in its first sample; after the
//! last one the last sample is held. The period-mean speed is the centred moving average
//! of `v_h` over one drive period, the averaged speed of the seed's fig 6.3.

use super::{Channel, MeasureError};
use ipmc_model::dynamics::Sample;

/// Column indices of the stored series.
const X: usize = 0;
const Y: usize = 1;
const HEADING: usize = 2;
const VX: usize = 3;
const VY: usize = 4;
const YAW_RATE: usize = 5;
const SPEED: usize = 6;
const MEAN_SPEED: usize = 7;
const TIP_X: usize = 8;
const TIP_Y: usize = 9;
const CURRENT: usize = 10;
const FORCE: usize = 11;
const VOLTAGE: usize = 12;
const COLUMNS: usize = 13;

/// Simulated samples on a uniform grid, interpolated per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    t0_s: f64,
    dt_s: f64,
    columns: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The trajectory of `samples` (uniformly spaced, as the simulator's fixed-rate output
    /// gives them). `fin_length_m` converts the moment to the blocking force (eq 3.21) and
    /// `frequency_hz` sets the period of the mean speed.
    pub fn from_samples(
        samples: &[Sample],
        fin_length_m: f64,
        frequency_hz: f64,
    ) -> Result<Self, MeasureError> {
        if samples.len() < 2 {
            return Err(MeasureError::Trajectory(format!(
                "{} samples; at least 2 are needed",
                samples.len()
            )));
        }
        let t0 = samples[0].t_s;
        let dt = samples[1].t_s - t0;
        if dt.is_nan() || dt <= 0.0 {
            return Err(MeasureError::Trajectory(format!(
                "the first two samples are at {} and {} s",
                t0, samples[1].t_s
            )));
        }
        for (k, s) in samples.iter().enumerate() {
            let expect = t0 + k as f64 * dt;
            if (s.t_s - expect).abs() > 1e-6 * dt.max(1e-9) + 1e-9 * expect.abs() {
                return Err(MeasureError::Trajectory(format!(
                    "sample {k} is at {} s, off the uniform grid ({expect} s)",
                    s.t_s
                )));
            }
        }
        let mut columns: Vec<Vec<f64>> = (0..COLUMNS)
            .map(|_| Vec::with_capacity(samples.len()))
            .collect();
        for s in samples {
            let row = [
                s.x_m,
                s.y_m,
                s.heading_rad,
                s.vx_mps,
                s.vy_mps,
                s.yaw_rate_rad_s,
                s.speed_mps,
                0.0,
                s.tip.x,
                s.tip.y,
                s.current_a,
                1.5 * s.moment_nm / fin_length_m,
                s.voltage_v,
            ];
            for (c, v) in columns.iter_mut().zip(row) {
                c.push(v);
            }
        }
        // Centred moving average over one period (a shorter, still centred window at the
        // ends).
        let half = ((0.5 / frequency_hz.max(1e-6)) / dt).round() as usize;
        let speed = &columns[SPEED];
        let n = speed.len();
        let mut prefix = vec![0.0; n + 1];
        for k in 0..n {
            prefix[k + 1] = prefix[k] + speed[k];
        }
        let mean: Vec<f64> = (0..n)
            .map(|k| {
                let h = half.min(k).min(n - 1 - k);
                (prefix[k + h + 1] - prefix[k - h]) / (2 * h + 1) as f64
            })
            .collect();
        columns[MEAN_SPEED] = mean;
        Ok(Self {
            t0_s: t0,
            dt_s: dt,
            columns,
        })
    }

    /// Time of the first sample, s.
    pub fn start_s(&self) -> f64 {
        self.t0_s
    }

    /// Time of the last sample, s.
    pub fn end_s(&self) -> f64 {
        self.t0_s + (self.len() - 1) as f64 * self.dt_s
    }

    /// Grid spacing, s.
    pub fn step_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    /// Whether there are no samples (never true for a built trajectory).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn locate(&self, t_s: f64) -> (usize, f64) {
        let n = self.len();
        let x = ((t_s - self.t0_s) / self.dt_s).clamp(0.0, (n - 1) as f64);
        let k = (x.floor() as usize).min(n - 2);
        (k, x - k as f64)
    }

    fn column_of(ch: Channel) -> (usize, Option<usize>) {
        match ch {
            Channel::X => (X, Some(VX)),
            Channel::Y => (Y, Some(VY)),
            Channel::Heading => (HEADING, Some(YAW_RATE)),
            Channel::Speed => (SPEED, None),
            Channel::MeanSpeed => (MEAN_SPEED, None),
            Channel::TipX => (TIP_X, None),
            Channel::TipY => (TIP_Y, None),
            Channel::Current => (CURRENT, None),
            Channel::Force => (FORCE, None),
            Channel::Voltage => (VOLTAGE, None),
        }
    }

    /// The channel's value at `t_s` (simulation time).
    pub fn value(&self, ch: Channel, t_s: f64) -> f64 {
        let (k, th) = self.locate(t_s);
        let (c, d) = Self::column_of(ch);
        let v = &self.columns[c];
        match d {
            Some(dc) => {
                let dv = &self.columns[dc];
                let h = self.dt_s;
                let (t2, t3) = (th * th, th * th * th);
                let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
                let h10 = t3 - 2.0 * t2 + th;
                let h01 = -2.0 * t3 + 3.0 * t2;
                let h11 = t3 - t2;
                h00 * v[k] + h10 * h * dv[k] + h01 * v[k + 1] + h11 * h * dv[k + 1]
            }
            None => v[k] + th * (v[k + 1] - v[k]),
        }
    }

    /// The channel's time derivative at `t_s`, per second (zero outside the grid, where the
    /// value is held).
    pub fn derivative(&self, ch: Channel, t_s: f64) -> f64 {
        if t_s < self.t0_s || t_s > self.end_s() {
            return 0.0;
        }
        let (k, th) = self.locate(t_s);
        let (c, d) = Self::column_of(ch);
        match d {
            Some(dc) => {
                let dv = &self.columns[dc];
                dv[k] + th * (dv[k + 1] - dv[k])
            }
            None => {
                let v = &self.columns[c];
                (v[k + 1] - v[k]) / self.dt_s
            }
        }
    }

    /// `self + (plus - minus)`, column by column: the numerical-error correction of a
    /// loosely integrated run by the difference of a tight and a loose run of the same
    /// model. All three must share the grid.
    pub fn corrected(&self, plus: &Trajectory, minus: &Trajectory) -> Result<Self, MeasureError> {
        for o in [plus, minus] {
            if o.len() != self.len()
                || (o.t0_s - self.t0_s).abs() > 1e-9
                || (o.dt_s - self.dt_s).abs() > 1e-12
            {
                return Err(MeasureError::Trajectory(
                    "trajectories on different grids cannot be combined".into(),
                ));
            }
        }
        let columns = self
            .columns
            .iter()
            .zip(&plus.columns)
            .zip(&minus.columns)
            .map(|((a, p), m)| {
                a.iter()
                    .zip(p)
                    .zip(m)
                    .map(|((a, p), m)| a + p - m)
                    .collect()
            })
            .collect();
        Ok(Self {
            t0_s: self.t0_s,
            dt_s: self.dt_s,
            columns,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_model::math::Vec2;

    fn sample(t: f64) -> Sample {
        let w = std::f64::consts::TAU * 2.0;
        Sample {
            t_s: t,
            x_m: 0.01 * t + 0.001 * (w * t).sin(),
            y_m: 0.0,
            heading_rad: 0.05 * (w * t).cos(),
            vx_mps: 0.01 + 0.001 * w * (w * t).cos(),
            vy_mps: 0.0,
            speed_mps: 0.01 + 0.002 * (2.0 * w * t).sin(),
            yaw_rate_rad_s: -0.05 * w * (w * t).sin(),
            voltage_v: 4.0 * (w * t).sin(),
            current_a: 0.1 * (w * t).cos(),
            moment_nm: 1e-4,
            tip: Vec2::new(-0.078, 0.003 * (w * t).sin()),
            nodes: vec![],
            tip_body: Vec2::zeros(),
        }
    }

    #[test]
    fn hermite_interpolation_of_the_pose_is_accurate() {
        let s: Vec<Sample> = (0..=500).map(|k| sample(k as f64 / 50.0)).collect();
        let tr = Trajectory::from_samples(&s, 0.043, 2.0).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..997 {
            let t = 0.0123 + k as f64 * 0.01;
            let e = sample(t);
            worst = worst.max((tr.value(Channel::X, t) - e.x_m).abs());
            worst = worst.max((tr.value(Channel::Heading, t) - e.heading_rad).abs() * 0.02);
        }
        // 1e-4 of the 1 mm wiggle.
        assert!(worst < 1e-7, "{worst}");
        // The period-mean speed removes the 4 Hz ripple.
        assert!((tr.value(Channel::MeanSpeed, 5.0) - 0.01).abs() < 1e-4);
        // Blocking force of eq 3.21: f = 3 u / (2 L).
        assert!((tr.value(Channel::Force, 1.0) - 1.5e-4 / 0.043).abs() < 1e-12);
        // Held before the start and after the end.
        assert_eq!(tr.value(Channel::X, -1.0), s[0].x_m);
        assert_eq!(tr.derivative(Channel::X, -1.0), 0.0);
        assert!((tr.derivative(Channel::X, 2.0) - sample(2.0).vx_mps).abs() < 1e-9);
        let mut bad = s.clone();
        bad[3].t_s += 0.001;
        assert!(Trajectory::from_samples(&bad, 0.043, 2.0).is_err());
    }
}
