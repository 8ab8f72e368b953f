//! Continuous-time SISO transfer functions `num(s)/den(s)`: the entries of the plant of
//! eq 6.6/8.1 and of the decoupling controller of eq 6.14, with the algebra the designs
//! need (products, sums, inverses, properness, pole-zero cancellation).

use super::poly::{Poly, C64};
use crate::error::ControlError;

/// A rational transfer function `num(s)/den(s)` with a nonzero denominator.
#[derive(Debug, Clone, PartialEq)]
pub struct Tf {
    num: Poly,
    den: Poly,
}

/// Relative tolerance under which a pole and a zero are taken to cancel.
pub const CANCEL_TOL: f64 = 1e-6;

impl Tf {
    /// Builds `num/den`; fails on a zero denominator.
    pub fn new(num: Poly, den: Poly) -> Result<Self, ControlError> {
        if den.is_zero() {
            return Err(ControlError::ZeroDenominator {
                name: "transfer function".into(),
            });
        }
        Ok(Tf { num, den })
    }

    /// Builds from descending coefficients, as the seed prints them.
    pub fn from_descending(num: &[f64], den: &[f64]) -> Result<Self, ControlError> {
        Tf::new(Poly::from_descending(num), Poly::from_descending(den))
    }

    /// The zero transfer function (for G21 of eq 6.6).
    pub fn zero() -> Self {
        Tf {
            num: Poly::zero(),
            den: Poly::constant(1.0),
        }
    }

    /// A static gain.
    pub fn gain(k: f64) -> Self {
        Tf {
            num: Poly::constant(k),
            den: Poly::constant(1.0),
        }
    }

