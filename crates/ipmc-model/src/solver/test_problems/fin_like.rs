//! The fin-like problem: a linear stand-in for the n-element fin on its vehicle (eq 4.9 with
//! eq 2.11) with the same state layout and stiffness structure, written in modal coordinates
//! mixed by an orthogonal matrix so that its Jacobian is dense and its exact solution known
//! in closed form; see the module documentation of `test_problems`.

use std::f64::consts::PI;

use nalgebra::Complex;

use super::TestProblem;
use crate::solver::{Integrator, OdeSystem, SolverOptions};

/// Frequency of the highest beam mode of an n-element fin, Hz: 300 Hz at n = 2, about
/// 700 Hz at n = 3 and 1300 Hz at n = 4 (the figures of the fin model), `300 (n/2)^2.1`.
pub fn fin_top_mode_hz(elements: usize) -> f64 {
    300.0 * (elements as f64 / 2.0).powf(2.1)
}

/// A linear stand-in for the n-element fin on its vehicle, with the same state layout
/// `[q (2n + 3), q' (2n + 3), electrical (2n)]` and the same stiffness structure; see the
/// module documentation. Exact solution in closed form.
#[derive(Debug, Clone)]
pub struct FinLike {
    elements: usize,
    /// Mechanical degrees of freedom, 2n + 3.
    m: usize,
    /// Electrical states, 2n.
    ne: usize,
    /// Modal angular frequencies, rad/s (entry 0, the vehicle mode, has none).
    omega: Vec<f64>,
    /// Modal damping rates `2 zeta omega` (vehicle: `1 / T`), 1/s.
    damping: Vec<f64>,
    /// Damping ratios of the beam modes (0 for the vehicle).
    zeta: Vec<f64>,
    /// Electrical time constants, s.
    tau: Vec<f64>,
    /// Modal forcing per electrical state, `m x ne`, row-major.
    b_modal: Vec<f64>,
    /// Orthogonal mixing of the beam modes (`m x m`, row-major; entry (0, 0) = 1).
    q: Vec<f64>,
    /// Physical stiffness `Q diag(omega^2) Q^T`, damping and forcing matrices, row-major.
    k_phys: Vec<f64>,
    c_phys: Vec<f64>,
    b_phys: Vec<f64>,
    /// Voltage `bias + amplitude sin(2 pi f t)`.
    pub amplitude_v: f64,
    pub bias_v: f64,
    pub frequency_hz: f64,
    /// Vehicle time constant, s.
    pub vehicle_time_constant_s: f64,
    /// End of the standard run, s (60 s, the default scenario's duration).
    pub end_s: f64,
    /// Strength of the nonlinear terms (0: linear, with the exact solution).
    nonlinearity: f64,
    /// Scratch: modal displacements, velocities and accelerations.
    z: Vec<f64>,
    zd: Vec<f64>,
    za: Vec<f64>,
}

impl FinLike {
    /// The stand-in for an `elements`-element fin (2..=6 is the useful range), driven by
    /// 0.5 V + 4 V sin(2 pi 2 Hz t).
    pub fn new(elements: usize) -> Self {
        Self::with_top_damping(elements, 1e-3)
    }

