//! Loading YAML scenario and configuration files with errors a researcher can act on.
//!
//! Every `ipmc` verb reads its scenario, map or vehicle description through this module, so
//! all of them report mistakes the same way: the file, the 1-based line and column, the
//! dotted field path (`model.fin.length_m`), the problem and a hint on how to fix it, followed
//! by a short excerpt of the file with a caret under the offending text, like a compiler:
//!
//! ```text
//! scenarios/vehicle.yaml:4:5: `model.fin.lenght_m`: unknown field `lenght_m`, expected one of `length_m`, `width_m`
//!    |
//!  3 |   fin:
//!  4 |     lenght_m: 0.02
//!    |     ^^^^^^^^
//!    = hint: did you mean `length_m`?
//! ```
//!
//! Parsing uses `serde_yaml` for the line and column and `serde_path_to_error` for the field
//! path. Checks done after parsing (a fin length must be positive, a frequency below the
//! Nyquist limit, ...) call [`field_error`] or [`YamlFile::field_error`], which finds the
//! field's line by walking the dotted path through the indentation of the YAML text, so those
//! errors name `file:line` too.

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// A problem with a YAML configuration file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read (missing, a directory, no permission, not UTF-8).
    #[error(
        "cannot read `{}`: {reason}\n   = hint: the path is resolved against the current directory `{}`; check the spelling or pass an absolute path",
        path.display(),
        cwd.display()
    )]
    Read {
        /// The path as given by the user.
        path: PathBuf,
        /// The working directory the path was resolved against.
        cwd: PathBuf,
        /// The operating system's description of the failure.
        reason: String,
    },
    /// The file was found and read, but it is not UTF-8 text (a binary file, or text saved
    /// in another encoding).
    #[error(
        "`{}` is not a text file ipmc can read: {reason}\n   = hint: save it as UTF-8 text (a YAML file is plain text; check that you passed the scenario and not a CSV, MCAP or SVG output)",
        path.display()
    )]
    NotText {
        /// The path as given by the user.
        path: PathBuf,
        /// Where the first invalid byte is.
        reason: String,
    },
    /// The text is not valid YAML or does not match the expected structure.
    #[error("{0}")]
    Parse(Box<Diagnostic>),
    /// The file parsed, but a value failed a check done afterwards (physical validation).
    #[error("{0}")]
    Field(Box<Diagnostic>),
}

impl ConfigError {
    /// The located diagnostic, when the error points into the file's text.
    pub fn diagnostic(&self) -> Option<&Diagnostic> {
        match self {
            ConfigError::Read { .. } | ConfigError::NotText { .. } => None,
            ConfigError::Parse(d) | ConfigError::Field(d) => Some(d),
        }
    }

    /// The 1-based line of the problem, when known.
    pub fn line(&self) -> Option<usize> {
        self.diagnostic().and_then(|d| d.line)
    }

    /// The 1-based column of the problem, when known.
    pub fn column(&self) -> Option<usize> {
        self.diagnostic().and_then(|d| d.column)
    }

    /// The dotted field path (`model.fin.length_m`), when known.
    pub fn field_path(&self) -> Option<&str> {
        self.diagnostic().and_then(|d| d.field_path.as_deref())
    }

    /// The fix hint, when there is one.
    pub fn hint(&self) -> Option<&str> {
        match self {
            ConfigError::Read { .. } | ConfigError::NotText { .. } => None,
            ConfigError::Parse(d) | ConfigError::Field(d) => d.hint.as_deref(),
        }
    }

    /// Replaces the fix hint, for callers that know better than the generic one
    /// (`"the fin of Table 3.1 is 0.02 m long"`).
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        if let ConfigError::Parse(d) | ConfigError::Field(d) = &mut self {
            d.hint = Some(hint.into());
        }
        self
    }
}

/// A problem located in a YAML text, rendered like a compiler message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file name (or a label such as `<embedded default>`) shown to the user.
    pub source_name: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Dotted field path (`model.fin.length_m`, `obstacles[2].radius_m`), when known.
    pub field_path: Option<String>,
    /// What is wrong, in serde's or the validator's words.
    pub problem: String,
    /// How to fix it.
    pub hint: Option<String>,
    /// Rendered source lines with a caret under the offending text (empty when unlocated).
    pub excerpt: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source_name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field_path {
            write!(f, "`{field}`: ")?;
        }
        write!(f, "{}", self.problem)?;
        if !self.excerpt.is_empty() {
            write!(f, "\n{}", self.excerpt.trim_end_matches('\n'))?;
        }
        if let Some(hint) = &self.hint {
            let pad = self.gutter_width();
            write!(f, "\n{:pad$} = hint: {hint}", "")?;
        }
        Ok(())
    }
}

