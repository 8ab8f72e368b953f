//! Coefficients of the Rosenbrock schemes, in the transformed form of Hairer & Wanner.
//!
//! A Rosenbrock step with `s` stages and a matrix `W ~ df/dy` solves, for `i = 1..s`,
//!
//! `(I / (h gamma) - W) u_i = f(t + alpha_i h, y + sum_j a_ij u_j) + sum_j (c_ij / h) u_j
//!                            + gamma_i h f_t`
//!
//! and sets `y_new = y + sum_i m_i u_i`, with the error estimate `sum_i e_i u_i` (Hairer &
//! Wanner, Solving ODEs II, 2nd ed., sec IV.7, eq 7.4'). One LU factorization of
//! `I / (h gamma) - W` serves every stage.
//!
//! - **Rodas5P** (Steinebach 2023): eight stages, order 5 with an embedded order-4
//!   solution, both stiffly accurate and therefore L-stable (`R(inf) = 0` for the solution
//!   and for the error estimate). With an inexact `W` it is still a method of order 2
//!   (a W-method of order 2). Coefficients as published in G. Steinebach, "Construction of
//!   Rosenbrock-Wanner method Rodas5P and numerical benchmarks within the Julia
//!   Differential Equations package", BIT Numerical Mathematics 63 (2023) 27, in the
//!   transformed form above (the same numbers drive `Rodas5P` in OrdinaryDiffEq.jl).
//! - **ROS34PW2** (Rang & Angermann 2005): four stages, order 3 for *every* `W` (a
//!   W-method), embedded order 2, L-stable and stiffly accurate; the embedded method has
//!   `R(inf) = 0.48`. Coefficients `(alpha, Gamma, b, b_hat)` as printed in J. Rang,
//!   L. Angermann, "New Rosenbrock W-methods of order 3 for partial differential algebraic
//!   equations of index 1", BIT Numerical Mathematics 45 (2005) 761-787, transformed here
//!   with `a = alpha Gamma^-1`, `C = diag(1/gamma) - Gamma^-1`, `m = b Gamma^-1`.
//! - **Rodas4** (Hairer & Wanner): six stages, order 4 with an embedded order-3 solution,
//!   stiffly accurate and L-stable, `gamma = 1/4`. The coefficients of the code RODAS
//!   (`rodas.f`, `METH = 1`) in the transformed form, from E. Hairer, G. Wanner, Solving
//!   ODEs II, 2nd ed., sec VI.4 (Table 4.1's method "RODAS"): stage 6 sits at
//!   `Y5 + u5`, the solution is `Y6 + u6`, the error estimate `u6`. Two fewer stages
//!   than Rodas5P, for loose tolerances (measured on the fin in `docs/solver.md`).

/// Largest number of stages of the tableaus stored here.
pub(crate) const MAX_STAGES: usize = 8;

/// A Rosenbrock tableau in the transformed form.
#[derive(Debug, Clone)]
pub(crate) struct RosenbrockTableau {
    /// Name for documentation and reports.
    pub(crate) name: &'static str,
    pub(crate) stages: usize,
    /// Diagonal entry `gamma` of the stage matrix.
    pub(crate) gamma: f64,
    /// Stage coefficients `a_ij` (strictly lower).
    pub(crate) a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Coupling coefficients `c_ij` (strictly lower).
    pub(crate) c: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Stage times `alpha_i`.
    pub(crate) alpha: [f64; MAX_STAGES],
    /// Weights `gamma_i` of `h f_t`.
    pub(crate) gamma_sum: [f64; MAX_STAGES],
    /// Solution weights `m_i`.
    pub(crate) m: [f64; MAX_STAGES],
    /// Error weights `e_i = m_i - m_hat_i`.
    pub(crate) e: [f64; MAX_STAGES],
    /// Order with the exact Jacobian.
    pub(crate) order: usize,
    /// Order of the embedded solution.
    pub(crate) embedded_order: usize,
    /// Order kept with an arbitrary `W` (the W-method order).
    pub(crate) w_order: usize,
}

