//! Electrical and electromechanical constants of an IPMC strip (Tables 3.2, 3.4 and 4.3).
//!
//! The seed gives `R2`, `C` and `tau_Q = R1 C`; `R1` is derived (eq 2.1). The moment model
//! (eq 2.3 or, with relaxation, eq 2.5) takes `K_u`, `tau_u` and the relaxation constant
//! `tau_u2`; `tau_u2 = 0` selects eq 2.3.

use serde::{Deserialize, Serialize};

use crate::error::{require_non_negative, require_positive, ModelError};

/// Electrical (RC, eq 2.1-2.2) and moment (eq 2.3/2.5) constants of a whole strip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElectricalParams {
    /// Parallel (leakage) resistance `R2` of Fig. 2.3, ohm. Default 145 (Table 4.3).
    #[serde(default = "defaults::r2_ohm")]
    pub r2_ohm: f64,
    /// Double-layer capacitance `C` of the whole strip, farad. Default 0.15562 (Table 4.3).
    #[serde(default = "defaults::capacitance_f")]
    pub capacitance_f: f64,
    /// Charging time constant `tau_Q = R1 C`, seconds. Default 1.5251 (Table 4.3).
    #[serde(default = "defaults::tau_q_s")]
    pub tau_q_s: f64,
    /// Moment per charge `K_u` of the whole strip, N m per coulomb. Default 1.8718e-5:
    /// Table 4.3's 3.3012e-4 times the calibration factor [`K_U_CALIBRATION`] that makes
    /// the vehicle reproduce the seed's speed map (docs/model.md, "Calibration").
    #[serde(default = "defaults::k_u_nm_per_c")]
    pub k_u_nm_per_c: f64,
    /// Moment time constant `tau_u`, seconds. Default 1.5129 (Table 4.3).
    #[serde(default = "defaults::tau_u_s")]
    pub tau_u_s: f64,
    /// Relaxation time constant `tau_u2` of the lead zero of eq 2.5, seconds; 0 selects
    /// the first-order moment model of eq 2.3. Default 57.3786 (Table 4.3).
    #[serde(default = "defaults::tau_u2_s")]
    pub tau_u2_s: f64,
}

mod defaults {
    pub fn r2_ohm() -> f64 {
        145.0
    }
    pub fn capacitance_f() -> f64 {
        0.15562
    }
    pub fn tau_q_s() -> f64 {
        1.5251
    }
    pub fn k_u_nm_per_c() -> f64 {
        super::TABLE_4_3_K_U * super::K_U_CALIBRATION
    }
    pub fn tau_u_s() -> f64 {
        1.5129
    }
    pub fn tau_u2_s() -> f64 {
        57.3786
    }
}

/// `K_u` of Table 4.3 as printed, N m per coulomb.
pub const TABLE_4_3_K_U: f64 = 3.3012e-4;

/// The factor on Table 4.3's `K_u` that makes the tethered vehicle's steady speeds match the
/// seed's 2.5, 3.5 and 4 V points (eq 5.3, 6.1, 6.2) in the least-squares sense of the log
/// speeds, fitted with the seed's undamped beam (`fin.internal_damping_s = 0`; the fit is
/// `tests/internal_damping.rs`, `fit_k_u_calibration`, which gives 0.05668). As printed, `K_u` bends the 4.3 cm fin by about 7.8 rad at 4 V and 2 Hz: the fin
/// curls and the vehicle spins. See docs/model.md, "Calibration".
pub const K_U_CALIBRATION: f64 = 0.0567;

impl Default for ElectricalParams {
    fn default() -> Self {
        Self::vehicle_calibrated()
    }
}

impl ElectricalParams {
    /// The vehicle's strip with Table 4.3's `K_u` calibrated to the seed's speed map (the
    /// default).
    pub fn vehicle_calibrated() -> Self {
        Self {
            k_u_nm_per_c: defaults::k_u_nm_per_c(),
            ..Self::table_4_3()
        }
    }

    /// The vehicle's strip, identified with relaxation (Table 4.3), exactly as printed.
    pub fn table_4_3() -> Self {
        Self {
            r2_ohm: defaults::r2_ohm(),
            capacitance_f: defaults::capacitance_f(),
            tau_q_s: defaults::tau_q_s(),
            k_u_nm_per_c: TABLE_4_3_K_U,
            tau_u_s: defaults::tau_u_s(),
            tau_u2_s: defaults::tau_u2_s(),
        }
    }

    /// The 4.5 cm bench strip of chapter 3: RC constants of Table 3.4 and the first-order
    /// moment model of Table 3.2 (no relaxation).
    pub fn table_3_2_3_4() -> Self {
        Self {
            r2_ohm: 78.0,
            capacitance_f: 1.382e-2,
            tau_q_s: 0.0106,
            k_u_nm_per_c: 3.6e-4,
            tau_u_s: 2.371,
            tau_u2_s: 0.0,
        }
    }

    /// Series resistance `R1 = tau_Q / C` (eq 2.1), ohm.
    pub fn r1_ohm(&self) -> f64 {
        self.tau_q_s / self.capacitance_f
    }

    /// Whether the relaxation zero of eq 2.5 is active.
    pub fn has_relaxation(&self) -> bool {
        self.tau_u2_s > 0.0
    }

    /// Static moment per volt `K_u C` of eq 2.4/2.6, N m per volt.
    pub fn static_moment_per_volt(&self) -> f64 {
        self.k_u_nm_per_c * self.capacitance_f
    }

    /// Checks every field's physical range; `prefix` is the field path for messages.
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_positive(&format!("{prefix}.r2_ohm"), self.r2_ohm)?;
        require_positive(&format!("{prefix}.capacitance_f"), self.capacitance_f)?;
        require_positive(&format!("{prefix}.tau_q_s"), self.tau_q_s)?;
        require_non_negative(&format!("{prefix}.k_u_nm_per_c"), self.k_u_nm_per_c)?;
        require_positive(&format!("{prefix}.tau_u_s"), self.tau_u_s)?;
        require_non_negative(&format!("{prefix}.tau_u2_s"), self.tau_u2_s)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r1_follows_from_tau_q_and_c() {
        // Table 4.3: tau_q = 1.5251 s, C = 0.15562 F  ->  R1 = 9.800 ohm.
        let p = ElectricalParams::table_4_3();
        assert!((p.r1_ohm() - 9.8002).abs() < 1e-3);
        // Table 3.4: tau_q = 0.0106 s, C = 1.382e-2 F -> R1 = 0.767 ohm.
        let p = ElectricalParams::table_3_2_3_4();
        assert!((p.r1_ohm() - 0.76700).abs() < 1e-4);
        assert!(!p.has_relaxation());
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = ElectricalParams::table_4_3();
        p.capacitance_f = -1.0;
        let e = p.validate("electrical").unwrap_err();
        assert!(e.to_string().contains("electrical.capacitance_f"), "{e}");
    }
}
