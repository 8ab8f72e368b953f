//! The controllers on the nonlinear vehicle model of ch 4 (the tethered vehicle, Tables
//! 4.1-4.3): 5 mm/s with a heading step 0 -> 10 degrees at 15 s, as in fig 6.10-6.11.
//!
//! The loop runs at 20 Hz with the speed averaged over one 2 Hz stroke (the instantaneous
//! speed of eq 5.1 ripples with every stroke). Bounds are stated per test from the measured
//! runs; they are looser than on the linear plant because the nonlinear vehicle differs from
//! the printed plant (docs/model.md: its speed map is steeper, its rise slower, and a bias
//! also changes the thrust), which is the limitation the seed reports for its
//! linear-model decoupler in ch 6.3.

use ipmc_control::closed_loop::{run, ClosedLoopConfig, ClosedLoopRecord, SimVehicle};
use ipmc_control::metrics::{compute, RunMetrics};
use ipmc_control::reference::ReferenceSchedule;
use ipmc_control::{ControlError, ControllerConfig};
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{ModelConfig, SineDrive};
use std::sync::Arc;

const V_REF: f64 = 5e-3;

fn closed_loop(yaml: &str, duration_s: f64) -> (ClosedLoopRecord, RunMetrics) {
    let cfg: ControllerConfig = serde_yaml::from_str(yaml).unwrap();
    let mut c = cfg
        .build_with::<ControlError>("controller", |_| unreachable!())
        .unwrap();
    let drive = Arc::new(SineDrive {
        amplitude_v: 0.0,
        bias_v: 0.0,
        frequency_hz: 2.0,
        limit_v: 5.0,
    });
    let sim = Simulator::new(
        &ModelConfig::default(),
        vec![],
        &SolverOptions::default(),
        drive,
    )
    .unwrap();
    let mut vehicle = SimVehicle::new(sim, 5.0);
    let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 15.0);
    let rec = run(
        &mut vehicle,
        c.as_mut(),
        &r,
        &ClosedLoopConfig::default(),
        duration_s,
        &mut |_, _, _| {},
    )
    .unwrap();
    let m = compute(&rec);
    println!("{}", m.table());
    (rec, m)
}

/// Mean speed (m/s) and heading (deg) over `[t0, t1)`.
fn means(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64) {
    let w: Vec<_> = rec.window(t0, t1).collect();
    let n = w.len() as f64;
    (
        w.iter().map(|s| s.measurement.speed_mps).sum::<f64>() / n,
        w.iter()
            .map(|s| s.measurement.heading_rad)
            .sum::<f64>()
            .to_degrees()
            / n,
    )
}

#[test]
fn proportional_laws_of_ch_5_track_on_the_nonlinear_vehicle() {
    let (rec, m) = closed_loop("kind: proportional", 40.0);
    let (v, h) = means(&rec, 35.0, 40.0);
    println!("mean speed {:.3} mm/s, heading {h:.2} deg", v * 1e3);
    assert!((v - V_REF).abs() < 0.15 * V_REF, "speed {v}");
    assert!((h - 10.0).abs() < 1.0, "heading {h}");
    assert!(
        m.speed.steps[0].rise_time_s.is_some_and(|t| t < 6.0),
        "{:?}",
        m.speed.steps[0].rise_time_s
    );
}

#[test]
fn pi_variant_removes_most_of_the_error_on_the_nonlinear_vehicle() {
    let (rec, _m) = closed_loop("kind: pi", 40.0);
    let (v, h) = means(&rec, 35.0, 40.0);
    println!("mean speed {:.3} mm/s, heading {h:.2} deg", v * 1e3);
    assert!((v - V_REF).abs() < 0.08 * V_REF, "speed {v}");
    assert!((h - 10.0).abs() < 0.3, "heading {h}");
}

#[test]
fn linear_model_decoupler_tracks_with_the_coupling_the_seed_observes() {
    // Designed from the printed plant (eq 8.2-8.4), run on the nonlinear model. Measured over
    // 25-30 s: speed 10 % below the command, heading 7.2 degrees of 10 (the bias sits at the
    // 0.5 V limit of ch 6.3); run longer, the heading loop of this design drifts away, which
    // `decoupler_designed_from_the_identified_plant` avoids by designing from ch 6.1's plant.
    let (rec, m) = closed_loop("kind: decoupling\nplant: seed-eq-8.2", 30.0);
    let (v, h) = means(&rec, 25.0, 30.0);
    println!("mean speed {:.3} mm/s, heading {h:.2} deg", v * 1e3);
    assert!((v - V_REF).abs() < 0.2 * V_REF, "speed {v}");
    assert!(h > 5.0 && h < 12.0, "heading {h}");
    // Fig 6.11: the heading step is not decoupled from the speed on the nonlinear plant.
    let coupling = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(
        coupling > 0.02 * V_REF,
        "coupling {coupling} m/s: expected a visible interaction"
    );
}

/// Ch 6 end to end: identify the plant from the nonlinear model (ch 6.1), design the
/// decoupler from it, run it on the same model. Long (five 60 s identification runs):
/// `cargo test -p ipmc-control --release --test nonlinear -- --ignored`.
#[test]
#[ignore]
fn decoupler_designed_from_the_identified_plant() {
    use ipmc_control::decoupling::{DecouplingConfig, DecouplingController};
    use ipmc_control::identify::{identify_plant, run_experiment, PlantExperimentsConfig};
    let cfg = PlantExperimentsConfig::default();
    let model = ModelConfig::default();
    let solver = SolverOptions::default();
    let records: Vec<_> = cfg
        .experiments()
        .into_iter()
        .map(|e| run_experiment(&model, &solver, &cfg, e).unwrap())
        .collect();
    let id = identify_plant(&cfg, &records, "tethered vehicle").unwrap();
    println!("{}", id.comparison_table());
    for g in &id.g11 {
        assert!(g.fit_percent[0] > 80.0, "G11 fit {:?}", g.fit_percent);
    }
    let mut c = DecouplingController::new(
        &DecouplingConfig::for_plant("identified.yaml"),
        &id.plant,
        "controller",
    )
    .unwrap();
    println!("{}", c.design().describe());
    let drive = Arc::new(SineDrive {
        amplitude_v: 0.0,
        bias_v: 0.0,
        frequency_hz: 2.0,
        limit_v: 5.0,
    });
    let sim = Simulator::new(&model, vec![], &solver, drive).unwrap();
    let mut vehicle = SimVehicle::new(sim, 5.0);
    let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 15.0);
    let rec = run(
        &mut vehicle,
        &mut c,
        &r,
        &ClosedLoopConfig::default(),
        60.0,
        &mut |_, _, _| {},
    )
    .unwrap();
    let m = compute(&rec);
    println!("{}", m.table());
    let (v, h) = means(&rec, 50.0, 60.0);
    println!("mean speed {:.3} mm/s, heading {h:.2} deg", v * 1e3);
    // Measured: speed 5.013 mm/s (0.2 %), no speed change on the heading step; the heading
    // climbs slowly (5.1 degrees at 50-60 s) because the identified heading is nearly an
    // integrator with a small gain and the bias is held at the 0.5 V limit of ch 6.3.
    assert!((v - V_REF).abs() < 0.02 * V_REF, "speed {v}");
    assert!(m.speed_deviation_after_heading_steps_mps[0].1 < 0.05 * V_REF);
    assert!(h > 3.0 && h < 11.0, "heading {h}");
}
