//! Tests of the parallel finite-difference Jacobian of [`crate::levenberg_marquardt_par`]:
//! the same fit as the serial one, bit for bit, and its speed-up on an expensive residual.

use super::*;
use std::convert::Infallible;

/// A damped, driven oscillator `x'' + 2 zeta w x' + w^2 x = sin(t)` integrated by RK4 with
/// `steps` steps over 10 s: an expensive residual (a simulation), like the fits of
/// `ipmc identify` and `ipmc diagnose`.
fn oscillator(w: f64, zeta: f64, gain: f64, steps: usize, t_obs: &[f64], out: &mut [f64]) {
    let dt = 10.0 / steps as f64;
    let f = |t: f64, x: f64, v: f64| (v, gain * t.sin() - 2.0 * zeta * w * v - w * w * x);
    let (mut t, mut x, mut v) = (0.0, 0.0, 0.0);
    let mut k = 0;
    for _ in 0..steps {
        while k < t_obs.len() && t_obs[k] <= t {
            out[k] = x;
            k += 1;
        }
        let (a1, b1) = f(t, x, v);
        let (a2, b2) = f(t + 0.5 * dt, x + 0.5 * dt * a1, v + 0.5 * dt * b1);
        let (a3, b3) = f(t + 0.5 * dt, x + 0.5 * dt * a2, v + 0.5 * dt * b2);
        let (a4, b4) = f(t + dt, x + dt * a3, v + dt * b3);
        x += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        v += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        t += dt;
    }
    for o in &mut out[k..] {
        *o = x;
    }
}

/// A residual closure that can be shared between threads.
type SharedResidual = Box<dyn Fn(&[f64], &mut [f64]) -> Result<(), Infallible> + Sync>;

fn problem(steps: usize) -> (Vec<Param>, Vec<f64>, SharedResidual) {
    let t_obs: Vec<f64> = (0..100).map(|k| 0.1 * k as f64).collect();
    let mut data = vec![0.0; t_obs.len()];
    oscillator(3.0, 0.2, 1.5, steps, &t_obs, &mut data);
    let params = vec![
        Param::positive("w_rad_s", 2.5),
        Param::positive("zeta", 0.3),
        Param::free("gain", 1.0),
    ];
    let data2 = data.clone();
    let residual = move |x: &[f64], r: &mut [f64]| {
        oscillator(x[0], x[1], x[2], steps, &t_obs, r);
        for (ri, d) in r.iter_mut().zip(&data2) {
            *ri -= d;
        }
        Ok(())
    };
    (params, data, Box::new(residual))
}

#[test]
fn parallel_jacobian_gives_the_serial_fit_bit_for_bit() {
    let (params, data, residual) = problem(2000);
    let serial =
        levenberg_marquardt(&params, data.len(), &LmOptions::default(), &residual).unwrap();
    let parallel =
        levenberg_marquardt_par(&params, data.len(), &LmOptions::default(), &residual).unwrap();
    assert_eq!(serial.values, parallel.values);
    assert_eq!(serial.std_errors, parallel.std_errors);
    assert_eq!(serial.evaluations, parallel.evaluations);
    // And it is the right answer (noise-free data from w = 3, zeta = 0.2, gain = 1.5).
    assert!(
        (parallel.values[0] - 3.0).abs() < 1e-6,
        "{:?}",
        parallel.values
    );
    assert!(
        (parallel.values[1] - 0.2).abs() < 1e-6,
        "{:?}",
        parallel.values
    );
    for scheme in [Difference::Forward, Difference::Central] {
        let opts = LmOptions {
            difference: scheme,
            ..LmOptions::default()
        };
        let a = levenberg_marquardt(&params, data.len(), &opts, &residual).unwrap();
        let b = levenberg_marquardt_par(&params, data.len(), &opts, &residual).unwrap();
        assert_eq!(a.values, b.values, "{scheme:?}");
    }
}

#[test]
fn parallel_fit_reports_the_first_failing_column() {
    let params = [Param::free("a", 1.0), Param::free("b", 2.0)];
    let fail = |x: &[f64], r: &mut [f64]| -> Result<(), String> {
        // Fails at the Jacobian's probes of b (b moves away from 2), not at the start.
        if x[1] != 2.0 {
            return Err(format!("b = {} left the model's range", x[1]));
        }
        r.iter_mut().for_each(|v| *v = x[0]);
        Ok(())
    };
    let err = levenberg_marquardt_par(&params, 5, &LmOptions::default(), fail).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("left the model's range"), "{msg}");
}

/// The 1 -> 2 thread speed-up of a fit whose residual is a simulation (3 parameters,
/// central differences: 6 evaluations per Jacobian run in parallel, 1 trial point
/// serial). `cargo test --release -p ipmc-fit -- --ignored parallel_fit_speedup --nocapture`
#[test]
#[ignore]
fn parallel_fit_speedup() {
    let (params, data, residual) = problem(200_000);
    let time = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let start = std::time::Instant::now();
        let fit = pool
            .install(|| {
                levenberg_marquardt_par(&params, data.len(), &LmOptions::default(), &residual)
            })
            .unwrap();
        (start.elapsed().as_secs_f64(), fit.evaluations)
    };
    let start = std::time::Instant::now();
    let serial =
        levenberg_marquardt(&params, data.len(), &LmOptions::default(), &residual).unwrap();
    let t_serial = start.elapsed().as_secs_f64();
    let (t1, ev1) = time(1);
    let (t2, ev2) = time(2);
    assert_eq!(ev1, ev2);
    println!(
        "fit with {} evaluations: serial {t_serial:.2} s, 1 thread {t1:.2} s, 2 threads {t2:.2} s, speed-up {:.2}x",
        serial.evaluations,
        t1 / t2
    );
}
