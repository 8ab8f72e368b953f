//! Reading numeric CSV tables: comments, whitespace and missing cells, errors that name the
//! line, column and value, and the checks ([`Table::require`], [`Table::time_column`]) a
//! command runs before it fits or compares anything.

use std::path::{Path, PathBuf};

use super::TableError;
use crate::yaml::edit_distance;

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
pub(super) fn parse_cell(cell: &str) -> Result<Option<f64>, ()> {
    if cell.is_empty() || cell.eq_ignore_ascii_case("nan") || cell.eq_ignore_ascii_case("na") {
        return Ok(None);
    }
    cell.parse::<f64>().map(Some).map_err(|_| ())
}

pub(super) fn quoted_list<S: AsRef<str>>(names: &[S]) -> String {
    names
        .iter()
        .map(|n| format!("`{}`", n.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Table {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::tests::temp_path;

    const BENCH: &str = "\
# Cantilever step response, 2 V, laser sensor at 10 mm.
t_s, voltage_v , tip_m
0.0, 2.0, 0.0
0.1, 2.0,
# a comment between rows
 0.2 ,2.0, 0.0011
0.3,NaN,0.0012
";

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
