//! What an experiment can tell apart, before the tank: the detectability of every catalog
//! effect and the isolability matrix between them, from the model's own output
//! sensitivities at the scenario's drive and instruments (`signature`, `matrix`), and,
//! for each confusable group, the next experiment that separates it best (`design`:
//! active diagnosis).
//!
//! This is fault-isolability analysis (Frisk, Krysander and Jung's Fault Diagnosis
//! Toolbox; model detection in Varga's FDITools) with the catalog's effects as the faults
//! and the diagnosis's own decision rules (its BIC threshold, its confusability margin,
//! its held-out half) as the tests: an entry says how likely `ipmc diagnose` is to name
//! `A` rather than `B` on a record of this experiment, not only whether the signatures are
//! linearly independent.

mod design;
mod matrix;
mod signature;
#[cfg(test)]
mod tests;

use std::sync::Arc;

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

pub use design::{candidates, segments_of, Candidate};
pub use matrix::{normal_cdf, p_detect, p_isolate, residual_norm2};
pub use signature::{entries, Sampling, Signature};

use crate::measure::MeasureSpec;
use crate::{DiagnoseError, Experiment, Progress};
use ipmc_model::effects::{EffectConfig, EffectKind};
use ipmc_model::input::InputConfig;
use ipmc_model::solver::SolverOptions;

/// How the isolability of an experiment is computed.
#[derive(Debug, Clone)]
pub struct IsolabilityOptions {
    /// Effect strength as a multiple of each effect's probe coordinate (0.3 to 3 is the
    /// validation's range). Default 1.
    pub strength: f64,
    /// The instruments of the record (frame rate, noise, dropped frames). Default the
    /// `--measure` camera: 3 fps, 0.5 mm.
    pub specs: Vec<MeasureSpec>,
    /// Record length, s. Default 30.
    pub duration_s: f64,
    /// Base entries for effects whose non-fitted fields matter (a wall's position, the
    /// PWM's rate), as `--effect-param` gives them. Default none.
    pub bases: Vec<EffectConfig>,
    /// Effects to analyse; empty = every applicable one. Default empty.
    pub effects: Vec<EffectKind>,
    /// Confusability margin of the diagnosis (held-out sum of squares). Default 6.
    pub margin: f64,
    /// BIC threshold of the diagnosis. Default 10.
    pub bic_threshold: f64,
    /// A pair whose worse direction is told apart with less than this probability is
    /// confusable. Default 0.5.
    pub confusable_below: f64,
    /// Groups (beyond the matrix's) to design the next experiment for, e.g. a verdict's
    /// effect with its `confusable_with`. Default none.
    pub groups: Vec<Vec<EffectKind>>,
    /// The scenario's drive as written (needed to propose drive changes; `None` proposes
    /// only instrument changes).
    pub input: Option<InputConfig>,
    /// Integrator of the signature runs (the validation's truth solver). Default rtol
    /// 1e-5, atol 1e-9.
    pub solver: SolverOptions,
    /// Worker threads; 0 = all cores. Default 0.
    pub threads: usize,
}

impl Default for IsolabilityOptions {
    fn default() -> Self {
        Self {
            strength: 1.0,
            specs: vec![MeasureSpec::new(crate::measure::Instrument::Camera)],
            duration_s: 30.0,
            bases: Vec::new(),
            effects: Vec::new(),
            margin: 6.0,
            bic_threshold: 10.0,
            confusable_below: 0.5,
            groups: Vec::new(),
            input: None,
            solver: SolverOptions {
                rtol: 1e-5,
                atol: 1e-9,
                ..SolverOptions::tight()
            },
            threads: 0,
        }
    }
}

/// One effect's detectability.
#[derive(Debug, Clone, Serialize)]
pub struct Detectability {
    /// The effect.
    pub effect: String,
    /// Its entry at the analysed strength (primary parameter set, others off).
    pub fields: Vec<(String, f64)>,
    /// Noncentrality after the clock offset is fitted out, noise units squared.
    pub lambda: f64,
    /// RMS signal per recorded value, noise units.
    pub rms_noise_units: f64,
    /// Probability that the diagnosis detects it.
    pub p_detect: f64,
}

/// A confusable group and the next experiment that separates it best.
#[derive(Debug, Clone, Serialize)]
pub struct Design {
    /// The group's members.
    pub group: Vec<String>,
    /// Its confusable pairs with the probability of telling them apart (the worse
    /// direction) in the current experiment.
    pub pairs: Vec<(String, String, f64)>,
    /// Mean over the pairs of that probability with the current experiment.
    pub p_now: f64,
    /// Every candidate with its score, best first.
    pub candidates: Vec<DesignScore>,
    /// The best candidate's label (`None` when no candidate improves on the experiment).
    pub best: Option<String>,
    /// The best candidate's drive (a scenario's `input:`).
    #[serde(skip)]
    pub best_input: Option<InputConfig>,
    /// The best candidate's instruments, as `--measure` specs.
    pub best_instruments: Vec<String>,
}

