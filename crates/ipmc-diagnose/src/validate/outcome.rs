//! The outcome of one validation case and how it is scored: the verdict's fields, the
//! true effects' own shrink on the diagnosis's held-out blocks, and for a pair which of its
//! members the record shows beside the other.

use super::proof::{Case, Truth};
use crate::align::noise_bound;
use crate::measure::{MeasuredData, Trajectory};
use crate::observations::Observations;
use crate::split::Split;
use crate::{DiagnoseError, DiagnoseOptions, Diagnosis, Experiment, FrameCheck};
use ipmc_model::effects::EffectConfig;

/// The outcome of one case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// `verdict.effect`.
    pub verdict: String,
    /// `verdict.summary`: the sentence that says why.
    pub summary: String,
    /// `verdict.effects`.
    pub effects: Vec<String>,
    /// `verdict.confusable_with`.
    pub confusable_with: Vec<String>,
    /// `verdict.possible_second`'s effect: a second effect suggested but not named.
    pub possible_second: Option<String>,
    /// The diagnosis's notes on the pair search (`pair ...`, `joint fit ...`), to see why a
    /// pair was or was not named.
    pub pair_notes: Vec<String>,
    /// Reported held-out shrink, %.
    pub shrink_pct: f64,
    /// Shrink with the true effects at their true values, % (NaN for no or a withheld
    /// effect).
    pub true_shrink_pct: f64,
    /// Held-out gap before, noise units.
    pub gap_before: f64,
    /// The clock offset found with the verdict's effects, s.
    pub offset_found_s: f64,
    /// The robust (gain- and trend-free) offset of the alignment, s.
    pub robust_offset_s: f64,
    /// The offset the record's first seconds prefer (NaN when too few frames are early), s.
    pub onset_offset_s: f64,
    /// Its margin over the best offset half a drive period or more away (`-2 ln L`).
    pub onset_margin: f64,
    /// The diagnosis cautioned that the offset's drive period is uncertain.
    pub period_uncertain: bool,
    /// The frame check (`frame`): whether it found the frame turned, and its two fits.
    pub frame: FrameCheck,
    /// For a pair: per member, whether the record shows it beside the other, i.e. the
    /// other member alone at its true value leaves a held-out excess above the noise
    /// bound (empty otherwise). A pair whose smaller member is invisible cannot be told
    /// from its larger member by any diagnosis.
    pub members_visible: Vec<bool>,
    /// Wall-clock time of the diagnosis, s.
    pub wall_s: f64,
    /// Simulations of the diagnosis (beyond the shared preparation).
    pub simulations: usize,
}

impl CaseResult {
    /// The outcome of `case` from its diagnosis `d` of `data`: the verdict's fields, and
    /// the shrink the true effects give when simulated in `world` (the record's own model)
    /// up to `horizon_s` and scored on the diagnosis's held-out blocks.
    #[allow(clippy::too_many_arguments)]
    pub fn from_diagnosis(
        case: &Case,
        world: &Experiment,
        exp: &Experiment,
        data: &MeasuredData,
        options: &DiagnoseOptions,
        d: &Diagnosis,
        horizon_s: f64,
        wall_s: f64,
        simulations: usize,
    ) -> Result<Self, DiagnoseError> {
        let simulate = |e: &[EffectConfig]| {
            world.simulate(
                e,
                &options.check_solver,
                horizon_s,
                options.trajectory_rate_hz,
            )
        };
        let mut members_visible = Vec::new();
        let true_shrink_pct = match &case.truth {
            Truth::Effects(e) => {
                let traj = simulate(e)?;
                let gap = heldout_gap(exp, data, options, d, &traj).0;
                if e.len() == 2 {
                    for i in 0..2 {
                        let other = simulate(std::slice::from_ref(&e[1 - i]))?;
                        let (g, n_held, n_all) = heldout_gap(exp, data, options, d, &other);
                        let excess = g * g - 1.0;
                        members_visible.push(excess > noise_bound(n_held as f64, n_all as f64));
                    }
                }
                100.0 * (1.0 - gap / d.report.verdict.gap_before)
            }
            _ => f64::NAN,
        };
        let v = &d.report.verdict;
        Ok(Self {
            case: case.clone(),
            verdict: v.effect.clone(),
            summary: v.summary.clone(),
            effects: v.effects.clone(),
            confusable_with: v.confusable_with.clone(),
            possible_second: v.possible_second.as_ref().map(|p| p.effect.clone()),
            pair_notes: d
                .report
                .notes
                .iter()
                .filter(|n| n.starts_with("pair") || n.starts_with("joint fit"))
                .cloned()
                .collect(),
            shrink_pct: v.shrink_pct,
            true_shrink_pct,
            gap_before: v.gap_before,
            offset_found_s: d.report.alignment.offset_after_s,
            robust_offset_s: d.report.alignment.robust_offset_s,
            onset_offset_s: d.report.alignment.onset_offset_s,
            onset_margin: d.report.alignment.onset_margin,
            period_uncertain: d.report.alignment.period_uncertain,
            frame: d.report.frame.clone(),
            members_visible,
            wall_s,
            simulations,
        })
    }