impl RosenbrockTableau {
    /// Rodas5P (Steinebach 2023), transformed coefficients as published.
    pub(crate) fn rodas5p() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let rows_a: [&[f64]; 5] = [
            &[3.0],
            &[2.849394379747939, 0.45842242204463923],
            &[-6.954028509809101, 2.489845061869568, -10.358996098473584],
            &[
                2.8029986275628964,
                0.5072464736228206,
                -0.3988312541770524,
                -0.04721187230404641,
            ],
            &[
                -7.502846399306121,
                2.561846144803919,
                -11.627539656261098,
                -0.18268767659942256,
                0.030198172008377946,
            ],
        ];
        for (i, r) in rows_a.iter().enumerate() {
            a[i + 1][..r.len()].copy_from_slice(r);
        }
        // Stages 7 and 8 sit at Y6 + u6 and Y6 + u6 + u7; the solution is Y8 + u8 and the
        // embedded (order 4) solution is Y8, so the error estimate is u8.
        a[6] = a[5];
        a[6][5] = 1.0;
        a[7] = a[6];
        a[7][6] = 1.0;
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        let rows_c: [&[f64]; 7] = [
            &[-14.155112264123755],
            &[-17.97296035885952, -2.859693295451294],
            &[147.12150275711716, -1.41221402718213, 71.68940251302358],
            &[
                165.43517024871676,
                -0.4592823456491126,
                42.90938336958603,
                -5.961986721573306,
            ],
            &[
                24.854864614690072,
                -3.0009227002832186,
                47.4931110020768,
                5.5814197821558125,
                -0.6610691825249471,
            ],
            &[
                30.91273214028599,
                -3.1208243349937974,
                77.79954646070892,
                34.28646028294783,
                -19.097331116725623,
                -28.087943162872662,
            ],
            &[
                37.80277123390563,
                -3.2571969029072276,
                112.26918849496327,
                66.9347231244047,
                -40.06618937091002,
                -54.66780262877968,
                -9.48861652309627,
            ],
        ];
        for (i, r) in rows_c.iter().enumerate() {
            c[i + 1][..r.len()].copy_from_slice(r);
        }
        let alpha = [
            0.0,
            0.6358126895828704,
            0.4095798393397535,
            0.9769306725060716,
            0.4288403609558664,
            1.0,
            1.0,
            1.0,
        ];
        let gamma_sum = [
            0.21193756319429014,
            -0.42387512638858027,
            -0.3384627126235924,
            1.8046452872882734,
            2.325825639765069,
            0.0,
            0.0,
            0.0,
        ];
        let mut m = a[7];
        m[7] = 1.0;
        let mut e = [0.0; MAX_STAGES];
        e[7] = 1.0;
        Self {
            name: "Rodas5P",
            stages: 8,
            gamma: 0.21193756319429014,
            a,
            c,
            alpha,
            gamma_sum,
            m,
            e,
            order: 5,
            embedded_order: 4,
            w_order: 2,
        }
    }

    /// Rodas4 (Hairer & Wanner, code RODAS), transformed coefficients as published.
    pub(crate) fn rodas4() -> Self {
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let rows_a: [&[f64]; 4] = [
            &[1.544],
            &[0.9466785280815826, 0.2557011698983284],
            &[3.314825187068521, 2.896124015972201, 0.9986419139977817],
            &[
                1.221224509226641,
                6.019134481288629,
                12.53708332932087,
                -0.687886036105895,
            ],
        ];
        for (i, r) in rows_a.iter().enumerate() {
            a[i + 1][..r.len()].copy_from_slice(r);
        }
        // Stage 6 at Y5 + u5; the solution is Y6 + u6, so the error estimate is u6.
        a[5] = a[4];
        a[5][4] = 1.0;
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        let rows_c: [&[f64]; 5] = [
            &[-5.6688],
            &[-2.430093356833875, -0.2063599157091915],
            &[-0.1073529058151375, -9.594562251023355, -20.47028614809616],
            &[
                7.496443313967647,
                -10.24680431464352,
                -33.99990352819905,
                11.7089089320616,
            ],
            &[
                8.083246795921522,
                -7.981132988064893,
                -31.52159432874371,
                16.31930543123136,
                -6.058818238834054,
            ],
        ];
        for (i, r) in rows_c.iter().enumerate() {
            c[i + 1][..r.len()].copy_from_slice(r);
        }
        let alpha = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0, 0.0, 0.0];
        let gamma_sum = [
            0.25,
            -0.1043,
            0.1035,
            -0.03620000000000023,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        let mut m = a[5];
        m[5] = 1.0;
        let mut e = [0.0; MAX_STAGES];
        e[5] = 1.0;
        Self {
            name: "Rodas4",
            stages: 6,
            gamma: 0.25,
            a,
            c,
            alpha,
            gamma_sum,
            m,
            e,
            order: 4,
            embedded_order: 3,
            // Not a W-method: with an inexact W it drops to low order, so `f_t` is
            // refreshed at every step as for Rodas5P.
            w_order: 1,
        }
    }

    /// ROS34PW2 (Rang & Angermann 2005), published coefficients transformed.
    pub(crate) fn ros34pw2() -> Self {
        let g = 4.358_665_215_084_590_0e-1;
        let (alpha, gamma_full, b, b_hat) = ros34pw2_published();
        let s = 4;
        // Inverse of the lower-triangular Gamma, column by column by forward substitution.
        let mut ginv = [[0.0; 4]; 4];
        for j in 0..s {
            for i in j..s {
                let mut rhs = if i == j { 1.0 } else { 0.0 };
                for k in j..i {
                    rhs -= gamma_full[i][k] * ginv[k][j];
                }
                ginv[i][j] = rhs / gamma_full[i][i];
            }
        }
        let mut a = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut c = [[0.0; MAX_STAGES]; MAX_STAGES];
        let mut alpha_sum = [0.0; MAX_STAGES];
        let mut gamma_sum = [0.0; MAX_STAGES];
        for i in 0..s {
            for j in 0..i {
                a[i][j] = (0..s).map(|k| alpha[i][k] * ginv[k][j]).sum();
                c[i][j] = -ginv[i][j];
            }
            alpha_sum[i] = alpha[i].iter().sum();
            gamma_sum[i] = gamma_full[i].iter().sum();
        }
        let mut m = [0.0; MAX_STAGES];
        let mut e = [0.0; MAX_STAGES];
        for j in 0..s {
            m[j] = (0..s).map(|i| b[i] * ginv[i][j]).sum();
            let m_hat: f64 = (0..s).map(|i| b_hat[i] * ginv[i][j]).sum();
            e[j] = m[j] - m_hat;
        }
        Self {
            name: "ROS34PW2",
            stages: s,
            gamma: g,
            a,
            c,
            alpha: alpha_sum,
            gamma_sum,
            m,
            e,
            order: 3,
            embedded_order: 2,
            w_order: 3,
        }
    }
}

