//! [`TableWriter`]: numeric CSV with the header on the first line, numbers in their
//! shortest round-trip form, and the provenance in the `*.meta.json` sidecar.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::TableError;
use crate::csv_meta::{fmt_f64, Meta};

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
    use crate::table::read_table;
    use crate::table::tests::temp_path;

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
}
