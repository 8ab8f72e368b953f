//! Real polynomials in the Laplace variable `s`, the numerators and denominators of the
//! transfer functions of eq 6.1-6.5, 6.14-6.18 and 8.2-8.4.
//!
//! Coefficients are stored in ascending powers (`c[0] + c[1] s + c[2] s^2 + ...`), the
//! natural order for evaluation and multiplication; [`Poly::from_descending`] accepts the
//! descending order the seed (and MATLAB) print, so `12.3 s^2 + 7.8955 s + 1` is
//! `from_descending(&[12.3, 7.8955, 1.0])`.

use nalgebra::{Complex, DMatrix};

/// A complex number, for roots and frequency responses.
pub type C64 = Complex<f64>;

/// A real polynomial in `s`, ascending coefficients, no trailing exact zeros.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Poly {
    c: Vec<f64>,
}

impl Poly {
    /// Builds a polynomial from ascending coefficients (`c[k]` multiplies `s^k`).
    pub fn from_ascending(c: Vec<f64>) -> Self {
        let mut p = Poly { c };
        p.strip();
        p
    }

    /// Builds a polynomial from descending coefficients, as printed in the seed.
    pub fn from_descending(c: &[f64]) -> Self {
        Poly::from_ascending(c.iter().rev().copied().collect())
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { c: Vec::new() }
    }

    /// The constant polynomial `k`.
    pub fn constant(k: f64) -> Self {
        Poly::from_ascending(vec![k])
    }

    /// The monomial `s`.
    pub fn s() -> Self {
        Poly::from_ascending(vec![0.0, 1.0])
    }

    /// Drops trailing exact zeros so that the last coefficient is the leading one.
    fn strip(&mut self) {
        while matches!(self.c.last(), Some(&x) if x == 0.0) {
            self.c.pop();
        }
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.c.is_empty()
    }

    /// The degree, `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        if self.c.is_empty() {
            None
        } else {
            Some(self.c.len() - 1)
        }
    }

    /// Ascending coefficients.
    pub fn ascending(&self) -> &[f64] {
        &self.c
    }

    /// Descending coefficients (leading first), `[0.0]` for the zero polynomial.
    pub fn descending(&self) -> Vec<f64> {
        if self.c.is_empty() {
            vec![0.0]
        } else {
            self.c.iter().rev().copied().collect()
        }
    }

    /// The coefficient of `s^k` (zero beyond the degree).
    pub fn coeff(&self, k: usize) -> f64 {
        self.c.get(k).copied().unwrap_or(0.0)
    }

    /// The leading coefficient (zero for the zero polynomial).
    pub fn leading(&self) -> f64 {
        self.c.last().copied().unwrap_or(0.0)
    }

    /// The number of exact zero roots (the power of `s` that divides the polynomial).
    pub fn zero_roots(&self) -> usize {
        self.c.iter().take_while(|&&x| x == 0.0).count()
    }

    /// Evaluates at a real point (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &ck| acc * x + ck)
    }

    /// Evaluates at a complex point (Horner), for frequency responses.
    pub fn eval_complex(&self, s: C64) -> C64 {
        self.c
            .iter()
            .rev()
            .fold(C64::new(0.0, 0.0), |acc, &ck| acc * s + C64::new(ck, 0.0))
    }

    /// The sum of two polynomials.
    pub fn add(&self, other: &Poly) -> Poly {
        let n = self.c.len().max(other.c.len());
        Poly::from_ascending((0..n).map(|k| self.coeff(k) + other.coeff(k)).collect())
    }

    /// The difference `self - other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.scale(-1.0))
    }

    /// The product of two polynomials.
    pub fn mul(&self, other: &Poly) -> Poly {
        if self.is_zero() || other.is_zero() {
            return Poly::zero();
        }
        let mut c = vec![0.0; self.c.len() + other.c.len() - 1];
        for (i, a) in self.c.iter().enumerate() {
            for (j, b) in other.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::from_ascending(c)
    }

    /// Multiplies every coefficient by `k`.
    pub fn scale(&self, k: f64) -> Poly {
        Poly::from_ascending(self.c.iter().map(|x| x * k).collect())
    }

    /// Drops leading coefficients whose magnitude is below `rel_tol` times the largest
    /// coefficient, the round-off that polynomial arithmetic leaves where an exact
    /// cancellation happened (for example `1 - q(s)` in eq 6.13).
    pub fn trimmed(&self, rel_tol: f64) -> Poly {
        let max = self.c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut c = self.c.clone();
        while matches!(c.last(), Some(&x) if x.abs() <= rel_tol * max) {
            c.pop();
        }
        Poly::from_ascending(c)
    }

    /// The roots, from the eigenvalues of the companion matrix; exact zero roots are split
    /// off first so that a factor `s` (the numerator of eq 6.3) is found exactly.
    pub fn roots(&self) -> Vec<C64> {
        let z = self.zero_roots();
        let mut roots = vec![C64::new(0.0, 0.0); z];
        let rest = &self.c[z.min(self.c.len())..];
        let n = rest.len().saturating_sub(1);
        if n == 0 {
            return roots;
        }
        let lead = rest[n];
        let mut companion = DMatrix::<f64>::zeros(n, n);
        for k in 0..n {
            companion[(0, k)] = -rest[n - 1 - k] / lead;
        }
        for k in 1..n {
            companion[(k, k - 1)] = 1.0;
        }
        roots.extend(companion.complex_eigenvalues().iter().copied());
        roots
    }

    /// The monic polynomial with the given roots times `gain`; complex roots must come in
    /// conjugate pairs, so the imaginary parts of the product cancel and are dropped.
    pub fn from_roots(roots: &[C64], gain: f64) -> Poly {
        let mut c = vec![C64::new(1.0, 0.0)];
        for r in roots {
            let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
            for (k, ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= ck * r;
            }
            c = next;
        }
        Poly::from_ascending(c.iter().map(|z| z.re * gain).collect())
    }

    /// True when every root has a strictly negative real part (a Hurwitz polynomial).
    pub fn is_hurwitz(&self) -> bool {
        self.degree().is_some() && self.roots().iter().all(|r| r.re < 0.0)
    }

    /// The derivative `dp/ds`.
    pub fn derivative(&self) -> Poly {
        Poly::from_ascending(
            self.c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, ck)| k as f64 * ck)
                .collect(),
        )
    }

    /// Human-readable form in descending powers, `12.3 s^2 + 7.8955 s + 1`.
    pub fn pretty(&self) -> String {
        if self.c.is_empty() {
            return "0".to_string();
        }
        let mut out = String::new();
        for (k, &ck) in self.c.iter().enumerate().rev() {
            if ck == 0.0 {
                continue;
            }
            let mag = ck.abs();
            if out.is_empty() {
                if ck < 0.0 {
                    out.push('-');
                }
            } else {
                out.push_str(if ck < 0.0 { " - " } else { " + " });
            }
            let coef = format!("{}", Sig(mag));
            match k {
                0 => out.push_str(&coef),
                _ => {
                    if mag != 1.0 {
                        out.push_str(&coef);
                        out.push(' ');
                    }
                    out.push('s');
                    if k > 1 {
                        out.push_str(&format!("^{k}"));
                    }
                }
            }
        }
        out
    }
}

