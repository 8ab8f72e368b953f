//! The overhead camera in the tracking loop (`--track-camera`, issue 13 item 5): the
//! seed's rig closes the speed and heading loops on a video system at 3 frames/s (ch
//! 4.5-4.6, 6.4). At every frame time `k / fps` the head's pose is captured with the noise
//! of `ipmc simulate --measure camera:...` (position noise per axis, the heading's from
//! the LED baseline, lost frames), and it reaches the controller `latency_s` later. The
//! loop then sees only the frames delivered: the line-of-sight law's position and the
//! heading as the mean of the last second of frames, and a speed from the displacement
//! over the last second (the stroke's wobble averages out, see [`LoopCamera::latest`]).

use std::collections::VecDeque;

use ipmc_diagnose::measure::{Instrument, MeasureSpec, SplitMix64};

/// A frame as the loop receives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Capture time, s.
    pub t_s: f64,
    /// Head centre of mass, m.
    pub x_m: f64,
    /// Head centre of mass, m.
    pub y_m: f64,
    /// Head yaw, rad.
    pub heading_rad: f64,
}

/// Speed is measured over at least this span of frames, s (two strokes at 2 Hz).
const SPEED_SPAN_S: f64 = 1.0;

/// The heading gains of the default PI law when the loop runs on the camera (a scenario's
/// own `controller:` is used as given), V/rad and V/(rad s). The ch 7 gains (50 and 10,
/// tuned on the 20 Hz true heading) limit-cycle behind the camera's delay (0.33 s latency
/// plus the 1 s frame mean). Chosen on the seven plannable tuning maps at 3 fps, 0.5 mm
/// (`docs/planning-evidence.md`, "The camera loop's heading gains"): K_phi = 50 reached
/// none; 16 reached 4 within 2 cm and 10 deg with 18-23 mm of cross-track, touching on
/// all; 4, 6 and 8 reached 5 with 2-12 mm, touching on 5, 4 and 7 of them. 6 (with the
/// ch 7 ratio K_i = K_phi / 5) is the best of that plateau.
pub const CAMERA_HEADING_GAIN_V_PER_RAD: f64 = 6.0;
/// See [`CAMERA_HEADING_GAIN_V_PER_RAD`].
pub const CAMERA_HEADING_INTEGRAL_GAIN_V_PER_RAD_S: f64 = 1.2;

/// The default controller of a camera loop: the ch 7 PI law with the camera's heading
/// gains.
pub fn camera_loop_pi() -> ipmc_control::speed_yaw::PiConfig {
    ipmc_control::speed_yaw::PiConfig {
        heading_gain_v_per_rad: CAMERA_HEADING_GAIN_V_PER_RAD,
        heading_integral_gain_v_per_rad_s: CAMERA_HEADING_INTEGRAL_GAIN_V_PER_RAD_S,
        ..Default::default()
    }
}

/// The camera model between the simulated vehicle and the controller.
#[derive(Debug)]
pub struct LoopCamera {
    spec: MeasureSpec,
    latency_s: f64,
    rng: SplitMix64,
    next_frame: u64,
    /// Captured, not yet delivered.
    in_flight: VecDeque<Frame>,
    /// Delivered, newest last, over the speed span.
    delivered: VecDeque<Frame>,
    /// Frames captured.
    pub captured: usize,
    /// Frames lost (`drop`).
    pub lost: usize,
}

impl LoopCamera {
    /// A camera from a `camera:...` spec and a latency (s).
    pub fn new(spec: MeasureSpec, latency_s: f64) -> anyhow::Result<Self> {
        if spec.instrument != Instrument::Camera {
            anyhow::bail!(
                "--track-camera needs a `camera:` spec (e.g. camera:fps=3,noise_mm=0.5), not `{}:`",
                spec.instrument.name()
            );
        }
        if !(latency_s.is_finite() && latency_s >= 0.0) {
            anyhow::bail!("--camera-latency-s {latency_s}: must be a time >= 0 in seconds");
        }
        Ok(Self {
            rng: SplitMix64::new(spec.seed),
            spec,
            latency_s,
            next_frame: 0,
            in_flight: VecDeque::new(),
            delivered: VecDeque::new(),
            captured: 0,
            lost: 0,
        })
    }

    /// Frame rate, Hz.
    pub fn fps(&self) -> f64 {
        self.spec.rate_hz
    }

