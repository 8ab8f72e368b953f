//! The words of a YAML error: serde's problem sentence without Rust type names or
//! serde_yaml's own location decorations, the hint for the fix ("did you mean `length_m`?",
//! "use spaces, not tabs"), and the excerpt of the file with a caret under the offending
//! text.

use crate::yaml::locate::{key_below, key_occurrences, line_key, significant_lines};
use crate::yaml::{digits, Diagnostic};

/// serde's problem sentence in a researcher's words: Rust type names (`f64`, `usize`,
/// `struct ModelConfig`, `internally tagged enum ...`) become what to write, and a number
/// too large for a `f64` (which YAML then reads as text) is called that.
pub fn plain_problem(problem: &str) -> String {
    let problem = clean_message(problem);
    if let Some(rest) = problem.strip_prefix("invalid type: string \"") {
        if let Some((text, _)) = rest.split_once('"') {
            if text.parse::<f64>().is_ok_and(f64::is_infinite) {
                return format!(
                    "`{text}` is too large for a number (the largest is about 1.8e308); write the value in the field's unit, e.g. `4.0`"
                );
            }
        }
    }
    let Some((head, expected)) = problem.rsplit_once(", expected ") else {
        return plain_types(&problem);
    };
    format!(
        "{}, expected {}",
        plain_types(head),
        plain_expected(expected)
    )
}

/// What serde's "expected X" means, in plain words.
pub(super) fn plain_expected(expected: &str) -> String {
    let e = expected.trim();
    let unsigned = e.len() > 1 && e.starts_with('u') && e[1..].chars().all(|c| c.is_ascii_digit());
    let signed = e.len() > 1 && e.starts_with('i') && e[1..].chars().all(|c| c.is_ascii_digit());
    if e == "f64" || e == "f32" {
        "a number".into()
    } else if unsigned || e == "usize" {
        "a whole number, 0 or more".into()
    } else if signed || e == "isize" {
        "a whole number".into()
    } else if e.starts_with("struct ") || e.starts_with("map") {
        "a section of `key: value` lines".into()
    } else if e.starts_with("internally tagged enum") || e.starts_with("enum ") {
        "a section with a `kind:` line".into()
    } else if e.starts_with("a sequence") || e == "sequence" {
        "a list".into()
    } else if e == "a boolean" || e == "bool" {
        "`true` or `false`".into()
    } else {
        plain_types(e)
    }
}

/// Replaces Rust type names inside a sentence.
pub(super) fn plain_types(s: &str) -> String {
    let mut out = s.to_string();
    for (rust, plain) in [
        ("integer `", "whole number `"),
        ("floating point `", "number `"),
        ("invalid type: map", "invalid type: a section"),
        ("invalid type: sequence", "invalid type: a list"),
        ("invalid type: unit value", "invalid type: an empty value"),
    ] {
        out = out.replace(rust, plain);
    }
    out
}

/// Removes serde_yaml's own " at line L column C" and "path: " decorations, since the
/// diagnostic shows both in its own format.
pub(super) fn clean_message(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(pos) = rest.find(" at ") {
        out.push_str(&rest[..pos]);
        let after = &rest[pos + 4..];
        if let Some(skip) = location_phrase_len(after) {
            rest = &after[skip..];
        } else {
            out.push_str(" at ");
            rest = after;
        }
    }
    out.push_str(rest);
    // serde_yaml prefixes its own path as "a.b: message" (the path never contains a space).
    if let Some(colon) = out.find(": ") {
        let prefix = &out[..colon];
        let looks_like_path = !prefix.is_empty()
            && !prefix.contains(char::is_whitespace)
            && !prefix.contains('`')
            && !prefix.starts_with("invalid");
        if looks_like_path {
            return out[colon + 2..].to_string();
        }
    }
    out
}

/// Length of a "line N column M" or "position N" phrase at the start of `s`.
pub(super) fn location_phrase_len(s: &str) -> Option<usize> {
    fn number(s: &str) -> usize {
        s.bytes().take_while(u8::is_ascii_digit).count()
    }
    if let Some(r) = s.strip_prefix("line ") {
        let n = number(r);
        let r2 = r[n..].strip_prefix(" column ")?;
        let m = number(r2);
        (n > 0 && m > 0).then_some(5 + n + 8 + m)
    } else if let Some(r) = s.strip_prefix("position ") {
        let n = number(r);
        (n > 0).then_some(9 + n)
    } else {
        None
    }
}

