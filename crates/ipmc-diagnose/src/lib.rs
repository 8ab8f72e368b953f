//! Sim-to-real gap diagnosis: where a measured record departs from the scenario's
//! simulation, which physical effect of the catalog (`ipmc_model::effects`) explains it, and
//! how far the gap shrinks once it is added.
//!
//! The seed names such gaps itself: tank-wall disturbances in the speed transient and the
//! missing resistance to yaw rate (ch 4.6), the simplified axial deformation in the tip's X
//! motion (ch 3.3), the tethered supply (ch 4.7). [`diagnose`] answers, for a scenario
//! ([`Experiment`]) and a record ([`crate::measure::MeasuredData`]):
//!
//! 1. **Align**: the simulation is sampled at the record's instants; the recorder's clock
//!    offset is estimated (grid and golden-section search) and the noise level of every
//!    channel is estimated from the data (`noise`).
//! 2. **Where**: the gap per channel in noise units, per regime (transient after each input
//!    change, steady), per frequency band (trend and drive harmonics, with aliasing at low
//!    frame rates handled, `spectrum`), residual whiteness and input correlation
//!    (`whiteness`), per input segment's mean speed, and which generalized coordinate
//!    (surge, sway, yaw, fin bending, drive) is missing a force (inverse dynamics on
//!    smoothed data, `forces`).
//! 3. **Which**: every applicable catalog effect is screened by linearization (`screen`),
//!    the best are fitted in full on the training blocks (`refine`, the shared
//!    Levenberg-Marquardt), and scored on the held-out blocks: BIC with the effective
//!    sample size, block-bootstrap p-value and confidence (`bootstrap`). Effects are
//!    selected greedily (a second one is fitted jointly with the first); the verdict is
//!    `none` when the gap is within the noise, `unexplained` when no catalog effect removes
//!    most of it (naming where it lies), and names confusable effects instead of forcing a
//!    choice.
//! 4. **How far**: the held-out gap before and after per channel, and the fitted entries
//!    for the scenario's `effects:` list.
//!
//! [`isolability`] answers before the tank which effects an experiment can tell apart,
//! and which next input separates a confusable group (active diagnosis).
//!
//! docs/diagnose.md describes the method and its statistics; docs/diagnose-validation.md
//! the proof on withheld effects.

mod align;
mod bootstrap;
mod calibrate;
mod context;
mod engine;
mod error;
mod experiment;
mod forces;
mod frame;
pub mod isolability;
mod localize;
pub mod measure;
mod noise;
mod observations;
mod onset;
mod options;
#[cfg(test)]
mod proof_tests;
mod refine;
mod report;
mod screen;
mod smooth;
mod spectrum;
mod split;
#[cfg(test)]
mod stage_tests;
mod start_pose;
mod stats;
pub mod validate;
mod whiteness;

pub use bootstrap::{bootstrap, Bootstrap};
pub use calibrate::{
    calibrate, merge_effects, parameter_mismatches, CalibrateOptions, CalibratedParameter,
    Calibration, ParameterStatus,
};
pub use engine::{
    check_channels, diagnose, diagnose_prepared, horizon_for, prepare, NoProgress, Prepared,
    Progress,
};
pub use error::DiagnoseError;
pub use experiment::Experiment;
pub use forces::Linearization;
pub use noise::{effective_fraction, noise_sigma, noise_sigma_harmonic};
pub use options::DiagnoseOptions;
pub use report::{
    Alignment, ChannelGap, ChannelLocation, ChannelNoise, ChannelTrace, CoordinateLocation,
    DataSummary, Diagnosis, FrameCheck, FrameTurn, FrequencyLocation, Localization, PossibleSecond,
    RankedEffect, RegimeLocation, Report, Runtime, SegmentSpeed, Traces, Verdict,
    WhitenessLocation,
};
pub use screen::probe_count;
pub use split::Split;
pub use stats::{chi2_survival, gamma_q};
