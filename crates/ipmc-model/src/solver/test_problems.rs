//! Reference problems with known answers, shared by the solver tests and the benchmark.
//!
//! Each problem implements [`OdeSystem`] and [`TestProblem`]: its initial state, a default
//! end time and either an exact solution or a published reference value. The fin-like
//! problem [`FinLike`] mimics the stiffness structure of the vehicle model (eq 4.9 with
//! eq 2.11): 2n + 3 mechanical degrees of freedom (a free "vehicle" mode with a 5 s time
//! constant and 2n + 2 beam modes from 8 Hz up to the top mode of the n-element fin, 300 Hz
//! at n = 2, 700 Hz at n = 3, 1300 Hz at n = 4, with damping ratio 1e-3), their velocities
//! and 2n electrical lag states, all driven by a biased 2 Hz sine voltage. It is linear and
//! written in modal coordinates mixed by an orthogonal matrix, so that its Jacobian is
//! dense like the fin's and its exact solution is known in closed form.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::time::Instant;

use nalgebra::Complex;

use super::{Integrator, Method, OdeSystem, SolverOptions};
use crate::math::DMat;

/// A reference problem: an [`OdeSystem`] with an initial state and a known answer.
pub trait TestProblem: OdeSystem {
    /// Short name for reports.
    fn name(&self) -> String;
    /// State at `t = 0`.
    fn initial_state(&self) -> Vec<f64>;
    /// End time of the standard run, seconds.
    fn default_end_s(&self) -> f64;
    /// The exact solution at `t_s`, if it is known in closed form.
    fn exact(&self, _t_s: f64) -> Option<Vec<f64>> {
        None
    }
    /// The solution at [`TestProblem::default_end_s`]: exact, or a published reference.
    fn reference_at_end(&self) -> Vec<f64> {
        self.exact(self.default_end_s())
            .expect("a test problem without a closed form must override reference_at_end")
    }
}

/// `y_i' = -lambda_i y_i`, `y_i(0) = 1`: exact `exp(-lambda_i t)`.
#[derive(Debug, Clone)]
pub struct ExponentialDecay {
    /// Decay rates `lambda_i`, 1/s.
    pub rates_per_s: Vec<f64>,
}

impl OdeSystem for ExponentialDecay {
    fn dim(&self) -> usize {
        self.rates_per_s.len()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        for ((d, yi), l) in dy.iter_mut().zip(y).zip(&self.rates_per_s) {
            *d = -l * yi;
        }
    }
}

impl TestProblem for ExponentialDecay {
    fn name(&self) -> String {
        format!("exponential decay {:?} 1/s", self.rates_per_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0; self.rates_per_s.len()]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        Some(self.rates_per_s.iter().map(|l| (-l * t).exp()).collect())
    }
}

/// `x'' = -omega^2 x`, `x(0) = 1`, `x'(0) = 0`: exact `cos(omega t)`; the energy
/// `(v^2 + omega^2 x^2) / 2` is conserved.
#[derive(Debug, Clone)]
pub struct HarmonicOscillator {
    /// Angular frequency, rad/s.
    pub omega_rad_s: f64,
}

impl HarmonicOscillator {
    /// Energy per unit mass of the state `[x, v]`.
    pub fn energy(&self, y: &[f64]) -> f64 {
        0.5 * (y[1] * y[1] + self.omega_rad_s * self.omega_rad_s * y[0] * y[0])
    }
}

impl OdeSystem for HarmonicOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -self.omega_rad_s * self.omega_rad_s * y[0];
    }
}

impl TestProblem for HarmonicOscillator {
    fn name(&self) -> String {
        format!("harmonic oscillator {} rad/s", self.omega_rad_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        10.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let w = self.omega_rad_s;
        Some(vec![(w * t).cos(), -w * (w * t).sin()])
    }
}

/// The Kepler two-body problem with eccentricity `e` (period 2 pi), started at the
/// pericentre; exact solution by Kepler's equation `E - e sin E = t`. Nonlinear and smooth,
/// for measuring orders of convergence.
#[derive(Debug, Clone)]
pub struct Kepler {
    /// Orbital eccentricity, 0 <= e < 1.
    pub eccentricity: f64,
}

impl OdeSystem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
    }
}

