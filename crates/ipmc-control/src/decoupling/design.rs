//! Design of the non-interacting controller of ch 6.2 from a given plant:
//!
//! `u = D e` (eq 6.7), `e = r - y` (eq 6.8), closed loop `(I + G D)^{-1} G D` (eq 6.9, 6.12)
//! set equal to a diagonal `Q = diag(q11, q22)` (eq 6.10-6.11), which gives
//! `D = G^{-1} Q (I - Q)^{-1}` (eq 6.13) and, for `G21 = 0`, the entries of eq 6.14:
//! `d11 = G22 q11/(Delta (1 - q11))`, `d12 = -G12 q22/(Delta (1 - q22))`, `d21 = 0`,
//! `d22 = G11 q22/(Delta (1 - q22))`, `Delta = G11 G22`.
//!
//! `Q (I - Q)^{-1}` is formed as `n/(d - n)` per channel, exactly (eq 6.16-6.17 with
//! `omega_n^2 = 2`, `zeta = 1` give `2/(s (s + 2 sqrt 2))`); `G^{-1}` through the adjugate; each
//! product is cancelled to its minimal form (the `s` of G12's numerator cancels the integrator
//! of `q22/(1 - q22)` in d12). Then every `d_ij` is checked to be proper (eq 6.15), and `D` is
//! realized as one minimal state space.
//!
//! The design inverts the plant, so it refuses plants it cannot invert safely: an unstable
//! pole or a right-half-plane transmission zero of `G` would become an unstable hidden mode.

use crate::error::ControlError;
use crate::lti::{Poly, StateSpace, Tf, TfMatrix, C64, MINREAL_TOL};
use crate::plant::{LinearPlant, TfConfig};
use serde::{Deserialize, Serialize};

fn omega_sq() -> f64 {
    2.0
}

fn zeta() -> f64 {
    1.0
}

/// The desired closed-loop response of one channel, `q_ii` of eq 6.11.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DesiredResponseConfig {
    /// `omega_n^2/(s^2 + 2 zeta omega_n s + omega_n^2)` (eq 6.16).
    SecondOrder {
        /// `omega_n^2`, rad^2/s^2. Default 2 (eq 6.17).
        #[serde(default = "omega_sq")]
        omega_n_sq_rad2_per_s2: f64,
        /// Damping ratio `zeta`. Default 1 (eq 6.17).
        #[serde(default = "zeta")]
        damping_ratio: f64,
    },
    /// Any transfer function (descending coefficients); it must be proper, with a relative
    /// degree large enough to make every `d_ij` proper, and `q(0) = 1` for zero steady error.
    TransferFunction(TfConfig),
}

impl Default for DesiredResponseConfig {
    fn default() -> Self {
        DesiredResponseConfig::SecondOrder {
            omega_n_sq_rad2_per_s2: omega_sq(),
            damping_ratio: zeta(),
        }
    }
}

impl DesiredResponseConfig {
    /// The transfer function `q(s)`; `field` names the section in errors.
    pub fn tf(&self, field: &str) -> Result<Tf, ControlError> {
        match self {
            DesiredResponseConfig::SecondOrder {
                omega_n_sq_rad2_per_s2: w2,
                damping_ratio: z,
            } => {
                crate::error::require_positive(
                    &format!("{field}.second_order.omega_n_sq_rad2_per_s2"),
                    *w2,
                )?;
                crate::error::require_positive(&format!("{field}.second_order.damping_ratio"), *z)?;
                let wn = w2.sqrt();
                Tf::from_descending(&[*w2], &[1.0, 2.0 * z * wn, *w2])
            }
            DesiredResponseConfig::TransferFunction(c) => {
                let f = format!("{field}.transfer_function");
                for (n, v) in [("num", &c.num), ("den", &c.den)] {
                    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                        return Err(ControlError::invalid(
                            format!("{f}.{n}"),
                            format!("{v:?}"),
                            "give finite coefficients in descending powers of s",
                        ));
                    }
                }
                let q = Tf::from_descending(&c.num, &c.den).map_err(|_| {
                    ControlError::invalid(
                        format!("{f}.den"),
                        format!("{:?}", c.den),
                        "the denominator must not be zero",
                    )
                })?;
                if !q.is_proper() {
                    return Err(ControlError::NotProper {
                        name: f,
                        num_degree: q.num().degree().unwrap_or(0),
                        den_degree: q.den().degree().unwrap_or(0),
                        hint: "a desired closed-loop response must be proper; eq 6.16's second-order form is the lowest order that gives a proper controller for the seed's plant".into(),
                    });
                }
                if !q.den().is_hurwitz() {
                    return Err(ControlError::invalid(
                        format!("{f}.den"),
                        format!("{:?}", c.den),
                        "the desired closed loop must be stable (all poles in the left half plane)",
                    ));
                }
                Ok(q)
            }
        }
    }
}

