//! Does the record start where the scenario starts? A check of the record's frame that no
//! dynamics can fake.
//!
//! The vehicle of a scenario starts at rest at its initial pose (the origin, heading 0,
//! eq 4.1's inertial frame) when the drive starts. Every catalog effect changes forces,
//! moments, the drive or the mass matrix, so it changes the accelerations: the pose it
//! produces departs from the scenario's smoothly, from zero, as the drive runs. A record
//! whose pose at the drive's start is already off is not a dynamics effect at all: the
//! camera's frame is rotated, scaled about another point or shifted against the tank's, or
//! the vehicle was put down elsewhere. A diagnosis that named a dynamics effect for it
//! (a wall whose yaw moment turns the heading in the first seconds, a drive change that
//! makes the positions grow to meet a scaled frame) would be naming a look-alike.
//!
//! The test, on the residual of the model explained so far (the selected effects, or the
//! scenario when none is): over the first seconds after the drive's start (`window_s`),
//! each pose channel (x, y, heading) is fitted twice, with the departure a dynamics effect
//! makes from rest (no pose error and no velocity at the start: `r(t) = c_2 t^2 + c_3 t^3 +
//! a_1 sin wt + b_1 cos wt + a_2 sin 2wt + b_2 cos 2wt`, with the flapping's first two
//! harmonics at the drive frequency `w`, sampled as the camera sampled them), and with a
//! pose error at the start added, `+ r_0`. The likelihood ratio of the two,
//! `(SSR_0 - SSR_1) / s^2` with `s` the larger of the channel's noise level and the larger
//! fit's residual spread, is a chi-square with one degree of freedom when the record
//! starts at rest at the initial pose. Above [`crate::DiagnoseOptions::start_chi2`] on any
//! channel, it does not: the frame is off, or the vehicle moves with the water or the
//! tracker drifts before the drive can have moved it (a velocity at the start biases
//! `r_0` too).

use nalgebra::{DMatrix, DVector};

use crate::measure::Channel;
use crate::observations::Observations;

/// The pose error of the record at the drive's start on one channel.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StartError {
    /// The channel (x, y or heading).
    pub channel: Channel,
    /// The record minus the model at the drive's start, SI (m or rad).
    pub value: f64,
    /// Its standard error, SI.
    pub std: f64,
    /// The likelihood-ratio statistic of the start error (chi-square, 1 dof).
    pub chi2: f64,
}

impl StartError {
    /// "heading_rad +2.31 +- 0.40 deg (chi2 38.2)".
    pub fn describe(&self) -> String {
        let (k, unit) = match self.channel {
            Channel::Heading => (180.0 / std::f64::consts::PI, "deg"),
            _ => (1e3, "mm"),
        };
        format!(
            "{} {:+.2} +- {:.2} {unit} (chi2 {:.1})",
            self.channel.column(),
            k * self.value,
            k * self.std,
            self.chi2
        )
    }
}

/// Seconds after the drive's start that the test looks at: ten seconds, or thirty frames
/// of the channel when that is longer (fewer frames leave the seven coefficients too loose
/// to say anything). The residual of a model that explains the record is noise at any
/// length; the cubic follows what a partial explanation leaves over that span.
fn window_s(obs: &Observations, ci: usize) -> f64 {
    let idx = obs.of_channel(ci);
    let span = match (idx.first(), idx.last()) {
        (Some(&a), Some(&b)) if idx.len() > 1 => obs.t[b] - obs.t[a],
        _ => return 10.0,
    };
    let dt = span / (idx.len() - 1) as f64;
    (30.0 * dt).max(10.0)
}

/// The start error of every pose channel of `obs` with enough values, from the residual
/// `raw` (record minus model) at clock offset `offset_s`, drive frequency `drive_hz` and
/// the channels' noise levels `sigma`.
pub(crate) fn start_errors(
    obs: &Observations,
    raw: &[f64],
    sigma: &[f64],
    offset_s: f64,
    drive_hz: f64,
) -> Vec<StartError> {
    let w = std::f64::consts::TAU * drive_hz;
    let mut out = Vec::new();
    for (ci, &channel) in obs.channels.iter().enumerate() {
        if !matches!(channel, Channel::X | Channel::Y | Channel::Heading) {
            continue;
        }
        let window = window_s(obs, ci);
        let rows: Vec<(f64, f64)> = obs
            .of_channel(ci)
            .into_iter()
            .map(|i| (obs.t[i] - offset_s, raw[i]))
            .filter(|(t, r)| *t >= 0.0 && *t <= window && r.is_finite())
            .collect();
        const P: usize = 7;
        if rows.len() < P + 5 {
            continue;
        }
        // Column 0 is the start error; the rest the departure from rest.
        let design = DMatrix::from_fn(rows.len(), P, |r, c| {
            let t = rows[r].0;
            let u = t / window;
            match c {
                0 => 1.0,
                1 => u * u,
                2 => u * u * u,
                3 => (w * t).sin(),
                4 => (w * t).cos(),
                5 => (2.0 * w * t).sin(),
                _ => (2.0 * w * t).cos(),
            }
        });
        let y = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let Some(full) = lstsq(&design, &y) else {
            continue;
        };
        let Some(rest) = lstsq(&design.columns(1, P - 1).into_owned(), &y) else {
            continue;
        };
        // The larger of the channel's noise level and the fit's own residual spread: a
        // model misfit in the window widens the error rather than raising a false alarm.
        let dof = (rows.len() - P) as f64;
        let spread = (full.ssr / dof).sqrt();
        let s = sigma[ci].max(spread);
        let chi2 = (rest.ssr - full.ssr).max(0.0) / (s * s);
        let std = s * full.var0.sqrt();
        let value = full.coef[0];
        if std > 0.0 && std.is_finite() {
            out.push(StartError {
                channel,
                value,
                std,
                chi2,
            });
        }
    }
    out
}

