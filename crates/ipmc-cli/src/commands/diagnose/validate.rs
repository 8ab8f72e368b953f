//! `ipmc diagnose --validate`: the randomized validation (`ipmc_diagnose::validate`:
//! records whose conditions are drawn from ranges, in families, on the reporting seeds),
//! the seed's own reported curves as records, and the 60 s whole-catalog benchmark,
//! written as a Markdown document (docs/diagnose-validation.md by default). `--quick`
//! runs about a quarter of the records; `--tuning` the same matrix on the tuning seeds
//! (written elsewhere); Ctrl-C stops after the records in progress and writes what was
//! computed.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use ipmc_diagnose::validate::{
    proof_experiment, proof_options, random_cases, render_case, run_random, seed_cases, summarize,
    truth_config, BiasPlan, Case, Count, Family, RandomConfig, RandomResult, SingleMeasures,
    Summary, Truth,
};
use ipmc_diagnose::{diagnose, DiagnoseOptions, NoProgress};
use ipmc_model::effects::EffectKind;

use super::Args;
use crate::progress::Progress;
use crate::shutdown;

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into())
}

/// CPU time used so far by the whole process (every thread, living or ended), s, from
/// the `utime` and `stime` fields of Linux's `/proc/self/stat` in clock ticks of 1/100 s
/// (the tick of every mainstream Linux build); `None` elsewhere. On a loaded machine the
/// wall time of a parallel run says more about the other users than about ipmc; the CPU
/// time does not.
fn process_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    parse_stat_cpu_s(&text)
}

/// `utime + stime` of a `/proc/<pid>/stat` line, s. The command name (field 2) may hold
/// spaces and parentheses, so the fields are counted after its closing parenthesis.
fn parse_stat_cpu_s(text: &str) -> Option<f64> {
    let rest = &text[text.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // After the name: state (field 3) ... utime is field 14, stime field 15.
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// The reporting document's path (`--validation-out`, or the default of the seed set).
fn out_path(args: &Args) -> std::path::PathBuf {
    match &args.validation_out {
        Some(p) => p.clone(),
        None if args.tuning => "diagnose-validation-tuning.md".into(),
        None => "docs/diagnose-validation.md".into(),
    }
}

/// Runs the validation and writes the document.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    shutdown::install();
    let started = Instant::now();
    let load_start = load_average();
    let cpu_start = process_cpu_s();
    let config = if args.tuning {
        RandomConfig::tuning(args.quick)
    } else {
        RandomConfig::reporting(args.quick)
    };
    let cases = random_cases(&config);
    let total = cases.len();
    let bar = Progress::new(total as u64, "validating (records)");
    let count = AtomicUsize::new(0);
    // A run in the background (stderr redirected to a file) has no bar: it gets one line
    // per record instead, so that its log shows how far it is and what it found.
    let log_lines = !std::io::stderr().is_terminal();
    // The calibration of the mismatch world's scenario on its baseline record.
    // `ipmc diagnose --baseline` does the same: the parameter mismatches are fitted on the
    // baseline and merged into the scenario's effects before the record is diagnosed.
    let calibrate = |exp: &ipmc_diagnose::Experiment,
                     baseline: &ipmc_diagnose::measure::MeasuredData| {
        let opts = DiagnoseOptions {
            threads: 1,
            ..DiagnoseOptions::default()
        };
        let c = ipmc_diagnose::calibrate(
            exp,
            baseline,
            &opts,
            &ipmc_diagnose::CalibrateOptions::default(),
            &NoProgress,
        )?;
        let mut calibrated = exp.clone();
        calibrated.effects = ipmc_diagnose::merge_effects(&exp.effects, &c.effects);
        Ok((calibrated, true))
    };
    let results = run_random(
        &cases,
        config.concurrent,
        &calibrate,
        &shutdown::requested,
        &|r: &RandomResult| {
            let k = count.fetch_add(1, Ordering::Relaxed) + 1;
            bar.inc(1);
            bar.set_message(format!("{} -> {}", r.result.case.label, r.result.verdict));
            if log_lines {
                let res = &r.result;
                eprintln!(
                "[{k}/{total}] {:.0} s  {} | {} (seed {}) -> {}{} shrink {:.1} % (true {:.1} %), offset {:+.2} (found {:+.2}), {:.1} s{}",
                started.elapsed().as_secs_f64(),
                res.case.label,
                r.random.conditions.describe(),
                res.case.seed,
                if res.effects.is_empty() { res.verdict.clone() } else { res.effects.join(" + ") },
                if res.correct_strict() { "" } else if res.correct_group() { " (group)" } else { " WRONG" },
                res.shrink_pct,
                res.true_shrink_pct,
                res.case.offset_s,
                res.offset_found_s,
                res.wall_s,
                r.error.as_ref().map(|e| format!(" ERROR {e}")).unwrap_or_default()
            );
            }
        },
    );
    bar.finish();
    let interrupted = shutdown::requested();
    let matrix_s = started.elapsed().as_secs_f64();
    let machine = format!(
        "load average {load_start} at the start, {} at the end of the matrix{}",
        load_average(),
        match (cpu_start, process_cpu_s()) {
            (Some(a), Some(b)) => format!("; {:.0} s of CPU time for the matrix", b - a),
            _ => String::new(),
        }
    );
    let mut extras = String::new();
    if !interrupted && !args.tuning {
        extras = seed_and_bench(&started, log_lines)?;
    }
    let doc = document(
        &config,
        &results,
        total,
        matrix_s,
        &machine,
        args,
        interrupted,
    ) + &extras;
    let out = out_path(args);
    if let Some(dir) = out.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    std::fs::write(&out, &doc).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "ipmc diagnose --validate: {} of {total} records in {:.0} s",
        results.len(),
        matrix_s
    );
    for line in doc.lines().filter(|l| l.starts_with("| **")) {
        println!("  {line}");
    }
    println!("  wrote {}", out.display());
    if interrupted {
        return Err(anyhow::Error::new(shutdown::Interrupted).context(format!(
            "stopped after {} of {total} records; {} has what was computed",
            results.len(),
            out.display()
        )));
    }
    Ok(ExitCode::SUCCESS)
}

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
    } else {
        " (miss)"
    };
    format!("{v}{mark}")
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

