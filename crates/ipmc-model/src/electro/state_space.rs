//! The assembled electromechanical state space `Z' = A_z Z + B_v V`, `u = B_u Z` (eq 2.11-2.13).
//!
//! The state ordering is the seed's: `Z = [z_11 .. z_n1, z_12 .. z_n2]`. Each element may
//! have its own coefficients (a segmented actuator with different strips) and gets its own
//! voltage `V_i`.

use super::ElementElectro;
use crate::math::{DMat, DVec};

/// The electromechanical model of an n-element strip.
#[derive(Debug, Clone, PartialEq)]
pub struct ElectroStateSpace {
    /// One coefficient set per element.
    pub elements: Vec<ElementElectro>,
}

impl ElectroStateSpace {
    /// Number of elements n; the state has 2n entries.
    pub fn n(&self) -> usize {
        self.elements.len()
    }

    /// `A_z` of eq 2.11, 2n x 2n.
    pub fn a_z(&self) -> DMat {
        let n = self.n();
        let mut a = DMat::zeros(2 * n, 2 * n);
        for (i, e) in self.elements.iter().enumerate() {
            a[(i, n + i)] = 1.0;
            a[(n + i, i)] = -e.a0;
            a[(n + i, n + i)] = -e.a1;
        }
        a
    }

    /// `B_v` of eq 2.11, 2n x n.
    pub fn b_v(&self) -> DMat {
        let n = self.n();
        let mut b = DMat::zeros(2 * n, n);
        for i in 0..n {
            b[(n + i, i)] = 1.0;
        }
        b
    }

    /// `B_u` of eq 2.12, n x 2n.
    pub fn b_u(&self) -> DMat {
        let n = self.n();
        let mut b = DMat::zeros(n, 2 * n);
        for (i, e) in self.elements.iter().enumerate() {
            b[(i, i)] = e.b0;
            b[(i, n + i)] = e.b1;
        }
        b
    }

    /// Writes `Z'` for state `z` (length 2n) and voltages `v` (length n) into `dz`,
    /// without allocating.
    #[inline]
    pub fn derivative(&self, z: &[f64], v: &[f64], dz: &mut [f64]) {
        let n = self.n();
        for (i, e) in self.elements.iter().enumerate() {
            let (d1, d2) = e.derivative(z[i], z[n + i], v[i]);
            dz[i] = d1;
            dz[n + i] = d2;
        }
    }

    /// Writes the moments `u = B_u Z` into `u` (length n).
    #[inline]
    pub fn moments(&self, z: &[f64], u: &mut [f64]) {
        let n = self.n();
        for (i, e) in self.elements.iter().enumerate() {
            u[i] = e.moment(z[i], z[n + i]);
        }
    }

    /// Total terminal current of all elements (eq 2.2 summed), ampere.
    pub fn total_current(&self, z: &[f64], v: &[f64]) -> f64 {
        let n = self.n();
        self.elements
            .iter()
            .enumerate()
            .map(|(i, e)| e.current(z[i], z[n + i], v[i]))
            .sum()
    }

    /// The same derivative through the matrices, for tests: `A_z z + B_v v`.
    pub fn derivative_matrix_form(&self, z: &DVec, v: &DVec) -> DVec {
        self.a_z() * z + self.b_v() * v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ElectricalParams;

    #[test]
    fn matrices_and_loops_agree() {
        let p = ElectricalParams::table_4_3();
        let ss = ElectroStateSpace {
            elements: vec![
                ElementElectro::new(&p, 0.5, 1.0),
                ElementElectro::new(&ElectricalParams::table_3_2_3_4(), 0.5, 1.0),
            ],
        };
        let z = DVec::from_vec(vec![0.1, -0.2, 0.3, 0.05]);
        let v = DVec::from_vec(vec![2.0, -1.0]);
        let mut dz = vec![0.0; 4];
        ss.derivative(z.as_slice(), v.as_slice(), &mut dz);
        let dm = ss.derivative_matrix_form(&z, &v);
        for k in 0..4 {
            assert!((dz[k] - dm[k]).abs() < 1e-12);
        }
        let mut u = vec![0.0; 2];
        ss.moments(z.as_slice(), &mut u);
        let um = ss.b_u() * &z;
        assert!((u[0] - um[0]).abs() < 1e-15 && (u[1] - um[1]).abs() < 1e-15);
    }
}
