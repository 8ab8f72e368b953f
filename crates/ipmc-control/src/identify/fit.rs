//! Fitting the transfer functions of ch 6.1 to the period-averaged step responses by
//! simulation-error minimization (the output of the candidate model driven by the same step,
//! compared sample by sample, minimized with the shared Levenberg-Marquardt of
//! `ipmc_fit`):
//!
//! - G11 = `K/(a2 s^2 + a1 s + 1)` (the form of eq 6.1-6.2) from an amplitude step;
//! - G12 = `c s/(s^2 + b1 s + b0)` (eq 6.3: zero steady-state effect, eq 6.4) from the speed
//!   change a bias step causes;
//! - G22 = `(n1 s + n0)/(s^2 + d1 s + d0)` (eq 6.5) from the heading change.
//!
//! Denominator coefficients are kept positive, so every candidate is stable. The fit quality
//! is MATLAB's normalized fit, `100 (1 - |y - y_hat|/|y - mean y|)`.

use super::experiments::{Experiment, ExperimentRecord, PlantExperimentsConfig};
use crate::error::ControlError;
use crate::lti::{LtiSim, Sig, StateSpace, Tf};
use crate::plant::{EntryFit, IdentificationSummary, LinearPlant, NamedPlant};
use ipmc_fit::{fit_percent, levenberg_marquardt, LmOptions, Param};

/// One identified entry.
#[derive(Debug, Clone)]
pub struct EntryIdentification {
    /// The fitted transfer function.
    pub tf: Tf,
    /// Fit percent per experiment used.
    pub fit_percent: Vec<f64>,
    /// Step heights of those experiments, V.
    pub steps_v: Vec<f64>,
}

/// The identified plant with its fits.
#[derive(Debug, Clone)]
pub struct PlantIdentification {
    /// The plant (G11 from the first amplitude step).
    pub plant: LinearPlant,
    /// G11 at every amplitude step (eq 6.1 and 6.2 are two of them).
    pub g11: Vec<EntryIdentification>,
    /// G12.
    pub g12: EntryIdentification,
    /// G22.
    pub g22: EntryIdentification,
}

/// Step response of `g` to a step of `height` at `t = t0`, on the times `t` (exact ZOH).
fn step_response(g: &Tf, height: f64, t: &[f64], t0: f64) -> Result<Vec<f64>, ControlError> {
    let mut sim = LtiSim::new(StateSpace::from_tf(g, "candidate")?);
    let mut out = Vec::with_capacity(t.len());
    let mut now = t0;
    for &tk in t {
        if tk > now {
            let y = sim.advance(&[height], tk - now)?;
            now = tk;
            out.push(y[0]);
        } else {
            out.push(0.0);
        }
    }
    Ok(out)
}

type Residual<'a> = Box<dyn FnMut(&[f64], &mut [f64]) -> Result<(), ControlError> + 'a>;

fn fit_entry(
    params: &[Param],
    build: impl Fn(&[f64]) -> Result<Tf, ControlError> + Copy,
    data: &[(Vec<f64>, Vec<f64>, f64, f64)],
) -> Result<EntryIdentification, ControlError> {
    let n: usize = data.iter().map(|d| d.0.len()).sum();
    // Scale each experiment by its output range so both bias steps weigh the same.
    let scales: Vec<f64> = data
        .iter()
        .map(|d| d.1.iter().fold(0.0_f64, |m, y| m.max(y.abs())).max(1e-12))
        .collect();
    let mut residual: Residual<'_> = Box::new(|p: &[f64], r: &mut [f64]| {
        let g = build(p)?;
        let mut k = 0;
        for (d, s) in data.iter().zip(&scales) {
            let yhat = step_response(&g, d.2, &d.0, d.3)?;
            for (yh, y) in yhat.iter().zip(&d.1) {
                r[k] = (yh - y) / s;
                k += 1;
            }
        }
        Ok(())
    });
    let opts = LmOptions {
        max_iterations: 300,
        ..LmOptions::default()
    };
    let report = levenberg_marquardt(params, n, &opts, &mut residual).map_err(|e| {
        ControlError::design(
            "plant identification",
            format!("the fit did not converge: {e}"),
        )
    })?;
    let tf = build(&report.values)?;
    let mut fits = Vec::new();
    for d in data {
        let yhat = step_response(&tf, d.2, &d.0, d.3)?;
        fits.push(fit_percent(&d.1, &yhat));
    }
    Ok(EntryIdentification {
        tf,
        fit_percent: fits,
        steps_v: data.iter().map(|d| d.2).collect(),
    })
}

fn g11_from(p: &[f64]) -> Result<Tf, ControlError> {
    Tf::from_descending(&[p[0]], &[p[2], p[1], 1.0])
}

fn g12_from(p: &[f64]) -> Result<Tf, ControlError> {
    Tf::from_descending(&[p[0], 0.0], &[1.0, p[1], p[2]])
}

fn g22_from(p: &[f64]) -> Result<Tf, ControlError> {
    Tf::from_descending(&[p[0], p[1]], &[1.0, p[2], p[3]])
}

