//! The vehicle's LED geometry and the tracker's settings (`track.yaml`, every field optional).
//!
//! The seed's autonomous vehicle (ch 4.5, fig 4.21-4.22) carries two LEDs on its top; the
//! line through them is the body axis, and the head's centre of mass (the point whose
//! motion eq 4.1-4.3 describe, `x_m, y_m` of `ipmc simulate`) sits at a fixed offset from
//! their midpoint.

use serde::{Deserialize, Serialize};

use crate::detect::DetectConfig;
use crate::TrackError;

/// An LED's colour, as the camera sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LedColour {
    /// Red.
    Red,
    /// Green.
    Green,
    /// Blue.
    Blue,
    /// White (or any colour: no colour cue).
    White,
}

impl LedColour {
    /// How well a blob's chromaticity `(r, g, b) / (r + g + b)` (of the light above the
    /// background) matches, in (0, 1]: for a coloured LED, how far its channel leads the
    /// other two (a logistic in the lead, half at 0.1); for white, how grey it is. A lead
    /// rather than a template, because the saturated core and the halo on a dark body or
    /// on the water give the same dominant channel but different proportions.
    pub fn score(self, chroma: [f64; 3]) -> f64 {
        let logistic = |x: f64| 1.0 / (1.0 + (-x / 0.04).exp());
        let s = match self {
            LedColour::White => {
                let spread = chroma.iter().cloned().fold(0.0, f64::max)
                    - chroma.iter().cloned().fold(1.0, f64::min);
                logistic(0.25 - spread)
            }
            c => {
                let k = c as usize;
                let other = (0..3)
                    .filter(|&j| j != k)
                    .map(|j| chroma[j])
                    .fold(0.0, f64::max);
                logistic(chroma[k] - other - 0.1)
            }
        };
        s.max(1e-6)
    }
}

/// Settings of the tracker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Distance between the LEDs' centres, m. Default 0.040.
    pub led_spacing_m: f64,
    /// Tolerance on the measured spacing (one sigma), m; pairs beyond 3 sigma are no
    /// candidates. Default 0.004.
    pub spacing_tolerance_m: f64,
    /// Distance from the LEDs' midpoint forward (towards the front LED) to the head's centre
    /// of mass, m. Default 0.
    pub com_forward_m: f64,
    /// Distance from the LEDs' midpoint to the left (port) to the centre of mass, m. Default 0.
    pub com_left_m: f64,
    /// Angle from the rear->front LED direction to the body's heading, rad (LEDs not on the
    /// axis). Default 0.
    pub axis_offset_rad: f64,
    /// Front LED colour. Default red.
    pub front_led: LedColour,
    /// Rear LED colour. Default green. Equal colours: front/back from continuity and the
    /// direction of travel.
    pub rear_led: LedColour,
    /// A second candidate pair (sharing no LED with the best) scoring at least this fraction
    /// of the best makes the frame ambiguous: missing. Default 0.6.
    pub ambiguity_ratio: f64,
    /// Frames with a lower confidence are reported missing. Default 0.05.
    pub min_confidence: f64,
    /// Continuity prior: the vehicle moves at most this fast, m/s (the seed's vehicle
    /// swims at up to about 11 mm/s). Default 0.05.
    pub max_speed_mps: f64,
    /// Continuity prior: position slack on top of `max_speed_mps * dt`, m. Default 0.02.
    pub continuity_slack_m: f64,
    /// Identical LEDs: travel over which the direction of travel is checked against the
    /// heading (and decides it at the start), m. Default 0.005.
    pub travel_check_m: f64,
    /// The blob detector.
    pub detect: DetectConfig,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            led_spacing_m: 0.040,
            spacing_tolerance_m: 0.004,
            com_forward_m: 0.0,
            com_left_m: 0.0,
            axis_offset_rad: 0.0,
            front_led: LedColour::Red,
            rear_led: LedColour::Green,
            ambiguity_ratio: 0.6,
            min_confidence: 0.05,
            max_speed_mps: 0.05,
            continuity_slack_m: 0.02,
            travel_check_m: 0.005,
            detect: DetectConfig::default(),
        }
    }
}

impl TrackerConfig {
    /// Whether the LEDs can be told apart by colour.
    pub fn coloured(&self) -> bool {
        self.front_led != self.rear_led
    }

    /// Range checks, naming the field.
    pub fn validate(&self) -> Result<(), TrackError> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(TrackError::config(name, v, "must be a positive number"))
            }
        };
        pos("led_spacing_m", self.led_spacing_m)?;
        pos("spacing_tolerance_m", self.spacing_tolerance_m)?;
        pos("max_speed_mps", self.max_speed_mps)?;
        pos("continuity_slack_m", self.continuity_slack_m)?;
        pos("travel_check_m", self.travel_check_m)?;
        if self.spacing_tolerance_m * 3.0 >= self.led_spacing_m {
            return Err(TrackError::config(
                "spacing_tolerance_m",
                self.spacing_tolerance_m,
                "must be below a third of led_spacing_m",
            ));
        }
        for (name, v) in [
            ("com_forward_m", self.com_forward_m),
            ("com_left_m", self.com_left_m),
            ("axis_offset_rad", self.axis_offset_rad),
        ] {
            if !v.is_finite() {
                return Err(TrackError::config(name, v, "must be finite"));
            }
        }
        for (name, v) in [
            ("ambiguity_ratio", self.ambiguity_ratio),
            ("min_confidence", self.min_confidence),
            ("detect.threshold_fraction", self.detect.threshold_fraction),
            ("detect.grow_fraction", self.detect.grow_fraction),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(TrackError::config(name, v, "must be between 0 and 1"));
            }
        }
        if self.detect.min_area_px > self.detect.max_area_px {
            return Err(TrackError::config(
                "detect.min_area_px",
                self.detect.min_area_px,
                "must not exceed detect.max_area_px",
            ));
        }
        Ok(())
    }
}