    /// The verdict names the truth exactly as its first effect (singles), names both
    /// (pairs), says `none` or `unexplained`.
    pub fn correct_strict(&self) -> bool {
        let t = self.case.truth_names();
        match &self.case.truth {
            Truth::Effects(e) if e.len() == 1 => self.verdict == t[0],
            Truth::Effects(_) => {
                let mut a = self.effects.clone();
                let mut b = t.clone();
                a.sort();
                b.sort();
                a == b
            }
            _ => self.verdict == t[0],
        }
    }

    /// For a pair: every member the record shows (`members_visible`) is named or in the
    /// flagged group (`none` is right when it shows neither). False for other truths.
    pub fn visible_members_found(&self) -> bool {
        if self.members_visible.len() != 2 {
            return false;
        }
        let named: Vec<&String> = self.effects.iter().chain(&self.confusable_with).collect();
        let visible = self.members_shown(true);
        if visible.is_empty() {
            self.verdict == "none"
        } else {
            visible.iter().all(|n| named.contains(&n))
        }
    }

    /// A pair's members the record shows (`shown`) or does not show beside the other
    /// (empty for other truths).
    pub fn members_shown(&self, shown: bool) -> Vec<String> {
        self.case
            .truth_names()
            .into_iter()
            .zip(&self.members_visible)
            .filter(|(_, v)| **v == shown)
            .map(|(n, _)| n)
            .collect()
    }

    /// For a pair: both members named, in the flagged group, or the possible second
    /// effect (an honest "A, possibly also B"). False for other truths.
    pub fn correct_with_possible(&self) -> bool {
        let t = self.case.truth_names();
        match &self.case.truth {
            Truth::Effects(e) if e.len() == 2 => {
                let named: Vec<&String> = self
                    .effects
                    .iter()
                    .chain(&self.confusable_with)
                    .chain(&self.possible_second)
                    .collect();
                t.iter().all(|n| named.contains(&n))
            }
            _ => false,
        }
    }

    /// Correct when the truth is the verdict or in the group flagged confusable with it.
    pub fn correct_group(&self) -> bool {
        if self.correct_strict() {
            return true;
        }
        let t = self.case.truth_names();
        let named: Vec<&String> = self.effects.iter().chain(&self.confusable_with).collect();
        match &self.case.truth {
            Truth::Effects(_) => t.iter().all(|n| named.contains(&n)),
            _ => false,
        }
    }
}

/// The held-out gap (noise units) of a trajectory against `data`, with the split and the
/// noise levels of a diagnosis report (the true model's gap, for the true shrink), with
/// the numbers of held-out and of all values.
pub fn heldout_gap(
    exp: &Experiment,
    data: &MeasuredData,
    options: &DiagnoseOptions,
    d: &Diagnosis,
    traj: &Trajectory,
) -> (f64, usize, usize) {
    let f = exp.frequency_hz();
    let (start, end) = data.span_s();
    let max_dt = data
        .channels()
        .iter()
        .filter_map(|c| data.median_interval_s(*c))
        .fold(0.0, f64::max);
    let split = Split::new(start, end, options.blocks, (2.0 / f).max(3.0 * max_dt));
    let obs = Observations::new(data, &split);
    let sigma: Vec<f64> = d.report.alignment.noise.iter().map(|n| n.sigma).collect();
    let off = obs.best_offset(
        traj,
        &sigma,
        0.0,
        options.max_offset_s,
        (0.04 / f).min(0.02),
    );
    let raw = obs.raw_residual(traj, off);
    let held = obs.indices(false);
    let ssr: f64 = held
        .iter()
        .map(|&i| (raw[i] / sigma[obs.ch[i]]).powi(2))
        .sum();
    (
        (ssr / held.len().max(1) as f64).sqrt(),
        held.len(),
        obs.len(),
    )
}
