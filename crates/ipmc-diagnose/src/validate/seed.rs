//! The seed's own reported results (the speed steps of eq 6.1 and 6.2, the heading after a
//! bias step of eq 6.5, the speed map of eq 5.3) as records, diagnosed against ipmc's
//! default model: a case from outside ipmc's simulator.

use std::sync::Arc;

use crate::measure::MeasuredData;
use crate::{DiagnoseError, Experiment};
use ipmc_model::dynamics::ModelConfig;
use ipmc_model::input::{InputConfig, ScheduleSegment};

/// The seed's own reported results as records, against ipmc's model.
#[derive(Debug, Clone)]
pub struct SeedCase {
    /// What the record reproduces.
    pub label: String,
    /// The experiment (ipmc's default model, the seed's drive).
    pub experiment: Experiment,
    /// The record.
    pub data: MeasuredData,
}

fn speed_record(
    label: &str,
    amplitude_v: f64,
    b0: f64,
    a2: f64,
    a1: f64,
    seed: u64,
) -> Result<SeedCase, DiagnoseError> {
    let duration = 60.0;
    let mut rng = crate::measure::SplitMix64::new(seed);
    let mut t = Vec::new();
    let mut v = Vec::new();
    // The seed's curves read off a figure at 2 samples per second, 0.05 mm/s reading
    // precision.
    // x = step response of 1 / (a2 s^2 + a1 s + 1); the speed is b0 A x.
    let mut cur = (0.0, 0.0, 0.0);
    let h = 1e-4;
    let mut time = 0.0;
    for k in 0..=(duration * 2.0) as usize {
        let target = k as f64 / 2.0;
        while time < target {
            // x'' = (u - a1 x' - x) / a2 by RK2 (midpoint) at a step well below a2/a1.
            let f = |x: f64, xd: f64| (1.0 - a1 * xd - x) / a2;
            let (x, xd) = (cur.0, cur.1);
            let k1v = f(x, xd);
            let xm = x + 0.5 * h * xd;
            let vm = xd + 0.5 * h * k1v;
            let k2v = f(xm, vm);
            cur.0 = x + h * vm;
            cur.1 = xd + h * k2v;
            time += h;
        }
        cur.2 = b0 * amplitude_v * cur.0;
        t.push(target);
        v.push(Some(cur.2 + 5e-5 * rng.normal()));
    }
    let exp = Experiment {
        name: format!("{label}: tethered vehicle, {amplitude_v} V sine at 2 Hz"),
        model: ModelConfig::default(),
        effects: Vec::new(),
        input: Arc::new(InputConfig::sine(amplitude_v, 0.0, 2.0)),
    };
    let data = MeasuredData::new(t, vec![("mean_speed_mps".into(), v)])?;
    Ok(SeedCase {
        label: label.into(),
        experiment: exp,
        data,
    })
}

/// The seed's reported curves as records: the speed step responses of eq 6.1 (2.5 V) and
/// 6.2 (3.5 V), the heading response of eq 6.5 to a 0.5 V bias step at 3 V, and the
/// steady speeds of the speed map eq 5.3 at 1.5, 2.5, 3.5 and 4.3 V.
pub fn seed_cases() -> Result<Vec<SeedCase>, DiagnoseError> {
    let mut out = vec![
        speed_record("eq 6.1 (2.5 V speed step)", 2.5, 0.002176, 12.3, 7.8955, 61)?,
        speed_record("eq 6.2 (3.5 V speed step)", 3.5, 0.0023827, 0.005, 5.03, 62)?,
    ];
    // Eq 6.5: phi(s)/B(s) = (0.1098 s + 0.03278) / (s^2 + 0.5738 s + 0.08212), bias 0.5 V
    // from t = 10 s on a 3 V sine; state space in controllable form.
    {
        let mut rng = crate::measure::SplitMix64::new(65);
        let (a1, a0, b1, b0) = (0.5738, 0.08212, 0.1098, 0.03278);
        let mut z = (0.0f64, 0.0f64);
        let h = 1e-3;
        let mut time = 0.0;
        let mut t = Vec::new();
        let mut phi = Vec::new();
        for k in 0..=120usize {
            let target = k as f64 / 2.0;
            while time < target {
                let u = if time >= 10.0 { 0.5 } else { 0.0 };
                let dz2 = u - a1 * z.1 - a0 * z.0;
                z.1 += h * dz2;
                z.0 += h * z.1;
                time += h;
            }
            t.push(target);
            // 0.2 degree reading precision.
            phi.push(Some(
                b0 * z.0 + b1 * z.1 + 0.2f64.to_radians() * rng.normal(),
            ));
        }
        let input = InputConfig::bias_step(0.0, 10.0, 3.0, 0.5, 2.0);
        out.push(SeedCase {
            label: "eq 6.5 (heading, 0.5 V bias at 3 V)".into(),
            experiment: Experiment {
                name: "eq 6.5: tethered vehicle, 3 V sine, 0.5 V bias from 10 s".into(),
                model: ModelConfig::default(),
                effects: Vec::new(),
                input: Arc::new(input),
            },
            data: MeasuredData::new(t, vec![("heading_rad".into(), phi)])?,
        });
    }
    // Eq 5.3: A_ss = 1.4718e6 v^3 - 3.396e4 v^2 + 609 v - 0.037 (1.86 to 10.6 mm/s). The
    // record holds the steady speeds the map gives for each amplitude over the last 10 s of
    // each 40 s segment (the map says nothing about the transients, which are left empty).
    {
        let amps = [1.5, 2.5, 3.5, 4.3];
        let a_of = |v: f64| 1.4718e6 * v * v * v - 3.396e4 * v * v + 609.0 * v - 0.037;
        let invert = |a: f64| {
            let (mut lo, mut hi) = (1.86e-3, 10.6e-3);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if a_of(m) < a {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            0.5 * (lo + hi)
        };
        let mut rng = crate::measure::SplitMix64::new(53);
        let seg = 40.0;
        let mut t = Vec::new();
        let mut v = Vec::new();
        let mut segments = Vec::new();
        for (k, &a) in amps.iter().enumerate() {
            segments.push(ScheduleSegment {
                t_s: seg * k as f64,
                amplitude_v: a,
                bias_v: 0.0,
                frequency_hz: 2.0,
            });
            for j in 0..20 {
                let time = seg * k as f64 + 30.0 + 0.5 * j as f64;
                t.push(time);
                v.push(Some(invert(a) + 5e-5 * rng.normal()));
            }
        }
        out.push(SeedCase {
            label: "eq 5.3 (speed map, 1.5-4.3 V)".into(),
            experiment: Experiment {
                name: "eq 5.3: tethered vehicle, amplitude steps 1.5, 2.5, 3.5, 4.3 V".into(),
                model: ModelConfig::default(),
                effects: Vec::new(),
                input: Arc::new(InputConfig::Schedule {
                    segments,
                    limit_v: 5.0,
                }),
            },
            data: MeasuredData::new(t, vec![("mean_speed_mps".into(), v)])?,
        });
    }
    Ok(out)
}
