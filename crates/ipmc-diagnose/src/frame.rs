//! Is the record's whole path turned against the model's? A check of the camera's frame
//! over the whole record, beside the start check (`start_pose`).
//!
//! The vehicle of eq 4.1-4.9 without a wall is the same in every direction: the
//! resistive forces of eq 4.10-4.13, the head drag of eq 4.14-4.20, the electromechanics
//! of eq 2.11 and every catalog effect except `wall_effect` (and a tether's pull towards
//! its anchor) depend on the vehicle's velocities and shape in its own frame, not on the
//! direction it heads in. So a vehicle started at a heading `theta` instead of 0 follows
//! the scenario's path turned by `theta` about the start, with `theta` added to its
//! heading at every instant, and a camera whose frame is turned by `theta` against the
//! tank's (about any point: a turn about the start plus a shift) records exactly that.
//! No dynamics effect makes it: an effect departs from the scenario smoothly from rest
//! (its heading change starts at zero and grows as the drive runs), while a turned frame
//! offsets the heading by `theta` from the first frame and moves the positions sideways in
//! proportion to the distance travelled. The start check sees the first part over the
//! first seconds only, where a heading noise of about a degree (two LEDs 40 mm apart)
//! hides a turn of a few degrees; the whole path sees the second part: a 2 deg turn of a
//! 400 mm path moves its end 14 mm sideways.
//!
//! The test, on the residual of the model explained so far: the rigid motion of the frame
//! `p' = R(theta) p + s`, `psi' = psi + theta` (three parameters: `theta` and the shift
//! `s`, so that the camera's centre of rotation does not matter) is fitted by weighted
//! Gauss-Newton to the training blocks of the pose channels (x, y, heading), with the
//! model's own positions as the lever arms, and scored on the held-out blocks: the
//! held-out sum of squares (noise units) it removes is the evidence that the frame is off.
//! Fitted on one half and scored on the other, a frame error the record does not carry
//! removes nothing on average (the fitted noise adds to the held-out sum).

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use crate::measure::Channel;
use crate::observations::Observations;

/// The rigid frame motion that best explains a residual.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FrameFit {
    /// Turn of the record's frame against the model's, rad (positive counter-clockwise).
    pub rotation_rad: f64,
    /// Its standard error, rad (white-noise value; the caller widens it by the residual's
    /// effective sample size).
    pub rotation_std_rad: f64,
    /// The shift of the frame after the turn about the model's origin, m.
    pub shift_m: (f64, f64),
    /// The held-out sum of squares (noise units) the frame motion removes; negative when
    /// it fits only noise.
    pub heldout_gain: f64,
    /// The held-out sum of squares of the pose channels before it, noise units.
    pub heldout_before: f64,
    /// The residual after the frame motion (`raw` with the pose rows moved), SI.
    pub raw_after: Vec<f64>,
    /// The turn from the positions alone and its standard error, rad (`None` when they
    /// cannot fix it).
    pub path_rad: Option<(f64, f64)>,
    /// The turn from the heading alone (its mean offset) and its standard error, rad
    /// (`None` without a heading channel).
    pub heading_rad: Option<(f64, f64)>,
}

/// One pose observation: its channel, the model's head position at its instant, the
/// residual (record minus model) and the channel's noise level.
struct Row {
    index: usize,
    channel: Channel,
    train: bool,
    x_m: f64,
    y_m: f64,
    raw: f64,
    sigma: f64,
}

impl Row {
    /// The residual after the frame motion `b = (theta, s_x, s_y)`, noise units, and its
    /// derivative with respect to `b`.
    fn residual(&self, b: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (s, c) = b[0].sin_cos();
        let (r, d) = match self.channel {
            // record = R p_m + s_x: raw + x_m - (c x_m - s y_m + s_x)
            Channel::X => (
                self.raw + self.x_m - (c * self.x_m - s * self.y_m + b[1]),
                Vector3::new(-(s * self.x_m + c * self.y_m), 1.0, 0.0),
            ),
            Channel::Y => (
                self.raw + self.y_m - (s * self.x_m + c * self.y_m + b[2]),
                Vector3::new(c * self.x_m - s * self.y_m, 0.0, 1.0),
            ),
            _ => (self.raw - b[0], Vector3::new(1.0, 0.0, 0.0)),
        };
        (r / self.sigma, d / self.sigma)
    }
}

