//! One output sample of a run: what a camera, a tip tracker and an ammeter would see.

use crate::math::Vec2;

/// The observable state at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Head centre-of-mass position, m (0 for a cantilever).
    pub x_m: f64,
    /// Head centre-of-mass position, m.
    pub y_m: f64,
    /// Head yaw `Phi_1`, rad (the swimming direction).
    pub heading_rad: f64,
    /// Head velocity, m/s.
    pub vx_mps: f64,
    /// Head velocity, m/s.
    pub vy_mps: f64,
    /// Speed of the centre of mass `v_h` (eq 5.1), m/s.
    pub speed_mps: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Voltage applied to element 1 (after saturation and effects), V.
    pub voltage_v: f64,
    /// Total terminal current of all elements (eq 2.2), A.
    pub current_a: f64,
    /// Bending moment of element 1 (eq 2.12), N m.
    pub moment_nm: f64,
    /// Tip position, m.
    pub tip: Vec2,
    /// Node positions, root first, m.
    pub nodes: Vec<Vec2>,
    /// Tip position in the head's frame (x forward, y to the left), m: the fin's flapping
    /// as a camera riding on the head would see it.
    pub tip_body: Vec2,
}
