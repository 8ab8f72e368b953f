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

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use locate::significant_lines;
use message::{diagnose, render_excerpt, token_len};

mod locate;
mod message;

pub use locate::locate_field;
pub use message::{edit_distance, plain_problem};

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Accessors the tests use to check where an error points (the binary only prints it).
    impl ConfigError {
        /// The located diagnostic, when the error points into the file's text.
        fn diagnostic(&self) -> Option<&Diagnostic> {
            match self {
                ConfigError::Read { .. } | ConfigError::NotText { .. } => None,
                ConfigError::Parse(d) | ConfigError::Field(d) => Some(d),
            }
        }

        /// The 1-based line of the problem, when known.
        fn line(&self) -> Option<usize> {
            self.diagnostic().and_then(|d| d.line)
        }

        /// The 1-based column of the problem, when known.
        fn column(&self) -> Option<usize> {
            self.diagnostic().and_then(|d| d.column)
        }

        /// The dotted field path (`model.fin.length_m`), when known.
        fn field_path(&self) -> Option<&str> {
            self.diagnostic().and_then(|d| d.field_path.as_deref())
        }

        /// The fix hint, when there is one.
        fn hint(&self) -> Option<&str> {
            match self {
                ConfigError::Read { .. } | ConfigError::NotText { .. } => None,
                ConfigError::Parse(d) | ConfigError::Field(d) => d.hint.as_deref(),
            }
        }
    }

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

    pub(super) const GOOD: &str = "\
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
        struct Doc {
            controller: Tagged,
        }
        #[derive(Debug, serde::Deserialize)]
        #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
        enum Tagged {
            Pi { speed_gain_v_per_mps: f64 },
        }
        // The spelled-out key parses into the tagged section.
        let ok: Doc = parse_yaml(
            "controller:\n  kind: pi\n  speed_gain_v_per_mps: 3\n",
            "c.yaml",
        )
        .expect("valid section");
        let Tagged::Pi {
            speed_gain_v_per_mps,
        } = ok.controller;
        assert_eq!(speed_gain_v_per_mps, 3.0);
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
}
