//! Electrical identification: `R1`, `R2`, `C` (and `tau_Q = R1 C`) of the RC model
//! (eq 2.1, 2.2) from a voltage and the measured terminal current (seed ch 3.2 with the
//! chirp of eq 3.22 / Table 3.3, ch 4.3.4 with a step; Tables 3.4 and 4.3).
//!
//! The fit is output-error: the current of eq 2.2, `I/V = (C (R1 + R2) s + 1) /
//! (R1 R2 C s + R2)`, is simulated from rest over the whole record with
//! [`simulate_strip`] (exact for a voltage linear between samples, so irregular sampling is
//! fine) and compared with the measurement, plus a constant offset of the current sensor.
//!
//! Starting point: for a fixed `tau_Q` the current is linear in `1/R2`, `C` and the
//! offset (`I = V/R2 + C d/dt[V/(tau_Q s + 1)] + offset`), so a scan over `tau_Q` on a
//! logarithmic grid with a linear least-squares fit at each point finds the global
//! basin of the simulation error; Levenberg-Marquardt then refines all four constants
//! from the best few grid minima.

use super::data::{check_excitation, check_series, check_time_constants, check_varies, log_grid};
use super::error::IdentifyError;
use super::estimate::Estimate;
use crate::electro::simulate_strip;
use crate::error::ModelError;
use crate::math::DMat;
use crate::params::ElectricalParams;
use ipmc_fit::{
    fit_percent, linear_least_squares, multi_start, FitError, FitReport, LmOptions, Param,
};

/// Options of [`identify_electrical`].
#[derive(Debug, Clone, PartialEq)]
pub struct ElectricalOptions {
    /// Fit a constant offset of the current sensor, ampere. Default true. Needs samples
    /// at a different voltage (for a step: some samples before it), because a constant
    /// offset and the leak `V/R2` under a constant voltage are indistinguishable.
    pub fit_offset: bool,
}

impl Default for ElectricalOptions {
    fn default() -> Self {
        Self { fit_offset: true }
    }
}

/// The result of [`identify_electrical`].
#[derive(Debug, Clone)]
pub struct ElectricalFit {
    /// Series (electrolyte) resistance `R1` of Fig. 2.3, ohm.
    pub r1_ohm: Estimate,
    /// Parallel (leakage) resistance `R2`, ohm.
    pub r2_ohm: Estimate,
    /// Double-layer capacitance `C`, farad.
    pub capacitance_f: Estimate,
    /// `tau_Q = R1 C`, seconds (delta-method standard error).
    pub tau_q_s: Estimate,
    /// Offset of the current sensor, ampere (when fitted).
    pub current_offset_a: Option<Estimate>,
    /// MATLAB-style NRMSE fit of the simulated to the measured current, percent.
    pub fit_percent: f64,
    /// Root-mean-square residual, ampere.
    pub rms_residual_a: f64,
    /// The simulated current including the offset, ampere, at the sample times.
    pub fitted_current_a: Vec<f64>,
    /// The underlying least-squares report (covariance, correlations, iterations).
    pub report: FitReport,
    /// Cautions about the data or the fit.
    pub warnings: Vec<String>,
}

impl ElectricalFit {
    /// The identified constants merged into `base`: `r2_ohm`, `capacitance_f` and
    /// `tau_q_s` replaced; the moment constants kept from `base`.
    pub fn params(&self, base: &ElectricalParams) -> ElectricalParams {
        ElectricalParams {
            r2_ohm: self.r2_ohm.value,
            capacitance_f: self.capacitance_f.value,
            tau_q_s: self.tau_q_s.value,
            ..*base
        }
    }

    /// Every estimate, fitted and derived, in report order.
    pub fn estimates(&self) -> Vec<Estimate> {
        let mut v = vec![
            self.r1_ohm.clone(),
            self.r2_ohm.clone(),
            self.capacitance_f.clone(),
            self.tau_q_s.clone(),
        ];
        v.extend(self.current_offset_a.clone());
        v
    }
}

/// The RC-only parameter set used to simulate the current. The moment path does not
/// affect the current; `tau_u = tau_Q` makes its pole cancel exactly in the charge.
fn rc_params(r1_ohm: f64, r2_ohm: f64, capacitance_f: f64) -> ElectricalParams {
    let tau = r1_ohm * capacitance_f;
    ElectricalParams {
        r2_ohm,
        capacitance_f,
        tau_q_s: tau,
        k_u_nm_per_c: 0.0,
        tau_u_s: tau,
        tau_u2_s: 0.0,
    }
}

