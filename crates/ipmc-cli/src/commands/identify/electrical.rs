//! `ipmc identify electrical`: R1, R2, C and tau_Q of the RC model (eq 2.1-2.2) from a
//! voltage record and the strip's terminal current (seed ch 3.2 with the chirp of
//! eq 3.22, ch 4.3.4 with a step; Tables 3.4 and 4.3).

use std::path::PathBuf;
use std::process::ExitCode;

use ipmc_model::identify::{
    identify_electrical, ElectricalFit, ElectricalOptions, ScenarioSnippet,
};
use ipmc_model::ElectricalParams;

use super::common::{
    base_name, emit_fragment, estimate_table, load_model_block, located, points, print_warnings,
    read_columns, rounded_electrical,
};
use crate::svg::{Figure, Plot, Series};

/// Options of `ipmc identify electrical`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "CSV columns: t_s, voltage_v, current_a (more columns are ignored; `#` lines are
comments). The record must start from rest: 0 V at the first sample, or the instant a step is
applied. Any rich input works: a step (with some samples at 0 V before it), a chirp, a
random binary sequence; the sampling may be irregular.

Examples:
  ipmc identify electrical examples/chirp.csv
  ipmc identify electrical examples/step4v.csv --out strip.yaml --svg current.svg
  ipmc identify electrical examples/step4v.csv --no-offset     # the record starts at the step"
)]
pub struct Args {
    /// Bench data: CSV with columns t_s, voltage_v, current_a.
    pub data: PathBuf,
    /// Write the scenario fragment (model.electrical) to this file.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Draw voltage, measured and fitted current, and the residual.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
    /// Do not fit an offset of the current sensor (needed when the voltage never changes).
    #[arg(long)]
    pub no_offset: bool,
    /// Take the moment constants (k_u_nm_per_c, tau_u_s, tau_u2_s) of the fragment from the
    /// model.electrical block of this YAML file (a fragment or a scenario); default Table 4.3.
    #[arg(long, value_name = "PATH")]
    pub base: Option<PathBuf>,
}

/// Runs `ipmc identify electrical`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let base = match &args.base {
        Some(p) => load_model_block(p)?.electrical.ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no model.electrical block\n   = hint: give a file written by `ipmc identify ... --out` or a scenario with model.electrical",
                p.display()
            )
        })?,
        None => ElectricalParams::table_4_3(),
    };
    let cols = read_columns(&args.data, &["t_s", "voltage_v", "current_a"], true)?;
    let (t, v, i) = (&cols.values[0], &cols.values[1], &cols.values[2]);
    let options = ElectricalOptions {
        fit_offset: !args.no_offset,
    };
    let fit = identify_electrical(t, v, i, &options).map_err(|e| located(&cols.table, e))?;
    println!(
        "ipmc identify electrical: {} ({} samples, {:.4} to {:.4} s)",
        args.data.display(),
        t.len(),
        t[0],
        t[t.len() - 1]
    );
    print_report(&fit);
    let params = rounded_electrical(&fit.params(&base));
    let base_name = base_name(args.base.as_deref(), "Table 4.3 defaults");
    emit_fragment(
        &ScenarioSnippet::electrical(params),
        &[
            format!("ipmc identify electrical {}", args.data.display()),
            format!("r2_ohm, capacitance_f, tau_q_s identified (fit {:.2} %);", fit.fit_percent),
            format!("k_u_nm_per_c, tau_u_s, tau_u2_s from {base_name}: run `ipmc identify moment` for them."),
        ],
        args.out.as_deref(),
        args.svg.as_deref(),
        || plot(&fit, t, v, i),
    )
}

/// Prints the constants, the fit quality and the warnings.
pub fn print_report(fit: &ElectricalFit) {
    println!(
        "RC model of eq 2.1-2.2, output-error fit ({} iterations, {:?})\n",
        fit.report.iterations, fit.report.termination
    );
    print!("{}", estimate_table(&fit.estimates()));
    println!(
        "\nfit: {:.2} % (NRMSE of the current), rms residual {:.3e} A",
        fit.fit_percent, fit.rms_residual_a
    );
    print_warnings(&fit.warnings);
}

/// Voltage, current (measured and fitted) and residual against time.
pub fn plot(fit: &ElectricalFit, t: &[f64], v: &[f64], i: &[f64]) -> Figure {
    let resid: Vec<f64> = i
        .iter()
        .zip(&fit.fitted_current_a)
        .map(|(a, b)| a - b)
        .collect();
    Figure::new(&format!(
        "electrical: R1 = {:.4} ohm, R2 = {:.4} ohm, C = {:.4e} F, fit {:.1} %",
        fit.r1_ohm.value, fit.r2_ohm.value, fit.capacitance_f.value, fit.fit_percent
    ))
    .with(
        Plot::new("applied voltage", "time (s)", "voltage (V)")
            .with(Series::line("voltage_v", points(t, v))),
    )
    .with(
        Plot::new("terminal current (eq 2.2)", "time (s)", "current (A)")
            .with(Series::line("measured", points(t, i)))
            .with(Series::dashed("fitted", points(t, &fit.fitted_current_a))),
    )
    .with(
        Plot::new("residual", "time (s)", "current (A)")
            .with(Series::line("measured - fitted", points(t, &resid))),
    )
}