fn document(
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
        "ipmc diagnose --validate{}{}",
        if args.quick { " --quick" } else { "" },
        if args.tuning { " --tuning" } else { "" }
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
    let _ = writeln!(o, "- **Conditions** (`validate::Conditions`): record length uniform in 30-60 s; camera 2-5 fps, 0.3-1.5 mm position noise (heading noise from two LEDs 40 mm apart), 0-5 % dropped frames, clock offset uniform in -1.5..+1.5 s; a 2 Hz sine of 2.5-4.5 V with a bias of 0-0.5 V held from the start (a plain sine when it is near 0), switched on by one step at 30-60 % of the run, or the proof's two steps (+B from a third, -B with the amplitude 0.8 V lower from two thirds), each one third of the records.");
    let _ = writeln!(o, "- **Strengths**: each true effect's primary parameter at `m` probe coordinates (`effects::FitParameter`), `m` log-uniform in 0.3-3, on a random side of \"off\" where the parameter has two; the PWM firmware (no fitted parameter) at 14/sqrt(m) Hz (26-8 Hz), its rate given to the diagnosis as its user would.");
    let _ = writeln!(o, "- **Families**: {} single effects ({} per catalog effect), {} pairs (two distinct effects, each drawn as above), {} records without effect, {} out-of-catalog disturbances injected by the validation only (never in the catalog: a tank slosh of 2-6 uN on an 8-15 s period, a fin stall losing `1/2 rho b C (|v_n| - v_s)^2` with C 0.5-2 above 10-30 mm/s, a uniform water current of 0.3-1.5 mm/s (drift), a camera scale error of 2-5 %, a camera rotation of 1-4 deg, a tracker heading drift of 0.05-0.2 deg/s), and a **model-form mismatch world** ({} records with one effect, {} without): the same vehicle simulated with n = 3 elements, 3 Gauss points, no internal damping, `K_u` off by up to 6 % and the head drag by up to 8 %, and a head drag law halfway between eq 4.20 and its 10 mm/s value (`validate::MismatchWorld`).",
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
    let _ = writeln!(o, "- **Truth's shrink**: the true effects at their true values simulated in the record's own world, scored on the diagnosis's held-out blocks with its noise levels.");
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
    let _ = writeln!(o, "| **pairs: both named or in their flagged groups** | {} (both named exactly: {}) | >= 60 % | {} |", pct(s.pairs_group), pct(s.pairs_both), verdict_of(s.pairs_group, Some(60.0), None));
    let _ = writeln!(
        o,
        "| **clock offset within 0.1 s** | {} | >= 95 % | {} |",
        pct(s.offset_within),
        verdict_of(s.offset_within, Some(95.0), None)
    );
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
    let _ = writeln!(o, "### Every record\n\n`(group)`: the truth is in the flagged confusable group; `(miss)`: `none` or `unexplained` for a catalog effect; **x**: a wrong name without a flag.\n");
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
    o
}

/// The seed's own curves and the 60 s benchmark, as document sections.
fn seed_and_bench(started: &Instant, log_lines: bool) -> anyhow::Result<String> {
    let seed_started = Instant::now();
    let mut seed_reports = Vec::new();
    for sc in seed_cases()? {
        let opts = DiagnoseOptions::default();
        let d = diagnose(&sc.experiment, &sc.data, &opts, &NoProgress)
            .with_context(|| format!("diagnosing the seed's {}", sc.label))?;
        if log_lines {
            eprintln!(
                "{:.0} s  seed record {} -> {} ({:.2} -> {:.2} x noise)",
                started.elapsed().as_secs_f64(),
                sc.label,
                d.report.verdict.effect,
                d.report.verdict.gap_before,
                d.report.verdict.gap_after
            );
        }
        seed_reports.push((sc, d));
    }
    let seed_s = seed_started.elapsed().as_secs_f64();
    // Benchmark: a 60 s record, the whole catalog, from scratch.
    let exp60 = proof_experiment(60.0);
    let bench_case = Case {
        label: "benchmark".into(),
        truth: Truth::Effects(vec![truth_config(EffectKind::YawDamping, -0.6)]),
        seed: 5,
        offset_s: 0.3,
    };
    let (bench_data, _) = render_case(&exp60, &bench_case, 60.0)?;
    let bench_opts = proof_options(20.0, 0);
    let load_bench = load_average();
    let cpu0 = process_cpu_s();
    let t0 = Instant::now();
    let bench = diagnose(&exp60, &bench_data, &bench_opts, &NoProgress)?;
    let bench_s = t0.elapsed().as_secs_f64();
    let bench_cpu_s = match (cpu0, process_cpu_s()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let load_after = load_average();
    if log_lines {
        eprintln!(
            "{:.0} s  benchmark (60 s, whole catalog): {bench_s:.1} s, verdict {}",
            started.elapsed().as_secs_f64(),
            bench.report.verdict.effect
        );
    }
    Ok(extras(
        &seed_reports,
        seed_s,
        Bench {
            diagnosis: &bench,
            wall_s: bench_s,
            cpu_s: bench_cpu_s,
            load_before: &load_bench,
            load_after: &load_after,
        },
    ))
}

/// The benchmark's measurements.
struct Bench<'a> {
    diagnosis: &'a ipmc_diagnose::Diagnosis,
    wall_s: f64,
    cpu_s: Option<f64>,
    load_before: &'a str,
    load_after: &'a str,
}

fn extras(
    seed: &[(ipmc_diagnose::validate::SeedCase, ipmc_diagnose::Diagnosis)],
    seed_s: f64,
    bench: Bench<'_>,
) -> String {
    let mut o = String::new();
    // The seed's curves.
    let _ = writeln!(
        o,
        "\n## A case from outside ipmc: the seed's own reported results\n"
    );
    let _ = writeln!(o, "The seed's identified models are taken as the \"real\" records and diagnosed against ipmc's default model (Tables 4.1-4.3, `K_u` calibrated by one factor, docs/model.md): the speed step responses of eq 6.1 (2.5 V) and eq 6.2 (3.5 V), read as the period-mean speed at 2 samples/s with 0.05 mm/s reading noise; the heading response of eq 6.5 to a 0.5 V bias step at 10 s on a 3 V sine, with 0.2 deg reading noise; and the steady speeds of the speed map eq 5.3 over the last 10 s of four 40 s amplitude steps (1.5, 2.5, 3.5, 4.3 V; the map says nothing of the transients, left empty). Diagnosed in {seed_s:.0} s.\n");
    let _ = writeln!(o, "| record | verdict | confusable with | gap before -> after (x noise) | fitted | where the gap lies |\n|---|---|---|---|---|---|");
    for (sc, d) in seed {
        let v = &d.report.verdict;
        let fitted: Vec<String> = d
            .report
            .fitted_effects
            .iter()
            .map(|e| {
                let k = e.kind();
                let vals: Vec<String> = k
                    .fit_parameters()
                    .iter()
                    .filter_map(|p| {
                        e.get(p.field)
                            .map(|x| format!("{} = {}", p.field, super::summary::round_sig(x, 4)))
                    })
                    .collect();
                format!("{} ({})", k.name(), vals.join(", "))
            })
            .collect();
        let best: Vec<String> = d
            .report
            .ranking
            .iter()
            .take(3)
            .map(|e| format!("{} {:.2}", e.effect, e.heldout_gap_after))
            .collect();
        let _ = writeln!(
            o,
            "| {} | {} | {} | {:.2} -> {:.2} | {} | {} |",
            sc.label,
            if v.effects.is_empty() {
                v.effect.clone()
            } else {
                v.effects.join(" + ")
            },
            if v.confusable_with.is_empty() {
                "-".to_string()
            } else {
                v.confusable_with.join(", ")
            },
            v.gap_before,
            v.gap_after,
            if fitted.is_empty() {
                format!("(best candidates: {})", best.join(", "))
            } else {
                fitted.join("; ")
            },
            d.report
                .localization
                .summary
                .iter()
                .take(2)
                .cloned()
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let _ = writeln!(o);
    for (sc, d) in seed {
        let segs: Vec<String> = d
            .report
            .localization
            .segments
            .iter()
            .map(|s| {
                format!(
                    "{:.2} mm/s reported vs {:.2} simulated ({:+.0} %)",
                    s.real_mps * 1e3,
                    s.simulated_mps * 1e3,
                    s.gap_pct
                )
            })
            .collect();
        if !segs.is_empty() {
            let _ = writeln!(o, "- {}: steady segments {}.", sc.label, segs.join("; "));
        }
    }
    for (sc, d) in seed {
        let v = &d.report.verdict;
        let _ = writeln!(
            o,
            "- {}: {}{}.",
            sc.label,
            v.summary,
            v.partial
                .as_ref()
                .map(|p| format!(" (best partial candidate: {p})"))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(
        o,
        "\nWhat these findings mean physically: docs/diagnose.md, \"The seed's own results\"."
    );
    // Benchmark.
    let b = bench.diagnosis;
    let threads = b.report.runtime.threads.max(1);
    let cpu = match bench.cpu_s {
        Some(c) => format!(
            "; **{c:.1} s of CPU time** over all threads, that is {:.1} s per core on {threads} cores, the wall time to expect on the idle machine when the work spreads evenly",
            c / threads as f64
        ),
        None => String::new(),
    };
    let _ = writeln!(o, "\n## Performance\n");
    let _ = writeln!(o, "A 60 s record (the experiment above stretched to 60 s, a weak `yaw_damping`, 3 fps camera) diagnosed from scratch with the whole catalog on this 2-core machine (load average {} when it started, {} when it ended; the machine is shared): **{:.1} s wall time**{cpu} ({} simulations on {threads} threads; verdict `{}`). The target is under 15 s (issue 10).\n",
        bench.load_before, bench.load_after, bench.wall_s,
        b.report.runtime.simulations, b.report.verdict.effect);
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_cpu_time_is_utime_plus_stime_after_the_name() {
        // A command name with a space and a parenthesis must not shift the fields.
        let line = "4242 (ipmc (x) y) R 1 2 3 4 5 6 7 8 9 10 250 50 0 0 20 0 3 0 100";
        assert_eq!(parse_stat_cpu_s(line), Some(3.0));
        assert_eq!(parse_stat_cpu_s("4242 (ipmc) R 1"), None);
        assert_eq!(parse_stat_cpu_s(""), None);
    }
}
