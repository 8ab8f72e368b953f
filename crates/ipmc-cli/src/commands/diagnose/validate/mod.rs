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
    proof_experiment, proof_options, random_cases, render_case, run_random, seed_cases,
    truth_config, Case, RandomConfig, RandomResult, Truth,
};
use ipmc_diagnose::{diagnose, DiagnoseOptions, NoProgress};
use ipmc_model::effects::EffectKind;

use super::Args;
use crate::progress::Progress;
use crate::shutdown;

mod document;

use document::document;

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
        None if !args.records.is_empty() => "diagnose-validation-records.md".into(),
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
    let mut cases = random_cases(&config);
    if !args.records.is_empty() {
        let seeds: Vec<u64> = cases.iter().map(|c| c.case.seed).collect();
        if let Some(bad) = args.records.iter().find(|s| !seeds.contains(s)) {
            anyhow::bail!(
                "--records: no record has seed {bad}; this matrix has seeds {}..={}{}",
                seeds.first().copied().unwrap_or(0),
                seeds.last().copied().unwrap_or(0),
                if args.tuning {
                    ""
                } else {
                    " (add --tuning for the tuning seeds)"
                }
            );
        }
        cases.retain(|c| args.records.contains(&c.case.seed));
    }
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
        Ok((calibrated, Some(c.gap_after.max(1.0))))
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
                "[{k}/{total}] {:.0} s  {} | {} (seed {}) -> {}{} shrink {:.1} % (true {:.1} %), offset {:+.2} (found {:+.2}{}, robust {:+.2}, onset {:+.2} margin {:.1}), frame{} {}, {:.1} s{}",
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
                if res.period_uncertain { " period uncertain" } else { "" },
                res.robust_offset_s,
                res.onset_offset_s,
                res.onset_margin,
                if res.frame.turned { " TURNED" } else { "" },
                frame_turns(&res.frame),
                res.wall_s,
                r.error.as_ref().map(|e| format!(" ERROR {e}")).unwrap_or_else(|| {
                    if res.verdict == "unexplained" {
                        format!(" ({})", res.summary)
                    } else {
                        String::new()
                    }
                })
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
    if !interrupted && !args.tuning && args.records.is_empty() {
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

/// The frame check's two fits for the progress line: "alone +1.92 deg ev 412 gap 1.01 in;
/// on top -0.02 deg ev -2 gap 1.03 in".
fn frame_turns(f: &ipmc_diagnose::FrameCheck) -> String {
    let one = |name: &str, t: &Option<ipmc_diagnose::FrameTurn>| match t {
        Some(t) => format!(
            "{name} {:+.2} deg (path {}, heading {}{}) ev {:.1} gap {:.2}{}",
            t.rotation_deg,
            t.path_deg
                .map(|p| format!("{:+.2}+-{:.2}", p.0, p.1))
                .unwrap_or_default(),
            t.heading_deg
                .map(|p| format!("{:+.2}+-{:.2}", p.0, p.1))
                .unwrap_or_default(),
            if t.consistent { "" } else { " differ" },
            t.evidence,
            t.heldout_gap_after,
            if t.within_noise { " in" } else { "" }
        ),
        None => format!("{name} -"),
    };
    format!(
        "{}; {}",
        one("alone", &f.scenario),
        one("on top", &f.selection)
    )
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