/// The result of the design: `Q`, the loop shapes `q/(1 - q)`, `D(s)` and its realization.
#[derive(Debug, Clone)]
pub struct DecouplingDesign {
    /// `q11`, `q22`.
    pub q: [Tf; 2],
    /// `q_ii/(1 - q_ii)`.
    pub loop_shape: [Tf; 2],
    /// `D(s)` (eq 6.13-6.14), entries cancelled to minimal form.
    pub d: TfMatrix,
    /// A minimal continuous-time realization of `D` (input `e`, output `u`).
    pub realization: StateSpace,
}

/// Roots in the closed right half plane, except those at the origin.
fn unstable(roots: &[C64]) -> Option<C64> {
    roots
        .iter()
        .copied()
        .find(|r| r.re >= -1e-12 && r.norm() > ORIGIN_TOL)
}

/// A root this close to the origin is an integrator (an identified heading often is one:
/// "the heading angle maintains a constant slope", ch 6.1.3).
const ORIGIN_TOL: f64 = 1e-6;

fn has_origin_root(roots: &[C64]) -> bool {
    roots.iter().any(|r| r.norm() <= ORIGIN_TOL)
}

/// Designs `D = G^{-1} Q (I - Q)^{-1}` for `plant`; `field` names the controller section.
pub fn design(
    plant: &LinearPlant,
    q11: &Tf,
    q22: &Tf,
    field: &str,
) -> Result<DecouplingDesign, ControlError> {
    let name = "decoupling";
    for (i, q) in [q11, q22].iter().enumerate() {
        if !q.is_proper() {
            return Err(ControlError::NotProper {
                name: format!("q{0}{0}", i + 1),
                num_degree: q.num().degree().unwrap_or(0),
                den_degree: q.den().degree().unwrap_or(0),
                hint: "a desired closed-loop response must be proper".into(),
            });
        }
    }
    let g = plant.tf();
    // A plant integrator is allowed when both loop shapes have one (q(0) = 1): the pole of
    // G at the origin then cancels the integrator of q/(1 - q) inside D, not in the loop.
    let integrating_q = [q11, q22].iter().all(|q| (q.dc_gain() - 1.0).abs() < 1e-9);
    for i in 0..2 {
        for j in 0..2 {
            if has_origin_root(&g.get(i, j).poles()) && !integrating_q {
                return Err(ControlError::design(
                    name,
                    format!("plant entry G{}{} has a pole at the origin; the desired responses must have unit steady-state gain (q(0) = 1) so that D does not cancel it with a zero", i + 1, j + 1),
                ));
            }
            if let Some(p) = unstable(&g.get(i, j).poles()) {
                return Err(ControlError::design(
                    name,
                    format!("plant entry G{}{} has the pole {p:.4} outside the open left half plane; D = G^-1 Q (I - Q)^-1 would cancel it with a zero and leave an unstable hidden mode", i + 1, j + 1),
                ));
            }
        }
    }
    let det = g.det2()?;
    if det.is_zero() {
        return Err(ControlError::Singular {
            name: format!("{field}.plant"),
            reason: "G11 G22 - G12 G21 is zero, so G has no inverse".into(),
        });
    }
    if let Some(z) = unstable(&det.zeros()) {
        return Err(ControlError::design(
            name,
            format!("the plant has the transmission zero {z:.4} (a zero of G11 G22 - G12 G21) outside the open left half plane; inverting G would put an unstable pole into D"),
        ));
    }
    let ginv = g.inverse2("G")?;
    let k1 = q11.closed_to_open_loop("q11")?;
    let k2 = q22.closed_to_open_loop("q22")?;
    let loop_shape = [k1.clone(), k2.clone()];
    let mut entries = Vec::with_capacity(4);
    for i in 0..2 {
        for (j, k) in loop_shape.iter().enumerate() {
            let a = ginv.get(i, j);
            let d = if a.is_zero() { Tf::zero() } else { a.mul(k) };
            if !d.is_proper() {
                let need = -(0..2)
                    .filter_map(|r| ginv.get(r, j).relative_degree())
                    .min()
                    .unwrap_or(0);
                let have = [q11, q22][j].relative_degree().unwrap_or(0);
                let resp = if j == 0 {
                    "speed_response"
                } else {
                    "heading_response"
                };
                return Err(ControlError::NotProper {
                    name: format!("d{}{} (from {field}.{resp})", i + 1, j + 1),
                    num_degree: d.num().degree().unwrap_or(0),
                    den_degree: d.den().degree().unwrap_or(0),
                    hint: format!(
                        "q{0}{0} has relative degree {have}, but this plant needs at least {need} (column {0} of G^-1 has relative degree {1}); use a q{0}{0} of higher order, such as the second-order form of eq 6.16",
                        j + 1,
                        -need
                    ),
                });
            }
            entries.push(d);
        }
    }
    let d = TfMatrix::new(2, 2, entries)?;
    let realization = StateSpace::from_tf_matrix(&d, "D")?.minimal(MINREAL_TOL);
    Ok(DecouplingDesign {
        q: [q11.clone(), q22.clone()],
        loop_shape,
        d,
        realization,
    })
}

