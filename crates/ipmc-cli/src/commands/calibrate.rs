//! `ipmc calibrate`: the base parameters a real vehicle always differs in (the catalog's
//! parameter mismatches: moment gain `K_u` of eq 2.6, fin drag eq 4.17-4.19, head drag
//! eq 4.20, relaxation time `tau_u2` of eq 2.5, stiffness `EI` of eq 3.14), fitted jointly
//! on a baseline record (`ipmc_diagnose::calibrate`), printed as a table and written into a
//! copy of the scenario.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use ipmc_diagnose::{
    calibrate, merge_effects, parameter_mismatches, CalibrateOptions, Calibration, DiagnoseOptions,
    Progress as DiagnoseProgress,
};

use super::diagnose::{load, summary};
use crate::progress::Progress;

/// Options of `ipmc calibrate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc simulate run.yaml --measure camera:fps=3,noise_mm=0.5 --measure-out baseline.csv
  ipmc calibrate --scenario run.yaml --real baseline.csv --out run.calibrated.yaml
  ipmc calibrate --scenario run.yaml --real baseline.csv --only moment_gain,head_drag_scale
  ipmc diagnose --scenario run.yaml --baseline baseline.csv --real today.csv

The scenario written keeps your YAML and adds (or merges into) its `effects:` list the
calibrated factors; a factor the scenario already has is multiplied. Parameters the record
cannot tell apart are listed as `not separable` with the one they trade off against, and
left unchanged. Method: docs/diagnose.md (Calibration).")]
pub struct Args {
    /// Scenario YAML of the experiment.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Baseline record (CSV with `t_s` and measured channels, as for `ipmc diagnose`).
    #[arg(long, value_name = "FILE")]
    pub real: PathBuf,
    /// Where the calibrated scenario goes (default: `<scenario>.calibrated.yaml`).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Fit only these parameter mismatches (comma separated).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub only: Vec<String>,
    /// Override a scenario field, e.g. `--set model.elements=3` (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub sets: Vec<String>,
    /// Largest clock offset between the record and the drive searched, s.
    #[arg(long, default_value_t = 2.0, value_name = "S")]
    pub max_offset: f64,
    /// Alternating time blocks (even ones fit, odd ones check).
    #[arg(long, default_value_t = 6, value_name = "N")]
    pub blocks: usize,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub jobs: usize,
    /// Write the calibration as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// A progress bar fed by the calibration's worker threads.
pub struct Bar {
    pub bar: Progress,
    pub done: AtomicUsize,
}

impl DiagnoseProgress for Bar {
    fn stage(&self, name: &str, _steps: usize) {
        self.bar.set_message(name.to_string());
    }

