//! Transfer-function matrices `G(s)` (eq 6.6, 8.1) and `D(s)` (eq 6.13): entry-wise algebra,
//! products, the 2x2 inverse through the adjugate, and the determinant whose zeros are the
//! plant's transmission zeros.

use super::poly::C64;
use super::tf::Tf;
use crate::error::ControlError;
use nalgebra::DMatrix;

/// A `rows x cols` matrix of SISO transfer functions, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct TfMatrix {
    rows: usize,
    cols: usize,
    entries: Vec<Tf>,
}

impl TfMatrix {
    /// Builds from row-major entries.
    pub fn new(rows: usize, cols: usize, entries: Vec<Tf>) -> Result<Self, ControlError> {
        if entries.len() != rows * cols || rows == 0 || cols == 0 {
            return Err(ControlError::Dimension {
                what: "transfer-function matrix".into(),
                detail: format!("{} entries for a {rows}x{cols} matrix", entries.len()),
            });
        }
        Ok(TfMatrix {
            rows,
            cols,
            entries,
        })
    }

    /// A diagonal matrix.
    pub fn diag(entries: Vec<Tf>) -> Self {
        let n = entries.len();
        let mut all = vec![Tf::zero(); n * n];
        for (k, e) in entries.into_iter().enumerate() {
            all[k * n + k] = e;
        }
        TfMatrix {
            rows: n,
            cols: n,
            entries: all,
        }
    }

    /// Number of outputs.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of inputs.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(i, j)` (output `i`, input `j`), zero-based.
    pub fn get(&self, i: usize, j: usize) -> &Tf {
        &self.entries[i * self.cols + j]
    }

    /// The frequency response at a complex point.
    pub fn eval(&self, s: C64) -> DMatrix<C64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| self.get(i, j).eval(s))
    }

    /// The product `self * other`.
    pub fn mul(&self, other: &TfMatrix) -> Result<TfMatrix, ControlError> {
        if self.cols != other.rows {
            return Err(ControlError::Dimension {
                what: "transfer-function matrix product".into(),
                detail: format!(
                    "{}x{} times {}x{}",
                    self.rows, self.cols, other.rows, other.cols
                ),
            });
        }
        let mut entries = Vec::with_capacity(self.rows * other.cols);
        for i in 0..self.rows {
            for j in 0..other.cols {
                let mut acc = Tf::zero();
                for k in 0..self.cols {
                    let a = self.get(i, k);
                    let b = other.get(k, j);
                    if a.is_zero() || b.is_zero() {
                        continue;
                    }
                    acc = acc.add(&a.mul(b));
                }
                entries.push(acc);
            }
        }
        Ok(TfMatrix {
            rows: self.rows,
            cols: other.cols,
            entries,
        })
    }

    /// The determinant of a 2x2 matrix, `G11 G22 - G12 G21`.
    pub fn det2(&self) -> Result<Tf, ControlError> {
        self.require_2x2("determinant")?;
        Ok(self
            .get(0, 0)
            .mul(self.get(1, 1))
            .sub(&self.get(0, 1).mul(self.get(1, 0))))
    }

    /// The inverse of a 2x2 matrix through the adjugate, `adj(G)/det(G)`, entry by entry
    /// with pole-zero cancellation (so `G^{-1}` of an upper-triangular plant stays upper
    /// triangular, as eq 6.14 uses).
    pub fn inverse2(&self, name: &str) -> Result<TfMatrix, ControlError> {
        self.require_2x2("inverse")?;
        let det = self.det2()?;
        if det.is_zero() {
            return Err(ControlError::Singular {
                name: name.to_string(),
                reason: "its determinant G11 G22 - G12 G21 is identically zero".into(),
            });
        }
        let inv_det = det.inv(name)?;
        let adj = [
            self.get(1, 1).clone(),
            self.get(0, 1).neg(),
            self.get(1, 0).neg(),
            self.get(0, 0).clone(),
        ];
        let entries = adj
            .iter()
            .map(|a| {
                if a.is_zero() {
                    Tf::zero()
                } else {
                    a.mul(&inv_det)
                }
            })
            .collect();
        Ok(TfMatrix {
            rows: 2,
            cols: 2,
            entries,
        })
    }

    fn require_2x2(&self, what: &str) -> Result<(), ControlError> {
        if self.rows == 2 && self.cols == 2 {
            Ok(())
        } else {
            Err(ControlError::Dimension {
                what: format!("transfer-function matrix {what}"),
                detail: format!(
                    "only 2x2 matrices are supported, got {}x{}",
                    self.rows, self.cols
                ),
            })
        }
    }

    /// All entries, row-major.
    pub fn entries(&self) -> &[Tf] {
        &self.entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_times_matrix_is_identity() {
        let g = TfMatrix::new(
            2,
            2,
            vec![
                Tf::from_descending(&[0.002176], &[12.3, 7.8955, 1.0]).unwrap(),
                Tf::from_descending(&[-0.00094248, 0.0], &[1.0, 0.5, 0.3948]).unwrap(),
                Tf::zero(),
                Tf::from_descending(&[0.1098, 0.03278], &[1.0, 0.5738, 0.08212]).unwrap(),
            ],
        )
        .unwrap();
        let gi = g.inverse2("G").unwrap();
        assert!(gi.get(1, 0).is_zero());
        for s in [C64::new(0.2, 0.9), C64::new(-0.7, 2.0), C64::new(3.0, -0.1)] {
            let prod = g.eval(s) * gi.eval(s);
            let id = DMatrix::<C64>::identity(2, 2);
            assert!((prod - id).norm() < 1e-9, "at {s}");
        }
        let p = g.mul(&gi).unwrap();
        assert!((p.get(0, 0).dc_gain() - 1.0).abs() < 1e-9);
        assert!(p.get(0, 1).is_zero() || p.get(0, 1).eval(C64::new(0.5, 0.5)).norm() < 1e-9);
    }
}
