//! The beam of ch 3 against its own physics and the seed's reported behaviour:
//! energy conservation without water, damping or input; the cost of dropping eq 4.9's
//! velocity-product terms; convergence of the cantilever tip as n = 2, 3, 4 (ch 3.4); the
//! bending direction and the relaxation of fig 3.9-3.12.

use std::sync::Arc;

use ipmc_model::solver::{Method, SolverOptions};
use ipmc_model::{
    InputConfig, Medium, ModelConfig, ModelKind, Preset, VehicleModel, VoltageSource,
};

fn tight(method: Method, rtol: f64) -> SolverOptions {
    SolverOptions {
        method,
        rtol,
        atol: rtol * 1e-4,
        max_step_s: 1e-3,
        ..SolverOptions::default()
    }
}

fn zero_input() -> Arc<dyn VoltageSource> {
    Arc::new(InputConfig::Step {
        voltage_v: 0.0,
        start_s: 0.0,
        limit_v: 5.0,
    })
}

/// Runs a free oscillation from a bent, resting fin and returns the relative energy drift
/// over `duration_s`. The fin starts in its first elastic mode with a 0.3 rad tip slope (a
/// large deflection, so the geometric nonlinearity couples the modes).
fn energy_drift(kind: ModelKind, velocity_terms: bool, duration_s: f64, rtol: f64) -> f64 {
    let mut cfg = ModelConfig {
        kind,
        elements: 2,
        medium: Some(Medium::Air),
        velocity_terms,
        ..ModelConfig::default()
    };
    cfg.fin.internal_damping_s = 0.0;
    let mut model = VehicleModel::new(&cfg, vec![]).unwrap();
    let mut y = model.rest_state();
    let h = model.kinematics().layout().head_dofs();
    let (omega, phi) = model.lowest_elastic_mode();
    // The first mode of the 4.3 cm fin in air is 4.8 Hz (Euler-Bernoulli: 4.82 Hz).
    assert!((omega / std::f64::consts::TAU - 4.8).abs() < 0.4, "{omega}");
    let amplitude = 0.3 / phi[h + 3];
    for (k, p) in phi.iter().enumerate() {
        y[k] = amplitude * p;
    }
    let e0 = model.energy(&y).total_j();
    let mut sim = ipmc_model::sim::Simulator::from_state(
        model,
        &tight(Method::Dopri5, rtol),
        zero_input(),
        0.0,
        &y,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    while t < duration_s {
        t += 0.5;
        sim.advance_to(t).unwrap();
        let y = sim.state().to_vec();
        let e = sim.model_mut().energy(&y).total_j();
        worst = worst.max((e - e0).abs() / e0);
    }
    worst
}

#[test]
fn clamped_beam_conserves_energy_without_water_and_input() {
    let drift = energy_drift(ModelKind::Cantilever, true, 10.0, 1e-8);
    assert!(drift < 1e-6, "relative energy drift {drift:.3e} over 10 s");
}

#[test]
fn free_vehicle_conserves_energy_in_air() {
    let drift = energy_drift(ModelKind::Vehicle, true, 10.0, 1e-8);
    assert!(drift < 1e-6, "relative energy drift {drift:.3e} over 10 s");
}

#[test]
fn dropping_velocity_products_as_eq_4_9_breaks_energy_conservation() {
    let drift = energy_drift(ModelKind::Vehicle, false, 2.0, 1e-7);
    assert!(drift > 1e-3, "expected a visible drift, got {drift:.3e}");
}

fn cantilever_tip(preset: Preset, n: usize, times: &[f64]) -> Vec<(f64, f64)> {
    let cfg = ModelConfig {
        elements: n,
        ..preset.config()
    };
    let input = Arc::new(InputConfig::Step {
        voltage_v: 4.0,
        start_s: 0.0,
        limit_v: 5.0,
    });
    let solver = SolverOptions::default();
    let mut sim = ipmc_model::sim::Simulator::new(&cfg, vec![], &solver, input).unwrap();
    times
        .iter()
        .map(|&t| {
            sim.advance_to(t).unwrap();
            let s = sim.sample();
            (s.tip.x, s.tip.y)
        })
        .collect()
}

#[test]
fn cantilever_tip_converges_with_elements() {
    // Ch 3.4: the tip position converges as n = 2, 3, 4; three elements suffice.
    let times = [2.0, 10.0, 20.0];
    let tips: Vec<Vec<(f64, f64)>> = [2, 3, 4]
        .iter()
        .map(|&n| cantilever_tip(Preset::BenchStrip, n, &times))
        .collect();
    for k in 0..times.len() {
        let d = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        let e2 = d(tips[0][k], tips[2][k]);
        let e3 = d(tips[1][k], tips[2][k]);
        let defl = tips[2][k].1.abs();
        assert!(
            e3 < e2,
            "t = {}: n=3 is not closer to n=4 than n=2 ({e3} vs {e2})",
            times[k]
        );
        // Three elements are within 1 % of the deflection of four (ch 3.4's recommendation).
        assert!(
            e3 < 0.01 * defl,
            "t = {}: |tip3 - tip4| = {e3}, deflection {defl}",
            times[k]
        );
    }
}

#[test]
fn four_volts_bend_toward_the_anode_and_relax_with_table_4_3() {
    // Without relaxation (Tables 3.2/3.4) the tip moves to +y and stays (eq 2.4).
    let tips = cantilever_tip(Preset::BenchStrip, 4, &[1.0, 5.0, 20.0, 30.0]);
    assert!(tips.iter().all(|t| t.1 > 0.0), "{tips:?}");
    assert!(
        (tips[3].1 - tips[2].1).abs() < 0.02 * tips[3].1,
        "settled: {tips:?}"
    );
    // The tip shortens in x as it bends (axial shortening, eq 3.8).
    assert!(tips[3].0 < 0.045);
    // With Table 4.3's relaxation zero the tip first swings far toward the anode, then
    // relaxes back toward the cathode (ch 2.3.1).
    let relax = cantilever_tip(Preset::BenchStripRelaxing, 4, &[2.0, 4.0, 20.0, 60.0]);
    let peak = relax[..2].iter().map(|t| t.1).fold(f64::MIN, f64::max);
    assert!(peak > 0.0);
    assert!(relax[3].1 < 0.5 * peak, "no relaxation: {relax:?}");
}
