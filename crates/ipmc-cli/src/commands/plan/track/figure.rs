//! The fig 7.7 panels of `ipmc plan --track-svg`: speed, heading, voltage and cross-track
//! distance against time, on the shared SVG plots.

use ipmc_control::closed_loop::LoopSample;
use ipmc_plan::TrackMode;

use super::TrackRun;

/// The fig 7.7 panels: speed, heading, voltage and cross-track against time.
pub fn tracking_figure(run: &TrackRun) -> String {
    use crate::svg::{Figure, Plot, Series};
    let s = &run.record.samples;
    // About 2000 points per series keep the file small and the lines readable.
    let stride = (s.len() / 2000).max(1);
    let pick = |f: &dyn Fn(&LoopSample) -> f64| -> Vec<(f64, f64)> {
        s.iter().step_by(stride).map(|x| (x.t_s, f(x))).collect()
    };
    let deg = 180.0 / std::f64::consts::PI;
    let mut heading = Plot::new("(b) Heading", "t (s)", "heading (deg)")
        .with(Series::line(
            "heading (controller's measurement)",
            pick(&|x| x.measurement.heading_rad * deg),
        ))
        .with(Series::dashed(
            "heading reference followed",
            pick(&|x| x.reference.heading_ref_rad * deg),
        ));
    if run.tracking.mode == TrackMode::Los {
        heading.push(Series::dashed(
            "planned heading (ch 7.2)",
            run.planned_heading
                .iter()
                .step_by(stride)
                .map(|(t, h)| (*t, h * deg))
                .collect(),
        ));
    }
    let stride_rows = (run.rows.len() / 2000).max(1);
    Figure::new(&format!(
        "ipmc plan --track: {} ({}), fig 7.7",
        run.controller,
        match run.tracking.mode {
            TrackMode::Seed => "seed mode",
            TrackMode::Los => "line-of-sight mode",
        }
    ))
    .with(
        Plot::new("(a) Speed", "t (s)", "speed (mm/s)")
            .with(Series::line(
                "speed (stroke average)",
                pick(&|x| x.measurement.speed_mps * 1e3),
            ))
            .with(Series::dashed(
                "speed reference",
                pick(&|x| x.reference.speed_ref_mps * 1e3),
            )),
    )
    .with(heading)
    .with(
        Plot::new("(c) Voltage", "t (s)", "voltage (V)")
            .with(Series::line(
                "amplitude A",
                pick(&|x| x.command.amplitude_v),
            ))
            .with(Series::line("bias B", pick(&|x| x.command.bias_v))),
    )
    .with(
        Plot::new("Cross-track distance", "t (s)", "cross-track (mm)").with(Series::line(
            "e (positive left of the path)",
            run.rows
                .iter()
                .step_by(stride_rows)
                .map(|r| (r.t_s, r.cross_track_m * 1e3))
                .collect(),
        )),
    )
    .to_svg()
}