impl DecouplingDesign {
    /// The entries of D as text, for reports (compare eq 6.18).
    pub fn describe(&self) -> String {
        let mut out = String::new();
        for i in 0..2 {
            for j in 0..2 {
                let e = self.d.get(i, j);
                out.push_str(&format!(
                    "d{}{} = {}\n",
                    i + 1,
                    j + 1,
                    if e.is_zero() { "0".into() } else { factored(e) }
                ));
            }
        }
        out
    }
}

/// `k (num)/(den)` with the denominator's factor `s` shown, in the style of eq 6.18.
fn factored(g: &Tf) -> String {
    let lead = g.den().leading();
    let num = g.num().scale(1.0 / lead);
    let den = g.den().scale(1.0 / lead);
    let zs = den.zero_roots();
    let rest = Poly::from_ascending(den.ascending()[zs..].to_vec());
    let s_part = match zs {
        0 => String::new(),
        1 => " s".to_string(),
        k => format!(" s^{k}"),
    };
    format!("({}) / (({}){s_part})", num.pretty(), rest.pretty())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::NamedPlant;

    fn seed_design() -> DecouplingDesign {
        let q = DesiredResponseConfig::default().tf("q").unwrap();
        design(&NamedPlant::SeedEq8_2.plant(), &q, &q, "controller").unwrap()
    }

    #[test]
    fn entries_match_corrected_eq_6_18() {
        let d = seed_design();
        let r2 = 2.0 * 2f64.sqrt();
        // d11 = 2 (12.3 s^2 + 7.8955 s + 1) / (0.002176 s (s + 2 sqrt 2)).
        let d11 = Tf::new(
            Poly::from_descending(&[12.3, 7.8955, 1.0]).scale(2.0 / 0.002176),
            Poly::from_descending(&[1.0, r2, 0.0]),
        )
        .unwrap();
        // d12 = 2 (0.00094248/0.002176) (s^2 + 0.5738 s + 0.08212)(12.3 s^2 + 7.8955 s + 1)
        //       / ((s^2 + 0.5 s + 0.3948)(0.1098 s^2 + 0.34335 s + 0.092716)).
        let n12 = Poly::from_descending(&[1.0, 0.5738, 0.08212])
            .mul(&Poly::from_descending(&[12.3, 7.8955, 1.0]))
            .scale(2.0 * 0.00094248 / 0.002176);
        let d12den = Poly::from_descending(&[1.0, 0.5, 0.3948]).mul(
            &Poly::from_descending(&[0.1098, 0.03278]).mul(&Poly::from_descending(&[1.0, r2])),
        );
        let d12 = Tf::new(n12, d12den).unwrap();
        // d22 = 2 (s^2 + 0.5738 s + 0.08212) / ((0.1098 s + 0.03278) s (s + 2 sqrt 2)).
        let d22 = Tf::new(
            Poly::from_descending(&[1.0, 0.5738, 0.08212]).scale(2.0),
            Poly::from_descending(&[0.1098, 0.03278]).mul(&Poly::from_descending(&[1.0, r2, 0.0])),
        )
        .unwrap();
        for s in [C64::new(0.1, 0.5), C64::new(-1.0, 2.0), C64::new(4.0, 0.0)] {
            for (got, want) in [
                (d.d.get(0, 0), &d11),
                (d.d.get(0, 1), &d12),
                (d.d.get(1, 1), &d22),
            ] {
                let (g, w) = (got.eval(s), want.eval(s));
                assert!(
                    (g - w).norm() < 1e-8 * w.norm(),
                    "{} vs {}",
                    got.pretty(),
                    want.pretty()
                );
            }
        }
        assert!(d.d.get(1, 0).is_zero());
        // Orders: d11 2, d12 4 (after the s cancels), d22 3; D minimal of order 7.
        assert_eq!(d.d.get(0, 1).den().degree(), Some(4));
        assert_eq!(d.realization.order(), 7);
        // Closed loop G D (I + G D)^-1 = Q at any frequency.
        let g = NamedPlant::SeedEq8_2.plant();
        for s in [C64::new(0.0, 0.3), C64::new(0.0, 2.0)] {
            let l = g.tf().eval(s) * d.realization.eval(s).unwrap();
            let id = nalgebra::DMatrix::<C64>::identity(2, 2);
            let t = (&id + &l).lu().solve(&l).unwrap();
            let q = d.q[0].eval(s);
            assert!((t[(0, 0)] - q).norm() < 1e-8 && (t[(1, 1)] - q).norm() < 1e-8);
            assert!(t[(0, 1)].norm() < 1e-8 && t[(1, 0)].norm() < 1e-8);
        }
    }

    #[test]
    fn first_order_q_is_refused_as_non_proper() {
        let q1 = DesiredResponseConfig::TransferFunction(TfConfig {
            num: vec![1.0],
            den: vec![1.0, 1.0],
        })
        .tf("controller.speed_response")
        .unwrap();
        let q2 = DesiredResponseConfig::default().tf("q").unwrap();
        let err = design(&NamedPlant::SeedEq8_2.plant(), &q1, &q2, "controller")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("d11") && err.contains("not proper") && err.contains("at least 2"),
            "{err}"
        );
        let improper = DesiredResponseConfig::TransferFunction(TfConfig {
            num: vec![1.0, 0.0, 1.0],
            den: vec![1.0, 1.0],
        });
        let err = improper
            .tf("controller.heading_response")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("controller.heading_response.transfer_function")
                && err.contains("not proper"),
            "{err}"
        );
    }

    #[test]
    fn non_minimum_phase_plant_is_refused() {
        let mut cfg = NamedPlant::SeedEq8_2.config();
        cfg.g22.num = vec![0.1098, -0.03278];
        let plant = LinearPlant::from_config(&cfg, "plant").unwrap();
        let q = DesiredResponseConfig::default().tf("q").unwrap();
        let err = design(&plant, &q, &q, "controller")
            .unwrap_err()
            .to_string();
        assert!(err.contains("transmission zero"), "{err}");
    }
}

