//! From the LED pair to the pose, frame by frame: heading from the rear->front direction
//! (plus the configured axis offset), position as the head's centre of mass at its fixed
//! offset from the LEDs' midpoint, and a confidence. With LEDs of one colour the front is
//! the orientation closest to the previous heading (continuity), and the direction of
//! travel decides it at the start and re-checks it every `travel_check_m` of travel (the
//! fin only pushes the vehicle forward). Frames without a clear pair are missing, with the
//! reason; the tracker never fills them in.

use std::f64::consts::PI;

use super::config::TrackerConfig;
use super::pair::{choose_pair, PairOutcome};
use crate::calib::PlaneCamera;
use crate::detect::{Blob, Detector, FrameStats, Polarity};
use crate::{Frame, TrackError};

/// The pose of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Head centre of mass in the tank frame, m.
    pub x_m: f64,
    /// Head centre of mass in the tank frame, m.
    pub y_m: f64,
    /// Heading, rad, continuous from frame to frame (not wrapped).
    pub heading_rad: f64,
    /// Confidence in (0, 1]: the pair's score times its margin over a rival.
    pub confidence: f64,
    /// Front LED, px.
    pub front_px: [f64; 2],
    /// Rear LED, px.
    pub rear_px: [f64; 2],
}

/// Why a frame has no pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Missing {
    /// No blob brighter than the frame's threshold.
    NoLeds,
    /// Blobs, but no two at the LED spacing (one LED covered, or only glare).
    NoPair {
        /// LED-like blobs seen.
        spots: usize,
    },
    /// Two disjoint pairs at the LED spacing with similar scores.
    Ambiguous {
        /// Midpoints of the two pairs, px.
        at_px: [[f64; 2]; 2],
        /// Their scores.
        scores: [f64; 2],
    },
    /// Identical LEDs and not yet enough travel to tell front from back.
    FrontUnknown {
        /// Travel so far, m.
        travel_m: f64,
    },
    /// The pair's confidence is below `min_confidence`.
    LowConfidence(f64),
}

impl Missing {
    /// A short category name (for counts).
    pub fn kind(&self) -> &'static str {
        match self {
            Missing::NoLeds => "no_leds",
            Missing::NoPair { .. } => "no_pair",
            Missing::Ambiguous { .. } => "two_pairs",
            Missing::FrontUnknown { .. } => "front_unknown",
            Missing::LowConfidence(_) => "low_confidence",
        }
    }
}

impl std::fmt::Display for Missing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Missing::NoLeds => write!(f, "no LED: nothing brighter than the frame's threshold"),
            Missing::NoPair { spots } => write!(
                f,
                "no LED pair at the configured spacing ({spots} bright spot(s); an LED covered or out of view?)"
            ),
            Missing::Ambiguous { at_px, scores } => write!(
                f,
                "two candidate pairs, at ({:.0}, {:.0}) px and ({:.0}, {:.0}) px (scores {:.2} and {:.2}): a reflection as bright as the LEDs?",
                at_px[0][0], at_px[0][1], at_px[1][0], at_px[1][1], scores[0], scores[1]
            ),
            Missing::FrontUnknown { travel_m } => write!(
                f,
                "identical LEDs: front/back unknown until the vehicle travels (moved {:.1} mm so far)",
                travel_m * 1e3
            ),
            Missing::LowConfidence(c) => write!(f, "confidence {c:.3} below min_confidence"),
        }
    }
}

/// The result of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameResult {
    /// Capture time, s.
    pub t_s: f64,
    /// The pose, or why there is none.
    pub pose: Result<Pose, Missing>,
    /// The frame's levels.
    pub stats: FrameStats,
    /// The blobs found (for overlays).
    pub blobs: Vec<Blob>,
}

/// The stateful tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    cfg: TrackerConfig,
    camera: PlaneCamera,
    detector: Detector,
    last: Option<(f64, [f64; 2], f64)>,
    anchor: Option<[f64; 2]>,
    flipped: bool,
}

impl Tracker {
    /// A tracker for `camera` with `cfg` (checked).
    pub fn new(cfg: TrackerConfig, camera: PlaneCamera) -> Result<Self, TrackError> {
        cfg.validate()?;
        Ok(Tracker {
            detector: Detector::new(cfg.detect.clone()),
            cfg,
            camera,
            last: None,
            anchor: None,
            flipped: false,
        })
    }

    /// The settings.
    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// The camera model.
    pub fn camera(&self) -> &PlaneCamera {
        &self.camera
    }

    /// Tracks one frame captured at `t_s`.
    pub fn process(&mut self, frame: &Frame, t_s: f64) -> FrameResult {
        let (stats, blobs) = self.detector.detect(frame, Polarity::Bright);
        let pose = self.pose_of(&blobs, t_s);
        FrameResult {
            t_s,
            pose,
            stats,
            blobs,
        }
    }

