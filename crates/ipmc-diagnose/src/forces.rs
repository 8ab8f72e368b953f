//! Which coordinate is missing a force: inverse dynamics of the head on smoothed data.
//!
//! Averaged over a flapping period, the head moves as a rigid body in its own frame
//! (surge speed `u`, sway speed `v`, yaw rate `r`):
//!
//! ```text
//! m_u (u' - v r) = X,   m_v (v' + u r) = Y,   I r' = N
//! ```
//!
//! with `X, Y, N` the period-averaged thrust, drag and fin moments. Where the model is
//! right, the record and the simulation obey the same equations; a force the model lacks
//! shows as a difference. To first order in the difference of the motions,
//!
//! ```text
//! X_miss = m_u [(u' - v r)_real - (u' - v r)_sim] + c_u (u_real - u_sim)
//! ```
//!
//! and likewise for `Y` and `N`, where `c_u, c_v, c_r` linearize how the model's own
//! forces change with the speeds (a slower vehicle has less drag). Those are measured on
//! the model itself: the scenario is run to a steady state, its surge speed, sway speed and
//! yaw rate are perturbed in turn, and the period-averaged perturbation decays as
//! `exp(-c t / m)`. The masses are the head block of the mass matrix (eq 4.4-4.6, fin
//! included).
//!
//! The motions come from local quadratic regression (`smooth`) of the record's positions
//! and heading over one drive period or three frames, and of the simulation sampled at the
//! same instants with the same bandwidth. The noise level of each estimate is found by
//! Monte Carlo (the pipeline applied to the simulation plus noise of the estimated level),
//! so `z = RMS(estimate) / RMS(noise estimate)` is about 1 where nothing is missing.

use super::experiment::Experiment;
use super::report::CoordinateLocation;
use super::smooth::local_fit;
use super::DiagnoseError;
use crate::measure::{Channel, MeasuredData, SplitMix64};
use ipmc_model::solver::SolverOptions;

/// The head's averaged rigid-body dynamics, linearized on the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// Effective surge mass (head plus fin), kg.
    pub mass_surge_kg: f64,
    /// Effective sway mass, kg.
    pub mass_sway_kg: f64,
    /// Effective yaw inertia, kg m^2.
    pub inertia_kgm2: f64,
    /// `dX/du` of the model's averaged forces, N s/m (positive: damping).
    pub damping_surge: f64,
    /// `dY/dv`, N s/m.
    pub damping_sway: f64,
    /// `dN/dr`, N m s/rad.
    pub damping_yaw: f64,
}

/// Perturbation runs of `exp` from its state at `t_probe_s` (see the module docs).
pub fn linearize(
    exp: &Experiment,
    solver: &SolverOptions,
    t_probe_s: f64,
) -> Result<Linearization, DiagnoseError> {
    let span_s = 4.0;
    let sim_err = |source| DiagnoseError::Simulation {
        effects: "a velocity perturbation".into(),
        source,
    };
    let mut sim = exp.simulator(&[], solver, t_probe_s + span_s)?;
    sim.advance_to(t_probe_s).map_err(sim_err)?;
    let y0 = sim.state().to_vec();
    let model = sim.model().clone();
    let source = model.source().clone();
    let nd = model.dofs();
    let mass = model.clone().mass_matrix(&vec![0.0; nd]);
    let (s, c) = y0[2].sin_cos();
    let f = exp.frequency_hz();
    let rate = 20.0 * f.max(0.5);
    let run = |dy: &[(usize, f64)]| -> Result<Vec<ipmc_model::dynamics::Sample>, DiagnoseError> {
        let mut y = y0.clone();
        for &(i, d) in dy {
            y[nd + i] += d;
        }
        let mut sim = ipmc_model::sim::Simulator::from_state(
            model.clone(),
            solver,
            source.clone(),
            t_probe_s,
            &y,
        )
        .map_err(sim_err)?;
        let mut out = Vec::new();
        sim.advance_sampled(t_probe_s + span_s, Some(rate), &mut |s| out.push(s.clone()))
            .map_err(sim_err)?;
        Ok(out)
    };
    let du = 2e-3;
    let dr = 0.05;
    let base = run(&[])?;
    let surge = run(&[(0, du * c), (1, du * s)])?;
    let sway = run(&[(0, -du * s), (1, du * c)])?;
    let yaw = run(&[(2, dr)])?;
    let per = (rate / f).round().max(1.0) as usize;
    let decay = |pert: &[ipmc_model::dynamics::Sample],
                 proj: &dyn Fn(&ipmc_model::dynamics::Sample) -> f64| {
        let d: Vec<(f64, f64)> = pert
            .iter()
            .zip(&base)
            .map(|(p, b)| (p.t_s - t_probe_s, proj(p) - proj(b)))
            .collect();
        // Period means, then the slope of their logarithm.
        let means: Vec<(f64, f64)> = d
            .chunks(per)
            .filter(|ch| ch.len() == per)
            .map(|ch| {
                let t = ch.iter().map(|x| x.0).sum::<f64>() / per as f64;
                let v = ch.iter().map(|x| x.1).sum::<f64>() / per as f64;
                (t, v)
            })
            .collect();
        let first = means.first().map(|m| m.1.abs()).unwrap_or(0.0);
        let pts: Vec<(f64, f64)> = means
            .iter()
            .filter(|m| m.1.abs() > 0.02 * first && m.1.signum() == means[0].1.signum())
            .map(|m| (m.0, m.1.abs().ln()))
            .collect();
        if pts.len() < 2 {
            return 0.0;
        }
        let n = pts.len() as f64;
        let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let ml = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - ml)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
        if sxx > 0.0 {
            (-sxy / sxx).max(0.0)
        } else {
            0.0
        }
    };
    let m_u = mass[(0, 0)] * c * c + 2.0 * mass[(0, 1)] * c * s + mass[(1, 1)] * s * s;
    let m_v = mass[(0, 0)] * s * s - 2.0 * mass[(0, 1)] * c * s + mass[(1, 1)] * c * c;
    let inertia = mass[(2, 2)];
    let lu = decay(&surge, &|p| p.vx_mps * c + p.vy_mps * s);
    let lv = decay(&sway, &|p| -p.vx_mps * s + p.vy_mps * c);
    let lr = decay(&yaw, &|p| p.yaw_rate_rad_s);
    Ok(Linearization {
        mass_surge_kg: m_u,
        mass_sway_kg: m_v,
        inertia_kgm2: inertia,
        damping_surge: m_u * lu,
        damping_sway: m_v * lv,
        damping_yaw: inertia * lr,
    })
}

