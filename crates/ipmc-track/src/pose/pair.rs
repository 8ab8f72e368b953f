//! Choosing the two LEDs among a frame's blobs. Each pair of non-glare blobs is scored by
//! the product of: its spacing on the tank plane against the known LED spacing (Gaussian,
//! cut at 3 sigma), its brightness (the dimmer blob's peak over the frame's brightest
//! candidate: reflections on the water are dimmer copies), the similarity of the two sizes,
//! the colours (front and rear templates, either way round) and, when the previous pose is
//! recent, the distance from it. A second pair that shares no blob with the best and scores
//! nearly as well makes the frame ambiguous.

use super::config::TrackerConfig;
use crate::calib::PlaneCamera;
use crate::detect::Blob;

/// A scored pair: blob indices with `front` first when colour decided it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// The blob taken as the front LED.
    pub front: usize,
    /// The blob taken as the rear LED.
    pub rear: usize,
    /// Tank position of the front LED, m.
    pub front_m: [f64; 2],
    /// Tank position of the rear LED, m.
    pub rear_m: [f64; 2],
    /// Product of the cues, in (0, 1].
    pub score: f64,
    /// How clearly colour told front from rear, 0 (not at all) to 1.
    pub orientation_margin: f64,
}

/// What the pair search found.
#[derive(Debug, Clone, PartialEq)]
pub enum PairOutcome {
    /// One clear pair; the best disjoint competitor's score, if any.
    Found(Candidate, f64),
    /// Two disjoint pairs of similar scores.
    Ambiguous(Candidate, Candidate),
    /// No pair within the spacing tolerance; the number of LED-like blobs.
    None(usize),
}

/// Scores every pair of `blobs` (mapped to the tank by `camera`); `prior` is the previous
/// LED midpoint and the largest plausible distance from it.
pub fn choose_pair(
    blobs: &[Blob],
    camera: &PlaneCamera,
    cfg: &TrackerConfig,
    prior: Option<([f64; 2], f64)>,
) -> PairOutcome {
    let usable: Vec<(usize, [f64; 2])> = blobs
        .iter()
        .enumerate()
        .filter(|(_, b)| !b.glare && b.peak > 0.0)
        .filter_map(|(k, b)| camera.pixel_to_world(b.centroid_px).map(|w| (k, w)))
        .collect();
    let top = usable
        .iter()
        .map(|(k, _)| blobs[*k].peak)
        .fold(0.0, f64::max);
    let mut cands: Vec<Candidate> = Vec::new();
    for a in 0..usable.len() {
        for b in a + 1..usable.len() {
            let ((ia, wa), (ib, wb)) = (usable[a], usable[b]);
            let d = (wa[0] - wb[0]).hypot(wa[1] - wb[1]);
            let e = (d - cfg.led_spacing_m) / cfg.spacing_tolerance_m;
            if e.abs() > 3.0 {
                continue;
            }
            let (ba, bb) = (&blobs[ia], &blobs[ib]);
            let spacing = (-0.5 * e * e).exp();
            let brightness = ba.peak.min(bb.peak) / top;
            let size =
                ((ba.area_px.min(bb.area_px) as f64) / (ba.area_px.max(bb.area_px) as f64)).sqrt();
            let ab = cfg.front_led.score(ba.chroma) * cfg.rear_led.score(bb.chroma);
            let ba_ = cfg.front_led.score(bb.chroma) * cfg.rear_led.score(ba.chroma);
            let (colour, a_front) = if ab >= ba_ { (ab, true) } else { (ba_, false) };
            let orientation_margin = if cfg.coloured() {
                1.0 - ab.min(ba_) / ab.max(ba_)
            } else {
                0.0
            };
            let continuity = match prior {
                Some((p, reach)) => {
                    let mid = [(wa[0] + wb[0]) / 2.0, (wa[1] + wb[1]) / 2.0];
                    let r = (mid[0] - p[0]).hypot(mid[1] - p[1]) / reach;
                    (-0.5 * r * r).exp().max(0.05)
                }
                None => 1.0,
            };
            let score = spacing * brightness * size * colour.sqrt() * continuity;
            let (front, rear, front_m, rear_m) = if a_front {
                (ia, ib, wa, wb)
            } else {
                (ib, ia, wb, wa)
            };
            cands.push(Candidate {
                front,
                rear,
                front_m,
                rear_m,
                score,
                orientation_margin,
            });
        }
    }
    cands.sort_by(|x, y| y.score.total_cmp(&x.score));
    let Some(best) = cands.first().copied() else {
        return PairOutcome::None(usable.len());
    };
    let rival = cands.iter().skip(1).find(|c| {
        c.front != best.front && c.front != best.rear && c.rear != best.front && c.rear != best.rear
    });
    match rival {
        Some(r) if r.score >= cfg.ambiguity_ratio * best.score => PairOutcome::Ambiguous(best, *r),
        Some(r) => PairOutcome::Found(best, r.score),
        None => PairOutcome::Found(best, 0.0),
    }
}