/// A candidate next experiment's score for a group.
#[derive(Debug, Clone, Serialize)]
pub struct DesignScore {
    /// What changes.
    pub label: String,
    /// Mean over the group's confusable pairs of the probability of telling them apart
    /// (the worse direction).
    pub p_mean: f64,
    /// Smallest noncentrality of any pair and direction.
    pub lambda_min: f64,
    /// Per pair (in the order of [`Design::pairs`]), the probability.
    pub pairs: Vec<f64>,
}

/// The isolability of one experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Isolability {
    /// The experiment's name.
    pub experiment: String,
    /// Strength, probe multiples.
    pub strength: f64,
    /// Recorded values analysed.
    pub values: usize,
    /// The instruments.
    pub instruments: Vec<String>,
    /// Per effect, in catalog order.
    pub detectability: Vec<Detectability>,
    /// `lambda[a][b]`: noncentrality of `a`'s signature after the best fit of `b`
    /// (`b == a`: after nothing but the clock offset).
    pub lambda: Vec<Vec<f64>>,
    /// `p[a][b]`: probability of telling `a` from `b` when `a` is true (the diagonal is
    /// the detection probability).
    pub p: Vec<Vec<f64>>,
    /// Groups of effects confusable in this experiment (and the requested ones).
    pub designs: Vec<Design>,
    /// Simulations run.
    pub simulations: usize,
}

/// `--measure`-style text of a spec.
pub fn spec_text(s: &MeasureSpec) -> String {
    use crate::measure::Instrument::*;
    match s.instrument {
        Camera => format!(
            "camera:fps={},noise_mm={},drop={}",
            s.rate_hz,
            s.noise * 1e3,
            s.drop
        ),
        Tip => format!("tip:fps={},noise_mm={}", s.rate_hz, s.noise * 1e3),
        Current => format!(
            "current:fps={},noise_ma={},noise_mv={}",
            s.rate_hz,
            s.noise * 1e3,
            s.voltage_noise_v * 1e3
        ),
        Force => format!("force:fps={},noise_mn={}", s.rate_hz, s.noise * 1e3),
    }
}

/// The sampling, the scenario's own record, the clock-offset nuisance, the signatures and
/// the number of simulations run.
type SignatureSet = (Sampling, DVector<f64>, DVector<f64>, Vec<Signature>, usize);

/// Signatures of `kinds` in `exp` with `specs`: one run of the experiment and one per
/// fitted parameter of each effect, in parallel.
fn signatures(
    exp: &Experiment,
    kinds: &[EffectKind],
    specs: &[MeasureSpec],
    options: &IsolabilityOptions,
    progress: &dyn Progress,
) -> Result<SignatureSet, DiagnoseError> {
    let sampling = Sampling::new(specs, options.duration_s, exp.is_vehicle());
    let horizon = options.duration_s + 1.0;
    let base_of = |k: EffectKind| {
        options
            .bases
            .iter()
            .find(|b| b.kind() == k)
            .cloned()
            .unwrap_or_else(|| k.default_config())
    };
    let plan: Vec<(EffectKind, Vec<(EffectConfig, f64)>)> = kinds
        .iter()
        .map(|&k| (k, entries(k, &base_of(k), options.strength)))
        .collect();
    let mut jobs: Vec<Option<EffectConfig>> = vec![None];
    for (_, e) in &plan {
        jobs.extend(e.iter().map(|(c, _)| Some(c.clone())));
    }
    type Run = (DVector<f64>, Option<DVector<f64>>);
    let runs: Vec<Result<Run, DiagnoseError>> = jobs
        .par_iter()
        .map(|j| {
            let extra: Vec<EffectConfig> = j.iter().cloned().collect();
            let traj = signature::run(exp, &extra, &options.solver, horizon)?;
            progress.step();
            // The nuisance, the record's change with the clock offset, from the
            // scenario's own run.
            let shift = j.is_none().then(|| sampling.shift(&traj));
            Ok((sampling.vector(&traj), shift))
        })
        .collect();
    let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
    let simulations = runs.len();
    let mut runs = runs.into_iter();
    let (y0, shift) = match runs.next() {
        Some((y, Some(s))) => (y, s),
        _ => {
            return Err(DiagnoseError::Option {
                field: "effects".into(),
                value: 0.0,
                reason: "internal: the scenario's own run is missing".into(),
            })
        }
    };
    let runs: Vec<DVector<f64>> = runs.map(|(y, _)| y).collect();
    let mut sigs = Vec::new();
    let mut at = 0;
    for (k, e) in &plan {
        let n = e.len();
        sigs.push(signature::signature(*k, e, &runs[at..at + n], &y0));
        at += n;
    }
    Ok((sampling, y0, shift, sigs, simulations))
}

