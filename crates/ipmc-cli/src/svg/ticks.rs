//! Axis ticks: steps of 1, 2 or 5 times a power of ten for linear axes, decades for log
//! axes, and labels with just enough decimals for the step.

/// Axis ticks at 1, 2 or 5 times a power of ten, covering `[min, max]` with about
/// `target` intervals. Returns the ticks from the first at or below `min` to the first at
/// or above `max`, so the axis ends on round numbers.
pub fn nice_ticks(min: f64, max: f64, target: usize) -> Vec<f64> {
    let (min, max) = widen(min, max);
    let raw = (max - min) / target.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude);
    let first = (min / step + 1e-9).floor();
    let last = (max / step - 1e-9).ceil();
    let n = ((last - first) as usize).min(1000);
    (0..=n)
        .map(|k| {
            let v = (first + k as f64) * step;
            // Snap values that should be zero but carry rounding noise.
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// Makes a degenerate or reversed range usable.
pub(super) fn widen(min: f64, max: f64) -> (f64, f64) {
    let (min, max) = if min <= max { (min, max) } else { (max, min) };
    if !min.is_finite() || !max.is_finite() {
        return (0.0, 1.0);
    }
    if max - min <= f64::EPSILON * min.abs().max(max.abs()).max(1e-300) * 4.0 {
        let pad = if min == 0.0 { 1.0 } else { min.abs() * 0.1 };
        return (min - pad, max + pad);
    }
    (min, max)
}

/// Formats tick labels with just enough decimals for the step.
pub fn format_ticks(ticks: &[f64]) -> Vec<String> {
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let biggest = ticks.iter().map(|t| t.abs()).fold(0.0, f64::max);
    if !step.is_finite() || step == 0.0 {
        return ticks.iter().map(|t| format!("{t}")).collect();
    }
    if biggest >= 1e6 || step < 1e-4 {
        // Scientific notation with the mantissa precision the step needs.
        let digits = ((biggest.log10().floor() - step.log10().floor()).max(0.0) as usize).min(6);
        return ticks
            .iter()
            .map(|t| {
                if *t == 0.0 {
                    "0".to_string()
                } else {
                    format!("{t:.digits$e}")
                }
            })
            .collect();
    }
    let decimals = (-(step.log10() - 1e-9).floor()).max(0.0) as usize;
    ticks.iter().map(|t| format!("{t:.decimals$}")).collect()
}

/// Decade ticks of a log axis in log10 units, with 2 and 5 in between for short ranges.
pub(super) fn log_ticks(min_log: f64, max_log: f64) -> (Vec<f64>, Vec<String>) {
    let (min_log, max_log) = widen(min_log, max_log);
    let lo = (min_log + 1e-9).floor() as i32;
    let hi = (max_log - 1e-9).ceil() as i32;
    let hi = hi.max(lo + 1).min(lo + 60);
    let dense = hi - lo <= 2;
    let mut ticks = Vec::new();
    for e in lo..=hi {
        for m in [1.0, 2.0, 5.0] {
            if m != 1.0 && (!dense || e == hi) {
                continue;
            }
            ticks.push((m * 10f64.powi(e)).log10());
        }
    }
    let labels = ticks
        .iter()
        .map(|t| {
            let v = 10f64.powf(*t);
            if (-3.0..=4.0).contains(t) {
                let decimals = (-(t.floor())).max(0.0) as usize;
                format!("{v:.decimals$}")
            } else {
                format!("{v:.0e}")
            }
        })
        .collect();
    (ticks, labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_follow_the_1_2_5_rule() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(
            nice_ticks(0.0, 60.0, 6),
            vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
        );
        let t = nice_ticks(-0.0031, 0.0047, 4);
        assert_eq!(
            format_ticks(&t),
            ["-0.004", "-0.002", "0.000", "0.002", "0.004", "0.006"]
        );
        let t = nice_ticks(3.0, 3.0, 5);
        assert!(t.first().unwrap() <= &3.0 && t.last().unwrap() >= &3.0 && t.len() >= 2);
        // Every step is 1, 2 or 5 times a power of ten.
        for (lo, hi) in [(0.0, 7.3), (-120.0, 15.0), (1e-6, 3e-6), (0.5, 0.51)] {
            let t = nice_ticks(lo, hi, 6);
            let step = t[1] - t[0];
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6),
                "{lo}..{hi}: step {step}"
            );
            assert!(t[0] <= lo && *t.last().unwrap() >= hi);
            assert!(t.len() >= 3 && t.len() <= 13, "{t:?}");
        }
    }

    #[test]
    fn tick_labels_switch_to_scientific_for_tiny_steps() {
        let labels = format_ticks(&[0.0, 2e-6, 4e-6]);
        assert_eq!(labels, ["0", "2e-6", "4e-6"]);
        assert_eq!(format_ticks(&[0.0, 0.5, 1.0]), ["0.0", "0.5", "1.0"]);
        assert_eq!(format_ticks(&[0.0, 20.0, 40.0]), ["0", "20", "40"]);
    }
}
