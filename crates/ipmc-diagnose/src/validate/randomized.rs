//! The randomized validation of `ipmc diagnose --validate`: every record draws its
//! conditions (`sampling`) from its own seed, in families: single catalog effects, pairs,
//! no effect, out-of-catalog disturbances (`disturbances`), and the model-form mismatch
//! world (`worlds`) with and without an effect, diagnosed after calibration on a
//! baseline record of the same world.
//!
//! Seeds below 1000 are the tuning set (what the engine may be adjusted on); the
//! reported numbers come from seeds 1000 and up only, drawn after the engine was fixed.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::outcome::CaseResult;
use super::proof::{render_truth, Case, Truth};
use super::sampling::{draw_effect, draw_lead_s, log_uniform, Conditions};
use super::worlds::MismatchWorld;
use super::{FinStall, RecordDisturbance, TankSlosh, Withheld};
use crate::measure::SplitMix64;
use crate::{diagnose, DiagnoseError, DiagnoseOptions, Experiment, NoProgress};
use ipmc_model::dynamics::ModelConfig;
use ipmc_model::effects::EffectKind;

/// The family of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// One catalog effect, ipmc's own model.
    Single,
    /// Two catalog effects at once.
    Pair,
    /// No effect.
    NoEffect,
    /// A disturbance outside the catalog.
    OutOfCatalog,
    /// One catalog effect in the mismatch world, after calibration.
    MismatchSingle,
    /// No effect in the mismatch world, after calibration.
    MismatchNone,
}

impl Family {
    /// Every family, in report order.
    pub const ALL: [Family; 6] = [
        Family::Single,
        Family::Pair,
        Family::NoEffect,
        Family::OutOfCatalog,
        Family::MismatchSingle,
        Family::MismatchNone,
    ];

    /// A label.
    pub fn name(self) -> &'static str {
        match self {
            Family::Single => "single effect",
            Family::Pair => "two effects",
            Family::NoEffect => "no effect",
            Family::OutOfCatalog => "out of catalog",
            Family::MismatchSingle => "mismatch world, single effect",
            Family::MismatchNone => "mismatch world, no effect",
        }
    }
}

/// How large a randomized validation is.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomConfig {
    /// First seed; records use `seed_base + index`. 1000 and up for the reported set.
    pub seed_base: u64,
    /// Single-effect records per catalog effect.
    pub singles_per_effect: usize,
    /// Pair records.
    pub pairs: usize,
    /// No-effect records.
    pub nones: usize,
    /// Records per out-of-catalog disturbance (six kinds).
    pub withheld_per_kind: usize,
    /// Mismatch-world records with one effect.
    pub mismatch_singles: usize,
    /// Mismatch-world records without effect.
    pub mismatch_nones: usize,
    /// Concurrent diagnoses (one thread each).
    pub concurrent: usize,
}

impl RandomConfig {
    /// The reporting matrix (`quick`: about a quarter of it).
    pub fn reporting(quick: bool) -> Self {
        if quick {
            Self {
                seed_base: 1000,
                singles_per_effect: 1,
                pairs: 3,
                nones: 3,
                withheld_per_kind: 1,
                mismatch_singles: 5,
                mismatch_nones: 2,
                concurrent: 2,
            }
        } else {
            Self {
                seed_base: 1000,
                singles_per_effect: 3,
                pairs: 8,
                nones: 8,
                withheld_per_kind: 2,
                mismatch_singles: 10,
                mismatch_nones: 3,
                concurrent: 2,
            }
        }
    }

    /// The same matrix on the tuning seeds (below 1000).
    pub fn tuning(quick: bool) -> Self {
        Self {
            seed_base: 1,
            ..Self::reporting(quick)
        }
    }
}

/// One record of the randomized matrix.
#[derive(Debug, Clone)]
pub struct RandomCase {
    /// Family.
    pub family: Family,
    /// Label, truth, seed and clock offset.
    pub case: Case,
    /// Strength multiples of the true effects (probe coordinates; negative below off).
    pub multiples: Vec<f64>,
    /// Drawn conditions.
    pub conditions: Conditions,
    /// The mismatch world, for its families.
    pub world: Option<MismatchWorld>,
}

/// The outcome of one record.
#[derive(Debug, Clone)]
pub struct RandomResult {
    /// The record.
    pub random: RandomCase,
    /// Verdict and scores (as the fixed proof's).
    pub result: CaseResult,
    /// Whether the diagnosis calibrated on a baseline record first.
    pub calibrated: bool,
    /// A diagnosis that failed (the record counts as wrong), with the error.
    pub error: Option<String>,
}

impl RandomResult {
    /// Clock offset found within 0.1 s of the truth.
    pub fn offset_ok(&self) -> bool {
        (self.result.offset_found_s - self.result.case.offset_s).abs() <= 0.1
    }
}

