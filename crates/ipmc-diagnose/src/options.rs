//! Settings of a diagnosis, with the defaults a tank experiment needs. Every field documents
//! its default and unit.

use super::DiagnoseError;
use ipmc_model::effects::EffectKind;
use ipmc_model::solver::SolverOptions;

/// How a diagnosis is run.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnoseOptions {
    /// Largest clock offset between the data and the simulation searched, s. Default 2.
    pub max_offset_s: f64,
    /// Number of alternating time blocks the data are split into; even blocks train the
    /// fits, odd ones score them (held out). At least 2. Default 6.
    pub blocks: usize,
    /// Catalog effects to consider; empty = every applicable one. Default empty.
    pub candidates: Vec<EffectKind>,
    /// Base entries for candidates whose non-fitted fields matter (a wall's position, a
    /// tether's anchor), replacing the catalog defaults. Default none.
    pub candidate_bases: Vec<ipmc_model::effects::EffectConfig>,
    /// Candidates fitted in full after the linear screening (the rest keep their screening
    /// score). Default 3; more are fitted while the best so far leaves the gap unexplained,
    /// up to [`DiagnoseOptions::max_refined`].
    pub refined: usize,
    /// Upper bound on fully fitted candidates. Default 6.
    pub max_refined: usize,
    /// Largest number of effects selected together. Default 2.
    pub max_effects: usize,
    /// The joint pair search (`engine::pairs`): every pair among this many leading fitted
    /// singles (the selected one and the next best) is a candidate for a joint fit, from
    /// the singles' fitted values, beside the greedy's own proposals; the pair replaces
    /// the single when BIC and the block bootstrap say it is better. 0 or 1: greedy only.
    /// Default 4 (six pairs, of which only those whose linearized fit beats the single are
    /// fitted in full).
    pub pair_leading: usize,
    /// Whether the pair search also runs when the best single already leaves only noise
    /// (two overlapping effects are often explained to within the noise bound by one
    /// look-alike; there a pair must first beat it by the confusability margin in the
    /// linearized screen). Default true.
    pub pairs_when_explained: bool,
    /// BIC improvement (with the effective sample size) an effect must bring. Default 10
    /// ("very strong" evidence).
    pub bic_threshold: f64,
    /// One-sided p-value below which a held-out improvement counts. Default 0.05.
    pub p_threshold: f64,
    /// A pair extending the named single is reported as its possible second effect
    /// (`engine::possible`) when the block bootstrap's one-sided p-value that it does not
    /// improve on the single is below this (its improvement is not ruled out by the
    /// bootstrap's spread). At least `p_threshold` (below that the pair is named), at
    /// most 0.5. Default 0.2 (tuning seeds, docs/diagnose-rules.md).
    pub possible_p: f64,
    /// ... and its BIC gain over the single (effective sample size, its added parameters)
    /// is above this. Default 0: the pair must pay for its added parameters (on the tuning
    /// seeds every extension of a correctly named single had a negative gain).
    pub possible_bic: f64,
    /// Two fitted candidates whose held-out sums of squares (noise-normalized, scaled to
    /// the effective sample size) differ by less than this are confusable. Default 6.
    pub confusable_margin: f64,
    /// Two fitted candidates whose held-out difference is within this many block-bootstrap
    /// standard deviations of that difference are confusable too (the record cannot
    /// order them). Default 2.
    pub confusable_z: f64,
    /// A record whose pose (x, y or heading) at the drive's start differs from the
    /// scenario's start at rest with a likelihood-ratio statistic (chi-square, one degree
    /// of freedom) above this is `unexplained` whatever fits it:
    /// no dynamics effect moves the vehicle before the drive does, so the camera's frame,
    /// the start pose, a current or the tracker is off (`start_pose`). Default 25 (5 standard
    /// errors): a false alarm on white noise in about one of 1 700 000 channels, so that only such an error,
    /// not noise or what an effect leaves, trips it. Infinity turns the check off.
    pub start_chi2: f64,
    /// A record whose whole path and heading are turned against the explained model's
    /// (a rigid turn and shift of the camera's frame fitted on the training blocks,
    /// `frame`) by evidence above this is `unexplained` whatever fits it: the held-out sum
    /// of squares (noise units) the turn removes, times the effective fraction of
    /// independent values of what it leaves. No catalog effect but the wall's depends on
    /// the direction the vehicle heads in, so none turns the whole path. Default 25,
    /// chosen on the tuning seeds (docs/diagnose-rules.md). Infinity turns the check off.
    pub frame_evidence: f64,
    /// Fraction of the excess gap (above noise) a fitted candidate must remove for the
    /// search to stop widening (more candidates are fitted while the best leaves more).
    /// The verdict itself names effects only when what they leave is within the noise
    /// bound (above [`DiagnoseOptions::floor_gap`]). Default 0.95.
    pub explained_fraction: f64,
    /// The held-out gap (noise units) the scenario reaches on a record of the same vehicle
    /// without change: 1 for a model right up to the noise; `diagnose --baseline` sets it
    /// to the calibrated scenario's gap on the baseline record (the model-form floor no
    /// catalog effect on a new record can remove). At least 1. Default 1.
    pub floor_gap: f64,
    /// Block-bootstrap resamples. Default 400.
    pub bootstrap: usize,
    /// Seed of the bootstrap. Default 1.
    pub seed: u64,
    /// Integrator for the fits: loose tolerances, corrected by the difference of one tight
    /// and one loose run of the scenario. Default Rosenbrock, rtol 3e-3, atol 1e-6,
    /// max step 0.02 s (about 0.2 mm of position error over 30 s before the correction).
    pub fit_solver: SolverOptions,
    /// Integrator for the reported before/after runs. Default rtol 1e-4, atol 1e-8.
    pub check_solver: SolverOptions,
    /// Output rate of the simulated trajectories, Hz. Default 50.
    pub trajectory_rate_hz: f64,
    /// Length of the transient regime after each input change, s; `None` estimates it from
    /// the scenario's speed rise (twice the 63 % time, at most half the shortest drive
    /// segment). Default `None`.
    pub transient_s: Option<f64>,
    /// Worker threads; 0 = all cores. Default 0.
    pub threads: usize,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        let fit_solver = SolverOptions {
            rtol: 3e-3,
            atol: 1e-6,
            max_step_s: 0.02,
            ..SolverOptions::tight()
        };
        let check_solver = SolverOptions {
            rtol: 1e-4,
            atol: 1e-8,
            ..SolverOptions::tight()
        };
        Self {
            max_offset_s: 2.0,
            blocks: 6,
            candidates: Vec::new(),
            candidate_bases: Vec::new(),
            refined: 3,
            max_refined: 6,
            max_effects: 2,
            pair_leading: 4,
            pairs_when_explained: true,
            bic_threshold: 10.0,
            p_threshold: 0.05,
            possible_p: 0.2,
            possible_bic: 0.0,
            confusable_margin: 6.0,
            confusable_z: 2.0,
            start_chi2: 25.0,
            frame_evidence: 25.0,
            explained_fraction: 0.95,
            floor_gap: 1.0,
            bootstrap: 400,
            seed: 1,
            fit_solver,
            check_solver,
            trajectory_rate_hz: 50.0,
            transient_s: None,
            threads: 0,
        }
    }
}

