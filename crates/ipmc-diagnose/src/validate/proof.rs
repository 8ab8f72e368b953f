//! The fixed proof matrix on withheld effects (the crate's tests and the ignored
//! `validation_seed_23` run): records rendered (3 fps camera, 0.5 mm noise, an
//! unknown clock offset, dropped frames) from the diagnosis experiment with a catalog
//! effect added, diagnosed from the experiment without it; also records with no effect,
//! with two effects at once, and with an effect that is not in the catalog (a tank
//! slosh), and the 60 s whole-catalog benchmark. `ipmc diagnose --validate` runs the full
//! matrix and writes docs/diagnose-validation.md; the crate's tests run a small part.
//!
//! The experiment (`proof_experiment`) is the Table 4.1-4.3 vehicle driven for a third of
//! the run by a 4 V sine, then with a +0.6 V bias (a left turn, towards the default tank
//! wall at y = 5 cm), then at 3 V with a -0.6 V bias: a speed transient, two turns and an
//! amplitude step, so that surge, sway, yaw and the flapping are all excited. Truth
//! strengths are multiples of each effect's probe coordinate (`effects::FitParameter`):
//! "weak" is 0.6 of it, on the side below "off" when the parameter has two sides (a factor
//! of 1/1.1^0.6 = 0.94 for `moment_gain`), "strong" is 1.6 of it above. The PWM firmware,
//! which has no fitted parameter, runs at 20 Hz (weak) or 10 Hz (strong) and the
//! diagnosis is told the firmware's rate, as its user would be.

use std::sync::Arc;
use std::time::Instant;

use super::outcome::CaseResult;
use super::{TankSlosh, Withheld};
use crate::engine::{diagnose_prepared, prepare};
use crate::measure::{render, MeasureSpec, MeasuredData, Trajectory};
use crate::{DiagnoseError, DiagnoseOptions, Experiment, NoProgress};
use ipmc_model::dynamics::ModelConfig;
use ipmc_model::effects::{
    build_effects, wrap_source, BuildContext, EffectConfig, EffectKind, ParameterScale,
};
use ipmc_model::input::{InputConfig, ScheduleSegment};
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;

/// What a validation record contains.
#[derive(Debug, Clone)]
pub enum Truth {
    /// Catalog effects (one or two).
    Effects(Vec<EffectConfig>),
    /// Nothing beyond the scenario.
    None,
    /// A disturbance outside the catalog.
    Withheld(Withheld),
}

/// One validation case.
#[derive(Debug, Clone)]
pub struct Case {
    /// A short label (`yaw_damping weak`).
    pub label: String,
    /// What the record was rendered with.
    pub truth: Truth,
    /// Seed of the camera noise and dropped frames.
    pub seed: u64,
    /// The recorder's clock offset, s.
    pub offset_s: f64,
}

impl Case {
    /// The names of the true effects (`none`, `unexplained` for a withheld effect).
    pub fn truth_names(&self) -> Vec<String> {
        match &self.truth {
            Truth::Effects(e) => e.iter().map(|c| c.name().to_string()).collect(),
            Truth::None => vec!["none".into()],
            Truth::Withheld(_) => vec!["unexplained".into()],
        }
    }
}

/// The diagnosis experiment of the proof, `duration_s` long.
pub fn proof_experiment(duration_s: f64) -> Experiment {
    let third = duration_s / 3.0;
    let input = InputConfig::Schedule {
        segments: vec![
            ScheduleSegment {
                t_s: 0.0,
                amplitude_v: 4.0,
                bias_v: 0.0,
                frequency_hz: 2.0,
            },
            ScheduleSegment {
                t_s: third,
                amplitude_v: 4.0,
                bias_v: 0.6,
                frequency_hz: 2.0,
            },
            ScheduleSegment {
                t_s: 2.0 * third,
                amplitude_v: 3.0,
                bias_v: -0.6,
                frequency_hz: 2.0,
            },
        ],
        limit_v: 5.0,
    };
    Experiment {
        name: format!("proof experiment ({duration_s} s)"),
        model: ModelConfig::default(),
        effects: Vec::new(),
        input: Arc::new(input),
    }
}

/// The entry of `kind` at a strength `multiple` of its primary parameter's probe
/// coordinate (other fitted parameters off; a negative multiple means below "off" where
/// the parameter has two sides and is mirrored otherwise). The PWM firmware
/// has no fitted parameter: it runs at 20 Hz for a weak and 10 Hz for a strong case.
pub fn truth_config(kind: EffectKind, multiple: f64) -> EffectConfig {
    let mut c = kind.default_config();
    let params = kind.fit_parameters();
    for p in &params {
        if p.scale != ParameterScale::Reciprocal {
            c.set(p.field, p.null);
        }
    }
    match params.first() {
        Some(p) => {
            let m = if multiple < 0.0 && !p.signed() {
                -multiple
            } else {
                multiple
            };
            c.set(p.field, p.value(m * p.coordinate(p.probe)));
        }
        None => {
            c.set(
                "update_rate_hz",
                if multiple.abs() > 1.0 { 10.0 } else { 20.0 },
            );
        }
    }
    c
}

