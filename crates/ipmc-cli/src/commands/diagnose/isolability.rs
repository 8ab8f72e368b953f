//! `ipmc diagnose --isolability S.yaml`: which catalog effects the scenario's experiment
//! can tell apart (`ipmc_diagnose::isolability`), as a table, JSON and an SVG heat map,
//! with the next input to run for each confusable group.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::AtomicUsize;

use anyhow::{anyhow, Context};
use ipmc_diagnose::isolability::{isolability, Isolability, IsolabilityOptions};
use ipmc_diagnose::measure::{Instrument, MeasureSpec};

use super::{load, Args, Bar};
use crate::progress::Progress;
use crate::svg::{escape, save_svg};

/// The instruments from `--camera` / `--measure`-style specs and `--noise-mm`.
fn specs(args: &Args) -> anyhow::Result<Vec<MeasureSpec>> {
    let mut out = Vec::new();
    for s in &args.camera {
        out.push(
            s.parse::<MeasureSpec>()
                .map_err(|e| anyhow!("--camera `{s}`: {e}"))?,
        );
    }
    if !out.iter().any(|s| s.instrument == Instrument::Camera) {
        out.insert(0, MeasureSpec::new(Instrument::Camera));
    }
    if let Some(mm) = args.noise_mm {
        if !(mm > 0.0 && mm.is_finite()) {
            anyhow::bail!("--noise-mm {mm}: give the camera's position noise in mm, e.g. 0.5");
        }
        for s in out
            .iter_mut()
            .filter(|s| s.instrument == Instrument::Camera)
        {
            s.noise = mm * 1e-3;
            s.heading_noise_rad = std::f64::consts::SQRT_2 * s.noise / 0.040;
        }
    }
    Ok(out)
}

