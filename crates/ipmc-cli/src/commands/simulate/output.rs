//! What `ipmc simulate` writes: the CSV columns of vehicle and cantilever runs (units in the
//! names), the MCAP messages of each sample, the sidecar's metadata and summary, the summary
//! on stdout and the SVG overview.

use ipmc_model::sim::Summary;
use ipmc_model::{ModelKind, Sample};

use super::Args;
use crate::mcap_log::McapLog;
use crate::scenario::Scenario;

/// The columns written for a vehicle run.
pub(super) const VEHICLE_COLUMNS: [&str; 13] = [
    "t_s",
    "x_m",
    "y_m",
    "heading_rad",
    "speed_mps",
    "voltage_v",
    "tip_x_m",
    "tip_y_m",
    "current_a",
    "moment_nm",
    "yaw_rate_rad_s",
    "tip_body_x_m",
    "tip_body_y_m",
];

pub(super) fn vehicle_row(s: &Sample) -> Vec<f64> {
    vec![
        s.t_s,
        s.x_m,
        s.y_m,
        s.heading_rad,
        s.speed_mps,
        s.voltage_v,
        s.tip.x,
        s.tip.y,
        s.current_a,
        s.moment_nm,
        s.yaw_rate_rad_s,
        s.tip_body.x,
        s.tip_body.y,
    ]
}

