//! Exact response of a whole strip to a sampled voltage (eq 2.1, 2.2, 2.6), for bench
//! experiments: blocking-force and current measurements (seed ch 3.2 and 4.3.4).
//!
//! Between two samples the voltage is taken as linear (first-order hold); the 2-state
//! linear system of eq 2.9 is then advanced exactly with a 4x4 matrix exponential, so
//! irregular sampling and time constants far below the sample interval (Table 3.4's
//! `tau_Q = 0.0106 s`) are handled without a step-size choice.

use nalgebra::Matrix4;

use super::ElementElectro;
use crate::error::ModelError;
use crate::params::ElectricalParams;

/// Charge, current and moment of a strip at the sample times of its voltage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StripResponse {
    /// Sample times, seconds.
    pub t_s: Vec<f64>,
    /// Charge on the double layer (eq 2.1), coulomb.
    pub charge_c: Vec<f64>,
    /// Terminal current (eq 2.2), ampere.
    pub current_a: Vec<f64>,
    /// Bending moment (eq 2.6), N m.
    pub moment_nm: Vec<f64>,
}

impl StripResponse {
    /// The blocking force at the tip of a strip of length `length_m`, from eq 3.21
    /// (`u = 2 L f / 3`), newton.
    pub fn blocking_force_n(&self, length_m: f64) -> Vec<f64> {
        self.moment_nm.iter().map(|u| 1.5 * u / length_m).collect()
    }
}

/// Simulates the whole strip (one element, fraction 1) from rest under the voltage samples
/// `(t_s[k], voltage_v[k])`, linear between samples.
pub fn simulate_strip(
    params: &ElectricalParams,
    t_s: &[f64],
    voltage_v: &[f64],
) -> Result<StripResponse, ModelError> {
    if t_s.len() != voltage_v.len() {
        return Err(ModelError::InvalidInput(format!(
            "{} times but {} voltages",
            t_s.len(),
            voltage_v.len()
        )));
    }
    if t_s.is_empty() {
        return Err(ModelError::InvalidInput("no samples".into()));
    }
    params.validate("electrical")?;
    let e = ElementElectro::new(params, 1.0, 1.0);
    if ![e.a0, e.a1, e.b0, e.b1].iter().all(|c| c.is_finite()) {
        // Time constants so small that 1/(tau_Q tau_u) overflows: the matrix exponential
        // below would never return.
        return Err(ModelError::InvalidInput(format!(
            "the electrical time constants tau_q_s = {} and tau_u_s = {} are too small to simulate",
            params.tau_q_s, params.tau_u_s
        )));
    }
    // Augmented state [z1, z2, v, dv/dt] with dv/dt constant over an interval.
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0, //
        -e.a0, -e.a1, 1.0, 0.0, //
        0.0, 0.0, 0.0, 1.0, //
        0.0, 0.0, 0.0, 0.0,
    );
    let mut out = StripResponse {
        t_s: t_s.to_vec(),
        ..Default::default()
    };
    let (mut z1, mut z2) = (0.0, 0.0);
    let mut cached: Option<(f64, Matrix4<f64>)> = None;
    for k in 0..t_s.len() {
        if k > 0 {
            let dt = t_s[k] - t_s[k - 1];
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(ModelError::InvalidInput(format!(
                    "time must increase strictly: t[{}] = {} after t[{}] = {}",
                    k,
                    t_s[k],
                    k - 1,
                    t_s[k - 1]
                )));
            }
            let phi = match cached {
                Some((h, m)) if (h - dt).abs() <= 1e-12 * dt => m,
                _ => {
                    let m = (a * dt).exp();
                    cached = Some((dt, m));
                    m
                }
            };
            let slope = (voltage_v[k] - voltage_v[k - 1]) / dt;
            let x = phi * nalgebra::Vector4::new(z1, z2, voltage_v[k - 1], slope);
            z1 = x[0];
            z2 = x[1];
        }
        let v = voltage_v[k];
        if !v.is_finite() {
            return Err(ModelError::InvalidInput(format!(
                "voltage at sample {k} is not finite"
            )));
        }
        out.charge_c.push(e.charge(z1, z2));
        out.current_a.push(e.current(z1, z2, v));
        out.moment_nm.push(e.moment(z1, z2));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic step response of eq 2.1: Q(t) = C V (1 - exp(-t / tau_Q)).
    #[test]
    fn step_charge_matches_eq_2_1() {
        let p = ElectricalParams::table_4_3();
        let t: Vec<f64> = (0..=400).map(|k| k as f64 * 0.05).collect();
        // A step applied just after t = 0: hold 4 V from the first sample on.
        let v = vec![4.0; t.len()];
        let r = simulate_strip(&p, &t, &v).unwrap();
        for (k, &tk) in t.iter().enumerate() {
            let q = p.capacitance_f * 4.0 * (1.0 - (-tk / p.tau_q_s).exp());
            assert!((r.charge_c[k] - q).abs() < 1e-9 * (1.0 + q.abs()), "t={tk}");
        }
        // Eq 2.6 at steady state (t = 20 s, ~13 tau): u -> K_u C V, relaxed.
        let u_ss = p.k_u_nm_per_c * p.capacitance_f * 4.0;
        let last = *r.moment_nm.last().unwrap();
        assert!((last - u_ss).abs() < 0.01 * u_ss, "{last} vs {u_ss}");
        // Relaxation: the moment first overshoots far above its final value (eq 2.5).
        let peak = r.moment_nm.iter().cloned().fold(0.0, f64::max);
        assert!(peak > 5.0 * u_ss);
    }

    #[test]
    fn first_order_moment_has_no_overshoot() {
        let p = ElectricalParams::table_3_2_3_4();
        let t: Vec<f64> = (0..=300).map(|k| k as f64 * 0.1).collect();
        let v = vec![4.0; t.len()];
        let r = simulate_strip(&p, &t, &v).unwrap();
        let u_ss = p.k_u_nm_per_c * p.capacitance_f * 4.0;
        // Eq 2.4: u(t) -> K_u C V monotonically; after 30 s (12.7 tau_u) within 0.01 %.
        assert!(r.moment_nm.windows(2).all(|w| w[1] >= w[0] - 1e-15));
        assert!((r.moment_nm.last().unwrap() - u_ss).abs() < 1e-4 * u_ss);
    }

    #[test]
    fn rejects_non_monotonic_time() {
        let p = ElectricalParams::table_4_3();
        let err = simulate_strip(&p, &[0.0, 1.0, 1.0], &[0.0, 1.0, 1.0]).unwrap_err();
        assert!(err.to_string().contains("increase"));
    }
}