/// ROS34PW2 as printed: `alpha` (strictly lower), `Gamma` (lower, diagonal `gamma`), `b`
/// and `b_hat`.
#[allow(clippy::type_complexity)]
fn ros34pw2_published() -> ([[f64; 4]; 4], [[f64; 4]; 4], [f64; 4], [f64; 4]) {
    let g = 4.358_665_215_084_590_0e-1;
    let alpha = [
        [0.0, 0.0, 0.0, 0.0],
        [8.717_330_430_169_180_1e-1, 0.0, 0.0, 0.0],
        [
            8.445_706_001_536_942_3e-1,
            -1.129_906_423_648_418_5e-1,
            0.0,
            0.0,
        ],
        [0.0, 0.0, 1.0, 0.0],
    ];
    let gamma_full = [
        [g, 0.0, 0.0, 0.0],
        [-8.717_330_430_169_180_1e-1, g, 0.0, 0.0],
        [
            -9.033_805_701_304_408_2e-1,
            5.418_067_238_809_532_6e-2,
            g,
            0.0,
        ],
        [
            2.421_238_070_609_534_6e-1,
            -1.223_250_583_904_514_7,
            5.452_602_553_351_021_4e-1,
            g,
        ],
    ];
    let b = [
        2.421_238_070_609_534_6e-1,
        -1.223_250_583_904_514_7,
        1.545_260_255_335_102_0,
        4.358_665_215_084_590_0e-1,
    ];
    let b_hat = [
        3.781_090_314_581_936_9e-1,
        -9.604_229_221_242_317_8e-2,
        0.5,
        2.179_332_607_542_295_0e-1,
    ];
    (alpha, gamma_full, b, b_hat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ros34pw2_satisfies_its_order_conditions() {
        // Conditions on the printed coefficients (Hairer & Wanner II, table IV.7.1): they
        // check the transcription of the table and its transformation.
        let (alpha, gamma_full, b, _) = ros34pw2_published();
        let t = RosenbrockTableau::ros34pw2();
        let g = t.gamma;
        let sum_b: f64 = b.iter().sum();
        assert!((sum_b - 1.0).abs() < 1e-14, "sum b = {sum_b}");
        // Order 2 with the exact Jacobian: sum b_i beta_i' = 1/2 - gamma.
        let beta_p: Vec<f64> = (0..4).map(|i| t.alpha[i] + t.gamma_sum[i] - g).collect();
        let o2: f64 = (0..4).map(|i| b[i] * beta_p[i]).sum();
        assert!((o2 - (0.5 - g)).abs() < 1e-14, "order 2: {o2}");
        // Order 3: sum b_i alpha_i^2 = 1/3 and sum b_i beta_ij beta_j' = 1/6 - gamma + gamma^2.
        let o3a: f64 = (0..4).map(|i| b[i] * t.alpha[i] * t.alpha[i]).sum();
        assert!((o3a - 1.0 / 3.0).abs() < 1e-14, "order 3a: {o3a}");
        let o3b: f64 = (0..4)
            .map(|i| {
                b[i] * (0..i)
                    .map(|j| (alpha[i][j] + gamma_full[i][j]) * beta_p[j])
                    .sum::<f64>()
            })
            .sum();
        assert!(
            (o3b - (1.0 / 6.0 - g + g * g)).abs() < 1e-14,
            "order 3b: {o3b}"
        );
        // W-method conditions of order 2 (the Jacobian terms vanish on their own):
        // sum b_i alpha_i = 1/2 and sum b_i gamma_i = 0.
        let w1: f64 = (0..4).map(|i| b[i] * t.alpha[i]).sum();
        assert!((w1 - 0.5).abs() < 1e-14, "W order 2 (alpha): {w1}");
        let w2: f64 = (0..4).map(|i| b[i] * t.gamma_sum[i]).sum();
        assert!(w2.abs() < 1e-14, "W order 2 (gamma): {w2}");
        // Stiff accuracy in transformed form: m_j = a_sj for j < s and m_s = 1.
        for j in 0..3 {
            assert!((t.m[j] - t.a[3][j]).abs() < 1e-12, "m[{j}]");
        }
        assert!((t.m[3] - 1.0).abs() < 1e-12);
    }

    /// Applies one step of the tableau to the scalar `y' = lambda y` (exact Jacobian):
    /// returns the stability functions `(R(z), R_hat(z))` at `z = h lambda`.
    fn stability(t: &RosenbrockTableau, z: f64) -> (f64, f64) {
        // With h = 1, W = lambda = z: (1/gamma - z) u_i = z (1 + sum a_ij u_j) + sum c_ij u_j.
        let mut u = [0.0; MAX_STAGES];
        for i in 0..t.stages {
            let y: f64 = 1.0 + (0..i).map(|j| t.a[i][j] * u[j]).sum::<f64>();
            let r = z * y + (0..i).map(|j| t.c[i][j] * u[j]).sum::<f64>();
            u[i] = r / (1.0 / t.gamma - z);
        }
        let y1 = 1.0 + (0..t.stages).map(|i| t.m[i] * u[i]).sum::<f64>();
        let err: f64 = (0..t.stages).map(|i| t.e[i] * u[i]).sum();
        (y1, y1 - err)
    }

    #[test]
    fn both_schemes_are_l_stable_and_rodas5p_estimate_too() {
        for t in [
            RosenbrockTableau::rodas5p(),
            RosenbrockTableau::ros34pw2(),
            RosenbrockTableau::rodas4(),
        ] {
            // Consistency: a tiny step reproduces exp(z).
            let (r, rh) = stability(&t, -1e-3);
            assert!((r - (-1e-3_f64).exp()).abs() < 1e-12, "{}: R", t.name);
            assert!((rh - (-1e-3_f64).exp()).abs() < 1e-9, "{}: R_hat", t.name);
            // L-stability: R(-inf) = 0 and |R| <= 1 along the negative axis.
            let (r, rh) = stability(&t, -1e12);
            assert!(r.abs() < 1e-9, "{}: R(-inf) = {r}", t.name);
            for k in 0..60 {
                let z = -(10f64).powf(-3.0 + 0.25 * k as f64);
                let (r, _) = stability(&t, z);
                assert!(r.abs() <= 1.0 + 1e-12, "{}: |R({z})| = {}", t.name, r.abs());
            }
            match t.name {
                "Rodas5P" | "Rodas4" => {
                    assert!(rh.abs() < 1e-9, "{}: R_hat(-inf) = {rh}", t.name)
                }
                _ => assert!(
                    (rh.abs() - 0.48).abs() < 0.01,
                    "ROS34PW2: R_hat(-inf) = {rh}"
                ),
            }
        }
    }

    #[test]
    fn rodas4_is_stiffly_accurate_and_of_order_4() {
        let t = RosenbrockTableau::rodas4();
        // y_new = Y6 + u6 and the embedded solution is Y6.
        for j in 0..5 {
            assert_eq!(t.m[j], t.a[5][j]);
        }
        assert_eq!(t.m[5], 1.0);
        assert_eq!(t.gamma_sum[0], t.gamma);
        // exp(z) - R(z) = O(z^5): R(z) matches the Taylor series to z^4 (and R_hat to z^3).
        for z in [-1e-2_f64, 1e-2] {
            let (r, rh) = stability(&t, z);
            assert!((r - z.exp()).abs() < 3.0 * z.abs().powi(5), "R({z})");
            assert!((rh - z.exp()).abs() < 3.0 * z.abs().powi(4), "R_hat({z})");
        }
    }

    #[test]
    fn rodas5p_is_stiffly_accurate() {
        let t = RosenbrockTableau::rodas5p();
        // y_new = Y8 + u8 and the embedded solution is Y8.
        for j in 0..7 {
            assert_eq!(t.m[j], t.a[7][j]);
        }
        assert_eq!(t.m[7], 1.0);
        assert_eq!(t.e.iter().sum::<f64>(), 1.0);
        // The first-stage weight of h f_t is gamma, as for every Rosenbrock method.
        assert_eq!(t.gamma_sum[0], t.gamma);
    }
}
