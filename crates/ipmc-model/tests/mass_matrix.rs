//! The mass matrix of eq 3.13/4.9 is symmetric positive definite over random
//! configurations, for the clamped strip and the vehicle, n = 1 to 4.

use ipmc_model::{ModelConfig, ModelKind, VehicleModel};
use proptest::prelude::*;

fn check(kind: ModelKind, n: usize, q_seed: &[f64]) -> Result<(), TestCaseError> {
    let cfg = ModelConfig {
        kind,
        elements: n,
        ..ModelConfig::default()
    };
    let mut m = VehicleModel::new(&cfg, vec![]).unwrap();
    let nd = m.dofs();
    let mut q = vec![0.0; nd];
    for (k, qk) in q.iter_mut().enumerate() {
        *qk = q_seed[k % q_seed.len()];
    }
    let h = m.kinematics().layout().head_dofs();
    // Beam coordinates: deflections up to 8 mm and slopes up to 1.2 rad per element.
    for i in 0..n {
        q[h + 2 * i] *= 0.008;
        q[h + 2 * i + 1] *= 1.2;
    }
    let mass = m.mass_matrix(&q);
    let asym = (&mass - mass.transpose()).abs().max();
    prop_assert!(asym <= 1e-15 * mass.abs().max(), "asymmetry {asym}");
    let eig = mass.clone().symmetric_eigen();
    let min = eig.eigenvalues.min();
    prop_assert!(min > 0.0, "smallest eigenvalue {min} of {mass}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn vehicle_mass_matrix_is_spd(n in 1usize..=4, q in prop::collection::vec(-1.0f64..1.0, 11)) {
        check(ModelKind::Vehicle, n, &q)?;
    }

    #[test]
    fn cantilever_mass_matrix_is_spd(n in 1usize..=4, q in prop::collection::vec(-1.0f64..1.0, 8)) {
        check(ModelKind::Cantilever, n, &q)?;
    }
}