impl TestProblem for Kepler {
    fn name(&self) -> String {
        format!("Kepler e = {}", self.eccentricity)
    }
    fn initial_state(&self) -> Vec<f64> {
        self.exact(0.0).unwrap_or_default()
    }
    fn default_end_s(&self) -> f64 {
        5.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let e = self.eccentricity;
        // Newton on E - e sin E = t, from E = t (converges for e < 1 in a few steps).
        let mut big_e = t;
        for _ in 0..50 {
            let d = (big_e - e * big_e.sin() - t) / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let k = (1.0 - e * e).sqrt();
        let denom = 1.0 - e * c;
        Some(vec![c - e, k * s, -s / denom, k * c / denom])
    }
}

/// Prothero-Robinson: `y' = -lambda (y - sin t) + cos t`, `y(0) = 0`: exact `sin t`.
/// Non-autonomous and, for large `lambda`, stiff: it checks the `df/dt` terms.
#[derive(Debug, Clone)]
pub struct ProtheroRobinson {
    /// Stiffness `lambda`, 1/s.
    pub lambda_per_s: f64,
}

impl OdeSystem for ProtheroRobinson {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -self.lambda_per_s * (y[0] - t.sin()) + t.cos();
    }
}

impl TestProblem for ProtheroRobinson {
    fn name(&self) -> String {
        format!("Prothero-Robinson lambda = {:e}", self.lambda_per_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![0.0]
    }
    fn default_end_s(&self) -> f64 {
        3.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        Some(vec![t.sin()])
    }
}

/// Van der Pol in the scaled form of the IVP test set (problem VDPOL): `y1' = y2`,
/// `y2' = ((1 - y1^2) y2 - y1) / eps`, `y(0) = (2, 0)` on [0, 2]. With `eps = 1e-6` it is
/// `x'' - mu (1 - x^2) x' + x = 0` with `mu = 1000` on the slow time scale `t / mu`.
#[derive(Debug, Clone)]
pub struct VanDerPol {
    /// `eps = 1 / mu^2`.
    pub epsilon: f64,
    /// Provide the analytic Jacobian (otherwise the solver differentiates numerically).
    pub analytic_jacobian: bool,
}

impl VanDerPol {
    /// `mu = 1000`: `eps = 1e-6`, the stiff case with a published reference solution.
    pub fn stiff() -> Self {
        Self {
            epsilon: 1e-6,
            analytic_jacobian: false,
        }
    }
}

/// `y(2)` of [`VanDerPol::stiff`], the reference solution of problem VDPOL in the Test Set
/// for IVP Solvers (F. Mazzia, C. Magherini et al., University of Bari).
pub const VAN_DER_POL_REFERENCE_AT_2: [f64; 2] = [1.706_167_732_170_469, -0.892_809_701_024_812_5];

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.epsilon;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut DMat) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = (-2.0 * y[0] * y[1] - 1.0) / self.epsilon;
        jac[(1, 1)] = (1.0 - y[0] * y[0]) / self.epsilon;
        true
    }
}

impl TestProblem for VanDerPol {
    fn name(&self) -> String {
        format!("Van der Pol eps = {:e}", self.epsilon)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![2.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn reference_at_end(&self) -> Vec<f64> {
        VAN_DER_POL_REFERENCE_AT_2.to_vec()
    }
}

/// Robertson's chemical kinetics: `y1' = -0.04 y1 + 1e4 y2 y3`,
/// `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2`, `y3' = 3e7 y2^2`, `y(0) = (1, 0, 0)` on [0, 40].
/// Very stiff; `y1 + y2 + y3 = 1` is conserved.
#[derive(Debug, Clone, Default)]
pub struct Robertson {
    /// Provide the analytic Jacobian.
    pub analytic_jacobian: bool,
}

/// `y(40)` of [`Robertson`] to the ten digits quoted by Hairer & Wanner (Solving ODEs II,
/// sec IV.10); this crate's Rodas5P at rtol 1e-11 agrees to 2e-13 relative.
pub const ROBERTSON_REFERENCE_AT_40: [f64; 3] =
    [0.715_827_068_7, 9.185_534_764e-6, 0.284_163_745_7];

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let r1 = 0.04 * y[0];
        let r2 = 1e4 * y[1] * y[2];
        let r3 = 3e7 * y[1] * y[1];
        dy[0] = -r1 + r2;
        dy[1] = r1 - r2 - r3;
        dy[2] = r3;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut DMat) -> bool {
        if !self.analytic_jacobian {
            return false;
        }
        jac[(0, 0)] = -0.04;
        jac[(0, 1)] = 1e4 * y[2];
        jac[(0, 2)] = 1e4 * y[1];
        jac[(1, 0)] = 0.04;
        jac[(1, 1)] = -1e4 * y[2] - 6e7 * y[1];
        jac[(1, 2)] = -1e4 * y[1];
        jac[(2, 0)] = 0.0;
        jac[(2, 1)] = 6e7 * y[1];
        jac[(2, 2)] = 0.0;
        true
    }
}

