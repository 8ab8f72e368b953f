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

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::csv_meta::{fmt_f64, Meta};
use crate::yaml::edit_distance;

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

/// A table of named numeric columns; `None` is a missing cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    source_name: String,
    columns: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
    /// 1-based file line of each row, for error messages.
    lines: Vec<u64>,
    /// The (row, column) of cells written as `NaN` or `NA` rather than left empty, so an
    /// error can say which it was.
    not_numbers: Vec<(usize, usize)>,
}

/// Reads a numeric CSV file with a header of column names.
pub fn read_table(path: &Path) -> Result<Table, TableError> {
    if let Ok(bytes) = std::fs::read(path) {
        let text = String::from_utf8(bytes).map_err(|e| TableError::NotText {
            path: path.to_path_buf(),
            reason: crate::yaml::not_utf8_reason(e.as_bytes(), e.utf8_error().valid_up_to()),
        })?;
        return parse_table(&text, &path.display().to_string());
    }
    let text = std::fs::read_to_string(path).map_err(|e| TableError::Read {
        path: path.to_path_buf(),
        cwd: std::env::current_dir().unwrap_or_else(|_| PathBuf::from("?")),
        reason: if path.is_dir() {
            "it is a directory, not a file".to_string()
        } else {
            e.to_string()
        },
    })?;
    parse_table(&text, &path.display().to_string())
}

/// Parses numeric CSV text; `source_name` names it in errors.
pub fn parse_table(text: &str, source_name: &str) -> Result<Table, TableError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let name = source_name.to_string();
    // The CSV reader's position of a record is where the previous record ended, before
    // any comment or blank lines in between, so the record's own line is found by
    // skipping those lines in the text.
    let text_lines: Vec<&str> = text.split('\n').collect();
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let line_at = |pos: Option<&csv::Position>| -> u64 {
        pos.map_or(0, |p| {
            let byte = usize::try_from(p.byte()).unwrap_or(usize::MAX);
            let mut index = line_starts.partition_point(|&start| start <= byte).max(1) - 1;
            // With `\r\n` endings the position can sit on the `\n` of the previous line.
            let rest_of_line = text.get(byte..).and_then(|r| r.split('\n').next());
            if byte > line_starts[index] && rest_of_line.is_some_and(|r| r.trim().is_empty()) {
                index += 1;
            }
            while text_lines.get(index).is_some_and(|l| {
                let l = l.trim_end_matches('\r');
                l.is_empty() || l.starts_with('#')
            }) {
                index += 1;
            }
            index as u64 + 1
        })
    };
    let malformed = |e: csv::Error| TableError::Malformed {
        source_name: name.clone(),
        line: line_at(e.position()),
        reason: e.to_string(),
    };
    let mut records = reader.records();
    let header = loop {
        match records.next() {
            None => {
                return Err(TableError::NoHeader {
                    source_name: name.clone(),
                })
            }
            Some(r) => {
                let r = r.map_err(malformed)?;
                // A line of only commas or whitespace is not a header.
                if r.iter().any(|c| !c.is_empty()) {
                    break r;
                }
            }
        }
    };
    let header_line = line_at(header.position());
    let mut columns: Vec<String> = Vec::with_capacity(header.len());
    for (i, cell) in header.iter().enumerate() {
        let problem = if cell.is_empty() {
            Some("is empty".to_string())
        } else if columns.iter().any(|c| c == cell) {
            Some(format!("`{cell}` repeats an earlier column"))
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(TableError::BadHeader {
                source_name: name.clone(),
                line: header_line,
                index: i + 1,
                problem,
            });
        }
        columns.push(cell.to_string());
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    let mut not_numbers = Vec::new();
    for record in records {
        let record = record.map_err(malformed)?;
        let line = line_at(record.position());
        if record.iter().all(str::is_empty) && record.len() <= 1 {
            continue;
        }
        if record.len() != columns.len() {
            return Err(TableError::FieldCount {
                source_name: name.clone(),
                line,
                expected: columns.len(),
                found: record.len(),
                columns: columns.join(","),
            });
        }
        let mut row = Vec::with_capacity(columns.len());
        for (c, (cell, column)) in record.iter().zip(&columns).enumerate() {
            if !cell.is_empty() && parse_cell(cell) == Ok(None) {
                not_numbers.push((rows.len(), c));
            }
            row.push(parse_cell(cell).map_err(|()| TableError::BadValue {
                source_name: name.clone(),
                line,
                column: column.clone(),
                value: cell.to_string(),
            })?);
        }
        rows.push(row);
        lines.push(line);
    }
    Ok(Table {
        source_name: name,
        columns,
        rows,
        lines,
        not_numbers,
    })
}

