//! The simulator: the model of eq 4.16 (or 3.20) under an error-controlled integrator.
//!
//! Output samples are taken on a fixed grid `k / sample_rate_hz` by the integrator's dense
//! output, so the output rate never constrains the step. Input discontinuities (a step, a
//! schedule change, a controller update) restart the integrator there. In closed loop the
//! error norm weighs the fin's top modes down (`top_modes.rs`). A mass matrix that
//! stops being positive definite is reported as a non-finite state with its time.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::top_modes::top_mode_transform;
use super::Summary;
use crate::dynamics::{ModelConfig, Sample, VehicleModel};
use crate::effects::Effect;
use crate::error::ModelError;
use crate::input::VoltageSource;
use crate::math::DMat;
use crate::solver::{
    Integrator, JacobianStructure, OdeSystem, SolverOptions, SolverStats,
    CLOSED_LOOP_TOP_MODE_WEIGHT,
};

/// The cost of the vehicle model's analytic Jacobian in right-hand sides (for the
/// Rosenbrock schemes' reuse policy).
const JACOBIAN_COST_RHS: f64 = 3.0;

impl OdeSystem for VehicleModel {
    fn dim(&self) -> usize {
        self.state_dim()
    }

    /// `y = [q, q', Z]`: `dq/dt = q'`, and the electrical states of eq 2.11 do not depend
    /// on the mechanics (effects transform voltages from time and `Z` only).
    fn jacobian_structure(&self) -> JacobianStructure {
        JacobianStructure::SecondOrder {
            positions: self.dofs(),
        }
    }

    /// The analytic Jacobian of `dynamics/jacobian.rs` (finite differences when effects
    /// are present).
    fn jacobian_at(&mut self, t_s: f64, y: &[f64], f0: &[f64], jac: &mut DMat) -> bool {
        self.analytic_jacobian(t_s, y, f0, jac)
    }

    /// Measured with callgrind at n = 2: one analytic Jacobian costs about as many machine
    /// instructions as JACOBIAN_COST_RHS right-hand sides.
    fn jacobian_cost_rhs(&self) -> f64 {
        JACOBIAN_COST_RHS
    }

    fn time_difference(
        &mut self,
        t_s: f64,
        t_probe_s: f64,
        y: &[f64],
        f0: &[f64],
        dfdt: &mut [f64],
    ) -> bool {
        VehicleModel::time_difference(self, t_s, t_probe_s, y, f0, dfdt)
    }

    fn rhs(&mut self, t_s: f64, y: &[f64], dy: &mut [f64]) {
        if !VehicleModel::rhs(self, t_s, y, dy) {
            // The mass matrix lost positive definiteness: poison the derivative so the
            // integrator reports the time and state instead of continuing.
            dy.iter_mut().for_each(|d| *d = f64::NAN);
        }
    }
}

/// A model under integration.
#[derive(Debug)]
pub struct Simulator {
    model: VehicleModel,
    integrator: Integrator,
    breakpoints: Vec<f64>,
    scratch: Vec<f64>,
}

impl Simulator {
    /// Builds the model from `config` and `effects`, at rest at `t = 0`, driven by `input`.
    pub fn new(
        config: &ModelConfig,
        effects: Vec<Arc<dyn Effect>>,
        solver: &SolverOptions,
        input: Arc<dyn VoltageSource>,
    ) -> Result<Self, ModelError> {
        solver.validate()?;
        let model = VehicleModel::new(config, effects)?;
        let y0 = model.rest_state();
        Self::from_state(model, solver, input, 0.0, &y0)
    }

    /// Wraps an already built `model` starting from state `y0` at `t0_s`.
    pub fn from_state(
        mut model: VehicleModel,
        solver: &SolverOptions,
        input: Arc<dyn VoltageSource>,
        t0_s: f64,
        y0: &[f64],
    ) -> Result<Self, ModelError> {
        solver.validate()?;
        if y0.len() != model.state_dim() {
            return Err(ModelError::InvalidInput(format!(
                "initial state has {} entries, the model needs {}",
                y0.len(),
                model.state_dim()
            )));
        }
        let mut breakpoints = input.breakpoints();
        breakpoints.retain(|&b| b > t0_s);
        breakpoints.sort_by(f64::total_cmp);
        model.set_source(input);
        let mut integrator = Integrator::new(solver, t0_s, y0)?;
        integrator.set_error_transform(top_mode_transform(
            &mut model,
            solver.top_mode_above_hz,
            solver.top_mode_weight.unwrap_or(1.0),
        ))?;
        Ok(Self {
            scratch: vec![0.0; y0.len()],
            model,
            integrator,
            breakpoints,
        })
    }

    /// The model, mutably (energy, mass matrix and samples need scratch space).
    pub fn model_mut(&mut self) -> &mut VehicleModel {
        &mut self.model
    }

    /// Current time, s.
    pub fn t_s(&self) -> f64 {
        self.integrator.t()
    }

    /// Current state `[q, q', Z]`.
    pub fn state(&self) -> &[f64] {
        self.integrator.y()
    }

    /// The model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// Integrator statistics.
    pub fn stats(&self) -> &SolverStats {
        self.integrator.stats()
    }

