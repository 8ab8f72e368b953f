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
    // With x0.6 the moment the fin cannot give 5 mm/s and 10 degrees within the 5 V peak.
    // What holds on all 18 vehicles of `sensitivity_of_the_voltage_priority` (means over
    // 50-60 s; docs/control.md, "Sensitivity to the model"): bias first holds the heading
    // (10.10-10.22 degrees) and leaves the speed short (2.03-3.77 mm/s); amplitude first
    // keeps the speed (4.63-5.86 mm/s, at least 1.04 mm/s faster) and the heading pays
    // (its largest error over 40-60 s is 7.3 degrees or more; it oscillates or stays at
    // 0). At x0.75 the moment sits at the margin where the end state depends on the
    // transient: neither order's outcome holds across the 18 vehicles, so it is not tested.
    let effects = "[{kind: moment_gain, factor: 0.6}]";
    let cfg = ClosedLoopConfig::default();
    let (bias_first, _) = closed_loop_with(MRAC_SAMPLED, 60.0, &cfg, effects);
    let amplitude_first_yaml = format!("{MRAC_SAMPLED}voltage_priority: amplitude\n");
    let (amplitude_first, _) = closed_loop_with(&amplitude_first_yaml, 60.0, &cfg, effects);
    let (v_b, h_b) = means(&bias_first, 50.0, 60.0);
    let (v_a, h_a) = means(&amplitude_first, 50.0, 60.0);
    let (_, eh_a) = max_errors(&amplitude_first, 40.0, 60.0);
    println!(
        "bias first {:.4} mm/s, {h_b:.3} deg; amplitude first {:.4} mm/s, {h_a:.3} deg \
         (largest heading error over 40-60 s {eh_a:.2} deg)",
        v_b * 1e3,
        v_a * 1e3
    );
    assert!(
        v_b < 0.8 * V_REF,
        "bias first now reaches {v_b} m/s: the lock at the limit is gone, update docs/control.md"
    );
    assert!((h_b - 10.0).abs() < 0.5, "bias first: heading {h_b}");
    assert!(
        v_a > 0.9 * V_REF && v_a < 1.2 * V_REF,
        "amplitude first: speed {v_a}"
    );
    assert!(
        v_a - v_b > 0.15 * V_REF,
        "amplitude first {v_a} m/s against bias first {v_b} m/s"
    );
    assert!(
        eh_a > 3.0,
        "amplitude first now holds the heading (largest error {eh_a} deg): update docs/control.md"
    );
    for rec in [&bias_first, &amplitude_first] {
        assert!(rec
            .samples
            .iter()
            .all(|s| s.command.amplitude_v + s.command.bias_v.abs() <= 5.0 + 1e-12));
    }
}

