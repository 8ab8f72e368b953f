//! Moving-block bootstrap of the held-out comparison (Kunsch 1989): the held-out
//! observations are grouped into time blocks (several drive periods long, so the serial
//! correlation of the residuals stays inside a block), the blocks are resampled with
//! replacement, and every candidate's held-out sum of squares is recomputed on the same
//! resample. Over the resamples this gives, for each candidate, the probability that it
//! does not improve on the scenario as given (a one-sided p-value), the probability that
//! it is the best of all candidates (its confidence), and for two candidates the
//! probability that one beats the other.

use crate::measure::SplitMix64;

/// Bootstrap probabilities of a set of candidates (index 0: the scenario as given).
#[derive(Debug, Clone, PartialEq)]
pub struct Bootstrap {
    /// `P(SSR_c >= SSR_0)` per candidate (index 0 is 1).
    pub p_no_improvement: Vec<f64>,
    /// `P(c has the lowest SSR of all candidates and beats the scenario)`.
    pub p_best: Vec<f64>,
    /// Mean of the resampled held-out SSR per candidate.
    pub mean_ssr: Vec<f64>,
    /// Standard deviation of `SSR_c - SSR_best` over the resamples (best = lowest mean).
    pub sd_difference_to_best: Vec<f64>,
}

/// Resamples `block_sums[c][b]` (the held-out normalized sum of squares of candidate `c`
/// in block `b`; blocks without held-out data hold `None`) `resamples` times.
pub fn bootstrap(block_sums: &[Vec<Option<f64>>], resamples: usize, seed: u64) -> Bootstrap {
    let nc = block_sums.len();
    let blocks: Vec<usize> = (0..block_sums.first().map(|b| b.len()).unwrap_or(0))
        .filter(|&b| block_sums.iter().all(|c| c[b].is_some()))
        .collect();
    let mut rng = SplitMix64::new(seed);
    let mut no_improve = vec![0usize; nc];
    let mut best = vec![0usize; nc];
    let mut sums = vec![0.0; nc];
    let mut draws: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); nc];
    for _ in 0..resamples {
        let mut s = vec![0.0; nc];
        for _ in 0..blocks.len() {
            let b = blocks[(rng.uniform() * blocks.len() as f64) as usize % blocks.len().max(1)];
            for c in 0..nc {
                s[c] += block_sums[c][b].unwrap_or(0.0);
            }
        }
        let mut arg = 0;
        for c in 0..nc {
            if s[c] >= s[0] {
                no_improve[c] += 1;
            }
            if s[c] < s[arg] {
                arg = c;
            }
            sums[c] += s[c];
            draws[c].push(s[c]);
        }
        if arg != 0 {
            best[arg] += 1;
        }
    }
    let r = resamples.max(1) as f64;
    let mean_ssr: Vec<f64> = sums.iter().map(|s| s / r).collect();
    let best_c = (0..nc)
        .min_by(|&a, &b| mean_ssr[a].total_cmp(&mean_ssr[b]))
        .unwrap_or(0);
    let sd_difference_to_best = (0..nc)
        .map(|c| {
            let d: Vec<f64> = draws[c]
                .iter()
                .zip(&draws[best_c])
                .map(|(a, b)| a - b)
                .collect();
            let m = d.iter().sum::<f64>() / r;
            (d.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / r).sqrt()
        })
        .collect();
    Bootstrap {
        p_no_improvement: no_improve.iter().map(|&k| k as f64 / r).collect(),
        p_best: best.iter().map(|&k| k as f64 / r).collect(),
        mean_ssr,
        sd_difference_to_best,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_improvement_and_a_tie() {
        // Baseline 10 per block, candidate 1 halves it, candidate 2 is the baseline.
        let base: Vec<Option<f64>> = (0..12).map(|k| Some(10.0 + (k % 3) as f64)).collect();
        let half: Vec<Option<f64>> = base.iter().map(|v| v.map(|x| 0.5 * x)).collect();
        let b = bootstrap(&[base.clone(), half, base], 300, 4);
        assert_eq!(b.p_no_improvement[1], 0.0);
        assert_eq!(b.p_no_improvement[2], 1.0);
        assert_eq!(b.p_best[1], 1.0);
        assert!(b.mean_ssr[1] < 0.6 * b.mean_ssr[0]);
    }
}
