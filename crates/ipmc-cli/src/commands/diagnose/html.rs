//! The HTML report of `ipmc diagnose --html`: one self-contained file (inline SVG, inline
//! CSS, no scripts or external resources) with the verdict, the record against the
//! scenario before and after the selected effects, the residuals, the effect ranking and
//! where the gap lies.

use std::fmt::Write as _;

use ipmc_diagnose::{Diagnosis, Report};

use super::summary::yaml_snippet;
use crate::svg::{escape, BarChart, Figure, Plot, Series, Style};

const CSS: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:960px;margin:24px auto;color:#222;line-height:1.4}
h1{font-size:22px}h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ddd;padding:3px 8px;font-size:13px;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}.verdict{font-size:17px;padding:10px;background:#eef5ff;border-left:4px solid #1f77b4}
.warn{background:#fff4e5;border-left-color:#ff7f0e}pre{background:#f6f6f6;padding:8px;font-size:13px}svg{max-width:100%;height:auto}";

fn num(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1000.0 || x.abs() < 0.01 {
        format!("{x:.3e}")
    } else {
        format!("{x:.3}")
    }
}

fn traces_figure(d: &Diagnosis) -> String {
    let mut fig = Figure::new("Record and simulation (simulation time = record time - offset)");
    for c in &d.traces.channels {
        let (unit, scale) = c.channel.display_unit();
        let pts = |v: &[f64]| -> Vec<(f64, f64)> {
            c.t_s.iter().zip(v).map(|(t, y)| (*t, y * scale)).collect()
        };
        let plot = Plot::new(
            &format!("{} ({})", c.channel.description(), c.channel.column()),
            "record time (s)",
            &format!(
                "{} ({unit})",
                crate::csv_meta::plain_name(c.channel.column())
            ),
        )
        .with(Series::markers("measured", pts(&c.real)).with_color("#222222"))
        .with(
            Series::from_xy(
                "scenario as given",
                &c.t_s,
                &c.before.iter().map(|v| v * scale).collect::<Vec<_>>(),
                Style::Dashed,
            )
            .with_color("#d62728"),
        )
        .with(
            Series::from_xy(
                "with the selected effects",
                &c.t_s,
                &c.after.iter().map(|v| v * scale).collect::<Vec<_>>(),
                Style::Line,
            )
            .with_color("#1f77b4"),
        );
        fig.push(plot);
    }
    fig.to_svg()
}

fn residual_figure(d: &Diagnosis) -> String {
    let mut fig =
        Figure::new("Held-out residuals in noise units (the dashed line is the noise level)");
    for c in &d.traces.channels {
        let norm = |sim: &[f64], held: bool| -> Vec<(f64, f64)> {
            c.t_s
                .iter()
                .zip(&c.real)
                .zip(sim)
                .zip(&c.train)
                .filter(|(_, tr)| **tr != held)
                .map(|(((t, y), s), _)| (*t, (y - s) / c.sigma))
                .collect()
        };
        let plot = Plot::new(c.channel.column(), "record time (s)", "residual / noise")
            .with(Series::markers("before, held out", norm(&c.before, true)).with_color("#d62728"))
            .with(Series::markers("after, held out", norm(&c.after, true)).with_color("#1f77b4"))
            .with(
                Series::dashed(
                    "noise level",
                    vec![(c.t_s[0], 1.0), (c.t_s[c.t_s.len() - 1], 1.0)],
                )
                .with_color("#7f7f7f"),
            );
        fig.push(plot);
    }
    fig.to_svg()
}

fn ranking_figure(r: &Report) -> String {
    let mut bars = BarChart::new(
        "Held-out gap shrink per candidate",
        "shrink of the held-out gap (%)",
    );
    for e in r.ranking.iter().filter(|e| e.stage != "not applicable") {
        let label = format!("{} ({})", e.effect, e.stage);
        bars.push(&label, e.shrink_pct.max(-100.0));
    }
    Figure::new("").with(bars).to_svg()
}

/// The report page.
pub fn page(d: &Diagnosis, data_name: &str) -> String {
    let r = &d.report;
    let v = &r.verdict;
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>ipmc diagnose: {}</title><style>{CSS}</style></head><body>",
        escape(&r.scenario)
    );
    let _ = write!(
        o,
        "<h1>ipmc diagnose: {} vs {}</h1>",
        escape(&r.scenario),
        escape(data_name)
    );
    let class = if v.effect == "none" || v.effects.is_empty() && v.effect != "unexplained" {
        "verdict"
    } else if v.effect == "unexplained" {
        "verdict warn"
    } else {
        "verdict"
    };
    let _ = write!(
        o,
        "<p class=\"{class}\"><b>Verdict: {}</b>. {}</p>",
        escape(&if v.effects.is_empty() {
            v.effect.clone()
        } else {
            v.effects.join(" + ")
        }),
        escape(&v.summary)
    );
    let _ = write!(o, "<table><tr><th class=\"l\">held-out gap before</th><td>{:.2} x noise</td></tr><tr><th class=\"l\">after</th><td>{:.2} x noise</td></tr><tr><th class=\"l\">shrink</th><td>{:.0} %</td></tr><tr><th class=\"l\">excess gap explained</th><td>{:.0} %</td></tr><tr><th class=\"l\">confidence (block bootstrap)</th><td>{:.2}</td></tr><tr><th class=\"l\">confusable with</th><td class=\"l\">{}</td></tr><tr><th class=\"l\">clock offset</th><td>{:.3} s{}</td></tr></table>",
        v.gap_before, v.gap_after, v.shrink_pct, v.explained_excess_pct, v.confidence,
        escape(&if v.confusable_with.is_empty() { "none".to_string() } else { v.confusable_with.join(", ") }),
        r.alignment.offset_after_s,
        if r.alignment.period_uncertain { " (drive period uncertain, see the notes)" } else { "" });
    if let Some(p) = &v.partial {
        let _ = write!(o, "<p>Best partial candidate: {}.</p>", escape(p));
    }
    if !v.remaining.is_empty() {
        let _ = write!(o, "<p>Where the gap remains:</p><ul>");
        for s in &v.remaining {
            let _ = write!(o, "<li>{}</li>", escape(s));
        }
        let _ = write!(o, "</ul>");
    }
    let snippet = yaml_snippet(&r.fitted_effects);
    if !snippet.is_empty() {
        let _ = write!(
            o,
            "<h2>Add to the scenario</h2><pre>{}</pre>",
            escape(&snippet)
        );
    }
    let _ = write!(o, "<h2>Held-out gap per channel</h2><table><tr><th class=\"l\">channel</th><th>values</th><th>before</th><th>after</th><th>unit</th><th>before / noise</th><th>after / noise</th><th>shrink</th></tr>");
    for g in &r.heldout {
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.0} %</td></tr>",
            escape(&g.channel), g.samples, num(g.before), num(g.after), escape(&g.unit), g.before_normalized, g.after_normalized, g.shrink_pct);
    }
    let _ = write!(o, "</table>");
    let _ = write!(o, "<h2>Record against the simulation</h2><p>The scenario as given is drawn at the clock offset that suits it best ({:.3} s), the scenario with the selected effects at its own ({:.3} s).</p>{}", r.alignment.offset_s, r.alignment.offset_after_s, traces_figure(d));
    let _ = write!(o, "<h2>Residuals</h2>{}", residual_figure(d));
    let _ = write!(o, "<h2>Ranking of the catalog</h2>{}", ranking_figure(r));
    let _ = write!(o, "<table><tr><th>#</th><th class=\"l\">effect</th><th class=\"l\">stage</th><th>gap after</th><th>shrink</th><th>delta BIC</th><th>p</th><th>confidence</th><th class=\"l\">parameters</th><th class=\"l\">acts on</th><th class=\"l\">note</th></tr>");
    for (k, e) in r.ranking.iter().enumerate() {
        let params: Vec<String> = e
            .params
            .iter()
            .map(|(n, v)| format!("{n} = {}", num(*v)))
            .collect();
        let _ = write!(o, "<tr><td>{}</td><td class=\"l\">{}{}</td><td class=\"l\">{}</td><td>{:.2}</td><td>{:.0} %</td><td>{}</td><td>{}</td><td>{:.2}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>",
            k + 1, escape(&e.effect), if e.selected { " (selected)" } else if e.confusable { " (confusable)" } else { "" },
            escape(&e.stage), e.heldout_gap_after, e.shrink_pct, num(e.delta_bic), num(e.p_value), e.confidence,
            escape(&params.join(", ")), escape(&e.coordinates.join(", ")), escape(&e.note));
    }
    let _ = write!(o, "</table>");
    let l = &r.localization;
    let _ = write!(o, "<h2>Where the gap lies (the scenario as given)</h2><ul>");
    for s in &l.summary {
        let _ = write!(o, "<li>{}</li>", escape(s));
    }
    let _ = write!(o, "</ul><table><tr><th class=\"l\">channel</th><th>RMS gap</th><th class=\"l\">unit</th><th>/ noise</th><th>share of excess</th></tr>");
    for c in &l.channels {
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td>{}</td><td class=\"l\">{}</td><td>{:.2}</td><td>{:.0} %</td></tr>", escape(&c.channel), num(c.rms), escape(&c.unit), c.normalized, c.share_pct);
    }
    let _ = write!(o, "</table><table><tr><th class=\"l\">channel</th><th class=\"l\">regime</th><th>values</th><th>RMS gap</th><th>/ noise</th></tr>");
    for g in &l.regimes {
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{:.2}</td></tr>", escape(&g.channel), escape(&g.regime), g.samples, num(g.rms), g.normalized);
    }
    let _ = write!(o, "</table><table><tr><th class=\"l\">channel</th><th class=\"l\">band</th><th class=\"l\">true frequencies (Hz)</th><th>seen at (Hz)</th><th>amplitude</th><th>z</th><th>p</th></tr>");
    for b in &l.frequencies {
        let f: Vec<String> = b.frequencies_hz.iter().map(|x| format!("{x:.2}")).collect();
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td class=\"l\">{}{}</td><td class=\"l\">{}</td><td>{:.2}</td><td>{}</td><td>{:.1}</td><td>{}</td></tr>", escape(&b.channel), escape(&b.band), if b.aliased { " (aliased)" } else { "" }, f.join(", "), b.alias_hz, num(b.amplitude), b.z, num(b.p_value));
    }
    let _ = write!(o, "</table><table><tr><th class=\"l\">coordinate</th><th>z</th><th>RMS</th><th>mean</th><th class=\"l\">unit</th><th class=\"l\">note</th></tr>");
    for c in &l.coordinates {
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td>{:.1}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>", escape(&c.coordinate), c.z, num(c.rms), num(c.mean), escape(&c.unit), escape(&c.note));
    }
    let _ = write!(o, "</table><table><tr><th class=\"l\">channel</th><th>Ljung-Box Q</th><th>lags</th><th>p</th><th class=\"l\">input feature</th><th>correlation</th><th>lag</th><th>p</th></tr>");
    for w in &l.whiteness {
        let _ = write!(o, "<tr><td class=\"l\">{}</td><td>{:.1}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td>{:.2}</td><td>{}</td><td>{}</td></tr>", escape(&w.channel), w.ljung_box_q, w.lags, num(w.p_value), escape(&w.input_feature), w.input_correlation, w.input_lag, num(w.input_p_value));
    }
    let _ = write!(o, "</table>");
    if !l.segments.is_empty() {
        let _ = write!(o, "<table><tr><th>segment start (s)</th><th>end (s)</th><th>measured speed (mm/s)</th><th>simulated (mm/s)</th><th>gap</th></tr>");
        for s in &l.segments {
            let _ = write!(o, "<tr><td>{:.1}</td><td>{:.1}</td><td>{:.3}</td><td>{:.3}</td><td>{:+.1} %</td></tr>", s.start_s, s.end_s, s.real_mps * 1e3, s.simulated_mps * 1e3, s.gap_pct);
        }
        let _ = write!(o, "</table>");
    }
    let noise: Vec<String> = r
        .alignment
        .noise
        .iter()
        .map(|n| format!("{} {:.3} {}", n.channel, n.sigma_display, n.unit))
        .collect();
    let _ = write!(o, "<h2>Data and method</h2><p>Channels {}; {} values over {:.1}-{:.1} s, {} held out in {} alternating blocks. Noise levels estimated from the data: {}. {} simulations in {:.1} s on {} threads.</p>",
        escape(&r.data.channels.join(", ")), r.data.samples, r.data.start_s, r.data.end_s, r.data.heldout_samples, r.data.blocks, escape(&noise.join(", ")), r.runtime.simulations, r.runtime.wall_s, r.runtime.threads);
    if !r.notes.is_empty() {
        let _ = write!(o, "<ul>");
        for n in &r.notes {
            let _ = write!(o, "<li>{}</li>", escape(n));
        }
        let _ = write!(o, "</ul>");
    }
    let _ = writeln!(o, "<p>Method: docs/diagnose.md.</p></body></html>");
    o
}
