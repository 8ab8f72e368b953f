//! `yaw_damping`: the water's resistance to the head's rotation, the term the seed names as
//! missing from its heading results (ch 4.6: "results can be improved further by
//! considering the resistance due to angular velocity of the vehicle").
//!
//! A moment on the yaw coordinate `Phi_1` of eq 4.9, linear (viscous, low Reynolds number)
//! plus quadratic (form drag of the ends of the head sweeping through the water) in the yaw
//! rate `r = Phi_1'`:
//!
//! ```text
//! N = -(c_1 r + c_2 r |r|)
//! ```
//!
//! Order of magnitude for the Table 4.1 head (70 x 28 x 23 mm): the quadratic drag of a
//! plate of height `h` and length `L` spinning about its middle is
//! `rho C_d h L^4 / 64 r|r|`, about 1e-5 N m s^2 with `C_d = 1.2`; a sphere of the head's
//! size in Stokes flow gives `8 pi mu a^3`, about 4e-7 N m s. Those are the defaults.

use serde::{Deserialize, Serialize};

use super::{Effect, ForceContext};
use crate::error::{require_non_negative, ModelError};

fn default_linear() -> f64 {
    4.0e-7
}
fn default_quadratic() -> f64 {
    1.0e-5
}

/// Linear plus quadratic yaw damping on the head.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YawDamping {
    /// Linear coefficient `c_1`, N m s/rad. Default 4e-7 (Stokes drag of a sphere the size
    /// of the head).
    #[serde(default = "default_linear")]
    pub linear_nms_per_rad: f64,
    /// Quadratic coefficient `c_2`, N m s^2/rad^2. Default 1e-5 (form drag of the Table 4.1
    /// head's ends).
    #[serde(default = "default_quadratic")]
    pub quadratic_nms2_per_rad2: f64,
}

impl Default for YawDamping {
    fn default() -> Self {
        Self {
            linear_nms_per_rad: default_linear(),
            quadratic_nms2_per_rad2: default_quadratic(),
        }
    }
}

impl YawDamping {
    /// Checks the coefficients; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(
            &format!("{prefix}.linear_nms_per_rad"),
            self.linear_nms_per_rad,
        )?;
        require_non_negative(
            &format!("{prefix}.quadratic_nms2_per_rad2"),
            self.quadratic_nms2_per_rad2,
        )
    }

    /// The damping moment at yaw rate `r_rad_s`, N m.
    pub fn moment_nm(&self, r_rad_s: f64) -> f64 {
        -(self.linear_nms_per_rad * r_rad_s
            + self.quadratic_nms2_per_rad2 * r_rad_s * r_rad_s.abs())
    }
}

impl Effect for YawDamping {
    fn name(&self) -> &str {
        "yaw_damping"
    }

    fn generalized_forces(&self, ctx: &ForceContext<'_>, forces: &mut [f64]) {
        // The clamped strip has no head: nothing to damp.
        if ctx.head_dofs < 3 {
            return;
        }
        forces[2] += self.moment_nm(ctx.qd[2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_opposes_the_yaw_rate_and_adds_both_terms() {
        let d = YawDamping {
            linear_nms_per_rad: 2.0,
            quadratic_nms2_per_rad2: 3.0,
        };
        assert_eq!(d.moment_nm(0.5), -(1.0 + 0.75));
        assert_eq!(d.moment_nm(-0.5), 1.0 + 0.75);
        let q = [0.0; 7];
        let qd = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0];
        let ctx = ForceContext {
            t_s: 0.0,
            q: &q,
            qd: &qd,
            head_dofs: 3,
            voltages_v: &[0.0, 0.0],
        };
        let mut f = [0.0; 7];
        d.generalized_forces(&ctx, &mut f);
        assert_eq!(f[2], -1.75);
        assert!(f.iter().enumerate().all(|(k, v)| k == 2 || *v == 0.0));
        assert!(d.validate("effects[0]").is_ok());
        let bad = YawDamping {
            linear_nms_per_rad: -1.0,
            ..d
        };
        assert!(bad
            .validate("effects[0]")
            .unwrap_err()
            .to_string()
            .contains("effects[0].linear_nms_per_rad"));
    }
}