impl DiagnoseOptions {
    /// Checks every field; errors name the field.
    pub fn validate(&self) -> Result<(), DiagnoseError> {
        let bad = |field: &str, value: f64, reason: &str| {
            Err(DiagnoseError::Option {
                field: field.into(),
                value,
                reason: reason.into(),
            })
        };
        if !(self.max_offset_s >= 0.0 && self.max_offset_s <= 60.0) {
            return bad(
                "max_offset_s",
                self.max_offset_s,
                "must be between 0 and 60 s",
            );
        }
        if self.blocks < 2 || self.blocks > 64 {
            return bad("blocks", self.blocks as f64, "must be between 2 and 64");
        }
        if self.refined == 0 || self.max_refined < self.refined {
            return bad(
                "refined",
                self.refined as f64,
                "must be at least 1 and at most max_refined",
            );
        }
        if self.max_effects == 0 || self.max_effects > 4 {
            return bad(
                "max_effects",
                self.max_effects as f64,
                "must be between 1 and 4",
            );
        }
        if self.pair_leading > 8 {
            return bad(
                "pair_leading",
                self.pair_leading as f64,
                "must be at most 8 (28 pairs)",
            );
        }
        if self.bic_threshold.is_nan() || self.bic_threshold < 0.0 {
            return bad("bic_threshold", self.bic_threshold, "must be zero or more");
        }
        if !(self.p_threshold > 0.0 && self.p_threshold < 0.5) {
            return bad("p_threshold", self.p_threshold, "must be in (0, 0.5)");
        }
        if !(self.possible_p <= 0.5 && self.possible_p >= self.p_threshold) {
            return bad(
                "possible_p",
                self.possible_p,
                "must be in [p_threshold, 0.5]",
            );
        }
        if self.possible_bic.is_nan() {
            return bad("possible_bic", self.possible_bic, "must be a number");
        }
        if self.confusable_margin.is_nan() || self.confusable_margin < 0.0 {
            return bad(
                "confusable_margin",
                self.confusable_margin,
                "must be zero or more",
            );
        }
        if !(self.confusable_z >= 0.0 && self.confusable_z.is_finite()) {
            return bad("confusable_z", self.confusable_z, "must be zero or more");
        }
        if self.start_chi2.is_nan() || self.start_chi2 <= 0.0 {
            return bad(
                "start_chi2",
                self.start_chi2,
                "must be more than zero (infinity: off)",
            );
        }
        if self.frame_evidence.is_nan() || self.frame_evidence <= 0.0 {
            return bad(
                "frame_evidence",
                self.frame_evidence,
                "must be more than zero (infinity: off)",
            );
        }
        if !(self.floor_gap >= 1.0 && self.floor_gap.is_finite()) {
            return bad(
                "floor_gap",
                self.floor_gap,
                "must be 1 or more (noise units)",
            );
        }
        if !(self.explained_fraction > 0.0 && self.explained_fraction <= 1.0) {
            return bad(
                "explained_fraction",
                self.explained_fraction,
                "must be in (0, 1]",
            );
        }
        if self.bootstrap < 50 {
            return bad("bootstrap", self.bootstrap as f64, "must be at least 50");
        }
        if !(self.trajectory_rate_hz >= 5.0 && self.trajectory_rate_hz <= 2000.0) {
            return bad(
                "trajectory_rate_hz",
                self.trajectory_rate_hz,
                "must be between 5 and 2000 Hz",
            );
        }
        if let Some(t) = self.transient_s {
            if !(t > 0.0 && t.is_finite()) {
                return bad("transient_s", t, "must be a positive number of seconds");
            }
        }
        self.fit_solver
            .validate()
            .and_then(|_| self.check_solver.validate())
            .map_err(|e| DiagnoseError::Option {
                field: "fit_solver/check_solver".into(),
                value: f64::NAN,
                reason: e.to_string(),
            })?;
        Ok(())
    }
}