    /// Weighs the fin's top modes by [`CLOSED_LOOP_TOP_MODE_WEIGHT`] in the error norm
    /// from now on, unless the solver options give `top_mode_weight` (then it stays): a
    /// controller that replaces the drive at every update calls this. Each voltage jump
    /// rings the beam's top modes, which hardly move the head, and the plain norm resolves
    /// that ringing to `rtol` (`top_modes.rs`).
    pub fn weigh_top_modes_for_closed_loop(&mut self) {
        let o = self.integrator.options();
        if o.top_mode_weight.is_some() {
            return;
        }
        let above_hz = o.top_mode_above_hz;
        let t = top_mode_transform(&mut self.model, above_hz, CLOSED_LOOP_TOP_MODE_WEIGHT);
        // Built from this model's own coordinates, so it lies within its state.
        self.integrator.install_error_transform(t);
    }

    /// Replaces the drive (a controller update): the integrator restarts at the current time.
    pub fn set_input(&mut self, input: Arc<dyn VoltageSource>) {
        let t = self.t_s();
        let mut b = input.breakpoints();
        b.retain(|&x| x > t);
        b.sort_by(f64::total_cmp);
        self.breakpoints = b;
        self.model.set_source(input);
        self.integrator.restart();
    }

    /// The observable sample at the current time.
    pub fn sample(&mut self) -> Sample {
        let t = self.t_s();
        self.scratch.copy_from_slice(self.integrator.y());
        self.model.sample(t, &self.scratch)
    }

    /// Advances to `t_end_s` exactly.
    pub fn advance_to(&mut self, t_end_s: f64) -> Result<(), ModelError> {
        self.advance_sampled(t_end_s, None, &mut |_| {})
    }

    /// Advances to `t_end_s`, calling `on_sample` at every multiple of `1 / rate_hz` in
    /// `(t_now, t_end]` (and at `t_now` itself when it lies on the grid and is 0).
    pub fn advance_sampled(
        &mut self,
        t_end_s: f64,
        rate_hz: Option<f64>,
        on_sample: &mut dyn FnMut(&Sample),
    ) -> Result<(), ModelError> {
        let dt_out = rate_hz.map(|r| 1.0 / r);
        let mut k_next = dt_out.map(|dt| {
            let t = self.t_s();
            let k = (t / dt).floor() as u64;
            if (k as f64 * dt - t).abs() < 1e-12 * dt.max(1.0) && k == 0 {
                k
            } else {
                k + 1
            }
        });
        if let (Some(dt), Some(k)) = (dt_out, k_next) {
            if k == 0 && self.t_s() == 0.0 {
                let s = self.sample();
                on_sample(&s);
                k_next = Some(1);
                let _ = dt;
            }
        }
        while self.t_s() < t_end_s {
            let limit = match self.breakpoints.first() {
                Some(&b) if b < t_end_s => b,
                _ => t_end_s,
            };
            let before = self.t_s();
            self.integrator.step(&mut self.model, limit)?;
            let after = self.t_s();
            if let (Some(dt), Some(k)) = (dt_out, k_next.as_mut()) {
                while (*k as f64) * dt <= after + 1e-12 * dt {
                    let ts = (*k as f64) * dt;
                    if ts > before - 1e-12 * dt {
                        self.integrator
                            .interpolate(ts.min(after), &mut self.scratch);
                        let s = self.model.sample(ts, &self.scratch);
                        on_sample(&s);
                    }
                    *k += 1;
                }
            }
            if let Some(&b) = self.breakpoints.first() {
                if after >= b {
                    self.breakpoints.remove(0);
                    self.integrator.restart();
                }
            }
        }
        Ok(())
    }
}

/// A whole open-loop run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Samples at the output rate, from t = 0 to the duration.
    pub samples: Vec<Sample>,
    /// Integrator statistics.
    pub stats: SolverStats,
    /// Wall-clock time of the integration.
    pub wall: Duration,
    /// End-of-run summary (steady speed, heading rate, tip amplitude...).
    pub summary: Summary,
}

/// Runs `config` under `input` for `duration_s`, sampling at `sample_rate_hz`.
/// `progress(t_s)` is called after each output sample (for a progress bar).
pub fn run(
    config: &ModelConfig,
    effects: Vec<Arc<dyn Effect>>,
    solver: &SolverOptions,
    input: Arc<dyn VoltageSource>,
    duration_s: f64,
    sample_rate_hz: f64,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, ModelError> {
    crate::error::require_positive("duration_s", duration_s)?;
    crate::error::require_positive("output.sample_rate_hz", sample_rate_hz)?;
    let frequency_hz = drive_frequency(input.as_ref());
    let mut sim = Simulator::new(config, effects, solver, input)?;
    let mut samples = Vec::with_capacity((duration_s * sample_rate_hz) as usize + 2);
    let start = Instant::now();
    sim.advance_sampled(duration_s, Some(sample_rate_hz), &mut |s| {
        samples.push(s.clone());
        progress(s.t_s);
    })?;
    let wall = start.elapsed();
    let summary = Summary::from_samples(&samples, frequency_hz, wall, sim.stats());
    Ok(Run {
        samples,
        stats: sim.stats().clone(),
        wall,
        summary,
    })
}

/// The drive frequency used to choose averaging windows (2 Hz unless the source says).
fn drive_frequency(input: &dyn VoltageSource) -> f64 {
    input.frequency_hz().unwrap_or(2.0)
}
