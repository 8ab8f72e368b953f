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
use ipmc_model::effects::{build_effects, wrap_source, BuildContext, EffectConfig};
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::ModelConfig;

const V_REF: f64 = 5e-3;

fn closed_loop(yaml: &str, duration_s: f64) -> (ClosedLoopRecord, RunMetrics) {
    closed_loop_with(yaml, duration_s, &ClosedLoopConfig::default(), "[]")
}

/// The closed loop on the tethered vehicle with the scenario's `closed_loop:` section and
/// an `effects:` list (YAML), which change the vehicle the controller was designed for.
fn closed_loop_with(
    yaml: &str,
    duration_s: f64,
    loop_cfg: &ClosedLoopConfig,
    effects_yaml: &str,
) -> (ClosedLoopRecord, RunMetrics) {
    let (rec, m) = closed_loop_on(
        &ModelConfig::default(),
        yaml,
        duration_s,
        loop_cfg,
        effects_yaml,
    );
    println!("{}", m.table());
    (rec, m)
}

/// [`closed_loop_with`] on a given vehicle model (the sensitivity sweep varies it), quiet.
fn closed_loop_on(
    model: &ModelConfig,
    yaml: &str,
    duration_s: f64,
    loop_cfg: &ClosedLoopConfig,
    effects_yaml: &str,
) -> (ClosedLoopRecord, RunMetrics) {
    let effect_cfgs: Vec<EffectConfig> = serde_yaml::from_str(effects_yaml).unwrap();
    let effects = build_effects(
        &effect_cfgs,
        &BuildContext {
            model,
            horizon_s: duration_s,
        },
    )
    .unwrap();
    let drive = SimVehicle::rest_drive(5.0);
    let drive = wrap_source(&effects, drive);
    // The former tolerances (rtol 1e-6, max step 0.01 s), not the default accuracy target:
    // the decoupler designed from the printed plant drives the amplitude around a limit
    // cycle and loses the heading (see its test), and with the former fin damping its
    // 25-30 s heading came out 16.6 deg at the default target (rtol 3e-4) instead of
    // 7.2 deg. The accuracy target is calibrated on open-loop runs; a marginal closed loop
    // amplifies the integration error, so these tests pin the tight solution.
    let sim = Simulator::new(model, effects.clone(), &SolverOptions::tight(), drive).unwrap();
    let mut vehicle = SimVehicle::with_effects(sim, 5.0, effects);
    let rec = run_step_references(&mut vehicle, yaml, loop_cfg, duration_s);
    let m = compute(&rec);
    (rec, m)
}

