//! The validation document: the targets of issue 10 with met / not met, the measures
//! per family and condition, the confusion matrices and every record, as Markdown.

use std::fmt::Write as _;

use ipmc_diagnose::validate::{
    summarize, BiasPlan, Count, Family, RandomConfig, RandomResult, SingleMeasures, Summary,
};

use super::super::Args;

fn pct(c: Count) -> String {
    if c.n == 0 {
        "-".into()
    } else {
        format!("{:.1} % ({}/{})", c.pct(), c.k, c.n)
    }
}

/// `met`, `not met` or `-` for a rate against a bound.
fn verdict_of(c: Count, at_least: Option<f64>, at_most: Option<f64>) -> &'static str {
    if c.n == 0 {
        return "-";
    }
    let p = c.pct();
    match (at_least, at_most) {
        (Some(lo), _) if p >= lo => "met",
        (_, Some(hi)) if p <= hi => "met",
        _ => "**not met**",
    }
}

fn fmt_verdict(r: &RandomResult) -> String {
    let res = &r.result;
    let v = if res.effects.len() > 1 {
        res.effects.join(" + ")
    } else {
        res.verdict.clone()
    };
    let mark = if res.correct_strict() {
        ""
    } else if res.correct_group() {
        " (group)"
    } else if ipmc_diagnose::validate::wrong_unflagged(r) {
        " **x**"
    } else if ipmc_diagnose::validate::invisible(r) {
        " (miss, invisible)"
    } else {
        " (miss)"
    };
    let mark = match &res.possible_second {
        Some(p) => format!("{mark} (possibly also {p})"),
        None => mark.to_string(),
    };
    // A pair member the record does not show beside the other (see `members_visible`).
    let hidden = res.members_shown(false);
    if hidden.is_empty() {
        format!("{v}{mark}")
    } else {
        format!("{v}{mark} (not shown: {})", hidden.join(", "))
    }
}

fn single_rows(
    o: &mut String,
    name: &str,
    m: &SingleMeasures,
    top1_target: f64,
    wrong_target: f64,
) {
    let _ = writeln!(
        o,
        "| **{name}: top-1** | {} | >= {top1_target:.0} % | {} |",
        pct(m.top1),
        verdict_of(m.top1, Some(top1_target), None)
    );
    let _ = writeln!(
        o,
        "| {name}: truth named or in the flagged group | {} | >= 97 % | {} |",
        pct(m.group),
        if top1_target >= 90.0 {
            verdict_of(m.group, Some(97.0), None)
        } else {
            "-"
        }
    );
    let _ = writeln!(
        o,
        "| **{name}: wrong name without a flag** | {} | <= {wrong_target:.0} % | {} |",
        pct(m.wrong_unflagged),
        verdict_of(m.wrong_unflagged, None, Some(wrong_target))
    );
    let _ = writeln!(
        o,
        "| {name}: a second effect named beside the record's one (a pair verdict on a single) | {} | reported separately | |",
        pct(m.extra_named)
    );
    let _ = writeln!(
        o,
        "| {name} visible in the record (the truth removes >= {:.0} % of the gap; {} not): top-1 / in group | {} / {} | reported separately | |",
        ipmc_diagnose::validate::INVISIBLE_SHRINK_PCT,
        pct(m.invisible),
        pct(m.visible_top1),
        pct(m.visible_group)
    );
    let _ = writeln!(
        o,
        "| {name}, weakest strengths (below 0.6 probe): top-1 / in group | {} / {} | reported separately | |",
        pct(m.weak_top1),
        pct(m.weak_group)
    );
    let _ = writeln!(
        o,
        "| {name}: shrink within 10 points of the true effect's | {} (mean error {:.1}, max {:.1} points) | >= 95 % | {} |",
        pct(m.shrink_within_10),
        m.shrink_error.0,
        m.shrink_error.1,
        verdict_of(m.shrink_within_10, Some(95.0), None)
    );
}

