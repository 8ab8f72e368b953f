//! The fin's Kelvin-Voigt internal damping (`fin.internal_damping_s`) and the `K_u`
//! calibration that depends on it (issue 11; docs/model.md, "Internal damping" and
//! "Calibration").
//!
//! Both long tests are `#[ignore]`d measurements whose output docs/model.md and
//! docs/solver.md quote:
//!
//! ```text
//! cargo test --release -p ipmc-model --test internal_damping -- --ignored --nocapture
//! ```
//!
//! - `internal_damping_cost`: the default 60 s run (tethered, 4 V, 2 Hz) with the seed's
//!   undamped beam (the default) and with `eta/E = 0.002 s`, at n = 2, 3, 4, at the
//!   default accuracy and at rtol 1e-6: net speed, steps, rejections, right-hand sides,
//!   wall time (best of 3) and the accepted steps per 10 s window (a top beam mode that
//!   rang for good would keep the step count of the first window).
//! - `fit_k_u_calibration`: the fit of `params::K_U_CALIBRATION`, the factor on Table 4.3's
//!   `K_u` minimizing the squared log error of the three seed speeds at 2.5, 3.5 and 4 V
//!   (the same speed measure as `vehicle_fidelity.rs`: net forward speed over the last
//!   10 s of a 60 s run, rtol 1e-5, n = 2), by golden-section search on the log factor.
//!
//! The fast test checks the default itself: the seed's beam has no structural damping.

use std::sync::Arc;
use std::time::{Duration, Instant};

use ipmc_model::params::{ElectricalParams, FinParams, TABLE_4_3_K_U};
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{sim, InputConfig, ModelConfig};

#[test]
fn the_default_fin_is_the_seeds_undamped_beam() {
    // No measured loss factor of the strip is cited, so the default carries none; the
    // field stays for a user who has one.
    assert_eq!(FinParams::default().internal_damping_s, 0.0);
    assert_eq!(ModelConfig::default().fin.internal_damping_s, 0.0);
}

fn config(elements: usize, damping_s: f64, k_u_factor: f64) -> ModelConfig {
    let mut c = ModelConfig {
        elements,
        ..ModelConfig::default()
    };
    c.fin.internal_damping_s = damping_s;
    c.electrical = ElectricalParams {
        k_u_nm_per_c: TABLE_4_3_K_U * k_u_factor,
        ..c.electrical
    };
    c
}

#[test]
#[ignore = "measurement for docs/solver.md (about 30 s): cargo test --release -p ipmc-model --test internal_damping -- --ignored --nocapture"]
fn internal_damping_cost() {
    let k = ipmc_model::params::K_U_CALIBRATION;
    let tight = SolverOptions {
        rtol: 1e-6,
        atol: 1e-9,
        max_step_s: 0.01,
        ..SolverOptions::default()
    };
    for (label, solver) in [
        ("default accuracy", SolverOptions::default()),
        ("rtol 1e-6", tight),
    ] {
        println!("{label}:");
        for n in [2, 3, 4] {
            for damping_s in [0.0, 0.002] {
                let cfg = config(n, damping_s, k);
                let mut best = Duration::MAX;
                let mut result = None;
                for _ in 0..3 {
                    let input = Arc::new(InputConfig::sine(4.0, 0.0, 2.0));
                    let mut sim = Simulator::new(&cfg, vec![], &solver, input).unwrap();
                    let start = Instant::now();
                    let mut windows = Vec::new();
                    let mut last = 0;
                    for w in 1..=6 {
                        sim.advance_to(10.0 * w as f64).unwrap();
                        windows.push(sim.stats().steps - last);
                        last = sim.stats().steps;
                    }
                    best = best.min(start.elapsed());
                    result = Some((sim.stats().clone(), windows));
                }
                let (stats, windows) = result.unwrap();
                let input = Arc::new(InputConfig::sine(4.0, 0.0, 2.0));
                let run = sim::run(&cfg, vec![], &solver, input, 60.0, 10.0, &mut |_| {}).unwrap();
                println!(
                    "  n = {n}, eta/E = {damping_s}: net {:.4} mm/s, {} steps, {} rejected, \
                     {} rhs, {:.0} ms (best of 3); steps per 10 s {windows:?}",
                    run.summary.net_speed_mps * 1e3,
                    stats.steps,
                    stats.rejected,
                    stats.rhs_evals,
                    best.as_secs_f64() * 1e3,
                );
            }
        }
    }
}

/// Net forward speed over the last 10 s of a 60 s run (1 s windows), as in
/// `vehicle_fidelity.rs`.
fn steady_speed(cfg: &ModelConfig, amplitude_v: f64) -> f64 {
    let solver = SolverOptions {
        rtol: 1e-5,
        ..SolverOptions::default()
    };
    let input = Arc::new(InputConfig::sine(amplitude_v, 0.0, 2.0));
    let s = sim::run(cfg, vec![], &solver, input, 60.0, 10.0, &mut |_| {})
        .unwrap()
        .samples;
    let w = 10;
    let tail: Vec<f64> = (w..s.len())
        .filter(|&k| s[k].t_s - 0.5 > 49.5)
        .map(|k| ((s[k].x_m - s[k - w].x_m).powi(2) + (s[k].y_m - s[k - w].y_m).powi(2)).sqrt())
        .collect();
    tail.iter().sum::<f64>() / tail.len() as f64
}

