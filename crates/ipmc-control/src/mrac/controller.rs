//! The output-feedback MIMO MRAC of ch 8 as a discrete-time controller.
//!
//! Signals (eq 8.19, with `nu` the observability index and `Lambda(s) = (s + lambda_f)^(nu-1)`):
//! `omega_1 = A(s)/Lambda(s) u`, `omega_2 = A(s)/Lambda(s) y`, `omega = [omega_1; omega_2; y; r]`
//! (dimension `4 nu`, 16 for the seed's plant), `Omega_1 = [omega; u_2]`, `Omega_2 = omega`
//! (eq 8.27-8.28, 17 and 16), `xi_i = Omega_i/(s + lambda)` (eq 8.31).
//!
//! Control law (eq 8.34): `u = Omega^T Theta + xi^T Theta'`, computed row by row: first
//! `u_2 = Omega_2^T Theta_2 + xi_2^T Theta_2'`, then `u_1`, which needs `u_2` through `Omega_1`
//! (this ordering is what the upper-triangular `U_s` of the SDU factorization buys).
//!
//! Adaptive law (eq 8.40): `Theta_i' = -sgn(d_si) Gamma_i xi_i e_i` with `e = y - y_m`
//! (eq 8.9) and `y_m = W_m r` (eq 8.10), optionally with `-sigma Gamma_i Theta_i` and a
//! projection onto a ball. `Theta(0) = 0` (ch 8.4).
//!
//! Sampling: the filters and the reference model advance with exact zero-order-hold steps
//! (the command is held between samples); `Theta` advances by forward Euler with the same
//! `Theta'` the control law used.

use super::config::MracConfig;
use super::filters::FilterBank;
use super::hfg::{analyze, design_plant, MracStructure};
use crate::controller::{
    check_inputs, wrap_angle, Command, Controller, HeadingUnwrapper, Measurement, Reference,
    Telemetry, VoltagePriority,
};
use crate::error::ControlError;
use crate::lti::{Poly, StateSpace, Tf, C64};
use crate::plant::LinearPlant;
use nalgebra::DVector;

/// The ch 8 MRAC.
#[derive(Debug, Clone)]
pub struct MracController {
    cfg: MracConfig,
    structure: MracStructure,
    signs: [f64; 2],
    nf: usize,
    u_filters: FilterBank,
    y_filters: FilterBank,
    xi_filters: FilterBank,
    model: FilterBank,
    prefilter: Option<FilterBank>,
    theta1: DVector<f64>,
    theta2: DVector<f64>,
    unwrap: HeadingUnwrapper,
    telemetry: Telemetry,
    last_amplitude_v: f64,
}

fn siso(g: &Tf, name: &str) -> Result<StateSpace, ControlError> {
    StateSpace::from_tf(g, name)
}

impl MracController {
    /// Designs the controller; `plant` supplies only structure and gain signs.
    pub fn new(cfg: &MracConfig, plant: &LinearPlant, field: &str) -> Result<Self, ControlError> {
        cfg.validate(field)?;
        let scale = [cfg.speed_units_per_mps, cfg.heading_units_per_rad];
        let g = design_plant(plant, cfg.bias_prefilter_rad_per_s, scale)?;
        let structure = analyze(&g)?;
        let signs = structure.gain.signs();
        let nu = structure.observability_index;
        let nf = nu.saturating_sub(1);
        let lam_f = cfg.signal_filter_pole_rad_per_s;
        let big_lambda = Poly::from_roots(&vec![C64::new(-lam_f, 0.0); nf], 1.0);
        let u_filter = siso(&Tf::new(Poly::constant(1.0), big_lambda)?, "1/Lambda")?;
        let lam = cfg.filter_pole_rad_per_s;
        let a = cfg.model_pole_rad_per_s;
        let l_inv = siso(&Tf::from_descending(&[1.0], &[1.0, lam])?, "1/L")?;
        let w_m = siso(
            &Tf::new(
                Poly::constant(a * lam),
                Poly::from_descending(&[1.0, a + lam, a * lam]),
            )?,
            "W_m",
        )?;
        let omega_len = 4 * nf + 4;
        let prefilter = match cfg.bias_prefilter_rad_per_s {
            Some(p) => Some(FilterBank::new(
                siso(&Tf::from_descending(&[p], &[1.0, p])?, "bias prefilter")?,
                1,
            )),
            None => None,
        };
        Ok(MracController {
            cfg: cfg.clone(),
            structure,
            signs,
            nf,
            u_filters: FilterBank::new(u_filter.clone(), 2),
            y_filters: FilterBank::new(u_filter, 2),
            xi_filters: FilterBank::new(l_inv, omega_len + 1),
            model: FilterBank::new(w_m, 2),
            prefilter,
            theta1: DVector::zeros(omega_len + 1),
            theta2: DVector::zeros(omega_len),
            unwrap: HeadingUnwrapper::default(),
            telemetry: Telemetry::default(),
            last_amplitude_v: 0.0,
        })
    }

