//! What every CSV ipmc writes looks like: the header on the first line, numbers in their
//! shortest round-trip form, and the provenance in a sidecar `*.meta.json`.
//!
//! A researcher's first move is `pandas.read_csv("run.csv")` or `polars.read_csv`; both take
//! the first line as the header, so nothing may come before it. What used to be `#` lines
//! (the command, the scenario, the version, the solver, the effects, a summary) goes into
//! `run.meta.json` beside `run.csv` ([`sidecar_path`]), next to the unit of every column
//! (from its name's suffix, [`unit_of`]) and the number of rows. The sidecar is written when
//! the CSV is created (marked `"complete": false`) and again when it is finished, so a run
//! stopped by a signal still leaves both files, with the rows written so far.
//!
//! Numbers: [`fmt_f64`] prints the shortest decimal that reads back to the same `f64`, in
//! plain or exponent form, whichever is shorter (`5.265981236333619e-18`, not
//! `0.000000000000000005265981236333619`; `0.25`, not `2.5e-1`).

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

/// The shortest text that parses back to exactly `x`: Rust's shortest round-trip digits,
/// written plainly or with an exponent, whichever is shorter (plain on a tie). Not-finite
/// values print as `NaN`, `inf`, `-inf`; callers that want an empty cell check first.
pub fn fmt_f64(x: f64) -> String {
    let plain = format!("{x}");
    if !x.is_finite() {
        return plain;
    }
    let exp = format!("{x:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// `run.csv` -> `run.meta.json`; a path without `.csv` gets `.meta.json` appended.
pub fn sidecar_path(csv: &Path) -> PathBuf {
    let name = csv
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = name
        .strip_suffix(".csv")
        .or_else(|| name.strip_suffix(".CSV"))
        .unwrap_or(&name);
    csv.with_file_name(format!("{stem}.meta.json"))
}

/// The unit a column name declares by its suffix (`t_s` -> `s`, `speed_mps` -> `m/s`,
/// `heading_rad` -> `rad`); `None` for a name without a known unit suffix (`state`, `seq`).
pub fn unit_of(column: &str) -> Option<&'static str> {
    unit_suffix(column).map(|(_, unit)| unit)
}

/// The unit suffix of a column name and its unit.
fn unit_suffix(column: &str) -> Option<(&'static str, &'static str)> {
    // Longest suffixes first, so `_mps` is not read as `_s`.
    const UNITS: &[(&str, &str)] = &[
        ("_rad_s", "rad/s"),
        ("_mps2", "m/s^2"),
        ("_mps", "m/s"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_hz", "Hz"),
        ("_mm", "mm"),
        ("_ms", "ms"),
        ("_nm", "N m"),
        ("_m", "m"),
        ("_s", "s"),
        ("_v", "V"),
        ("_a", "A"),
        ("_n", "N"),
        ("_w", "W"),
        ("_pct", "%"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| column.ends_with(suffix) && column.len() > suffix.len())
        .copied()
}

/// A column name without its unit suffix, in words: `heading_rad` -> `heading`,
/// `tip_y_m` -> `tip y`, for axis labels that give the display unit separately.
pub fn plain_name(column: &str) -> String {
    let base = match unit_suffix(column) {
        Some((suffix, _)) => &column[..column.len() - suffix.len()],
        None => column,
    };
    base.replace('_', " ")
}

/// The command line as typed, for provenance (`ipmc simulate s.yaml --out run.csv`).
pub fn command_line() -> String {
    let mut args = std::env::args();
    let first = args.next().map(|a| {
        Path::new(&a)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or(a)
    });
    first
        .into_iter()
        .chain(args)
        .map(|a| {
            if a.is_empty() || a.contains(char::is_whitespace) {
                format!("'{a}'")
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The provenance of one CSV file: free notes (what the old `#` lines said) and named
/// fields (`scenario`, `solver`, `effects`, `summary`, ...).
#[derive(Debug, Clone, Default)]
pub struct Meta {
    /// Sentences about the file (what a column means, how it was made).
    pub notes: Vec<String>,
    /// Named values, in insertion order of their keys' first use.
    pub fields: Map<String, Value>,
}

impl Meta {
    /// Metadata with these notes.
    pub fn with_notes<S: AsRef<str>>(notes: &[S]) -> Self {
        Meta {
            notes: notes.iter().map(|n| n.as_ref().to_string()).collect(),
            fields: Map::new(),
        }
    }

    /// Sets a named field (replaces an earlier value of the same name).
    pub fn set(&mut self, key: &str, value: impl Into<Value>) -> &mut Self {
        self.fields.insert(key.to_string(), value.into());
        self
    }

    /// The sidecar's JSON for a CSV at `csv` with these columns; `rows` is `None` while
    /// the file is still being written.
    pub fn to_json(&self, csv: &Path, columns: &[String], rows: Option<usize>) -> Value {
        let cols: Vec<Value> = columns
            .iter()
            .map(|c| json!({"name": c, "unit": unit_of(c)}))
            .collect();
        let mut out = Map::new();
        out.insert(
            "file".into(),
            json!(csv.file_name().map(|n| n.to_string_lossy().into_owned())),
        );
        out.insert("ipmc_version".into(), json!(env!("CARGO_PKG_VERSION")));
        out.insert("command".into(), json!(command_line()));
        out.insert("notes".into(), json!(self.notes));
        for (k, v) in &self.fields {
            out.insert(k.clone(), v.clone());
        }
        out.insert("columns".into(), Value::Array(cols));
        out.insert("rows".into(), json!(rows));
        out.insert("complete".into(), json!(rows.is_some()));
        Value::Object(out)
    }

    /// Writes the sidecar of `csv` (see [`sidecar_path`]).
    pub fn write_sidecar(
        &self,
        csv: &Path,
        columns: &[String],
        rows: Option<usize>,
    ) -> std::io::Result<PathBuf> {
        let path = sidecar_path(csv);
        let mut text = serde_json::to_string_pretty(&self.to_json(csv, columns, rows))
            .map_err(std::io::Error::other)?;
        text.push('\n');
        std::fs::write(&path, text)?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_round_trip_with_exponent_where_shorter() {
        assert_eq!(fmt_f64(5.265981236333619e-18), "5.265981236333619e-18");
        assert_eq!(fmt_f64(0.25), "0.25");
        assert_eq!(fmt_f64(1.0), "1");
        assert_eq!(fmt_f64(-4.0), "-4");
        assert_eq!(fmt_f64(0.01), "0.01");
        assert_eq!(fmt_f64(0.001), "1e-3");
        assert_eq!(fmt_f64(0.0001), "1e-4");
        assert_eq!(fmt_f64(1e21), "1e21");
        assert_eq!(fmt_f64(123456.0), "123456");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
        // Every value reads back bit for bit, over many magnitudes.
        let mut x = 1.234_567_890_123_456_7e-300_f64;
        while x < 1e300 {
            for v in [x, -x, x * std::f64::consts::FRAC_1_SQRT_2] {
                let s = fmt_f64(v);
                assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
                assert!(s.len() <= format!("{v}").len() && s.len() <= format!("{v:e}").len());
            }
            x *= 13.7;
        }
    }

    #[test]
    fn sidecar_name_and_units() {
        assert_eq!(
            sidecar_path(Path::new("out/run.csv")),
            Path::new("out/run.meta.json")
        );
        assert_eq!(sidecar_path(Path::new("map")), Path::new("map.meta.json"));
        assert_eq!(unit_of("t_s"), Some("s"));
        assert_eq!(unit_of("speed_mps"), Some("m/s"));
        assert_eq!(unit_of("heading_rate_rad_s"), Some("rad/s"));
        assert_eq!(unit_of("current_a"), Some("A"));
        assert_eq!(unit_of("state"), None);
        assert_eq!(unit_of("_s"), None);
        assert_eq!(plain_name("heading_rad"), "heading");
        assert_eq!(plain_name("tip_y_m"), "tip y");
        assert_eq!(plain_name("mean_speed_mps"), "mean speed");
        assert_eq!(plain_name("state"), "state");
    }

    #[test]
    fn sidecar_json_has_provenance_columns_and_completion() {
        let mut m = Meta::with_notes(&["rendered record"]);
        m.set("scenario", "s.yaml");
        let cols = vec!["t_s".to_string(), "force_n".to_string()];
        let open = m.to_json(Path::new("d/run.csv"), &cols, None);
        assert_eq!(open["complete"], json!(false));
        assert_eq!(open["file"], json!("run.csv"));
        assert_eq!(open["scenario"], json!("s.yaml"));
        assert_eq!(open["columns"][1], json!({"name": "force_n", "unit": "N"}));
        let done = m.to_json(Path::new("d/run.csv"), &cols, Some(7));
        assert_eq!(done["rows"], json!(7));
        assert_eq!(done["complete"], json!(true));
    }
}