const SEED_SPEEDS: [(f64, f64); 3] = [(2.5, 5.4e-3), (3.5, 8.3e-3), (4.0, 9.7e-3)];

/// Sum of squared log errors of the three seed speeds at `factor`.
fn log_misfit(damping_s: f64, factor: f64) -> f64 {
    let cfg = config(2, damping_s, factor);
    SEED_SPEEDS
        .iter()
        .map(|&(a, v_seed)| (steady_speed(&cfg, a) / v_seed).ln().powi(2))
        .sum()
}

#[test]
#[ignore = "the K_u fit (about 1 min): cargo test --release -p ipmc-model --test internal_damping -- --ignored --nocapture fit_k_u"]
fn fit_k_u_calibration() {
    for damping_s in [0.0, 0.002] {
        // Golden-section search on ln(factor) over [0.03, 0.10].
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (0.03f64.ln(), 0.10f64.ln());
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut fc, mut fd) = (
            log_misfit(damping_s, c.exp()),
            log_misfit(damping_s, d.exp()),
        );
        while (b - a) > 2e-3 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = log_misfit(damping_s, c.exp());
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = log_misfit(damping_s, d.exp());
            }
        }
        let best = (0.5 * (a + b)).exp();
        let rounded = (best * 1e4).round() / 1e4;
        let cfg = config(2, damping_s, rounded);
        let speeds: Vec<String> = SEED_SPEEDS
            .iter()
            .map(|&(amp, v_seed)| {
                let v = steady_speed(&cfg, amp);
                format!(
                    "{amp} V: {:.2} mm/s ({:+.1} %)",
                    v * 1e3,
                    (v / v_seed - 1.0) * 100.0
                )
            })
            .collect();
        println!(
            "eta/E = {damping_s}: best factor {best:.5}, rounded {rounded}: {}",
            speeds.join(", ")
        );
    }
}

/// Share (rms) of a signal sampled at `rate_hz` above `cut_hz`, and the frequency of its
/// largest line above `cut_hz` (direct DFT of the Hann-windowed signal, mean removed, so that
/// the 2 Hz stroke does not leak into the high band).
fn high_band(signal: &[f64], rate_hz: f64, cut_hz: f64) -> (f64, f64) {
    let n = signal.len();
    let mean = signal.iter().sum::<f64>() / n as f64;
    let (mut total, mut high, mut peak) = (0.0, 0.0, (0.0, 0.0));
    for k in 1..n / 2 {
        let (mut re, mut im) = (0.0, 0.0);
        for (j, s) in signal.iter().enumerate() {
            let a = 2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
            let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * j as f64 / n as f64).cos();
            re += hann * (s - mean) * a.cos();
            im -= hann * (s - mean) * a.sin();
        }
        let p = re * re + im * im;
        let f = k as f64 * rate_hz / n as f64;
        total += p;
        if f > cut_hz {
            high += p;
            if p > peak.0 {
                peak = (p, f);
            }
        }
    }
    ((high / total).sqrt(), peak.1)
}

#[test]
#[ignore = "measurement for docs/model.md (about 1 min): cargo test --release -p ipmc-model --test internal_damping -- --ignored --nocapture top_mode"]
fn top_mode_ring_in_water() {
    // The default run to t0 at the default accuracy, then 0.5 s at rtol 1e-9 with steps of at
    // most 0.1 ms sampled at 4 kHz: the fin's generalized rates' rms share above 150 Hz (the
    // top beam mode is near 300 Hz at n = 2; the drive's harmonics that matter end near 40 Hz).
    let tight = SolverOptions {
        rtol: 1e-9,
        atol: 1e-12,
        max_step_s: 1e-4,
        ..SolverOptions::default()
    };
    for damping_s in [0.0, 0.002] {
        let cfg = config(2, damping_s, ipmc_model::params::K_U_CALIBRATION);
        for t0 in [10.0, 50.0] {
            let input = Arc::new(InputConfig::sine(4.0, 0.0, 2.0));
            let mut sim =
                Simulator::new(&cfg, vec![], &SolverOptions::default(), input.clone()).unwrap();
            sim.advance_to(t0).unwrap();
            let y0 = sim.state().to_vec();
            let model = ipmc_model::VehicleModel::new(&cfg, vec![]).unwrap();
            let dofs = model.dofs();
            let mut fine = Simulator::from_state(model, &tight, input, t0, &y0).unwrap();
            let rate_hz = 4000.0;
            let mut rates: Vec<Vec<f64>> = vec![Vec::new(); dofs - 3];
            for k in 1..=2000 {
                fine.advance_to(t0 + k as f64 / rate_hz).unwrap();
                for (c, r) in rates.iter_mut().enumerate() {
                    r.push(fine.state()[dofs + 3 + c]);
                }
            }
            let shares: Vec<String> = rates
                .iter()
                .map(|r| {
                    let (share, f) = high_band(r, rate_hz, 150.0);
                    format!("{share:.1e} (peak {f:.0} Hz)")
                })
                .collect();
            println!(
                "eta/E = {damping_s}, {t0}-{} s: rms share above 150 Hz of the fin rates: {}",
                t0 + 0.5,
                shares.join(", ")
            );
        }
    }
}
