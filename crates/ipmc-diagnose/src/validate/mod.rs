//! Validation of the diagnosis on records whose truth is known.
//!
//! - `randomized`: the matrix of `ipmc diagnose --validate`. Every record draws its
//!   conditions from the ranges of issue 10 (`sampling`): strengths log-uniform from 0.3
//!   to 3 probes, 2-5 fps, 0.3-1.5 mm, offsets from -1.5 to +1.5 s, 2.5-4.5 V, bias
//!   0-0.5 V with and without steps, 30-60 s, 0-5 % dropped frames; the families are
//!   single effects, pairs, no effect, disturbances outside the catalog
//!   (`disturbances`: drift, camera scale, camera rotation, slosh, fin stall, heading
//!   drift) and a model-form mismatch world (`worlds`) diagnosed after calibration on a
//!   baseline record. Tuning seeds are below 1000, reported seeds 1000 and up;
//!   `summary` counts the measures.
//! - `proof`: the fixed proof experiment the crate's tests use (one effect at a time at
//!   two strengths, a 3 fps camera) and the 60 s benchmark's record.
//! - `seed`: the seed's own reported curves as records.

mod disturbances;
mod outcome;
mod proof;
mod randomized;
mod sampling;
mod seed;
mod summary;
mod worlds;

pub use disturbances::{FinStall, RecordDisturbance, TankSlosh, Withheld};
pub use outcome::{heldout_gap, CaseResult};
pub use proof::{
    proof_camera, proof_experiment, proof_options, render_case, render_truth, run_cases,
    truth_config, truth_solver, Case, Truth, ValidationConfig,
};
pub use randomized::{
    random_cases, run_one, run_random, Calibrate, Family, RandomCase, RandomConfig, RandomResult,
};
pub use sampling::{draw_effect, draw_lead_s, log_uniform, pwm_rate_hz, BiasPlan, Conditions};
pub use seed::{seed_cases, SeedCase};
pub use summary::{
    invisible, summarize, truth_row, wrong_unflagged, Count, SingleMeasures, Summary,
    INVISIBLE_SHRINK_PCT,
};
pub use worlds::MismatchWorld;

#[cfg(test)]
mod onset_tests;
#[cfg(test)]
mod pair_measure_tests;
