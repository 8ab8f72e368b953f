//! Synthetic bench records for the tests: the seed's excitation signals and a small
//! deterministic noise generator (SplitMix64 with Box-Muller), so every run sees the
//! same noise.

use crate::input::InputConfig;

/// A deterministic pseudo-random generator.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x2545_F491_4F6C_DD1D)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The chirp of eq 3.22 with Table 3.3's frequencies (0.01 to 10 Hz), amplitude
/// `amplitude_v`, sweep time `sweep_s`, sampled every `dt_s` over the sweep.
pub fn chirp_table_3_3(amplitude_v: f64, sweep_s: f64, dt_s: f64) -> (Vec<f64>, Vec<f64>) {
    let input = InputConfig::Chirp {
        amplitude_v,
        f0_hz: 0.01,
        f1_hz: 10.0,
        sweep_s,
        limit_v: 5.0,
    };
    let n = (sweep_s / dt_s).round() as usize;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt_s).collect();
    let v = t.iter().map(|t| input.voltage(*t)).collect();
    (t, v)
}

/// A step of `voltage_v` at `start_s`, sampled every `dt_s` from 0 to `end_s`. The
/// sample at the step time already carries the new voltage.
pub fn step_record(voltage_v: f64, start_s: f64, end_s: f64, dt_s: f64) -> (Vec<f64>, Vec<f64>) {
    let n = (end_s / dt_s).round() as usize;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt_s).collect();
    let v = t
        .iter()
        .map(|t| if *t >= start_s - 1e-9 { voltage_v } else { 0.0 })
        .collect();
    (t, v)
}
