//! Which part of the record trains the fits and which scores them, and the blocks of the
//! block bootstrap.
//!
//! The record is cut into `blocks` equal, contiguous time blocks; even ones train, odd
//! ones are held out. Alternating blocks give both parts transients and steady states
//! (a split into a first and a second half would hold out only the steady end of a step
//! experiment), while each block is long enough (several seconds, many drive periods)
//! that a held-out block is a genuine prediction of the model, not an interpolation
//! between training neighbours. The bootstrap resamples shorter blocks (at least 2 s, two
//! drive periods and three frames) so that the residuals' serial correlation within a
//! block is kept.

/// The train/held-out split and the bootstrap blocks of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// First time of the record, s.
    pub start_s: f64,
    /// Length of a split block, s.
    pub block_s: f64,
    /// Number of split blocks.
    pub blocks: usize,
    /// Length of a bootstrap block, s.
    pub boot_s: f64,
    /// Number of bootstrap blocks.
    pub boot_blocks: usize,
}

impl Split {
    /// The split of a record spanning `[start_s, end_s]` into `blocks` blocks, with
    /// bootstrap blocks of at least `min_boot_s`.
    pub fn new(start_s: f64, end_s: f64, blocks: usize, min_boot_s: f64) -> Self {
        let span = (end_s - start_s).max(1e-9);
        let block_s = span / blocks as f64;
        let boot_s = min_boot_s.max(2.0).min(block_s);
        let boot_blocks = ((span / boot_s).ceil() as usize).max(1);
        Self {
            start_s,
            block_s,
            blocks,
            boot_s,
            boot_blocks,
        }
    }

    /// The split block of time `t_s`.
    pub fn block(&self, t_s: f64) -> usize {
        (((t_s - self.start_s) / self.block_s).floor().max(0.0) as usize).min(self.blocks - 1)
    }

    /// Whether `t_s` is in a training block.
    pub fn is_train(&self, t_s: f64) -> bool {
        self.block(t_s).is_multiple_of(2)
    }

    /// The bootstrap block of `t_s`.
    pub fn boot_block(&self, t_s: f64) -> usize {
        (((t_s - self.start_s) / self.boot_s).floor().max(0.0) as usize).min(self.boot_blocks - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternating_blocks() {
        let s = Split::new(0.0, 30.0, 6, 1.0);
        assert_eq!(s.block(0.0), 0);
        assert!(s.is_train(4.9));
        assert!(!s.is_train(5.1));
        assert!(s.is_train(12.0));
        assert_eq!(s.block(30.0), 5);
        assert_eq!(s.boot_s, 2.0);
        assert_eq!(s.boot_blocks, 15);
        assert_eq!(s.boot_block(29.99), 14);
    }
}