    fn step(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
        self.bar.inc(1);
    }
}

/// The parameter mismatches named by `--only`.
pub fn kinds(names: &[String]) -> anyhow::Result<Vec<ipmc_model::effects::EffectKind>> {
    let all = parameter_mismatches();
    let list = || {
        all.iter()
            .map(|k| format!("`{}`", k.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let kinds = load::candidates(names)?;
    for k in &kinds {
        if !all.contains(k) {
            anyhow::bail!(
                "--only: `{}` is an effect, not a base parameter; calibration fits {}",
                k.name(),
                list()
            );
        }
    }
    Ok(kinds)
}

/// Runs the calibration of `exp` on the record at `real` with a progress bar.
pub fn run_calibration(
    exp: &ipmc_diagnose::Experiment,
    real: &Path,
    options: &DiagnoseOptions,
    calib: &CalibrateOptions,
) -> anyhow::Result<Calibration> {
    let data = load::record(real)?;
    let n = calib.kinds.len().max(parameter_mismatches().len()) as u64;
    let bar = Bar {
        bar: Progress::new(8 * n * (n + 1) + 4, "calibrating (simulations)"),
        done: AtomicUsize::new(0),
    };
    let result = calibrate(exp, &data, options, calib, &bar);
    bar.bar.finish();
    result.with_context(|| format!("calibrating against the baseline {}", real.display()))
}

/// The calibration as a text table.
pub fn table(c: &Calibration, data_name: &str) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "calibration of {} on {data_name}", c.scenario);
    let _ = writeln!(
        s,
        "  {:<20} {:>9} {:>9}  {:<15} note",
        "parameter", "value", "std err", "status"
    );
    for p in &c.parameters {
        let _ = writeln!(
            s,
            "  {:<20} {:>9} {:>9}  {:<15} {}",
            p.effect,
            summary::sig4(p.value),
            summary::sig4(p.std_error),
            p.status.label(),
            p.note
        );
    }
    if c.fitted_names.len() > 1 {
        let _ = writeln!(s, "  correlations of the fitted parameters:");
        for (i, n) in c.fitted_names.iter().enumerate() {
            let row: Vec<String> = c.correlation[i]
                .iter()
                .map(|v| format!("{v:>6.2}"))
                .collect();
            let _ = writeln!(s, "    {:<28} {}", n, row.join(" "));
        }
    }
    let _ = writeln!(
        s,
        "  condition {:.1}; clock offset {:.3} +- {:.3} s; held-out gap {:.2} -> {:.2} x noise ({})",
        c.condition_number,
        c.offset_s,
        c.offset_std_s,
        c.gap_before,
        c.gap_after,
        if c.within_noise {
            "within the noise"
        } else {
            "still above the noise"
        }
    );
    for n in &c.notes {
        let _ = writeln!(s, "  note: {n}");
    }
    s
}

/// `text` (a scenario YAML) with its top-level `effects:` block replaced by `block` (or
/// `block` appended when there is none); the rest of the user's file is kept as written.
pub fn replace_effects_block(text: &str, block: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.starts_with("effects:") || l.starts_with("effects :"));
    let mut out = String::new();
    match start {
        None => {
            out.push_str(text);
            if !text.ends_with('\n') && !text.is_empty() {
                out.push('\n');
            }
            out.push_str(block);
        }
        Some(i) => {
            let mut j = i + 1;
            while j < lines.len() {
                let l = lines[j];
                if l.is_empty() || l.starts_with(' ') || l.starts_with('-') || l.starts_with('\t') {
                    j += 1;
                } else {
                    break;
                }
            }
            for l in &lines[..i] {
                out.push_str(l);
                out.push('\n');
            }
            out.push_str(block);
            for l in &lines[j..] {
                out.push_str(l);
                out.push('\n');
            }
        }
    }
    out
}

/// Runs `ipmc calibrate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = DiagnoseOptions {
        max_offset_s: args.max_offset,
        blocks: args.blocks,
        threads: args.jobs,
        ..DiagnoseOptions::default()
    };
    options
        .validate()
        .map_err(|e| anyhow::anyhow!("an option: {e}"))?;
    let calib = CalibrateOptions {
        kinds: kinds(&args.only)?,
        ..CalibrateOptions::default()
    };
    let (_sc, exp) = load::experiment(&args.scenario, &args.sets)?;
    let c = run_calibration(&exp, &args.real, &options, &calib)?;
    print!("{}", table(&c, &args.real.display().to_string()));
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .scenario
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "scenario".into());
        args.scenario
            .with_file_name(format!("{stem}.calibrated.yaml"))
    });
    let text = std::fs::read_to_string(&args.scenario)
        .with_context(|| format!("reading {}", args.scenario.display()))?;
    let merged = merge_effects(&exp.effects, &c.effects);
    let block = format!(
        "# calibrated by `ipmc calibrate` on {} (held-out gap {:.2} -> {:.2} x noise)\n{}",
        args.real.display(),
        c.gap_before,
        c.gap_after,
        summary::yaml_snippet(&merged)
    );
    std::fs::write(&out, replace_effects_block(&text, &block))
        .with_context(|| format!("writing {}", out.display()))?;
    let mut wrote = vec![out.display().to_string()];
    if let Some(p) = &args.json {
        std::fs::write(p, serde_json::to_string_pretty(&c)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
        wrote.push(p.display().to_string());
    }
    if !args.sets.is_empty() {
        println!("  note: the --set overrides were used for the fit but are not written");
    }
    println!("  wrote     {}", wrote.join(", "));
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::replace_effects_block;

    #[test]
    fn an_existing_effects_block_is_replaced_and_the_rest_kept() {
        let text = "# my tank\nmodel:\n  elements: 3\neffects:\n- kind: moment_gain\n  factor: 0.5\ninput:\n  amplitude_v: 4\n";
        let out = replace_effects_block(text, "effects:\n- kind: moment_gain\n  factor: 0.6\n");
        assert_eq!(
            out,
            "# my tank\nmodel:\n  elements: 3\neffects:\n- kind: moment_gain\n  factor: 0.6\ninput:\n  amplitude_v: 4\n"
        );
    }

    #[test]
    fn a_scenario_without_effects_gets_the_block_appended() {
        let out = replace_effects_block("model:\n  elements: 3", "effects:\n- kind: x\n");
        assert_eq!(out, "model:\n  elements: 3\neffects:\n- kind: x\n");
    }
}
