//! The one sign convention of ipmc (docs/model.md, "Coordinates and conventions"): with the
//! body at rest facing +x of the tank frame (the bench strip clamped at the origin along
//! +x, the vehicle heading +x with its fin behind), a positive voltage moves the fin's tip
//! toward +y. On the vehicle +y is the head's left, and a positive bias turns it to a
//! positive (counterclockwise) heading, the sign of eq 6.5's gain (asserted with the
//! flapping fin in `vehicle_fidelity.rs` and `calibration_checks.rs`).

use std::sync::Arc;

use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{InputConfig, ModelConfig, ModelKind, Preset};

fn tip_after_step(config: &ModelConfig, voltage_v: f64) -> (f64, f64) {
    let step = InputConfig::Step {
        voltage_v,
        start_s: 0.0,
        limit_v: 5.0,
    };
    let mut sim =
        Simulator::new(config, vec![], &SolverOptions::default(), Arc::new(step)).unwrap();
    sim.advance_to(0.3).unwrap();
    let s = sim.sample();
    (s.tip.y, s.tip_body.y)
}

#[test]
fn positive_voltage_moves_the_tip_toward_plus_y_on_every_layout() {
    for config in [
        Preset::BenchStrip.config(),
        ModelConfig {
            kind: ModelKind::Cantilever,
            ..ModelConfig::default()
        },
        ModelConfig::default(),
    ] {
        let (tip_y, tip_body_y) = tip_after_step(&config, 1.0);
        assert!(
            tip_y > 0.0 && tip_body_y > 0.0,
            "{:?}: tip y {tip_y}",
            config.kind
        );
        let (tip_y, _) = tip_after_step(&config, -1.0);
        assert!(tip_y < 0.0, "{:?}: tip y {tip_y} at -1 V", config.kind);
    }
}