/// The terminal current of eq 2.2 from rest under `voltage_v`, ampere.
pub fn simulate_current(
    t_s: &[f64],
    voltage_v: &[f64],
    r1_ohm: f64,
    r2_ohm: f64,
    capacitance_f: f64,
) -> Result<Vec<f64>, ModelError> {
    let p = rc_params(r1_ohm, r2_ohm, capacitance_f);
    check_time_constants(p.tau_q_s, p.tau_u_s)?;
    Ok(simulate_strip(&p, t_s, voltage_v)?.current_a)
}

/// Identifies `R1`, `R2`, `C` from `(t_s, voltage_v, current_a)` (see the module
/// documentation). The record must start from rest: zero voltage (and no charge) at the
/// first sample, or the instant a step is applied.
pub fn identify_electrical(
    t_s: &[f64],
    voltage_v: &[f64],
    current_a: &[f64],
    options: &ElectricalOptions,
) -> Result<ElectricalFit, IdentifyError> {
    let n = check_series(t_s, &[("voltage_v", voltage_v), ("current_a", current_a)])?;
    check_excitation(voltage_v)?;
    check_varies("current_a", current_a, "current")?;
    let vmax = voltage_v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let vmin_spread = voltage_v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if options.fit_offset && vmin_spread.1 - vmin_spread.0 <= 1e-9 * vmax {
        return Err(IdentifyError::column(
            "voltage_v",
            "the voltage is the same in every sample, so a current-sensor offset cannot be told apart from the leak V/R2",
            "record some samples at 0 V before the step, or do not fit the offset (`--no-offset`)",
        ));
    }
    let duration = t_s[n - 1] - t_s[0];
    let min_dt = t_s
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let mut dts: Vec<f64> = t_s.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let median_dt = dts[dts.len() / 2];

    // Variable-projection scan over tau_Q (see the module documentation).
    let grid = log_grid(0.05 * min_dt, 10.0 * duration, 60);
    let mut scan: Vec<(f64, f64, [f64; 3])> = Vec::new();
    for &tau in &grid {
        // Unit capacitance, no leak: the current is d/dt of V/(tau s + 1).
        let y1 = simulate_current(t_s, voltage_v, tau, 1e300, 1.0)?;
        let cols = if options.fit_offset { 3 } else { 2 };
        let design = DMat::from_fn(n, cols, |i, j| match j {
            0 => voltage_v[i],
            1 => y1[i],
            _ => 1.0,
        });
        let names = ["1/r2_ohm", "capacitance_f", "current_offset_a"];
        match linear_least_squares(&design, current_a, &names[..cols]) {
            Ok(f) => {
                let g = f.coefficients[0];
                let c = f.coefficients[1];
                let d = if cols == 3 { f.coefficients[2] } else { 0.0 };
                if g > 0.0 && c > 0.0 {
                    scan.push((tau, f.ssr, [1.0 / g, c, d]));
                }
            }
            // Near the ends of the grid the columns can become collinear (tau far below
            // the sample interval makes y1 proportional to V); skip such points.
            Err(FitError::Unidentifiable { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    if scan.is_empty() {
        return Err(IdentifyError::column(
            "current_a",
            "no RC circuit with positive R1, R2 and C reproduces the current",
            "check the sign of the current (positive into the strip for a positive voltage) and that current_a is in ampere",
        ));
    }
    // Starts: the best grid point and the best other local minima of the scan.
    let mut minima: Vec<usize> = (0..scan.len())
        .filter(|&k| {
            (k == 0 || scan[k].1 <= scan[k - 1].1)
                && (k + 1 == scan.len() || scan[k].1 <= scan[k + 1].1)
        })
        .collect();
    minima.sort_by(|a, b| scan[*a].1.total_cmp(&scan[*b].1));
    minima.truncate(3);
    let current_rms = (current_a.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let starts: Vec<Vec<f64>> = minima
        .iter()
        .map(|&k| {
            let (tau, _, [r2, c, d]) = scan[k];
            let mut s = vec![tau / c, r2, c];
            if options.fit_offset {
                s.push(d);
            }
            s
        })
        .collect();
    // Each constant may move four decades from its best grid start: far enough for
    // any fit, near enough that the simulation always runs.
    let span = |name: &str, k: usize| {
        let lo = starts.iter().map(|s| s[k]).fold(f64::INFINITY, f64::min);
        let hi = starts.iter().map(|s| s[k]).fold(0.0, f64::max);
        Param::log_interval(name, starts[0][k], lo * 1e-4, hi * 1e4)
    };
    let mut params = vec![
        span("r1_ohm", 0),
        span("r2_ohm", 1),
        span("capacitance_f", 2),
    ];
    if options.fit_offset {
        params.push(Param::free("current_offset_a", starts[0][3]).with_scale(current_rms));
    }
    let ms = multi_start(&params, n, &starts, &LmOptions::default(), |x, r| {
        let i = simulate_current(t_s, voltage_v, x[0], x[1], x[2])?;
        let d = if x.len() > 3 { x[3] } else { 0.0 };
        for k in 0..n {
            r[k] = current_a[k] - (i[k] + d);
        }
        Ok::<(), ModelError>(())
    })?;
    let rep = ms.best;
    let (r1, r2, c) = (rep.values[0], rep.values[1], rep.values[2]);
    let offset = if options.fit_offset {
        rep.values[3]
    } else {
        0.0
    };
    let fitted: Vec<f64> = simulate_current(t_s, voltage_v, r1, r2, c)?
        .into_iter()
        .map(|i| i + offset)
        .collect();
    let fit = fit_percent(current_a, &fitted);
    let mut grad = vec![0.0; rep.n_params()];
    grad[0] = c;
    grad[2] = r1;
    let tau = r1 * c;
    let mut warnings = rep.warnings.clone();
    if fit < 80.0 {
        warnings.push(format!(
            "the RC model explains the current only to {fit:.1} %: check that the record starts from rest and that current_a is the strip's terminal current"
        ));
    }
    if tau < 2.0 * median_dt {
        warnings.push(format!(
            "tau_Q = {tau:.3e} s is shorter than two sample intervals ({median_dt:.3e} s): R1 rests on the first samples after each voltage change; sample faster"
        ));
    }
    if duration < 3.0 * tau {
        warnings.push(format!(
            "the record ({duration:.3} s) covers less than 3 tau_Q: C and R2 are poorly determined; record longer"
        ));
    }
    Ok(ElectricalFit {
        r1_ohm: Estimate::fitted("r1_ohm", r1, rep.std_errors[0]),
        r2_ohm: Estimate::fitted("r2_ohm", r2, rep.std_errors[1]),
        capacitance_f: Estimate::fitted("capacitance_f", c, rep.std_errors[2]),
        tau_q_s: Estimate::derived("tau_q_s", tau, rep.derived_std_error(&grad), "R1 C"),
        current_offset_a: options
            .fit_offset
            .then(|| Estimate::fitted("current_offset_a", offset, rep.std_errors[3])),
        fit_percent: fit,
        rms_residual_a: (rep.ssr / n as f64).sqrt(),
        fitted_current_a: fitted,
        report: rep,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::synth::{chirp_table_3_3, step_record, Rng};

    /// Noisy, offset current of a strip with `p` under `(t, v)`.
    fn measure(
        p: &ElectricalParams,
        t: &[f64],
        v: &[f64],
        noise_frac: f64,
        offset_a: f64,
        seed: u64,
    ) -> Vec<f64> {
        let i = simulate_strip(p, t, v).unwrap().current_a;
        let peak = i.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut rng = Rng::new(seed);
        i.iter()
            .map(|x| x + offset_a + noise_frac * peak * rng.normal())
            .collect()
    }

    fn check(fit: &ElectricalFit, p: &ElectricalParams, rel_tol: f64) {
        for (est, truth) in [
            (&fit.r1_ohm, p.r1_ohm()),
            (&fit.r2_ohm, p.r2_ohm),
            (&fit.capacitance_f, p.capacitance_f),
            (&fit.tau_q_s, p.tau_q_s),
        ] {
            let err = (est.value - truth).abs();
            assert!(
                err < rel_tol * truth,
                "{}: {} vs {truth} (se {})",
                est.name,
                est.value,
                est.std_error
            );
            // The reported uncertainty must cover the error (5 standard errors).
            assert!(
                err < 5.0 * est.std_error + 1e-12 * truth,
                "{}: error {err} vs se {}",
                est.name,
                est.std_error
            );
        }
    }

    /// Table 3.4 from the chirp of Table 3.3 (eq 3.22). The printed amplitude of 750 (most
    /// likely millivolts) is applied as 0.75 V, and the sweep is shortened from T = 1000 s
    /// to 20 s at 1 kHz so the test runs in well under a second; 1 % noise and a 5 mA offset.
    #[test]
    fn table_3_4_from_a_chirp_of_table_3_3() {
        let p = ElectricalParams::table_3_2_3_4();
        let (t, v) = chirp_table_3_3(0.75, 20.0, 1e-3);
        let i = measure(&p, &t, &v, 0.01, 5e-3, 34);
        let fit = identify_electrical(&t, &v, &i, &ElectricalOptions::default()).unwrap();
        check(&fit, &p, 0.02);
        let off = fit.current_offset_a.as_ref().unwrap();
        assert!((off.value - 5e-3).abs() < 5.0 * off.std_error, "{off:?}");
        assert!(fit.fit_percent > 95.0, "{}", fit.fit_percent);
    }

    /// Table 4.3 from a 4 V step (ch 4.3.4) after 2 s at rest, 50 Hz for 20 s, 1 % noise,
    /// -3 mA offset.
    #[test]
    fn table_4_3_from_a_4_v_step() {
        let p = ElectricalParams::table_4_3();
        let (t, v) = step_record(4.0, 2.0, 22.0, 0.02);
        let i = measure(&p, &t, &v, 0.01, -3e-3, 43);
        let fit = identify_electrical(&t, &v, &i, &ElectricalOptions::default()).unwrap();
        check(&fit, &p, 0.02);
        assert!(fit.fit_percent > 90.0, "{}", fit.fit_percent);
        // Merging keeps the moment constants of the base.
        let merged = fit.params(&ElectricalParams::table_3_2_3_4());
        assert_eq!(merged.tau_u_s, 2.371);
        assert_eq!(merged.r2_ohm, fit.r2_ohm.value);
    }

    /// Irregular sampling (jittered sample times) and a step at the first sample without
    /// an offset to fit.
    #[test]
    fn irregular_sampling_and_no_offset() {
        let p = ElectricalParams::table_4_3();
        let mut rng = Rng::new(7);
        let mut t = vec![0.0];
        while *t.last().unwrap() < 15.0 {
            let last = *t.last().unwrap();
            t.push(last + 0.03 + 0.04 * rng.uniform());
        }
        let v = vec![4.0; t.len()];
        let i = measure(&p, &t, &v, 0.005, 0.0, 8);
        let e = identify_electrical(&t, &v, &i, &ElectricalOptions::default()).unwrap_err();
        assert!(e.to_string().contains("before the step"), "{e}");
        let fit =
            identify_electrical(&t, &v, &i, &ElectricalOptions { fit_offset: false }).unwrap();
        check(&fit, &p, 0.02);
        assert!(fit.current_offset_a.is_none());
    }

    #[test]
    fn wrong_sign_current_is_explained() {
        let p = ElectricalParams::table_4_3();
        let (t, v) = step_record(4.0, 1.0, 10.0, 0.05);
        let i: Vec<f64> = measure(&p, &t, &v, 0.0, 0.0, 1)
            .iter()
            .map(|x| -x)
            .collect();
        let e = identify_electrical(&t, &v, &i, &ElectricalOptions::default()).unwrap_err();
        assert!(e.to_string().contains("sign of the current"), "{e}");
    }
}

/// The long validation (run with `cargo test -p ipmc-model --release -- --ignored
/// full_table_3_3_chirp --nocapture`): the chirp of Table 3.3 over its full T = 1000 s at
/// 1 kHz (one million samples, amplitude 0.75 V), 1 % noise and a 5 mA offset.
#[cfg(test)]
mod validation {
    use super::*;
    use crate::identify::synth::{chirp_table_3_3, Rng};

    #[test]
    #[ignore]
    fn full_table_3_3_chirp() {
        let p = ElectricalParams::table_3_2_3_4();
        let (t, v) = chirp_table_3_3(0.75, 1000.0, 1e-3);
        let i = simulate_strip(&p, &t, &v).unwrap().current_a;
        let peak = i.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut rng = Rng::new(3);
        let i: Vec<f64> = i
            .iter()
            .map(|x| x + 5e-3 + 0.01 * peak * rng.normal())
            .collect();
        let started = std::time::Instant::now();
        let fit = identify_electrical(&t, &v, &i, &ElectricalOptions::default()).unwrap();
        for e in fit.estimates() {
            println!("{:<18} {:.6e} +- {:.3e}", e.name, e.value, e.std_error);
        }
        println!(
            "fit {:.2} %, {:.1} s",
            fit.fit_percent,
            started.elapsed().as_secs_f64()
        );
        for (est, truth) in [
            (&fit.r2_ohm, 78.0),
            (&fit.capacitance_f, 1.382e-2),
            (&fit.tau_q_s, 0.0106),
        ] {
            assert!(
                (est.value - truth).abs() < 0.01 * truth,
                "{}: {}",
                est.name,
                est.value
            );
        }
    }
}
