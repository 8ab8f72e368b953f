//! Shared pieces of the `ipmc identify` subcommands: reading the CSV columns, turning a
//! library error into one that names the file and line, the table of estimates, and the
//! YAML fragment in the scenario's shape.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use ipmc_model::identify::{Estimate, IdentifyError, ModelSnippet, ScenarioSnippet, MIN_SAMPLES};
use ipmc_model::{ElectricalParams, HydroParams};

use crate::svg::Figure;
use crate::table::{read_table, Table};
use crate::yaml::load_yaml;

/// A CSV read for an experiment, with its columns in the order asked for.
pub struct Columns {
    /// The table (for line numbers).
    pub table: Table,
    /// The requested columns, complete and finite.
    pub values: Vec<Vec<f64>>,
}

/// Reads `path` and extracts `names` as complete columns. With `time` the first column
/// is a time axis (strictly increasing, at least [`MIN_SAMPLES`] samples). Every error
/// names the file, the line and the column.
///
/// Rows where some of `names` are empty are left out (with a note), so a record of
/// instruments sampled at different rates, as `ipmc simulate --measure force --measure
/// current` writes it, is read as the rows where the needed instruments all sampled.
pub fn read_columns(path: &Path, names: &[&str], time: bool) -> anyhow::Result<Columns> {
    let full = read_table(path)?;
    full.require(names)?;
    let (table, dropped) = full.rows_with(names)?;
    let table = if table.is_empty() {
        // Nothing has every column: report the first gap as it is.
        full
    } else {
        if dropped > 0 {
            eprintln!(
                "note: {}: using the {} of {} rows where {} all have a value",
                path.display(),
                table.len(),
                table.len() + dropped,
                names.join(", ")
            );
        }
        table
    };
    let mut values = Vec::with_capacity(names.len());
    for (k, name) in names.iter().enumerate() {
        if k == 0 && time {
            values.push(table.time_column(name, MIN_SAMPLES)?);
        } else {
            values.push(table.complete_column(name)?);
        }
    }
    Ok(Columns { table, values })
}

/// An identification error placed in the file: `file:line: column `c`: problem` with the
/// fix as a hint.
pub fn located(table: &Table, err: IdentifyError) -> anyhow::Error {
    match &err {
        IdentifyError::Data {
            column,
            index,
            problem,
            fix,
        } => {
            let mut place = table.source_name().to_string();
            if let Some(i) = index {
                let _ = write!(place, ":{}", table.line_of_row(*i));
            }
            let col = column
                .as_ref()
                .map(|c| format!("column `{c}`: "))
                .unwrap_or_default();
            anyhow::anyhow!("{place}: {col}{problem}\n   = hint: {fix}")
        }
        _ => anyhow::anyhow!("{}: {err}", table.source_name()),
    }
}

/// Rounds to `digits` significant digits, for readable YAML (far below any standard error).
pub fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    if p > 300 {
        return x;
    }
    let f = 10f64.powi(p);
    (x * f).round() / f
}

/// Electrical constants to six significant digits, for a fragment.
pub fn rounded_electrical(p: &ElectricalParams) -> ElectricalParams {
    ElectricalParams {
        r2_ohm: round_sig(p.r2_ohm, 6),
        capacitance_f: round_sig(p.capacitance_f, 6),
        tau_q_s: round_sig(p.tau_q_s, 6),
        k_u_nm_per_c: round_sig(p.k_u_nm_per_c, 6),
        tau_u_s: round_sig(p.tau_u_s, 6),
        tau_u2_s: round_sig(p.tau_u2_s, 6),
    }
}

/// The estimates as an aligned table: name, value, standard error, relative error, source.
pub fn estimate_table(estimates: &[Estimate]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  {:<18} {:>14} {:>12} {:>9}   source",
        "constant", "value", "std. error", "rel."
    );
    for e in estimates {
        let rel = e.relative_error_percent();
        let rel = if e.std_error.is_nan() {
            "at bound".to_string()
        } else if rel.is_finite() && rel > 9999.0 {
            ">9999 %".to_string()
        } else if rel.is_finite() {
            format!("{rel:.2} %")
        } else {
            "-".to_string()
        };
        let se = if e.std_error.is_nan() {
            "-".to_string()
        } else {
            format!("{:.4e}", e.std_error)
        };
        let _ = writeln!(
            s,
            "  {:<18} {:>14} {:>12} {:>9}   {}",
            e.name,
            format!("{:.6e}", e.value),
            se,
            rel,
            e.source
        );
    }
    s
}

