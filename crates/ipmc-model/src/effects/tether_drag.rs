//! `tether_drag`: the power cable of the tethered vehicle (ch 4.3.1: "The vehicle is powered
//! externally"; ch 4.7 attributes part of the disparity between simulation and experiment
//! to the tethered supply).
//!
//! The cable acts on the head at its centre of mass with two forces: the drag of the cable
//! dragged through the water, against the head's motion and linear in its velocity (a thin
//! cable at millimetres per second is in Stokes flow), and the pull of the cable's weight
//! and stiffness towards the point where it leaves the tank (the anchor):
//!
//! ```text
//! F = -c v_h - T (p_h - p_a) / sqrt(|p_h - p_a|^2 + eps^2)
//! ```
//!
//! with `eps` = 1 mm so that the pull is smooth when the head passes over the anchor.
//! Defaults: `c` = 5e-4 N s/m (about a third of the head drag of eq 4.14 at 10 mm/s),
//! no pull, anchor 0.1 m behind the start.

use serde::{Deserialize, Serialize};

use super::{Effect, ForceContext};
use crate::error::{require_non_negative, ModelError};

fn default_linear() -> f64 {
    5.0e-4
}
fn default_anchor_x() -> f64 {
    -0.1
}

/// Smoothing length of the pull direction, m.
const PULL_SMOOTHING_M: f64 = 1e-3;

/// Drag and pull of the power cable on the head.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TetherDrag {
    /// Drag coefficient `c` of the cable, N s/m (force per head speed). Default 5e-4.
    #[serde(default = "default_linear")]
    pub linear_n_per_mps: f64,
    /// Constant pull `T` towards the anchor, N. Default 0.
    #[serde(default)]
    pub tension_n: f64,
    /// Anchor x, m (where the cable leaves the water). Default -0.1 (behind the start).
    #[serde(default = "default_anchor_x")]
    pub anchor_x_m: f64,
    /// Anchor y, m. Default 0.
    #[serde(default)]
    pub anchor_y_m: f64,
}

impl Default for TetherDrag {
    fn default() -> Self {
        Self {
            linear_n_per_mps: default_linear(),
            tension_n: 0.0,
            anchor_x_m: default_anchor_x(),
            anchor_y_m: 0.0,
        }
    }
}

impl TetherDrag {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(&format!("{prefix}.linear_n_per_mps"), self.linear_n_per_mps)?;
        require_non_negative(&format!("{prefix}.tension_n"), self.tension_n)?;
        for (f, v) in [
            ("anchor_x_m", self.anchor_x_m),
            ("anchor_y_m", self.anchor_y_m),
        ] {
            if !v.is_finite() {
                return Err(ModelError::invalid(
                    format!("{prefix}.{f}"),
                    v,
                    "must be a finite position",
                ));
            }
        }
        Ok(())
    }

    /// The force on the head at position `(x, y)` moving with `(vx, vy)`, N.
    pub fn force_n(&self, x_m: f64, y_m: f64, vx_mps: f64, vy_mps: f64) -> (f64, f64) {
        let (dx, dy) = (x_m - self.anchor_x_m, y_m - self.anchor_y_m);
        let d = (dx * dx + dy * dy + PULL_SMOOTHING_M * PULL_SMOOTHING_M).sqrt();
        (
            -self.linear_n_per_mps * vx_mps - self.tension_n * dx / d,
            -self.linear_n_per_mps * vy_mps - self.tension_n * dy / d,
        )
    }
}

impl Effect for TetherDrag {
    fn name(&self) -> &str {
        "tether_drag"
    }

    fn generalized_forces(&self, ctx: &ForceContext<'_>, forces: &mut [f64]) {
        if ctx.head_dofs < 3 {
            return;
        }
        // A force at the centre of mass does virtual work only on x_m and y_m.
        let (fx, fy) = self.force_n(ctx.q[0], ctx.q[1], ctx.qd[0], ctx.qd[1]);
        forces[0] += fx;
        forces[1] += fy;
    }

    fn potential_energy_j(&self, q: &[f64], head_dofs: usize) -> f64 {
        if head_dofs < 3 {
            return 0.0;
        }
        // The pull is minus the gradient of T sqrt(|p_h - p_a|^2 + eps^2).
        let (dx, dy) = (q[0] - self.anchor_x_m, q[1] - self.anchor_y_m);
        self.tension_n * (dx * dx + dy * dy + PULL_SMOOTHING_M * PULL_SMOOTHING_M).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_opposes_motion_and_pull_points_at_the_anchor() {
        let t = TetherDrag {
            linear_n_per_mps: 1e-3,
            tension_n: 2e-6,
            anchor_x_m: -0.1,
            anchor_y_m: 0.0,
        };
        let (fx, fy) = t.force_n(0.2, 0.0, 0.01, 0.0);
        // Drag 1e-5 N backwards plus (almost exactly) the 2e-6 N pull towards -x.
        assert!((fx + 1e-5 + 2e-6).abs() < 1e-10, "{fx}");
        assert!(fy.abs() < 1e-15);
        // Over the anchor the pull vanishes smoothly instead of flipping.
        let (fx, _) = t.force_n(-0.1, 0.0, 0.0, 0.0);
        assert_eq!(fx, 0.0);
        assert!(t.validate("effects[1]").is_ok());
        assert!(TetherDrag {
            tension_n: -1.0,
            ..t
        }
        .validate("effects[1]")
        .is_err());
    }
}
