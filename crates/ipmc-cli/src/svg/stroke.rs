//! Per-stroke envelope and mean of a periodic signal, so a long drive at a few hertz is
//! drawn as what changes from stroke to stroke rather than as a solid block.

/// Per-stroke statistics of a periodic signal: for each whole period of `period_s`, its
/// middle time, lowest, highest and mean value. 60 s of a 2 Hz drive is 120 strokes; drawn
/// sample by sample it is a solid block, drawn as its envelope and stroke average it shows
/// what changes from stroke to stroke.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StrokeStats {
    /// Middle of each stroke, s.
    pub t_s: Vec<f64>,
    /// Lowest value in each stroke.
    pub min: Vec<f64>,
    /// Highest value in each stroke.
    pub max: Vec<f64>,
    /// Time average over each stroke (trapezoidal, uniform samples assumed).
    pub mean: Vec<f64>,
}

/// [`StrokeStats`] of `y(t)`; strokes are `[k T, (k+1) T)` from `t[0]`, the last partial
/// one left out.
pub fn stroke_stats(t: &[f64], y: &[f64], period_s: f64) -> StrokeStats {
    let mut out = StrokeStats::default();
    if t.is_empty() || period_s.is_nan() || period_s <= 0.0 {
        return out;
    }
    let t0 = t[0];
    let mut k = 0usize;
    let mut bucket: Vec<f64> = Vec::new();
    for (&ti, &yi) in t.iter().zip(y) {
        let stroke = ((ti - t0) / period_s + 1e-9).floor() as usize;
        if stroke != k {
            if !bucket.is_empty() {
                out.t_s.push(t0 + (k as f64 + 0.5) * period_s);
                out.min
                    .push(bucket.iter().copied().fold(f64::INFINITY, f64::min));
                out.max
                    .push(bucket.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                out.mean
                    .push(bucket.iter().sum::<f64>() / bucket.len() as f64);
            }
            bucket.clear();
            k = stroke;
        }
        if yi.is_finite() {
            bucket.push(yi);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_stats_of_a_sine_are_its_envelope_and_bias() {
        let t: Vec<f64> = (0..=6000).map(|k| f64::from(k) * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 0.5 + 4.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin())
            .collect();
        let s = stroke_stats(&t, &y, 0.5);
        assert_eq!(s.t_s.len(), 120);
        assert!((s.t_s[0] - 0.25).abs() < 1e-12);
        for k in 0..120 {
            assert!((s.max[k] - 4.5).abs() < 1e-2, "{}", s.max[k]);
            assert!((s.min[k] + 3.5).abs() < 1e-2, "{}", s.min[k]);
            assert!((s.mean[k] - 0.5).abs() < 1e-9, "{}", s.mean[k]);
        }
    }
}