/// Builds the diagnostic for a serde or YAML syntax error, with the fix hint.
pub(super) fn diagnose(
    text: &str,
    source_name: &str,
    mut line: Option<usize>,
    mut column: Option<usize>,
    field_path: Option<String>,
    mut problem: String,
) -> Diagnostic {
    let mut field_path = field_path;
    let mut hint = None;
    let quoted = backticked(&problem);
    let mut caret_len = None;
    if significant_lines(text).is_empty() {
        hint = Some(
            "the file is empty or only has comments; see the files under scenarios/ for a complete example"
                .into(),
        );
    } else if problem.starts_with("unknown field") || problem.starts_with("unknown variant") {
        let what = if problem.starts_with("unknown field") {
            "field"
        } else {
            "variant"
        };
        if let Some((unknown, valid)) = quoted.split_first() {
            caret_len = Some(unknown.chars().count());
            hint = Some(unknown_name_hint(what, unknown, valid));
            // Inside an internally tagged section (`controller: {kind: ...}`) serde reads
            // the mapping as a whole and reports the section's start without the unknown
            // key in the path; point at the key itself.
            let parent = field_path.clone().unwrap_or_default();
            let names_key = parent.rsplit('.').next() == Some(unknown.as_str());
            if what == "field" && !names_key {
                if let Some((l, c)) = key_below(text, &parent, unknown) {
                    line = Some(l);
                    column = Some(c);
                    field_path = Some(if parent.is_empty() {
                        unknown.clone()
                    } else {
                        format!("{parent}.{unknown}")
                    });
                }
            }
        }
    } else if let Some(rest) = problem.strip_prefix("missing field ") {
        let missing = rest.trim_matches('`');
        let parent = field_path.clone();
        field_path = Some(match &parent {
            Some(p) => format!("{p}.{missing}"),
            None => missing.to_string(),
        });
        hint = Some(match parent {
            Some(p) => format!("add `{missing}: <value>` under `{p}`"),
            None => format!("add `{missing}: <value>` at the top level of the file"),
        });
    } else if problem.contains("is too large for a number") {
        hint =
            Some("the value is out of range for a number; check for a typo in the exponent".into());
    } else if problem.starts_with("invalid type") || problem.starts_with("invalid value") {
        if let Some(expected) = problem.rsplit_once("expected ").map(|(_, e)| e) {
            let mut h = expected_hint(expected);
            if line.is_some_and(|l| continues_deeper(text, l)) {
                h.push_str(
                    "; the next line is indented deeper than this key, so YAML read it as part of this value: align sibling keys",
                );
            }
            hint = Some(h);
        }
    } else if problem.starts_with("invalid length") {
        if let Some(expected) = problem.rsplit_once("expected ").map(|(_, e)| e) {
            hint = Some(format!("the list must have {expected}"));
        }
    } else if problem.contains("duplicate") {
        hint = Some("each key may appear only once in a mapping; remove or rename one".into());
        // serde points at the start of the mapping; point at the second occurrence instead.
        if let Some(key) = quoted.first() {
            let parent = field_path.clone().unwrap_or_default();
            if let Some(&(l, c)) = key_occurrences(text, &parent, key).get(1) {
                line = Some(l);
                column = Some(c);
                caret_len = Some(key.chars().count());
                field_path = Some(if parent.is_empty() {
                    key.clone()
                } else {
                    format!("{parent}.{key}")
                });
            }
        }
    } else if let Some((l, c, open)) = line
        .filter(|_| problem.contains("while parsing a flow"))
        .and_then(|l| unclosed_bracket(text, l))
    {
        // serde_yaml notices a missing `]` or `}` only where the next key starts; point at
        // the bracket that was left open instead.
        let (what, close) = if open == '[' {
            ("list", ']')
        } else {
            ("mapping", '}')
        };
        problem = format!("the {what} opened by `{open}` on line {l} is never closed");
        hint = Some(format!(
            "`{open}` on line {l} is never closed: end the {what} with `{close}` on that line, or write one `- item` per line"
        ));
        line = Some(l);
        column = Some(c);
        caret_len = Some(1);
    } else if line.is_some() {
        hint = Some(syntax_hint(text, line, &problem));
    }
    let excerpt = match (line, column) {
        (Some(l), Some(c)) => {
            let len = caret_len.unwrap_or_else(|| token_len(text, l, c));
            render_excerpt(text, l, c, len)
        }
        _ => String::new(),
    };
    Diagnostic {
        source_name: source_name.to_string(),
        line,
        column,
        field_path,
        problem,
        hint,
        excerpt,
    }
}

/// The last `[` or `{` at or before `line` (1-based) that its own line does not close:
/// its line, column and the bracket.
pub(super) fn unclosed_bracket(text: &str, line: usize) -> Option<(usize, usize, char)> {
    let lines: Vec<&str> = text.lines().collect();
    for l in (1..=line.min(lines.len())).rev() {
        let content = lines[l - 1].split(" #").next().unwrap_or("");
        let mut open: Vec<(usize, char)> = Vec::new();
        for (c, ch) in content.chars().enumerate() {
            match ch {
                '[' | '{' => open.push((c + 1, ch)),
                ']' | '}' => {
                    open.pop();
                }
                _ => {}
            }
        }
        if let Some(&(c, ch)) = open.first() {
            return Some((l, c, ch));
        }
    }
    None
}

/// Whether the significant line after `line` is indented deeper than `line` although
/// `line` already holds a `key: value` pair (a mis-indented sibling key).
pub(super) fn continues_deeper(text: &str, line: usize) -> bool {
    let lines = significant_lines(text);
    let Some(pos) = lines.iter().position(|l| l.number == line) else {
        return false;
    };
    let cur = &lines[pos];
    let has_inline_value = line_key(cur.content).is_some()
        && cur
            .content
            .split_once(": ")
            .is_some_and(|(_, v)| !v.trim().is_empty() && !v.trim_start().starts_with('#'));
    has_inline_value && lines.get(pos + 1).is_some_and(|n| n.indent > cur.indent)
}

