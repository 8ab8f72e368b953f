//! The diagnosis report: the verdict, the ranking of the catalog's effects, the held-out
//! gaps before and after, and where the gap lies. Serialized as the JSON report of
//! `ipmc diagnose --json`; the HTML report and the text summary are drawn from it and from
//! [`Traces`].

use std::collections::BTreeMap;

use serde::Serialize;

use crate::measure::Channel;
use ipmc_model::effects::EffectConfig;

/// Everything a diagnosis found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    /// What the data contain and how they were split.
    pub data: DataSummary,
    /// The clock offset and the noise levels found.
    pub alignment: Alignment,
    /// Whether the record's frame is turned against the model's over the whole path.
    pub frame: FrameCheck,
    /// The answer.
    pub verdict: Verdict,
    /// Every candidate effect, best first.
    pub ranking: Vec<RankedEffect>,
    /// Held-out gap per channel, before and after the selected effects.
    pub heldout: Vec<ChannelGap>,
    /// Where the gap of the scenario as given lies.
    pub localization: Localization,
    /// The selected effects with their fitted values, ready for a scenario's `effects:`.
    pub fitted_effects: Vec<EffectConfig>,
    /// Cost of the diagnosis.
    pub runtime: Runtime,
    /// Cautions (few samples, irregular sampling, fits that hit a bound).
    pub notes: Vec<String>,
}

/// The measured record.
#[derive(Debug, Clone, Serialize)]
pub struct DataSummary {
    /// Channels used.
    pub channels: Vec<String>,
    /// Columns set aside, with the reason.
    pub ignored: Vec<String>,
    /// Observations (values) used.
    pub samples: usize,
    /// Training and held-out observations.
    pub train_samples: usize,
    /// Held-out observations.
    pub heldout_samples: usize,
    /// Alternating blocks of the split.
    pub blocks: usize,
    /// First and last time on the recorder's clock, s.
    pub start_s: f64,
    /// Last time, s.
    pub end_s: f64,
    /// Median sample rate of each channel, Hz.
    pub rates_hz: BTreeMap<String, f64>,
}

/// The clock offset and noise levels.
#[derive(Debug, Clone, Serialize)]
pub struct Alignment {
    /// The recorder's clock reading when the drive started (data time minus simulation
    /// time), s, as estimated with the scenario as given.
    pub offset_s: f64,
    /// The offset with the selected effects, s (fitted jointly with their parameters).
    pub offset_after_s: f64,
    /// Standard error of `offset_after_s` from the joint fit, s (NaN without a fitted
    /// selection).
    pub offset_after_std_s: f64,
    /// The robust offset (gain- and trend-free, independent of the dynamics' mismatch,
    /// see docs/diagnose.md), s.
    pub robust_offset_s: f64,
    /// Its standard error, s.
    pub robust_offset_std_s: f64,
    /// The offset the record's first seconds prefer (the motion onset and the first
    /// strokes, see docs/diagnose.md), s; NaN when the record has too few early frames.
    pub onset_offset_s: f64,
    /// How strongly (`-2 ln L` over the best offset half a drive period or more away); at
    /// 6 or more a calibration confines its offsets to that drive period when the robust
    /// offset picks another (the diagnosis only reports it).
    pub onset_margin: f64,
    /// The drive period of `offset_after_s` is uncertain: it and the robust offset lie half
    /// a period or more apart and the onset does not decide (margin below 6); the period
    /// then rests on the model's transient (docs/diagnose.md, "The drive period").
    pub period_uncertain: bool,
    /// The window the candidates' offsets were searched in, s.
    pub window_s: (f64, f64),
    /// The largest offset searched, s.
    pub max_offset_s: f64,
    /// The noise level of each channel.
    pub noise: Vec<ChannelNoise>,
}