impl Diagnostic {
    fn gutter_width(&self) -> usize {
        self.line.map_or(1, digits)
    }
}

fn digits(n: usize) -> usize {
    n.to_string().len()
}

/// A parsed YAML file that keeps its text, so that checks done after parsing can point at
/// the line of a field.
#[derive(Debug, Clone)]
pub struct YamlFile<T> {
    /// The parsed value.
    pub value: T,
    /// The path the file was read from.
    pub path: PathBuf,
    /// The full text of the file.
    pub text: String,
}

impl<T> YamlFile<T> {
    /// An error about `field_path` (dotted, e.g. `model.fin.length_m`) located in this file.
    pub fn field_error(&self, field_path: &str, message: &str) -> ConfigError {
        field_error(&self.path, &self.text, field_path, message)
    }
}

/// Reads and parses a YAML file into `T`.
///
/// Errors name the file, line, column, field path, problem and a fix hint; a missing file
/// names the path and the current directory.
pub fn load_yaml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    load_yaml_file(path).map(|f| f.value)
}

/// Reads and parses a YAML file into `T`, keeping the text for later [`YamlFile::field_error`].
pub fn load_yaml_file<T: DeserializeOwned>(path: &Path) -> Result<YamlFile<T>, ConfigError> {
    let text = read_text(path)?;
    let value = parse_yaml(&text, &path.display().to_string())?;
    Ok(YamlFile {
        value,
        path: path.to_path_buf(),
        text,
    })
}

/// Reads a file to a string, with the path and the current directory in the error.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    if let Ok(bytes) = std::fs::read(path) {
        return String::from_utf8(bytes).map_err(|e| ConfigError::NotText {
            path: path.to_path_buf(),
            reason: not_utf8_reason(e.as_bytes(), e.utf8_error().valid_up_to()),
        });
    }
    std::fs::read_to_string(path).map_err(|e| {
        let reason = if path.is_dir() {
            "it is a directory, not a file".to_string()
        } else {
            e.to_string()
        };
        ConfigError::Read {
            path: path.to_path_buf(),
            cwd: std::env::current_dir().unwrap_or_else(|_| PathBuf::from("?")),
            reason,
        }
    })
}

/// Where the first byte that is not UTF-8 sits, as "byte 0x.. on line L".
pub fn not_utf8_reason(bytes: &[u8], valid_up_to: usize) -> String {
    let line = bytes[..valid_up_to].iter().filter(|&&b| b == b'\n').count() + 1;
    format!(
        "byte 0x{:02x} on line {line} is not UTF-8",
        bytes.get(valid_up_to).copied().unwrap_or(0)
    )
}