/// `lambda[a][b]` and `p[a][b]` of signatures (see `matrix`).
fn pairwise(
    sigs: &[Signature],
    shift: &DVector<f64>,
    sampling: &Sampling,
    options: &IsolabilityOptions,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let n = sigs.len();
    let mut lambda = vec![vec![0.0; n]; n];
    let mut p = vec![vec![0.0; n]; n];
    for a in 0..n {
        for b in 0..n {
            let mut cols: Vec<&DVector<f64>> = vec![shift];
            if a != b {
                cols.extend(sigs[b].columns.iter());
            }
            let l = sampling.kept * residual_norm2(&sigs[a].signal, &cols);
            lambda[a][b] = l;
            p[a][b] = if a == b {
                p_detect(
                    l,
                    sigs[a].columns.len(),
                    sampling.len(),
                    options.bic_threshold,
                )
            } else {
                p_isolate(l, options.margin)
            };
        }
    }
    (lambda, p)
}

/// Connected groups of detectable effects whose worse direction is told apart with
/// probability below `below`.
fn confusable_groups(p: &[Vec<f64>], detectable: &[bool], below: f64) -> Vec<Vec<usize>> {
    let n = p.len();
    let mut group: Vec<usize> = (0..n).collect();
    fn root(g: &mut [usize], i: usize) -> usize {
        let mut r = i;
        while g[r] != r {
            r = g[r];
        }
        g[i] = r;
        r
    }
    for a in 0..n {
        for b in (a + 1)..n {
            if detectable[a] && detectable[b] && p[a][b].min(p[b][a]) < below {
                let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                group[ra] = rb;
            }
        }
    }
    let roots: Vec<usize> = (0..n).map(|i| root(&mut group, i)).collect();
    let mut out: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        match out.iter_mut().find(|g| roots[g[0]] == roots[i]) {
            Some(g) => g.push(i),
            None => out.push(vec![i]),
        }
    }
    out.retain(|g| g.len() > 1);
    out
}

/// The pairs of `members` that are confusable in `p` (either direction below `below`),
/// or every pair when none is.
fn confusable_pairs(members: &[usize], p: &[Vec<f64>], below: f64) -> Vec<(usize, usize)> {
    let mut all = Vec::new();
    let mut conf = Vec::new();
    for (i, &a) in members.iter().enumerate() {
        for &b in &members[i + 1..] {
            all.push((a, b));
            if p[a][b].min(p[b][a]) < below {
                conf.push((a, b));
            }
        }
    }
    if conf.is_empty() {
        all
    } else {
        conf
    }
}

/// The score of an experiment for `pairs`: the mean over the pairs of the worse
/// direction's probability, and the smallest noncentrality of any direction.
fn pair_score(pairs: &[(usize, usize)], lambda: &[Vec<f64>], p: &[Vec<f64>]) -> (f64, f64) {
    let mut sum = 0.0;
    let mut lm = f64::INFINITY;
    for &(a, b) in pairs {
        sum += p[a][b].min(p[b][a]);
        lm = lm.min(lambda[a][b]).min(lambda[b][a]);
    }
    (sum / pairs.len().max(1) as f64, lm)
}