/// A least-squares fit: coefficients, residual sum of squares and the unscaled variance
/// of the first coefficient.
struct Fit {
    coef: DVector<f64>,
    ssr: f64,
    var0: f64,
}

/// Least squares by SVD. A camera whose rate aliases two harmonics onto one frequency
/// makes two columns equal (3 fps: 2 Hz and 4 Hz both appear at 1 Hz), which only removes
/// a direction; one that aliases a harmonic onto zero (2 fps against a 2 Hz drive samples
/// every stroke at the same phase) makes the flapping a constant the first column cannot
/// be told from: `None` then, the channel says nothing.
fn lstsq(design: &DMatrix<f64>, y: &DVector<f64>) -> Option<Fit> {
    let svd = design.clone().svd(true, true);
    let (u, v_t) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
    let tol = 1e-9 * svd.singular_values.max();
    let mut coef = DVector::<f64>::zeros(design.ncols());
    let mut var0 = 0.0;
    for (k, &sk) in svd.singular_values.iter().enumerate() {
        let v0 = v_t[(k, 0)];
        if sk <= tol {
            if v0.abs() > 1e-6 {
                return None;
            }
            continue;
        }
        coef += v_t.row(k).transpose() * (u.column(k).dot(y) / sk);
        var0 += (v0 / sk).powi(2);
    }
    let ssr = (y - design * &coef).norm_squared();
    Some(Fit { coef, ssr, var0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::MeasuredData;
    use crate::split::Split;

    /// A 3 fps camera record of a vehicle flapping at 2 Hz, its residual `r(t)` plus white
    /// noise, returned with the residual vector as `start_errors` takes it.
    fn residual_record(
        start_heading: f64,
        drift: impl Fn(f64) -> f64,
        seed: u64,
    ) -> (Observations, Vec<f64>) {
        let mut rng = crate::measure::SplitMix64::new(seed);
        let n = 120;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / 3.0).collect();
        // The heading noise of two LEDs 40 mm apart under 0.6 mm of position noise.
        let noise = 0.02;
        let heading: Vec<Option<f64>> = t
            .iter()
            .map(|&t| {
                Some(
                    start_heading
                        + drift(t)
                        + 0.02 * (std::f64::consts::TAU * 2.0 * t + 0.3).sin()
                        + noise * rng.normal(),
                )
            })
            .collect();
        let data =
            MeasuredData::new(t.clone(), vec![("heading_rad".into(), heading)]).expect("data");
        let split = Split::new(0.0, t[n - 1], 6, 1.0);
        let obs = Observations::new(&data, &split);
        let raw = obs.y.clone();
        (obs, raw)
    }

    #[test]
    fn a_rotated_start_is_found_and_a_smooth_departure_is_not() {
        // 4 deg from the first frame: the camera is rotated.
        let (obs, raw) = residual_record(4f64.to_radians(), |_| 0.0, 1);
        let e = start_errors(&obs, &raw, &[0.02], 0.0, 2.0);
        assert_eq!(e.len(), 1);
        assert!(e[0].chi2 > 25.0, "{}", e[0].describe());
        assert!((e[0].value - 4f64.to_radians()).abs() < 3.0 * e[0].std);
        // A turn that starts from zero with the drive (0.1 rad after 3 s, as a bias or a
        // wall makes it) is a dynamics departure, not a start error.
        for seed in 2..12 {
            let (obs, raw) = residual_record(0.0, |t| 0.1 * (1.0 - (-t / 3.0).exp()), seed);
            let e = start_errors(&obs, &raw, &[0.02], 0.0, 2.0);
            assert!(e[0].chi2 < 16.0, "seed {seed}: {}", e[0].describe());
        }
    }

    #[test]
    fn a_camera_that_samples_every_stroke_at_one_phase_says_nothing() {
        // 2 fps against a 2 Hz drive: the flapping is a constant in the record.
        let t: Vec<f64> = (0..60).map(|k| k as f64 / 2.0).collect();
        let heading: Vec<Option<f64>> = t.iter().map(|_| Some(0.05)).collect();
        let data =
            MeasuredData::new(t.clone(), vec![("heading_rad".into(), heading)]).expect("data");
        let obs = Observations::new(&data, &Split::new(0.0, t[59], 6, 1.0));
        let raw = obs.y.clone();
        assert!(start_errors(&obs, &raw, &[0.03], 0.0, 2.0).is_empty());
    }

    #[test]
    fn too_few_frames_in_the_window_say_nothing() {
        let (obs, raw) = residual_record(0.1, |_| 0.0, 3);
        // An offset that puts the drive's start after the record's end.
        assert!(start_errors(&obs, &raw, &[0.03], 100.0, 2.0).is_empty());
    }
}
