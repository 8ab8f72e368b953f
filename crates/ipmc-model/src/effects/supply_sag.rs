//! `supply_sag`: the drive voltage dropping under load and over time, as from the
//! autonomous vehicle's two 3 V batteries (ch 4.5) through its H-bridge, or a bench
//! amplifier with output resistance. The seed's model applies the commanded voltage
//! exactly.
//!
//! A source of internal resistance `R_s` whose open-circuit voltage discharges linearly,
//! `s(t) = max(0, 1 - k t)`, drives the strip:
//!
//! ```text
//! V_t = s(t) V_cmd - R_s I(V_t)
//! ```
//!
//! With the affine load `I = G V + H` of `drive_chain` the drop is solved in closed form,
//! `delta = R_s I(s V_cmd) / (1 + R_s G)`: the large current transients of an IPMC (up to
//! `V / R1`, 0.4 A at 4 V for Table 4.3) make the sag largest exactly when the drive
//! changes fastest, which a constant gain factor cannot mimic in the current record.

use serde::{Deserialize, Serialize};

use super::drive_chain::TerminalLoad;
use super::{Effect, VoltageContext};
use crate::error::{require_non_negative, ModelError};

fn default_resistance() -> f64 {
    1.0
}

/// Source resistance and discharge of the drive supply.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplySag {
    /// Internal resistance `R_s` of the supply and driver, ohm. Default 1 (two small
    /// lithium cells and an H-bridge).
    #[serde(default = "default_resistance")]
    pub source_resistance_ohm: f64,
    /// Discharge `k` of the open-circuit voltage, percent per minute. Default 0.
    #[serde(default)]
    pub droop_pct_per_min: f64,
}

impl Default for SupplySag {
    fn default() -> Self {
        Self {
            source_resistance_ohm: default_resistance(),
            droop_pct_per_min: 0.0,
        }
    }
}

impl SupplySag {
    /// Checks the fields; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(
            &format!("{prefix}.source_resistance_ohm"),
            self.source_resistance_ohm,
        )?;
        require_non_negative(
            &format!("{prefix}.droop_pct_per_min"),
            self.droop_pct_per_min,
        )
    }

    /// The open-circuit fraction `s(t)` left at `t_s`.
    pub fn charge_fraction(&self, t_s: f64) -> f64 {
        (1.0 - self.droop_pct_per_min / 100.0 * t_s / 60.0).max(0.0)
    }
}

impl Effect for SupplySag {
    fn name(&self) -> &str {
        "supply_sag"
    }

    fn transform_voltages(&self, ctx: &VoltageContext<'_>, voltages_v: &mut [f64]) {
        let s = self.charge_fraction(ctx.t_s);
        if s != 1.0 {
            voltages_v.iter_mut().for_each(|v| *v *= s);
        }
        let r = self.source_resistance_ohm;
        if r > 0.0 {
            let load = TerminalLoad::of(ctx, voltages_v);
            let delta = r * load.current_a / (1.0 + r * load.conductance_s);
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
    fn terminal_voltage_satisfies_the_source_equation() {
        let p = ElectricalParams::table_4_3();
        let electro = ElectroStateSpace {
            elements: vec![ElementElectro::new(&p, 0.5, 1.0); 2],
        };
        let z = [0.2, 0.2, 0.1, 0.1];
        let ctx = VoltageContext {
            t_s: 30.0,
            electrical_state: &z,
            electro: &electro,
        };
        let sag = SupplySag {
            source_resistance_ohm: 2.0,
            droop_pct_per_min: 10.0,
        };
        let mut v = [4.0, 4.0];
        sag.transform_voltages(&ctx, &mut v);
        // V_t = 0.95 * 4 - R_s I(V_t), checked with the current computed at V_t.
        let i = electro.total_current(&z, &v);
        assert!((v[0] - (0.95 * 4.0 - 2.0 * i)).abs() < 1e-12, "{v:?} {i}");
        assert_eq!(v[0], v[1]);
        assert!(v[0] < 3.8);
    }
}
