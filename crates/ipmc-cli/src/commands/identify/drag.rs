//! `ipmc identify drag`: the head drag coefficient per speed (eq 4.14) and the polynomial
//! `C_dh(V)` of eq 4.20 from a towing rig like Fig. 4.14 (seed ch 4.3.3).

use std::path::PathBuf;
use std::process::ExitCode;

use ipmc_model::identify::{identify_drag, DragFit, DragOptions, Estimate, ScenarioSnippet};
use ipmc_model::HydroParams;

use super::common::{
    base_hydro, base_name, emit_fragment, estimate_table, located, points, print_warnings,
    read_columns, round_sig, HydroFragmentArgs,
};
use crate::svg::{Figure, Plot, Series, Style};

/// Options of `ipmc identify drag`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "CSV columns: speed_mps, force_n, one row per reading (several rows at one speed give
the spread of C_dh, the error bars of Fig. 4.16). C_dh = 2 F / (rho V|V| S) by eq 4.14; the
polynomial of eq 4.20 is fitted to the forces, in ascending powers of the speed.

Examples:
  ipmc identify drag examples/towing.csv --area-m2 2.571e-3
  ipmc identify drag examples/towing.csv --area-m2 2.571e-3 --degree 4 --out head.yaml --svg drag.svg"
)]
pub struct Args {
    /// Towing data: CSV with columns speed_mps, force_n.
    pub data: PathBuf,
    /// Wetted surface area S of the head, m^2 (2.571e-3 for Table 4.1).
    #[arg(long, value_name = "M2", allow_negative_numbers = true)]
    pub area_m2: f64,
    /// Polynomial degree of C_dh(V); default: chosen by BIC up to 4.
    #[arg(long, value_name = "N")]
    pub degree: Option<usize>,
    /// Water density, kg/m^3; default: the base file's, else 1000.
    #[arg(long, value_name = "KG_M3")]
    pub density_kg_m3: Option<f64>,
    // --base and --out, shared with the other verb that writes model.hydro.
    #[command(flatten)]
    pub fragment: HydroFragmentArgs,
    /// Draw C_dh per speed with the fitted polynomial, and the forces.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
}

/// Runs `ipmc identify drag`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let base = base_hydro(args.fragment.base.as_deref())?;
    let cols = read_columns(&args.data, &["speed_mps", "force_n"], false)?;
    let (v, f) = (&cols.values[0], &cols.values[1]);
    let options = DragOptions {
        area_m2: args.area_m2,
        water_density_kg_m3: args.density_kg_m3.unwrap_or(base.water_density_kg_m3),
        degree: args.degree,
        max_degree: 4,
    };
    let fit = identify_drag(v, f, &options).map_err(|e| located(&cols.table, e))?;
    println!(
        "ipmc identify drag: {} ({} rows, {} speeds from {} to {} m/s), S = {} m^2, rho = {} kg/m^3",
        args.data.display(),
        v.len(),
        fit.points.len(),
        fit.speed_min_mps,
        fit.speed_max_mps,
        args.area_m2,
        options.water_density_kg_m3
    );
    println!(
        "\nC_dh per speed (eq 4.14):\n  {:>10} {:>5} {:>13} {:>11} {:>11} {:>11}",
        "speed_mps", "rows", "force_n", "C_dh", "spread", "fitted"
    );
    for p in &fit.points {
        println!(
            "  {:>10.5} {:>5} {:>13.5e} {:>11.5} {:>11.5} {:>11.5}",
            p.speed_mps,
            p.rows,
            p.force_mean_n,
            p.cdh,
            p.cdh_spread,
            fit.cdh_at(p.speed_mps)
        );
    }
    if !fit.candidates.is_empty() {
        println!("\ndegree choice (BIC, lower is better):");
        for c in &fit.candidates {
            println!(
                "  degree {}: BIC {:>10.2}, fit {:.2} %{}",
                c.degree,
                c.bic,
                c.fit_percent,
                if c.degree == fit.degree() {
                    "  <- chosen"
                } else {
                    ""
                }
            );
        }
    }
    println!(
        "\nC_dh(V) of eq 4.20, degree {}, valid for {} to {} m/s (held above), ascending powers of V in m/s:",
        fit.degree(),
        fit.speed_min_mps,
        fit.speed_max_mps
    );
    let est: Vec<Estimate> = fit
        .coefficients
        .iter()
        .zip(&fit.std_errors)
        .enumerate()
        .map(|(k, (c, s))| Estimate::fitted(&format!("head_cd_poly[{k}]"), *c, *s))
        .collect();
    print!("{}", estimate_table(&est));
    println!(
        "\nfit: {:.2} % (NRMSE of the drag force)",
        fit.force_fit.fit_percent
    );
    print_warnings(&fit.warnings);
    let hydro = fit.hydro_params(&base);
    let hydro = HydroParams {
        head_cd_poly: hydro
            .head_cd_poly
            .iter()
            .map(|c| round_sig(*c, 6))
            .collect(),
        ..hydro
    };
    emit_fragment(
        &ScenarioSnippet::hydro(hydro),
        &[
            format!(
                "ipmc identify drag {} --area-m2 {}",
                args.data.display(),
                args.area_m2
            ),
            format!(
                "head_cd_poly, head_speed_max_mps identified (fit {:.2} %);",
                fit.force_fit.fit_percent
            ),
            format!(
                "the other fields from {}.",
                base_name(args.fragment.base.as_deref(), "the seed's defaults")
            ),
        ],
        args.fragment.out.as_deref(),
        args.svg.as_deref(),
        || plot(&fit, v, f, &options),
    )
}

