//! Scenario files: what to simulate (`model:` over an optional `preset:`), how to drive it
//! (`input:`), for how long, how to integrate and how often to record.
//!
//! Loading is two-pass so that every mistake is located: the file is first parsed into the
//! typed [`ScenarioFile`] (unknown keys and wrong types are reported with file, line, column
//! and field path by `crate::yaml`); then the `model:` mapping is laid over the preset's
//! values, so a scenario only states what differs from the seed's tables, and `--set`
//! overrides are applied to the same tree. Physical validation errors name the field and
//! its line.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use ipmc_model::solver::SolverOptions;
use ipmc_model::{InputConfig, ModelConfig, Preset};
use serde::{Deserialize, Serialize};
use serde_yaml::Value;

use crate::yaml::{field_error, parse_yaml};

pub mod ranges;

/// The embedded default scenario: the tethered vehicle of Tables 4.1-4.3 at 4 V, 2 Hz, 60 s.
pub const DEFAULT_SCENARIO: &str = include_str!("../../../scenarios/vehicle-4v.yaml");

fn default_duration_s() -> f64 {
    60.0
}
fn default_sample_rate_hz() -> f64 {
    50.0
}

/// How often samples are recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Output sample rate, Hz, independent of the integrator's step. Default 50.
    #[serde(default = "default_sample_rate_hz")]
    pub sample_rate_hz: f64,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            sample_rate_hz: default_sample_rate_hz(),
        }
    }
}

/// A scenario file as written.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A short name shown in summaries and plots.
    #[serde(default)]
    pub name: Option<String>,
    /// Free text: what the scenario reproduces (figure, table).
    #[serde(default)]
    pub description: Option<String>,
    /// The parameter set `model:` starts from: `tethered` (default), `autonomous`,
    /// `bench-strip`, `bench-strip-relaxing`, `strip-3-5`.
    #[serde(default)]
    pub preset: Option<Preset>,
    /// Model fields that differ from the preset.
    #[serde(default)]
    pub model: ModelConfig,
    /// The drive voltage of every element. Default: 4 V, 2 Hz sine.
    #[serde(default)]
    pub input: InputConfig,
    /// Per-element drives for a segmented actuator (one entry per element); overrides
    /// `input`.
    #[serde(default)]
    pub segments: Option<Vec<InputConfig>>,
    /// Simulated time, s. Default 60.
    #[serde(default = "default_duration_s")]
    pub duration_s: f64,
    /// Output sampling.
    #[serde(default)]
    pub output: OutputConfig,
    /// Integrator settings.
    #[serde(default)]
    pub solver: SolverOptions,
    /// Extra physical effects from the catalog (`kind: yaw_damping`, `tether_drag`,
    /// `wall_effect`, `pwm_drive`, ...; docs/diagnose.md lists them with their fields and
    /// units). Default: none, the seed's model as it is.
    #[serde(default)]
    pub effects: Vec<ipmc_model::effects::EffectConfig>,
    /// A speed and heading controller (ch 5, 6, 8); without it the run is open loop.
    #[serde(default)]
    pub controller: Option<ipmc_control::ControllerConfig>,
    /// The speed and heading references the controller follows.
    #[serde(default)]
    pub reference: ipmc_control::reference::ReferenceConfig,
    /// Controller timing and measurement filters.
    #[serde(default)]
    pub closed_loop: ipmc_control::closed_loop::ClosedLoopConfig,
}

/// A loaded, merged and validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Where it came from (`<embedded default>` for the built-in one).
    pub source: String,
    /// The file as parsed, with preset-merged model.
    pub file: ScenarioFile,
    /// The final model configuration.
    pub model: ModelConfig,
    /// The folder relative paths in the scenario (plant files, CSV inputs) resolve against.
    pub base_dir: PathBuf,
}

impl Scenario {
    /// The scenario's display name.
    pub fn name(&self) -> String {
        self.file
            .name
            .clone()
            .unwrap_or_else(|| self.source.clone())
    }