/// Empty, `NaN` and `NA` cells are missing; anything else must parse as a number.
fn parse_cell(cell: &str) -> Result<Option<f64>, ()> {
    if cell.is_empty() || cell.eq_ignore_ascii_case("nan") || cell.eq_ignore_ascii_case("na") {
        return Ok(None);
    }
    cell.parse::<f64>().map(Some).map_err(|_| ())
}

fn quoted_list<S: AsRef<str>>(names: &[S]) -> String {
    names
        .iter()
        .map(|n| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Table {
    /// Builds a table in memory (for tests and for data computed by a command).
    pub fn new(source_name: &str, columns: Vec<String>, rows: Vec<Vec<Option<f64>>>) -> Self {
        let lines = (0..rows.len() as u64).map(|i| i + 2).collect();
        Table {
            source_name: source_name.to_string(),
            columns,
            rows,
            lines,
            not_numbers: Vec::new(),
        }
    }

    /// The file name used in errors.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// The column names, in file order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The data rows, each with one cell per column.
    pub fn rows(&self) -> &[Vec<Option<f64>>] {
        &self.rows
    }

    /// The 1-based file line of data row `row`.
    pub fn line_of_row(&self, row: usize) -> u64 {
        self.lines.get(row).copied().unwrap_or(0)
    }

    /// Whether a column of that name exists.
    pub fn has_column(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c == name)
    }

    fn index(&self, name: &str) -> Result<usize, TableError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| self.missing_error(&[name]))
    }

    fn missing_error(&self, missing: &[&str]) -> TableError {
        let suggestion = missing
            .iter()
            .filter_map(|m| {
                self.columns
                    .iter()
                    .map(|c| (edit_distance(&m.to_lowercase(), &c.to_lowercase()), c))
                    .min_by_key(|(d, _)| *d)
                    .filter(|(d, c)| *d <= (c.chars().count() / 3).max(2))
                    .map(|(_, c)| format!("`{c}` for `{m}`"))
            })
            .collect::<Vec<_>>();
        let suggestion = if suggestion.is_empty() {
            String::new()
        } else {
            format!("\n   = hint: did you mean {}?", suggestion.join(", "))
        };
        TableError::MissingColumns {
            source_name: self.source_name.clone(),
            missing: quoted_list(missing),
            present: quoted_list(&self.columns),
            suggestion,
        }
    }

    /// Checks that every named column exists; the error lists all missing ones and the
    /// columns present.
    pub fn require(&self, names: &[&str]) -> Result<(), TableError> {
        let missing: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| !self.has_column(n))
            .collect();
        if missing.is_empty() {
            Ok(())
        } else {
            Err(self.missing_error(&missing))
        }
    }

    /// A column with missing cells as `None`.
    pub fn column(&self, name: &str) -> Result<Vec<Option<f64>>, TableError> {
        let i = self.index(name)?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }

    /// A column that must have a finite value in every row.
    pub fn complete_column(&self, name: &str) -> Result<Vec<f64>, TableError> {
        let i = self.index(name)?;
        self.rows
            .iter()
            .zip(&self.lines)
            .enumerate()
            .map(|(k, (r, &line))| match r[i] {
                None => Err(TableError::MissingValue {
                    source_name: self.source_name.clone(),
                    line,
                    column: name.to_string(),
                    cell: if self.not_numbers.contains(&(k, i)) {
                        "holds `NaN` (not a number)".to_string()
                    } else {
                        "is empty".to_string()
                    },
                }),
                Some(v) if !v.is_finite() => Err(TableError::NotFinite {
                    source_name: self.source_name.clone(),
                    line,
                    column: name.to_string(),
                    value: v,
                }),
                Some(v) => Ok(v),
            })
            .collect()
    }

    /// The rows where every one of `names` has a value, with their file lines, and how
    /// many rows were left out. A record rendered from several instruments at their own
    /// rates (`ipmc simulate --measure force --measure current`) has empty cells wherever
    /// one instrument did not sample; a fit that needs some columns uses the rows that
    /// have them all.
    pub fn rows_with(&self, names: &[&str]) -> Result<(Table, usize), TableError> {
        let idx: Vec<usize> = names
            .iter()
            .map(|n| self.index(n))
            .collect::<Result<_, _>>()?;
        let mut out = Table {
            source_name: self.source_name.clone(),
            columns: self.columns.clone(),
            rows: Vec::new(),
            lines: Vec::new(),
            not_numbers: Vec::new(),
        };
        for (k, row) in self.rows.iter().enumerate() {
            // A cell written as `NaN` is a data problem, not an instrument that did not
            // sample: the row stays, so the command reports it with its line.
            let written_nan = self
                .not_numbers
                .iter()
                .any(|(r, c)| *r == k && idx.contains(c));
            if written_nan || idx.iter().all(|&i| row[i].is_some()) {
                for &(_, c) in self.not_numbers.iter().filter(|(r, _)| *r == k) {
                    out.not_numbers.push((out.rows.len(), c));
                }
                out.rows.push(row.clone());
                out.lines.push(self.lines[k]);
            }
        }
        let dropped = self.rows.len() - out.rows.len();
        Ok((out, dropped))
    }

    /// Checks that the table has at least `needed` rows.
    pub fn require_samples(&self, column: &str, needed: usize) -> Result<(), TableError> {
        if self.rows.len() < needed {
            return Err(TableError::TooFewSamples {
                source_name: self.source_name.clone(),
                column: column.to_string(),
                needed,
                found: self.rows.len(),
            });
        }
        Ok(())
    }

    /// Checks that `values` (a column of this table, row by row) increase strictly; the
    /// error names the line of the first offending row.
    pub fn require_increasing(&self, column: &str, values: &[f64]) -> Result<(), TableError> {
        for (k, pair) in values.windows(2).enumerate() {
            // Written so that NaN also counts as not increasing.
            if pair[1].partial_cmp(&pair[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(TableError::NotIncreasing {
                    source_name: self.source_name.clone(),
                    line: self.line_of_row(k + 1),
                    previous_line: self.line_of_row(k),
                    column: column.to_string(),
                    previous: pair[0],
                    value: pair[1],
                });
            }
        }
        Ok(())
    }

    /// A time axis: complete, finite, strictly increasing and at least `min_samples` long.
    pub fn time_column(&self, name: &str, min_samples: usize) -> Result<Vec<f64>, TableError> {
        let t = self.complete_column(name)?;
        self.require_samples(name, min_samples)?;
        self.require_increasing(name, &t)?;
        Ok(t)
    }
}