    /// As [`FinLike::new`] with the damping ratio of the highest mode set to `zeta_top`
    /// (0 gives an undamped top mode, like the fin model without internal damping); the
    /// ratios of the other beam modes fall geometrically from 0.2 at the first mode to 1e-3.
    pub fn with_top_damping(elements: usize, zeta_top_mode: f64) -> Self {
        let n = elements.max(1);
        let m = 2 * n + 3;
        let ne = 2 * n;
        let t_vehicle = 5.0;
        let f_first = 8.0;
        let f_top = fin_top_mode_hz(n);
        let (zeta_first, zeta_top) = (0.2_f64, 1e-3_f64);
        let mut omega = vec![0.0; m];
        let mut zeta = vec![0.0; m];
        let mut damping = vec![1.0 / t_vehicle; m];
        for i in 1..m {
            let s = (i - 1) as f64 / (m - 2) as f64;
            omega[i] = 2.0 * PI * f_first * (f_top / f_first).powf(s);
            zeta[i] = zeta_first * (zeta_top / zeta_first).powf(s);
            damping[i] = 2.0 * zeta[i] * omega[i];
        }
        zeta[m - 1] = zeta_top_mode;
        damping[m - 1] = 2.0 * zeta_top_mode * omega[m - 1];
        let tau: Vec<f64> = (0..ne)
            .map(|j| 2e-3 * (0.3_f64 / 2e-3).powf(j as f64 / (ne - 1).max(1) as f64))
            .collect();
        // Static modal deflection per volt of the mean electrical state: 1 mm / i^2 for
        // beam mode i; the vehicle reaches 10 mm/s per volt of bias.
        let mut b_modal = vec![0.0; m * ne];
        for i in 0..m {
            let per_volt = if i == 0 {
                0.01 / t_vehicle
            } else {
                omega[i] * omega[i] * 1e-3 / (i * i) as f64
            };
            for j in 0..ne {
                b_modal[i * ne + j] = per_volt / ne as f64;
            }
        }
        // Householder reflection on the beam modes: symmetric, orthogonal and dense.
        let mut q = vec![0.0; m * m];
        q[0] = 1.0;
        let v: Vec<f64> = (1..m).map(|k| 1.0 + (k as f64).sqrt()).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        for a in 1..m {
            for b in 1..m {
                let d = if a == b { 1.0 } else { 0.0 };
                q[a * m + b] = d - 2.0 * v[a - 1] * v[b - 1] / vv;
            }
        }
        let mut k_phys = vec![0.0; m * m];
        let mut c_phys = vec![0.0; m * m];
        for a in 0..m {
            for b in 0..m {
                let mut ks = 0.0;
                let mut cs = 0.0;
                for i in 0..m {
                    ks += q[a * m + i] * omega[i] * omega[i] * q[b * m + i];
                    cs += q[a * m + i] * damping[i] * q[b * m + i];
                }
                k_phys[a * m + b] = ks;
                c_phys[a * m + b] = cs;
            }
        }
        let mut b_phys = vec![0.0; m * ne];
        for a in 0..m {
            for j in 0..ne {
                b_phys[a * ne + j] = (0..m).map(|i| q[a * m + i] * b_modal[i * ne + j]).sum();
            }
        }
        Self {
            elements: n,
            m,
            ne,
            omega,
            damping,
            zeta,
            tau,
            b_modal,
            q,
            k_phys,
            c_phys,
            b_phys,
            amplitude_v: 4.0,
            bias_v: 0.5,
            frequency_hz: 2.0,
            vehicle_time_constant_s: t_vehicle,
            end_s: 60.0,
            nonlinearity: 0.0,
            z: vec![0.0; m],
            zd: vec![0.0; m],
            za: vec![0.0; m],
        }
    }

    /// The same fin with the nonlinearities of the real model switched on: an effective
    /// mass that grows with the first mode's deflection (up to about 30% at the flapping
    /// amplitude, like the configuration-dependent mass matrix of eq 4.9), quadratic drag
    /// on the first beam mode and on the vehicle (like eq 4.10-4.14). The Jacobian then
    /// changes at the flapping frequency. No closed-form solution: the reference is a
    /// tight Dormand-Prince run.
    pub fn nonlinear(elements: usize) -> Self {
        Self {
            nonlinearity: 1.0,
            ..Self::new(elements)
        }
    }

    /// Number of fin elements n.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// Angular frequency of the highest mode, rad/s.
    pub fn top_mode_rad_s(&self) -> f64 {
        self.omega[self.m - 1]
    }

    fn voltage(&self, t: f64) -> f64 {
        self.bias_v + self.amplitude_v * (2.0 * PI * self.frequency_hz * t).sin()
    }