    /// Builds the controller `cfg` (the scenario's own `controller:` or another), its
    /// plant files (`plant: file.yaml`) read relative to the scenario's folder.
    pub fn build_controller(
        &self,
        cfg: &ipmc_control::ControllerConfig,
    ) -> anyhow::Result<Box<dyn ipmc_control::Controller>> {
        use ipmc_control::plant::{LinearPlant, LinearPlantConfig};
        cfg.build_with("controller", |path: &Path| {
            let plant: LinearPlantConfig = crate::yaml::load_yaml(&self.base_dir.join(path))?;
            Ok::<_, anyhow::Error>(LinearPlant::from_config(&plant, "controller.plant")?)
        })
    }

    /// A warning when `cfg` is the seed's unnormalized MRAC law (eq 8.40) at this
    /// scenario's controller period: it is unstable sampled slower than about 2 ms
    /// (docs/control.md, "Sampling"), so the closed loops say so before the run diverges.
    pub fn sampling_warning(&self, cfg: &ipmc_control::ControllerConfig) -> Option<String> {
        let ipmc_control::ControllerConfig::Mrac(m) = cfg else {
            return None;
        };
        let period_s = self.file.closed_loop.control_period_s;
        (m.normalization == 0.0 && period_s > 2e-3).then(|| format!(
            "warning: {}: `controller.normalization: 0` is the seed's unnormalized MRAC law, which needs a loop of about 1 kHz; closed_loop.control_period_s = {period_s} s. Set `normalization` (0.3 in scenarios/control-mrac.yaml) or a shorter period.",
            self.source
        ))
    }
}

/// Loads a scenario from `path` (or the embedded default), applies `--set key.path=value`
/// overrides and an optional duration override, merges the preset and validates.
pub fn load(path: Option<&Path>, sets: &[String]) -> anyhow::Result<Scenario> {
    match path {
        Some(p) => load_text(
            &crate::yaml::read_text(p)?,
            Some(p),
            p.display().to_string(),
            p.parent().map(Path::to_path_buf).unwrap_or_default(),
            sets,
        ),
        None => load_embedded(DEFAULT_SCENARIO, "default scenario", sets),
    }
}

/// Loads a scenario compiled into the binary (`text`, named `<embedded NAME>` in messages;
/// relative paths resolve against the working directory), as [`load`] does a file.
pub fn load_embedded(text: &str, name: &str, sets: &[String]) -> anyhow::Result<Scenario> {
    load_text(
        text,
        None,
        format!("<embedded {name}>"),
        PathBuf::from("."),
        sets,
    )
}