fn plot(fit: &DragFit, v: &[f64], f: &[f64], options: &DragOptions) -> Figure {
    let n = 100;
    let grid: Vec<f64> = (0..=n)
        .map(|k| fit.speed_min_mps + (fit.speed_max_mps - fit.speed_min_mps) * k as f64 / n as f64)
        .collect();
    let curve: Vec<f64> = grid.iter().map(|s| fit.cdh_at(*s)).collect();
    let band_hi: Vec<f64> = grid
        .iter()
        .map(|s| fit.cdh_at(*s) + 2.0 * fit.cdh_std_error_at(*s))
        .collect();
    let band_lo: Vec<f64> = grid
        .iter()
        .map(|s| fit.cdh_at(*s) - 2.0 * fit.cdh_std_error_at(*s))
        .collect();
    let sv: Vec<f64> = fit.points.iter().map(|p| p.speed_mps).collect();
    let cd: Vec<f64> = fit.points.iter().map(|p| p.cdh).collect();
    let force_curve: Vec<f64> = grid
        .iter()
        .map(|s| 0.5 * options.water_density_kg_m3 * s * s * options.area_m2 * fit.cdh_at(*s))
        .collect();
    let speeds: Vec<f64> = v.iter().map(|x| x.abs()).collect();
    let forces: Vec<f64> = v.iter().zip(f).map(|(x, y)| y * x.signum()).collect();
    Figure::new(&format!(
        "drag: C_dh(V) of degree {}, fit {:.1} %",
        fit.degree(),
        fit.force_fit.fit_percent
    ))
    .with(
        Plot::new(
            "head drag coefficient (eq 4.14, 4.20)",
            "speed (m/s)",
            "C_dh",
        )
        .with(Series::from_xy(
            "eq 4.14, mean per speed",
            &sv,
            &cd,
            Style::Markers,
        ))
        .with(Series::line("fitted polynomial", points(&grid, &curve)))
        .with(Series::dashed(
            "+- 2 standard errors",
            points(&grid, &band_hi),
        ))
        .with(Series::dashed("", points(&grid, &band_lo))),
    )
    .with(
        Plot::new("drag force", "speed (m/s)", "force (N)")
            .with(Series::from_xy(
                "measured",
                &speeds,
                &forces,
                Style::Markers,
            ))
            .with(Series::line("fitted", points(&grid, &force_curve))),
    )
}
