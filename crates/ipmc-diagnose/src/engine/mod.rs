//! The diagnosis, stage by stage: check the data against the scenario; align (run the
//! scenario at tight and loose tolerances, estimate the clock offset and the noise);
//! screen every applicable catalog effect with one probe run per parameter; fit the most
//! promising in full, in parallel; score them on the held-out blocks (BIC with the
//! effective sample size on training, block bootstrap on held-out); select (confusable
//! candidates from the bootstrap's spread); add a second effect jointly with the first
//! while a significant gap remains; check the selection with a tight run; name it only
//! when what it leaves is within the noise bound; localize the gap.
//!
//! The stages live in their own files: `prepare` (the record-independent simulations),
//! `run` (one diagnosis), `frame_check` (the start pose and the whole path's turn), `batch` (which candidates are fitted in full next), `scoring`
//! (scores, bounds, confusability), `second` (the greedy search for further effects),
//! `pairs` (the joint pair search), `possible` (a second effect the evidence suggests but
//! cannot name), `ranking` (the report's ranking), `traces` (per-channel gaps and plot traces).

use std::time::Instant;

use crate::experiment::Experiment;
use crate::forces::Linearization;
use crate::measure::{Channel, MeasuredData, Trajectory};
use crate::report::Diagnosis;
use crate::screen::Probe;
use crate::{DiagnoseError, DiagnoseOptions};
use ipmc_model::effects::{EffectConfig, EffectKind};

mod batch;
mod frame_check;
mod pairs;
mod possible;
mod prepare;
mod ranking;
mod run;
mod scoring;
mod second;
mod traces;

pub(crate) use prepare::base_runs;
use prepare::prepare_in_pool;
use run::run;

/// Receives the progress of a diagnosis (for a progress bar). Calls come from worker
/// threads.
pub trait Progress: Sync {
    /// A new stage with about `steps` simulations.
    fn stage(&self, _name: &str, _steps: usize) {}
    /// One simulation done.
    fn step(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// Diagnoses the gap between `exp` and the record `data`.
pub fn diagnose(
    exp: &Experiment,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Diagnosis, DiagnoseError> {
    options.validate()?;
    check_channels(exp, data)?;
    let horizon_s = horizon_for(exp, data, options);
    let started = Instant::now();
    with_pool(options, |_| {
        let prepared = prepare_in_pool(exp, horizon_s, options, progress)?;
        let mut d = run(exp, &prepared, data, options, progress)?;
        d.report.runtime.wall_s = started.elapsed().as_secs_f64();
        Ok(d)
    })
}

/// The simulations a diagnosis of `exp` needs whatever the record: the scenario at tight
/// and loose tolerances, one probe per catalog parameter, the linearization of the head's
/// dynamics. Many records of the same experiment (noise seeds, repeated runs) can share
/// them through [`diagnose_prepared`].
#[derive(Debug, Clone)]
pub struct Prepared {
    horizon_s: f64,
    tight: Trajectory,
    loose: Trajectory,
    probes: Vec<Probe>,
    notes: Vec<String>,
    linearization: Option<Linearization>,
    skipped: Vec<(EffectKind, String)>,
    simulations: usize,
    transient_s: f64,
    threads: usize,
}

impl Prepared {
    /// Simulation end, s.
    pub fn horizon_s(&self) -> f64 {
        self.horizon_s
    }

    /// Simulations run to prepare.
    pub fn simulations(&self) -> usize {
        self.simulations
    }
}

/// The simulation end a record needs: its last time plus the largest offset and a period.
pub fn horizon_for(exp: &Experiment, data: &MeasuredData, options: &DiagnoseOptions) -> f64 {
    data.span_s().1 + options.max_offset_s + 1.0 / exp.frequency_hz()
}

/// Runs the record-independent simulations of a diagnosis of `exp` up to `horizon_s`.
pub fn prepare(
    exp: &Experiment,
    horizon_s: f64,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Prepared, DiagnoseError> {
    options.validate()?;
    with_pool(options, |_| {
        prepare_in_pool(exp, horizon_s, options, progress)
    })
}

/// Diagnoses `data` with simulations prepared by [`prepare`] (whose horizon must cover
/// [`horizon_for`] of the record).
pub fn diagnose_prepared(
    exp: &Experiment,
    prepared: &Prepared,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Diagnosis, DiagnoseError> {
    options.validate()?;
    check_channels(exp, data)?;
    let need = horizon_for(exp, data, options);
    if need > prepared.horizon_s + 1e-9 {
        return Err(DiagnoseError::Option {
            field: "horizon_s".into(),
            value: prepared.horizon_s,
            reason: format!(
                "the prepared simulations end at {:.3} s but the record needs {need:.3} s; prepare with a longer horizon",
                prepared.horizon_s
            ),
        });
    }
    let started = Instant::now();
    with_pool(options, |_| {
        let mut d = run(exp, prepared, data, options, progress)?;
        d.report.runtime.wall_s = started.elapsed().as_secs_f64();
        Ok(d)
    })
}

pub(crate) fn with_pool<T: Send>(
    options: &DiagnoseOptions,
    f: impl FnOnce(usize) -> Result<T, DiagnoseError> + Send,
) -> Result<T, DiagnoseError> {
    let threads = if options.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        options.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| DiagnoseError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    pool.install(|| f(threads))
}

/// A loose run with `extra` effects, corrected by the scenario's tight-minus-loose
/// difference (see `context`).
pub(crate) fn corrected_run(
    exp: &Experiment,
    extra: &[EffectConfig],
    options: &DiagnoseOptions,
    horizon_s: f64,
    tight: &Trajectory,
    loose: &Trajectory,
) -> Result<Trajectory, DiagnoseError> {
    let t = exp.simulate(
        extra,
        &options.fit_solver,
        horizon_s,
        options.trajectory_rate_hz,
    )?;
    t.corrected(tight, loose).map_err(DiagnoseError::Data)
}
/// Checks that every channel exists in the scenario's model.
pub fn check_channels(exp: &Experiment, data: &MeasuredData) -> Result<(), DiagnoseError> {
    for ch in data.channels() {
        if ch.needs_head() && !exp.is_vehicle() {
            return Err(DiagnoseError::Mismatch {
                channel: ch.column().into(),
                problem: "the scenario simulates a clamped strip (model kind `cantilever`), which has no free head".into(),
                fix: "drop the column, or diagnose with a vehicle scenario".into(),
            });
        }
        if ch == Channel::Force && exp.is_vehicle() {
            return Err(DiagnoseError::Mismatch {
                channel: ch.column().into(),
                problem: "`force_n` is the blocking force of a strip held at its tip (eq 3.21, fig 3.5), but the scenario is a free vehicle".into(),
                fix: "drop the column, or diagnose with a cantilever scenario".into(),
            });
        }
    }
    let (start, end) = data.span_s();
    let f = exp.frequency_hz();
    if end - start < 1.0 / f {
        return Err(DiagnoseError::TooShort {
            span_s: end - start,
            period_s: 1.0 / f,
            frequency_hz: f,
        });
    }
    Ok(())
}
