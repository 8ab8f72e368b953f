//! `ipmc simulate --measure`: the rendered record of a run, written as the CSV that
//! `ipmc diagnose --real` reads (`t_s` and the instruments' channels, empty cells where an
//! instrument did not sample).

use std::path::{Path, PathBuf};

use anyhow::Context;
use ipmc_diagnose::measure::{render, MeasureSpec, Trajectory};
use ipmc_model::{Sample, VoltageSource};

use crate::scenario::Scenario;
use crate::table::TableWriter;

/// Parses every `--measure` spec, naming the bad one.
pub fn parse_measure_specs(specs: &[String]) -> anyhow::Result<Vec<MeasureSpec>> {
    specs
        .iter()
        .map(|s| {
            s.parse::<MeasureSpec>()
                .map_err(|e| anyhow::anyhow!("--measure {s}: {e}"))
        })
        .collect()
}

/// The default place of the rendered record: beside `--out`, else in the current directory.
pub fn measured_path(measure_out: Option<&Path>, out: Option<&Path>) -> PathBuf {
    match (measure_out, out) {
        (Some(p), _) => p.to_path_buf(),
        (None, Some(o)) => {
            let stem = o
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "run".into());
            o.with_file_name(format!("{stem}.measured.csv"))
        }
        (None, None) => PathBuf::from("measured.csv"),
    }
}

/// Renders `specs` from the run's `samples` and writes the record.
pub fn write_measured(
    specs: &[MeasureSpec],
    measure_out: Option<&Path>,
    out: Option<&Path>,
    sc: &Scenario,
    samples: &[Sample],
) -> anyhow::Result<PathBuf> {
    let frequency_hz = match &sc.file.segments {
        Some(s) => s.frequency_hz(),
        None => sc.file.input.frequency_hz(),
    }
    .unwrap_or(2.0);
    let traj = Trajectory::from_samples(samples, sc.model.fin.length_m, frequency_hz)
        .context("rendering the measurements")?;
    let duration = samples.last().map(|s| s.t_s).unwrap_or(0.0);
    let data = render(&traj, specs, duration).context("rendering the measurements")?;
    let path = measured_path(measure_out, out);
    let (names, rows) = data.table();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut comments = vec![
        format!("ipmc simulate --measure: rendered record of {}", sc.name()),
        format!("scenario: {}", sc.source),
    ];
    comments.extend(specs.iter().map(|s| format!("instrument {s}")));
    let comment_refs: Vec<&str> = comments.iter().map(String::as_str).collect();
    let mut w = TableWriter::create_with_comments(&path, &comment_refs, &refs)
        .with_context(|| format!("creating {}", path.display()))?;
    for r in &rows {
        w.write_optional_row(r)?;
    }
    let n = w.finish()?;
    println!(
        "  measured  {} ({} rows: {})",
        path.display(),
        n,
        names[1..].join(", ")
    );
    Ok(path)
}