fn confusion(o: &mut String, title: &str, m: &std::collections::BTreeMap<(String, String), usize>) {
    if m.is_empty() {
        return;
    }
    let mut rows: Vec<&String> = m.keys().map(|(t, _)| t).collect();
    rows.sort();
    rows.dedup();
    let mut cols: Vec<&String> = m.keys().map(|(_, v)| v).collect();
    cols.sort();
    cols.dedup();
    let _ = writeln!(o, "#### {title}\n");
    let _ = write!(o, "| truth \\ verdict |");
    for c in &cols {
        let _ = write!(o, " {c} |");
    }
    let _ = writeln!(o);
    let _ = write!(o, "|---|");
    for _ in &cols {
        let _ = write!(o, "---|");
    }
    let _ = writeln!(o);
    for r in rows {
        let _ = write!(o, "| {r} |");
        for c in &cols {
            match m.get(&(r.clone(), (*c).clone())) {
                Some(v) => {
                    let _ = write!(o, " {v} |");
                }
                None => {
                    let _ = write!(o, " . |");
                }
            }
        }
        let _ = writeln!(o);
    }
    let _ = writeln!(o);
}

/// Top-1 and in-group of the single effects by a condition bin.
fn by_condition(o: &mut String, results: &[RandomResult]) {
    let singles: Vec<&RandomResult> = results
        .iter()
        .filter(|r| r.random.family == Family::Single)
        .collect();
    if singles.is_empty() {
        return;
    }
    type Bin<'a> = (&'a str, Box<dyn Fn(&RandomResult) -> bool>);
    let bins: Vec<Bin> = vec![
        (
            "2-3 fps",
            Box::new(|r: &RandomResult| r.random.conditions.fps < 3.0),
        ),
        (
            "3-4 fps",
            Box::new(|r: &RandomResult| (3.0..4.0).contains(&r.random.conditions.fps)),
        ),
        (
            "4-5 fps",
            Box::new(|r: &RandomResult| r.random.conditions.fps >= 4.0),
        ),
        (
            "noise 0.3-0.7 mm",
            Box::new(|r: &RandomResult| r.random.conditions.noise_m < 0.7e-3),
        ),
        (
            "noise 0.7-1.1 mm",
            Box::new(|r: &RandomResult| (0.7e-3..1.1e-3).contains(&r.random.conditions.noise_m)),
        ),
        (
            "noise 1.1-1.5 mm",
            Box::new(|r: &RandomResult| r.random.conditions.noise_m >= 1.1e-3),
        ),
        (
            "constant bias (no step)",
            Box::new(|r: &RandomResult| r.random.conditions.bias_plan == BiasPlan::Constant),
        ),
        (
            "one bias step",
            Box::new(|r: &RandomResult| r.random.conditions.bias_plan == BiasPlan::Step),
        ),
        (
            "two steps (bias and amplitude)",
            Box::new(|r: &RandomResult| r.random.conditions.bias_plan == BiasPlan::TwoSteps),
        ),
        (
            "strength 0.3-0.6 probe",
            Box::new(|r: &RandomResult| {
                r.random
                    .multiples
                    .first()
                    .map(|m| m.abs() < 0.6)
                    .unwrap_or(false)
            }),
        ),
        (
            "strength 0.6-1.5 probe",
            Box::new(|r: &RandomResult| {
                r.random
                    .multiples
                    .first()
                    .map(|m| (0.6..1.5).contains(&m.abs()))
                    .unwrap_or(false)
            }),
        ),
        (
            "strength 1.5-3 probe",
            Box::new(|r: &RandomResult| {
                r.random
                    .multiples
                    .first()
                    .map(|m| m.abs() >= 1.5)
                    .unwrap_or(false)
            }),
        ),
        (
            "30-45 s records",
            Box::new(|r: &RandomResult| r.random.conditions.duration_s < 45.0),
        ),
        (
            "45-60 s records",
            Box::new(|r: &RandomResult| r.random.conditions.duration_s >= 45.0),
        ),
    ];
    let _ = writeln!(o, "### Single effects by condition\n\n| condition | records | top-1 | named or in group | wrong, unflagged |\n|---|---|---|---|---|");
    for (name, f) in &bins {
        let of: Vec<&RandomResult> = singles.iter().copied().filter(|r| f(r)).collect();
        let _ = writeln!(
            o,
            "| {name} | {} | {} | {} | {} |",
            of.len(),
            pct(Count::of(&of, |r| r.result.correct_strict())),
            pct(Count::of(&of, |r| r.result.correct_group())),
            pct(Count::of(&of, ipmc_diagnose::validate::wrong_unflagged))
        );
    }
    let _ = writeln!(o);
}