/// The record's frame against the model's over the whole record: the rigid turn and shift
/// of the camera's frame that best explains what the model leaves, fitted on the training
/// blocks and scored on the held-out blocks, alone (against the scenario as given) and on
/// top of the selected effects (docs/diagnose.md, "The frame check").
#[derive(Debug, Clone, Default, Serialize)]
pub struct FrameCheck {
    /// The frame is turned (the verdict is then `unexplained`; the start check's finding,
    /// when it also fails, comes first in the sentence): the turn alone has evidence
    /// above `frame_evidence`, leaves only noise, turns path and heading alike and explains
    /// the held-out blocks better than the selection; or on top of a selection that leaves
    /// more than the noise it does all but the last.
    pub turned: bool,
    /// The turn alone, against the scenario as given (`None`: too few pose values).
    pub scenario: Option<FrameTurn>,
    /// The turn on top of the selected effects (`None` without a selection).
    pub selection: Option<FrameTurn>,
}

/// One fit of the frame's turn.
#[derive(Debug, Clone, Serialize)]
pub struct FrameTurn {
    /// The turn of the record's path and heading against the model's, deg (positive
    /// counter-clockwise).
    pub rotation_deg: f64,
    /// Its standard error, deg (widened by the residual's effective sample size).
    pub rotation_std_deg: f64,
    /// The frame's shift after the turn about the scenario's origin, mm.
    pub shift_mm: (f64, f64),
    /// The held-out sum of squares (noise units) the turn and shift remove.
    pub heldout_gain: f64,
    /// That gain times the effective fraction of independent values of what they leave:
    /// the evidence compared with `frame_evidence`.
    pub evidence: f64,
    /// The held-out gap the turn leaves (noise-normalized RMS over every channel).
    pub heldout_gap_after: f64,
    /// Whether what the turn leaves is within the noise bound (as for naming an effect).
    pub within_noise: bool,
    /// The turn from the positions alone and its standard error, deg.
    pub path_deg: Option<(f64, f64)>,
    /// The turn from the heading alone (its mean offset) and its standard error, deg.
    pub heading_deg: Option<(f64, f64)>,
    /// Whether the two agree within three standard errors, as a turned frame's must (a
    /// sideways drift or push the turn fits in the positions leaves the heading alone).
    pub consistent: bool,
}

/// The noise level of one channel, estimated from the data.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelNoise {
    /// Column name.
    pub channel: String,
    /// Standard deviation, SI.
    pub sigma: f64,
    /// Standard deviation in `unit`.
    pub sigma_display: f64,
    /// Display unit.
    pub unit: String,
}

/// The answer of a diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// A catalog name, `none` (the gap is within the noise) or `unexplained` (no catalog
    /// effect explains it).
    pub effect: String,
    /// All selected effects (empty for `none` and `unexplained`).
    pub effects: Vec<String>,
    /// Reduction of the held-out gap (noise-normalized RMS) by the selected effects, %.
    pub shrink_pct: f64,
    /// Whether other effects explain the data as well as `effect`.
    pub confusable: bool,
    /// The effects the data cannot tell apart from `effect`.
    pub confusable_with: Vec<String>,
    /// Block-bootstrap probability that `effect` is the best candidate and improves the
    /// held-out data.
    pub confidence: f64,
    /// Share of the held-out gap above the noise that the selected effects remove, %.
    pub explained_excess_pct: f64,
    /// Held-out gap of the scenario as given, in noise units (1 = noise level).
    pub gap_before: f64,
    /// Held-out gap with the selected effects, in noise units.
    pub gap_after: f64,
    /// Best partial candidate when the verdict is `unexplained`.
    pub partial: Option<String>,
    /// Where the remaining gap lies (channels, regimes, bands, coordinates).
    pub remaining: Vec<String>,
    /// One sentence.
    pub summary: String,
    /// When a single effect is named: a second effect that a jointly fitted pair with it
    /// suggests without the evidence to name it (`engine::possible`): "A, possibly also
    /// B". Not part of `effects`; `None` otherwise.
    pub possible_second: Option<PossibleSecond>,
}

impl Verdict {
    /// Sets the possible second effect and says so in the summary sentence.
    pub fn set_possible_second(&mut self, p: Option<PossibleSecond>) {
        if let Some(p) = &p {
            self.summary.push_str(&format!("; {}", p.describe()));
        }
        self.possible_second = p;
    }
}

impl PossibleSecond {
    /// "possibly also B (...)", as the verdict's sentence says it.
    pub fn describe(&self) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}"))
            .collect();
        format!(
            "possibly also {} ({}): fitted with {} it takes the held-out gap from {:.2} to {:.2}x the noise, but without the evidence to name it (delta BIC {:.1}, bootstrap p = {:.2})",
            self.effect,
            params.join(", "),
            self.with,
            self.heldout_gap_single,
            self.heldout_gap_pair,
            self.delta_bic,
            self.p_value
        )
    }
}