/// [`load`] on the scenario's text; `path` is the file it was read from (errors then point
/// at its line and column), `None` for an embedded one.
fn load_text(
    text: &str,
    path: Option<&Path>,
    source: String,
    base_dir: PathBuf,
    sets: &[String],
) -> anyhow::Result<Scenario> {
    // Pass 1: structure, with located errors. An empty file is refused rather than run as
    // the default: the user meant to run something and would not notice.
    if path.is_some() && crate::yaml::is_blank(text) {
        anyhow::bail!(
            "{source}: the scenario file is empty (nothing but blank lines or comments), so there is nothing to run\n   = hint: run `ipmc simulate` without a file for the embedded default, or start from one of the files in scenarios/"
        );
    }
    let _checked: ScenarioFile = parse_yaml(text, &source)?;
    // Pass 2: the value tree, overrides, preset merge.
    let mut tree: Value =
        serde_yaml::from_str(text).with_context(|| format!("reading {source}"))?;
    if tree.is_null() {
        tree = Value::Mapping(Default::default());
    }
    for s in sets {
        apply_set(&mut tree, s)?;
    }
    let preset = match tree.get("preset") {
        Some(v) => serde_yaml::from_value::<Preset>(v.clone())
            .map_err(|e| anyhow!("{source}: `preset`: {e}; valid presets: {}", preset_names()))?,
        None => Preset::Tethered,
    };
    let mut model_tree = serde_yaml::to_value(preset.config())?;
    if let Some(user) = tree.get("model") {
        merge(&mut model_tree, user);
    }
    if let Value::Mapping(m) = &mut tree {
        m.insert(Value::from("model"), model_tree);
    }
    let mut file: ScenarioFile = serde_path_to_error::deserialize(tree).map_err(|e| {
        let field = e.path().to_string();
        let problem = crate::yaml::plain_problem(&e.inner().to_string());
        anyhow!("{source}: after applying --set/--effect: `{field}`: {problem}")
    })?;
    load_series(&mut file.input, &base_dir, &source)?;
    if let Some(segs) = file.segments.as_mut() {
        for s in segs.iter_mut() {
            load_series(s, &base_dir, &source)?;
        }
    }
    let model = file.model.clone();
    let locate = |field: &str, msg: String| -> anyhow::Error {
        if path.is_some() {
            anyhow::Error::new(field_error(Path::new(&source), text, field, &msg))
        } else {
            anyhow!("{source}: {field}: {msg}")
        }
    };
    let validation = model
        .validate()
        .and_then(|_| file.input.validate("input"))
        .and_then(|_| file.solver.validate())
        .and_then(|_| ipmc_model::require_positive("duration_s", file.duration_s))
        .and_then(|_| {
            ipmc_model::require_positive("output.sample_rate_hz", file.output.sample_rate_hz)
        });
    if let Err(e) = validation {
        let field = match &e {
            ipmc_model::ModelError::InvalidParameter { field, .. } => field.clone(),
            _ => "input".to_string(),
        };
        return Err(locate(&field, e.to_string()));
    }
    let ranges = ranges::check_duration("duration_s", file.duration_s)
        .and_then(|_| {
            ranges::check_sample_rate(
                "output.sample_rate_hz",
                file.output.sample_rate_hz,
                file.duration_s,
            )
        })
        .and_then(|_| {
            let mut warnings = ranges::check_input("input", &file.input)?;
            for (k, s) in file.segments.iter().flatten().enumerate() {
                warnings.extend(ranges::check_input(&format!("segments[{k}]"), s)?);
            }
            Ok(warnings)
        });
    match ranges {
        Err(e) => return Err(locate(&e.field, e.message)),
        Ok(warnings) => {
            for w in warnings {
                let at = crate::yaml::locate_field(text, &w.field)
                    .filter(|_| path.is_some())
                    .map(|(line, _)| format!(":{line}"))
                    .unwrap_or_default();
                eprintln!("warning: {source}{at}: `{}`: {}", w.field, w.message);
            }
        }
    }
    for (k, e) in file.effects.iter().enumerate() {
        e.validate(&format!("effects[{k}]"))
            .map_err(|err| locate(&format!("effects[{k}]"), err.to_string()))?;
    }
    if let Some(segs) = &file.segments {
        if segs.len() != model.elements {
            return Err(locate(
                "segments",
                format!(
                    "has {} entries but the model has {} elements; give one drive per element",
                    segs.len(),
                    model.elements
                ),
            ));
        }
        for (k, s) in segs.iter().enumerate() {
            s.validate(&format!("segments[{k}]"))
                .map_err(|e| locate(&format!("segments[{k}]"), e.to_string()))?;
        }
    }
    Ok(Scenario {
        source,
        file,
        model,
        base_dir,
    })
}