    /// The structural analysis (realization, observability index, B_o and its factors).
    pub fn structure(&self) -> &MracStructure {
        &self.structure
    }

    /// The adaptive parameters `Theta_1`, `Theta_2`.
    pub fn parameters(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.theta1, &self.theta2)
    }

    fn omega(&self, y: [f64; 2], r: [f64; 2]) -> DVector<f64> {
        let nf = self.nf;
        let mut w = DVector::zeros(4 * nf + 4);
        for ch in 0..2 {
            w.rows_mut(ch * nf, nf).copy_from(self.u_filters.state(ch));
            w.rows_mut(2 * nf + ch * nf, nf)
                .copy_from(self.y_filters.state(ch));
        }
        w[4 * nf] = y[0];
        w[4 * nf + 1] = y[1];
        w[4 * nf + 2] = r[0];
        w[4 * nf + 3] = r[1];
        w
    }

    fn project(&self, theta: &mut DVector<f64>, other_norm_sq: f64) {
        if let Some(m) = self.cfg.parameter_norm_max {
            let total = (theta.norm_squared() + other_norm_sq).sqrt();
            if total > m {
                *theta *= m / total;
            }
        }
    }
}

impl Controller for MracController {
    fn step(
        &mut self,
        reference: &Reference,
        measurement: &Measurement,
        dt_s: f64,
    ) -> Result<Command, ControlError> {
        check_inputs(reference, measurement, dt_s)?;
        let sc = [self.cfg.speed_units_per_mps, self.cfg.heading_units_per_rad];
        let heading = self.unwrap.unwrap(measurement.heading_rad);
        // Take the nearest equivalent of the heading reference, so a reference given modulo
        // 2 pi does not send the vehicle the long way round.
        let heading_ref = heading + wrap_angle(reference.heading_ref_rad - heading);
        let y = [sc[0] * measurement.speed_mps, sc[1] * heading];
        let r = [sc[0] * reference.speed_ref_mps, sc[1] * heading_ref];
        let y_m = [self.model.output(0), self.model.output(1)];
        let e = [y[0] - y_m[0], y[1] - y_m[1]];
        let omega = self.omega(y, r);
        let n = omega.len();
        let xi2: DVector<f64> =
            DVector::from_iterator(n, (0..n).map(|k| self.xi_filters.output(k)));
        let mut xi1 = DVector::zeros(n + 1);
        xi1.rows_mut(0, n).copy_from(&xi2);
        xi1[n] = self.xi_filters.output(n);
        let (g1, g2, sigma) = (self.cfg.gamma_speed, self.cfg.gamma_heading, self.cfg.sigma);
        // Under saturation the adaptation keeps running on the applied input (which the
        // filters see); freezing it instead can lock the loop at the limit, because the
        // parameters that put it there never change.
        // The normalized law divides the gradient by m^2 = 1 + kappa xi^T xi, so the
        // adaptation's own loop gain stays below Gamma/kappa however large the regressor:
        // sampled at 20 Hz the unnormalized law of eq 8.40 is unstable (docs/control.md).
        let kappa = self.cfg.normalization;
        let m1 = 1.0 + kappa * xi1.norm_squared();
        let m2 = 1.0 + kappa * xi2.norm_squared();
        let dtheta1 = &xi1 * (-self.signs[0] * g1 * e[0] / m1) - &self.theta1 * (sigma * g1);
        let dtheta2 = &xi2 * (-self.signs[1] * g2 * e[1] / m2) - &self.theta2 * (sigma * g2);
        let u2 = omega.dot(&self.theta2) + xi2.dot(&dtheta2);
        let lim = self.cfg.limits;
        let mut bias_bound = lim
            .peak_max_v
            .map_or(lim.bias_max_abs_v, |p| p.min(lim.bias_max_abs_v));
        if self.cfg.voltage_priority == VoltagePriority::Amplitude {
            // The amplitude of this step depends on u_2 (through Omega_1), so the room left
            // for the bias is taken from the amplitude applied at the previous step.
            if let Some(p) = lim.peak_max_v {
                bias_bound = bias_bound.min((p - self.last_amplitude_v.abs()).max(0.0));
            }
        }
        let u2_applied = u2.clamp(-bias_bound, bias_bound);
        let mut big_omega1 = DVector::zeros(n + 1);
        big_omega1.rows_mut(0, n).copy_from(&omega);
        big_omega1[n] = u2_applied;
        let u1 = big_omega1.dot(&self.theta1) + xi1.dot(&dtheta1);
        let b_now = self.prefilter.as_ref().map_or(u2_applied, |f| f.output(0));
        let (a_cmd, b_cmd, mut sat) = lim.apply_with(self.cfg.voltage_priority, u1, b_now);
        self.last_amplitude_v = a_cmd;
        if u2_applied != u2 {
            sat.bias = true;
        }
        if !(u1.is_finite() && u2.is_finite()) {
            return Err(ControlError::Diverged {
                t_s: measurement.t_s,
                state: format!("MRAC command u = [{u1:.4e}, {u2:.4e}], ||Theta|| = {:.4e}, e = [{:.4e}, {:.4e}]", (self.theta1.norm_squared() + self.theta2.norm_squared()).sqrt(), e[0], e[1]),
            });
        }
        // Advance everything to the next sample.
        self.theta1 += &dtheta1 * dt_s;
        self.theta2 += &dtheta2 * dt_s;
        let n2 = self.theta2.norm_squared();
        let mut t1 = self.theta1.clone();
        self.project(&mut t1, n2);
        self.theta1 = t1;
        let n1 = self.theta1.norm_squared();
        let mut t2 = self.theta2.clone();
        self.project(&mut t2, n1);
        self.theta2 = t2;
        self.u_filters.advance(&[a_cmd, u2_applied], dt_s)?;
        self.y_filters.advance(&y, dt_s)?;
        self.xi_filters.advance(big_omega1.as_slice(), dt_s)?;
        self.model.advance(&r, dt_s)?;
        if let Some(f) = self.prefilter.as_mut() {
            f.advance(&[u2_applied], dt_s)?;
        }
        let norm = (self.theta1.norm_squared() + self.theta2.norm_squared()).sqrt();
        if !norm.is_finite() {
            return Err(ControlError::Diverged {
                t_s: measurement.t_s,
                state: "the MRAC parameters became non-finite".into(),
            });
        }
        self.telemetry = Telemetry {
            model_speed_mps: Some(y_m[0] / sc[0]),
            model_heading_rad: Some(y_m[1] / sc[1]),
            parameter_norm: Some(norm),
            feedforward_amplitude_v: None,
        };
        Ok(Command {
            amplitude_v: a_cmd,
            bias_v: b_cmd,
            frequency_hz: self.cfg.frequency_hz,
            saturated: sat,
            reference_clamped: false,
        })
    }

    fn reset(&mut self) {
        self.u_filters.reset();
        self.y_filters.reset();
        self.xi_filters.reset();
        self.model.reset();
        if let Some(f) = self.prefilter.as_mut() {
            f.reset();
        }
        self.theta1.fill(0.0);
        self.theta2.fill(0.0);
        self.unwrap.reset();
        self.telemetry = Telemetry::default();
        self.last_amplitude_v = 0.0;
    }

    fn name(&self) -> &'static str {
        "mrac"
    }

    fn telemetry(&self) -> Telemetry {
        self.telemetry
    }
}