/// A second effect the record suggests beside the named one without the evidence to name
/// it: the jointly fitted pair improves the held-out gap, but its improvement is within
/// the block bootstrap's spread or its BIC gain is below the threshold.
#[derive(Debug, Clone, Serialize)]
pub struct PossibleSecond {
    /// Catalog name of the possible second effect.
    pub effect: String,
    /// The named effect it was fitted with.
    pub with: String,
    /// Its fitted parameter values in the joint fit.
    pub params: BTreeMap<String, f64>,
    /// Held-out gap of the named single, noise units.
    pub heldout_gap_single: f64,
    /// Held-out gap of the pair, noise units.
    pub heldout_gap_pair: f64,
    /// BIC gain of the pair over the single (effective sample size, its added parameters).
    pub delta_bic: f64,
    /// One-sided block-bootstrap p-value that the pair does not improve on the single.
    pub p_value: f64,
}

/// One candidate effect.
#[derive(Debug, Clone, Serialize)]
pub struct RankedEffect {
    /// Catalog name.
    pub effect: String,
    /// Fitted parameter values (the fitted fields of its scenario entry).
    pub params: BTreeMap<String, f64>,
    /// Standard errors of the fitted parameters (empty when only screened).
    pub std_errors: BTreeMap<String, f64>,
    /// Held-out gap of the scenario as given, noise units.
    pub heldout_gap_before: f64,
    /// Held-out gap with this effect, noise units.
    pub heldout_gap_after: f64,
    /// Reduction of the held-out gap, %.
    pub shrink_pct: f64,
    /// BIC improvement on the training blocks (effective sample size).
    pub delta_bic: f64,
    /// One-sided block-bootstrap p-value of the held-out improvement.
    pub p_value: f64,
    /// Block-bootstrap probability of being the best candidate.
    pub confidence: f64,
    /// `fitted` (full nonlinear fit), `screened` (linearized estimate only) or
    /// `not applicable`.
    pub stage: String,
    /// Whether the verdict selected it.
    pub selected: bool,
    /// Whether it is confusable with the verdict's effect.
    pub confusable: bool,
    /// Where its force acts.
    pub coordinates: Vec<String>,
    /// The physics, or why it was skipped.
    pub note: String,
}

/// The held-out gap of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelGap {
    /// Column name.
    pub channel: String,
    /// Display unit.
    pub unit: String,
    /// Held-out observations.
    pub samples: usize,
    /// RMS gap of the scenario as given, in `unit`.
    pub before: f64,
    /// RMS gap with the selected effects, in `unit`.
    pub after: f64,
    /// Before, noise units.
    pub before_normalized: f64,
    /// After, noise units.
    pub after_normalized: f64,
    /// Reduction, %.
    pub shrink_pct: f64,
}

/// Where the gap lies.
#[derive(Debug, Clone, Serialize, Default)]
pub struct Localization {
    /// Gap per channel (all data).
    pub channels: Vec<ChannelLocation>,
    /// Gap per channel and regime (transient after an input change, steady).
    pub regimes: Vec<RegimeLocation>,
    /// Gap per channel and frequency band.
    pub frequencies: Vec<FrequencyLocation>,
    /// Mean forward speed per input segment (vehicles): the DC of the motion.
    pub segments: Vec<SegmentSpeed>,
    /// Residual whiteness and input-residual correlation per channel.
    pub whiteness: Vec<WhitenessLocation>,
    /// Estimated missing generalized force per coordinate.
    pub coordinates: Vec<CoordinateLocation>,
    /// The findings in words, most significant first.
    pub summary: Vec<String>,
}

/// The gap of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelLocation {
    /// Column name.
    pub channel: String,
    /// Display unit.
    pub unit: String,
    /// RMS gap, `unit`.
    pub rms: f64,
    /// RMS gap, noise units.
    pub normalized: f64,
    /// Share of the total excess (above noise) sum of squares, %.
    pub share_pct: f64,
}