/// Formats a number with 5 significant digits, without trailing zeros.
#[derive(Debug, Clone, Copy)]
pub struct Sig(pub f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let mag = x.abs().log10().floor() as i32;
        if !(-4..6).contains(&mag) {
            return write!(f, "{x:.4e}");
        }
        let decimals = (4 - mag).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        write!(f, "{s}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_and_evaluation() {
        let p = Poly::from_descending(&[12.3, 7.8955, 1.0]);
        assert_eq!(p.degree(), Some(2));
        assert!((p.eval(2.0) - (12.3 * 4.0 + 7.8955 * 2.0 + 1.0)).abs() < 1e-12);
        let q = Poly::from_descending(&[1.0, 2.0]);
        let pq = p.mul(&q);
        assert_eq!(
            pq.descending(),
            vec![12.3, 24.6 + 7.8955, 2.0 * 7.8955 + 1.0, 2.0]
        );
        assert!(p.sub(&p).is_zero());
        assert_eq!(p.derivative().descending(), vec![24.6, 7.8955]);
    }

    #[test]
    fn roots_round_trip_through_from_roots() {
        // The denominator of eq 6.3 has complex roots, the numerator an exact zero.
        let den = Poly::from_descending(&[1.0, 0.5, 0.3948]);
        let r = den.roots();
        assert_eq!(r.len(), 2);
        for z in &r {
            assert!(den.eval_complex(*z).norm() < 1e-12);
            assert!((z.re + 0.25).abs() < 1e-12);
        }
        let back = Poly::from_roots(&r, 1.0);
        for k in 0..3 {
            assert!((back.coeff(k) - den.coeff(k)).abs() < 1e-12);
        }
        let num = Poly::from_descending(&[-0.00094248, 0.0]);
        assert_eq!(num.zero_roots(), 1);
        assert_eq!(num.roots(), vec![C64::new(0.0, 0.0)]);
    }

    #[test]
    fn hurwitz_and_pretty() {
        assert!(Poly::from_descending(&[1.0, 0.5738, 0.08212]).is_hurwitz());
        assert!(!Poly::from_descending(&[1.0, -0.1, 2.0]).is_hurwitz());
        assert!(!Poly::from_descending(&[1.0, 0.0]).is_hurwitz());
        assert_eq!(
            Poly::from_descending(&[12.3, 7.8955, 1.0]).pretty(),
            "12.3 s^2 + 7.8955 s + 1"
        );
        assert_eq!(
            Poly::from_descending(&[-0.00094248, 0.0]).pretty(),
            "-0.00094248 s"
        );
    }
}
