//! Errors of the diagnosis: unusable data (naming the channel and the fix), data that do
//! not match the scenario, options out of range, and failed simulations or fits.

use thiserror::Error;

use crate::measure::MeasureError;
use ipmc_fit::FitError;
use ipmc_model::ModelError;

/// Everything that can stop a diagnosis.
#[derive(Debug, Error)]
pub enum DiagnoseError {
    /// The measured data cannot be diagnosed as they are.
    #[error("{0}")]
    Data(#[from] MeasureError),
    /// The data record quantities the scenario's model does not have.
    #[error("channel `{channel}` does not match the scenario: {problem}; {fix}")]
    Mismatch {
        /// The offending column.
        channel: String,
        /// What does not match.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// The record is too short for the drive.
    #[error("the data span {span_s:.3} s, shorter than one drive period ({period_s:.3} s at {frequency_hz} Hz); record at least a few periods")]
    TooShort {
        /// Time covered by the data, s.
        span_s: f64,
        /// One drive period, s.
        period_s: f64,
        /// Drive frequency, Hz.
        frequency_hz: f64,
    },
    /// An option is outside its range (`field` is its name in [`super::DiagnoseOptions`]).
    #[error("invalid option `{field}` = {value}: {reason}")]
    Option {
        /// The option's field name.
        field: String,
        /// Its value.
        value: f64,
        /// The allowed range.
        reason: String,
    },
    /// A simulation of the scenario (with the named effects) failed.
    #[error("simulating the scenario with {effects} failed: {source}")]
    Simulation {
        /// The effects that were added (`no extra effect` for the scenario itself).
        effects: String,
        /// What the model reported.
        #[source]
        source: ModelError,
    },
    /// A fit failed where the diagnosis cannot do without it.
    #[error("fit failed: {0}")]
    Fit(#[from] FitError),
    /// The worker pool could not be started.
    #[error("cannot start {threads} worker threads: {reason}")]
    Threads {
        /// The requested number of threads.
        threads: usize,
        /// The operating system's reason.
        reason: String,
    },
}
