//! The record-independent simulations of a diagnosis: the scenario at tight and loose
//! tolerances, one probe run per catalog parameter (the screening's linearization, see
//! `screen`), the head's linearization (`forces`), and the transient length after each
//! input change.

use rayon::prelude::*;

use super::{corrected_run, Prepared, Progress};
use crate::experiment::Experiment;
use crate::forces::{linearize, Linearization};
use crate::measure::{Channel, Trajectory};
use crate::screen::{probe_list, Probe};
use crate::{DiagnoseError, DiagnoseOptions};
use ipmc_model::effects::{EffectConfig, EffectKind};

/// The scenario as given at the check and the fit tolerances, in parallel: the reference
/// every candidate's loose run is corrected by (see `context`), shared by the diagnosis
/// and the calibration.
pub(crate) fn base_runs(
    exp: &Experiment,
    options: &DiagnoseOptions,
    horizon_s: f64,
    progress: &dyn Progress,
) -> Result<(Trajectory, Trajectory), DiagnoseError> {
    progress.stage("aligning", 2);
    let run = |solver| exp.simulate(&[], solver, horizon_s, options.trajectory_rate_hz);
    let (tight, loose) = rayon::join(|| run(&options.check_solver), || run(&options.fit_solver));
    let (tight, loose) = (tight?, loose?);
    progress.step();
    progress.step();
    Ok((tight, loose))
}

pub(super) fn prepare_in_pool(
    exp: &Experiment,
    horizon_s: f64,
    options: &DiagnoseOptions,
    progress: &dyn Progress,
) -> Result<Prepared, DiagnoseError> {
    let threads = rayon::current_num_threads();
    let period = 1.0 / exp.frequency_hz();
    let (tight, loose) = base_runs(exp, options, horizon_s, progress)?;
    let transient_s = options
        .transient_s
        .unwrap_or_else(|| transient_estimate(exp, &tight));
    let kinds: Vec<EffectKind> = if options.candidates.is_empty() {
        EffectKind::ALL.to_vec()
    } else {
        options.candidates.clone()
    };
    let mut skipped: Vec<(EffectKind, String)> = Vec::new();
    let applicable: Vec<EffectKind> = kinds
        .into_iter()
        .filter(|k| match k.applicable(&exp.model) {
            Ok(()) => true,
            Err(why) => {
                skipped.push((*k, why.to_string()));
                false
            }
        })
        .collect();
    let planned = probe_list(&applicable, &|k| base_config(options, k));
    let lin_runs = if exp.is_vehicle() { 5 } else { 0 };
    progress.stage("screening", planned.len() + lin_runs);
    let (probes, lin) = rayon::join(
        || {
            planned
                .par_iter()
                .map(|(k, p, c, cfg)| {
                    let r = corrected_run(
                        exp,
                        std::slice::from_ref(cfg),
                        options,
                        horizon_s,
                        &tight,
                        &loose,
                    );
                    progress.step();
                    (*k, *p, *c, r)
                })
                .collect::<Vec<_>>()
        },
        || -> Option<Linearization> {
            if !exp.is_vehicle() {
                return None;
            }
            let last = exp.input_changes().last().copied().unwrap_or(0.0);
            let t_probe = (last + transient_s).min(0.7 * horizon_s).max(2.0 * period);
            let l = linearize(exp, &options.fit_solver, t_probe).ok();
            for _ in 0..lin_runs {
                progress.step();
            }
            l
        },
    );
    let mut notes = Vec::new();
    let mut probe_runs = Vec::new();
    for (k, p, c, r) in probes {
        match r {
            Ok(trajectory) => probe_runs.push(Probe {
                kind: k,
                param: p,
                coordinate: c,
                trajectory,
            }),
            Err(e) => notes.push(format!(
                "the probe of {}{} failed ({e}); it is not screened",
                k.name(),
                p.map(|p| format!(".{}", p.field)).unwrap_or_default()
            )),
        }
    }
    if exp.is_vehicle() && lin.is_none() {
        notes.push("the linearization of the head's dynamics failed; no coordinate forces".into());
    }
    Ok(Prepared {
        horizon_s,
        tight,
        loose,
        simulations: 2 + planned.len() + lin_runs,
        probes: probe_runs,
        notes,
        linearization: lin,
        skipped,
        transient_s,
        threads,
    })
}

pub(super) fn base_config(options: &DiagnoseOptions, k: EffectKind) -> EffectConfig {
    options
        .candidate_bases
        .iter()
        .find(|c| c.kind() == k)
        .cloned()
        .unwrap_or_else(|| k.default_config())
}

/// Twice the 63 % rise time of the scenario's response to its first drive segment (the
/// period-mean speed of a vehicle, the tip deflection of a strip), at most half the
/// shortest drive segment so that every segment keeps a steady part.
fn transient_estimate(exp: &Experiment, traj: &Trajectory) -> f64 {
    let changes = exp.input_changes();
    let end = changes
        .get(1)
        .copied()
        .unwrap_or(traj.end_s())
        .min(traj.end_s());
    let shortest = changes.windows(2).map(|w| w[1] - w[0]).fold(
        traj.end_s() - changes.last().copied().unwrap_or(0.0),
        f64::min,
    );
    let ch = if exp.is_vehicle() {
        Channel::MeanSpeed
    } else {
        Channel::TipY
    };
    let v0 = traj.value(ch, 0.0);
    let target = (traj.value(ch, end) - v0).abs();
    if target.is_nan() || target <= 0.0 {
        return 5.0_f64.min(0.5 * shortest).max(1.0);
    }
    let dt = traj.step_s();
    let mut t = 0.0;
    while t < end {
        if (traj.value(ch, t) - v0).abs() >= 0.632 * target {
            break;
        }
        t += dt;
    }
    (2.0 * t).min(0.5 * shortest).clamp(1.0, 20.0)
}