fn preset_names() -> String {
    Preset::ALL
        .iter()
        .map(|(n, _)| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Lays `over` onto `base`, mapping by mapping; scalars and sequences replace.
fn merge(base: &mut Value, over: &Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (slot, v) => *slot = v.clone(),
    }
}

/// Turns `--effect kind:field=value,field=value` into the `--set` that appends that effect
/// (`effects[+]={kind: ..., field: value}`); `--effect kind` alone uses the effect's
/// defaults.
pub fn effect_set(spec: &str) -> anyhow::Result<String> {
    let (kind, fields) = match spec.split_once(':') {
        Some((k, f)) => (k.trim(), f.trim()),
        None => (spec.trim(), ""),
    };
    if kind.is_empty() || !kind.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        anyhow::bail!(
            "--effect `{spec}`: expected kind:field=value,..., for example --effect yaw_damping:coefficient_nms=2e-6 (docs/diagnose.md lists the effects and their fields)"
        );
    }
    let mut entries = vec![format!("kind: {kind}")];
    for pair in fields.split(',').filter(|p| !p.trim().is_empty()) {
        let (k, v) = pair.split_once('=').ok_or_else(|| {
            anyhow!(
                "--effect `{spec}`: `{pair}` is not field=value, for example coefficient_nms=2e-6"
            )
        })?;
        let (k, v) = (k.trim(), v.trim());
        if k.is_empty() || v.is_empty() {
            anyhow::bail!("--effect `{spec}`: `{pair}` needs both a field name and a value");
        }
        entries.push(format!("{k}: {v}"));
    }
    Ok(format!("effects[+]={{{}}}", entries.join(", ")))
}

/// Applies one `key.path=value` override; the value is parsed as YAML (`0.05`, `true`,
/// `[1, 2]`, `{kind: yaw_damping}`). List items are addressed as `name[k]`
/// (`segments[1].bias_v=0.5`); `name[+]` or the index one past the end appends an item,
/// so `--set 'effects[+]={kind: supply_sag}'` or `--set effects[0].kind=supply_sag` adds
/// an effect to a scenario that has none.
fn apply_set(tree: &mut Value, set: &str) -> anyhow::Result<()> {
    let (key, raw) = set.split_once('=').ok_or_else(|| {
        anyhow!("--set `{set}`: expected key.path=value, for example --set model.elements=3")
    })?;
    let value: Value = serde_yaml::from_str(raw).map_err(|e| {
        anyhow!(
            "--set `{set}`: the value of `{key}` is not valid YAML: {}",
            crate::yaml::plain_problem(&e.to_string())
        )
    })?;
    if let Value::String(text) = &value {
        if text.parse::<f64>().is_ok_and(f64::is_infinite) {
            anyhow::bail!(
                "--set `{set}`: `{key}`: `{text}` is too large for a number (the largest is about 1.8e308)"
            );
        }
    }
    // Split `a.b[2].c` into steps: Key("a"), Key("b"), Index(2), Key("c").
    #[derive(Clone, Copy)]
    enum Step<'a> {
        Key(&'a str),
        /// `None` appends.
        Index(Option<usize>),
    }
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(anyhow!("--set `{set}`: empty component in the key path"));
        }
        steps.push(Step::Key(name));
        let mut rest = rest;
        while let Some(r) = rest.strip_prefix('[') {
            let close = r
                .find(']')
                .ok_or_else(|| anyhow!("--set `{set}`: missing `]` in the key path"))?;
            let inside = r[..close].trim();
            let k = if inside == "+" {
                None
            } else {
                Some(inside.parse().map_err(|_| {
                    anyhow!("--set `{set}`: `{inside}` is not a list index (a whole number, or `+` to append)")
                })?)
            };
            steps.push(Step::Index(k));
            rest = &r[close + 1..];
        }
    }
    let mut node = tree;
    let last = steps.len() - 1;
    for i in 0..steps.len() {
        let next_is_index = matches!(steps.get(i + 1), Some(Step::Index(_)));
        node = match steps[i] {
            Step::Key(name) => {
                let map = match node {
                    Value::Mapping(m) => m,
                    _ => {
                        return Err(anyhow!(
                        "--set `{set}`: cannot set `{name}` inside a value that is not a section"
                    ))
                    }
                };
                let k = Value::from(name);
                if i == last {
                    map.insert(k, value);
                    return Ok(());
                }
                let slot = map.entry(k).or_insert(Value::Null);
                if slot.is_null() {
                    *slot = if next_is_index {
                        Value::Sequence(Vec::new())
                    } else {
                        Value::Mapping(Default::default())
                    };
                }
                slot
            }
            Step::Index(k) => {
                let seq = match node {
                    Value::Sequence(s) => s,
                    _ => {
                        return Err(anyhow!(
                            "--set `{set}`: the value before `[...]` is not a list"
                        ))
                    }
                };
                let len = seq.len();
                let k = k.unwrap_or(len);
                if k == len {
                    // Appending: the new item is the value, or a section the rest of the
                    // path fills in.
                    seq.push(if next_is_index {
                        Value::Sequence(Vec::new())
                    } else {
                        Value::Mapping(Default::default())
                    });
                }
                let slot = seq.get_mut(k).ok_or_else(|| {
                    anyhow!("--set `{set}`: index {k} is out of range (the list has {len} items; use [{len}] or [+] to append)")
                })?;
                if i == last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
        };
    }
    Ok(())
}

