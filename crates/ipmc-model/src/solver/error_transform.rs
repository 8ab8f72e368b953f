//! A linear transform of the embedded error estimate before its norm: the error control
//! measures `T e` instead of `e` on chosen blocks of the state.
//!
//! The weighted RMS norm of `controller` weighs every state entry alike (to `rtol` of its
//! size). On the fin that makes the integrator resolve the ringing of the beam's top modes
//! (100-300 Hz at n = 2) to the same relative accuracy as the 2 Hz flapping, although an
//! error in them hardly moves the head: every controller update's voltage jump kinks the
//! moment's rate and rings them (`docs/solver.md`, "Where the closed loop's steps go").
//! Measured in modal coordinates the top modes can be weighted down; `T = Phi S Phi^T M`
//! does that for a block of coordinates with mass-normalized modes `Phi` and weights `S`
//! (`sim/top_modes.rs` builds it). The transform changes only which steps are accepted,
//! never the scheme: each step stays as accurate as its tableau, and the L-stable
//! Rosenbrock schemes damp a mode they do not resolve instead of amplifying it.

/// `T` (`n x n`, row-major) applied to `n` consecutive state entries at each offset.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorTransform {
    offsets: Vec<usize>,
    n: usize,
    t: Vec<f64>,
    buf: Vec<f64>,
}

impl ErrorTransform {
    /// `t` is `n x n` row-major; it acts on `err[o..o + n]` for every `o` in `offsets`.
    ///
    /// # Panics
    /// When `t` does not hold `n * n` entries (a programming error of the caller).
    pub fn new(offsets: Vec<usize>, n: usize, t: Vec<f64>) -> Self {
        assert_eq!(
            t.len(),
            n * n,
            "ErrorTransform: {n} x {n} needs {} entries",
            n * n
        );
        Self {
            offsets,
            n,
            t,
            buf: vec![0.0; n],
        }
    }

    /// The largest state index the transform touches plus one (checked against the
    /// system's dimension by the integrator).
    pub fn extent(&self) -> usize {
        self.offsets.iter().map(|o| o + self.n).max().unwrap_or(0)
    }

    /// Replaces each block `e` of `err` by `T e`.
    pub(crate) fn apply(&mut self, err: &mut [f64]) {
        let n = self.n;
        for &o in &self.offsets {
            let block = &mut err[o..o + n];
            for (i, out) in self.buf.iter_mut().enumerate() {
                let row = &self.t[i * n..(i + 1) * n];
                *out = row.iter().zip(block.iter()).map(|(a, b)| a * b).sum();
            }
            block.copy_from_slice(&self.buf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_block_is_multiplied_and_the_rest_is_left_alone() {
        // T = [[1, 2], [0, 3]] on entries 1..3 and 4..6 of a 6-vector.
        let mut t = ErrorTransform::new(vec![1, 4], 2, vec![1.0, 2.0, 0.0, 3.0]);
        assert_eq!(t.extent(), 6);
        let mut e = vec![7.0, 1.0, 1.0, 5.0, 2.0, -1.0];
        t.apply(&mut e);
        assert_eq!(e, vec![7.0, 3.0, 3.0, 5.0, 0.0, -3.0]);
    }
}