fn withheld(kind: usize, rng: &mut SplitMix64) -> Withheld {
    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    match kind % 6 {
        0 => Withheld::Slosh(TankSlosh {
            force_n: log_uniform(rng, 2e-6, 6e-6),
            period_s: log_uniform(rng, 8.0, 15.0),
        }),
        1 => Withheld::Stall(FinStall {
            coefficient: log_uniform(rng, 0.5, 2.0),
            stall_speed_mps: log_uniform(rng, 0.01, 0.03),
            width_m: 0.011,
        }),
        2 => {
            let a = std::f64::consts::TAU * rng.uniform();
            let u = log_uniform(rng, 0.3e-3, 1.5e-3);
            Withheld::Record(RecordDisturbance::Drift {
                u_mps: u * a.cos(),
                v_mps: u * a.sin(),
            })
        }
        3 => Withheld::Record(RecordDisturbance::CameraScale {
            k: sign * log_uniform(rng, 0.02, 0.05),
            center_m: (0.15, 0.0),
        }),
        4 => Withheld::Record(RecordDisturbance::CameraRotation {
            angle_rad: sign * log_uniform(rng, 1.0, 4.0).to_radians(),
        }),
        _ => Withheld::Record(RecordDisturbance::HeadingDrift {
            rate_rad_s: sign * log_uniform(rng, 0.05, 0.2).to_radians(),
        }),
    }
}

/// The records of `config`, families interleaved so that a stopped run has a mix.
pub fn random_cases(config: &RandomConfig) -> Vec<RandomCase> {
    let mut lists: Vec<Vec<(Family, usize)>> = Vec::new();
    let n_single = config.singles_per_effect * EffectKind::ALL.len();
    lists.push((0..n_single).map(|i| (Family::Single, i)).collect());
    lists.push((0..config.pairs).map(|i| (Family::Pair, i)).collect());
    lists.push((0..config.nones).map(|i| (Family::NoEffect, i)).collect());
    lists.push(
        (0..6 * config.withheld_per_kind)
            .map(|i| (Family::OutOfCatalog, i))
            .collect(),
    );
    lists.push(
        (0..config.mismatch_singles)
            .map(|i| (Family::MismatchSingle, i))
            .collect(),
    );
    lists.push(
        (0..config.mismatch_nones)
            .map(|i| (Family::MismatchNone, i))
            .collect(),
    );
    // Interleave proportionally: at step k take from each list the items due by then.
    let total: usize = lists.iter().map(Vec::len).sum();
    let mut order = Vec::with_capacity(total);
    let mut taken = vec![0usize; lists.len()];
    while order.len() < total {
        let mut best = None;
        let mut best_frac = f64::INFINITY;
        for (l, list) in lists.iter().enumerate() {
            if taken[l] < list.len() {
                let frac = (taken[l] as f64 + 0.5) / list.len() as f64;
                if frac < best_frac {
                    best_frac = frac;
                    best = Some(l);
                }
            }
        }
        let Some(l) = best else { break };
        order.push(lists[l][taken[l]]);
        taken[l] += 1;
    }
    let n = EffectKind::ALL.len();
    order
        .into_iter()
        .enumerate()
        .map(|(index, (family, i))| {
            let seed = config.seed_base + index as u64;
            let mut rng = SplitMix64::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5eed);
            let mut conditions = Conditions::draw(&mut rng);
            conditions.lead_s = draw_lead_s(seed);
            let world = matches!(family, Family::MismatchSingle | Family::MismatchNone)
                .then(|| MismatchWorld::draw(&mut rng));
            let (truth, multiples, label) = match family {
                Family::Single | Family::MismatchSingle => {
                    let kind = if family == Family::Single {
                        EffectKind::ALL[i % EffectKind::ALL.len()]
                    } else {
                        EffectKind::ALL[(rng.uniform() * n as f64) as usize % n]
                    };
                    let (e, m) = draw_effect(kind, &mut rng);
                    let label = format!("{} x{:.2}", kind.name(), m);
                    (Truth::Effects(vec![e]), vec![m], label)
                }
                Family::Pair => {
                    let a = (rng.uniform() * n as f64) as usize % n;
                    let b = (a + 1 + (rng.uniform() * (n - 1) as f64) as usize % (n - 1)) % n;
                    let (ea, ma) = draw_effect(EffectKind::ALL[a], &mut rng);
                    let (eb, mb) = draw_effect(EffectKind::ALL[b], &mut rng);
                    let label = format!(
                        "{} x{ma:.2} + {} x{mb:.2}",
                        EffectKind::ALL[a].name(),
                        EffectKind::ALL[b].name()
                    );
                    (Truth::Effects(vec![ea, eb]), vec![ma, mb], label)
                }
                Family::NoEffect | Family::MismatchNone => {
                    (Truth::None, Vec::new(), "no effect".to_string())
                }
                Family::OutOfCatalog => {
                    let w = withheld(i, &mut rng);
                    let label = format!("{} (out of catalog)", w.name());
                    (Truth::Withheld(w), Vec::new(), label)
                }
            };
            RandomCase {
                family,
                case: Case {
                    label,
                    truth,
                    seed,
                    offset_s: conditions.offset_s,
                },
                multiples,
                conditions,
                world,
            }
        })
        .collect()
}