#[cfg(test)]
mod integrator_tests {
    use super::*;
    use crate::plant::NamedPlant;

    #[test]
    fn integrating_heading_plant_is_accepted_and_decoupled() {
        // G22 = (0.275 s + 0.0024)/(s (s + 1.27)): the heading integrates the bias.
        let mut cfg = NamedPlant::SeedEq8_2.config();
        cfg.g22 = TfConfig {
            num: vec![0.275, 0.0024],
            den: vec![1.0, 1.27, 0.0],
        };
        let plant = LinearPlant::from_config(&cfg, "plant").unwrap();
        let q = DesiredResponseConfig::default().tf("q").unwrap();
        let d = design(&plant, &q, &q, "controller").unwrap();
        // The plant's integrator replaces the controller's: d22 has no pole at the origin.
        assert_eq!(
            d.d.get(1, 1).den().zero_roots(),
            0,
            "{}",
            d.d.get(1, 1).pretty()
        );
        for s in [C64::new(0.0, 0.4), C64::new(0.0, 3.0)] {
            let l = plant.tf().eval(s) * d.realization.eval(s).unwrap();
            let id = nalgebra::DMatrix::<C64>::identity(2, 2);
            let t = (&id + &l).lu().solve(&l).unwrap();
            assert!((t[(1, 1)] - q.eval(s)).norm() < 1e-8 && t[(0, 1)].norm() < 1e-8);
        }
    }
}