/// The pose rows of `obs` whose instant has the model's x and y (both are needed for the
/// lever arm of a turn).
fn rows(obs: &Observations, raw: &[f64], sigma: &[f64]) -> Vec<Row> {
    let key = |t: f64| t.to_bits();
    let mut model: HashMap<u64, (Option<f64>, Option<f64>)> = HashMap::new();
    for i in 0..obs.len() {
        let m = obs.y[i] - raw[i];
        if !m.is_finite() {
            continue;
        }
        let e = model.entry(key(obs.t[i])).or_default();
        match obs.channels[obs.ch[i]] {
            Channel::X => e.0 = Some(m),
            Channel::Y => e.1 = Some(m),
            _ => {}
        }
    }
    (0..obs.len())
        .filter_map(|i| {
            let ci = obs.ch[i];
            let channel = obs.channels[ci];
            if !matches!(channel, Channel::X | Channel::Y | Channel::Heading)
                || !raw[i].is_finite()
                || sigma[ci].is_nan()
                || sigma[ci] <= 0.0
            {
                return None;
            }
            let &(Some(x_m), Some(y_m)) = model.get(&key(obs.t[i]))? else {
                return None;
            };
            Some(Row {
                index: i,
                channel,
                train: obs.train[i],
                x_m,
                y_m,
                raw: raw[i],
                sigma: sigma[ci],
            })
        })
        .collect()
}

