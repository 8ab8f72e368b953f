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
use ipmc_model::{ModelConfig, SineDrive, VoltageSource};
use std::sync::Arc;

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
    let cfg: ControllerConfig = serde_yaml::from_str(yaml).unwrap();
    let mut c = cfg
        .build_with::<ControlError>("controller", |_| unreachable!())
        .unwrap();
    let model = ModelConfig::default();
    let effect_cfgs: Vec<EffectConfig> = serde_yaml::from_str(effects_yaml).unwrap();
    let effects = build_effects(
        &effect_cfgs,
        &BuildContext {
            model: &model,
            horizon_s: duration_s,
        },
    )
    .unwrap();
    let drive: Arc<dyn VoltageSource> = Arc::new(SineDrive {
        amplitude_v: 0.0,
        bias_v: 0.0,
        frequency_hz: 2.0,
        limit_v: 5.0,
    });
    let drive = wrap_source(&effects, drive);
    // The former tolerances (rtol 1e-6, max step 0.01 s), not the default accuracy target:
    // the decoupler designed from the printed plant has a heading loop that drifts (see its
    // test), and at the default target (rtol 3e-4) its 25-30 s heading comes out 16.6 deg
    // instead of 7.2 deg. The accuracy target is calibrated on open-loop runs; a marginal
    // closed loop amplifies the integration error, so these tests pin the tight solution.
    let sim = Simulator::new(&model, effects.clone(), &SolverOptions::tight(), drive).unwrap();
    let mut vehicle = SimVehicle::with_effects(sim, 5.0, effects);
    let r = ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), 15.0);
    let rec = run(
        &mut vehicle,
        c.as_mut(),
        &r,
        loop_cfg,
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

/// The MRAC settings for sampled operation on the nonlinear vehicle (docs/control.md,
/// "MRAC on the nonlinear model"): the seed's structure (eq 8.5-8.42, design plant eq 8.2,
/// `Gamma_1 = I`, `Theta(0) = 0`) with the normalized adaptive law, a slower reference model
/// (`a = lambda = 1` rad/s), `Gamma_2 = 0.02 I` (the vehicle's heading moves about 12 degrees
/// per volt of bias, several times eq 6.5's) and a light sigma-modification against the
/// parameter drift that saturation at 5 V causes. The same as scenarios/control-mrac.yaml.
const MRAC_SAMPLED: &str = "kind: mrac
plant: seed-eq-8.2
model_pole_rad_per_s: 1
filter_pole_rad_per_s: 1
gamma_speed: 1
gamma_heading: 0.02
normalization: 0.3
sigma: 0.01
";

/// The largest speed error (m/s) and heading error (deg) to the command over `[t0, t1)`.
fn max_errors(rec: &ClosedLoopRecord, t0: f64, t1: f64) -> (f64, f64) {
    rec.window(t0, t1).fold((0.0f64, 0.0f64), |(ev, eh), s| {
        (
            ev.max((s.measurement.speed_mps - s.reference.speed_ref_mps).abs()),
            eh.max(
                (s.measurement.heading_rad - s.reference.heading_ref_rad)
                    .abs()
                    .to_degrees(),
            ),
        )
    })
}

#[test]
fn mrac_tracks_on_the_nonlinear_vehicle_at_20_hz() {
    // Measured (40 s): speed rise 2.45 s, 2 % settling 4.5 s, overshoot 1.4 %; over 30-40 s
    // the mean speed is 0.16 % under 5 mm/s (the sigma-modification's bias) and the heading
    // within 0.16 degree of 10; the heading step moves the speed by 0.08 mm/s (1.6 %).
    let (rec, m) = closed_loop(MRAC_SAMPLED, 40.0);
    let (v, h) = means(&rec, 30.0, 40.0);
    let (ev, eh) = max_errors(&rec, 30.0, 40.0);
    println!(
        "mean speed {:.4} mm/s, heading {h:.3} deg; largest errors {:.4} mm/s, {eh:.3} deg",
        v * 1e3,
        ev * 1e3
    );
    assert!((v - V_REF).abs() < 0.01 * V_REF, "speed {v}");
    assert!(
        ev < 0.02 * V_REF,
        "largest speed error {ev} m/s over 30-40 s"
    );
    assert!(eh < 0.5, "largest heading error {eh} deg over 30-40 s");
    let step = &m.speed.steps[0];
    assert!(
        step.rise_time_s.is_some_and(|t| t < 4.0),
        "{:?}",
        step.rise_time_s
    );
    assert!(step.overshoot_percent < 10.0, "{}", step.overshoot_percent);
    let hstep = &m.heading.steps[0];
    assert!(
        hstep.settling_time_s.is_some_and(|t| t < 15.0),
        "{:?}",
        hstep.settling_time_s
    );
    let coupling = m.speed_deviation_after_heading_steps_mps[0].1;
    assert!(coupling < 0.05 * V_REF, "coupling {coupling} m/s");
    assert!(rec
        .samples
        .iter()
        .all(|s| s.command.amplitude_v + s.command.bias_v.abs() <= 5.0 + 1e-12));
}

#[test]
fn mrac_converges_when_the_fin_moment_is_off() {
    // The vehicle the MRAC drives differs from the nominal one by the moment per volt of the
    // strip (`moment_gain`): x1.5 needs 1.75 V of amplitude for 5 mm/s instead of 2.63 V
    // (the speed gain up by 50 %), x0.8 needs 3.28 V (down by 20 %). A speed gain down by
    // 50 % would need more than the 5 V the fin tolerates for 5 mm/s and a 10 degree turn.
    // Measured over 50-60 s: 4.990 and 4.995 mm/s, 10.12 and 10.06 degrees.
    for factor in [0.8, 1.5] {
        let effects = format!("[{{kind: moment_gain, factor: {factor}}}]");
        let (rec, _m) =
            closed_loop_with(MRAC_SAMPLED, 60.0, &ClosedLoopConfig::default(), &effects);
        let (v, h) = means(&rec, 50.0, 60.0);
        let (ev, eh) = max_errors(&rec, 50.0, 60.0);
        println!(
            "moment x{factor}: mean speed {:.4} mm/s, heading {h:.3} deg; largest errors {:.4} mm/s, {eh:.3} deg",
            v * 1e3,
            ev * 1e3
        );
        assert!(
            (v - V_REF).abs() < 0.01 * V_REF,
            "moment x{factor}: speed {v}"
        );
        assert!(ev < 0.02 * V_REF, "moment x{factor}: speed error {ev}");
        assert!(eh < 0.5, "moment x{factor}: heading error {eh} deg");
    }
}

/// Longer MRAC runs: 120 s (no drift of the parameters), 10 Hz and 50 Hz control rates.
/// `cargo test -p ipmc-control --test nonlinear -- --ignored --nocapture mrac_long`.
#[test]
#[ignore]
fn mrac_long_runs_and_other_rates() {
    for period_s in [0.05, 0.02, 0.1] {
        let cfg = ClosedLoopConfig {
            control_period_s: period_s,
            ..Default::default()
        };
        let (rec, _m) = closed_loop_with(MRAC_SAMPLED, 120.0, &cfg, "[]");
        let (v, h) = means(&rec, 110.0, 120.0);
        let (ev, eh) = max_errors(&rec, 60.0, 120.0);
        // The sigma-modification keeps the parameters bounded: no growth after the
        // transient (it slowly moves them toward a smaller norm that tracks as well).
        let peak = |t0: f64, t1: f64| {
            rec.window(t0, t1)
                .filter_map(|s| s.telemetry.parameter_norm)
                .fold(0.0f64, f64::max)
        };
        println!(
            "period {period_s} s: mean speed {:.4} mm/s, heading {h:.3} deg; largest errors over 60-120 s {:.4} mm/s, {eh:.3} deg; largest ||Theta|| {:.4} over 0-60 s, {:.4} over 60-120 s",
            v * 1e3,
            ev * 1e3,
            peak(0.0, 60.0),
            peak(60.0, 120.0)
        );
        assert!(
            (v - V_REF).abs() < 0.01 * V_REF,
            "period {period_s}: speed {v}"
        );
        assert!(
            ev < 0.02 * V_REF && eh < 0.5,
            "period {period_s}: errors {ev} m/s, {eh} deg"
        );
        assert!(peak(60.0, 120.0) <= peak(0.0, 60.0));
    }
}

#[test]
fn amplitude_priority_keeps_the_speed_of_a_weak_fin() {
    // With x0.75 the moment the bias-first peak limit ends with the amplitude squeezed
    // (measured 3.71 mm/s, bias 1.9 V); amplitude-first reaches the speed (5.001 mm/s) and
    // the heading pays (10.7 degrees). docs/control.md, "Robustness to the fin's moment".
    let effects = "[{kind: moment_gain, factor: 0.75}]";
    let cfg = ClosedLoopConfig::default();
    let (bias_first, _) = closed_loop_with(MRAC_SAMPLED, 60.0, &cfg, effects);
    let amplitude_first_yaml = format!("{MRAC_SAMPLED}voltage_priority: amplitude\n");
    let (amplitude_first, _) = closed_loop_with(&amplitude_first_yaml, 60.0, &cfg, effects);
    let (v_b, h_b) = means(&bias_first, 50.0, 60.0);
    let (v_a, h_a) = means(&amplitude_first, 50.0, 60.0);
    println!(
        "bias first {:.4} mm/s, {h_b:.3} deg; amplitude first {:.4} mm/s, {h_a:.3} deg",
        v_b * 1e3,
        v_a * 1e3
    );
    assert!(
        v_b < 0.9 * V_REF,
        "bias first now reaches {v_b} m/s: the lock at the limit is gone, update docs/control.md"
    );
    assert!(
        (v_a - V_REF).abs() < 0.01 * V_REF,
        "amplitude first: speed {v_a}"
    );
    assert!((h_a - 10.0).abs() < 1.5, "amplitude first: heading {h_a}");
    assert!(amplitude_first
        .samples
        .iter()
        .all(|s| s.command.amplitude_v + s.command.bias_v.abs() <= 5.0 + 1e-12));
}
