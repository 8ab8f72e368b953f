//! End-to-end tests of what a researcher meets first: CSVs that pandas reads (header on
//! the first line, metadata in a sidecar), numbers in their shortest form, outputs of one
//! verb read by another, inputs that cannot hang a run, signals that stop it cleanly, plain
//! error messages, the shell integration and the examples of `--help`.

mod csv;
mod inputs;
mod shell;
mod signals;

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `cmd` and returns its exit code and standard error.
pub fn stderr_of(cmd: &mut Command) -> (Option<i32>, String) {
    let out = cmd.output().expect("spawn ipmc");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// A CSV as a strict reader (pandas, polars) sees it: the first line is the header, every
/// other line has as many cells, every cell is empty or a number.
pub fn strict_csv(path: &Path) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::to_string)
        .collect();
    assert!(
        header.iter().all(|h| !h.starts_with('#') && !h.is_empty()),
        "{}: first line is not a header: {header:?}",
        path.display()
    );
    let rows: Vec<Vec<Option<f64>>> = lines
        .map(|l| {
            let cells: Vec<Option<f64>> = l
                .split(',')
                .map(|c| {
                    (!c.is_empty()).then(|| {
                        c.parse::<f64>()
                            .unwrap_or_else(|_| panic!("{}: cell `{c}` in `{l}`", path.display()))
                    })
                })
                .collect();
            assert_eq!(cells.len(), header.len(), "{}: `{l}`", path.display());
            cells
        })
        .collect();
    (header, rows)
}

/// The `*.meta.json` sidecar of `csv`, parsed.
pub fn sidecar(csv: &Path) -> serde_json::Value {
    let name = csv
        .file_name()
        .unwrap()
        .to_string_lossy()
        .replace(".csv", ".meta.json");
    let path = csv.with_file_name(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("sidecar JSON")
}

/// Writes `text` to `dir/name` and returns the path.
pub fn scenario_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}