/// The model's constants the two marginal results above depend on, varied over the range
/// the calibration leaves open: the moment per volt (`K_u`'s factor, fitted to three speeds
/// that it misses by up to 19 %; x0.95-x1.05), the fin's Kelvin-Voigt damping (0, the
/// default, or the former 0.002 s, which no cited loss factor decides) and the head drag
/// (`C_dh` x0.95-x1.05): 18 vehicles.
fn varied_models() -> Vec<(String, ModelConfig)> {
    let mut out = Vec::new();
    for damping_s in [0.0, 0.002] {
        for moment in [0.95, 1.0, 1.05] {
            for drag in [0.95, 1.0, 1.05] {
                let mut model = ModelConfig {
                    moment_scale: moment,
                    ..ModelConfig::default()
                };
                model.fin.internal_damping_s = damping_s;
                for c in model.hydro.head_cd_poly.iter_mut() {
                    *c *= drag;
                }
                out.push((
                    format!("K_u x{moment}, eta/E {damping_s} s, C_dh x{drag}"),
                    model,
                ));
            }
        }
    }
    out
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

/// The printed-plant decoupler of `linear_model_decoupler_shows_the_coupling_and_loses_the_heading`
/// on the 18 vehicles of [`varied_models`], 40 s: speed, heading and bias per 5 s window
/// and the coupling; the test asserts what holds on all of them (docs/control.md,
/// "Sensitivity to the model"). About 5 minutes:
/// `cargo test -p ipmc-control --release --test nonlinear -- --ignored --nocapture sensitivity_of_the_printed`.
#[test]
#[ignore]
fn sensitivity_of_the_printed_plant_decoupler() {
    println!("vehicle | speed mm/s / heading deg / bias V per 5 s window from 10 to 40 s | coupling mm/s | amplitude");
    for (label, model) in varied_models() {
        let cfg = ClosedLoopConfig::default();
        let yaml = "kind: decoupling\nplant: seed-eq-8.2";
        let (rec, m) = closed_loop_on(&model, yaml, 40.0, &cfg, "[]");
        let windows: Vec<String> = (2..8)
            .map(|k| {
                let (t0, t1) = (5.0 * k as f64, 5.0 * (k + 1) as f64);
                let (v, h) = means(&rec, t0, t1);
                let (_, b) = mean_command(&rec, t0, t1);
                format!("{:.2}/{h:.1}/{b:+.2}", v * 1e3)
            })
            .collect();
        let coupling = m.speed_deviation_after_heading_steps_mps[0].1;
        let (a_lo, a_hi, at_limit) = amplitude_cycle(&rec, 10.0, 30.0);
        println!(
            "{label} | {} | {:.2} | A {a_lo:.2}..{a_hi:.2} V over 10-30 s, {:.0} % at a limit",
            windows.join(" "),
            coupling * 1e3,
            at_limit * 100.0
        );
    }
}

/// The MRAC with a weak fin (x0.6, x0.65, x0.75 on the moment) under both voltage
/// priorities on the 18 vehicles of [`varied_models`], 60 s, means over 50-60 s; the test
/// asserts what holds on all of them (docs/control.md, "Sensitivity to the model"). About
/// 15 minutes:
/// `cargo test -p ipmc-control --release --test nonlinear -- --ignored --nocapture sensitivity_of_the_voltage`.
#[test]
#[ignore]
fn sensitivity_of_the_voltage_priority() {
    println!("vehicle | fin | bias first: mm/s deg | amplitude first: mm/s deg (heading range 40-60 s; A, B)");
    let amplitude_first_yaml = format!("{MRAC_SAMPLED}voltage_priority: amplitude\n");
    for (label, model) in varied_models() {
        for fin in [0.6, 0.65, 0.75] {
            let cfg = ClosedLoopConfig::default();
            let effects = format!("[{{kind: moment_gain, factor: {fin}}}]");
            let (bias_first, _) = closed_loop_on(&model, MRAC_SAMPLED, 60.0, &cfg, &effects);
            let (amplitude_first, _) =
                closed_loop_on(&model, &amplitude_first_yaml, 60.0, &cfg, &effects);
            let (v_b, h_b) = means(&bias_first, 50.0, 60.0);
            let (v_a, h_a) = means(&amplitude_first, 50.0, 60.0);
            let (h_lo, h_hi) = amplitude_first
                .window(40.0, 60.0)
                .map(|s| s.measurement.heading_rad.to_degrees())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
                    (lo.min(h), hi.max(h))
                });
            let (a, b) = mean_command(&amplitude_first, 50.0, 60.0);
            println!(
                "{label} | x{fin} | {:.3} {h_b:.2} | {:.3} {h_a:.2} ({h_lo:.1}..{h_hi:.1}; {a:.2} V, {b:.2} V)",
                v_b * 1e3,
                v_a * 1e3
            );
        }
    }
}

/// Steps and the head's final position and heading history of the ch 5 proportional loop
/// over `duration_s` with `solver`.
fn ch5_loop_at(solver: &SolverOptions, duration_s: f64) -> (usize, [f64; 2], Vec<f64>) {
    let model = ModelConfig::default();
    let sim = Simulator::new(&model, vec![], solver, SimVehicle::rest_drive(5.0)).unwrap();
    let mut vehicle = SimVehicle::new(sim, 5.0);
    let cl = ClosedLoopConfig::default();
    let rec = run_step_references(&mut vehicle, "kind: proportional", &cl, duration_s);
    let y = vehicle.simulator().state();
    let headings = rec
        .samples
        .iter()
        .map(|s| s.measurement.heading_rad)
        .collect();
    (vehicle.simulator().stats().steps, [y[0], y[1]], headings)
}

/// Issue 12: every controller update's voltage jump rang the fin's top modes and the
/// plain error norm resolved that ringing to `rtol` (32 steps per 50 ms update on the
/// undamped fin). The closed loop now weighs the modes above 50 Hz by 0.01
/// (`docs/solver-closed-loop.md`); measured over 30 s at the default accuracy: 3 423
/// steps against 19 176 with the plain norm, and 0.0027 mm (final position) and 3.7e-5 rad
/// (largest heading difference at the updates) from the tight settings (rtol 1e-6, plain
/// norm); the bounds leave a factor of 2.2 on the steps, 2.7 on the heading and 18 on the
/// position.
#[test]
fn closed_loop_updates_no_longer_resolve_the_top_modes_ringing() {
    let duration_s = 30.0;
    let (weighted, xy_w, h_w) = ch5_loop_at(&SolverOptions::default(), duration_s);
    let plain_opts = SolverOptions {
        top_mode_weight: Some(1.0),
        ..SolverOptions::default()
    };
    let (plain, _, _) = ch5_loop_at(&plain_opts, duration_s);
    let (_, xy_t, h_t) = ch5_loop_at(&SolverOptions::tight(), duration_s);
    let pos_mm = (xy_w[0] - xy_t[0]).hypot(xy_w[1] - xy_t[1]) * 1e3;
    let hdg = h_w
        .iter()
        .zip(&h_t)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("steps {weighted} weighted, {plain} plain; {pos_mm:.4} mm, {hdg:.2e} rad from tight");
    assert!(
        (weighted as f64) < 0.4 * plain as f64,
        "{weighted} vs {plain} steps"
    );
    assert!(
        pos_mm < 0.05,
        "final position {pos_mm} mm from the tight run"
    );
    assert!(hdg < 1e-4, "heading {hdg} rad from the tight run");
}