/// The camera of the proof: 3 fps, 0.5 mm noise, 2 % dropped frames.
pub fn proof_camera(seed: u64, offset_s: f64) -> MeasureSpec {
    MeasureSpec {
        seed,
        offset_s,
        drop: 0.02,
        ..MeasureSpec::new(crate::measure::Instrument::Camera)
    }
}

/// The solver that renders "real" data: tighter than any diagnosis run.
pub fn truth_solver() -> SolverOptions {
    SolverOptions {
        rtol: 1e-5,
        atol: 1e-9,
        ..SolverOptions::tight()
    }
}

/// Simulates the truth of `case` on `exp` and renders the record with the proof camera.
pub fn render_case(
    exp: &Experiment,
    case: &Case,
    duration_s: f64,
) -> Result<(MeasuredData, Trajectory), DiagnoseError> {
    render_truth(
        exp,
        &case.truth,
        &[proof_camera(case.seed, case.offset_s)],
        duration_s,
    )
}

/// Simulates `truth` on `exp` (at [`truth_solver`]) and renders what `specs` record of
/// it, with a record disturbance applied to the rendered data.
pub fn render_truth(
    exp: &Experiment,
    truth: &Truth,
    specs: &[MeasureSpec],
    duration_s: f64,
) -> Result<(MeasuredData, Trajectory), DiagnoseError> {
    let solver = truth_solver();
    let rate = 50.0;
    let extra: Option<Arc<dyn ipmc_model::effects::Effect>> = match truth {
        Truth::Withheld(Withheld::Slosh(s)) => Some(Arc::new(*s)),
        Truth::Withheld(Withheld::Stall(s)) => Some(Arc::new(*s)),
        _ => None,
    };
    let samples = match (truth, extra) {
        (_, Some(effect)) => {
            let sim_err = |source| DiagnoseError::Simulation {
                effects: effect.name().to_string(),
                source,
            };
            let ctx = BuildContext {
                model: &exp.model,
                horizon_s: duration_s,
            };
            let mut effects = build_effects(&exp.effects, &ctx).map_err(sim_err)?;
            effects.push(effect.clone());
            let source = wrap_source(&effects, exp.input.clone());
            let mut sim = Simulator::new(&exp.model, effects, &solver, source).map_err(sim_err)?;
            let mut v = Vec::new();
            sim.advance_sampled(duration_s, Some(rate), &mut |s| v.push(s.clone()))
                .map_err(sim_err)?;
            v
        }
        (Truth::Effects(e), None) => exp.samples(e, &solver, duration_s, rate)?,
        _ => exp.samples(&[], &solver, duration_s, rate)?,
    };
    let traj = Trajectory::from_samples(&samples, exp.model.fin.length_m, exp.frequency_hz())?;
    let mut data = render(&traj, specs, duration_s)?;
    if let Truth::Withheld(Withheld::Record(r)) = truth {
        r.apply(&mut data);
    }
    Ok((data, traj))
}

/// How large a validation run is.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationConfig {
    /// Record length, s.
    pub duration_s: f64,
    /// Noise seeds, each with its own clock offset.
    pub seeds: Vec<(u64, f64)>,
    /// Catalog effects to inject alone (each at both strengths).
    pub singles: Vec<EffectKind>,
    /// Strength multiples (see the module docs).
    pub strengths: Vec<(String, f64)>,
    /// Pairs injected together (weak strengths).
    pub pairs: Vec<(EffectKind, EffectKind)>,
    /// Slosh amplitudes of the withheld effect, N.
    pub withheld_n: Vec<f64>,
    /// Records without an effect per seed.
    pub none_per_seed: usize,
    /// Concurrent diagnoses.
    pub concurrent: usize,
}

impl ValidationConfig {
    /// The full matrix of `ipmc diagnose --validate`.
    pub fn full(quick: bool) -> Self {
        let seeds = if quick {
            vec![(7, 0.2)]
        } else {
            vec![(7, 0.2), (11, -0.7), (23, 1.3)]
        };
        Self {
            duration_s: 30.0,
            seeds,
            singles: EffectKind::ALL.to_vec(),
            strengths: vec![("weak".into(), -0.6), ("strong".into(), 1.6)],
            pairs: vec![
                (EffectKind::YawDamping, EffectKind::MomentGain),
                (EffectKind::WallEffect, EffectKind::HeadDragScale),
                (EffectKind::TetherDrag, EffectKind::SurfaceResistance),
                (EffectKind::AddedMass, EffectKind::YawDamping),
                (EffectKind::CurrentLimit, EffectKind::WallEffect),
            ],
            withheld_n: vec![2e-6, 5e-6],
            none_per_seed: 2,
            concurrent: 2,
        }
    }

