//! The structural facts the MIMO MRAC of ch 8 rests on, computed from a plant:
//!
//! - a minimal realization `(A_p, B_p, C_p)` (eq 8.5-8.6),
//! - the observability index `nu` (eq 8.7), which fixes the filter order `nu - 1` (eq 8.19),
//! - the relative degree and the high-frequency gain `B_o = C_p A_p B_p` (eq 8.8), valid when
//!   `C_p B_p = 0` and `det(C_p A_p B_p) != 0` (uniform relative degree 2),
//! - the LDU factorization `B_o = L_1 D_1 U_1` (eq 8.12-8.13) and the SDU factorization
//!   `B_o = S D_s U_s` with `S = L_1 D_+ L_1^T`, `D_s = D_+^{-1} D_1`,
//!   `U_s = D_s^{-1} (L_1^{-1})^T D_s U_1` (eq 8.14-8.16).
//!
//! The seed's plant (eq 8.2-8.4) does not have uniform relative degree: `G12` and `G22` have
//! relative degree 1 while `G11` has 2, so `C_p B_p = [[0, -0.00094], [0, 0.1098]]` is nonzero
//! (it is only singular) and `C_p A_p B_p` is not a high-frequency gain. A known first-order
//! filter `F(s) = p/(s + p)` on the bias (part of the controller, applied before the fin)
//! raises the second column to relative degree 2; the filtered plant `G diag(1, F)` then has
//! `C B = 0` and a nonsingular upper-triangular `B_o`, which is what ch 8 assumes.
//!
//! All of this is evaluated with the outputs in the controller's units (mm/s and degrees by
//! default, the units of fig 8.1 and of the printed `B_o`).

use crate::error::ControlError;
use crate::lti::{numerical_rank, Mat, StateSpace, Tf, TfMatrix, MINREAL_TOL};
use crate::plant::LinearPlant;

/// Relative tolerance for deciding that a Markov parameter or a minor is zero.
const ZERO_TOL: f64 = 1e-9;

/// The LDU and SDU factors of a 2x2 high-frequency gain.
#[derive(Debug, Clone, PartialEq)]
pub struct GainFactorization {
    /// `B_o`.
    pub b_o: Mat,
    /// Leading principal minors `Delta_1 = b11`, `Delta_2 = det B_o`.
    pub minors: [f64; 2],
    /// `L_1` (unit lower triangular), `l_o = b21/Delta_1` (eq 8.13).
    pub l1: Mat,
    /// `D_1 = diag(Delta_1, Delta_2/Delta_1)`.
    pub d1: Mat,
    /// `U_1` (unit upper triangular), `l_u = b12/Delta_1` (eq 8.13).
    pub u1: Mat,
    /// `D_+`, the free positive diagonal factor (identity here).
    pub d_plus: Mat,
    /// `S = L_1 D_+ L_1^T` (symmetric positive definite).
    pub s: Mat,
    /// `D_s = D_+^{-1} D_1`.
    pub d_s: Mat,
    /// `U_s = D_s^{-1} (L_1^{-1})^T D_s U_1`.
    pub u_s: Mat,
}

/// LDU then SDU factorization of a 2x2 matrix with nonzero leading principal minors.
pub fn factorize(b_o: &Mat, d_plus: [f64; 2]) -> Result<GainFactorization, ControlError> {
    let scale = b_o.amax().max(f64::MIN_POSITIVE);
    let d1m = b_o[(0, 0)];
    let d2m = b_o[(0, 0)] * b_o[(1, 1)] - b_o[(0, 1)] * b_o[(1, 0)];
    if d1m.abs() <= ZERO_TOL * scale {
        return Err(ControlError::Singular {
            name: "B_o (high-frequency gain)".into(),
            reason: format!("its first leading principal minor b11 = {d1m:.3e} is zero, so the LDU factorization of eq 8.12 does not exist"),
        });
    }
    if d2m.abs() <= ZERO_TOL * scale * scale {
        return Err(ControlError::Singular {
            name: "B_o (high-frequency gain)".into(),
            reason: format!("det B_o = {d2m:.3e}: the plant has no invertible high-frequency gain, so no MRAC law of eq 8.18 matches it"),
        });
    }
    for (k, d) in d_plus.iter().enumerate() {
        crate::error::require_positive(&format!("d_plus[{k}]"), *d)?;
    }
    let l1 = Mat::from_row_slice(2, 2, &[1.0, 0.0, b_o[(1, 0)] / d1m, 1.0]);
    let u1 = Mat::from_row_slice(2, 2, &[1.0, b_o[(0, 1)] / d1m, 0.0, 1.0]);
    let d1 = Mat::from_diagonal(&nalgebra::DVector::from_column_slice(&[d1m, d2m / d1m]));
    let dp = Mat::from_diagonal(&nalgebra::DVector::from_column_slice(&d_plus));
    let s = &l1 * &dp * l1.transpose();
    let d_s = Mat::from_diagonal(&nalgebra::DVector::from_column_slice(&[
        d1[(0, 0)] / d_plus[0],
        d1[(1, 1)] / d_plus[1],
    ]));
    let l1_inv = Mat::from_row_slice(2, 2, &[1.0, 0.0, -l1[(1, 0)], 1.0]);
    let d_s_inv = Mat::from_diagonal(&nalgebra::DVector::from_column_slice(&[
        1.0 / d_s[(0, 0)],
        1.0 / d_s[(1, 1)],
    ]));
    let u_s = &d_s_inv * l1_inv.transpose() * &d_s * &u1;
    Ok(GainFactorization {
        b_o: b_o.clone(),
        minors: [d1m, d2m],
        l1,
        d1,
        u1,
        d_plus: dp,
        s,
        d_s,
        u_s,
    })
}