    /// Modal displacement and velocity of mode `i` at `t`, from rest at `t = 0`.
    fn modal_solution(&self, i: usize, t: f64) -> (f64, f64) {
        let w_in = 2.0 * PI * self.frequency_hz;
        let d = self.damping[i];
        let w2 = self.omega[i] * self.omega[i];
        let transfer = |s: Complex<f64>| s * s + s * d + w2;
        // Forcing sum_j B_ij e_j(t) with e_j = c_j + P_j sin + Q_j cos + R_j exp(-t / tau_j).
        let (mut fc, mut fs, mut fco) = (0.0, 0.0, 0.0);
        let (mut z, mut zd) = (0.0, 0.0);
        let (mut z0, mut zd0) = (0.0, 0.0);
        for j in 0..self.ne {
            let b = self.b_modal[i * self.ne + j];
            let wt = w_in * self.tau[j];
            let c = self.bias_v;
            let p = self.amplitude_v / (1.0 + wt * wt);
            let qc = -self.amplitude_v * wt / (1.0 + wt * wt);
            let r = -c - qc;
            fc += b * c;
            fs += b * p;
            fco += b * qc;
            // Exponential forcing b r exp(-s t) has the particular response
            // b r exp(-s t) / D(-s).
            let s = 1.0 / self.tau[j];
            let amp = b * r / transfer(Complex::new(-s, 0.0)).re;
            let ex = (-s * t).exp();
            z += amp * ex;
            zd += -s * amp * ex;
            z0 += amp;
            zd0 += -s * amp;
        }
        // Sinusoidal forcing fs sin + fco cos = Re((fco - i fs) exp(i w t)).
        let zc = Complex::new(fco, -fs) / transfer(Complex::new(0.0, w_in));
        let rot = Complex::new((w_in * t).cos(), (w_in * t).sin());
        z += (zc * rot).re;
        zd += (Complex::new(0.0, w_in) * zc * rot).re;
        z0 += zc.re;
        zd0 += (Complex::new(0.0, w_in) * zc).re;
        // Constant forcing.
        if i == 0 {
            let tv = self.vehicle_time_constant_s;
            z += tv * fc * t;
            zd += tv * fc;
            zd0 += tv * fc;
        } else {
            z += fc / w2;
            z0 += fc / w2;
        }
        // Homogeneous part cancelling the particular solution at t = 0 (start at rest).
        let (h0, hd0) = (-z0, -zd0);
        if i == 0 {
            let tv = self.vehicle_time_constant_s;
            let c2 = -tv * hd0;
            let c1 = h0 - c2;
            let ex = (-t / tv).exp();
            z += c1 + c2 * ex;
            zd += -c2 / tv * ex;
        } else {
            let zw = self.zeta[i] * self.omega[i];
            let wd = self.omega[i] * (1.0 - self.zeta[i] * self.zeta[i]).sqrt();
            let a = h0;
            let b = (hd0 + zw * h0) / wd;
            let ex = (-zw * t).exp();
            let (s, c) = (wd * t).sin_cos();
            z += ex * (a * c + b * s);
            zd += ex * ((-zw * a + wd * b) * c + (-zw * b - wd * a) * s);
        }
        (z, zd)
    }
}