/// Writes a numeric CSV table with a header, one row of `f64` at a time.
///
/// The header is the file's first line; the provenance goes into a sidecar `*.meta.json`
/// (see `crate::csv_meta`), written on creation and again on [`TableWriter::finish`].
/// Missing values (`NaN` or `None`) are written as empty cells, other values in the
/// shortest form that reads back to the same `f64` (`crate::csv_meta::fmt_f64`).
pub struct TableWriter {
    path: PathBuf,
    writer: Option<csv::Writer<Box<dyn Write>>>,
    columns: Vec<String>,
    rows: usize,
    /// The sidecar's content; `None` for a sink that is not a file.
    meta: Option<Meta>,
}

impl std::fmt::Debug for TableWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableWriter")
            .field("path", &self.path)
            .field("columns", &self.columns)
            .field("rows", &self.rows)
            .finish()
    }
}

impl TableWriter {
    /// Creates (or truncates) `path`, writes the header and a sidecar without notes.
    pub fn create(path: &Path, columns: &[&str]) -> Result<Self, TableError> {
        Self::create_with_meta(path, Meta::default(), columns)
    }

    /// Creates `path` with the header on its first line; `comments` (provenance: command,
    /// scenario, version) become the `notes` of the sidecar `*.meta.json`.
    pub fn create_with_comments(
        path: &Path,
        comments: &[&str],
        columns: &[&str],
    ) -> Result<Self, TableError> {
        Self::create_with_meta(path, Meta::with_notes(comments), columns)
    }