/// Computes the isolability of `exp` and, for each confusable group, the best next
/// experiment.
pub fn isolability(
    exp: &Experiment,
    options: &IsolabilityOptions,
    progress: &dyn Progress,
) -> Result<Isolability, DiagnoseError> {
    let bad = |field: &str, value: f64, reason: &str| DiagnoseError::Option {
        field: field.into(),
        value,
        reason: reason.into(),
    };
    if !(options.strength > 0.0 && options.strength <= 20.0) {
        return Err(bad(
            "strength",
            options.strength,
            "must be in (0, 20] probe strengths",
        ));
    }
    if !(options.duration_s >= 2.0 / exp.frequency_hz() && options.duration_s <= 3600.0) {
        return Err(bad(
            "duration_s",
            options.duration_s,
            "must cover two drive periods and at most an hour",
        ));
    }
    if options.specs.is_empty() {
        return Err(bad("specs", 0.0, "give at least one instrument"));
    }
    let kinds: Vec<EffectKind> = EffectKind::ALL
        .iter()
        .copied()
        .filter(|k| options.effects.is_empty() || options.effects.contains(k))
        .filter(|k| k.applicable(&exp.model).is_ok())
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| DiagnoseError::Threads {
            threads: options.threads,
            reason: e.to_string(),
        })?;
    pool.install(|| {
        progress.stage("signatures", 1 + kinds.len());
        let (sampling, _, shift, sigs, mut simulations) =
            signatures(exp, &kinds, &options.specs, options, progress)?;
        let (lambda, p) = pairwise(&sigs, &shift, &sampling, options);
        let detectable: Vec<bool> = (0..sigs.len()).map(|i| p[i][i] >= 0.5).collect();
        let detectability = sigs
            .iter()
            .enumerate()
            .map(|(i, s)| Detectability {
                effect: s.kind.name().into(),
                fields: s
                    .config
                    .fields()
                    .into_iter()
                    .map(|(f, v)| (f.to_string(), v))
                    .collect(),
                lambda: lambda[i][i],
                rms_noise_units: (lambda[i][i] / sampling.len().max(1) as f64).sqrt(),
                p_detect: p[i][i],
            })
            .collect();
        let mut groups: Vec<Vec<usize>> =
            confusable_groups(&p, &detectable, options.confusable_below);
        for g in &options.groups {
            let idx: Vec<usize> = g
                .iter()
                .filter_map(|k| kinds.iter().position(|x| x == k))
                .collect();
            if idx.len() > 1 && !groups.contains(&idx) {
                groups.push(idx);
            }
        }
        let mut designs = Vec::new();
        if !groups.is_empty() {
            let members: Vec<EffectKind> = {
                let mut m: Vec<usize> = groups.iter().flatten().copied().collect();
                m.sort_unstable();
                m.dedup();
                m.into_iter().map(|i| kinds[i]).collect()
            };
            let cands = candidates(options.input.as_ref(), &options.specs, options.duration_s);
            progress.stage("candidate experiments", cands.len() * (1 + members.len()));
            let mut scored = Vec::new();
            for c in &cands {
                let e = Experiment {
                    input: Arc::new(c.input.clone()),
                    ..exp.clone()
                };
                let (cs, _, cshift, csigs, sims) =
                    signatures(&e, &members, &c.specs, options, progress)?;
                simulations += sims;
                scored.push(pairwise(&csigs, &cshift, &cs, options));
            }
            for g in &groups {
                let pairs = confusable_pairs(g, &p, options.confusable_below);
                let (p_now, _) = pair_score(&pairs, &lambda, &p);
                let local = |i: usize| members.iter().position(|k| *k == kinds[i]).unwrap_or(0);
                let local_pairs: Vec<(usize, usize)> =
                    pairs.iter().map(|&(a, b)| (local(a), local(b))).collect();
                let mut scores: Vec<DesignScore> = cands
                    .iter()
                    .zip(&scored)
                    .map(|(c, (l, pp))| {
                        let (p_mean, lambda_min) = pair_score(&local_pairs, l, pp);
                        DesignScore {
                            label: c.label.clone(),
                            p_mean,
                            lambda_min,
                            pairs: local_pairs
                                .iter()
                                .map(|&(a, b)| pp[a][b].min(pp[b][a]))
                                .collect(),
                        }
                    })
                    .collect();
                let best = scores
                    .iter()
                    .enumerate()
                    .max_by(|a, b| {
                        a.1.p_mean
                            .total_cmp(&b.1.p_mean)
                            .then(a.1.lambda_min.total_cmp(&b.1.lambda_min))
                    })
                    .map(|(i, _)| i)
                    .filter(|&i| scores[i].p_mean > p_now + 0.01);
                let design = Design {
                    group: g.iter().map(|&i| kinds[i].name().to_string()).collect(),
                    pairs: pairs
                        .iter()
                        .map(|&(a, b)| {
                            (
                                kinds[a].name().to_string(),
                                kinds[b].name().to_string(),
                                p[a][b].min(p[b][a]),
                            )
                        })
                        .collect(),
                    p_now,
                    best: best.map(|i| cands[i].label.clone()),
                    best_input: best.map(|i| cands[i].input.clone()),
                    best_instruments: best
                        .map(|i| cands[i].specs.iter().map(spec_text).collect())
                        .unwrap_or_default(),
                    candidates: Vec::new(),
                };
                scores.sort_by(|a, b| b.p_mean.total_cmp(&a.p_mean));
                designs.push(Design {
                    candidates: scores,
                    ..design
                });
            }
        }
        Ok(Isolability {
            experiment: exp.name.clone(),
            strength: options.strength,
            values: sampling.len(),
            instruments: options.specs.iter().map(spec_text).collect(),
            detectability,
            lambda,
            p,
            designs,
            simulations,
        })
    })
}
