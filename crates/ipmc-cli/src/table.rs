//! Numeric CSV tables: bench measurements in, simulation logs out.
//!
//! Researchers bring data from a data-acquisition card, a laser displacement sensor or a
//! camera tracker as CSV files with a header of named columns (`t_s, voltage_v, current_a,
//! tip_m`). [`read_table`] reads such a file: `#` lines are comments, whitespace around
//! cells is ignored, an empty cell (or `NaN`, `NA`) is a missing value. Every error names
//! the file, the line, the column and the bad value. [`Table::require`] checks that the
//! columns a command needs are present and lists the ones that are, and
//! [`Table::time_column`] checks that a time axis is complete, finite, strictly increasing
//! and long enough before any fit or comparison uses it.
//!
//! [`TableWriter`] writes the same format (simulation logs such as `t_s, x_m, y_m,
//! heading_rad, speed_mps, voltage_v, tip_x_m, tip_y_m, current_a`) with the header on the
//! first line and the provenance in a sidecar `*.meta.json`, so the output of
//! `ipmc simulate` can be read back by `ipmc diagnose`, pandas, polars or a spreadsheet.

use std::path::PathBuf;

mod read;
mod write;

pub use read::{read_table, Table};
pub use write::TableWriter;

/// A problem reading or writing a numeric CSV table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be opened.
    #[error(
        "cannot read `{}`: {reason}\n   = hint: the path is resolved against the current directory `{}`",
        path.display(),
        cwd.display()
    )]
    Read {
        /// The path as given.
        path: PathBuf,
        /// The directory it was resolved against.
        cwd: PathBuf,
        /// The operating system's description.
        reason: String,
    },
    /// The file was read but is not UTF-8 text.
    #[error("`{}` is not a text file ipmc can read: {reason}\n   = hint: export the data as CSV text (UTF-8), with a header of column names on the first line", path.display())]
    NotText {
        /// The path as given.
        path: PathBuf,
        /// Where the first invalid byte is.
        reason: String,
    },
    /// The CSV structure itself is broken (bad quoting, invalid UTF-8).
    #[error("{source_name}:{line}: malformed CSV: {reason}")]
    Malformed {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// The CSV reader's description.
        reason: String,
    },
    /// The file has no header line.
    #[error("{source_name}: no header line\n   = hint: the first line that is not a `#` comment must name the columns, e.g. `t_s,voltage_v,current_a`")]
    NoHeader {
        /// File name shown to the user.
        source_name: String,
    },
    /// A header cell is empty or repeats an earlier one.
    #[error("{source_name}:{line}: header column {index} {problem}\n   = hint: every column needs a unique name, with its unit, e.g. `voltage_v`")]
    BadHeader {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line of the header.
        line: u64,
        /// 1-based column index.
        index: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A data row has a different number of cells than the header.
    #[error("{source_name}:{line}: {found} cells, but the header has {expected} columns ({columns})\n   = hint: check for a missing or extra comma; leave a cell empty for a missing value")]
    FieldCount {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Number of header columns.
        expected: usize,
        /// Number of cells on this line.
        found: usize,
        /// The header, comma separated.
        columns: String,
    },
    /// A cell is not a number.
    #[error("{source_name}:{line}: column `{column}`: cannot read `{value}` as a number\n   = hint: write a plain number such as `0.25` or `1e-3` (no units); leave the cell empty for a missing value")]
    BadValue {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Column name.
        column: String,
        /// The cell text.
        value: String,
    },
    /// Columns a command needs are absent.
    #[error("{source_name}: missing column{plural} {missing}; the file has {present}{suggestion}", plural = if missing.contains(',') { "s" } else { "" })]
    MissingColumns {
        /// File name shown to the user.
        source_name: String,
        /// The missing names, quoted and comma separated.
        missing: String,
        /// The names present, quoted and comma separated.
        present: String,
        /// A "did you mean" suffix, or empty.
        suggestion: String,
    },
    /// A column that must be complete has an empty or not-a-number cell.
    #[error("{source_name}:{line}: column `{column}` {cell} here, but this command needs a number in every row\n   = hint: fill the cell or delete the row")]
    MissingValue {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Column name.
        column: String,
        /// What the cell holds: "is empty" or "holds `NaN`".
        cell: String,
    },
    /// A value is infinite or not a number where a finite value is needed.
    #[error("{source_name}:{line}: column `{column}`: value {value} is not finite")]
    NotFinite {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Column name.
        column: String,
        /// The value.
        value: f64,
    },
    /// A time column goes backwards or repeats a value.
    #[error("{source_name}:{line}: column `{column}` must increase strictly, but {value} follows {previous} (line {previous_line})\n   = hint: sort the rows by time and remove duplicated samples")]
    NotIncreasing {
        /// File name shown to the user.
        source_name: String,
        /// 1-based line of the offending row.
        line: u64,
        /// 1-based line of the row before it.
        previous_line: u64,
        /// Column name.
        column: String,
        /// The value before.
        previous: f64,
        /// The offending value.
        value: f64,
    },
    /// Too few rows for the analysis.
    #[error("{source_name}: column `{column}` has {found} samples, at least {needed} are needed")]
    TooFewSamples {
        /// File name shown to the user.
        source_name: String,
        /// Column name.
        column: String,
        /// Rows needed.
        needed: usize,
        /// Rows present.
        found: usize,
    },
    /// Writing failed (disk full, permission, closed pipe) or a row had the wrong length.
    #[error("cannot write `{}`: {reason}", path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn temp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ipmc-table-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }
}
