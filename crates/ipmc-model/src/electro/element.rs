//! One element's transfer functions, eq 2.1-2.6 and 2.9-2.10.
//!
//! The moment model of the seed is `u/V = K_u C (tau_u2 s + 1) / ((tau_Q s + 1)(tau_u s + 1))`
//! (eq 2.6). With `a1 = (tau_Q + tau_u)/(tau_Q tau_u)`, `a0 = 1/(tau_Q tau_u)`,
//! `b1 = K_u C tau_u2 a0` and `b0 = K_u C a0` the states of eq 2.9 obey
//! `z1' = z2`, `z2' = -a1 z2 - a0 z1 + V` and the moment is `u = b0 z1 + b1 z2`.
//! Eq 2.10 prints `u'` on the left-hand side; the realization of eq 2.8 gives `u` itself
//! (docs/model.md, "eq 2.10").
//!
//! Discretization independence: the seed identifies `C` and `K_u` on the whole strip. An
//! element of length `L_i` holds the fraction `L_i/L` of the strip's capacitance and
//! conductance, so its charge and current scale by `L_i/L`, while its moment (which depends
//! on the charge density, not the total) equals the whole strip's moment under the same
//! voltage. The moment path therefore uses the whole-strip `K_u C` for every element and
//! only the current is scaled by the length fraction.

use crate::params::ElectricalParams;

/// Coefficients of one element's electromechanical model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementElectro {
    /// `a0` of eq 2.6, 1/s^2.
    pub a0: f64,
    /// `a1` of eq 2.6, 1/s.
    pub a1: f64,
    /// `b0` of eq 2.6, N m / (V s^2).
    pub b0: f64,
    /// `b1` of eq 2.6, N m / (V s).
    pub b1: f64,
    /// The element's share of the strip's capacitance, farad.
    pub capacitance_f: f64,
    /// The element's parallel resistance `R2 L / L_i`, ohm.
    pub r2_ohm: f64,
    /// The moment time constant `tau_u`, seconds (needed to recover the charge).
    pub tau_u_s: f64,
}

impl ElementElectro {
    /// The element of length fraction `fraction = L_i / L` of a strip with `params`.
    /// `moment_scale` multiplies the moment path (1 for the seed's constants).
    pub fn new(params: &ElectricalParams, fraction: f64, moment_scale: f64) -> Self {
        let tq = params.tau_q_s;
        let tu = params.tau_u_s;
        let a0 = 1.0 / (tq * tu);
        let a1 = (tq + tu) / (tq * tu);
        let gain = moment_scale * params.k_u_nm_per_c * params.capacitance_f;
        Self {
            a0,
            a1,
            b0: gain * a0,
            b1: gain * params.tau_u2_s * a0,
            capacitance_f: params.capacitance_f * fraction,
            r2_ohm: params.r2_ohm / fraction,
            tau_u_s: tu,
        }
    }

    /// Time derivative of `(z1, z2)` under voltage `v` (eq 2.9).
    #[inline]
    pub fn derivative(&self, z1: f64, z2: f64, v: f64) -> (f64, f64) {
        (z2, -self.a1 * z2 - self.a0 * z1 + v)
    }

    /// Bending moment `u = b0 z1 + b1 z2` (eq 2.10 corrected, eq 2.12), N m.
    #[inline]
    pub fn moment(&self, z1: f64, z2: f64) -> f64 {
        self.b0 * z1 + self.b1 * z2
    }

    /// Charge on the double-layer capacitance (eq 2.1), coulomb:
    /// `Q/V = C/(tau_Q s + 1) = C a0 (tau_u s + 1) / (s^2 + a1 s + a0)`.
    #[inline]
    pub fn charge(&self, z1: f64, z2: f64) -> f64 {
        self.capacitance_f * self.a0 * (self.tau_u_s * z2 + z1)
    }

    /// Terminal current `I = V/R2 + dQ/dt` (eq 2.2), ampere.
    #[inline]
    pub fn current(&self, z1: f64, z2: f64, v: f64) -> f64 {
        let (_, dz2) = self.derivative(z1, z2, v);
        v / self.r2_ohm + self.capacitance_f * self.a0 * (self.tau_u_s * dz2 + z2)
    }

    /// Steady-state moment per volt (DC gain of eq 2.6), N m / V.
    pub fn dc_moment_per_volt(&self) -> f64 {
        self.b0 / self.a0
    }

    /// Moment per volt at angular frequency `omega_rad_s` (magnitude of eq 2.6).
    pub fn moment_gain_at(&self, omega_rad_s: f64) -> f64 {
        let num = (self.b0 * self.b0 + (self.b1 * omega_rad_s).powi(2)).sqrt();
        let re = self.a0 - omega_rad_s * omega_rad_s;
        let im = self.a1 * omega_rad_s;
        num / (re * re + im * im).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_match_eq_2_6_for_table_4_3() {
        let p = ElectricalParams::table_4_3();
        let e = ElementElectro::new(&p, 1.0, 1.0);
        let tq = 1.5251;
        let tu = 1.5129;
        assert!((e.a0 - 1.0 / (tq * tu)).abs() < 1e-12);
        assert!((e.a1 - (tq + tu) / (tq * tu)).abs() < 1e-12);
        // DC gain of eq 2.6 is K_u C.
        assert!((e.dc_moment_per_volt() - 3.3012e-4 * 0.15562).abs() < 1e-15);
        // The zero at 1/tau_u2 raises the 2 Hz gain above the DC gain (relaxation).
        assert!(e.moment_gain_at(2.0 * std::f64::consts::PI * 2.0) > e.dc_moment_per_volt());
    }

    #[test]
    fn current_dc_is_v_over_r2_and_instant_is_v_over_parallel() {
        let p = ElectricalParams::table_4_3();
        let e = ElementElectro::new(&p, 1.0, 1.0);
        // At rest (z = 0) a voltage step draws V (1/R2 + 1/R1): eq 2.2 at s -> infinity.
        let i0 = e.current(0.0, 0.0, 1.0);
        assert!((i0 - (1.0 / 145.0 + 1.0 / p.r1_ohm())).abs() < 1e-9, "{i0}");
        // At steady state z1 = V/a0, z2 = 0: I = V/R2 (eq 2.2 at s = 0).
        let i_ss = e.current(1.0 / e.a0, 0.0, 1.0);
        assert!((i_ss - 1.0 / 145.0).abs() < 1e-12);
        // Charge at steady state is C V.
        assert!((e.charge(1.0 / e.a0, 0.0) - 0.15562).abs() < 1e-12);
    }

    #[test]
    fn element_fraction_scales_current_not_moment() {
        let p = ElectricalParams::table_4_3();
        let whole = ElementElectro::new(&p, 1.0, 1.0);
        let half = ElementElectro::new(&p, 0.5, 1.0);
        assert_eq!(whole.moment(1.0, 2.0), half.moment(1.0, 2.0));
        assert!((2.0 * half.current(0.1, 0.2, 3.0) - whole.current(0.1, 0.2, 3.0)).abs() < 1e-12);
    }
}
