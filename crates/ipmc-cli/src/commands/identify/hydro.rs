//! `ipmc identify hydro`: the fin's `C_D(theta)`, `C_L(theta)` polynomials (eq 4.17-4.18)
//! from a CFD or water-tunnel table, their valid angle range, and the tangential and
//! normal coefficients of eq 4.19 they give (seed ch 4.3.2).

use std::path::PathBuf;
use std::process::ExitCode;

use ipmc_model::identify::{identify_hydro, Estimate, HydroFit, HydroOptions, ScenarioSnippet};
use ipmc_model::HydroParams;

use super::common::{
    base_hydro, base_name, emit_fragment, estimate_table, located, print_warnings, read_columns,
    round_sig, HydroFragmentArgs,
};
use crate::svg::{Figure, Plot, Series, Style};

/// Options of `ipmc identify hydro`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "CSV columns: angle_rad (angle of attack, 0 to pi/2), cd, cl. The polynomials are in
ascending powers of the angle in radians; C_t = C_D cos - C_L sin (held at 0 or above) and
C_n = C_D sin + C_L cos (eq 4.19 with its printed signs resolved, see docs/model.md).

Examples:
  ipmc identify hydro examples/cfd-table.csv
  ipmc identify hydro examples/cfd-table.csv --auto-degree --out fin.yaml --svg coefficients.svg"
)]
pub struct Args {
    /// Coefficient table: CSV with columns angle_rad, cd, cl.
    pub table: PathBuf,
    /// Polynomial degree of both fits (the seed's eq 4.17-4.18 use 4).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 4,
        conflicts_with = "auto_degree"
    )]
    pub degree: usize,
    /// Choose each degree by BIC (up to 6) instead.
    #[arg(long)]
    pub auto_degree: bool,
    // --base and --out, shared with the other verb that writes model.hydro.
    #[command(flatten)]
    pub fragment: HydroFragmentArgs,
    /// Draw the table with the fits, and C_t, C_n.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
}

/// Runs `ipmc identify hydro`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let base = base_hydro(args.fragment.base.as_deref())?;
    let cols = read_columns(&args.table, &["angle_rad", "cd", "cl"], false)?;
    let (a, cd, cl) = (&cols.values[0], &cols.values[1], &cols.values[2]);
    let options = HydroOptions {
        degree: (!args.auto_degree).then_some(args.degree),
        max_degree: 6,
    };
    let fit = identify_hydro(a, cd, cl, &options).map_err(|e| located(&cols.table, e))?;
    println!(
        "ipmc identify hydro: {} ({} rows), valid for {} to {} rad",
        args.table.display(),
        a.len(),
        fit.angle_min_rad,
        fit.angle_max_rad
    );
    for (name, key, p) in [
        ("C_D (eq 4.17)", "cd_poly", &fit.cd),
        ("C_L (eq 4.18)", "cl_poly", &fit.cl),
    ] {
        println!(
            "\n{name}: degree {}, fit {:.2} %, ascending powers of the angle in rad",
            p.degree(),
            p.linear.fit_percent
        );
        let est: Vec<Estimate> = p
            .coefficients
            .iter()
            .zip(&p.std_errors)
            .enumerate()
            .map(|(k, (c, s))| Estimate::fitted(&format!("{key}[{k}]"), *c, *s))
            .collect();
        print!("{}", estimate_table(&est));
    }
    println!(
        "\ncoefficients of eq 4.19 (as the model uses them):\n  {:>9} {:>9} {:>9} {:>9} {:>9}",
        "angle_rad", "C_D", "C_L", "C_t", "C_n"
    );
    for c in fit.curves.iter().step_by(10) {
        println!(
            "  {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4}",
            c.angle_rad, c.cd, c.cl, c.ct, c.cn
        );
    }
    print_warnings(&fit.warnings);
    let h = fit.hydro_params(&base);
    let hydro = HydroParams {
        cd_poly: h.cd_poly.iter().map(|c| round_sig(*c, 6)).collect(),
        cl_poly: h.cl_poly.iter().map(|c| round_sig(*c, 6)).collect(),
        ..h
    };
    emit_fragment(
        &ScenarioSnippet::hydro(hydro),
        &[
            format!("ipmc identify hydro {}", args.table.display()),
            format!(
                "cd_poly, cl_poly, angle_max_rad identified (fit {:.2} % / {:.2} %);",
                fit.cd.linear.fit_percent, fit.cl.linear.fit_percent
            ),
            format!(
                "the other fields from {}.",
                base_name(args.fragment.base.as_deref(), "the seed's defaults")
            ),
        ],
        args.fragment.out.as_deref(),
        args.svg.as_deref(),
        || plot(&fit, a, cd, cl),
    )
}

fn plot(fit: &HydroFit, a: &[f64], cd: &[f64], cl: &[f64]) -> Figure {
    let g: Vec<f64> = fit.curves.iter().map(|c| c.angle_rad).collect();
    let col = |f: fn(&ipmc_model::identify::CoefficientPoint) -> f64| -> Vec<f64> {
        fit.curves.iter().map(f).collect()
    };
    Figure::new("hydro: fin force coefficients")
        .with(
            Plot::new(
                "C_D and C_L (eq 4.17-4.18)",
                "angle of attack (rad)",
                "coefficient",
            )
            .with(Series::from_xy("C_D table", a, cd, Style::Markers))
            .with(Series::from_xy(
                &format!("C_D fit, fit {:.1} %", fit.cd.linear.fit_percent),
                &g,
                &col(|c| c.cd),
                Style::Line,
            ))
            .with(Series::from_xy("C_L table", a, cl, Style::Markers))
            .with(Series::from_xy(
                &format!("C_L fit, fit {:.1} %", fit.cl.linear.fit_percent),
                &g,
                &col(|c| c.cl),
                Style::Line,
            )),
        )
        .with(
            Plot::new(
                "tangential and normal coefficients (eq 4.19)",
                "angle of attack (rad)",
                "coefficient",
            )
            .with(Series::from_xy("C_t", &g, &col(|c| c.ct), Style::Line))
            .with(Series::from_xy("C_n", &g, &col(|c| c.cn), Style::Line)),
        )
}
