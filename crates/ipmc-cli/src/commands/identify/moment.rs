//! `ipmc identify moment`: K_u, tau_u and tau_u2 of the charge-to-moment models (eq 2.3
//! and 2.5) from the blocking force at the tip (eq 3.21; seed ch 3.2 and 4.3.4, Tables 3.2
//! and 4.3), with the evidence for or against relaxation.

use std::path::PathBuf;
use std::process::ExitCode;

use ipmc_model::identify::{
    identify_electrical, identify_moment, ElectricalOptions, MomentFit, MomentModel, MomentOptions,
    ScenarioSnippet,
};
use ipmc_model::ElectricalParams;

use super::common::{
    emit_fragment, estimate_table, load_model_block, located, points, print_warnings, read_columns,
    rounded_electrical,
};
use crate::svg::{Figure, Plot, Series};
use crate::table::read_table;

/// Which moment model to report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Choose by the evidence (F-test, BIC, tau_u2 significance).
    Auto,
    /// Eq 2.3: no relaxation (tau_u2 = 0).
    FirstOrder,
    /// Eq 2.5: with back-relaxation.
    Relaxation,
}

/// Named electrical presets of the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// Table 4.3 (the vehicle's strip).
    #[value(name = "table-4-3")]
    Table43,
    /// Tables 3.2 and 3.4 (the 4.5 cm bench strip of ch 3).
    #[value(name = "table-3-4")]
    Table34,
}

/// Options of `ipmc identify moment`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "CSV columns: t_s, voltage_v, force_n (the blocking force at the tip, Fig. 3.5), and
optionally current_a. The RC constants for the charge come from --electrical, or --preset, or
else from the current_a column, which is then identified first. The force becomes a moment by
eq 3.21, u = 2 L f / 3. Both models are fitted and compared; --model imposes one.

Examples:
  ipmc identify moment examples/step4v.csv --length-m 0.045 --electrical strip.yaml
  ipmc identify moment examples/step4v.csv --length-m 0.045 --out strip.yaml --svg force.svg   # file has current_a
  ipmc identify moment examples/step4v.csv --length-m 0.045 --preset table-3-4 --model first-order"
)]
pub struct Args {
    /// Bench data: CSV with columns t_s, voltage_v, force_n [, current_a].
    pub data: PathBuf,
    /// Free length L of the strip from the clamp to the force transducer, metre (eq 3.21).
    #[arg(long, value_name = "METRE", allow_negative_numbers = true)]
    pub length_m: f64,
    /// RC constants: the model.electrical block of this YAML file (from `ipmc identify
    /// electrical --out`, or a scenario). Its other fields are the base of the fragment.
    #[arg(long, value_name = "PATH", conflicts_with = "preset")]
    pub electrical: Option<PathBuf>,
    /// RC constants from a table of the seed instead of a file.
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
    /// The moment model to report.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: ModelArg,
    /// Do not fit an offset of the force transducer.
    #[arg(long)]
    pub no_offset: bool,
    /// Write the scenario fragment (a complete model.electrical block) to this file.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Draw voltage, measured and fitted force for both models, and the residual.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
}