/// Fits G11, G12 and G22 to the records of [`PlantExperimentsConfig::experiments`].
pub fn identify_plant(
    cfg: &PlantExperimentsConfig,
    records: &[ExperimentRecord],
    description: &str,
) -> Result<PlantIdentification, ControlError> {
    let mut g11 = Vec::new();
    for r in records {
        if let Experiment::AmplitudeStep { amplitude_v } = r.experiment {
            let n = r.speed_mps.len();
            let v_end = r.speed_mps[n.saturating_sub(n / 10)..].iter().sum::<f64>()
                / (n / 10).max(1) as f64;
            let k0 = (v_end / amplitude_v).max(1e-6);
            // Time to 63 % as the first guess of the time constants.
            let t63 = r
                .t_s
                .iter()
                .zip(&r.speed_mps)
                .find(|(_, v)| **v >= 0.63 * v_end)
                .map_or(5.0, |(t, _)| t.max(0.5));
            let params = [
                Param::positive("gain_mps_per_v", k0),
                Param::positive("a1_s", 1.2 * t63),
                Param::positive("a2_s2", 0.3 * t63 * t63),
            ];
            let data = vec![(r.t_s.clone(), r.speed_mps.clone(), amplitude_v, 0.0)];
            g11.push(fit_entry(&params, g11_from, &data)?);
        }
    }
    let base = records
        .iter()
        .find(|r| matches!(r.experiment, Experiment::BiasStep { bias_v, .. } if bias_v == 0.0))
        .ok_or_else(|| {
            ControlError::design(
                "plant identification",
                "the unbiased reference run is missing",
            )
        })?;
    let mut speed_data = Vec::new();
    let mut heading_data = Vec::new();
    for r in records {
        if let Experiment::BiasStep {
            bias_v, t_step_s, ..
        } = r.experiment
        {
            if bias_v == 0.0 {
                continue;
            }
            let idx: Vec<usize> = (0..r.t_s.len()).filter(|&k| r.t_s[k] >= t_step_s).collect();
            let t: Vec<f64> = idx.iter().map(|&k| r.t_s[k]).collect();
            let dv: Vec<f64> = idx
                .iter()
                .map(|&k| r.speed_mps[k] - base.speed_mps[k])
                .collect();
            let dh: Vec<f64> = idx
                .iter()
                .map(|&k| r.heading_rad[k] - base.heading_rad[k])
                .collect();
            speed_data.push((t.clone(), dv, bias_v, t_step_s));
            heading_data.push((t, dh, bias_v, t_step_s));
        }
    }
    if speed_data.is_empty() || g11.is_empty() {
        return Err(ControlError::design(
            "plant identification",
            "need at least one amplitude step and one nonzero bias step",
        ));
    }
    // Starting points: the seed's eq 6.3 and 6.5, with the signs the data show.
    let peak = speed_data[0]
        .1
        .iter()
        .fold(0.0_f64, |m, &x| if x.abs() > m.abs() { x } else { m })
        / speed_data[0].2;
    let c0 = if peak.abs() > 0.0 {
        peak * 0.8
    } else {
        -0.00094248
    };
    let g12 = fit_entry(
        &[
            Param::free("c_mps_per_v", c0).with_scale(c0.abs().max(1e-6)),
            Param::positive("b1_per_s", 0.5),
            Param::positive("b0_per_s2", 0.3948),
        ],
        g12_from,
        &speed_data,
    )?;
    let h_end = heading_data[0].1.last().copied().unwrap_or(0.0) / heading_data[0].2;
    let n0 = 0.08212 * h_end.abs().max(1e-3) * h_end.signum().max(-1.0);
    let g22 = fit_entry(
        &[
            Param::free("n1_rad_per_v", 0.1098 * n0.signum()).with_scale(0.1),
            Param::free("n0_rad_per_vs", n0).with_scale(n0.abs().max(1e-3)),
            Param::positive("d1_per_s", 0.5738),
            Param::positive("d0_per_s2", 0.08212),
        ],
        g22_from,
        &heading_data,
    )?;
    let _ = cfg;
    let plant = LinearPlant::new(
        description.to_string(),
        [
            g11[0].tf.clone(),
            g12.tf.clone(),
            Tf::zero(),
            g22.tf.clone(),
        ],
    )?;
    Ok(PlantIdentification {
        plant,
        g11,
        g12,
        g22,
    })
}

