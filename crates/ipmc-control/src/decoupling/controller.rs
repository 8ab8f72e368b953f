//! The decoupling controller of ch 6 running as a discrete-time controller: the minimal
//! realization of `D(s)` discretized at the sample period (Tustin by default), the limits of
//! ch 6.3 (amplitude within 4 V, bias within 0.5 V), and observer-form anti-windup.
//!
//! Anti-windup: with `u = H x + J e` and the applied `u_sat`, the state update is
//! `x+ = Phi x + Gamma e + L (u_sat - u)`, with `L` the stabilizing (Kalman-predictor) gain of
//! the pair `(Phi, H)` from the discrete Riccati equation, so `Phi - L H` is stable. Without
//! saturation this is exactly the linear controller; under saturation the controller's
//! integrators (the poles at s = 0 of `q/(1 - q)`) are steered to agree with the command that
//! was really applied instead of winding up (Astrom and Wittenmark's observer form,
//! generalized to the 2x2 controller).

use super::config::DecouplingConfig;
use super::design::{design, DecouplingDesign};
use crate::controller::{
    check_inputs, wrap_angle, Command, Controller, HeadingUnwrapper, LimitsConfig, Measurement,
    Reference,
};
use crate::error::ControlError;
use crate::lti::{dare, discretize, spectral_radius, DiscreteSs, Discretization, Mat};
use crate::plant::LinearPlant;
use nalgebra::DVector;

/// The discretized controller for one sample period.
#[derive(Debug, Clone)]
struct Sampled {
    sys: DiscreteSs,
    aw_gain: Mat,
}

/// The ch 6 decoupling controller.
#[derive(Debug, Clone)]
pub struct DecouplingController {
    design: DecouplingDesign,
    limits: LimitsConfig,
    method: Discretization,
    anti_windup: bool,
    frequency_hz: f64,
    sampled: Option<Sampled>,
    /// The continuous-time controller state (so a change of sample period keeps it).
    x: DVector<f64>,
    last_e: DVector<f64>,
    unwrap: HeadingUnwrapper,
}

fn sample(
    design: &DecouplingDesign,
    dt_s: f64,
    method: Discretization,
) -> Result<Sampled, ControlError> {
    let sys = discretize(&design.realization, dt_s, method)?;
    let n = sys.order();
    let p = sys.h.nrows();
    // Observer gain from the DARE of the dual pair; the weights only set how fast the states
    // are pulled back to the applied command, any positive choice is stabilizing.
    let x = dare(
        &sys.phi.transpose(),
        &sys.h.transpose(),
        &Mat::identity(n, n),
        &Mat::identity(p, p),
    )?;
    let s = Mat::identity(p, p) + &sys.h * &x * sys.h.transpose();
    let s_inv = s.try_inverse().ok_or_else(|| ControlError::Singular {
        name: "anti-windup innovation covariance".into(),
        reason: "R + H P H^T is singular".into(),
    })?;
    let aw_gain = &sys.phi * &x * sys.h.transpose() * s_inv;
    let rho = spectral_radius(&(&sys.phi - &aw_gain * &sys.h));
    if rho >= 1.0 {
        return Err(ControlError::design(
            "decoupling",
            format!("the anti-windup observer is not stable (spectral radius {rho:.4})"),
        ));
    }
    Ok(Sampled { sys, aw_gain })
}

impl DecouplingController {
    /// Designs the controller for `plant` from a scenario's configuration.
    pub fn new(
        cfg: &DecouplingConfig,
        plant: &LinearPlant,
        field: &str,
    ) -> Result<Self, ControlError> {
        cfg.validate(field)?;
        let q11 = cfg.speed_response.tf(&format!("{field}.speed_response"))?;
        let q22 = cfg
            .heading_response
            .tf(&format!("{field}.heading_response"))?;
        let design = design(plant, &q11, &q22, field)?;
        let n = design.realization.order();
        Ok(DecouplingController {
            design,
            limits: cfg.limits,
            method: cfg.discretization,
            anti_windup: cfg.anti_windup,
            frequency_hz: cfg.frequency_hz,
            sampled: None,
            x: DVector::zeros(n),
            last_e: DVector::zeros(2),
            unwrap: HeadingUnwrapper::default(),
        })
    }