pub(super) fn cantilever_columns(n: usize) -> Vec<String> {
    let mut c: Vec<String> = [
        "t_s",
        "voltage_v",
        "current_a",
        "moment_nm",
        "tip_x_m",
        "tip_y_m",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for k in 0..=n {
        c.push(format!("node{k}_x_m"));
        c.push(format!("node{k}_y_m"));
    }
    c
}

pub(super) fn cantilever_row(s: &Sample) -> Vec<f64> {
    let mut r = vec![
        s.t_s,
        s.voltage_v,
        s.current_a,
        s.moment_nm,
        s.tip.x,
        s.tip.y,
    ];
    for p in &s.nodes {
        r.push(p.x);
        r.push(p.y);
    }
    r
}

/// Writes one sample to the MCAP log: the head pose, the fin as a line strip in the world
/// frame, and the scalar series.
pub(super) fn log_mcap(log: &mut McapLog, kind: ModelKind, s: &Sample) -> anyhow::Result<()> {
    if kind == ModelKind::Vehicle {
        log.pose("/vehicle/pose", s.t_s, s.x_m, s.y_m, s.heading_rad)?;
        log.frame_transform(
            "/tf",
            s.t_s,
            "world",
            "vehicle",
            s.x_m,
            s.y_m,
            s.heading_rad,
        )?;
    }
    let fin: Vec<(f64, f64)> = s.nodes.iter().map(|p| (p.x, p.y)).collect();
    log.line_strip("/fin/shape", s.t_s, "world", &fin)?;
    log.scalars(
        "/vehicle/state",
        s.t_s,
        &[
            ("x_m", s.x_m),
            ("y_m", s.y_m),
            ("heading_rad", s.heading_rad),
            ("speed_mps", s.speed_mps),
            ("yaw_rate_rad_s", s.yaw_rate_rad_s),
            ("voltage_v", s.voltage_v),
            ("current_a", s.current_a),
            ("moment_nm", s.moment_nm),
            ("tip_x_m", s.tip.x),
            ("tip_y_m", s.tip.y),
            ("tip_body_y_m", s.tip_body.y),
        ],
    )?;
    Ok(())
}

/// The provenance of a run, for the CSV's sidecar and the MCAP's `run` metadata: the
/// scenario, the model, the solver, the effects and the drive as they were after every
/// override.
pub(super) fn run_meta(sc: &Scenario) -> crate::csv_meta::Meta {
    let mut m = crate::csv_meta::Meta::with_notes(&[format!(
        "ipmc simulate of {}; units are in the column names (t_s in s, x_m in m, heading_rad in rad, speed_mps in m/s, voltage_v in V, current_a in A, moment_nm in N m)",
        sc.name()
    )]);
    let json = |v: serde_yaml::Result<serde_yaml::Value>| -> serde_json::Value {
        v.ok()
            .and_then(|v| serde_json::to_value(v).ok())
            .unwrap_or(serde_json::Value::Null)
    };
    m.set("scenario", sc.source.clone())
        .set("scenario_name", sc.name())
        .set("model_kind", format!("{:?}", sc.model.kind).to_lowercase())
        .set("elements", sc.model.elements)
        .set("duration_s", sc.file.duration_s)
        .set("sample_rate_hz", sc.file.output.sample_rate_hz)
        .set("solver", json(serde_yaml::to_value(&sc.file.solver)))
        .set("input", json(serde_yaml::to_value(&sc.file.input)))
        .set("effects", json(serde_yaml::to_value(&sc.file.effects)));
    m
}

/// The run's summary for the sidecar, in SI units like the columns.
pub(super) fn summary_json(s: &Summary) -> serde_json::Value {
    serde_json::json!({
        "window_s": s.window_s,
        "mean_speed_mps": s.mean_speed_mps,
        "net_speed_mps": s.net_speed_mps,
        "surge_speed_mps": s.surge_speed_mps,
        "speed_ripple_mps": s.speed_ripple_mps,
        "heading_rate_rad_s": s.heading_rate_rad_s,
        "final_heading_rad": s.final_heading_rad,
        "tip_amplitude_m": s.tip_amplitude_m,
        "displacement_m": s.displacement_m,
        "steps": s.steps,
        "wall_s": s.wall_s,
    })
}
pub(super) fn print_summary(sc: &Scenario, s: &Summary, args: &Args, samples: &[Sample]) {
    if !args.quiet {
        println!("ipmc simulate: {}", sc.name());
        println!(
            "  model     {:?}, {} elements, {:?}; solver {:?} rtol {:e}",
            sc.model.kind,
            sc.model.elements,
            sc.model.medium(),
            sc.file.solver.method,
            sc.file.solver.rtol
        );
    }
    println!(
        "  time      {:.1} s simulated in {:.3} s ({:.0}x real time), {} steps",
        s.duration_s, s.wall_s, s.real_time_factor, s.steps
    );
    match sc.model.kind {
        ModelKind::Vehicle => {
            println!(
                "  speed     mean {:.3} mm/s, net {} {:.3} mm/s over the last {:.1} s (ripple +/-{:.3} mm/s)",
                s.mean_speed_mps * 1e3,
                if s.surge_speed_mps < 0.0 {
                    "BACKWARD (tail first)"
                } else {
                    "forward"
                },
                s.net_speed_mps * 1e3,
                s.window_s,
                s.speed_ripple_mps * 1e3
            );
            println!(
                "  heading   final {:.2} deg, rate {:.3} deg/s",
                s.final_heading_rad.to_degrees(),
                s.heading_rate_rad_s.to_degrees()
            );
            println!(
                "  fin       tip amplitude {:.2} mm in the head frame; travelled {:.1} mm",
                s.tip_amplitude_m * 1e3,
                s.displacement_m * 1e3
            );
        }
        ModelKind::Cantilever => {
            if let Some(last) = samples.last() {
                let ymax = samples.iter().map(|p| p.tip.y).fold(f64::MIN, f64::max);
                let ymin = samples.iter().map(|p| p.tip.y).fold(f64::MAX, f64::min);
                println!(
                    "  tip       final ({:.3}, {:.3}) mm, y range [{:.3}, {:.3}] mm",
                    last.tip.x * 1e3,
                    last.tip.y * 1e3,
                    ymin * 1e3,
                    ymax * 1e3
                );
            }
        }
    }
    let mut wrote = Vec::new();
    if let Some(p) = &args.out {
        wrote.push(format!("{} ({} rows)", p.display(), samples.len()));
    }
    if let Some(p) = &args.mcap {
        wrote.push(p.display().to_string());
    }
    if let Some(p) = &args.svg {
        wrote.push(p.display().to_string());
    }
    if !wrote.is_empty() {
        println!("  wrote     {}", wrote.join(", "));
    }
}

/// The overview figure. Plain words in the legends, the seed's symbols in the titles;
/// a drive longer than 10 strokes is drawn as its envelope and stroke average, with a
/// zoomed panel of the last few strokes, since sample by sample it is a solid block.
pub(super) fn overview_svg(sc: &Scenario, samples: &[Sample], frequency_hz: Option<f64>) -> String {
    use crate::svg::{stroke_stats, Figure, Plot, Series, Style};
    let t: Vec<f64> = samples.iter().map(|s| s.t_s).collect();
    let col = |f: &dyn Fn(&Sample) -> f64| -> Vec<f64> { samples.iter().map(f).collect() };
    let period_s = 1.0 / frequency_hz.unwrap_or(f64::NAN);
    let duration_s = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
    let long = period_s.is_finite() && period_s > 0.0 && duration_s > 10.0 * period_s;
    // A periodic signal: envelope and stroke average when long, else sample by sample.
    let periodic = |title: &str, y_label: &str, name: &str, y: &[f64]| -> Vec<Plot> {
        if !long {
            return vec![Plot::new(title, "t (s)", y_label).with(Series::from_xy(
                name,
                &t,
                y,
                Style::Line,
            ))];
        }
        let st = stroke_stats(&t, y, period_s);
        let overview = Plot::new(
            &format!("{title}: per stroke of {period_s} s"),
            "t (s)",
            y_label,
        )
        .with(Series::from_xy("highest", &st.t_s, &st.max, Style::Dashed).with_color("#7f7f7f"))
        .with(Series::from_xy(
            &format!("{name}, stroke average"),
            &st.t_s,
            &st.mean,
            Style::Line,
        ))
        .with(Series::from_xy("lowest", &st.t_s, &st.min, Style::Dashed).with_color("#7f7f7f"));
        let from = t.last().copied().unwrap_or(0.0) - 3.0 * period_s;
        let (zt, zy): (Vec<f64>, Vec<f64>) = t
            .iter()
            .zip(y)
            .filter(|(ti, _)| **ti >= from)
            .map(|(a, b)| (*a, *b))
            .unzip();
        let zoom = Plot::new(&format!("{title}: the last 3 strokes"), "t (s)", y_label)
            .with(Series::from_xy(name, &zt, &zy, Style::Line));
        vec![overview, zoom]
    };
    let mut fig = Figure::new(&sc.name());
    match sc.model.kind {
        ModelKind::Vehicle => {
            fig.push(
                Plot::new("Path of the centre of mass", "x (mm)", "y (mm)").with(Series::from_xy(
                    "centre of mass",
                    &col(&|s| s.x_m * 1e3),
                    &col(&|s| s.y_m * 1e3),
                    Style::Line,
                )),
            );
            for p in periodic(
                "Speed v_h (eq 5.1)",
                "speed (mm/s)",
                "forward speed",
                &col(&|s| s.speed_mps * 1e3),
            ) {
                fig.push(p);
            }
            for p in periodic(
                "Heading Phi_1",
                "heading (deg)",
                "heading",
                &col(&|s| s.heading_rad.to_degrees()),
            ) {
                fig.push(p);
            }
            for p in periodic(
                "Drive voltage V",
                "voltage (V)",
                "drive voltage",
                &col(&|s| s.voltage_v),
            ) {
                fig.push(p);
            }
        }
        ModelKind::Cantilever => {
            // Tip x (about the strip's length) and tip y (the bending, a thousandth of it)
            // on one axis would draw the bending as a flat line: one panel each.
            fig.push(
                Plot::new("Tip position along the strip, x", "t (s)", "tip x (mm)").with(
                    Series::from_xy("tip x", &t, &col(&|s| s.tip.x * 1e3), Style::Line),
                ),
            );
            for p in periodic(
                "Tip deflection, y",
                "tip y (mm)",
                "tip deflection",
                &col(&|s| s.tip.y * 1e3),
            ) {
                fig.push(p);
            }
            fig.push(
                Plot::new("Bending moment u_1 (eq 2.3)", "t (s)", "moment (mN m)").with(
                    Series::from_xy("moment", &t, &col(&|s| s.moment_nm * 1e3), Style::Line),
                ),
            );
        }
    }
    fig.to_svg()
}