impl TestProblem for Robertson {
    fn name(&self) -> String {
        "Robertson".into()
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 0.0, 0.0]
    }
    fn default_end_s(&self) -> f64 {
        40.0
    }
    fn reference_at_end(&self) -> Vec<f64> {
        ROBERTSON_REFERENCE_AT_40.to_vec()
    }
}

/// `y' = y^2`, `y(0) = 1`: `y = 1 / (1 - t)` blows up at `t = 1`. An integrator must stop
/// with an error naming a time close to 1, never return a value past it.
#[derive(Debug, Clone, Default)]
pub struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0];
    }
}

impl TestProblem for BlowUp {
    fn name(&self) -> String {
        "blow-up y' = y^2".into()
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn default_end_s(&self) -> f64 {
        2.0
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        (t < 1.0).then(|| vec![1.0 / (1.0 - t)])
    }
}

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
        let options = SolverOptions {
            method: Method::Dopri5,
            rtol: 1e-11,
            atol: 1e-15,
            max_step_s: f64::INFINITY,
            ..SolverOptions::tight()
        };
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

/// `y' = -y / tau + u(t) / tau` with an input `u` that steps from 0 to 1 at `t_switch_s`:
/// the shape of an RC charge model (eq 2.1) under a voltage step. Exact solution known;
/// the kink at `t_switch_s` is where a caller must call [`Integrator::restart`].
#[derive(Debug, Clone)]
pub struct SwitchedDecay {
    /// Time constant, s.
    pub tau_s: f64,
    /// Instant of the input step, s.
    pub t_switch_s: f64,
}

impl OdeSystem for SwitchedDecay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let u = if t >= self.t_switch_s { 1.0 } else { 0.0 };
        dy[0] = (u - y[0]) / self.tau_s;
    }
}

impl TestProblem for SwitchedDecay {
    fn name(&self) -> String {
        format!("switched decay tau = {} s", self.tau_s)
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![0.5]
    }
    fn default_end_s(&self) -> f64 {
        2.0 * self.t_switch_s
    }
    fn exact(&self, t: f64) -> Option<Vec<f64>> {
        let y_switch = 0.5 * (-self.t_switch_s / self.tau_s).exp();
        Some(vec![if t < self.t_switch_s {
            0.5 * (-t / self.tau_s).exp()
        } else {
            1.0 + (y_switch - 1.0) * (-(t - self.t_switch_s) / self.tau_s).exp()
        }])
    }
}

/// Outcome of one benchmark or test run.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Problem name.
    pub problem: String,
    /// Scheme used.
    pub method: Method,
    /// Relative tolerance used.
    pub rtol: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Work counters.
    pub stats: super::SolverStats,
    /// Wall time, s.
    pub wall_s: f64,
    /// Global error at the end in units of the tolerance: the weighted RMS norm of
    /// `y - y_ref` with weights `atol + rtol |y_ref_i|` (the solver's own local-error norm,
    /// applied to the global error); `None` if the run failed.
    pub error_in_tolerances: Option<f64>,
    /// The failure, if any.
    pub failure: Option<String>,
}

/// Global error of `y` against `reference` in units of the tolerances (see
/// [`RunSummary::error_in_tolerances`]).
pub fn error_in_tolerances(y: &[f64], reference: &[f64], options: &SolverOptions) -> f64 {
    let sum: f64 = y
        .iter()
        .zip(reference)
        .map(|(a, r)| {
            let e = (a - r) / (options.atol + options.rtol * r.abs());
            e * e
        })
        .sum();
    (sum / y.len().max(1) as f64).sqrt()
}

/// Runs `problem` from its initial state to its default end with `options`.
pub fn run_problem<P: TestProblem>(problem: &mut P, options: &SolverOptions) -> RunSummary {
    let y0 = problem.initial_state();
    let t_end = problem.default_end_s();
    let start = Instant::now();
    let result = Integrator::new(options, 0.0, &y0).and_then(|mut integ| {
        integ.advance_to(problem, t_end, &mut |_| {})?;
        Ok(integ)
    });
    let wall_s = start.elapsed().as_secs_f64();
    let mut summary = RunSummary {
        problem: problem.name(),
        method: options.method,
        rtol: options.rtol,
        duration_s: t_end,
        stats: Default::default(),
        wall_s,
        error_in_tolerances: None,
        failure: None,
    };
    match result {
        Ok(integ) => {
            let reference = problem.reference_at_end();
            summary.error_in_tolerances = Some(error_in_tolerances(integ.y(), &reference, options));
            summary.stats = integ.stats().clone();
        }
        Err(e) => summary.failure = Some(e.to_string()),
    }
    summary
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Rosenbrock => "rodas5p",
        Method::Ros34pw2 => "ros34pw2",
        Method::Dopri5 => "dopri5",
    }
}