    /// The design (transfer functions and realization), for reports.
    pub fn design(&self) -> &DecouplingDesign {
        &self.design
    }

    /// Maps between the continuous state `x` and the discrete state `w` of the Tustin form
    /// used by [`discretize`]: `x = (I - A h/2)^{-1} (w + B h/2 e)`.
    fn to_discrete_state(&self, h: f64) -> Result<DVector<f64>, ControlError> {
        match self.method {
            Discretization::Zoh => Ok(self.x.clone()),
            Discretization::Tustin => {
                let r = &self.design.realization;
                let n = r.order();
                let m = Mat::identity(n, n) - &r.a * (h / 2.0);
                Ok(m * &self.x - &r.b * &self.last_e * (h / 2.0))
            }
        }
    }

    fn to_continuous_state(
        &self,
        w: &DVector<f64>,
        e: &DVector<f64>,
        h: f64,
    ) -> Result<DVector<f64>, ControlError> {
        match self.method {
            Discretization::Zoh => Ok(w.clone()),
            Discretization::Tustin => {
                let r = &self.design.realization;
                let n = r.order();
                let m = Mat::identity(n, n) - &r.a * (h / 2.0);
                let rhs = w + &r.b * e * (h / 2.0);
                m.lu().solve(&rhs).ok_or_else(|| ControlError::Singular {
                    name: "I - A h/2".into(),
                    reason: "the Tustin state map is singular".into(),
                })
            }
        }
    }
}

impl Controller for DecouplingController {
    fn step(
        &mut self,
        reference: &Reference,
        measurement: &Measurement,
        dt_s: f64,
    ) -> Result<Command, ControlError> {
        check_inputs(reference, measurement, dt_s)?;
        let stale = self
            .sampled
            .as_ref()
            .is_none_or(|s| (s.sys.dt_s - dt_s).abs() > 1e-9 * dt_s);
        if stale {
            self.sampled = Some(sample(&self.design, dt_s, self.method)?);
        }
        let heading = self.unwrap.unwrap(measurement.heading_rad);
        let e = DVector::from_column_slice(&[
            reference.speed_ref_mps - measurement.speed_mps,
            wrap_angle(reference.heading_ref_rad - heading),
        ]);
        let w = self.to_discrete_state(dt_s)?;
        let s = self
            .sampled
            .as_ref()
            .ok_or_else(|| ControlError::design("decoupling", "controller not sampled"))?;
        let u = &s.sys.h * &w + &s.sys.j * &e;
        let (a, b, sat) = self.limits.apply(u[0], u[1]);
        let mut w_next = &s.sys.phi * &w + &s.sys.gamma * &e;
        if self.anti_windup && sat.any() {
            let du = DVector::from_column_slice(&[a - u[0], b - u[1]]);
            w_next += &s.aw_gain * du;
        }
        // The state update belongs to the next sample; store it in continuous form with the
        // error it was computed with (the Tustin map needs it).
        self.last_e = e.clone();
        self.x = self.to_continuous_state(&w_next, &e, dt_s)?;
        if self.x.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::Diverged {
                t_s: measurement.t_s,
                state: format!("decoupling controller state {:?}", self.x.as_slice()),
            });
        }
        Ok(Command {
            amplitude_v: a,
            bias_v: b,
            frequency_hz: self.frequency_hz,
            saturated: sat,
            reference_clamped: false,
        })
    }

    fn reset(&mut self) {
        self.x.fill(0.0);
        self.last_e.fill(0.0);
        self.unwrap.reset();
    }

    fn name(&self) -> &'static str {
        "decoupling"
    }
}