/// Body-frame motion on the evaluation grid.
#[derive(Debug, Clone, Copy, Default)]
struct Body {
    u: f64,
    v: f64,
    r: f64,
    du: f64,
    dv: f64,
    dr: f64,
}

/// Positions and headings of one realization at their sample times.
struct Motion<'a> {
    tx: &'a [f64],
    x: Vec<f64>,
    ty: &'a [f64],
    y: Vec<f64>,
    th: &'a [f64],
    h: Vec<f64>,
}

fn body_motion(m: &Motion<'_>, grid: &[f64], bw: f64) -> Option<Vec<Body>> {
    let mut out = Vec::with_capacity(grid.len());
    let mut psis = Vec::with_capacity(grid.len());
    for &g in grid {
        let lx = local_fit(m.tx, &m.x, g, bw, 2)?;
        let ly = local_fit(m.ty, &m.y, g, bw, 2)?;
        let (psi, r, dr) = if m.th.len() >= 6 {
            let lh = local_fit(m.th, &m.h, g, bw, 2)?;
            (lh.value, lh.rate, lh.accel)
        } else {
            (ly.rate.atan2(lx.rate), f64::NAN, f64::NAN)
        };
        psis.push(psi);
        let (s, c) = psi.sin_cos();
        let u = lx.rate * c + ly.rate * s;
        let v = -lx.rate * s + ly.rate * c;
        out.push((lx, ly, u, v, r, dr, s, c));
    }
    // Without a heading channel the yaw rate is the rate of the path's direction.
    let mut bodies = Vec::with_capacity(grid.len());
    for k in 0..out.len() {
        let (lx, ly, u, v, mut r, mut dr, s, c) = out[k];
        if r.is_nan() {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(out.len() - 1));
            let dt = grid[b] - grid[a];
            let mut d = psis[b] - psis[a];
            d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
            r = if dt > 0.0 { d / dt } else { 0.0 };
            dr = 0.0;
        }
        bodies.push(Body {
            u,
            v,
            r,
            du: lx.accel * c + ly.accel * s + r * v,
            dv: -lx.accel * s + ly.accel * c - r * u,
            dr,
        });
    }
    Some(bodies)
}

fn forces(lin: &Linearization, real: &[Body], sim: &[Body]) -> [Vec<f64>; 3] {
    let mut f = [Vec::new(), Vec::new(), Vec::new()];
    for (a, b) in real.iter().zip(sim) {
        f[0].push(
            lin.mass_surge_kg * ((a.du - a.v * a.r) - (b.du - b.v * b.r))
                + lin.damping_surge * (a.u - b.u),
        );
        f[1].push(
            lin.mass_sway_kg * ((a.dv + a.u * a.r) - (b.dv + b.u * b.r))
                + lin.damping_sway * (a.v - b.v),
        );
        f[2].push(lin.inertia_kgm2 * (a.dr - b.dr) + lin.damping_yaw * (a.r - b.r));
    }
    f
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    if n < 3.0 {
        return 0.0;
    }
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa > 0.0 && sbb > 0.0 {
        sab / (saa * sbb).sqrt()
    } else {
        0.0
    }
}

