//! The strip as an electrical load, for the effects of the drive chain (`supply_sag`,
//! `current_limit`): the terminal current of eq 2.2 is affine in the applied voltage at a
//! fixed electrical state,
//!
//! ```text
//! I_i = g_i V_i + h_i(Z),   g_i = 1/R2_i + C_i a0 tau_u,   h_i = I_i(Z, V_i = 0)
//! ```
//!
//! (the instantaneous conductance `1/R1 + 1/R2` of the charged strip and the current its
//! double layer drives back through `R1`). A source impedance or a current limit therefore
//! shifts the voltage of every element by the same amount `delta`, found in closed form
//! from `I(V - delta) = G (V - delta) + H`, without iterating inside the right-hand side.

use super::VoltageContext;

/// The affine load `I = G V + H` of all elements in parallel at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalLoad {
    /// Sum of the elements' instantaneous conductances `G`, siemens.
    pub conductance_s: f64,
    /// Total current at the present voltages, A.
    pub current_a: f64,
}

impl TerminalLoad {
    /// The load of the strip in `ctx` under `voltages_v`.
    pub fn of(ctx: &VoltageContext<'_>, voltages_v: &[f64]) -> Self {
        let n = ctx.electro.n();
        let z = ctx.electrical_state;
        let mut g_sum = 0.0;
        let mut i_sum = 0.0;
        for (i, e) in ctx.electro.elements.iter().enumerate() {
            let (z1, z2) = (z[i], z[n + i]);
            let h = e.current(z1, z2, 0.0);
            let g = e.current(z1, z2, 1.0) - h;
            g_sum += g;
            i_sum += g * voltages_v[i] + h;
        }
        Self {
            conductance_s: g_sum,
            current_a: i_sum,
        }
    }

    /// The common voltage drop that changes the total current by `-delta_i_a`, V.
    pub fn drop_for_current(&self, delta_i_a: f64) -> f64 {
        if self.conductance_s > 0.0 {
            delta_i_a / self.conductance_s
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::electro::{ElectroStateSpace, ElementElectro};
    use crate::params::ElectricalParams;

    #[test]
    fn affine_load_reproduces_the_element_currents() {
        let p = ElectricalParams::table_4_3();
        let electro = ElectroStateSpace {
            elements: vec![ElementElectro::new(&p, 0.5, 1.0); 2],
        };
        let z = [0.3, 0.2, -0.1, 0.05];
        let ctx = VoltageContext {
            t_s: 0.0,
            electrical_state: &z,
            electro: &electro,
        };
        let v = [2.0, 2.0];
        let load = TerminalLoad::of(&ctx, &v);
        let direct = electro.total_current(&z, &v);
        assert!((load.current_a - direct).abs() < 1e-12);
        // Lowering both voltages by the computed drop lowers the current by exactly that.
        let d = load.drop_for_current(0.01);
        let lowered = electro.total_current(&z, &[2.0 - d, 2.0 - d]);
        assert!((direct - lowered - 0.01).abs() < 1e-12);
        // G is the instantaneous conductance 1/R1 + 1/R2 of the whole strip.
        let g = 1.0 / p.r1_ohm() + 1.0 / p.r2_ohm;
        assert!(
            (load.conductance_s - g).abs() < 1e-9 * g,
            "{}",
            load.conductance_s
        );
    }
}
