//! Active diagnosis: the next experiment for a confusable group. Candidate changes of the
//! scenario's drive (a bias step, an amplitude step, another frequency from the middle of
//! the run) and of its instruments (a current and voltage monitor on the drive, the
//! shunt and ADC of docs/diagnose.md) are scored by the same isolability criterion as the
//! matrix: the worst probability, over the ordered pairs of the group, of telling one
//! member from another. The best is returned as a scenario `input:` to run next.

use ipmc_model::input::{InputConfig, ScheduleSegment};

use crate::measure::{Instrument, MeasureSpec};

/// A candidate next experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// What changes (`bias step +0.4 V at 15 s`, ...).
    pub label: String,
    /// The drive of the next run.
    pub input: InputConfig,
    /// The instruments of the next run.
    pub specs: Vec<MeasureSpec>,
}

/// The drive as segments and its limit; `None` for drives that are not sines (a step, a
/// chirp, a sampled series), for which no step is proposed.
pub fn segments_of(input: &InputConfig) -> Option<(Vec<ScheduleSegment>, f64)> {
    match input {
        InputConfig::Sine {
            amplitude_v,
            bias_v,
            frequency_hz,
            start_s,
            limit_v,
        } => Some((
            vec![ScheduleSegment {
                t_s: *start_s,
                amplitude_v: *amplitude_v,
                bias_v: *bias_v,
                frequency_hz: *frequency_hz,
            }],
            *limit_v,
        )),
        InputConfig::Schedule { segments, limit_v } => Some((segments.clone(), *limit_v)),
        _ => None,
    }
}

/// `segments` up to `t_s`, then `new` from `t_s` on.
fn with_segment_from(
    segments: &[ScheduleSegment],
    limit_v: f64,
    t_s: f64,
    new: impl Fn(&ScheduleSegment) -> ScheduleSegment,
) -> InputConfig {
    let current = segments
        .iter()
        .rev()
        .find(|s| s.t_s <= t_s)
        .or(segments.first())
        .copied()
        .unwrap_or(ScheduleSegment {
            t_s: 0.0,
            amplitude_v: 0.0,
            bias_v: 0.0,
            frequency_hz: 2.0,
        });
    let mut out: Vec<ScheduleSegment> = segments.iter().filter(|s| s.t_s < t_s).copied().collect();
    let mut n = new(&current);
    n.t_s = t_s;
    out.push(n);
    InputConfig::Schedule {
        segments: out,
        limit_v,
    }
}

/// The candidate next experiments for a run of `duration_s` with `input` and `specs`:
/// the changes start at half the run, so the first half still shows the known drive.
pub fn candidates(
    input: Option<&InputConfig>,
    specs: &[MeasureSpec],
    duration_s: f64,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    let t = (0.5 * duration_s * 10.0).round() / 10.0;
    if let Some((segs, limit)) = input.and_then(segments_of) {
        let cand = |label: String, input: InputConfig| Candidate {
            label,
            input,
            specs: specs.to_vec(),
        };
        // A bias step of 0.4 V (ch 6.1.3's bias experiments), towards the side that keeps
        // the peak voltage inside the limit.
        let bias = with_segment_from(&segs, limit, t, |c| {
            let up = c.bias_v + 0.4;
            let b = if up.abs() + c.amplitude_v <= limit {
                up
            } else {
                c.bias_v - 0.4
            };
            ScheduleSegment { bias_v: b, ..*c }
        });
        out.push(cand(format!("bias step of 0.4 V at {t} s"), bias));
        // An amplitude step of 1 V, down from a strong drive, up from a weak one.
        let amp = with_segment_from(&segs, limit, t, |c| {
            let a = if c.amplitude_v >= 3.0 {
                c.amplitude_v - 1.0
            } else {
                (c.amplitude_v + 1.0).min(limit - c.bias_v.abs())
            };
            ScheduleSegment {
                amplitude_v: a,
                ..*c
            }
        });
        out.push(cand(format!("amplitude step of 1 V at {t} s"), amp));
        for f in [1.0, 3.0] {
            let freq = with_segment_from(&segs, limit, t, |c| ScheduleSegment {
                frequency_hz: f,
                ..*c
            });
            out.push(cand(format!("frequency {f} Hz from {t} s"), freq));
        }
    }
    if let (Some(input), false) = (
        input,
        specs.iter().any(|s| s.instrument == Instrument::Current),
    ) {
        let mut with_current = specs.to_vec();
        with_current.push(MeasureSpec::new(Instrument::Current));
        out.push(Candidate {
            label: "add a current and voltage monitor (50 Hz, 1 mA, 5 mV)".into(),
            input: input.clone(),
            specs: with_current,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_gets_four_drive_changes_from_the_middle_and_a_current_monitor() {
        let input = InputConfig::sine(4.0, 0.0, 2.0);
        let cam = MeasureSpec::new(Instrument::Camera);
        let c = candidates(Some(&input), std::slice::from_ref(&cam), 30.0);
        assert_eq!(c.len(), 5);
        let InputConfig::Schedule { segments, .. } = &c[0].input else {
            panic!("bias candidate is not a schedule")
        };
        assert_eq!(segments.len(), 2);
        assert_eq!(segments[1].t_s, 15.0);
        assert!((segments[1].bias_v - 0.4).abs() < 1e-12);
        // 4 V + 0.4 V stays inside the 5 V limit; the amplitude steps down from 4 V.
        let InputConfig::Schedule { segments, .. } = &c[1].input else {
            panic!()
        };
        assert!((segments[1].amplitude_v - 3.0).abs() < 1e-12);
        assert_eq!(c[4].specs.len(), 2);
        assert_eq!(c[4].input, input);
        // A record that already has the monitor is not offered one.
        let with = candidates(Some(&input), &c[4].specs, 30.0);
        assert_eq!(with.len(), 4);
    }

    #[test]
    fn a_bias_that_would_clip_steps_the_other_way() {
        let input = InputConfig::sine(4.8, 0.0, 2.0);
        let c = candidates(Some(&input), &[MeasureSpec::new(Instrument::Camera)], 20.0);
        let InputConfig::Schedule { segments, .. } = &c[0].input else {
            panic!()
        };
        assert!((segments[1].bias_v + 0.4).abs() < 1e-12);
    }
}