/// The missing surge and sway forces and yaw moment, estimated from the record's head
/// channels against the simulation `sim(channel, data_time)` (already aligned). Empty
/// without `x_m` and `y_m`.
pub fn missing_forces(
    data: &MeasuredData,
    sim: &dyn Fn(Channel, f64) -> f64,
    sigma: &dyn Fn(Channel) -> f64,
    lin: &Linearization,
    drive_hz: f64,
    seed: u64,
) -> Vec<CoordinateLocation> {
    let (tx, x) = data.points(Channel::X);
    let (ty, y) = data.points(Channel::Y);
    let (th, h) = data.points(Channel::Heading);
    if tx.len() < 12 || ty.len() < 12 {
        return Vec::new();
    }
    let dt = data.median_interval_s(Channel::X).unwrap_or(0.1);
    let bw = (1.0 / drive_hz).max(3.0 * dt).max(0.75);
    let start = tx[0].max(ty[0]) + 1.5 * bw;
    let end = tx[tx.len() - 1].min(ty[ty.len() - 1]) - 1.5 * bw;
    if end - start < 2.0 * bw {
        return Vec::new();
    }
    let n = ((end - start) / (0.5 * bw)).floor() as usize + 1;
    let grid: Vec<f64> = (0..n).map(|k| start + 0.5 * bw * k as f64).collect();
    let sim_of = |ch: Channel, t: &[f64]| -> Vec<f64> { t.iter().map(|&ti| sim(ch, ti)).collect() };
    let sx = sim_of(Channel::X, &tx);
    let sy = sim_of(Channel::Y, &ty);
    let sh = sim_of(Channel::Heading, &th);
    let real = Motion {
        tx: &tx,
        x: x.clone(),
        ty: &ty,
        y: y.clone(),
        th: &th,
        h: h.clone(),
    };
    let simulated = Motion {
        tx: &tx,
        x: sx.clone(),
        ty: &ty,
        y: sy.clone(),
        th: &th,
        h: sh.clone(),
    };
    let (Some(br), Some(bs)) = (
        body_motion(&real, &grid, bw),
        body_motion(&simulated, &grid, bw),
    ) else {
        return Vec::new();
    };
    let est = forces(lin, &br, &bs);
    // Monte Carlo noise level of the estimates.
    let mut rng = SplitMix64::new(seed ^ 0x5eed_f0ce);
    let reps = 12;
    let mut noise_ms = [0.0; 3];
    let mut counted = 0usize;
    for _ in 0..reps {
        let noisy = Motion {
            tx: &tx,
            x: sx
                .iter()
                .map(|v| v + sigma(Channel::X) * rng.normal())
                .collect(),
            ty: &ty,
            y: sy
                .iter()
                .map(|v| v + sigma(Channel::Y) * rng.normal())
                .collect(),
            th: &th,
            h: sh
                .iter()
                .map(|v| v + sigma(Channel::Heading) * rng.normal())
                .collect(),
        };
        if let Some(bn) = body_motion(&noisy, &grid, bw) {
            let f = forces(lin, &bn, &bs);
            for k in 0..3 {
                noise_ms[k] += f[k].iter().map(|v| v * v).sum::<f64>() / f[k].len() as f64;
            }
            counted += 1;
        }
    }
    let names = ["surge", "sway", "yaw"];
    let units = ["N", "N", "N m"];
    let us: Vec<f64> = br.iter().map(|b| b.u).collect();
    let vs: Vec<f64> = br.iter().map(|b| b.v).collect();
    let rs: Vec<f64> = br.iter().map(|b| b.r).collect();
    (0..3)
        .map(|k| {
            let f = &est[k];
            let ms = f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64;
            let noise = (noise_ms[k] / counted.max(1) as f64).sqrt();
            let rms = ms.sqrt();
            let mean = f.iter().sum::<f64>() / f.len() as f64;
            let z = if noise > 0.0 { rms / noise } else { 0.0 };
            let against = match k {
                0 => ("the surge speed", corr(f, &us)),
                1 => ("the sway speed", corr(f, &vs)),
                _ => ("the yaw rate", corr(f, &rs)),
            };
            let mut note = String::new();
            if z > 3.0 {
                if against.1 < -0.6 {
                    note = format!(
                        "opposes {} (correlation {:.2}): a missing damping",
                        against.0, against.1
                    );
                } else if against.1 > 0.6 {
                    note = format!(
                        "grows with {} (correlation {:.2}): the model damps too much or drives too little",
                        against.0, against.1
                    );
                } else if mean.abs() > 0.6 * rms {
                    note = format!("a steady {} of {:.3e} {}", if k == 2 { "moment" } else { "force" }, mean, units[k]);
                } else {
                    note = "varies without a simple relation to the speeds".into();
                }
            }
            CoordinateLocation {
                coordinate: names[k].into(),
                z,
                rms,
                mean,
                unit: units[k].into(),
                note,
            }
        })
        .collect()
}