fn poles(g: &Tf) -> String {
    let mut p = g.poles();
    p.sort_by(|a, b| b.re.total_cmp(&a.re));
    p.iter()
        .map(|z| {
            if z.im.abs() < 1e-9 {
                format!("{}", Sig(z.re))
            } else {
                format!(
                    "{}{}{}j",
                    Sig(z.re),
                    if z.im < 0.0 { "-" } else { "+" },
                    Sig(z.im.abs())
                )
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl PlantIdentification {
    /// The summary stored in the plant file.
    pub fn summary(&self, scenario: &str) -> IdentificationSummary {
        let e = |x: &EntryIdentification| EntryFit {
            fit_percent: x.fit_percent.iter().copied().fold(f64::INFINITY, f64::min),
            step_v: x.steps_v[0],
        };
        IdentificationSummary {
            scenario: scenario.to_string(),
            g11: e(&self.g11[0]),
            g12: e(&self.g12),
            g22: e(&self.g22),
        }
    }

    /// A table comparing every identified entry with the seed's eq 6.1-6.5.
    pub fn comparison_table(&self) -> String {
        let seed = NamedPlant::SeedEq8_2.plant();
        let seed35 = NamedPlant::SeedEq6_2.plant();
        let mut rows: Vec<(String, &Tf, &Tf, &Vec<f64>)> = Vec::new();
        for (k, g) in self.g11.iter().enumerate() {
            let (name, s) = match k {
                0 => (
                    format!("G11 at {} V (eq 6.1)", g.steps_v[0]),
                    seed.entry(0, 0),
                ),
                _ => (
                    format!("G11 at {} V (eq 6.2)", g.steps_v[0]),
                    seed35.entry(0, 0),
                ),
            };
            rows.push((name, &g.tf, s, &g.fit_percent));
        }
        rows.push((
            "G12 (eq 6.3)".into(),
            &self.g12.tf,
            seed.entry(0, 1),
            &self.g12.fit_percent,
        ));
        rows.push((
            "G22 (eq 6.5)".into(),
            &self.g22.tf,
            seed.entry(1, 1),
            &self.g22.fit_percent,
        ));
        let mut out = String::new();
        for (name, g, s, fit) in rows {
            let fits: Vec<String> = fit.iter().map(|f| format!("{f:.1} %")).collect();
            out.push_str(&format!("{name}\n"));
            out.push_str(&format!(
                "  identified: {}   fit {}\n",
                g.with_unit_constant_den().pretty(),
                fits.join(", ")
            ));
            out.push_str(&format!(
                "  seed:       {}\n",
                s.with_unit_constant_den().pretty()
            ));
            out.push_str(&format!(
                "  DC gain:    {} (seed {})   high-frequency gain {} (seed {})\n",
                Sig(g.dc_gain()),
                Sig(s.dc_gain()),
                Sig(g.high_frequency_gain()),
                Sig(s.high_frequency_gain())
            ));
            out.push_str(&format!("  poles:      {} (seed {})\n", poles(g), poles(s)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic(cfg: &PlantExperimentsConfig, truth: &LinearPlant) -> Vec<ExperimentRecord> {
        // Records generated by a known linear plant: the fit must recover it.
        let t: Vec<f64> = (0..=(cfg.duration_s * cfg.sample_rate_hz) as usize)
            .map(|k| k as f64 / cfg.sample_rate_hz)
            .collect();
        cfg.experiments()
            .into_iter()
            .map(|e| {
                let (speed, heading) = match e {
                    Experiment::AmplitudeStep { amplitude_v } => (
                        step_response(truth.entry(0, 0), amplitude_v, &t, 0.0).unwrap(),
                        vec![0.0; t.len()],
                    ),
                    Experiment::BiasStep {
                        amplitude_v,
                        bias_v,
                        t_step_s,
                    } => {
                        let base = step_response(truth.entry(0, 0), amplitude_v, &t, 0.0).unwrap();
                        let dv = step_response(truth.entry(0, 1), bias_v, &t, t_step_s).unwrap();
                        let dh = step_response(truth.entry(1, 1), bias_v, &t, t_step_s).unwrap();
                        (base.iter().zip(&dv).map(|(a, b)| a + b).collect(), dh)
                    }
                };
                ExperimentRecord {
                    experiment: e,
                    t_s: t.clone(),
                    speed_mps: speed,
                    heading_rad: heading,
                }
            })
            .collect()
    }

    #[test]
    fn fits_recover_the_seed_plant_from_its_own_step_responses() {
        let cfg = PlantExperimentsConfig::default();
        let truth = NamedPlant::SeedEq8_2.plant();
        let id = identify_plant(&cfg, &synthetic(&cfg, &truth), "synthetic").unwrap();
        let s = crate::lti::C64::new(0.0, 0.7);
        for (i, j) in [(0, 0), (0, 1), (1, 1)] {
            let (a, b) = (id.plant.entry(i, j).eval(s), truth.entry(i, j).eval(s));
            assert!(
                (a - b).norm() < 1e-4 * b.norm(),
                "G{}{}: {} vs {}",
                i + 1,
                j + 1,
                id.plant.entry(i, j).pretty(),
                truth.entry(i, j).pretty()
            );
        }
        assert!(id.g12.fit_percent.iter().all(|&f| f > 99.0));
        assert!(id.g22.fit_percent.iter().all(|&f| f > 99.0));
        let table = id.comparison_table();
        assert!(
            table.contains("G22 (eq 6.5)") && table.contains("fit 100.0 %"),
            "{table}"
        );
    }
}