    /// Creates `path` with the header on its first line and `meta` in the sidecar.
    pub fn create_with_meta(path: &Path, meta: Meta, columns: &[&str]) -> Result<Self, TableError> {
        let file = File::create(path).map_err(|e| TableError::Write {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let mut w = Self::from_writer(Box::new(BufWriter::new(file)), path, columns)?;
        w.meta = Some(meta);
        w.write_sidecar(None)?;
        Ok(w)
    }

    /// Writes to any sink (standard output, a buffer) without a sidecar; `label` names it
    /// in errors.
    pub fn from_writer(
        sink: Box<dyn Write>,
        label: &Path,
        columns: &[&str],
    ) -> Result<Self, TableError> {
        let mut writer = csv::WriterBuilder::new().from_writer(sink);
        writer
            .write_record(columns)
            .map_err(|e| TableError::Write {
                path: label.to_path_buf(),
                reason: e.to_string(),
            })?;
        Ok(TableWriter {
            path: label.to_path_buf(),
            writer: Some(writer),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: 0,
            meta: None,
        })
    }

    /// The sidecar's metadata, to add fields (a summary) before [`TableWriter::finish`].
    pub fn meta_mut(&mut self) -> Option<&mut Meta> {
        self.meta.as_mut()
    }

    fn write_sidecar(&self, rows: Option<usize>) -> Result<(), TableError> {
        if let Some(meta) = &self.meta {
            meta.write_sidecar(&self.path, &self.columns, rows)
                .map_err(|e| TableError::Write {
                    path: crate::csv_meta::sidecar_path(&self.path),
                    reason: e.to_string(),
                })?;
        }
        Ok(())
    }

    /// The column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn err(&self, reason: impl Into<String>) -> TableError {
        TableError::Write {
            path: self.path.clone(),
            reason: reason.into(),
        }
    }

    fn cells<I: Iterator<Item = Option<f64>>>(
        &mut self,
        n: usize,
        it: I,
    ) -> Result<(), TableError> {
        if n != self.columns.len() {
            return Err(self.err(format!(
                "a row of {n} values for {} columns ({})",
                self.columns.len(),
                self.columns.join(",")
            )));
        }
        let cells: Vec<String> = it
            .map(|v| match v {
                Some(x) if !x.is_nan() => fmt_f64(x),
                _ => String::new(),
            })
            .collect();
        let Some(writer) = self.writer.as_mut() else {
            return Err(self.err("the table was already finished"));
        };
        match writer.write_record(&cells) {
            Ok(()) => {
                self.rows += 1;
                Ok(())
            }
            Err(e) => Err(self.err(e.to_string())),
        }
    }

    /// Writes one row; `NaN` becomes an empty cell.
    pub fn write_row(&mut self, values: &[f64]) -> Result<(), TableError> {
        self.cells(values.len(), values.iter().map(|&v| Some(v)))
    }

    /// Writes one row with missing cells as `None`.
    pub fn write_optional_row(&mut self, values: &[Option<f64>]) -> Result<(), TableError> {
        self.cells(values.len(), values.iter().copied())
    }

    /// Flushes buffered rows to the file, so a long run can be followed with `tail -f`.
    pub fn flush(&mut self) -> Result<(), TableError> {
        let result = match self.writer.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        };
        result.map_err(|e| self.err(e.to_string()))
    }