/// The words between backticks in a serde message, in order.
pub(super) fn backticked(message: &str) -> Vec<String> {
    message
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

pub(super) fn unknown_name_hint(what: &str, unknown: &str, valid: &[String]) -> String {
    if valid.is_empty() {
        return format!("remove `{unknown}`: no {what}s are accepted here");
    }
    let closest = valid
        .iter()
        .map(|v| (edit_distance(&unknown.to_lowercase(), &v.to_lowercase()), v))
        .min_by_key(|(d, _)| *d);
    match closest {
        // A suggestion is only useful when it is a plausible typo, not any name at all.
        Some((d, best)) if d <= (best.chars().count() / 3).max(2) => {
            format!("did you mean `{best}`?")
        }
        _ => {
            let list: Vec<String> = valid.iter().map(|v| format!("`{v}`")).collect();
            format!("valid {what}s here: {}", list.join(", "))
        }
    }
}

/// Levenshtein distance over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// A fix hint for "invalid type: ..., expected X" (X already in plain words, see
/// [`plain_problem`]).
pub(super) fn expected_hint(expected: &str) -> String {
    let e = expected.trim();
    let example = if e == "a number" {
        Some("a plain number such as `0.02` or `2.0e-3`, without units or quotes")
    } else if e.starts_with("a whole number, 0") {
        Some("a whole number such as `3`, not negative")
    } else if e.starts_with("a whole number") {
        Some("a whole number such as `3`")
    } else if e.contains("`true` or `false`") {
        Some("`true` or `false`")
    } else if e.contains("string") {
        Some("text; quote it if it contains `:` or `#`")
    } else if e.starts_with("a list") || e.contains("tuple") || e.contains("array") {
        Some("a list: `[a, b]` or one `- item` per line")
    } else if e.starts_with("a section with a `kind:`") {
        Some("a mapping indented under this field whose `kind:` line names the variant")
    } else if e.starts_with("a section") {
        Some("a mapping: `key: value` lines indented under this field")
    } else {
        None
    };
    match example {
        Some(ex) => format!("expected {e}: write {ex}"),
        None => format!("expected {e}"),
    }
}

/// A fix hint for a YAML syntax error.
pub(super) fn syntax_hint(text: &str, line: Option<usize>, problem: &str) -> String {
    let has_tab = line
        .and_then(|l| text.lines().nth(l.saturating_sub(1)))
        .is_some_and(|l| l.starts_with('\t') || l.contains("\t"));
    if has_tab || problem.contains("cannot start any token") && text.contains('\t') {
        "YAML does not allow tabs for indentation: indent with spaces".into()
    } else if problem.contains("mapping values are not allowed") {
        "check the indentation and the `key: value` form; quote values that contain `: `".into()
    } else if problem.contains("did not find expected") {
        "check that brackets and quotes are closed and that sibling keys share one indentation"
            .into()
    } else {
        "check the YAML syntax near this line (indentation with spaces, `key: value`, closed quotes)"
            .into()
    }
}

/// Length of the token starting at a 1-based line and column, for the caret.
pub(super) fn token_len(text: &str, line: usize, column: usize) -> usize {
    let Some(src) = text.lines().nth(line.saturating_sub(1)) else {
        return 1;
    };
    let rest: String = src.chars().skip(column.saturating_sub(1)).collect();
    let mut len = 0;
    let chars: Vec<char> = rest.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        let ends_key = c == ':' && chars.get(i + 1).is_none_or(|n| n.is_whitespace());
        if c.is_whitespace() || matches!(c, ',' | ']' | '}' | '#') || ends_key {
            break;
        }
        len += 1;
    }
    len.max(1)
}

/// The offending line with its predecessor and a caret line, with a line-number gutter.
pub(super) fn render_excerpt(text: &str, line: usize, column: usize, caret_len: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if line == 0 || line > lines.len() {
        return String::new();
    }
    let width = digits(line);
    let mut out = format!("{:width$} |\n", "");
    let first = line.saturating_sub(1).max(1);
    for l in first..=line {
        if let Some(src) = lines.get(l - 1) {
            out.push_str(&format!("{l:>width$} | {}\n", src.replace('\t', " ")));
        }
    }
    out.push_str(&format!(
        "{:width$} | {}{}\n",
        "",
        " ".repeat(column.saturating_sub(1)),
        "^".repeat(caret_len.max(1))
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("lenght_m", "length_m"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("speed_mps", "speed_mps"), 0);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn clean_message_strips_yaml_decorations() {
        assert_eq!(
            clean_message("model.fin: unknown field `x`, expected `y` at line 4 column 5"),
            "unknown field `x`, expected `y`"
        );
        assert_eq!(
            clean_message("mapping values are not allowed in this context at line 3 column 8"),
            "mapping values are not allowed in this context"
        );
        assert_eq!(clean_message("look at me"), "look at me");
    }
}