/// Gauss-Newton for the frame motion on `rows`: the turn is a few degrees at most, so
/// the linearization at zero is nearly exact and three steps settle it to round-off.
/// Returns the motion and its covariance (noise units).
fn gauss_newton<'a>(
    rows: impl Iterator<Item = &'a Row> + Clone,
) -> Option<(Vector3<f64>, Matrix3<f64>)> {
    let mut b = Vector3::zeros();
    let mut normal = Matrix3::zeros();
    for _ in 0..3 {
        let mut g = Vector3::zeros();
        normal = Matrix3::zeros();
        for row in rows.clone() {
            let (r, d) = row.residual(&b);
            normal += d * d.transpose();
            g += d * r;
        }
        b += normal.cholesky()?.solve(&g);
        if !b.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    Some((b, normal.try_inverse()?))
}

/// The frame motion of the residual `raw` (record minus model) of `obs`, with the
/// channels' noise levels `sigma`; `None` without enough pose values on both halves.
pub(crate) fn frame_fit(obs: &Observations, raw: &[f64], sigma: &[f64]) -> Option<FrameFit> {
    let rows = rows(obs, raw, sigma);
    let n_train = rows.iter().filter(|r| r.train).count();
    if n_train < 10 || rows.len() - n_train < 10 {
        return None;
    }
    let (b, covariance) = gauss_newton(rows.iter().filter(|r| r.train))?;
    let zero = Vector3::zeros();
    let held = rows.iter().filter(|r| !r.train);
    let (before, after) = held.fold((0.0, 0.0), |(a0, a1), row| {
        (
            a0 + row.residual(&zero).0.powi(2),
            a1 + row.residual(&b).0.powi(2),
        )
    });
    let mut raw_after = raw.to_vec();
    for row in &rows {
        raw_after[row.index] = row.residual(&b).0 * row.sigma;
    }
    // The two halves of a turn over all values: the path's (x and y, with the shift) and
    // the heading's (its mean offset). A turned frame gives both the same angle; a
    // sideways drift the turn fits in the positions leaves the heading where it was.
    let path = gauss_newton(rows.iter().filter(|r| r.channel != Channel::Heading))
        .map(|(b, c)| (b[0], c[(0, 0)].max(0.0).sqrt()));
    let heading = {
        let (mut num, mut den) = (0.0, 0.0);
        for row in rows.iter().filter(|r| r.channel == Channel::Heading) {
            let (r, d) = row.residual(&zero);
            num += d[0] * r;
            den += d[0] * d[0];
        }
        (den > 0.0).then(|| (num / den, den.recip().sqrt()))
    };
    Some(FrameFit {
        raw_after,
        rotation_rad: b[0],
        rotation_std_rad: covariance[(0, 0)].max(0.0).sqrt(),
        shift_m: (b[1], b[2]),
        heldout_gain: before - after,
        heldout_before: before,
        path_rad: path,
        heading_rad: heading,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::{MeasuredData, SplitMix64};
    use crate::split::Split;

    /// A 3 fps record of a vehicle swimming along x at 10 mm/s with a 2 Hz sideways
    /// flapping, its frame turned by `turn_rad` about the point (0.05, 0.02) m, and the
    /// residual against the unturned model, with 0.6 mm of position noise and the heading
    /// noise of two LEDs 40 mm apart.
    fn turned_record(turn_rad: f64, seed: u64) -> (Observations, Vec<f64>, Vec<f64>) {
        let mut rng = SplitMix64::new(seed);
        let n = 150;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / 3.0).collect();
        let model = |t: f64| {
            let w = std::f64::consts::TAU * 2.0;
            (0.01 * t, 0.003 * (w * t).sin(), 0.05 * (w * t).cos())
        };
        let (sp, sh) = (0.6e-3, 0.02);
        let (s, c) = turn_rad.sin_cos();
        let centre = (0.05, 0.02);
        let mut columns: [Vec<Option<f64>>; 3] = Default::default();
        let mut raw = Vec::new();
        let mut model_values: [Vec<f64>; 3] = Default::default();
        for &tk in &t {
            let (x, y, h) = model(tk);
            let (dx, dy) = (x - centre.0, y - centre.1);
            let rec = [
                centre.0 + c * dx - s * dy + sp * rng.normal(),
                centre.1 + s * dx + c * dy + sp * rng.normal(),
                h + turn_rad + sh * rng.normal(),
            ];
            for (k, (v, m)) in rec.iter().zip([x, y, h]).enumerate() {
                columns[k].push(Some(*v));
                model_values[k].push(m);
            }
        }
        let [xs, ys, hs] = columns;
        let data = MeasuredData::new(
            t.clone(),
            vec![
                ("x_m".into(), xs),
                ("y_m".into(), ys),
                ("heading_rad".into(), hs),
            ],
        )
        .expect("data");
        let split = Split::new(0.0, t[n - 1], 6, 1.0);
        let obs = Observations::new(&data, &split);
        for i in 0..obs.len() {
            let k = match obs.channels[obs.ch[i]] {
                Channel::X => 0,
                Channel::Y => 1,
                _ => 2,
            };
            let j = t.iter().position(|&tj| tj == obs.t[i]).unwrap();
            raw.push(obs.y[i] - model_values[k][j]);
        }
        let sigma: Vec<f64> = obs
            .channels
            .iter()
            .map(|c| if *c == Channel::Heading { sh } else { sp })
            .collect();
        (obs, raw, sigma)
    }

    #[test]
    fn a_turned_frame_is_found_with_its_angle_over_the_whole_path() {
        // 1.5 deg: below what the heading alone shows in a few seconds (0.02 rad of
        // heading noise per frame), 13 mm sideways at the end of the 500 mm path.
        let turn = 1.5f64.to_radians();
        for seed in 1..6 {
            let (obs, raw, sigma) = turned_record(turn, seed);
            let f = frame_fit(&obs, &raw, &sigma).expect("enough rows");
            let err = f.rotation_rad - turn;
            assert!(
                err.abs() < 4.0 * f.rotation_std_rad && f.rotation_std_rad < 0.05f64.to_radians(),
                "seed {seed}: {f:?}"
            );
            // The rest of the residual is noise; the turn was nearly all of the gap.
            assert!(
                f.heldout_gain > 0.9 * (f.heldout_before - 230.0),
                "seed {seed}: {f:?}"
            );
            assert!(f.heldout_gain > 1000.0, "seed {seed}: {f:?}");
        }
    }

    #[test]
    fn an_unturned_frame_gains_only_noise() {
        for seed in 1..21 {
            let (obs, raw, sigma) = turned_record(0.0, seed);
            let f = frame_fit(&obs, &raw, &sigma).expect("enough rows");
            // Three parameters fitted on the training half remove at most a few noise
            // units from the held-out half (a chi-square with three degrees of freedom
            // exceeds 16 once in a thousand).
            assert!(f.heldout_gain < 16.0, "seed {seed}: {f:?}");
            assert!(
                f.rotation_rad.abs() < 5.0 * f.rotation_std_rad,
                "seed {seed}: {f:?}"
            );
        }
    }
}