    /// Flushes and closes the file, completes the sidecar; returns the number of data rows.
    pub fn finish(mut self) -> Result<usize, TableError> {
        self.flush()?;
        self.writer = None;
        self.write_sidecar(Some(self.rows))?;
        Ok(self.rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BENCH: &str = "\
# Cantilever step response, 2 V, laser sensor at 10 mm.
t_s, voltage_v , tip_m
0.0, 2.0, 0.0
0.1, 2.0,
# a comment between rows
 0.2 ,2.0, 0.0011
0.3,NaN,0.0012
";

    fn temp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ipmc-table-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn reads_comments_whitespace_and_missing_cells() {
        let t = parse_table(BENCH, "bench.csv").unwrap();
        assert_eq!(t.columns(), ["t_s", "voltage_v", "tip_m"]);
        assert_eq!(t.len(), 4);
        assert_eq!(
            t.column("tip_m").unwrap(),
            vec![Some(0.0), None, Some(0.0011), Some(0.0012)]
        );
        assert_eq!(t.column("voltage_v").unwrap()[3], None);
        assert_eq!(t.line_of_row(2), 6);
        // Windows line endings and blank lines read the same, with the right line numbers.
        let crlf = parse_table("# x\r\n\r\nt_s,v\r\n1,2\r\n\r\n3,x\r\n", "w.csv").unwrap_err();
        assert!(
            matches!(crlf, TableError::BadValue { line: 6, .. }),
            "{crlf}"
        );
    }

    #[test]
    fn bad_value_names_line_column_and_value() {
        let text = BENCH.replace("0.0011", "1.1mm");
        let err = parse_table(&text, "bench.csv").unwrap_err();
        let shown = err.to_string();
        assert!(
            shown.starts_with("bench.csv:6: column `tip_m`: cannot read `1.1mm` as a number"),
            "{shown}"
        );
    }

    #[test]
    fn wrong_cell_count_names_line() {
        let text = BENCH.replace("0.1, 2.0,", "0.1, 2.0");
        let err = parse_table(&text, "bench.csv").unwrap_err();
        assert!(
            matches!(
                err,
                TableError::FieldCount {
                    line: 4,
                    expected: 3,
                    found: 2,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn header_problems_are_reported() {
        let err = parse_table("t_s,,v\n1,2,3\n", "h.csv").unwrap_err();
        assert!(
            matches!(err, TableError::BadHeader { index: 2, .. }),
            "{err}"
        );
        let err = parse_table("t_s,v,t_s\n", "h.csv").unwrap_err();
        assert!(err.to_string().contains("`t_s` repeats"), "{err}");
        let err = parse_table("# only a comment\n", "h.csv").unwrap_err();
        assert!(matches!(err, TableError::NoHeader { .. }), "{err}");
    }

    #[test]
    fn require_lists_missing_and_present_columns() {
        let t = parse_table(BENCH, "bench.csv").unwrap();
        assert!(t.require(&["t_s", "tip_m"]).is_ok());
        let shown = t
            .require(&["t_s", "current_a", "voltag_v"])
            .unwrap_err()
            .to_string();
        assert_eq!(
            shown,
            "bench.csv: missing columns `current_a`, `voltag_v`; the file has `t_s`, `voltage_v`, `tip_m`\n   = hint: did you mean `voltage_v` for `voltag_v`?"
        );
        let single = t.column("current_a").unwrap_err().to_string();
        assert!(
            single.starts_with("bench.csv: missing column `current_a`;"),
            "{single}"
        );
    }

    #[test]
    fn time_column_checks() {
        let t = parse_table(BENCH, "bench.csv").unwrap();
        assert_eq!(t.time_column("t_s", 4).unwrap(), vec![0.0, 0.1, 0.2, 0.3]);
        let few = t.time_column("t_s", 10).unwrap_err();
        assert!(matches!(
            few,
            TableError::TooFewSamples {
                needed: 10,
                found: 4,
                ..
            }
        ));
        let missing = t.complete_column("tip_m").unwrap_err();
        assert!(
            matches!(missing, TableError::MissingValue { line: 4, .. }),
            "{missing}"
        );

        let backwards = parse_table(&BENCH.replace(" 0.2 ,", "0.1,"), "b.csv").unwrap();
        let err = backwards.time_column("t_s", 2).unwrap_err();
        assert!(
            matches!(
                err,
                TableError::NotIncreasing {
                    line: 6,
                    previous_line: 4,
                    ..
                }
            ),
            "{err}"
        );
        assert!(err
            .to_string()
            .starts_with("b.csv:6: column `t_s` must increase strictly"));

        let infinite = parse_table("t_s\n0\ninf\n", "i.csv").unwrap();
        let err = infinite.time_column("t_s", 2).unwrap_err();
        assert!(
            matches!(err, TableError::NotFinite { line: 3, .. }),
            "{err}"
        );
    }

    #[test]
    fn writer_round_trips_through_reader() {
        let path = temp_path("log.csv");
        let mut w = TableWriter::create_with_comments(
            &path,
            &["ipmc simulate test", "units: SI"],
            &["t_s", "x_m", "voltage_v"],
        )
        .unwrap();
        w.write_row(&[0.0, 0.1, 4.0]).unwrap();
        w.write_row(&[0.01, 1.0 / 3.0, f64::NAN]).unwrap();
        w.write_optional_row(&[Some(0.02), None, Some(-4.0)])
            .unwrap();
        let err = w.write_row(&[1.0]).unwrap_err();
        assert!(
            err.to_string().contains("a row of 1 values for 3 columns"),
            "{err}"
        );
        w.flush().unwrap();
        assert_eq!(w.finish().unwrap(), 3);

        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("t_s,x_m,voltage_v\n"), "{text}");
        assert!(text.contains("\n0.01,0.3333333333333333,\n"), "{text}");
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(crate::csv_meta::sidecar_path(&path)).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["notes"][1], "units: SI");
        assert_eq!(meta["rows"], 3);
        assert_eq!(meta["columns"][2]["unit"], "V");
        let t = read_table(&path).unwrap();
        assert_eq!(t.columns(), ["t_s", "x_m", "voltage_v"]);
        assert_eq!(
            t.column("x_m").unwrap(),
            vec![Some(0.1), Some(1.0 / 3.0), None]
        );
        assert_eq!(t.column("voltage_v").unwrap()[2], Some(-4.0));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn rows_with_keeps_the_rows_that_have_every_column() {
        let t = parse_table("t_s,force_n,current_a\n0,1,\n0.01,,2\n0.02,3,4\n", "m.csv").unwrap();
        let (force, dropped) = t.rows_with(&["t_s", "force_n"]).unwrap();
        assert_eq!(dropped, 1);
        assert_eq!(force.complete_column("force_n").unwrap(), vec![1.0, 3.0]);
        assert_eq!(force.line_of_row(1), 4);
        let (both, dropped) = t.rows_with(&["force_n", "current_a"]).unwrap();
        assert_eq!((both.len(), dropped), (1, 2));
    }

    #[test]
    fn nan_cell_is_named_as_nan_not_as_empty() {
        let t = parse_table("t_s,current_a\n0,1\n0.1,NaN\n0.2,\n", "c.csv").unwrap();
        let nan = t.complete_column("current_a").unwrap_err().to_string();
        assert!(
            nan.starts_with("c.csv:3: column `current_a` holds `NaN` (not a number) here"),
            "{nan}"
        );
        let t = parse_table("t_s,current_a\n0,1\n0.2,\n", "c.csv").unwrap();
        let empty = t.complete_column("current_a").unwrap_err().to_string();
        assert!(empty.contains("`current_a` is empty here"), "{empty}");
    }

    #[test]
    fn binary_file_is_not_text_rather_than_missing() {
        let path = temp_path("binary.csv");
        std::fs::write(&path, b"t_s,v\n0,1\n\xff\xfe\n").unwrap();
        let err = read_table(&path).unwrap_err().to_string();
        assert!(err.contains("byte 0xff on line 3 is not UTF-8"), "{err}");
        assert!(!err.contains("current directory"), "{err}");
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn missing_file_names_path() {
        let err = read_table(Path::new("no/such/bench.csv")).unwrap_err();
        assert!(
            err.to_string().contains("cannot read `no/such/bench.csv`"),
            "{err}"
        );
    }
}
