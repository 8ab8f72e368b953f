//! The clock offset's drive period on the validation's tuning records, from the alignment
//! alone (two simulations a record, no diagnosis): how often the robust offset and the
//! onset's offset (`onset`) are within 0.1 s of the truth, on records whose camera starts
//! before the drive and on those that start with it, and how often a decisive onset
//! margin picks the right period, for several early spans and margins, from which
//! `onset::EARLY_S` and `onset::ONSET_MARGIN` were chosen. Tuning seeds only (1-86, the
//! full tuning matrix); mismatch-world records are aligned against the uncalibrated
//! scenario.
//!
//! `cargo test --release -p ipmc-diagnose --lib onset_on_tuning_records -- --ignored --nocapture`

use super::{random_cases, render_truth, RandomConfig};
use crate::align::{align, offset_step};
use crate::onset::{onset_offset, ONSET_MARGIN};
use crate::DiagnoseOptions;
use ipmc_model::ModelConfig;
use rayon::prelude::*;

/// Tuning seed 23 (`head_drag_scale` x-1.14, camera started 2 s before the drive, true
/// offset -0.66 s): the whole-record robust cost puts the offset at +1.84 s, five drive
/// periods off, and a diagnosis could only undo that with its alias fits. The record's
/// first seconds pick the right period with a decisive margin, and the calibration's
/// window (the windowed alignment) holds the truth and none of its period aliases.
#[test]
fn the_onset_picks_the_drive_period_the_whole_record_cost_gets_wrong() {
    let case = random_cases(&RandomConfig::tuning(false))
        .into_iter()
        .find(|c| c.case.seed == 23)
        .expect("tuning seed 23");
    assert!(case.world.is_none() && case.conditions.lead_s > 0.0);
    let opts = DiagnoseOptions::default();
    let c = &case.conditions;
    let scenario = c.experiment(&ModelConfig::default(), "scenario");
    let (data, _) = render_truth(
        &scenario,
        &case.case.truth,
        &[c.camera(case.case.seed)],
        c.duration_s,
    )
    .unwrap();
    let horizon = crate::horizon_for(&scenario, &data, &opts);
    let tight = scenario
        .simulate(&[], &opts.check_solver, horizon, opts.trajectory_rate_hz)
        .unwrap();
    let f = scenario.frequency_hz();
    let a = align(&data, &tight, f, &opts, true).unwrap();
    let truth = c.offset_s;
    println!(
        "truth {truth:+.3}, robust {:+.3}, onset {:+.3} (margin {:.1}), window {:?}",
        a.robust_offset_s, a.onset_offset_s, a.onset_margin, a.window_s
    );
    assert!(
        (a.robust_offset_s - truth).abs() > 1.0,
        "the failure is gone"
    );
    assert!((a.onset_offset_s - truth).abs() <= 0.1);
    assert!(a.onset_margin >= ONSET_MARGIN);
    let inside = |d: f64| d >= a.window_s.0 && d <= a.window_s.1;
    assert!(inside(truth));
    assert!(!inside(truth - 1.0 / f) && !inside(truth + 1.0 / f));
}

const SPANS: [f64; 5] = [2.0, 3.0, 4.0, 6.0, 8.0];

struct Row {
    seed: u64,
    label: String,
    lead: bool,
    truth: f64,
    robust: f64,
    /// Per span: (onset offset, margin).
    onset: Vec<(f64, f64)>,
}

#[test]
#[ignore = "a measurement on the tuning records (about 2 simulations a record)"]
fn onset_on_tuning_records() {
    let cases = random_cases(&RandomConfig::tuning(false));
    let opts = DiagnoseOptions::default();
    let rows: Vec<Row> = cases
        .par_iter()
        .map(|case| {
            let nominal = ModelConfig::default();
            let world_model = case
                .world
                .as_ref()
                .map(|w| w.model(&nominal))
                .unwrap_or_else(|| nominal.clone());
            let c = &case.conditions;
            let scenario = c.experiment(&nominal, "scenario");
            let world = c.experiment(&world_model, "world");
            let camera = c.camera(case.case.seed);
            let (data, _) =
                render_truth(&world, &case.case.truth, &[camera], c.duration_s).unwrap();
            let horizon = crate::horizon_for(&scenario, &data, &opts);
            let tight = scenario
                .simulate(&[], &opts.check_solver, horizon, opts.trajectory_rate_hz)
                .unwrap();
            let f = scenario.frequency_hz();
            let a = align(&data, &tight, f, &opts, false).unwrap();
            let max = opts.max_offset_s;
            let onset = SPANS
                .iter()
                .map(|&e| {
                    onset_offset(&a.obs, &tight, &a.sigma, max, offset_step(f), 1.0 / f, e)
                        .map_or((f64::NAN, f64::NAN), |o| (o.offset_s, o.margin))
                })
                .collect();
            Row {
                seed: case.case.seed,
                label: format!("{} {}", case.family.name(), case.case.label),
                lead: c.lead_s > 0.0,
                truth: c.offset_s,
                robust: a.robust_offset_s,
                onset,
            }
        })
        .collect();
    for r in &rows {
        let on: Vec<String> = r
            .onset
            .iter()
            .map(|(o, m)| format!("{o:+.2}/{m:.1}"))
            .collect();
        println!(
            "{:3} lead {} truth {:+.2} robust {:+.2} onset {} | {}",
            r.seed,
            r.lead as u8,
            r.truth,
            r.robust,
            on.join(" "),
            r.label
        );
    }
    for lead in [true, false] {
        let sel: Vec<&Row> = rows.iter().filter(|r| r.lead == lead).collect();
        let robust = sel
            .iter()
            .filter(|r| (r.robust - r.truth).abs() <= 0.1)
            .count();
        println!(
            "lead {lead}: {} records, robust within 0.1 s {robust}",
            sel.len()
        );
        for (k, span) in SPANS.iter().enumerate() {
            let within = sel
                .iter()
                .filter(|r| (r.onset[k].0 - r.truth).abs() <= 0.1)
                .count();
            let mut line = format!("  span {span} s: onset within 0.1 s {within};");
            for m in [3.0, 6.0, 9.0, 12.0] {
                let conf: Vec<&&Row> = sel.iter().filter(|r| r.onset[k].1 >= m).collect();
                let right = conf
                    .iter()
                    .filter(|r| (r.onset[k].0 - r.truth).abs() <= 0.25)
                    .count();
                let fixes = conf
                    .iter()
                    .filter(|r| {
                        (r.onset[k].0 - r.truth).abs() <= 0.25 && (r.robust - r.truth).abs() > 0.25
                    })
                    .count();
                line += &format!(
                    " margin>={m}: {} right {right} (robust's period wrong: {fixes});",
                    conf.len()
                );
            }
            println!("{line}");
        }
    }
}
