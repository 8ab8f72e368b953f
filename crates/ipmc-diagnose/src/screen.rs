//! Screening of the catalog by interpolation: a few probe runs per fitted parameter give,
//! for every observation, the residual at known strengths; each effect's strength is then
//! found by minimizing the interpolated training sum of squares, which estimates how much
//! of the training and held-out gap it removes at the cost of a few simulations per
//! parameter instead of a full fit.
//!
//! A parameter with linear coordinate `s` (see `effects::FitParameter::coordinate`, 0 =
//! off) is probed at `-2p, -p, p, 2p` when it may take either sign and at `p/2, p, 2p`
//! otherwise (`p` the catalog's probe; two probes for an effect's secondary parameter).
//! With `e_0` the normalized residual of the current model and `e_k` those of the probes
//! (each probe compared with the record at its own best clock offset, so the offset change
//! an effect brings is part of its signature), the residual at `s` is the quadratic
//! through the three knots nearest `s`, observation by observation. That follows effects
//! whose signature is far from linear in strength (a fin stiffness that moves the
//! flapping through resonance, a current limit that starts clipping). Effects with two
//! parameters add their interpolated changes and are minimized by alternating
//! one-dimensional searches (a 121-point scan of the allowed range, up to one and a half
//! times the outermost probe, then golden-section refinement); a small remaining clock
//! offset is projected out at every evaluation. Effects are ranked by the interpolated held-out sum of squares;
//! the best are fitted in full (`refine`), so a screening misjudged by the interpolation
//! only changes the order of work.

use super::context::{Context, Evaluated};
use super::DiagnoseError;
use crate::measure::Trajectory;
use ipmc_model::effects::{EffectConfig, EffectKind, FitParameter, ParameterScale};

/// Half-width of the offset search around a reference offset, s.
const REFERENCE_HALF_RANGE_S: f64 = 0.25;

/// A probe of one parameter of one effect at one strength.
#[derive(Debug, Clone)]
pub struct Probe {
    /// The effect.
    pub kind: EffectKind,
    /// The parameter probed (`None`: the effect as configured, which has none).
    pub param: Option<FitParameter>,
    /// The probe's linear coordinate (0 = off).
    pub coordinate: f64,
    /// The probe's trajectory (bias-corrected loose run).
    pub trajectory: Trajectory,
}

/// The screening estimate of one effect.
#[derive(Debug, Clone)]
pub struct Screened {
    /// The effect.
    pub kind: EffectKind,
    /// The entry at the estimated strength (fitted fields set, the rest from the base).
    pub config: EffectConfig,
    /// The parameters that moved away from "off".
    pub params: Vec<FitParameter>,
    /// Interpolated training sum of squares (normalized).
    pub train_ssr: f64,
    /// Interpolated held-out sum of squares (normalized).
    pub heldout_ssr: f64,
    /// Whether any parameter moved away from "off".
    pub active: bool,
}

/// The entry of `kind` with every fitted parameter at "off" (a factor at 1, a strength at
/// 0), starting from `base`.
pub fn null_config(kind: EffectKind, base: &EffectConfig) -> EffectConfig {
    let mut c = base.clone();
    for p in kind.fit_parameters() {
        if p.scale != ParameterScale::Reciprocal {
            c.set(p.field, p.null);
        }
    }
    c
}

/// The probe coordinates of a parameter (`primary`: the first of its effect's): for a
/// parameter of either sign `-2p, -p, p, 2p` (primary) or `-p, p`; for a one-sided one
/// `p/2, p, 2p` (primary) or `p/2, 2p`, where `p` is the catalog's probe coordinate.
pub fn probe_coordinates(p: &FitParameter, primary: bool) -> Vec<f64> {
    let c = p.coordinate(p.probe);
    match (p.signed(), primary) {
        (true, true) => vec![-2.0 * c, -c, c, 2.0 * c],
        (true, false) => vec![-c, c],
        (false, true) => vec![0.5 * c, c, 2.0 * c],
        (false, false) => vec![0.5 * c, 2.0 * c],
    }
}

/// Number of probe simulations the screening runs for `kind`.
pub fn probe_count(kind: EffectKind) -> usize {
    probe_configs(kind, &kind.default_config()).len()
}

/// One probe to run: the effect, the parameter it probes (none for an effect without
/// fitted parameters), the probe coordinate and the entry.
pub type ProbeConfig = (EffectKind, Option<FitParameter>, f64, EffectConfig);

/// The probes of every effect of `kinds`, each from its base entry `base_of(kind)`.
pub fn probe_list(
    kinds: &[EffectKind],
    base_of: &dyn Fn(EffectKind) -> EffectConfig,
) -> Vec<ProbeConfig> {
    kinds
        .iter()
        .flat_map(|&k| {
            probe_configs(k, &base_of(k))
                .into_iter()
                .map(move |(p, c, cfg)| (k, p, c, cfg))
        })
        .collect()
}

