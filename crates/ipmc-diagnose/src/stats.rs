//! Distributions behind the residual tests: the regularized upper incomplete gamma
//! function (the chi-square survival function of the Ljung-Box test) by its series and
//! continued fraction (Press et al., Numerical Recipes, ch 6.2), built on the shared
//! `fit::ln_gamma`.

use ipmc_fit::ln_gamma;

/// `Q(a, x) = Gamma(a, x) / Gamma(a)`, the regularized upper incomplete gamma function.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if a.is_nan() || a <= 0.0 || x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        // Series for P(a, x).
        let mut ap = a;
        let mut sum = 1.0 / a;
        let mut del = sum;
        for _ in 0..1000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        (1.0 - sum * (-x + a * x.ln() - gln).exp()).clamp(0.0, 1.0)
    } else {
        // Lentz's continued fraction for Q(a, x).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        ((-x + a * x.ln() - gln).exp() * h).clamp(0.0, 1.0)
    }
}

/// Survival function of the chi-square distribution with `dof` degrees of freedom.
pub fn chi2_survival(x: f64, dof: f64) -> f64 {
    gamma_q(0.5 * dof, 0.5 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_tail_values() {
        // Tabulated 5 % critical values: 3.841 (1 dof), 18.307 (10 dof), 31.410 (20 dof).
        assert!((chi2_survival(3.841, 1.0) - 0.05).abs() < 2e-4);
        assert!((chi2_survival(18.307, 10.0) - 0.05).abs() < 2e-4);
        assert!((chi2_survival(31.410, 20.0) - 0.05).abs() < 2e-4);
        // Two degrees of freedom: exp(-x / 2) exactly.
        assert!((chi2_survival(7.0, 2.0) - (-3.5f64).exp()).abs() < 1e-12);
        assert_eq!(chi2_survival(0.0, 3.0), 1.0);
    }
}