/// The options a user of the record would give: the defaults, one thread, the PWM
/// firmware's rate when the record has one.
fn options_for(case: &RandomCase) -> DiagnoseOptions {
    let mut bases = Vec::new();
    if let Truth::Effects(e) = &case.case.truth {
        if let Some(p) = e.iter().find(|x| x.kind() == EffectKind::PwmDrive) {
            bases.push(p.clone());
        }
    }
    DiagnoseOptions {
        candidate_bases: bases,
        threads: 1,
        ..DiagnoseOptions::default()
    }
}

/// Calibrates `exp` on a baseline record; the calibrated experiment and, when a
/// calibration was made, the held-out gap it leaves on the baseline (noise units; the
/// diagnosis's [`DiagnoseOptions::floor_gap`]).
pub type Calibrate<'a> = dyn Fn(
        &Experiment,
        &crate::measure::MeasuredData,
    ) -> Result<(Experiment, Option<f64>), DiagnoseError>
    + Sync
    + 'a;

/// Diagnoses one record.
pub fn run_one(case: &RandomCase, calibrate: &Calibrate<'_>) -> RandomResult {
    let nominal_model = ModelConfig::default();
    let world_model = case
        .world
        .as_ref()
        .map(|w| w.model(&nominal_model))
        .unwrap_or_else(|| nominal_model.clone());
    let c = &case.conditions;
    let scenario = c.experiment(&nominal_model, &case.case.label);
    let world = c.experiment(&world_model, "the world");
    let mut opts = options_for(case);
    let started = Instant::now();
    let outcome = (|| -> Result<(CaseResult, bool), DiagnoseError> {
        let camera = c.camera(case.case.seed);
        let (data, _) = render_truth(
            &world,
            &case.case.truth,
            std::slice::from_ref(&camera),
            c.duration_s,
        )?;
        let (exp, calibrated) = if case.world.is_some() {
            // The baseline session: the same world and conditions, no effect, its own
            // noise.
            let mut base_cam = camera;
            base_cam.seed = case.case.seed ^ 0xba5e;
            let (baseline, _) = render_truth(&world, &Truth::None, &[base_cam], c.duration_s)?;
            let (exp, floor) = calibrate(&scenario, &baseline)?;
            if let Some(g) = floor {
                opts.floor_gap = g;
            }
            (exp, floor.is_some())
        } else {
            (scenario.clone(), false)
        };
        let d = diagnose(&exp, &data, &opts, &NoProgress)?;
        let wall_s = started.elapsed().as_secs_f64();
        let horizon = crate::horizon_for(&exp, &data, &opts);
        let result = CaseResult::from_diagnosis(
            &case.case,
            &world,
            &exp,
            &data,
            &opts,
            &d,
            horizon,
            wall_s,
            d.report.runtime.simulations,
        )?;
        Ok((result, calibrated))
    })();
    match outcome {
        Ok((result, calibrated)) => RandomResult {
            random: case.clone(),
            result,
            calibrated,
            error: None,
        },
        Err(e) => RandomResult {
            random: case.clone(),
            result: CaseResult {
                case: case.case.clone(),
                verdict: "error".into(),
                summary: String::new(),
                effects: Vec::new(),
                confusable_with: Vec::new(),
                possible_second: None,
                pair_notes: Vec::new(),
                shrink_pct: f64::NAN,
                true_shrink_pct: f64::NAN,
                gap_before: f64::NAN,
                offset_found_s: f64::NAN,
                robust_offset_s: f64::NAN,
                onset_offset_s: f64::NAN,
                onset_margin: f64::NAN,
                period_uncertain: false,
                frame: crate::FrameCheck::default(),
                members_visible: Vec::new(),
                wall_s: started.elapsed().as_secs_f64(),
                simulations: 0,
            },
            calibrated: false,
            error: Some(e.to_string()),
        },
    }
}

/// Runs `cases` on `concurrent` worker threads, calling `done` after each record and
/// starting no new record once `stop()` is true; returns the records done, in order.
pub fn run_random(
    cases: &[RandomCase],
    concurrent: usize,
    calibrate: &Calibrate<'_>,
    stop: &(dyn Fn() -> bool + Sync),
    done: &(dyn Fn(&RandomResult) + Sync),
) -> Vec<RandomResult> {
    let next = AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<RandomResult>>> =
        cases.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..concurrent.max(1) {
            scope.spawn(|| loop {
                if stop() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let r = run_one(case, calibrate);
                done(&r);
                if let Ok(mut slot) = slots[i].lock() {
                    *slot = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .filter_map(|s| s.into_inner().ok().flatten())
        .collect()
}
