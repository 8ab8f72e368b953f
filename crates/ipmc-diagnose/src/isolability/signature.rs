//! Fault signatures of the catalog effects in one experiment: what each effect does to
//! the channels a rig records, sampled at the instruments' frame times and divided by
//! their noise, so that a squared norm is a noncentrality in noise units.
//!
//! For an effect `A` at strength `s` (a multiple of its primary parameter's probe
//! coordinate, `effects::FitParameter`) the signature is the noise-free rendered record
//! with `A` minus the one without: `d_A = (y(A, s) - y(0)) / sigma`. The fit of `B` to it
//! is linearized by the secant of each of `B`'s fitted parameters at the same strength,
//! `J_B = [(y(B_j, s) - y(0)) / (s c_j)]`, and the clock offset (which the diagnosis
//! estimates from the record) enters as a nuisance column `dy/dt / sigma`.

use nalgebra::DVector;

use crate::measure::{Channel, Instrument, MeasureSpec, Trajectory};
use crate::{DiagnoseError, Experiment};
use ipmc_model::effects::{EffectConfig, EffectKind, ParameterScale};
use ipmc_model::solver::SolverOptions;

/// The frames of one experiment's instruments: `(channel, t_s, sigma)` per recorded value.
#[derive(Debug, Clone)]
pub struct Sampling {
    rows: Vec<(Channel, f64, f64)>,
    /// Fraction of frames kept (1 - drop of the camera).
    pub kept: f64,
}

impl Sampling {
    /// The rows every instrument of `specs` records over `[0, duration_s]`, without the
    /// head's channels on a clamped strip.
    pub fn new(specs: &[MeasureSpec], duration_s: f64, vehicle: bool) -> Self {
        let mut rows = Vec::new();
        let mut kept = 1.0;
        for spec in specs {
            if spec.instrument == Instrument::Camera {
                kept = 1.0 - spec.drop;
            }
            let frames = (duration_s * spec.rate_hz + 1e-9).floor() as usize;
            for k in 0..=frames {
                let t = k as f64 / spec.rate_hz;
                for &ch in spec.instrument.channels() {
                    if ch.needs_head() && !vehicle {
                        continue;
                    }
                    let sigma = match (spec.instrument, ch) {
                        (Instrument::Camera, Channel::Heading) => spec.heading_noise_rad,
                        (Instrument::Current, Channel::Voltage) => spec.voltage_noise_v,
                        _ => spec.noise,
                    }
                    .max(ch.noise_floor());
                    rows.push((ch, t, sigma));
                }
            }
        }
        Self { rows, kept }
    }

    /// Number of recorded values.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The record a trajectory gives, in noise units.
    pub fn vector(&self, traj: &Trajectory) -> DVector<f64> {
        DVector::from_iterator(
            self.rows.len(),
            self.rows.iter().map(|&(ch, t, s)| traj.value(ch, t) / s),
        )
    }

    /// The record's change per second of clock offset, in noise units.
    pub fn shift(&self, traj: &Trajectory) -> DVector<f64> {
        DVector::from_iterator(
            self.rows.len(),
            self.rows
                .iter()
                .map(|&(ch, t, s)| traj.derivative(ch, t) / s),
        )
    }
}

/// One catalog effect's signature and fit columns.
#[derive(Debug, Clone)]
pub struct Signature {
    /// The effect.
    pub kind: EffectKind,
    /// The entry the signature was simulated with (primary parameter at the strength).
    pub config: EffectConfig,
    /// `d_A`, noise units.
    pub signal: DVector<f64>,
    /// The columns of the linearized fit of this effect (one per fitted parameter; the
    /// signal itself for an effect without fitted parameters).
    pub columns: Vec<DVector<f64>>,
}

/// The entries to simulate for `kind` at `strength` probe coordinates: the primary
/// parameter's entry first (the signal), then one per further fitted parameter, with the
/// coordinate each sets. `base` is the catalog default or the user's entry.
pub fn entries(kind: EffectKind, base: &EffectConfig, strength: f64) -> Vec<(EffectConfig, f64)> {
    let params = kind.fit_parameters();
    let mut null = base.clone();
    for p in &params {
        if p.scale != ParameterScale::Reciprocal {
            null.set(p.field, p.null);
        }
    }
    if params.is_empty() {
        return vec![(base.clone(), 1.0)];
    }
    params
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let mut c = null.clone();
            // Reciprocal limits are off at infinity; the others stay at their null.
            for (i, q) in params.iter().enumerate() {
                if i != j && q.scale == ParameterScale::Reciprocal {
                    c.set(q.field, f64::INFINITY);
                }
            }
            let s = strength * p.coordinate(p.probe);
            c.set(p.field, p.value(s));
            (c, s)
        })
        .collect()
}

/// Simulates `exp` with `extra` and returns the trajectory (a failed run is an error
/// naming the effect).
pub fn run(
    exp: &Experiment,
    extra: &[EffectConfig],
    solver: &SolverOptions,
    horizon_s: f64,
) -> Result<Trajectory, DiagnoseError> {
    exp.simulate(extra, solver, horizon_s, 50.0)
}

/// The signature of `kind` from the trajectories of its entries (same order as
/// [`entries`]) and the experiment's own trajectory `y0` (in noise units).
pub fn signature(
    kind: EffectKind,
    entries: &[(EffectConfig, f64)],
    runs: &[DVector<f64>],
    y0: &DVector<f64>,
) -> Signature {
    let signal = &runs[0] - y0;
    let columns = entries
        .iter()
        .zip(runs)
        .map(|((_, s), y)| (y - y0) / if *s != 0.0 { *s } else { 1.0 })
        .collect();
    Signature {
        kind,
        config: entries[0].0.clone(),
        signal,
        columns,
    }
}