/// The controller of `yaml` on `vehicle` following 5 mm/s with the heading step
/// 0 -> 10 degrees at 15 s.
fn run_step_references(
    vehicle: &mut SimVehicle,
    yaml: &str,
    loop_cfg: &ClosedLoopConfig,
    duration_s: f64,
) -> ClosedLoopRecord {
    let cfg: ControllerConfig = serde_yaml::from_str(yaml).unwrap();
    let mut c = cfg
        .build_with::<ControlError>("controller", |_| unreachable!())
        .unwrap();
    let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 15.0);
    run(
        vehicle,
        c.as_mut(),
        &r,
        loop_cfg,
        duration_s,
        &mut |_, _, _| {},
    )
    .unwrap()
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
fn linear_model_decoupler_shows_the_coupling_and_loses_the_heading() {
    // Designed from the printed plant (eq 8.2-8.4), run on the nonlinear model. What holds
    // on all 18 vehicles of `sensitivity_of_the_printed_plant_decoupler` (K_u x0.95-1.05,
    // eta/E 0 or 0.002 s, C_dh x0.95-1.05; docs/control.md, "Sensitivity to the model"):
    // - the amplitude never settles: d11 inverts eq 6.1's second-order lag (high-frequency
    //   gain 11.3 V per mm/s), and with the half-stroke lag of the averaged speed the loop
    //   cycles between the 0 and 4 V limits of ch 6.3 (0..4 V, 47-68 % of the control
    //   instants at a limit over 10-30 s);
    // - the heading step moves the speed (fig 6.11's interaction): 1.30-2.00 mm/s;
    // - the speed overshoots the command, 5.68-6.85 mm/s over 15-20 s;
    // - the heading is lost: with the bias held at +0.5 V the vehicle turns away from the
    //   10 degree reference, -12 to -25 degrees over 30-35 s (the cycling stroke turns it
    //   more than the bias limit can correct; open loop, +0.5 V turns it positive).
    // The former "7.2 degrees at 25-30 s" was the heading passing through on the way down
    // (with the former fin damping the runaway started 6 s later): not a tracking result.
    // `decoupler_designed_from_the_identified_plant` designs from ch 6.1's plant instead.
    let (rec, m) = closed_loop("kind: decoupling\nplant: seed-eq-8.2", 35.0);
    for k in 0..7 {
        let (t0, t1) = (5.0 * k as f64, 5.0 * (k + 1) as f64);
        let (v, h) = means(&rec, t0, t1);
        let (a, b) = mean_command(&rec, t0, t1);
        println!(
            "{t0:2.0}-{t1:2.0} s: {:.2} mm/s, {h:6.2} deg, amplitude {a:.2} V, bias {b:+.2} V",
            v * 1e3
        );
    }
    let (a_lo, a_hi, at_limit) = amplitude_cycle(&rec, 10.0, 30.0);
    println!(
        "amplitude {a_lo:.2}..{a_hi:.2} V over 10-30 s, {:.0} % at a limit",
        at_limit * 100.0
    );
    assert!(
        a_lo < 0.01 && a_hi > 3.99 && at_limit > 0.35,
        "the amplitude no longer cycles between its limits ({a_lo}..{a_hi} V, {at_limit}): \
         update docs/control.md"
    );
    let coupling = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(
        coupling > 0.2 * V_REF,
        "coupling {coupling} m/s: expected the interaction of fig 6.11"
    );
    let (v, _) = means(&rec, 15.0, 20.0);
    assert!(v > 1.1 * V_REF, "speed over 15-20 s {v}");
    let (_, h) = means(&rec, 30.0, 35.0);
    assert!(
        h < -5.0,
        "heading over 30-35 s {h} deg: the printed-plant decoupler now holds it, update docs/control.md"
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
    let drive = SimVehicle::rest_drive(5.0);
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
    // Measured (undamped default fin): speed 5.012 mm/s (0.2 %), no speed change on the
    // heading step; the heading climbs slowly (4.9 degrees at 50-60 s) because the
    // identified heading is nearly an integrator with a small gain and the bias is held at
    // the 0.5 V limit of ch 6.3.
    assert!((v - V_REF).abs() < 0.02 * V_REF, "speed {v}");
    assert!(m.speed_deviation_after_heading_steps_mps[0].1 < 0.05 * V_REF);
    assert!(h > 3.0 && h < 11.0, "heading {h}");
}

/// Mean command (amplitude, bias) over `[t0, t1)`, V.
fn mean_command(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64) {
    let w: Vec<_> = rec.window(t0, t1).collect();
    let n = w.len() as f64;
    (
        w.iter().map(|s| s.command.amplitude_v).sum::<f64>() / n,
        w.iter().map(|s| s.command.bias_v).sum::<f64>() / n,
    )
}

/// The range of the amplitude command over `[t0, t1)` (V) and the share of the control
/// instants with the amplitude at one of its limits (0 and 4 V for the decoupler, ch 6.3).
fn amplitude_cycle(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64, f64) {
    let mut last = f64::NEG_INFINITY;
    let (mut lo, mut hi, mut n, mut at) = (f64::INFINITY, f64::NEG_INFINITY, 0usize, 0usize);
    for s in rec.window(t0, t1) {
        // One entry per control instant (the record holds every simulator sample).
        if s.t_s - last < 0.049 {
            continue;
        }
        last = s.t_s;
        let a = s.command.amplitude_v;
        lo = lo.min(a);
        hi = hi.max(a);
        n += 1;
        if !(0.01..=3.99).contains(&a) {
            at += 1;
        }
    }
    (lo, hi, at as f64 / n as f64)
}

mod mrac;
mod sensitivity;
mod solver;
