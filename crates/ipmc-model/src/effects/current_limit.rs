//! `current_limit`: a driver that cannot deliver more than `I_max` (an op-amp's output
//! stage, an H-bridge's current sense, a bench supply in constant-current mode). An IPMC
//! draws its largest current, up to `V / R1`, right after every fast change of the drive;
//! the seed's amplifier is ideal.
//!
//! The limit is smooth, so the integrator meets no corner:
//!
//! ```text
//! I_out = I / (1 + |I / I_max|^p)^(1/p)
//! ```
//!
//! (`p` = 8 keeps the current within 0.01 % below half the limit and within 9 % of
//! `I_max` at the limit). The driver's voltage drops by the amount that brings the
//! strip's current from `I` to `I_out`, in closed form with the affine load of
//! `drive_chain`: `delta = (I - I_out) / G`. Clipping the current peaks adds odd
//! harmonics of the drive to the current record and shrinks the fin's amplitude.

use serde::{Deserialize, Serialize};

use super::drive_chain::TerminalLoad;
use super::{Effect, VoltageContext};
use crate::error::{require_positive, ModelError};

fn default_max_current() -> f64 {
    0.3
}

/// Exponent of the smooth limiter.
const SHARPNESS: f64 = 8.0;

/// A smooth limit on the drive current.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentLimit {
    /// Largest current the driver delivers, A. Default 0.3 (a small op-amp driver).
    #[serde(default = "default_max_current")]
    pub max_current_a: f64,
}

impl Default for CurrentLimit {
    fn default() -> Self {
        Self {
            max_current_a: default_max_current(),
        }
    }
}

impl CurrentLimit {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.max_current_a"), self.max_current_a)
    }

    /// The limited current for an unlimited demand `i_a`, A.
    pub fn limited_a(&self, i_a: f64) -> f64 {
        let x = (i_a / self.max_current_a).abs();
        i_a / (1.0 + x.powf(SHARPNESS)).powf(1.0 / SHARPNESS)
    }
}

impl Effect for CurrentLimit {
    fn name(&self) -> &str {
        "current_limit"
    }

    fn transform_voltages(&self, ctx: &VoltageContext<'_>, voltages_v: &mut [f64]) {
        let load = TerminalLoad::of(ctx, voltages_v);
        let out = self.limited_a(load.current_a);
        let delta = load.drop_for_current(load.current_a - out);
        if delta != 0.0 {
            voltages_v.iter_mut().for_each(|v| *v -= delta);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::electro::{ElectroStateSpace, ElementElectro};
    use crate::params::ElectricalParams;

    #[test]
    fn limits_the_current_and_leaves_small_currents_alone() {
        let c = CurrentLimit { max_current_a: 0.2 };
        assert!((c.limited_a(0.05) - 0.05).abs() < 1e-6);
        assert!(c.limited_a(10.0) < 0.2 && c.limited_a(10.0) > 0.19);
        assert!((c.limited_a(-10.0) + c.limited_a(10.0)).abs() < 1e-15);
        // A 4 V step on an uncharged Table 4.3 strip asks for 4 (1/R1 + 1/R2) = 0.44 A.
        let p = ElectricalParams::table_4_3();
        let electro = ElectroStateSpace {
            elements: vec![ElementElectro::new(&p, 0.5, 1.0); 2],
        };
        let z = [0.0; 4];
        let ctx = VoltageContext {
            t_s: 0.0,
            electrical_state: &z,
            electro: &electro,
        };
        let mut v = [4.0, 4.0];
        c.transform_voltages(&ctx, &mut v);
        let i = electro.total_current(&z, &v);
        assert!((i - c.limited_a(0.4357)).abs() < 2e-3, "{i}");
        assert!(v[0] < 2.0);
    }
}