/// Runs `ipmc identify moment`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.length_m.is_finite() && args.length_m > 0.0) {
        anyhow::bail!(
            "--length-m {}: the strip length must be a positive number of metres (0.045 for Table 3.1, 0.043 for Table 4.2)",
            args.length_m
        );
    }
    let cols = read_columns(&args.data, &["t_s", "voltage_v", "force_n"], true)?;
    let (t, v, f) = (&cols.values[0], &cols.values[1], &cols.values[2]);
    println!(
        "ipmc identify moment: {} ({} samples, {:.4} to {:.4} s), L = {} m",
        args.data.display(),
        t.len(),
        t[0],
        t[t.len() - 1],
        args.length_m
    );
    let (electrical, source) = match (&args.electrical, args.preset) {
        (Some(p), _) => {
            let block = load_model_block(p)?.electrical.ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no model.electrical block\n   = hint: give a file written by `ipmc identify electrical --out`, or a scenario with model.electrical",
                    p.display()
                )
            })?;
            (block, p.display().to_string())
        }
        (None, Some(PresetArg::Table43)) => (ElectricalParams::table_4_3(), "Table 4.3".into()),
        (None, Some(PresetArg::Table34)) => (ElectricalParams::table_3_2_3_4(), "Table 3.4".into()),
        (None, None) => {
            let table = read_table(&args.data)?;
            if !table.has_column("current_a") {
                anyhow::bail!(
                    "{}: the charge needs the RC constants, but there is no --electrical, no --preset and no current_a column\n   = hint: run `ipmc identify electrical DATA.csv --out strip.yaml` and pass --electrical strip.yaml, or add the measured current as current_a",
                    args.data.display()
                );
            }
            let current = read_columns(&args.data, &["t_s", "voltage_v", "current_a"], true)?;
            let (ti, vi, i) = (&current.values[0], &current.values[1], &current.values[2]);
            println!("\nRC constants from the current_a column:");
            let el = identify_electrical(ti, vi, i, &ElectricalOptions::default())
                .map_err(|e| located(&current.table, e))?;
            super::electrical::print_report(&el);
            (
                el.params(&ElectricalParams::table_4_3()),
                format!("current_a of {}", args.data.display()),
            )
        }
    };
    let options = MomentOptions {
        length_m: args.length_m,
        fit_offset: !args.no_offset,
        model: match args.model {
            ModelArg::Auto => None,
            ModelArg::FirstOrder => Some(MomentModel::FirstOrder),
            ModelArg::Relaxation => Some(MomentModel::Relaxation),
        },
    };
    let fit =
        identify_moment(t, v, f, &electrical, &options).map_err(|e| located(&cols.table, e))?;
    println!(
        "\nRC constants ({source}): r2_ohm = {}, capacitance_f = {}, tau_q_s = {}",
        electrical.r2_ohm, electrical.capacitance_f, electrical.tau_q_s
    );
    for m in [Some(&fit.first_order), fit.relaxation.as_ref().ok()]
        .into_iter()
        .flatten()
    {
        println!(
            "\n{} ({} iterations): fit {:.2} %, peak / steady moment under a step {:.2}",
            m.model.label(),
            m.report.iterations,
            m.fit_percent,
            m.step_overshoot_ratio
        );
        print!("{}", estimate_table(&m.estimates()));
    }
    if let Err(why) = &fit.relaxation {
        println!("\nrelaxation (eq 2.5): {why}");
    }
    println!("\nmodel choice:");
    for r in &fit.evidence.reasons {
        println!("  - {r}");
    }
    print_warnings(&fit.warnings);
    let params = rounded_electrical(&fit.params());
    emit_fragment(
        &ScenarioSnippet::electrical(params),
        &[
            format!(
                "ipmc identify moment {} --length-m {}",
                args.data.display(),
                args.length_m
            ),
            format!(
                "k_u_nm_per_c, tau_u_s, tau_u2_s identified with the {} (fit {:.2} %);",
                fit.evidence.chosen.label(),
                fit.chosen().fit_percent
            ),
            format!("r2_ohm, capacitance_f, tau_q_s from {source}."),
        ],
        args.out.as_deref(),
        args.svg.as_deref(),
        || plot(&fit, t, v, f),
    )
}

/// Voltage, blocking force (measured and both fits) and the chosen model's residual.
fn plot(fit: &MomentFit, t: &[f64], v: &[f64], f: &[f64]) -> Figure {
    let chosen = fit.chosen();
    let resid: Vec<f64> = f
        .iter()
        .zip(&chosen.fitted_force_n)
        .map(|(a, b)| a - b)
        .collect();
    let mut force = Plot::new(
        "blocking force at the tip (eq 3.21)",
        "time (s)",
        "force (N)",
    )
    .with(Series::line("measured", points(t, f)))
    .with(Series::dashed(
        &format!("eq 2.3, fit {:.1} %", fit.first_order.fit_percent),
        points(t, &fit.first_order.fitted_force_n),
    ));
    if let Ok(r) = &fit.relaxation {
        force.push(Series::dashed(
            &format!("eq 2.5, fit {:.1} %", r.fit_percent),
            points(t, &r.fitted_force_n),
        ));
    }
    Figure::new(&format!(
        "moment: {} chosen, K_u = {:.4e} N m/C, tau_u = {:.4} s",
        chosen.model.label(),
        chosen.k_u_nm_per_c.value,
        chosen.tau_u_s.value
    ))
    .with(
        Plot::new("applied voltage", "time (s)", "voltage (V)")
            .with(Series::line("voltage_v", points(t, v))),
    )
    .with(force)
    .with(
        Plot::new("residual of the chosen model", "time (s)", "force (N)")
            .with(Series::line("measured - fitted", points(t, &resid))),
    )
}
