//! Errors of measurement rendering and of measured data, each naming the spec key or the
//! column and sample, and the fix.

use thiserror::Error;

/// Everything that can go wrong with measurement specs and measured data.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeasureError {
    /// A `--measure` spec cannot be used.
    #[error("measurement spec `{spec}`: {problem}; {fix}")]
    Spec {
        /// The spec as given.
        spec: String,
        /// What is wrong.
        problem: String,
        /// How to write it instead.
        fix: String,
    },
    /// The data cannot be used as they are; `column` and `index` (0-based sample) locate
    /// the problem when it has a place.
    #[error("{}{problem}; {fix}", location(column.as_deref(), *index))]
    Data {
        /// The column, if the problem has one.
        column: Option<String>,
        /// The 0-based sample (row) index, if the problem has one.
        index: Option<usize>,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// A trajectory could not be built from simulation samples.
    #[error("cannot interpolate the simulation: {0}")]
    Trajectory(String),
}

fn location(column: Option<&str>, index: Option<usize>) -> String {
    match (column, index) {
        (Some(c), Some(i)) => format!("column `{c}`, sample {i}: "),
        (Some(c), None) => format!("column `{c}`: "),
        (None, Some(i)) => format!("sample {i}: "),
        (None, None) => String::new(),
    }
}

impl MeasureError {
    /// Shorthand for a [`MeasureError::Data`] error.
    pub fn data(
        column: Option<&str>,
        index: Option<usize>,
        problem: impl Into<String>,
        fix: impl Into<String>,
    ) -> Self {
        MeasureError::Data {
            column: column.map(str::to_string),
            index,
            problem: problem.into(),
            fix: fix.into(),
        }
    }
}
