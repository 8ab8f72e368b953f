//! `wall_effect`: the disturbance of a tank wall near the vehicle. The seed attributes the
//! discrepancy of its speed transient to "the disturbance forces resulting from the fluid
//! interaction with the tank boundaries" (ch 4.6).
//!
//! The wall is the line `n . p = d_w` with unit normal `n = (cos a, sin a)` pointing from
//! the tank's inside towards the wall. At the head's centre of mass `p_h`, heading
//! `h = (cos Phi_1, sin Phi_1)`, the clearance is `d = d_w - n . p_h` and the flow between
//! fin and wall produces a force along the normal and a yaw moment, both decaying
//! exponentially with the clearance (the potential-flow image of a dipole decays faster,
//! but the wake confined between fin and wall spreads over a length comparable to the
//! fin's excursion):
//!
//! ```text
//! g = exp(-max(d, 0) / l)
//! F = -F_w g n                      (F_w > 0 pushes away from the wall)
//! N = -N_w g (h x n)                (N_w > 0 turns the nose away from the wall)
//! ```
//!
//! `h x n = cos Phi_1 n_y - sin Phi_1 n_x` is 1 when the wall is on the vehicle's left,
//! -1 on its right and 0 when the vehicle heads straight at it. The wall's place
//! (`normal_deg`, `offset_m`) is the tank's geometry, given by the user; the diagnosis fits
//! the strengths `force_n` and `moment_nm`.

use serde::{Deserialize, Serialize};

use super::{Effect, ForceContext};
use crate::error::{require_positive, ModelError};

fn default_normal_deg() -> f64 {
    90.0
}
fn default_offset() -> f64 {
    0.05
}
fn default_decay() -> f64 {
    0.02
}
fn default_force() -> f64 {
    5.0e-6
}

/// A tank wall's lateral force and yaw moment on the head.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallEffect {
    /// Direction of the wall's normal (from the water towards the wall), degrees from +x,
    /// counterclockwise. Default 90: a wall parallel to x on the +y (left) side.
    #[serde(default = "default_normal_deg")]
    pub normal_deg: f64,
    /// Distance of the wall from the origin along its normal, m. Default 0.05.
    #[serde(default = "default_offset")]
    pub offset_m: f64,
    /// Decay length `l` of the disturbance with the clearance, m. Default 0.02 (about half
    /// the fin's length).
    #[serde(default = "default_decay")]
    pub decay_length_m: f64,
    /// Normal force at zero clearance `F_w`, N; positive pushes away from the wall.
    /// Default 5e-6 (a third of the thrust at 4 V).
    #[serde(default = "default_force")]
    pub force_n: f64,
    /// Yaw moment at zero clearance `N_w`, N m; positive turns the nose away from the wall.
    /// Default 0.
    #[serde(default)]
    pub moment_nm: f64,
}

impl Default for WallEffect {
    fn default() -> Self {
        Self {
            normal_deg: default_normal_deg(),
            offset_m: default_offset(),
            decay_length_m: default_decay(),
            force_n: default_force(),
            moment_nm: 0.0,
        }
    }
}

impl WallEffect {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.decay_length_m"), self.decay_length_m)?;
        for (f, v) in [
            ("normal_deg", self.normal_deg),
            ("offset_m", self.offset_m),
            ("force_n", self.force_n),
            ("moment_nm", self.moment_nm),
        ] {
            if !v.is_finite() {
                return Err(ModelError::invalid(
                    format!("{prefix}.{f}"),
                    v,
                    "must be a finite number",
                ));
            }
        }
        Ok(())
    }

    /// The unit normal `n`.
    pub fn normal(&self) -> (f64, f64) {
        let a = self.normal_deg.to_radians();
        (a.cos(), a.sin())
    }

    /// Clearance between the head's centre of mass and the wall, m (negative past it).
    pub fn clearance_m(&self, x_m: f64, y_m: f64) -> f64 {
        let (nx, ny) = self.normal();
        self.offset_m - (nx * x_m + ny * y_m)
    }

    /// Force `(F_x, F_y)` in N and yaw moment in N m on a head at `(x, y)` heading
    /// `heading_rad`.
    pub fn load(&self, x_m: f64, y_m: f64, heading_rad: f64) -> (f64, f64, f64) {
        let (nx, ny) = self.normal();
        let g = (-self.clearance_m(x_m, y_m).max(0.0) / self.decay_length_m).exp();
        let (s, c) = heading_rad.sin_cos();
        let cross = c * ny - s * nx;
        (
            -self.force_n * g * nx,
            -self.force_n * g * ny,
            -self.moment_nm * g * cross,
        )
    }
}

impl Effect for WallEffect {
    fn name(&self) -> &str {
        "wall_effect"
    }

    fn generalized_forces(&self, ctx: &ForceContext<'_>, forces: &mut [f64]) {
        if ctx.head_dofs < 3 {
            return;
        }
        let (fx, fy, n) = self.load(ctx.q[0], ctx.q[1], ctx.q[2]);
        forces[0] += fx;
        forces[1] += fy;
        forces[2] += n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_pushes_away_and_grows_near_the_wall() {
        let w = WallEffect {
            force_n: 1e-5,
            moment_nm: 2e-7,
            ..WallEffect::default()
        };
        // Wall on the left at y = 0.05: repelled towards -y, turned clockwise.
        let (fx, fy, n) = w.load(0.0, 0.0, 0.0);
        let g = (-0.05f64 / 0.02).exp();
        assert!(fx.abs() < 1e-18);
        assert!((fy + 1e-5 * g).abs() < 1e-18);
        assert!((n + 2e-7 * g).abs() < 1e-20);
        let (_, fy_near, _) = w.load(0.0, 0.04, 0.0);
        assert!(fy_near < fy, "closer means stronger");
        // Heading straight at the wall: no turning moment.
        let (_, _, n) = w.load(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!(n.abs() < 1e-20);
        // At and past the wall the load saturates at its contact value.
        let (_, fy_at, _) = w.load(0.0, 0.06, 0.0);
        assert!((fy_at + 1e-5).abs() < 1e-18);
        assert!(w.validate("effects[0]").is_ok());
        assert!(WallEffect {
            decay_length_m: 0.0,
            ..w
        }
        .validate("effects[0]")
        .is_err());
    }
}
