//! The short text summary of a diagnosis on standard output, and the scenario snippet with
//! the fitted effects.

use std::fmt::Write as _;

use ipmc_diagnose::Report;
use ipmc_model::effects::EffectConfig;

/// Rounds to `digits` significant digits (for readable scenario snippets).
pub fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(p);
    (x * f).round() / f
}

/// The `effects:` snippet for the fitted effects, values to four significant digits.
pub fn yaml_snippet(effects: &[EffectConfig]) -> String {
    if effects.is_empty() {
        return String::new();
    }
    let rounded: Vec<EffectConfig> = effects
        .iter()
        .map(|e| {
            let mut c = e.clone();
            for (name, v) in e.fields() {
                c.set(name, round_sig(v, 4));
            }
            c
        })
        .collect();
    #[derive(serde::Serialize)]
    struct Snippet<'a> {
        effects: &'a [EffectConfig],
    }
    serde_yaml::to_string(&Snippet { effects: &rounded }).unwrap_or_default()
}

/// A number with four significant digits, in exponent form when small or large.
pub fn sig4(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x != 0.0 && (x.abs() < 0.01 || x.abs() >= 1e4) {
        format!("{x:.3e}")
    } else {
        format!("{}", round_sig(x, 4))
    }
}

fn fmt_params(p: &std::collections::BTreeMap<String, f64>) -> String {
    p.iter()
        .map(|(k, v)| format!("{k}={}", sig4(*v)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Cautions printed in the text summary; the rest are in the JSON report.
const MAX_NOTES: usize = 6;

/// The text summary.
pub fn text(report: &Report, data_name: &str) -> String {
    let mut o = String::new();
    let r = report;
    let _ = writeln!(o, "ipmc diagnose: {} vs {}", r.scenario, data_name);
    let _ = writeln!(
        o,
        "  data      {} ({} values over {:.1}-{:.1} s; {} held out in {} alternating blocks)",
        r.data.channels.join(", "),
        r.data.samples,
        r.data.start_s,
        r.data.end_s,
        r.data.heldout_samples,
        r.data.blocks
    );
    if !r.data.ignored.is_empty() {
        let _ = writeln!(o, "  ignored   {}", r.data.ignored.join(", "));
    }
    let noise: Vec<String> = r
        .alignment
        .noise
        .iter()
        .map(|n| format!("{} {:.3} {}", n.channel, n.sigma_display, n.unit))
        .collect();
    let _ = writeln!(
        o,
        "  aligned   clock offset {:.3} s{} (the scenario as given aligns best at {:.3} s); noise {}",
        r.alignment.offset_after_s,
        if r.alignment.period_uncertain {
            ", its drive period uncertain (see the notes)"
        } else {
            ""
        },
        r.alignment.offset_s,
        noise.join(", ")
    );
    let v = &r.verdict;
    let _ = writeln!(
        o,
        "  gap       {:.2}x the noise on the held-out blocks",
        v.gap_before
    );
    let head = match v.effect.as_str() {
        "none" | "unexplained" => v.effect.clone(),
        _ => format!("{} (confidence {:.2})", v.effects.join(" + "), v.confidence),
    };
    let _ = writeln!(o, "  verdict   {head}: {}", v.summary);
    if v.confusable {
        let _ = writeln!(
            o,
            "            confusable with {} on these data (record more channels or another input to tell them apart)",
            v.confusable_with.join(", ")
        );
    }
    if let Some(p) = &v.partial {
        let _ = writeln!(o, "            best partial candidate: {p}");
    }
    for line in &v.remaining {
        let _ = writeln!(o, "            remaining: {line}");
    }
    let _ = writeln!(o, "  held out  before -> after, per channel");
    for g in &r.heldout {
        let _ = writeln!(
            o,
            "            {:12} {:9.3} -> {:9.3} {:5} ({:+.0} %; {:.2} -> {:.2} x noise)",
            g.channel,
            g.before,
            g.after,
            g.unit,
            -g.shrink_pct,
            g.before_normalized,
            g.after_normalized
        );
    }
    let _ = writeln!(
        o,
        "  ranking   effect                stage     gap after  dBIC     p      conf  parameters"
    );
    for (k, e) in r.ranking.iter().take(8).enumerate() {
        let _ = writeln!(
            o,
            "            {:2}. {:20} {:9} {:6.2}  {:8.1} {:6.3} {:5.2}  {}{}",
            k + 1,
            e.effect,
            e.stage,
            e.heldout_gap_after,
            e.delta_bic,
            e.p_value,
            e.confidence,
            fmt_params(&e.params),
            if e.selected {
                "  <- selected"
            } else if e.confusable {
                "  <- confusable"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(o, "  where     (the scenario as given)");
    for s in r.localization.summary.iter().take(6) {
        let _ = writeln!(o, "            {s}");
    }
    let snippet = yaml_snippet(&r.fitted_effects);
    if !snippet.is_empty() {
        let _ = writeln!(o, "  add to the scenario:");
        for line in snippet.lines() {
            let _ = writeln!(o, "    {line}");
        }
    }
    // The cautions, without the pair search's evidence (one line per fitted pair, kept
    // for the JSON and HTML readers).
    let cautions: Vec<&String> = r
        .notes
        .iter()
        .filter(|n| !n.starts_with("pair ") && !n.starts_with("joint fit"))
        .collect();
    for (k, n) in cautions.iter().take(MAX_NOTES).enumerate() {
        let _ = writeln!(
            o,
            "{}{n}",
            if k == 0 {
                "  notes     "
            } else {
                "            "
            }
        );
    }
    if cautions.len() > MAX_NOTES {
        let _ = writeln!(
            o,
            "            ... {} more in the JSON report (--json)",
            cautions.len() - MAX_NOTES
        );
    }
    let _ = writeln!(
        o,
        "  cost      {} simulations in {:.1} s on {} threads",
        r.runtime.simulations, r.runtime.wall_s, r.runtime.threads
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipmc_model::effects::EffectKind;

    #[test]
    fn snippet_rounds_and_names_the_kind() {
        let mut c = EffectKind::YawDamping.default_config();
        c.set("quadratic_nms2_per_rad2", 3.954426963379432e-5);
        let s = yaml_snippet(&[c]);
        assert!(s.contains("kind: yaw_damping"), "{s}");
        // The rounded value reads back as four significant digits, whichever notation the
        // YAML writer picks for it.
        let value: f64 = s
            .lines()
            .find_map(|l| l.trim().strip_prefix("quadratic_nms2_per_rad2:"))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("no quadratic coefficient in\n{s}"));
        assert_eq!(value, 3.954e-5, "{s}");
        assert_eq!(round_sig(1234.5678, 3), 1230.0);
    }
}