fn push_row(out: &mut String, r: &RunSummary) {
    let per_s = |v: usize| v as f64 / r.duration_s;
    let _ = writeln!(
        out,
        "{:<50} {:<9} {:>6.0e} {:>8} {:>6} {:>9} {:>6} {:>7} {:>8.0} {:>8.0} {:>9.1} {:>8.0} {}",
        r.problem,
        method_name(r.method),
        r.rtol,
        r.stats.steps,
        r.stats.rejected,
        r.stats.rhs_evals,
        r.stats.jacobian_evals,
        r.stats.lu_factorizations,
        per_s(r.stats.steps),
        per_s(r.stats.rhs_evals),
        r.wall_s * 1e3,
        r.duration_s / r.wall_s.max(1e-12),
        match (&r.error_in_tolerances, &r.failure) {
            (Some(e), _) => format!("{e:.2}"),
            (None, Some(f)) => format!("FAILED: {f}"),
            (None, None) => "-".into(),
        }
    );
}

/// Runs the reference problems with the three schemes and reports, per run: accepted and
/// rejected steps, right-hand-side evaluations (finite-difference Jacobians included),
/// Jacobians, LU factorizations, steps and right-hand sides per simulated second, wall
/// time, real-time factor and the global error at the end in units of the tolerance.
/// Exercised by `cargo test -p ipmc-model --release -- --ignored solver_bench --nocapture`.
pub fn bench_report() -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<50} {:<9} {:>6} {:>8} {:>6} {:>9} {:>6} {:>7} {:>8} {:>8} {:>9} {:>8} error/tol",
        "problem",
        "method",
        "rtol",
        "steps",
        "reject",
        "rhs",
        "jac",
        "lu",
        "steps/s",
        "rhs/s",
        "wall ms",
        "x real"
    );
    let methods = [Method::Rosenbrock, Method::Ros34pw2, Method::Dopri5];
    let mut rosenbrock_rhs = Vec::new();
    for elements in [2, 3, 4, 6] {
        for method in methods {
            for rtol in [1e-4, 1e-6, 1e-8] {
                let options = SolverOptions {
                    method,
                    rtol,
                    ..SolverOptions::tight()
                };
                let r = run_problem(&mut FinLike::new(elements), &options);
                if method == Method::Rosenbrock && rtol == 1e-6 {
                    rosenbrock_rhs.push((elements, r.stats.rhs_evals, r.wall_s));
                }
                push_row(&mut out, &r);
            }
        }
    }
    if let (Some(n2), Some(n4)) = (
        rosenbrock_rhs.iter().find(|r| r.0 == 2),
        rosenbrock_rhs.iter().find(|r| r.0 == 4),
    ) {
        let _ = writeln!(
            out,
            "fin-like, rodas5p, rtol 1e-6: cost growth n = 2 -> 4: {:.2}x right-hand sides, {:.2}x wall time",
            n4.1 as f64 / n2.1 as f64,
            n4.2 / n2.2
        );
    }
    // Over 10 s: the nonlinear variant (reference: a tight Dormand-Prince run) and the
    // top mode undamped (zeta 0) or better damped (zeta 0.05) than the default 1e-3.
    for elements in [2, 4] {
        for method in methods {
            let options = SolverOptions {
                method,
                rtol: 1e-6,
                ..SolverOptions::tight()
            };
            let mut variants = [
                FinLike::nonlinear(elements),
                FinLike::with_top_damping(elements, 0.0),
                FinLike::with_top_damping(elements, 0.05),
            ];
            for p in variants.iter_mut() {
                p.end_s = 10.0;
                push_row(&mut out, &run_problem(p, &options));
            }
        }
    }
    for method in methods {
        let unbounded = |rtol: f64, atol: f64| SolverOptions {
            method,
            rtol,
            atol,
            max_step_s: f64::INFINITY,
            ..SolverOptions::tight()
        };
        push_row(
            &mut out,
            &run_problem(&mut VanDerPol::stiff(), &unbounded(1e-6, 1e-6)),
        );
        push_row(
            &mut out,
            &run_problem(&mut Robertson::default(), &unbounded(1e-6, 1e-10)),
        );
        let options = unbounded(1e-6, 1e-9);
        push_row(
            &mut out,
            &run_problem(&mut ProtheroRobinson { lambda_per_s: 1e5 }, &options),
        );
        push_row(
            &mut out,
            &run_problem(&mut Kepler { eccentricity: 0.5 }, &options),
        );
        push_row(
            &mut out,
            &run_problem(
                &mut HarmonicOscillator {
                    omega_rad_s: 2.0 * PI,
                },
                &options,
            ),
        );
    }
    out
}