/// Runs `ipmc diagnose --isolability`.
pub fn run(args: &Args, scenario: &Path) -> anyhow::Result<ExitCode> {
    let (sc, exp) = load::experiment(scenario, &args.sets)?;
    let groups = if args.group.is_empty() {
        Vec::new()
    } else {
        vec![load::candidates(&args.group).context("--group")?]
    };
    let options = IsolabilityOptions {
        strength: args.strength,
        specs: specs(args)?,
        duration_s: sc.file.duration_s,
        bases: load::effect_params(&args.effect_params)?,
        effects: load::candidates(&args.candidates)?,
        groups,
        input: sc.file.segments.is_none().then(|| sc.file.input.clone()),
        threads: args.jobs,
        ..IsolabilityOptions::default()
    };
    let bar = Bar {
        bar: Progress::new(
            (1 + 2 * ipmc_model::effects::EffectKind::ALL.len()) as u64,
            "isolability (simulations)",
        ),
        done: AtomicUsize::new(0),
    };
    let result = isolability(&exp, &options, &bar);
    bar.bar.finish();
    let iso = result.map_err(|e| match &e {
        ipmc_diagnose::DiagnoseError::Option { field, .. } if field == "strength" => {
            anyhow!("--strength: {e}")
        }
        _ => anyhow!("isolability of {}: {e}", scenario.display()),
    })?;
    print!("{}", text(&iso));
    let mut wrote = Vec::new();
    if let Some(p) = &args.json {
        let mut v = serde_json::to_value(&iso)?;
        if let serde_json::Value::Object(m) = &mut v {
            let yamls: Vec<serde_json::Value> = iso
                .designs
                .iter()
                .map(|d| match &d.best_input {
                    Some(i) => serde_json::Value::String(input_yaml(i)),
                    None => serde_json::Value::Null,
                })
                .collect();
            m.insert("next_inputs_yaml".into(), serde_json::Value::Array(yamls));
        }
        std::fs::write(p, serde_json::to_string_pretty(&v)? + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
        wrote.push(p.display().to_string());
    }
    if let Some(p) = &args.svg {
        save_svg(p, &heat_map(&iso))?;
        wrote.push(p.display().to_string());
    }
    if !wrote.is_empty() {
        println!("  wrote     {}", wrote.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}

/// A scenario `input:` block.
fn input_yaml(input: &ipmc_model::InputConfig) -> String {
    let body = serde_yaml::to_string(input).unwrap_or_default();
    let mut o = String::from("input:\n");
    for line in body.lines() {
        let _ = writeln!(o, "  {line}");
    }
    o
}

fn short(name: &str) -> String {
    name.split('_')
        .map(|w| w.chars().take(4).collect::<String>())
        .collect::<Vec<_>>()
        .join("_")
}

/// The readable report.
pub fn text(iso: &Isolability) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "isolability of `{}` at {} x probe strength ({} recorded values; {})",
        iso.experiment,
        iso.strength,
        iso.values,
        iso.instruments.join(" + ")
    );
    let _ = writeln!(
        o,
        "\n  detectability (noncentrality after the clock offset, noise units^2)"
    );
    let _ = writeln!(
        o,
        "  {:<20} {:>10} {:>9} {:>9}",
        "effect", "lambda", "rms", "P(detect)"
    );
    for d in &iso.detectability {
        let _ = writeln!(
            o,
            "  {:<20} {:>10.1} {:>9.3} {:>9.3}",
            d.effect, d.lambda, d.rms_noise_units, d.p_detect
        );
    }
    let names: Vec<String> = iso.detectability.iter().map(|d| short(&d.effect)).collect();
    let _ = writeln!(
        o,
        "\n  P(tell row from column | row true), in %; the diagonal is P(detect)"
    );
    let _ = write!(o, "  {:<12}", "");
    for n in &names {
        let _ = write!(o, "{:>6}", n.chars().take(5).collect::<String>());
    }
    let _ = writeln!(o);
    for (i, row) in iso.p.iter().enumerate() {
        let _ = write!(o, "  {:<12}", names[i].chars().take(12).collect::<String>());
        for v in row {
            let _ = write!(o, "{:>6.0}", 100.0 * v);
        }
        let _ = writeln!(o);
    }
    if iso.designs.is_empty() {
        let _ = writeln!(
            o,
            "\n  every detectable pair is told apart with probability >= 50 %: no confusable group"
        );
    }
    for d in &iso.designs {
        let _ = writeln!(
            o,
            "\n  confusable group {{{}}}: mean P(tell the pair apart) = {:.2} with this experiment",
            d.group.join(", "),
            d.p_now
        );
        let _ = writeln!(
            o,
            "    {:<55} {:>6}   per pair: {}",
            "candidate next experiment",
            "mean P",
            d.pairs
                .iter()
                .map(|(a, b, _)| format!("{}/{}", short(a), short(b)))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let _ = writeln!(
            o,
            "    {:<55} {:>6.2}   {}",
            "(this experiment)",
            d.p_now,
            d.pairs
                .iter()
                .map(|(_, _, p)| format!("{p:.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        for c in &d.candidates {
            let _ = writeln!(
                o,
                "    {:<55} {:>6.2}   {}",
                c.label,
                c.p_mean,
                c.pairs
                    .iter()
                    .map(|p| format!("{p:.2}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        match (&d.best, &d.best_input) {
            (Some(b), Some(i)) => {
                let _ = writeln!(o, "  next experiment: {b}; run in the tank next:");
                for line in input_yaml(i).lines() {
                    let _ = writeln!(o, "    {line}");
                }
                let _ = writeln!(
                    o,
                    "    # record with: {}",
                    d.best_instruments.join(" --measure ")
                );
            }
            _ => {
                let _ = writeln!(o, "  no candidate input separates this group better");
            }
        }
    }
    o
}

/// The isolability matrix as an SVG heat map (white = confusable, dark = told apart).
pub fn heat_map(iso: &Isolability) -> String {
    let n = iso.p.len();
    let cell = 34.0;
    let left = 150.0;
    let top = 150.0;
    let w = left + cell * n as f64 + 20.0;
    let h = top + cell * n as f64 + 60.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"20\" font-size=\"13\">{}</text>",
        escape(&format!(
            "P(tell row from column | row true), {} x probe, {}",
            iso.strength,
            iso.instruments.join(" + ")
        ))
    );
    for (i, d) in iso.detectability.iter().enumerate() {
        let y = top + cell * (i as f64 + 0.65);
        let _ = writeln!(
            s,
            "<text x=\"{:.0}\" y=\"{y:.1}\" font-size=\"11\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            escape(&d.effect)
        );
        let x = left + cell * (i as f64 + 0.6);
        let _ = writeln!(
            s,
            "<text x=\"{x:.1}\" y=\"{:.0}\" font-size=\"11\" transform=\"rotate(-60 {x:.1} {:.0})\">{}</text>",
            top - 6.0,
            top - 6.0,
            escape(&d.effect)
        );
    }
    for (i, row) in iso.p.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            let g = (255.0 * (1.0 - v.clamp(0.0, 1.0))).round() as u8;
            let fill = if i == j {
                format!("rgb({g},{g},255)")
            } else {
                format!("rgb({g},{g},{g})")
            };
            let (x, y) = (left + cell * j as f64, top + cell * i as f64);
            let _ = writeln!(
                s,
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell}\" height=\"{cell}\" fill=\"{fill}\" stroke=\"#ccc\"/>"
            );
            let ink = if *v > 0.6 { "white" } else { "black" };
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"{ink}\">{:.0}</text>",
                x + cell / 2.0,
                y + cell * 0.62,
                100.0 * v
            );
        }
    }
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"{:.0}\" font-size=\"11\">grey: P(isolate) in %; blue diagonal: P(detect). Light cells are pairs the diagnosis will flag as confusable.</text>",
        h - 20.0
    );
    let _ = writeln!(s, "</svg>");
    s
}