    /// The cases, in order.
    pub fn cases(&self) -> Vec<Case> {
        let mut out = Vec::new();
        for &(seed, offset) in &self.seeds {
            for k in 0..self.none_per_seed {
                out.push(Case {
                    label: "no effect".into(),
                    truth: Truth::None,
                    seed: seed + 1000 * k as u64,
                    offset_s: offset + 0.37 * k as f64,
                });
            }
            for &kind in &self.singles {
                for (name, m) in &self.strengths {
                    out.push(Case {
                        label: format!("{} {name}", kind.name()),
                        truth: Truth::Effects(vec![truth_config(kind, *m)]),
                        seed,
                        offset_s: offset,
                    });
                }
            }
            for &(a, b) in &self.pairs {
                let m = self.strengths.first().map(|s| s.1).unwrap_or(-0.6);
                out.push(Case {
                    label: format!("{} + {}", a.name(), b.name()),
                    truth: Truth::Effects(vec![truth_config(a, m.abs()), truth_config(b, m)]),
                    seed,
                    offset_s: offset,
                });
            }
            for &f in &self.withheld_n {
                out.push(Case {
                    label: format!("tank_slosh {f:.0e} N"),
                    truth: Truth::Withheld(Withheld::Slosh(TankSlosh {
                        force_n: f,
                        period_s: 12.0,
                    })),
                    seed,
                    offset_s: offset,
                });
            }
        }
        out
    }
}

/// Diagnosis options of the proof: the defaults, with the firmware's PWM rate for the
/// PWM cases.
pub fn proof_options(pwm_rate_hz: f64, threads: usize) -> DiagnoseOptions {
    let mut pwm = EffectKind::PwmDrive.default_config();
    pwm.set("update_rate_hz", pwm_rate_hz);
    DiagnoseOptions {
        candidate_bases: vec![pwm],
        threads,
        ..DiagnoseOptions::default()
    }
}

/// Runs the cases of `config`, calling `done` after each (from worker threads).
pub fn run_cases(
    config: &ValidationConfig,
    done: &(dyn Fn(&CaseResult) + Sync),
) -> Result<Vec<CaseResult>, DiagnoseError> {
    let exp = proof_experiment(config.duration_s);
    let cases = config.cases();
    // The PWM cases tell the diagnosis their firmware's rate: one preparation per rate.
    let rate_of = |c: &Case| -> f64 {
        match &c.truth {
            Truth::Effects(e) => e
                .iter()
                .find(|x| x.kind() == EffectKind::PwmDrive)
                .and_then(|x| x.get("update_rate_hz"))
                .unwrap_or(20.0),
            _ => 20.0,
        }
    };
    let mut rates: Vec<f64> = cases.iter().map(rate_of).collect();
    rates.sort_by(f64::total_cmp);
    rates.dedup();
    // One horizon covers every case: the latest stamp is the duration plus the largest
    // clock offset.
    let base_options = proof_options(20.0, 0);
    let latest = cases.iter().map(|c| c.offset_s).fold(0.0, f64::max);
    let horizon =
        config.duration_s + latest + base_options.max_offset_s + 1.0 / exp.frequency_hz() + 1.0;
    let mut prepared = Vec::new();
    for &r in &rates {
        let o = proof_options(r, 0);
        prepared.push((r, o.clone(), prepare(&exp, horizon, &o, &NoProgress)?));
    }
    // Plain worker threads, each taking the next record: a diagnosis runs its stages on a
    // one-thread pool of its own, and a rayon worker waiting for another pool would run
    // other records inside that wait, which would mix their wall times.
    let one = |case: &Case| -> Result<CaseResult, DiagnoseError> {
        let (data, _) = render_case(&exp, case, config.duration_s)?;
        let r = rate_of(case);
        let (_, opts, prep) =
            prepared
                .iter()
                .find(|(x, _, _)| *x == r)
                .ok_or_else(|| DiagnoseError::Option {
                    field: "update_rate_hz".into(),
                    value: r,
                    reason: "internal: no preparation for this rate".into(),
                })?;
        let opts = DiagnoseOptions {
            threads: 1,
            ..opts.clone()
        };
        let started = Instant::now();
        let d = diagnose_prepared(&exp, prep, &data, &opts, &NoProgress)?;
        let wall_s = started.elapsed().as_secs_f64();
        let result = CaseResult::from_diagnosis(
            case,
            &exp,
            &exp,
            &data,
            &opts,
            &d,
            horizon,
            wall_s,
            d.report.runtime.simulations - prep.simulations(),
        )?;
        done(&result);
        Ok(result)
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<Result<CaseResult, DiagnoseError>>>> =
        cases.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..config.concurrent.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let r = one(case);
                if let Ok(mut slot) = slots[i].lock() {
                    *slot = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .zip(&cases)
        .map(|(slot, case)| {
            slot.into_inner().ok().flatten().unwrap_or_else(|| {
                Err(DiagnoseError::Threads {
                    threads: config.concurrent,
                    reason: format!("the worker diagnosing `{}` stopped", case.label),
                })
            })
        })
        .collect()
}