    fn pose_of(&mut self, blobs: &[Blob], t_s: f64) -> Result<Pose, Missing> {
        if blobs.iter().all(|b| b.glare) {
            return Err(Missing::NoLeds);
        }
        let prior = self.last.map(|(t, mid, _)| {
            let dt = (t_s - t).abs();
            (
                mid,
                self.cfg.max_speed_mps * dt + self.cfg.continuity_slack_m,
            )
        });
        let (cand, rival) = match choose_pair(blobs, &self.camera, &self.cfg, prior) {
            PairOutcome::Found(c, r) => (c, r),
            PairOutcome::Ambiguous(a, b) => {
                let mid = |c: &super::pair::Candidate| {
                    let (p, q) = (blobs[c.front].centroid_px, blobs[c.rear].centroid_px);
                    [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0]
                };
                return Err(Missing::Ambiguous {
                    at_px: [mid(&a), mid(&b)],
                    scores: [a.score, b.score],
                });
            }
            PairOutcome::None(n) => {
                return Err(if n == 0 {
                    Missing::NoLeds
                } else {
                    Missing::NoPair { spots: n }
                })
            }
        };
        let (mut f, mut r) = (cand.front_m, cand.rear_m);
        let (mut fpx, mut rpx) = (blobs[cand.front].centroid_px, blobs[cand.rear].centroid_px);
        let mid = [(f[0] + r[0]) / 2.0, (f[1] + r[1]) / 2.0];
        let mut orientation = 1.0;
        if !self.cfg.coloured() {
            // Identical LEDs: the axis is known up to 180 degrees.
            let axis = (f[1] - r[1]).atan2(f[0] - r[0]) + self.cfg.axis_offset_rad;
            let choose_flip = match self.last {
                Some((_, _, h)) => angle_diff(axis, h).abs() > PI / 2.0,
                None => {
                    let a = *self.anchor.get_or_insert(mid);
                    let travel = (mid[0] - a[0]).hypot(mid[1] - a[1]);
                    if travel < self.cfg.travel_check_m {
                        return Err(Missing::FrontUnknown { travel_m: travel });
                    }
                    let dir = (mid[1] - a[1]).atan2(mid[0] - a[0]);
                    self.anchor = Some(mid);
                    angle_diff(axis, dir).abs() > PI / 2.0
                }
            };
            let mut flip = choose_flip;
            // Re-check against the direction of travel every travel_check_m.
            if self.last.is_some() {
                let a = *self.anchor.get_or_insert(mid);
                let travel = (mid[0] - a[0]).hypot(mid[1] - a[1]);
                if travel >= self.cfg.travel_check_m {
                    let dir = (mid[1] - a[1]).atan2(mid[0] - a[0]);
                    let heading = if flip { axis + PI } else { axis };
                    if angle_diff(heading, dir).abs() > 0.75 * PI {
                        flip = !flip;
                    }
                    self.anchor = Some(mid);
                }
            }
            self.flipped = flip;
            if flip {
                std::mem::swap(&mut f, &mut r);
                std::mem::swap(&mut fpx, &mut rpx);
            }
        } else {
            orientation = cand.orientation_margin;
        }
        let axis = (f[1] - r[1]).atan2(f[0] - r[0]);
        let raw = axis + self.cfg.axis_offset_rad;
        let heading = match self.last {
            Some((_, _, h)) => h + angle_diff(raw, h),
            None => raw,
        };
        let margin = if cand.score > 0.0 {
            1.0 - rival / cand.score
        } else {
            0.0
        };
        let confidence = (cand.score
            * margin
            * if self.cfg.coloured() {
                orientation
            } else {
                1.0
            })
        .clamp(0.0, 1.0);
        if confidence < self.cfg.min_confidence {
            return Err(Missing::LowConfidence(confidence));
        }
        let (c, s) = (axis.cos(), axis.sin());
        let x = mid[0] + self.cfg.com_forward_m * c - self.cfg.com_left_m * s;
        let y = mid[1] + self.cfg.com_forward_m * s + self.cfg.com_left_m * c;
        self.last = Some((t_s, mid, heading));
        Ok(Pose {
            x_m: x,
            y_m: y,
            heading_rad: heading,
            confidence,
            front_px: fpx,
            rear_px: rpx,
        })
    }
}

/// `a - b` wrapped to (-pi, pi].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b) % (2.0 * PI);
    if d > PI {
        d -= 2.0 * PI;
    } else if d <= -PI {
        d += 2.0 * PI;
    }
    d
}