/// The fragment as YAML with `comments` as `#` lines on top.
fn snippet_yaml(snippet: &ScenarioSnippet, comments: &[String]) -> anyhow::Result<String> {
    let body = serde_yaml::to_string(snippet).context("cannot serialize the parameters")?;
    let mut out = String::new();
    for c in comments {
        let _ = writeln!(out, "# {c}");
    }
    out.push_str(&body);
    Ok(out)
}

/// Prints the fragment and writes it to `out` when given.
fn emit_snippet(yaml: &str, out: Option<&Path>) -> anyhow::Result<()> {
    println!(
        "\nScenario fragment (paste into a scenario, or pass back with --electrical/--base):\n"
    );
    print!("{yaml}");
    if let Some(path) = out {
        std::fs::write(path, yaml).with_context(|| format!("cannot write `{}`", path.display()))?;
        println!("\nwrote {}", path.display());
    }
    Ok(())
}

/// The `model:` block of a YAML file (a fragment written by `--out`, or a whole scenario).
pub fn load_model_block(path: &Path) -> anyhow::Result<ModelSnippet> {
    let s: ScenarioSnippet = load_yaml(path)?;
    Ok(s.model)
}

/// The end of every identify verb: prints the fragment with `comments` on top (and writes
/// it to `out` when given), then draws `figure` to `svg` when asked.
pub fn emit_fragment(
    snippet: &ScenarioSnippet,
    comments: &[String],
    out: Option<&Path>,
    svg: Option<&Path>,
    figure: impl FnOnce() -> Figure,
) -> anyhow::Result<ExitCode> {
    let yaml = snippet_yaml(snippet, comments)?;
    emit_snippet(&yaml, out)?;
    if let Some(path) = svg {
        figure().save(path)?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// What a `--base` file stands for in the fragment's comments: its path, or `default`.
pub fn base_name(base: Option<&Path>, default: &str) -> String {
    base.map(|p| p.display().to_string())
        .unwrap_or_else(|| default.into())
}

/// The `--base` and `--out` options of the verbs that write a `model.hydro` fragment
/// (`identify drag`, `identify hydro`).
#[derive(Debug, clap::Args)]
pub struct HydroFragmentArgs {
    /// Take the other hydro fields of the fragment from the model.hydro block of this
    /// YAML file (a fragment or a scenario); default the seed's.
    #[arg(long, value_name = "PATH")]
    pub base: Option<PathBuf>,
    /// Write the scenario fragment (model.hydro) to this file.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
}

/// The `model.hydro` block of `--base` (missing fields the seed's), or the seed's.
pub fn base_hydro(base: Option<&Path>) -> anyhow::Result<HydroParams> {
    Ok(match base {
        Some(p) => load_model_block(p)?.hydro.unwrap_or_default(),
        None => HydroParams::default(),
    })
}

/// Prints warnings, one per line.
pub fn print_warnings(warnings: &[String]) {
    if warnings.is_empty() {
        return;
    }
    println!("\nwarnings:");
    for w in warnings {
        println!("  - {w}");
    }
}

/// `(t, y)` points for a plot.
pub fn points(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_model::params::{ElectricalParams, HydroParams};

    #[test]
    fn rounding_keeps_significant_digits() {
        assert_eq!(round_sig(0.015562345, 4), 0.01556);
        assert_eq!(round_sig(145.0049, 6), 145.005);
        assert_eq!(round_sig(-3.30123e-4, 3), -3.3e-4);
        assert_eq!(round_sig(0.0, 3), 0.0);
    }

    #[test]
    fn the_fragment_reads_back_into_the_scenario_structs() {
        let snippet = ScenarioSnippet {
            model: ModelSnippet {
                electrical: Some(ElectricalParams::table_3_2_3_4()),
                hydro: Some(HydroParams::default()),
            },
        };
        let yaml = snippet_yaml(&snippet, &["from a test".into()]).unwrap();
        assert!(
            yaml.starts_with("# from a test\nmodel:\n  electrical:\n    r2_ohm: 78.0\n"),
            "{yaml}"
        );
        // The fragment must parse as the `model:` block of a scenario (the real
        // `ModelConfig`, whose parameter structs deny unknown fields).
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Top {
            model: ipmc_model::ModelConfig,
        }
        let back: Top = serde_yaml::from_str(&yaml).unwrap();
        assert_eq!(back.model.electrical, ElectricalParams::table_3_2_3_4());
        assert_eq!(back.model.hydro, HydroParams::default());
    }
}
