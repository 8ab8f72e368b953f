//! Configuration of the MIMO model reference adaptive controller (`kind: mrac`, ch 8).

use crate::controller::{LimitsConfig, VoltagePriority};
use crate::error::{require_finite, require_non_negative, require_positive, ControlError};
use serde::{Deserialize, Serialize};

fn one() -> f64 {
    1.0
}

fn two() -> f64 {
    2.0
}

fn half() -> f64 {
    0.5
}

fn prefilter() -> Option<f64> {
    Some(5.0)
}

fn mm_per_m() -> f64 {
    1000.0
}

fn deg_per_rad() -> f64 {
    180.0 / std::f64::consts::PI
}

fn two_hz() -> f64 {
    2.0
}

fn wide_limits() -> LimitsConfig {
    LimitsConfig::default()
}

/// `kind: mrac`: output-feedback MRAC with SDU factorization of the high-frequency gain.
///
/// ```yaml
/// controller:
///   kind: mrac
///   plant: seed-eq-8.2      # only its structure and the signs of B_o's minors are used
///   gamma_speed: 1.0        # Gamma_1 = gamma_speed I (eq 8.42)
///   gamma_heading: 0.5      # Gamma_2 = gamma_heading I
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MracConfig {
    /// The plant whose structure (relative degree, observability index) and gain signs the
    /// design assumes: a built-in name or a plant YAML file. Required. Its parameters are not
    /// used by the control law: they are what the controller adapts to.
    pub plant: String,
    /// Pole `a` of the reference model `W_m = a lambda/((s + a)(s + lambda))` (eq 8.11 with
    /// `a_1 = a_2`, normalized to unit steady-state gain), rad/s. Default 2.
    #[serde(default = "two")]
    pub model_pole_rad_per_s: f64,
    /// `lambda` of `L(s) = s + lambda` (eq 8.31), also the second pole of `W_m`, rad/s.
    /// Default 2.
    #[serde(default = "two")]
    pub filter_pole_rad_per_s: f64,
    /// Root of the input/output filter polynomial `Lambda(s) = (s + lambda_f)^(nu-1)`
    /// (eq 8.19), rad/s. Default 1.
    #[serde(default = "one")]
    pub signal_filter_pole_rad_per_s: f64,
    /// Pole `p` of the bias prefilter `p/(s + p)` that gives the bias channel relative
    /// degree 2 (see the `mrac` module docs), rad/s, or none. Default 5.
    #[serde(default = "prefilter")]
    pub bias_prefilter_rad_per_s: Option<f64>,
    /// `gamma_1` of `Gamma_1 = gamma_1 I` (speed row, eq 8.42). Default 1.
    #[serde(default = "one")]
    pub gamma_speed: f64,
    /// `gamma_2` of `Gamma_2 = gamma_2 I` (heading row, eq 8.42). Default 0.5.
    #[serde(default = "half")]
    pub gamma_heading: f64,
    /// Sigma-modification `-sigma Gamma Theta` against parameter drift (0 = off, as in the
    /// seed), 1/s. Default 0.
    #[serde(default)]
    pub sigma: f64,
    /// Projection of `Theta` onto the ball `||Theta|| <= bound`, or none. Default none.
    #[serde(default)]
    pub parameter_norm_max: Option<f64>,
    /// Normalization `kappa` of the adaptive law, dimensionless (the signals in the
    /// adaptation units): `Theta_i' = -sgn(d_si) Gamma_i xi_i e_i / m_i^2` with
    /// `m_i^2 = 1 + kappa xi_i^T xi_i` (the normalized gradient law of sampled MRAC). 0 keeps
    /// the seed's unnormalized eq 8.40, which needs a 1 kHz loop; a positive value bounds the
    /// adaptation speed by `Gamma / kappa` whatever the signal size, so the law stays stable
    /// at a camera's 20 Hz. Default 0.
    #[serde(default)]
    pub normalization: f64,
    /// Speed units the adaptation works in, per m/s. Default 1000 (mm/s, as fig 8.1).
    #[serde(default = "mm_per_m")]
    pub speed_units_per_mps: f64,
    /// Heading units the adaptation works in, per rad. Default 57.2958 (degrees, as fig 8.1).
    #[serde(default = "deg_per_rad")]
    pub heading_units_per_rad: f64,
    /// Voltage limits. Default: amplitude 0..5 V, peak 5 V.
    #[serde(default = "wide_limits")]
    pub limits: LimitsConfig,
    /// Which channel keeps its voltage at the peak limit: `bias` (fig 5.7's order) or
    /// `amplitude`. Default `bias`.
    #[serde(default)]
    pub voltage_priority: VoltagePriority,
    /// Frequency of the fin voltage, Hz. Default 2.
    #[serde(default = "two_hz")]
    pub frequency_hz: f64,
}

impl MracConfig {
    /// The defaults for a design plant.
    pub fn for_plant(plant: &str) -> Self {
        MracConfig {
            plant: plant.to_string(),
            model_pole_rad_per_s: 2.0,
            filter_pole_rad_per_s: 2.0,
            signal_filter_pole_rad_per_s: 1.0,
            bias_prefilter_rad_per_s: prefilter(),
            gamma_speed: 1.0,
            gamma_heading: 0.5,
            sigma: 0.0,
            parameter_norm_max: None,
            normalization: 0.0,
            speed_units_per_mps: mm_per_m(),
            heading_units_per_rad: deg_per_rad(),
            limits: wide_limits(),
            voltage_priority: VoltagePriority::Bias,
            frequency_hz: 2.0,
        }
    }

    /// Checks every scalar.
    pub fn validate(&self, field: &str) -> Result<(), ControlError> {
        let f = |n: &str| format!("{field}.{n}");
        for (n, v) in [
            ("model_pole_rad_per_s", self.model_pole_rad_per_s),
            ("filter_pole_rad_per_s", self.filter_pole_rad_per_s),
            (
                "signal_filter_pole_rad_per_s",
                self.signal_filter_pole_rad_per_s,
            ),
            ("gamma_speed", self.gamma_speed),
            ("gamma_heading", self.gamma_heading),
            ("speed_units_per_mps", self.speed_units_per_mps),
            ("heading_units_per_rad", self.heading_units_per_rad),
            ("frequency_hz", self.frequency_hz),
        ] {
            require_positive(&f(n), v)?;
            require_finite(&f(n), v)?;
        }
        require_non_negative(&f("sigma"), self.sigma)?;
        require_non_negative(&f("normalization"), self.normalization)?;
        require_finite(&f("normalization"), self.normalization)?;
        require_finite(&f("sigma"), self.sigma)?;
        if let Some(p) = self.bias_prefilter_rad_per_s {
            require_positive(&f("bias_prefilter_rad_per_s"), p)?;
            require_finite(&f("bias_prefilter_rad_per_s"), p)?;
        }
        if let Some(m) = self.parameter_norm_max {
            require_positive(&f("parameter_norm_max"), m)?;
        }
        self.limits.validate(&f("limits"))
    }
}