/// The probe configurations of `kind`: per fitted parameter, that parameter at its probe
/// strengths and the others off, with the probe's coordinate; one, the base entry, for an
/// effect without fitted parameters.
pub fn probe_configs(
    kind: EffectKind,
    base: &EffectConfig,
) -> Vec<(Option<FitParameter>, f64, EffectConfig)> {
    let params = kind.fit_parameters();
    if params.is_empty() {
        return vec![(None, 0.0, base.clone())];
    }
    let mut out = Vec::new();
    for (j, p) in params.into_iter().enumerate() {
        for c in probe_coordinates(&p, j == 0) {
            let mut cfg = null_config(kind, base);
            cfg.set(p.field, p.value(c).clamp(p.lower, p.upper));
            out.push((Some(p), c, cfg));
        }
    }
    out
}

/// One parameter's interpolation: the residual at every knot coordinate (0 = the current
/// model), interpolated by the quadratic through the three knots around `s`.
struct Knots {
    param: FitParameter,
    /// Knot coordinates, sorted, 0 included.
    at: Vec<f64>,
    /// Residual change `e_k - e_0` at each knot, per observation.
    delta: Vec<Vec<f64>>,
    lo: f64,
    hi: f64,
}

impl Knots {
    /// Lagrange weights of the three knots around `s` (indices and weights).
    fn weights(&self, s: f64) -> ([usize; 3], [f64; 3]) {
        let m = self.at.len();
        let nearest = (0..m)
            .min_by(|&a, &b| (self.at[a] - s).abs().total_cmp(&(self.at[b] - s).abs()))
            .unwrap_or(0);
        let j = nearest.clamp(1, m - 2);
        let idx = [j - 1, j, j + 1];
        let x = [self.at[idx[0]], self.at[idx[1]], self.at[idx[2]]];
        let w0 = (s - x[1]) * (s - x[2]) / ((x[0] - x[1]) * (x[0] - x[2]));
        let w1 = (s - x[0]) * (s - x[2]) / ((x[1] - x[0]) * (x[1] - x[2]));
        let w2 = (s - x[0]) * (s - x[1]) / ((x[2] - x[0]) * (x[2] - x[1]));
        (idx, [w0, w1, w2])
    }
}

/// The screening of every probed effect against the current model (its trajectory and
/// evaluation), with the probes run on top of that model; best (smallest held-out sum of
/// squares) first.
pub fn screen(
    ctx: &Context<'_>,
    current: &Trajectory,
    current_eval: &Evaluated,
    probes: &[Probe],
    bases: &dyn Fn(EffectKind) -> EffectConfig,
    reference_offset_s: Option<f64>,
) -> Result<Vec<Screened>, DiagnoseError> {
    let obs = &ctx.obs;
    let n = obs.len();
    // With a reference offset (the best candidate's) the current model and the probes are
    // aligned near it; otherwise each at its own best offset over the whole range.
    let evaluate = |traj: &Trajectory| -> Evaluated {
        match reference_offset_s {
            Some(c) => ctx.evaluate_near(traj, c, REFERENCE_HALF_RANGE_S),
            None => ctx.evaluate(traj),
        }
    };
    let current_eval = match reference_offset_s {
        Some(_) => evaluate(current),
        None => current_eval.clone(),
    };
    let offset = current_eval.offset_s;
    let e0: Vec<f64> = obs.normalized(&current_eval.raw, &ctx.sigma);
    let d_offset: Vec<f64> = (0..n)
        .map(|i| {
            let c = obs.ch[i];
            current.derivative(obs.channels[c], obs.t[i] - offset) / ctx.sigma[c]
        })
        .collect();
    let mut kinds: Vec<EffectKind> = probes.iter().map(|p| p.kind).collect();
    kinds.dedup();
    let train = obs.indices(true);
    let held = obs.indices(false);
    let mut out = Vec::new();
    for kind in kinds {
        if kind.fit_parameters().is_empty() {
            // Tested as configured: its probe is the exact evaluation.
            if let Some(p) = probes.iter().find(|p| p.kind == kind) {
                let e = obs.normalized(&evaluate(&p.trajectory).raw, &ctx.sigma);
                let ssr = |rows: &[usize]| rows.iter().map(|&i| e[i] * e[i]).sum::<f64>();
                out.push(Screened {
                    kind,
                    config: bases(kind),
                    params: Vec::new(),
                    train_ssr: ssr(&train),
                    heldout_ssr: ssr(&held),
                    active: true,
                });
            }
            continue;
        }
        let mut quads = Vec::new();
        for param in kind.fit_parameters() {
            let mine: Vec<&Probe> = probes
                .iter()
                .filter(|p| p.kind == kind && p.param.is_some_and(|q| q.field == param.field))
                .collect();
            if mine.len() < 2 {
                continue;
            }
            let mut knots: Vec<(f64, Vec<f64>)> = vec![(0.0, vec![0.0; n])];
            for p in &mine {
                let e = obs.normalized(&evaluate(&p.trajectory).raw, &ctx.sigma);
                knots.push((p.coordinate, (0..n).map(|i| e[i] - e0[i]).collect()));
            }
            knots.sort_by(|a, b| a.0.total_cmp(&b.0));
            let at: Vec<f64> = knots.iter().map(|k| k.0).collect();
            let width = at.iter().map(|c| c.abs()).fold(0.0, f64::max);
            let (mut lo, mut hi) = if param.signed() {
                (-1.5 * width, 1.5 * width)
            } else {
                (0.0, 1.5 * width)
            };
            // Stay inside the physical bounds.
            let bl = param.coordinate(param.lower);
            let bu = param.coordinate(param.upper);
            let (bmin, bmax) = if bl <= bu { (bl, bu) } else { (bu, bl) };
            if bmin.is_finite() {
                lo = lo.max(bmin);
            }
            if bmax.is_finite() {
                hi = hi.min(bmax);
            }
            quads.push(Knots {
                param,
                at,
                delta: knots.into_iter().map(|k| k.1).collect(),
                lo,
                hi,
            });
        }
        out.push(estimate(
            kind,
            &quads,
            &d_offset,
            &e0,
            &train,
            &held,
            &bases(kind),
        ));
    }
    out.sort_by(|a, b| a.heldout_ssr.total_cmp(&b.heldout_ssr));
    Ok(out)
}