/// Whether a YAML text has nothing but blank lines, comments and document markers.
pub fn is_blank(text: &str) -> bool {
    significant_lines(text).is_empty()
}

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
fn plain_expected(expected: &str) -> String {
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
fn plain_types(s: &str) -> String {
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

/// Parses YAML text into `T`; `source_name` is the file name (or a label) used in errors.
pub fn parse_yaml<T: DeserializeOwned>(text: &str, source_name: &str) -> Result<T, ConfigError> {
    let deserializer = serde_yaml::Deserializer::from_str(text);
    serde_path_to_error::deserialize(deserializer)
        .map_err(|err| {
            let path = err.path().to_string();
            let inner = err.inner();
            let (line, column) = match inner.location() {
                Some(loc) => (Some(loc.line()), Some(loc.column())),
                None => (None, None),
            };
            let raw = inner.to_string();
            let problem = plain_problem(&raw);
            let field_path = (path != "." && !path.is_empty()).then_some(path);
            Box::new(diagnose(
                text,
                source_name,
                line,
                column,
                field_path,
                problem,
            ))
        })
        .map_err(ConfigError::Parse)
}

/// An error for a check done after parsing, located at the line of `field_path` in `text`.
///
/// `field_path` is dotted with `[i]` for list items (`model.fin.length_m`,
/// `obstacles[2].radius_m`). When the field is absent from the text (its default was used)
/// the error points at the deepest enclosing field that is present.
pub fn field_error(path: &Path, text: &str, field_path: &str, message: &str) -> ConfigError {
    let (line, column) = match locate_field(text, field_path) {
        Some((l, c)) => (Some(l), Some(c)),
        None => (None, None),
    };
    let excerpt = match (line, column) {
        (Some(l), Some(c)) => render_excerpt(text, l, c, token_len(text, l, c)),
        _ => String::new(),
    };
    ConfigError::Field(Box::new(Diagnostic {
        source_name: path.display().to_string(),
        line,
        column,
        field_path: Some(field_path.to_string()),
        problem: message.to_string(),
        hint: None,
        excerpt,
    }))
}

/// Removes serde_yaml's own " at line L column C" and "path: " decorations, since the
/// diagnostic shows both in its own format.
fn clean_message(message: &str) -> String {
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
fn location_phrase_len(s: &str) -> Option<usize> {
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
fn diagnose(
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
fn unclosed_bracket(text: &str, line: usize) -> Option<(usize, usize, char)> {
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
fn continues_deeper(text: &str, line: usize) -> bool {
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
fn backticked(message: &str) -> Vec<String> {
    message
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

fn unknown_name_hint(what: &str, unknown: &str, valid: &[String]) -> String {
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
fn expected_hint(expected: &str) -> String {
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
fn syntax_hint(text: &str, line: Option<usize>, problem: &str) -> String {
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
fn token_len(text: &str, line: usize, column: usize) -> usize {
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
fn render_excerpt(text: &str, line: usize, column: usize, caret_len: usize) -> String {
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

/// One step of a dotted field path.
#[derive(Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

fn split_path(field_path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for part in field_path.split('.').filter(|p| !p.is_empty()) {
        let mut rest = part;
        if let Some(open) = rest.find('[') {
            if open > 0 {
                out.push(Segment::Key(rest[..open].to_string()));
            }
            rest = &rest[open..];
            while let Some(inner) = rest.strip_prefix('[') {
                let Some(close) = inner.find(']') else { break };
                if let Ok(i) = inner[..close].parse() {
                    out.push(Segment::Index(i));
                }
                rest = &inner[close + 1..];
            }
        } else {
            out.push(Segment::Key(rest.to_string()));
        }
    }
    out
}

/// A significant (non-blank, non-comment) line of YAML, possibly a virtual one made from
/// the text after a `- ` list marker.
#[derive(Debug, Clone)]
struct SrcLine<'a> {
    /// 1-based line number.
    number: usize,
    /// 0-based column of `content`.
    indent: usize,
    content: &'a str,
}

fn significant_lines(text: &str) -> Vec<SrcLine<'_>> {
    text.lines()
        .enumerate()
        .filter_map(|(i, raw)| {
            let trimmed = raw.trim_start_matches(' ');
            if trimmed.trim().is_empty() || trimmed.starts_with('#') || trimmed.starts_with("---") {
                return None;
            }
            Some(SrcLine {
                number: i + 1,
                indent: raw.len() - trimmed.len(),
                content: trimmed,
            })
        })
        .collect()
}

/// The key of a `key: value` or `key:` line, without quotes.
fn line_key(content: &str) -> Option<&str> {
    let colon = content
        .char_indices()
        .find(|&(i, c)| {
            c == ':'
                && content[i + 1..]
                    .chars()
                    .next()
                    .is_none_or(char::is_whitespace)
        })
        .map(|(i, _)| i)?;
    Some(
        content[..colon]
            .trim()
            .trim_matches(|c| c == '"' || c == '\''),
    )
}

/// Splits a `- item` line into the text of the item as a virtual line.
fn strip_dash<'a>(line: &SrcLine<'a>) -> Option<SrcLine<'a>> {
    let rest = line.content.strip_prefix('-')?;
    if !(rest.is_empty() || rest.starts_with(' ')) {
        return None;
    }
    let item = rest.trim_start_matches(' ');
    Some(SrcLine {
        number: line.number,
        indent: line.indent + (line.content.len() - item.len()),
        content: item,
    })
}

/// Finds the 1-based (line, column) of a dotted field path by walking the indentation.
/// Returns the deepest enclosing field found when the full path is not in the text.
pub fn locate_field(text: &str, field_path: &str) -> Option<(usize, usize)> {
    walk(text, field_path).found
}

/// Where a walk down a field path ended.
struct Walk<'a> {
    /// Position of the deepest segment found.
    found: Option<(usize, usize)>,
    /// Whether every segment was found.
    complete: bool,
    /// The lines of the value of the last segment found.
    block: Vec<SrcLine<'a>>,
}

/// Positions of every `key:` directly inside the mapping at `parent_path` (empty: the top
/// level), in text order; more than one means the key is duplicated.
fn key_occurrences(text: &str, parent_path: &str, key: &str) -> Vec<(usize, usize)> {
    let w = walk(text, parent_path);
    if !w.complete {
        return Vec::new();
    }
    let Some(top) = w.block.iter().map(|l| l.indent).min() else {
        return Vec::new();
    };
    w.block
        .iter()
        .filter(|l| l.indent == top && line_key(l.content) == Some(key))
        .map(|l| (l.number, l.indent + 1))
        .collect()
}

/// The first `key:` anywhere inside the value of `parent_path` (empty: the whole file),
/// as 1-based (line, column).
fn key_below(text: &str, parent_path: &str, key: &str) -> Option<(usize, usize)> {
    let w = walk(text, parent_path);
    if !w.complete {
        return None;
    }
    w.block.iter().find_map(|l| {
        let item = strip_dash(l).unwrap_or_else(|| l.clone());
        (line_key(item.content) == Some(key)).then_some((item.number, item.indent + 1))
    })
}

fn walk<'a>(text: &'a str, field_path: &str) -> Walk<'a> {
    let mut block: Vec<SrcLine<'a>> = significant_lines(text);
    let mut found: Option<(usize, usize)> = None;
    let segments = split_path(field_path);
    let total = segments.len();
    let mut done = 0;
    for segment in segments {
        let Some(top) = block.iter().map(|l| l.indent).min() else {
            break;
        };
        match segment {
            Segment::Key(key) => {
                let Some(pos) = block
                    .iter()
                    .position(|l| l.indent == top && line_key(l.content) == Some(key.as_str()))
                else {
                    break;
                };
                let key_line = &block[pos];
                found = Some((key_line.number, key_line.indent + 1));
                let key_indent = key_line.indent;
                // A list under a key may sit at the key's own indentation.
                let child: Vec<SrcLine<'a>> = block[pos + 1..]
                    .iter()
                    .take_while(|l| {
                        l.indent > key_indent || (l.indent == key_indent && strip_dash(l).is_some())
                    })
                    .cloned()
                    .collect();
                block = child;
            }
            Segment::Index(index) => {
                let items: Vec<usize> = block
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| l.indent == top && strip_dash(l).is_some())
                    .map(|(i, _)| i)
                    .collect();
                let Some(&start) = items.get(index) else {
                    break;
                };
                let dash = block[start].clone();
                found = Some((dash.number, dash.indent + 1));
                let mut child = Vec::new();
                if let Some(item) = strip_dash(&dash) {
                    if !item.content.is_empty() {
                        child.push(item);
                    }
                }
                child.extend(
                    block[start + 1..]
                        .iter()
                        .take_while(|l| l.indent > dash.indent)
                        .cloned(),
                );
                block = child;
            }
        }
        done += 1;
    }
    Walk {
        found,
        complete: done == total,
        block,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Fin {
        length_m: f64,
        width_m: f64,
        #[serde(default)]
        segments: u32,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Model {
        fin: Fin,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Obstacle {
        x_m: f64,
        radius_m: f64,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields, rename_all = "snake_case")]
    enum Mode {
        Cantilever,
        Vehicle,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Scenario {
        model: Model,
        #[serde(default)]
        obstacles: Vec<Obstacle>,
        #[serde(default = "default_mode")]
        mode: Mode,
    }

    fn default_mode() -> Mode {
        Mode::Vehicle
    }

    const GOOD: &str = "\
# A vehicle with the fin of Table 3.1.
model:
  fin:
    length_m: 0.02
    width_m: 0.005
obstacles:
  - x_m: 1.0
    radius_m: 0.1
  - x_m: 2.0
    radius_m: 0.2
";

    #[test]
    fn parses_valid_text() {
        let s: Scenario = parse_yaml(GOOD, "good.yaml").unwrap();
        assert_eq!(s.model.fin.length_m, 0.02);
        assert_eq!(s.obstacles.len(), 2);
        assert_eq!(s.obstacles[1].radius_m, 0.2);
        assert_eq!(s.mode, Mode::Vehicle);
    }

    #[test]
    fn unknown_field_inside_a_tagged_section_points_at_the_key() {
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Doc {
            controller: Tagged,
        }
        #[derive(Debug, serde::Deserialize)]
        #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
        #[allow(dead_code)]
        enum Tagged {
            Pi { speed_gain_v_per_mps: f64 },
        }
        let text = "controller:\n  kind: pi\n  speed_gain: 3\n";
        let err = parse_yaml::<Doc>(text, "c.yaml").unwrap_err();
        let d = err.diagnostic().expect("diagnostic");
        assert_eq!((d.line, d.column), (Some(3), Some(3)), "{err}");
        assert_eq!(d.field_path.as_deref(), Some("controller.speed_gain"));
        assert!(err.to_string().contains("speed_gain_v_per_mps"), "{err}");
    }

    #[test]
    fn unknown_field_names_line_path_and_suggestion() {
        let text = GOOD.replace("    length_m", "    lenght_m");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert!(matches!(err, ConfigError::Parse(_)));
        assert_eq!(err.line(), Some(4));
        assert_eq!(err.column(), Some(5));
        assert_eq!(err.field_path(), Some("model.fin.lenght_m"));
        assert_eq!(err.hint(), Some("did you mean `length_m`?"));
        let shown = err.to_string();
        assert!(shown.starts_with("v.yaml:4:5: `model.fin.lenght_m`: unknown field `lenght_m`"));
        assert!(shown.contains("expected one of `length_m`, `width_m`, `segments`"));
        assert!(shown.contains("\n4 |     lenght_m: 0.02\n"), "{shown}");
        assert!(shown.contains("\n  |     ^^^^^^^^\n"), "{shown}");
        // serde_yaml's own "at line 4 column 5" is not repeated.
        assert!(!shown.contains("at line"), "{shown}");
    }

    #[test]
    fn unrelated_unknown_field_lists_the_valid_ones() {
        let text = GOOD.replace("    width_m: 0.005", "    colour: red");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(
            err.hint(),
            Some("valid fields here: `length_m`, `width_m`, `segments`")
        );
    }

    #[test]
    fn type_error_names_expected_type() {
        let text = GOOD.replace("0.005", "5mm");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.line(), Some(5));
        assert_eq!(err.field_path(), Some("model.fin.width_m"));
        let hint = err.hint().unwrap();
        assert!(
            hint.starts_with("expected a number: write a plain number"),
            "{hint}"
        );
        let shown = err.to_string();
        assert!(
            shown.contains("invalid type: string \"5mm\", expected a number"),
            "{shown}"
        );
        assert!(shown.contains("|              ^^^"), "{shown}");
    }

    #[test]
    fn error_inside_a_list_names_the_index() {
        let text = GOOD.replace("radius_m: 0.2", "radius_m: [1, 2]");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.field_path(), Some("obstacles[1].radius_m"));
        assert_eq!(err.line(), Some(10));
    }

    #[test]
    fn missing_field_says_where_to_add_it() {
        let text = GOOD.replace("    width_m: 0.005\n", "");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.field_path(), Some("model.fin.width_m"));
        assert_eq!(err.hint(), Some("add `width_m: <value>` under `model.fin`"));
        assert!(err.line().is_some());
    }

    #[test]
    fn unknown_variant_suggests_closest() {
        let text = format!("{GOOD}mode: cantilevr\n");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.field_path(), Some("mode"));
        assert_eq!(err.hint(), Some("did you mean `cantilever`?"));
        assert_eq!(err.line(), Some(11));
    }

    #[test]
    fn syntax_error_with_tab_says_use_spaces() {
        let text = "model:\n\tfin:\n    length_m: 1\n";
        let err = parse_yaml::<Scenario>(text, "t.yaml").unwrap_err();
        assert_eq!(err.line(), Some(2));
        assert!(err.hint().unwrap().contains("tabs"), "{err}");
    }

    #[test]
    fn duplicate_key_points_at_second_occurrence() {
        let text = GOOD.replace(
            "    width_m: 0.005\n",
            "    width_m: 0.005\n    width_m: 0.006\n",
        );
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.line(), Some(6), "{err}");
        assert_eq!(err.column(), Some(5));
        assert_eq!(err.field_path(), Some("model.fin.width_m"));
    }

    #[test]
    fn misindented_sibling_is_explained() {
        let text = GOOD.replace("    width_m", "      width_m");
        let err = parse_yaml::<Scenario>(&text, "v.yaml").unwrap_err();
        assert_eq!(err.line(), Some(4), "{err}");
        assert!(err.hint().unwrap().contains("align sibling keys"), "{err}");
    }

    #[test]
    fn empty_file_is_explained() {
        let err = parse_yaml::<Scenario>("", "e.yaml").unwrap_err();
        assert!(err.hint().unwrap().contains("empty"), "{err}");
        assert!(err.to_string().starts_with("e.yaml:"), "{err}");
        let only_comments = parse_yaml::<Scenario>("# nothing yet\n", "c.yaml").unwrap_err();
        assert!(
            only_comments.hint().unwrap().contains("empty"),
            "{only_comments}"
        );
    }

    #[test]
    fn missing_file_names_path_and_cwd() {
        let err = load_yaml::<Scenario>(Path::new("no/such/scenario.yaml")).unwrap_err();
        let shown = err.to_string();
        assert!(
            shown.contains("cannot read `no/such/scenario.yaml`"),
            "{shown}"
        );
        let cwd = std::env::current_dir().unwrap();
        assert!(shown.contains(&cwd.display().to_string()), "{shown}");
    }

    #[test]
    fn load_yaml_file_keeps_text_for_validation() {
        let dir = std::env::temp_dir().join(format!("ipmc-yaml-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.yaml");
        std::fs::write(&path, GOOD.replace("0.02", "-0.02")).unwrap();
        let file = load_yaml_file::<Scenario>(&path).unwrap();
        assert_eq!(file.value.model.fin.length_m, -0.02);
        let err = file
            .field_error("model.fin.length_m", "must be positive, got -0.02 m")
            .with_hint("the fin of Table 3.1 is 0.02 m long");
        assert!(matches!(err, ConfigError::Field(_)));
        let shown = err.to_string();
        let expected_head = format!(
            "{}:4:5: `model.fin.length_m`: must be positive, got -0.02 m",
            path.display()
        );
        assert!(shown.starts_with(&expected_head), "{shown}");
        assert!(
            shown.ends_with("= hint: the fin of Table 3.1 is 0.02 m long"),
            "{shown}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn locate_walks_keys_and_list_items() {
        assert_eq!(locate_field(GOOD, "model"), Some((2, 1)));
        assert_eq!(locate_field(GOOD, "model.fin.width_m"), Some((5, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[0].radius_m"), Some((8, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[1].x_m"), Some((9, 5)));
        assert_eq!(locate_field(GOOD, "obstacles[1]"), Some((9, 3)));
        // Absent field: the deepest enclosing one that is present.
        assert_eq!(locate_field(GOOD, "model.fin.segments"), Some((3, 3)));
        assert_eq!(locate_field(GOOD, "nothing"), None);
        // A key of the same name at another depth is not confused with the wanted one.
        let nested = "a:\n  width_m: 1\nb:\n  c:\n    width_m: 2\n";
        assert_eq!(locate_field(nested, "b.c.width_m"), Some((5, 5)));
        assert_eq!(locate_field(nested, "b.width_m"), Some((3, 1)));
    }

    #[test]
    fn locate_handles_unindented_lists_and_nested_items() {
        let text = "map:\n  obstacles:\n  - name: rock\n    polygon:\n      - [0, 0]\n      - [1, 0]\n  - name: wall\n    radius_m: 3\n";
        assert_eq!(
            locate_field(text, "map.obstacles[1].radius_m"),
            Some((8, 5))
        );
        assert_eq!(
            locate_field(text, "map.obstacles[0].polygon[1]"),
            Some((6, 7))
        );
    }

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
