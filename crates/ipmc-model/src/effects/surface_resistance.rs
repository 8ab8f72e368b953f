//! `surface_resistance`: the resistance of the plated electrodes along the strip, which
//! makes the voltage across the polymer decay from the clamp (where the wires are) towards
//! the tip, as in Chen and Tan's distributed IPMC model (IEEE/ASME Trans. Mechatronics
//! 13(5), 2008). The seed's RC model (eq 2.1-2.2) has every element at the terminal
//! voltage.
//!
//! The strip is a transmission line: series resistance `r = R_s / L` per length along the
//! electrodes (`R_s` end to end, both faces together) and a shunt conductance per length
//! through the polymer. At the 2 Hz drive the double-layer capacitance (1/(2 pi f C) =
//! 0.5 ohm for Table 4.3) is nearly a short next to `R1`, so the shunt is
//! `g = (1/R1 + 1/R2) / L`. With the drive at the clamp (`x = 0`) and an open tip,
//!
//! ```text
//! V(x) = V_0 cosh((L - x)/lambda) / cosh(L/lambda),   lambda = L / sqrt(R_s (1/R1 + 1/R2))
//! ```
//!
//! and element `i` on `[a, b]` sees the mean of `V(x)` over its length,
//! `V_0 lambda (sinh((L - a)/lambda) - sinh((L - b)/lambda)) / ((b - a) cosh(L/lambda))`.
//! The attenuation is quasi-static (frequency independent): it is exact for the drive's
//! fundamental and overstates the attenuation of a slow bias, whose shunt is only `1/R2`.
//! The terminal current follows from the attenuated element voltages through eq 2.2, so a
//! current record shows the effect too.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{Effect, VoltageContext};
use crate::dynamics::ModelConfig;
use crate::error::{require_non_negative, ModelError};

fn default_resistance() -> f64 {
    2.0
}

/// Resistance of the surface electrodes along the strip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceResistance {
    /// End-to-end resistance `R_s` of the electrodes (both faces in series), ohm.
    /// Default 2 (a platinum electrode of a few ohm per square over a 43 x 11 mm strip).
    #[serde(default = "default_resistance")]
    pub electrode_resistance_ohm: f64,
}

impl Default for SurfaceResistance {
    fn default() -> Self {
        Self {
            electrode_resistance_ohm: default_resistance(),
        }
    }
}

impl SurfaceResistance {
    /// Checks the field; `prefix` is the field path (`effects[0]`).
    pub fn validate(&self, prefix: &str) -> Result<(), ModelError> {
        require_non_negative(
            &format!("{prefix}.electrode_resistance_ohm"),
            self.electrode_resistance_ohm,
        )
    }

    /// The decay length `lambda` of the voltage along the strip, m (infinite without
    /// resistance).
    pub fn decay_length_m(&self, model: &ModelConfig) -> f64 {
        let e = &model.electrical;
        let g = 1.0 / e.r1_ohm() + 1.0 / e.r2_ohm;
        let rg = self.electrode_resistance_ohm * g;
        if rg > 0.0 {
            model.fin.length_m / rg.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The mean attenuation `V_i / V_0` of each of the model's equal elements.
    pub fn element_factors(&self, model: &ModelConfig) -> Vec<f64> {
        let n = model.elements.max(1);
        let l = model.fin.length_m;
        let lambda = self.decay_length_m(model);
        if !lambda.is_finite() {
            return vec![1.0; n];
        }
        let ch = (l / lambda).cosh();
        (0..n)
            .map(|i| {
                let a = l * i as f64 / n as f64;
                let b = l * (i + 1) as f64 / n as f64;
                lambda * (((l - a) / lambda).sinh() - ((l - b) / lambda).sinh()) / ((b - a) * ch)
            })
            .collect()
    }

    /// The effect for `model`.
    pub fn build(&self, model: &ModelConfig) -> Arc<dyn Effect> {
        Arc::new(Attenuation {
            factors: self.element_factors(model),
        })
    }
}

/// Fixed per-element voltage factors.
#[derive(Debug, Clone)]
struct Attenuation {
    factors: Vec<f64>,
}

impl Effect for Attenuation {
    fn name(&self) -> &str {
        "surface_resistance"
    }

    fn transform_voltages(&self, _ctx: &VoltageContext<'_>, voltages_v: &mut [f64]) {
        for (v, f) in voltages_v.iter_mut().zip(&self.factors) {
            *v *= f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voltage_decays_towards_the_tip_and_matches_the_line_solution() {
        let model = ModelConfig {
            elements: 4,
            ..ModelConfig::default()
        };
        let s = SurfaceResistance {
            electrode_resistance_ohm: 5.0,
        };
        let f = s.element_factors(&model);
        assert!(f.windows(2).all(|w| w[1] < w[0]), "{f:?}");
        assert!(f.iter().all(|v| *v > 0.0 && *v < 1.0));
        // The element means integrate the cosh profile: check one by quadrature.
        let l = model.fin.length_m;
        let lam = s.decay_length_m(&model);
        let prof = |x: f64| ((l - x) / lam).cosh() / (l / lam).cosh();
        let m = 2000;
        let (a, b) = (0.75 * l, l);
        let mean: f64 = (0..m)
            .map(|k| prof(a + (k as f64 + 0.5) / m as f64 * (b - a)))
            .sum::<f64>()
            / m as f64;
        assert!((mean - f[3]).abs() < 1e-6, "{mean} {}", f[3]);
        // lambda = L / sqrt(R_s (1/R1 + 1/R2)) for Table 4.3 (R1 = 9.80, R2 = 145 ohm).
        let g: f64 = 1.0 / 9.8002 + 1.0 / 145.0;
        assert!((lam - l / (5.0 * g).sqrt()).abs() < 1e-6);
        let none = SurfaceResistance {
            electrode_resistance_ohm: 0.0,
        };
        assert_eq!(none.element_factors(&model), vec![1.0; 4]);
    }
}