    /// Latency, s.
    pub fn latency_s(&self) -> f64 {
        self.latency_s
    }

    /// Feeds one true sample (time, x, y, heading); returns true when a new frame was
    /// delivered at or before `t_s`.
    pub fn push(&mut self, t_s: f64, x_m: f64, y_m: f64, heading_rad: f64) -> bool {
        let period = 1.0 / self.spec.rate_hz;
        while self.next_frame as f64 * period <= t_s + 1e-9 {
            self.next_frame += 1;
            self.captured += 1;
            if self.spec.drop > 0.0 && self.rng.uniform() < self.spec.drop {
                self.lost += 1;
                continue;
            }
            let n = self.spec.noise;
            self.in_flight.push_back(Frame {
                t_s,
                x_m: x_m + n * self.rng.normal(),
                y_m: y_m + n * self.rng.normal(),
                heading_rad: heading_rad + self.spec.heading_noise_rad * self.rng.normal(),
            });
        }
        let mut fresh = false;
        while self
            .in_flight
            .front()
            .is_some_and(|f| f.t_s + self.latency_s <= t_s + 1e-9)
        {
            let f = self.in_flight.pop_front().expect("checked");
            self.delivered.push_back(f);
            fresh = true;
        }
        let newest = self.delivered.back().map_or(f64::NEG_INFINITY, |f| f.t_s);
        while self.delivered.len() > 2 && self.delivered[1].t_s <= newest - SPEED_SPAN_S {
            self.delivered.pop_front();
        }
        fresh
    }

    /// The pose the loop uses: the mean of the frames delivered over the last second,
    /// stamped with the newest capture time. At 3 fps those are three frames whose phases
    /// of the 2 Hz stroke are 0, 240 and 120 deg apart, so the head's yaw wobble (about
    /// +/-1.5 deg), which a single frame aliases to 1 Hz, cancels.
    pub fn latest(&self) -> Option<Frame> {
        let newest = self.delivered.back()?;
        let recent: Vec<&Frame> = self
            .delivered
            .iter()
            .filter(|f| f.t_s > newest.t_s - SPEED_SPAN_S + 1e-9)
            .collect();
        let k = recent.len() as f64;
        Some(Frame {
            t_s: newest.t_s,
            x_m: recent.iter().map(|f| f.x_m).sum::<f64>() / k,
            y_m: recent.iter().map(|f| f.y_m).sum::<f64>() / k,
            heading_rad: recent.iter().map(|f| f.heading_rad).sum::<f64>() / k,
        })
    }

    /// Speed over the delivered frames of the last second, m/s (`None` before two).
    pub fn speed_mps(&self) -> Option<f64> {
        let (a, b) = (self.delivered.front()?, self.delivered.back()?);
        let dt = b.t_s - a.t_s;
        (dt > 0.0).then(|| ((b.x_m - a.x_m).powi(2) + (b.y_m - a.y_m).powi(2)).sqrt() / dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_arrive_at_the_frame_rate_after_the_latency() {
        let spec: MeasureSpec = "camera:fps=2,noise_mm=0".parse().unwrap();
        let mut cam = LoopCamera::new(spec, 0.25).unwrap();
        let mut delivered = Vec::new();
        for i in 0..=300 {
            // 1 cm/s along x, sampled at 100 Hz.
            let t = i as f64 * 0.01;
            if cam.push(t, 0.01 * t, 0.0, 0.0) {
                delivered.push((t, cam.latest().unwrap().t_s));
            }
        }
        // Frames at 0, 0.5, ..., 2.5 s, each 0.25 s late (3.0 s is still in flight).
        assert_eq!(delivered.len(), 6);
        for (k, (t_got, t_cap)) in delivered.iter().enumerate() {
            assert!((t_cap - 0.5 * k as f64).abs() < 1e-9);
            assert!(*t_got <= 3.0);
            assert!((t_got - t_cap - 0.25).abs() < 0.011);
        }
        assert!((cam.speed_mps().unwrap() - 0.01).abs() < 1e-12);
        // The pose is the mean of the frames of the last second (2.0 s and 2.5 s).
        assert!((cam.latest().unwrap().x_m - 0.0225).abs() < 1e-12);
        assert_eq!(cam.captured, 7);
    }
}