    /// The numerator.
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// The denominator.
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// True when the numerator is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.num.is_zero()
    }

    /// Degree of the denominator minus degree of the numerator; `None` for the zero
    /// transfer function (whose relative degree is infinite).
    pub fn relative_degree(&self) -> Option<i64> {
        let dn = self.num.degree()? as i64;
        let dd = self.den.degree().unwrap_or(0) as i64;
        Some(dd - dn)
    }

    /// Proper: bounded at high frequency (`deg num <= deg den`).
    pub fn is_proper(&self) -> bool {
        self.relative_degree().is_none_or(|r| r >= 0)
    }

    /// Strictly proper: vanishes at high frequency.
    pub fn is_strictly_proper(&self) -> bool {
        self.relative_degree().is_none_or(|r| r >= 1)
    }

    /// The high-frequency gain `lim s^r G(s)` with `r` the relative degree (the ratio of
    /// leading coefficients); zero for the zero transfer function.
    pub fn high_frequency_gain(&self) -> f64 {
        if self.is_zero() {
            0.0
        } else {
            self.num.leading() / self.den.leading()
        }
    }

    /// The frequency response at a complex point.
    pub fn eval(&self, s: C64) -> C64 {
        self.num.eval_complex(s) / self.den.eval_complex(s)
    }

    /// The steady-state gain `G(0)` (infinite for a pole at the origin).
    pub fn dc_gain(&self) -> f64 {
        let n = self.num.eval(0.0);
        let d = self.den.eval(0.0);
        if n == 0.0 {
            0.0
        } else {
            n / d
        }
    }

    /// The poles (roots of the denominator).
    pub fn poles(&self) -> Vec<C64> {
        self.den.roots()
    }

    /// The zeros (roots of the numerator).
    pub fn zeros(&self) -> Vec<C64> {
        self.num.roots()
    }

    /// The product `self * other`, with common poles and zeros cancelled.
    pub fn mul(&self, other: &Tf) -> Tf {
        Tf {
            num: self.num.mul(&other.num),
            den: self.den.mul(&other.den),
        }
        .minreal(CANCEL_TOL)
    }

    /// The sum `self + other`, with common poles and zeros cancelled.
    pub fn add(&self, other: &Tf) -> Tf {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        if self.den == other.den {
            return Tf {
                num: self.num.add(&other.num),
                den: self.den.clone(),
            }
            .minreal(CANCEL_TOL);
        }
        Tf {
            num: self.num.mul(&other.den).add(&other.num.mul(&self.den)),
            den: self.den.mul(&other.den),
        }
        .minreal(CANCEL_TOL)
    }

    /// The difference `self - other`.
    pub fn sub(&self, other: &Tf) -> Tf {
        self.add(&other.neg())
    }

    /// The negation `-self`.
    pub fn neg(&self) -> Tf {
        Tf {
            num: self.num.scale(-1.0),
            den: self.den.clone(),
        }
    }

    /// Multiplies by a constant.
    pub fn scale(&self, k: f64) -> Tf {
        Tf {
            num: self.num.scale(k),
            den: self.den.clone(),
        }
    }

    /// The inverse `den/num`; fails for the zero transfer function.
    pub fn inv(&self, name: &str) -> Result<Tf, ControlError> {
        if self.is_zero() {
            return Err(ControlError::Singular {
                name: name.to_string(),
                reason: "the transfer function is zero and has no inverse".into(),
            });
        }
        Ok(Tf {
            num: self.den.clone(),
            den: self.num.clone(),
        })
    }

    /// `q/(1 - q)` computed as `n/(d - n)`, exactly, without forming `1 - q`: the loop
    /// transfer function that closes to `q` under unit feedback (the factor
    /// `Q (I - Q)^{-1}` of eq 6.13, one diagonal entry at a time).
    pub fn closed_to_open_loop(&self, name: &str) -> Result<Tf, ControlError> {
        let den = self.den.sub(&self.num).trimmed(1e-12);
        if den.is_zero() {
            return Err(ControlError::Singular {
                name: name.to_string(),
                reason: "q(s) = 1, so I - Q is singular".into(),
            });
        }
        Ok(Tf {
            num: self.num.clone(),
            den,
        }
        .minreal(CANCEL_TOL))
    }

    /// Cancels poles and zeros closer than `rel_tol` (relative to their magnitude, at least
    /// an absolute `rel_tol`), and normalizes the denominator to be monic.
    pub fn minreal(&self, rel_tol: f64) -> Tf {
        if self.num.is_zero() {
            return Tf::zero();
        }
        let zn = self.num.zero_roots();
        let zd = self.den.zero_roots();
        let common_s = zn.min(zd);
        // Exact factors of s cancel exactly; the other roots are matched numerically.
        let num_rest = Poly::from_ascending(self.num.ascending()[common_s..].to_vec());
        let den_rest = Poly::from_ascending(self.den.ascending()[common_s..].to_vec());
        let mut zeros: Vec<C64> = num_rest
            .roots()
            .into_iter()
            .filter(|z| z.norm() > 0.0)
            .collect();
        let mut poles: Vec<C64> = den_rest
            .roots()
            .into_iter()
            .filter(|z| z.norm() > 0.0)
            .collect();
        let mut cancelled = false;
        let mut k = 0;
        while k < zeros.len() {
            let z = zeros[k];
            let best = poles
                .iter()
                .enumerate()
                .map(|(j, p)| (j, (p - z).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((j, d)) if d <= rel_tol * z.norm().max(1.0) => {
                    zeros.swap_remove(k);
                    poles.swap_remove(j);
                    cancelled = true;
                }
                _ => k += 1,
            }
        }
        let lead_ratio = self.num.leading() / self.den.leading();
        if !cancelled {
            let d0 = self.den.leading();
            let num = Poly::from_ascending(num_rest.ascending().iter().map(|x| x / d0).collect());
            let den = Poly::from_ascending(den_rest.ascending().iter().map(|x| x / d0).collect());
            return Tf { num, den };
        }
        let mut num = Poly::from_roots(&zeros, lead_ratio);
        let mut den = Poly::from_roots(&poles, 1.0);
        // Restore the exact factors of s that did not cancel.
        let extra_n = zn - common_s;
        let extra_d = zd - common_s;
        for _ in 0..extra_n {
            num = num.mul(&Poly::s());
        }
        for _ in 0..extra_d {
            den = den.mul(&Poly::s());
        }
        Tf { num, den }
    }

    /// Human-readable `(num)/(den)` in descending powers.
    pub fn pretty(&self) -> String {
        format!("({}) / ({})", self.num.pretty(), self.den.pretty())
    }

    /// The same transfer function with the denominator scaled so that its constant
    /// coefficient is 1 (the `... + 1` form of eq 6.1-6.2), when that coefficient is nonzero.
    pub fn with_unit_constant_den(&self) -> Tf {
        let d0 = self.den.coeff(0);
        if d0 == 0.0 {
            return self.clone();
        }
        Tf {
            num: self.num.scale(1.0 / d0),
            den: self.den.scale(1.0 / d0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g11() -> Tf {
        Tf::from_descending(&[0.002176], &[12.3, 7.8955, 1.0]).unwrap()
    }

    #[test]
    fn relative_degree_and_properness() {
        let g = g11();
        assert_eq!(g.relative_degree(), Some(2));
        assert!(g.is_strictly_proper());
        let inv = g.inv("G11").unwrap();
        assert_eq!(inv.relative_degree(), Some(-2));
        assert!(!inv.is_proper());
        assert!(Tf::zero().is_proper());
        assert!((g.dc_gain() - 0.002176).abs() < 1e-15);
        assert!((g.high_frequency_gain() - 0.002176 / 12.3).abs() < 1e-15);
    }

    #[test]
    fn product_cancels_common_factors() {
        // G11 * G11^-1 = 1 exactly after cancellation.
        let g = g11();
        let one = g.mul(&g.inv("G11").unwrap());
        assert_eq!(one.relative_degree(), Some(0));
        assert!((one.dc_gain() - 1.0).abs() < 1e-9);
        // The s of eq 6.3's numerator cancels against an integrator.
        let g12 = Tf::from_descending(&[-0.00094248, 0.0], &[1.0, 0.5, 0.3948]).unwrap();
        let integ = Tf::from_descending(&[1.0], &[1.0, 0.0]).unwrap();
        let p = g12.mul(&integ);
        assert_eq!(p.num().degree(), Some(0));
        assert_eq!(p.den().degree(), Some(2));
    }

    #[test]
    fn closed_to_open_loop_of_second_order_model() {
        // q = 2/(s^2 + 2 sqrt2 s + 2) gives q/(1-q) = 2/(s (s + 2 sqrt 2)) (eq 6.16-6.18).
        let w2 = 2.0_f64;
        let q = Tf::from_descending(&[w2], &[1.0, 2.0 * w2.sqrt(), w2]).unwrap();
        let k = q.closed_to_open_loop("q11").unwrap();
        assert_eq!(k.den().degree(), Some(2));
        assert_eq!(k.den().zero_roots(), 1);
        assert!((k.den().coeff(1) - 2.0 * 2f64.sqrt()).abs() < 1e-12);
        assert!((k.num().coeff(0) - 2.0).abs() < 1e-12);
        // Closing the loop again returns q.
        let s = C64::new(0.3, 1.7);
        let kv = k.eval(s);
        assert!((kv / (1.0 + kv) - q.eval(s)).norm() < 1e-12);
    }

    #[test]
    fn sum_matches_pointwise_sum() {
        let a = g11();
        let b = Tf::from_descending(&[0.1098, 0.03278], &[1.0, 0.5738, 0.08212]).unwrap();
        let s = C64::new(-0.1, 0.8);
        assert!((a.add(&b).eval(s) - (a.eval(s) + b.eval(s))).norm() < 1e-12);
        assert!(a.sub(&a).is_zero() || a.sub(&a).eval(s).norm() < 1e-14);
    }
}