pub(super) fn document(
    config: &RandomConfig,
    results: &[RandomResult],
    total: usize,
    matrix_s: f64,
    load: &str,
    args: &Args,
    interrupted: bool,
) -> String {
    let s: Summary = summarize(results);
    let mut o = String::new();
    let cmd = format!(
        "ipmc diagnose --validate{}{}{}",
        if args.quick { " --quick" } else { "" },
        if args.tuning { " --tuning" } else { "" },
        if args.records.is_empty() {
            String::new()
        } else {
            let seeds: Vec<String> = args.records.iter().map(u64::to_string).collect();
            format!(" --records {}", seeds.join(","))
        }
    );
    let _ = writeln!(o, "# Validation of `ipmc diagnose` on randomized records\n");
    let _ = writeln!(
        o,
        "Written by `{cmd}` (the numbers below are measured, not edited; regenerate with `nice -n 10 cargo run --release -p ipmc-cli -- diagnose --validate`). Method: docs/diagnose.md.\n"
    );
    if interrupted {
        let _ = writeln!(o, "**Interrupted** after {} of {total} records: the measures below cover the records done.\n", results.len());
    }
    let _ = writeln!(o, "## How the records are drawn\n");
    let _ = writeln!(o, "- **Seeds**: {} ({}); record `i` uses seed {} + i, and every condition, strength and noise value of the record is drawn from that seed alone. The engine and its thresholds were adjusted only on the tuning seeds (1-999, `--tuning`); this document reports the reporting seeds (1000 and up) only.",
        if config.seed_base >= 1000 { "the reporting set" } else { "the **tuning** set, not for publication" },
        if config.seed_base >= 1000 { "seeds >= 1000" } else { "seeds < 1000" },
        config.seed_base);
    let _ = writeln!(o, "- **Conditions** (`validate::Conditions`): record length uniform in 30-60 s; camera 2-5 fps, 0.3-1.5 mm position noise (heading noise from two LEDs 40 mm apart), 0-5 % dropped frames, clock offset uniform in -1.5..+1.5 s; on half the records (`validate::draw_lead_s`, a stream of its own) the camera starts 0.5-3 s before the drive (frames of the vehicle at rest), on the other half with the drive; a 2 Hz sine of 2.5-4.5 V with a bias of 0-0.5 V held from the start (a plain sine when it is near 0), switched on by one step at 30-60 % of the run, or the proof's two steps (+B from a third, -B with the amplitude 0.8 V lower from two thirds), each one third of the records.");
    let _ = writeln!(o, "- **Strengths**: each true effect's primary parameter at `m` probe coordinates (`effects::FitParameter`), `m` log-uniform in 0.3-3, on a random side of \"off\" where the parameter has two; the PWM firmware (no fitted parameter) at 14/sqrt(m) Hz (26-8 Hz), its rate given to the diagnosis as its user would.");
    let _ = writeln!(o, "- **Families**: {} single effects ({} per catalog effect), {} pairs (two distinct effects, each drawn as above), {} records without effect, {} out-of-catalog disturbances injected by the validation only (never in the catalog: a tank slosh of 2-6 uN on an 8-15 s period, a fin stall losing `1/2 rho b C (|v_n| - v_s)^2` with C 0.5-2 above 10-30 mm/s, a uniform water current of 0.3-1.5 mm/s (drift), a camera scale error of 2-5 %, a camera rotation of 1-4 deg, a tracker heading drift of 0.05-0.2 deg/s), and a **model-form mismatch world** ({} records with one effect, {} without): the same vehicle simulated with n = 3 elements, 3 Gauss points, a Kelvin-Voigt fin damping of 0.002 s (the model has none), `K_u` off by up to 6 % and the head drag by up to 8 %, and a head drag law halfway between eq 4.20 and its 10 mm/s value (`validate::MismatchWorld`).",
        s.records.get(&Family::Single).copied().unwrap_or(0), config.singles_per_effect,
        s.records.get(&Family::Pair).copied().unwrap_or(0),
        s.records.get(&Family::NoEffect).copied().unwrap_or(0),
        s.records.get(&Family::OutOfCatalog).copied().unwrap_or(0),
        s.records.get(&Family::MismatchSingle).copied().unwrap_or(0),
        s.records.get(&Family::MismatchNone).copied().unwrap_or(0));
    let calibrated = results
        .iter()
        .filter(|r| r.random.world.is_some() && r.calibrated)
        .count();
    let world_n = results.iter().filter(|r| r.random.world.is_some()).count();
    let _ = writeln!(o, "- **Diagnosis**: `ipmc diagnose` with its defaults on the scenario (ipmc's default model with the record's drive), the whole catalog, one thread per record, {} records at a time. Mismatch-world records: a baseline record of the same world and conditions without effect (its own noise) is rendered first; {} of {world_n} were calibrated on it before the diagnosis{}.",
        config.concurrent, calibrated,
        if calibrated < world_n { " (the others were diagnosed against the uncalibrated scenario: the calibration step was not available to this build)" } else { "" });
    let _ = writeln!(o, "- **Truth's shrink**: the true effects at their true values simulated in the record's own world, scored on the diagnosis's held-out blocks with its noise levels. A pair's member *shows* in the record when the other member alone, at its true value, leaves a held-out excess above the noise bound (`align::noise_bound` with every held-out value counted as independent, which makes the bound narrower and the test stricter than the diagnosis's own); a member that does not show cannot be told from its partner by any diagnosis of that record, so the pairs target is counted on pairs whose members both show and the others are reported apart.");
    let _ = writeln!(o, "- **Machine**: 2 cores shared with other work ({load}); {} records in {:.0} s wall, {:.1} s per record on average; {} diagnoses failed with an error.\n",
        results.len(), matrix_s, s.mean_wall_s, s.errors.k);
    let _ = writeln!(o, "## Results against the targets of issue 10\n");
    let _ = writeln!(o, "| measure | result | target | |\n|---|---|---|---|");
    single_rows(&mut o, "single effects", &s.single, 90.0, 3.0);
    single_rows(&mut o, "mismatch world", &s.mismatch, 80.0, 5.0);
    let _ = writeln!(
        o,
        "| **no effect: an effect named** | {} (mismatch world: {}) | <= 5 % | {} |",
        pct(s.none_named),
        pct(s.mismatch_none_named),
        verdict_of(s.none_named, None, Some(5.0))
    );
    let _ = writeln!(
        o,
        "| **out of catalog: `unexplained`** | {} (a catalog name: {}) | >= 90 % | {} |",
        pct(s.unexplained),
        pct(s.withheld_named),
        verdict_of(s.unexplained, Some(90.0), None)
    );
    let _ = writeln!(o, "| the frame check (`frame.turned`: the whole path and heading turned against the model's) fired on: out-of-catalog records / records whose truth is in the catalog or none (its cost) | {} / {} | reported separately | |", pct(s.withheld_turned), pct(s.catalog_turned));
    let _ = writeln!(o, "| **pairs whose members both show: both named or in their flagged groups** | {} (all pairs: {}; both named exactly: {}; both members show on {}) | >= 60 % | {} |", pct(s.visible_pairs_group), pct(s.pairs_group), pct(s.pairs_both), pct(s.pairs_visible), verdict_of(s.visible_pairs_group, Some(60.0), None));
    let _ = writeln!(o, "| pairs whose members both show: both named, in their flagged groups, or one as the verdict's possible second effect (\"A, possibly also B\") | {} (all pairs: {}; a possible second on {} of all pairs) | reported separately | |", pct(s.visible_pairs_possible), pct(s.pairs_possible), pct(s.pairs_with_possible));
    let _ = writeln!(o, "| the cost of the possible second effect: single-effect records (both worlds) given one / records without effect (both worlds) given one | {} / {} | reported separately | |", pct(s.single_possible), pct(s.none_possible));
    let _ = writeln!(o, "| pairs with a member the record does not show (the other member alone at its true value leaves only noise): the shown member named or in the group | {} | reported separately | |", pct(s.hidden_pairs_found));
    let _ = writeln!(
        o,
        "| **clock offset within 0.1 s** | {} (camera started before the drive: {}; with the drive: {}) | >= 95 % | {} |",
        pct(s.offset_within),
        pct(s.offset_within_lead),
        pct(s.offset_within_no_lead),
        verdict_of(s.offset_within, Some(95.0), None)
    );
    let _ = writeln!(o, "| clock offset within 0.1 s on the records without the drive-period caution (`alignment.period_uncertain`: the fit and the robust offset pick different periods and the onset does not decide) / on those with it | {} / {} | reported separately | |", pct(s.offset_within_uncautioned), pct(s.offset_within_cautioned));
    let _ = writeln!(o);
    let _ = writeln!(o, "## Per family\n\n| family | records | top-1 / exact | named or in group | wrong, unflagged | `none` | `unexplained` | offset within 0.1 s |\n|---|---|---|---|---|---|---|---|");
    for f in Family::ALL {
        let of: Vec<&RandomResult> = results.iter().filter(|r| r.random.family == f).collect();
        if of.is_empty() {
            continue;
        }
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            f.name(),
            of.len(),
            pct(Count::of(&of, |r| r.result.correct_strict())),
            pct(Count::of(&of, |r| r.result.correct_group())),
            pct(Count::of(&of, ipmc_diagnose::validate::wrong_unflagged)),
            pct(Count::of(&of, |r| r.result.verdict == "none")),
            pct(Count::of(&of, |r| r.result.verdict == "unexplained")),
            pct(Count::of(&of, |r| r.offset_ok()))
        );
    }
    let _ = writeln!(o);
    by_condition(&mut o, results);
    let _ = writeln!(o, "### Confusion matrices per family\n\nRows: truth; columns: `verdict.effect` (the first effect of a pair's verdict).\n");
    for f in Family::ALL {
        if let Some(m) = s.confusion.get(&f) {
            confusion(&mut o, f.name(), m);
        }
    }
    let _ = writeln!(o, "### Every record\n\n`(group)`: the truth is in the flagged confusable group; `(miss)`: `none` or `unexplained` for a catalog effect (`invisible`: the true effect removes less than 5 % of the gap, the record shows no trace of it); **x**: a wrong name without a flag.\n");
    let _ = writeln!(o, "| family | record | seed | conditions | verdict | confusable with | offset true / found (s) | shrink / true (%) | gap before (x noise) | time (s) |\n|---|---|---|---|---|---|---|---|---|---|");
    for r in results {
        let res = &r.result;
        let _ = writeln!(
            o,
            "| {} | {} | {} | {}{} | {} | {} | {:+.2} / {:+.2} | {:.1} / {} | {:.2} | {:.1} |",
            r.random.family.name(),
            res.case.label,
            res.case.seed,
            r.random.conditions.describe(),
            r.random
                .world
                .as_ref()
                .map(|w| format!("; world: {}", w.describe()))
                .unwrap_or_default(),
            match &r.error {
                Some(e) => format!("error: {e}"),
                None => fmt_verdict(r),
            },
            if res.confusable_with.is_empty() {
                "-".to_string()
            } else {
                res.confusable_with.join(", ")
            },
            res.case.offset_s,
            res.offset_found_s,
            res.shrink_pct,
            if res.true_shrink_pct.is_finite() {
                format!("{:.1}", res.true_shrink_pct)
            } else {
                "-".into()
            },
            res.gap_before,
            res.wall_s
        );
    }
    // On a re-run of chosen records: why each pair was or was not named.
    if !args.records.is_empty() && results.iter().any(|r| !r.result.pair_notes.is_empty()) {
        let _ = writeln!(o, "\n### The pair search, per record\n");
        for r in results.iter().filter(|r| !r.result.pair_notes.is_empty()) {
            let _ = writeln!(
                o,
                "- seed {} ({}):",
                r.result.case.seed, r.result.case.label
            );
            for n in &r.result.pair_notes {
                let _ = writeln!(o, "  - {n}");
            }
        }
    }
    o
}
