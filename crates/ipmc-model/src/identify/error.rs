//! Errors of bench identification: bad data (naming the column, the sample and the fix),
//! bad options, and failures of the fit or the model underneath.

use thiserror::Error;

use crate::error::ModelError;
use ipmc_fit::FitError;

/// Everything that can stop an identification.
#[derive(Debug, Error)]
pub enum IdentifyError {
    /// The data cannot be used as they are. `column` and `index` (0-based sample or row
    /// number) locate the problem when it has a place; the command-line tool turns the
    /// index into a file line.
    #[error("{}{problem}; {fix}", location(column.as_deref(), *index))]
    Data {
        column: Option<String>,
        index: Option<usize>,
        problem: String,
        fix: String,
    },
    /// An option is outside its range (`field` is its name, as in the library struct).
    #[error("invalid option `{field}` = {value}: {reason}")]
    Option {
        field: String,
        value: f64,
        reason: String,
    },
    /// The least-squares fit failed.
    #[error("fit failed: {0}")]
    Fit(#[from] FitError),
    /// The model rejected parameters or input.
    #[error("model error: {0}")]
    Model(#[from] ModelError),
}

fn location(column: Option<&str>, index: Option<usize>) -> String {
    match (column, index) {
        (Some(c), Some(i)) => format!("column `{c}`, sample {i}: "),
        (Some(c), None) => format!("column `{c}`: "),
        (None, Some(i)) => format!("sample {i}: "),
        (None, None) => String::new(),
    }
}

impl IdentifyError {
    /// A data problem at `column[index]`.
    pub fn at(
        column: &str,
        index: usize,
        problem: impl Into<String>,
        fix: impl Into<String>,
    ) -> Self {
        IdentifyError::Data {
            column: Some(column.to_string()),
            index: Some(index),
            problem: problem.into(),
            fix: fix.into(),
        }
    }

    /// A data problem of a whole column.
    pub fn column(column: &str, problem: impl Into<String>, fix: impl Into<String>) -> Self {
        IdentifyError::Data {
            column: Some(column.to_string()),
            index: None,
            problem: problem.into(),
            fix: fix.into(),
        }
    }

    /// A data problem of the record as a whole.
    pub fn data(problem: impl Into<String>, fix: impl Into<String>) -> Self {
        IdentifyError::Data {
            column: None,
            index: None,
            problem: problem.into(),
            fix: fix.into(),
        }
    }

    /// An option outside its range.
    pub fn option(field: &str, value: f64, reason: impl Into<String>) -> Self {
        IdentifyError::Option {
            field: field.to_string(),
            value,
            reason: reason.into(),
        }
    }

    /// The 0-based sample index the error refers to, if any.
    pub fn sample_index(&self) -> Option<usize> {
        match self {
            IdentifyError::Data { index, .. } => *index,
            _ => None,
        }
    }

    /// The column the error refers to, if any.
    pub fn column_name(&self) -> Option<&str> {
        match self {
            IdentifyError::Data { column, .. } => column.as_deref(),
            _ => None,
        }
    }
}