impl OdeSystem for FinLike {
    fn dim(&self) -> usize {
        2 * self.m + self.ne
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (m, ne) = (self.m, self.ne);
        let (x, rest) = y.split_at(m);
        let (v, e) = rest.split_at(m);
        let volts = self.voltage(t);
        dy[..m].copy_from_slice(v);
        for j in 0..ne {
            dy[2 * m + j] = (volts - e[j]) / self.tau[j];
        }
        if self.nonlinearity != 0.0 {
            // Modal coordinates (Q is symmetric and orthogonal, so Q^T = Q).
            for i in 0..m {
                let qr = &self.q[i * m..(i + 1) * m];
                self.z[i] = qr.iter().zip(x).map(|(a, b)| a * b).sum();
                self.zd[i] = qr.iter().zip(v).map(|(a, b)| a * b).sum();
            }
            let s = self.z[1] / 1e-3;
            let mass = 1.0 + 0.02 * self.nonlinearity * s * s;
            for i in 0..m {
                let br = &self.b_modal[i * ne..(i + 1) * ne];
                let force: f64 = br.iter().zip(e).map(|(a, b)| a * b).sum();
                let mut acc = force
                    - self.damping[i] * self.zd[i]
                    - self.omega[i] * self.omega[i] * self.z[i];
                if i == 0 {
                    acc -= 40.0 * self.nonlinearity * self.zd[0] * self.zd[0].abs();
                } else {
                    if i == 1 {
                        acc -= 400.0 * self.nonlinearity * self.zd[1] * self.zd[1].abs();
                    }
                    acc /= mass;
                }
                self.za[i] = acc;
            }
            for a in 0..m {
                let qr = &self.q[a * m..(a + 1) * m];
                dy[m + a] = qr.iter().zip(&self.za).map(|(q, z)| q * z).sum();
            }
            return;
        }
        for a in 0..m {
            let kr = &self.k_phys[a * m..(a + 1) * m];
            let cr = &self.c_phys[a * m..(a + 1) * m];
            let br = &self.b_phys[a * ne..(a + 1) * ne];
            let mut acc = 0.0;
            for b in 0..m {
                acc -= kr[b] * x[b] + cr[b] * v[b];
            }
            for j in 0..ne {
                acc += br[j] * e[j];
            }
            dy[m + a] = acc;
        }
    }
}

impl TestProblem for FinLike {
    fn name(&self) -> String {
        format!(
            "fin-like{} n = {} (dim {}, top {:.0} Hz, zeta {})",
            if self.nonlinearity != 0.0 {
                " nonlin"
            } else {
                ""
            },
            self.elements,
            self.dim(),
            self.top_mode_rad_s() / (2.0 * PI),
            self.zeta[self.m - 1]
        )
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![0.0; self.dim()]
    }
    fn default_end_s(&self) -> f64 {
        self.end_s
    }
    fn reference_at_end(&self) -> Vec<f64> {
        if let Some(y) = self.exact(self.end_s) {
            return y;
        }
        // A tight explicit run: at rtol 1e-11 Dormand-Prince is limited by accuracy, not by
        // the top mode, and shares no code path with the Rosenbrock scheme under test.
        let options = SolverOptions::dopri5_reference(1e-11, 1e-15);
        let mut sys = self.clone();
        let reference =
            Integrator::new(&options, 0.0, &self.initial_state()).and_then(|mut integ| {
                integ.advance_to(&mut sys, self.end_s, &mut |_| {})?;
                Ok(integ.y().to_vec())
            });
        // A failed reference run shows up as a NaN error in the report.
        reference.unwrap_or_else(|_| vec![f64::NAN; self.dim()])
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        if self.nonlinearity != 0.0 {
            return None;
        }
        let (m, ne) = (self.m, self.ne);
        let modal: Vec<(f64, f64)> = (0..m).map(|i| self.modal_solution(i, t)).collect();
        let mut y = vec![0.0; 2 * m + ne];
        for a in 0..m {
            for (i, (z, zd)) in modal.iter().enumerate() {
                y[a] += self.q[a * m + i] * z;
                y[m + a] += self.q[a * m + i] * zd;
            }
        }
        let w = 2.0 * PI * self.frequency_hz;
        for j in 0..ne {
            let wt = w * self.tau[j];
            let c = self.bias_v;
            let p = self.amplitude_v / (1.0 + wt * wt);
            let qc = -self.amplitude_v * wt / (1.0 + wt * wt);
            let r = -c - qc;
            y[2 * m + j] =
                c + p * (w * t).sin() + qc * (w * t).cos() + r * (-t / self.tau[j]).exp();
        }
        Some(y)
    }
}
