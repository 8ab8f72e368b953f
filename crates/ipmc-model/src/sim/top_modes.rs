//! The error weight of the fin's top modes (`solver.top_mode_weight`): the
//! [`ErrorTransform`] `T = Phi S Phi^T M_b` on the beam's coordinates and on their rates.
//!
//! `M_b` and `K_b` are the beam blocks of the mass matrix (eq 3.13, 4.4-4.6, with the
//! effects) and of the stiffness matrix (eq 3.17/4.7) at the straight fin, i.e. the fin
//! clamped to a head at rest; `K_b Phi = M_b Phi Omega^2` with `Phi^T M_b Phi = I`. The
//! modal coordinates of a beam error `e` are `eta = Phi^T M_b e` and `e = Phi eta`, so
//! `T e` keeps the modes below `above_hz` and multiplies the others by `weight`.
//!
//! Why this weighs what matters: the head follows the fin's force through its mass, so an
//! error that oscillates at a mode's frequency `omega_k` moves it by about
//! `F_k / (m omega_k^2)`, 10^3 times less at 100 Hz than at the 2 Hz stroke, while the
//! plain norm makes the integrator resolve that mode's ringing after every voltage jump
//! to `rtol` of the rates. Measured (`docs/solver.md`, "Where the closed loop's steps
//! go"): weighting the 103 and 299 Hz modes of the n = 2 fin by 0.01 cuts the ch 5 closed
//! loop from 192 697 to 34 743 steps with 0.009 mm / 3.7e-5 rad against a tight
//! reference over 300 s.

use crate::dynamics::VehicleModel;
use crate::math::DMat;
use crate::solver::ErrorTransform;

/// The transform for `model`, or `None` when `weight` is 1 or no mode lies above
/// `above_hz` (nothing to weigh down) or the beam block is not positive definite (the
/// plain norm is kept rather than a wrong weighting).
pub(crate) fn top_mode_transform(
    model: &mut VehicleModel,
    above_hz: f64,
    weight: f64,
) -> Option<ErrorTransform> {
    if weight >= 1.0 {
        return None;
    }
    let nd = model.dofs();
    let nb = 2 * model.elements();
    let h = nd - nb;
    let m = model.mass_matrix(&vec![0.0; nd]);
    let k = model.stiffness_matrix();
    let mb = m.view((h, h), (nb, nb)).into_owned();
    let kb = k.view((h, h), (nb, nb)).into_owned();
    let l = mb.clone().cholesky()?.l();
    let linv = l.try_inverse()?;
    let a = &linv * kb * linv.transpose();
    let eig = (0.5 * (&a + a.transpose())).symmetric_eigen();
    let phi = linv.transpose() * &eig.eigenvectors;
    let omega_cut = 2.0 * std::f64::consts::PI * above_hz;
    let mut s = DMat::identity(nb, nb);
    let mut any = false;
    for (j, &lam) in eig.eigenvalues.iter().enumerate() {
        if lam.max(0.0).sqrt() > omega_cut {
            s[(j, j)] = weight;
            any = true;
        }
    }
    if !any {
        return None;
    }
    let t = &phi * s * phi.transpose() * &mb;
    let row_major: Vec<f64> = (0..nb)
        .flat_map(|i| (0..nb).map(move |j| (i, j)))
        .map(|(i, j)| t[(i, j)])
        .collect();
    Some(ErrorTransform::new(vec![h, nd + h], nb, row_major))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::ModelConfig;

    /// The modes of the default fin (n = 2) and `T` built for them.
    fn setup(above_hz: f64, weight: f64) -> (VehicleModel, Option<ErrorTransform>) {
        let mut model = VehicleModel::new(&ModelConfig::default(), vec![]).unwrap();
        let t = top_mode_transform(&mut model, above_hz, weight);
        (model, t)
    }

    #[test]
    fn the_two_low_modes_pass_and_the_two_top_modes_are_weighted() {
        let (mut model, t) = setup(50.0, 0.01);
        let mut t = t.expect("the n = 2 fin has modes above 50 Hz");
        let nd = model.dofs();
        let h = nd - 4;
        let m = model.mass_matrix(&vec![0.0; nd]);
        let k = model.stiffness_matrix();
        let mb = m.view((h, h), (4, 4)).into_owned();
        let kb = k.view((h, h), (4, 4)).into_owned();
        // Generalized eigenvectors of (K_b, M_b) through the same reduction, checked by the
        // residual of K_b x = w^2 M_b x below.
        let linv = mb.clone().cholesky().unwrap().l().try_inverse().unwrap();
        let a = &linv * &kb * linv.transpose();
        let eig = (0.5 * (&a + a.transpose())).symmetric_eigen();
        let mut freqs = Vec::new();
        for j in 0..4 {
            let x = linv.transpose() * eig.eigenvectors.column(j);
            let lam = eig.eigenvalues[j];
            let resid = (&kb * &x - lam * (&mb * &x)).norm() / (&kb * &x).norm();
            assert!(resid < 1e-9, "mode {j}: residual {resid}");
            let f_hz = lam.sqrt() / (2.0 * std::f64::consts::PI);
            freqs.push(f_hz);
            // A mode shape in the position block and in the rate block of the state.
            let mut e = vec![0.0; model.state_dim()];
            for i in 0..4 {
                e[h + i] = x[i];
                e[nd + h + i] = 2.0 * x[i];
            }
            let before = e.clone();
            t.apply(&mut e);
            let factor = if f_hz > 50.0 { 0.01 } else { 1.0 };
            for i in 0..e.len() {
                assert!(
                    (e[i] - factor * before[i]).abs() <= 1e-9 * x.amax() * 2.0,
                    "mode at {f_hz:.1} Hz, entry {i}: {} vs {}",
                    e[i],
                    factor * before[i]
                );
            }
        }
        freqs.sort_by(f64::total_cmp);
        // The clamped n = 2 fin of Tables 4.1-4.3: about 4.8, 30, 103 and 299 Hz
        // (`lowest_elastic_mode` and docs/solver.md give the same first and last).
        assert!((4.0..6.0).contains(&freqs[0]), "{freqs:?}");
        assert!((25.0..40.0).contains(&freqs[1]), "{freqs:?}");
        assert!(freqs[2] > 50.0 && freqs[3] > 250.0, "{freqs:?}");
    }

    #[test]
    fn weight_one_or_no_mode_above_the_cut_means_the_plain_norm() {
        assert!(setup(50.0, 1.0).1.is_none());
        assert!(setup(1e6, 0.01).1.is_none());
    }
}