impl GainFactorization {
    /// `sgn(d_s1)`, `sgn(d_s2)`: the only plant knowledge the adaptive law of eq 8.40 uses.
    pub fn signs(&self) -> [f64; 2] {
        [self.d_s[(0, 0)].signum(), self.d_s[(1, 1)].signum()]
    }
}

/// What the MRAC design needs to know about a plant.
#[derive(Debug, Clone)]
pub struct MracStructure {
    /// Minimal realization of the (filtered, scaled) plant.
    pub realization: StateSpace,
    /// Observability index `nu`.
    pub observability_index: usize,
    /// `C_p B_p` (zero for uniform relative degree 2).
    pub cb: Mat,
    /// Factorization of `B_o = C_p A_p B_p`.
    pub gain: GainFactorization,
}

/// The filtered plant `G diag(1, p/(s + p))` with outputs scaled by `output_scale`.
pub fn design_plant(
    plant: &LinearPlant,
    bias_prefilter_rad_per_s: Option<f64>,
    output_scale: [f64; 2],
) -> Result<TfMatrix, ControlError> {
    let f = match bias_prefilter_rad_per_s {
        Some(p) => Tf::from_descending(&[p], &[1.0, p])?,
        None => Tf::gain(1.0),
    };
    let g = plant.tf();
    let e = vec![
        g.get(0, 0).scale(output_scale[0]),
        g.get(0, 1).mul(&f).scale(output_scale[0]),
        g.get(1, 0).scale(output_scale[1]),
        g.get(1, 1).mul(&f).scale(output_scale[1]),
    ];
    TfMatrix::new(2, 2, e)
}