/// Loads a `kind: series` input's `file:` (columns `t_s, voltage_v`) into its samples.
fn load_series(input: &mut InputConfig, base_dir: &Path, source: &str) -> anyhow::Result<()> {
    if let InputConfig::Series {
        t_s,
        voltage_v,
        file: Some(f),
        ..
    } = input
    {
        let path = base_dir.join(&*f);
        let table =
            crate::table::read_table(&path).with_context(|| format!("{source}: input.file"))?;
        table.require(&["t_s", "voltage_v"])?;
        let t = table.time_column("t_s", 2)?;
        let v = table.complete_column("voltage_v")?;
        *t_s = t;
        *voltage_v = v;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_default_is_the_tethered_vehicle_at_4_v() {
        let s = load(None, &[]).unwrap();
        assert_eq!(s.model, Preset::Tethered.config());
        assert_eq!(s.file.duration_s, 60.0);
        match s.file.input {
            InputConfig::Sine {
                amplitude_v,
                frequency_hz,
                ..
            } => {
                assert_eq!(amplitude_v, 4.0);
                assert_eq!(frequency_hz, 2.0);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn set_overrides_and_preset_merge() {
        let s = load(
            None,
            &["model.elements=3".into(), "model.fin.length_m=0.05".into()],
        )
        .unwrap();
        assert_eq!(s.model.elements, 3);
        assert_eq!(s.model.fin.length_m, 0.05);
        // Other fin fields keep the preset's values.
        assert_eq!(s.model.fin.width_m, 0.011);
        let e = load(None, &["model.fin.length_m=-1".into()]).unwrap_err();
        assert!(e.to_string().contains("model.fin.length_m"), "{e}");
        let e = load(None, &["model.elements".into()]).unwrap_err();
        assert!(e.to_string().contains("key.path=value"), "{e}");
        let e = load(None, &["input.segments[0].bias_v=1".into()]).unwrap_err();
        assert!(e.to_string().contains("unknown field `segments`"), "{e}");
        let e = load(None, &["input.amplitude_v=1e400".into()]).unwrap_err();
        let shown = e.to_string();
        assert!(
            shown.contains("`input.amplitude_v`: `1e400` is too large for a number"),
            "{shown}"
        );
        let e = load(None, &["model.elements=-2".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`model.elements`"), "{e}");
        assert!(!e.contains("usize") && !e.contains("u32"), "{e}");
    }

    #[test]
    fn effects_can_be_added_from_the_command_line() {
        let appended = load(
            None,
            &[
                "effects[0].kind=supply_sag".into(),
                "effects[+]={kind: yaw_damping}".into(),
                effect_set("tether_drag").unwrap(),
            ],
        )
        .unwrap();
        assert_eq!(appended.file.effects.len(), 3);
        let e = effect_set("bad kind:x").unwrap_err().to_string();
        assert!(e.contains("expected kind:field=value"), "{e}");
        assert_eq!(
            effect_set("wall_effect:distance_m=0.05, gain=2").unwrap(),
            "effects[+]={kind: wall_effect, distance_m: 0.05, gain: 2}"
        );
        let e = load(None, &["effects[3].kind=supply_sag".into()]).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
    }
}