/// The interpolated residual at strengths `s`, with the offset direction projected out on
/// the training rows; returns (train SSR, held-out SSR).
fn cost(
    quads: &[Knots],
    s: &[f64],
    d_offset: &[f64],
    e0: &[f64],
    train: &[usize],
    held: &[usize],
) -> (f64, f64) {
    let w: Vec<([usize; 3], [f64; 3])> =
        quads.iter().zip(s).map(|(q, &sj)| q.weights(sj)).collect();
    let r = |i: usize| -> f64 {
        let mut v = e0[i];
        for (q, (idx, wt)) in quads.iter().zip(&w) {
            for k in 0..3 {
                v += wt[k] * q.delta[idx[k]][i];
            }
        }
        v
    };
    let (mut rd, mut dd) = (0.0, 0.0);
    for &i in train {
        rd += r(i) * d_offset[i];
        dd += d_offset[i] * d_offset[i];
    }
    let k = if dd > 0.0 { rd / dd } else { 0.0 };
    let ssr = |rows: &[usize]| -> f64 {
        rows.iter()
            .map(|&i| {
                let v = r(i) - k * d_offset[i];
                v * v
            })
            .sum()
    };
    (ssr(train), ssr(held))
}

fn estimate(
    kind: EffectKind,
    quads: &[Knots],
    d_offset: &[f64],
    e0: &[f64],
    train: &[usize],
    held: &[usize],
    base: &EffectConfig,
) -> Screened {
    let mut s = vec![0.0; quads.len()];
    for _round in 0..3 {
        for j in 0..quads.len() {
            let (lo, hi) = (quads[j].lo, quads[j].hi);
            let f = |x: f64| {
                let mut t = s.clone();
                t[j] = x;
                cost(quads, &t, d_offset, e0, train, held).0
            };
            let m = 120;
            let mut best = (s[j], f(s[j]));
            for k in 0..=m {
                let x = lo + (hi - lo) * k as f64 / m as f64;
                let c = f(x);
                if c < best.1 {
                    best = (x, c);
                }
            }
            let h = (hi - lo) / m as f64;
            let (mut a, mut b) = ((best.0 - h).max(lo), (best.0 + h).min(hi));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..30 {
                let x1 = b - g * (b - a);
                let x2 = a + g * (b - a);
                if f(x1) < f(x2) {
                    b = x2;
                } else {
                    a = x1;
                }
            }
            let x = 0.5 * (a + b);
            s[j] = if f(x) < best.1 { x } else { best.0 };
        }
    }
    // The probes are exact evaluations: where one of them fits better than the
    // interpolated optimum (a strongly nonlinear effect), start from it.
    let mut best = cost(quads, &s, d_offset, e0, train, held).0;
    for (j, q) in quads.iter().enumerate() {
        for &c in &q.at {
            let mut t = vec![0.0; quads.len()];
            t[j] = c;
            let v = cost(quads, &t, d_offset, e0, train, held).0;
            if v < best {
                best = v;
                s = t;
            }
        }
    }
    let (train_ssr, heldout_ssr) = cost(quads, &s, d_offset, e0, train, held);
    let mut config = null_config(kind, base);
    let mut params = Vec::new();
    for (q, &sj) in quads.iter().zip(&s) {
        let width = q.hi.abs().max(q.lo.abs()).max(1e-300);
        if sj.abs() < 1e-3 * width {
            continue;
        }
        let v = q.param.value(sj);
        let v = if v.is_finite() {
            v.clamp(q.param.lower, q.param.upper)
        } else {
            q.param.upper
        };
        config.set(q.param.field, v);
        params.push(q.param);
    }
    Screened {
        kind,
        config,
        active: !params.is_empty(),
        params,
        train_ssr,
        heldout_ssr,
    }
}
