//! What the factor effects and the effects that change a fitted coefficient law share: the
//! factor on a polynomial fit (eq 4.17-4.18 for the fin, eq 4.20 for the head) and its
//! blend with a constant. A polynomial is stored lowest power first, so a constant is its
//! first coefficient.

use crate::error::{require_positive, ModelError};

/// The default of every factor: 1, no change.
pub(super) fn default_factor() -> f64 {
    1.0
}

/// Checks a factor field (`{prefix}.factor`): it must be positive.
pub(super) fn validate_factor(prefix: &str, factor: f64) -> Result<(), ModelError> {
    require_positive(&format!("{prefix}.factor"), factor)
}

/// `C(x) -> f C(x)`.
pub(super) fn scale(poly: &mut [f64], factor: f64) {
    poly.iter_mut().for_each(|c| *c *= factor);
}

/// `C(x) -> (1 - f) C(x) + f C_const`.
pub(super) fn blend_with_constant(poly: &mut Vec<f64>, fraction: f64, constant: f64) {
    scale(poly, 1.0 - fraction);
    match poly.first_mut() {
        Some(c0) => *c0 += fraction * constant,
        None => poly.push(fraction * constant),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::poly_eval;

    #[test]
    fn blend_is_the_weighted_mean_of_the_law_and_the_constant() {
        let law = vec![0.3, -37.25, 2270.0, -63990.0, 664360.0];
        for (f, v) in [(0.0, 0.004), (0.3, 0.01), (1.0, 0.017)] {
            let mut p = law.clone();
            blend_with_constant(&mut p, f, 0.1);
            let want = (1.0 - f) * poly_eval(&law, v) + f * 0.1;
            assert!((poly_eval(&p, v) - want).abs() < 1e-14, "{f} {v}");
        }
        let mut empty = vec![];
        blend_with_constant(&mut empty, 0.5, 0.1);
        assert_eq!(empty, vec![0.05]);
    }
}
