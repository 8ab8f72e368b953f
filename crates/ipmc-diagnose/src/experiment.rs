//! The experiment being diagnosed: the scenario's model, the effects it already has, its
//! commanded drive, and simulations of it with extra effects.

use std::sync::Arc;

use super::DiagnoseError;
use crate::measure::Trajectory;
use ipmc_model::dynamics::{ModelConfig, ModelKind, Sample};
use ipmc_model::effects::{build_effects, wrap_source, BuildContext, EffectConfig};
use ipmc_model::input::VoltageSource;
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;

/// What the scenario says about the experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// A name for reports (the scenario's).
    pub name: String,
    /// The model as the scenario configures it.
    pub model: ModelConfig,
    /// Effects the scenario already lists (kept in every simulation).
    pub effects: Vec<EffectConfig>,
    /// The commanded drive (before any drive-chain effect).
    pub input: Arc<dyn VoltageSource>,
}

impl Experiment {
    /// The drive frequency, Hz (2 Hz when the input has none, the seed's drive).
    pub fn frequency_hz(&self) -> f64 {
        self.input.frequency_hz().unwrap_or(2.0)
    }

    /// Whether the model is a free vehicle (not a clamped strip).
    pub fn is_vehicle(&self) -> bool {
        self.model.kind == ModelKind::Vehicle
    }

    /// Times at which the commanded drive changes (t = 0 included).
    pub fn input_changes(&self) -> Vec<f64> {
        let mut b = vec![0.0];
        b.extend(self.input.breakpoints().into_iter().filter(|t| *t > 0.0));
        b.sort_by(f64::total_cmp);
        b.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        b
    }

    /// Runs the experiment with `extra` effects to `horizon_s` and returns its trajectory
    /// at `rate_hz`.
    pub fn simulate(
        &self,
        extra: &[EffectConfig],
        solver: &SolverOptions,
        horizon_s: f64,
        rate_hz: f64,
    ) -> Result<Trajectory, DiagnoseError> {
        let samples = self.samples(extra, solver, horizon_s, rate_hz)?;
        Trajectory::from_samples(&samples, self.model.fin.length_m, self.frequency_hz())
            .map_err(DiagnoseError::Data)
    }

    /// The raw samples of a run with `extra` effects.
    pub fn samples(
        &self,
        extra: &[EffectConfig],
        solver: &SolverOptions,
        horizon_s: f64,
        rate_hz: f64,
    ) -> Result<Vec<Sample>, DiagnoseError> {
        let mut sim = self.simulator(extra, solver, horizon_s)?;
        let mut samples = Vec::with_capacity((horizon_s * rate_hz) as usize + 2);
        sim.advance_sampled(horizon_s, Some(rate_hz), &mut |s| samples.push(s.clone()))
            .map_err(|source| DiagnoseError::Simulation {
                effects: describe(extra),
                source,
            })?;
        Ok(samples)
    }

    /// A simulator of the experiment with `extra` effects, at rest at t = 0.
    pub fn simulator(
        &self,
        extra: &[EffectConfig],
        solver: &SolverOptions,
        horizon_s: f64,
    ) -> Result<Simulator, DiagnoseError> {
        let sim_err = |source| DiagnoseError::Simulation {
            effects: describe(extra),
            source,
        };
        let all: Vec<EffectConfig> = self.effects.iter().chain(extra).cloned().collect();
        let ctx = BuildContext {
            model: &self.model,
            horizon_s,
        };
        let effects = build_effects(&all, &ctx).map_err(sim_err)?;
        let source = wrap_source(&effects, self.input.clone());
        Simulator::new(&self.model, effects, solver, source).map_err(sim_err)
    }
}

/// `yaw_damping + tether_drag`, or `no extra effect`.
pub(crate) fn describe(extra: &[EffectConfig]) -> String {
    if extra.is_empty() {
        "no extra effect".into()
    } else {
        extra
            .iter()
            .map(|e| e.name())
            .collect::<Vec<_>>()
            .join(" + ")
    }
}
