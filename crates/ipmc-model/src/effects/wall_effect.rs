//! `wall_effect`: the disturbance of a tank wall near the vehicle. The seed attributes the
//! discrepancy of its speed transient to "the disturbance forces resulting from the fluid
//! interaction with the tank boundaries" (ch 4.6).
//!
//! The wall is the line `n . p = d_w` with unit normal `n = (cos a, sin a)` pointing from
//! the tank's inside towards the wall. At the head's centre of mass `p_h`, heading
//! `Phi_1`, the clearance is `d = d_w - n . p_h` and the flow between fin and wall
//! produces a force and a yaw moment decaying exponentially with the clearance (the
//! potential-flow image of a dipole decays faster, but the wake confined between fin and
//! wall spreads over a length comparable to the fin's excursion). Both derive from one
//! potential, so that the wall stores and returns energy but does no net work around a
//! closed path:
//!
//! ```text
//! g = exp(-d / l)   (d >= 0; held at 1 past the wall, where the force is held)
//! U = F_w l g + N_w g cos(a - Phi_1)
//! F = -dU/dp_h = -(F_w + (N_w / l) cos(a - Phi_1)) g n
//! N = -dU/dPhi_1 = -N_w g sin(a - Phi_1)
//! ```
//!
//! `F_w > 0` pushes away from the wall; `N_w > 0` turns the nose away from it
//! (`sin(a - Phi_1)` is 1 when the wall is on the vehicle's left, -1 on its right and 0
//! when the vehicle heads straight at or away from it). A moment alone, with no matching
//! force, would not be a gradient: turning from -90 to +90 degrees at one clearance and
//! back at another would gain `2 N_w (g(d_2) - g(d_1))` (issue 11). The moment's potential
//! depends on the clearance, so it comes with the normal force `(N_w / l) g cos(a - Phi_1)`:
//! with `N_w > 0`, heading at the wall is the high-energy orientation and the head is also
//! pushed back; heading along it the extra force vanishes. The wall's place (`normal_deg`,
//! `offset_m`) is the tank's geometry, given by the user; the diagnosis fits the strengths
//! `force_n` and `moment_nm`.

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

    /// The clearance profile `g = exp(-d / l)` (1 at and past the wall) and the
    /// potential's profile `G` with `dG/dd = -g / l`: `exp(-d / l)`, continued linearly
    /// past the wall, where the force is held at its contact value.
    fn profile(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let d = self.clearance_m(x_m, y_m);
        let l = self.decay_length_m;
        if d >= 0.0 {
            let g = (-d / l).exp();
            (g, g)
        } else {
            (1.0, 1.0 - d / l)
        }
    }

    /// The wall's potential energy `U` for a head at `(x, y)` heading `heading_rad`, J.
    pub fn potential_j(&self, x_m: f64, y_m: f64, heading_rad: f64) -> f64 {
        let (g, big_g) = self.profile(x_m, y_m);
        let a = self.normal_deg.to_radians();
        self.force_n * self.decay_length_m * big_g + self.moment_nm * g * (a - heading_rad).cos()
    }

    /// Force `(F_x, F_y)` in N and yaw moment in N m on a head at `(x, y)` heading
    /// `heading_rad`: minus the gradient of [`WallEffect::potential_j`].
    pub fn load(&self, x_m: f64, y_m: f64, heading_rad: f64) -> (f64, f64, f64) {
        let (nx, ny) = self.normal();
        let d = self.clearance_m(x_m, y_m);
        let (g, _) = self.profile(x_m, y_m);
        let a = self.normal_deg.to_radians();
        let (s, c) = (a - heading_rad).sin_cos();
        // Past the wall g is held, so the moment's potential no longer varies with p.
        let moment_force = if d >= 0.0 {
            self.moment_nm / self.decay_length_m * c
        } else {
            0.0
        };
        let f = -(self.force_n + moment_force) * g;
        (f * nx, f * ny, -self.moment_nm * g * s)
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

    fn potential_energy_j(&self, q: &[f64], head_dofs: usize) -> f64 {
        if head_dofs < 3 {
            return 0.0;
        }
        self.potential_j(q[0], q[1], q[2])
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
        // Wall on the left at y = 0.05, heading along it: repelled towards -y by F_w
        // alone (cos(a - Phi) = 0), turned clockwise.
        let (fx, fy, n) = w.load(0.0, 0.0, 0.0);
        let g = (-0.05f64 / 0.02).exp();
        assert!(fx.abs() < 1e-18);
        assert!((fy + 1e-5 * g).abs() < 1e-18);
        assert!((n + 2e-7 * g).abs() < 1e-20);
        let (_, fy_near, _) = w.load(0.0, 0.04, 0.0);
        assert!(fy_near < fy, "closer means stronger");
        // Heading straight at the wall: no turning moment, and the moment's potential
        // pushes back by N_w / l as well.
        let (_, fy_at_wall, n) = w.load(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!(n.abs() < 1e-20);
        assert!((fy_at_wall + (1e-5 + 2e-7 / 0.02) * g).abs() < 1e-18);
        // At and past the wall the force saturates at its contact value.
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

    /// The load is minus the gradient of the potential (central differences), on both
    /// sides of the wall.
    #[test]
    fn load_is_the_gradient_of_the_potential() {
        let w = WallEffect {
            normal_deg: 30.0,
            force_n: -4e-6,
            moment_nm: 3e-7,
            ..WallEffect::default()
        };
        let h = 1e-7;
        for (x, y, phi) in [(0.01, 0.0, 0.3), (-0.02, 0.03, -2.0), (0.06, 0.05, 1.0)] {
            let (fx, fy, n) = w.load(x, y, phi);
            let dux = (w.potential_j(x + h, y, phi) - w.potential_j(x - h, y, phi)) / (2.0 * h);
            let duy = (w.potential_j(x, y + h, phi) - w.potential_j(x, y - h, phi)) / (2.0 * h);
            let dup = (w.potential_j(x, y, phi + h) - w.potential_j(x, y, phi - h)) / (2.0 * h);
            let scale = 1e-5;
            assert!((fx + dux).abs() < 1e-6 * scale, "{fx} {dux}");
            assert!((fy + duy).abs() < 1e-6 * scale, "{fy} {duy}");
            assert!((n + dup).abs() < 1e-6 * scale, "{n} {dup}");
        }
    }

    /// Issue 11: turn the heading from -90 to +90 degrees at one clearance, move, turn back
    /// at another, move back. The old moment-only law did `2 N_w (g(d_2) - g(d_1))` of work
    /// on this path; the potential's load does none.
    #[test]
    fn wall_effect_does_no_work_around_a_closed_path() {
        let w = WallEffect {
            force_n: 1e-5,
            moment_nm: 2e-7,
            ..WallEffect::default()
        };
        let half = std::f64::consts::FRAC_PI_2;
        // Corners of the path in (x, y, heading); the wall is at y = 0.05.
        let corners = [
            (0.0, 0.0, -half),
            (0.0, 0.0, half),
            (0.0, 0.03, half),
            (0.0, 0.03, -half),
            (0.0, 0.0, -half),
        ];
        let steps = 20_000;
        let mut work = 0.0;
        let mut moment_only = 0.0;
        for leg in corners.windows(2) {
            let (a, b) = (leg[0], leg[1]);
            let d = (b.0 - a.0, b.1 - a.1, b.2 - a.2);
            for k in 0..steps {
                // Midpoint rule along the straight leg.
                let s = (k as f64 + 0.5) / steps as f64;
                let (fx, fy, n) = w.load(a.0 + s * d.0, a.1 + s * d.1, a.2 + s * d.2);
                work += (fx * d.0 + fy * d.1 + n * d.2) / steps as f64;
                // The old law: the moment without its matching force.
                let p = (a.0 + s * d.0, a.1 + s * d.1, a.2 + s * d.2);
                let g = (-w.clearance_m(p.0, p.1) / w.decay_length_m).exp();
                let (nx, ny) = w.normal();
                let old_n = -w.moment_nm * g * (p.2.cos() * ny - p.2.sin() * nx);
                moment_only += old_n * d.2 / steps as f64;
            }
        }
        let g = |d: f64| (-d / 0.02f64).exp();
        let expected_old = 2.0 * 2e-7 * (g(0.02) - g(0.05));
        assert!(
            (moment_only.abs() - expected_old).abs() < 1e-6 * expected_old,
            "{moment_only} vs {expected_old}"
        );
        // The midpoint rule leaves 1e-9 of the old law.
        assert!(work.abs() < 1e-8 * expected_old, "net work {work:e} J");
    }
}