/// The gap of one channel in one regime.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeLocation {
    /// Column name.
    pub channel: String,
    /// `transient` or `steady`.
    pub regime: String,
    /// Observations.
    pub samples: usize,
    /// RMS gap, display unit.
    pub rms: f64,
    /// RMS gap, noise units.
    pub normalized: f64,
}

/// The gap of one channel in one frequency band.
#[derive(Debug, Clone, Serialize)]
pub struct FrequencyLocation {
    /// Column name.
    pub channel: String,
    /// `trend` (DC and slow drift) or `drive x1`, `drive x2`, ...
    pub band: String,
    /// True frequencies in the band, Hz (several when they alias together).
    pub frequencies_hz: Vec<f64>,
    /// The frequency they appear at in the sampled data, Hz.
    pub alias_hz: f64,
    /// Whether sampling folds the band onto another frequency.
    pub aliased: bool,
    /// Amplitude of the residual in the band, display unit.
    pub amplitude: f64,
    /// Amplitude over its noise standard error.
    pub z: f64,
    /// Probability of an amplitude at least this large from noise alone.
    pub p_value: f64,
}

/// Mean forward speed of one input segment.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentSpeed {
    /// Segment start, simulation time, s.
    pub start_s: f64,
    /// Segment end, s.
    pub end_s: f64,
    /// Measured mean speed over the segment's steady part, m/s.
    pub real_mps: f64,
    /// Simulated mean speed, m/s.
    pub simulated_mps: f64,
    /// `(real - simulated) / simulated`, %.
    pub gap_pct: f64,
}

/// Residual tests of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct WhitenessLocation {
    /// Column name.
    pub channel: String,
    /// Ljung-Box statistic of the normalized residual.
    pub ljung_box_q: f64,
    /// Lags in the statistic.
    pub lags: usize,
    /// Its p-value (small: the residual is not white, the model misses dynamics).
    pub p_value: f64,
    /// Largest absolute correlation of the residual with an input feature.
    pub input_correlation: f64,
    /// The feature (`voltage`, `bias`, `amplitude`).
    pub input_feature: String,
    /// The lag of the largest correlation, samples (residual after input).
    pub input_lag: usize,
    /// Bonferroni-corrected p-value of that correlation.
    pub input_p_value: f64,
}

/// The estimated missing generalized force on one coordinate.
#[derive(Debug, Clone, Serialize)]
pub struct CoordinateLocation {
    /// `surge`, `sway`, `yaw`, `fin bending` or `drive`.
    pub coordinate: String,
    /// RMS of the estimate over its noise RMS (1 = nothing beyond noise).
    pub z: f64,
    /// RMS of the estimated missing force (N, N m, or the channel unit for `fin bending`
    /// and `drive`).
    pub rms: f64,
    /// Mean of the estimate.
    pub mean: f64,
    /// Unit of `rms` and `mean`.
    pub unit: String,
    /// What it correlates with, in words.
    pub note: String,
}

/// Cost of the diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct Runtime {
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Simulations run.
    pub simulations: usize,
    /// Worker threads.
    pub threads: usize,
}

/// Time series for plots: the record, the scenario as given and with the selected effects,
/// at the record's instants (simulation time = data time - offset).
#[derive(Debug, Clone, Default)]
pub struct Traces {
    /// One entry per channel.
    pub channels: Vec<ChannelTrace>,
    /// Input changes, simulation time, s.
    pub input_changes_s: Vec<f64>,
}

/// One channel's series for plots, SI units.
#[derive(Debug, Clone)]
pub struct ChannelTrace {
    /// The channel.
    pub channel: Channel,
    /// Recorder times, s.
    pub t_s: Vec<f64>,
    /// Measured values.
    pub real: Vec<f64>,
    /// The scenario as given (aligned at its offset).
    pub before: Vec<f64>,
    /// With the selected effects (aligned at their offset).
    pub after: Vec<f64>,
    /// Whether each sample is in a training block.
    pub train: Vec<bool>,
    /// Noise level, SI.
    pub sigma: f64,
}

/// A diagnosis: the report and the series behind its plots.
#[derive(Debug, Clone)]
pub struct Diagnosis {
    /// What was found.
    pub report: Report,
    /// Series for plots.
    pub traces: Traces,
}