/// Checks the assumptions of ch 8 on the design plant and factorizes its gain.
pub fn analyze(g: &TfMatrix) -> Result<MracStructure, ControlError> {
    let realization = StateSpace::from_tf_matrix(g, "G")?.minimal(MINREAL_TOL);
    let n = realization.order();
    let observability_index = realization
        .observability_index(1e-10)
        .ok_or_else(|| ControlError::design("mrac", "the plant realization is not observable"))?;
    let cb = realization.markov(1);
    let cab = realization.markov(2);
    let scale = cab.amax().max(cb.amax()).max(f64::MIN_POSITIVE);
    if cb.amax() > ZERO_TOL * scale {
        let rows: Vec<String> = (0..2)
            .map(|i| {
                let rd: Vec<String> = (0..2)
                    .map(|j| {
                        g.get(i, j)
                            .relative_degree()
                            .map_or("inf".into(), |r| r.to_string())
                    })
                    .collect();
                format!("row {}: [{}]", i + 1, rd.join(", "))
            })
            .collect();
        return Err(ControlError::design(
            "mrac",
            format!(
                "the plant does not have uniform relative degree 2: C_p B_p = [[{:.4e}, {:.4e}], [{:.4e}, {:.4e}]] is not zero (relative degrees of the entries {}); set `bias_prefilter_rad_per_s` so the bias channel gets relative degree 2",
                cb[(0, 0)], cb[(0, 1)], cb[(1, 0)], cb[(1, 1)], rows.join("; ")
            ),
        ));
    }
    if numerical_rank(&cab, 1e-9) < 2 {
        return Err(ControlError::Singular {
            name: "B_o = C_p A_p B_p (high-frequency gain, eq 8.8)".into(),
            reason: format!("[[{:.4e}, {:.4e}], [{:.4e}, {:.4e}]] has rank below 2, so the relative degree is not 2 in both channels: the amplitude must move the speed (`g11`) and the bias the heading (`g22`) of the design plant; check those entries or the plant file", cab[(0, 0)], cab[(0, 1)], cab[(1, 0)], cab[(1, 1)]),
        });
    }
    let gain = factorize(&cab, [1.0, 1.0])?;
    let _ = n;
    Ok(MracStructure {
        realization,
        observability_index,
        cb,
        gain,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::NamedPlant;

    const SEED_UNITS: [f64; 2] = [1000.0, 180.0 / std::f64::consts::PI];

    #[test]
    fn printed_plant_violates_uniform_relative_degree() {
        let g = design_plant(&NamedPlant::SeedEq8_2.plant(), None, SEED_UNITS).unwrap();
        let err = analyze(&g).unwrap_err().to_string();
        assert!(
            err.contains("uniform relative degree") && err.contains("bias_prefilter_rad_per_s"),
            "{err}"
        );
        // Its Markov parameters in mm/s and degrees: C B has -0.94248 and 6.291 in column 2;
        // C A B = [[0.17691, 0.47124], [0, -1.7315]].
        let ss = StateSpace::from_tf_matrix(&g, "G")
            .unwrap()
            .minimal(MINREAL_TOL);
        let cb = ss.markov(1);
        let cab = ss.markov(2);
        assert!(cb[(0, 0)].abs() < 1e-12 && (cb[(0, 1)] + 0.94248).abs() < 1e-9);
        assert!((cb[(1, 1)] - 0.1098 * SEED_UNITS[1]).abs() < 1e-9);
        assert!((cab[(0, 0)] - 2.176 / 12.3).abs() < 1e-9);
        assert!((cab[(0, 1)] - 0.47124).abs() < 1e-9, "{}", cab[(0, 1)]);
        assert!((cab[(1, 1)] - (0.03278 - 0.1098 * 0.5738) * SEED_UNITS[1]).abs() < 1e-9);
        // The observability index of the 6-state plant is 4 (eq 8.7).
        assert_eq!(ss.order(), 6);
        assert_eq!(ss.observability_index(1e-10), Some(4));
    }

    #[test]
    fn printed_b_o_entries_come_from_the_eq_8_6_plant() {
        // B_o11 = 2.176/0.005 = 435.2 mm/s/V (printed 435.28), B_o12 = 0.47124 (printed 0.4712).
        let g = design_plant(&NamedPlant::SeedEq8_6.plant(), None, SEED_UNITS).unwrap();
        let ss = StateSpace::from_tf_matrix(&g, "G")
            .unwrap()
            .minimal(MINREAL_TOL);
        let cab = ss.markov(2);
        assert!((cab[(0, 0)] - 435.2).abs() < 1e-6 && (cab[(0, 0)] - 435.28).abs() < 0.1);
        assert!((cab[(0, 1)] - 0.4712).abs() < 1e-4);
    }

    #[test]
    fn prefiltered_plant_has_relative_degree_two_and_sdu_factors() {
        let p = 5.0;
        let g = design_plant(&NamedPlant::SeedEq8_2.plant(), Some(p), SEED_UNITS).unwrap();
        let st = analyze(&g).unwrap();
        assert_eq!(st.realization.order(), 7);
        assert_eq!(st.observability_index, 4);
        let b = &st.gain.b_o;
        // B_o = [[G11 hf gain, -0.94248 p], [0, 0.1098 p (deg)]].
        assert!((b[(0, 0)] - 2.176 / 12.3).abs() < 1e-9);
        assert!((b[(0, 1)] + 0.94248 * p).abs() < 1e-8);
        assert!(b[(1, 0)].abs() < 1e-9);
        assert!((b[(1, 1)] - 0.1098 * SEED_UNITS[1] * p).abs() < 1e-8);
        let f = &st.gain;
        assert_eq!(f.signs(), [1.0, 1.0]);
        // S D_s U_s and L_1 D_1 U_1 both give B_o back; S is symmetric positive definite.
        assert!((&f.s * &f.d_s * &f.u_s - b).amax() < 1e-9 * b.amax());
        assert!((&f.l1 * &f.d1 * &f.u1 - b).amax() < 1e-9 * b.amax());
        assert!((f.s.clone() - f.s.transpose()).amax() < 1e-15);
        assert!(f.s.clone().cholesky().is_some());
        assert!((f.u_s[(1, 0)]).abs() < 1e-15 && (f.u_s[(0, 0)] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn general_sdu_with_coupled_gain() {
        let b = Mat::from_row_slice(2, 2, &[2.0, 1.0, -3.0, 0.5]);
        let f = factorize(&b, [0.7, 2.0]).unwrap();
        assert!((&f.s * &f.d_s * &f.u_s - &b).amax() < 1e-12);
        assert!(f.s.clone().cholesky().is_some());
        assert!(
            (f.u_s[(0, 0)] - 1.0).abs() < 1e-12
                && f.u_s[(1, 0)].abs() < 1e-12
                && (f.u_s[(1, 1)] - 1.0).abs() < 1e-12
        );
        let singular = Mat::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(factorize(&singular, [1.0, 1.0])
            .unwrap_err()
            .to_string()
            .contains("det B_o"));
        let zero_minor = Mat::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        assert!(factorize(&zero_minor, [1.0, 1.0])
            .unwrap_err()
            .to_string()
            .contains("leading principal minor"));
    }
}
