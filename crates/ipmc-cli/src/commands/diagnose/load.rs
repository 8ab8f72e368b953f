//! Reading what `ipmc diagnose` compares: the scenario as an experiment and the measured
//! CSV as a record, with errors that name the file, the line and the column.

use std::path::Path;
use std::sync::Arc;

use anyhow::{anyhow, Context};
use ipmc_diagnose::measure::{MeasureError, MeasuredData};
use ipmc_diagnose::Experiment;
use ipmc_model::effects::{EffectConfig, EffectKind};
use ipmc_model::VoltageSource;

use crate::scenario::{self, Scenario};
use crate::table::read_table;

/// The scenario at `path` with `--set` overrides, as an experiment.
pub fn experiment(path: &Path, sets: &[String]) -> anyhow::Result<(Scenario, Experiment)> {
    let sc = scenario::load(Some(path), sets)?;
    let input: Arc<dyn VoltageSource> = match &sc.file.segments {
        Some(segs) => Arc::new(segs.clone()),
        None => Arc::new(sc.file.input.clone()),
    };
    let exp = Experiment {
        name: sc.name(),
        model: sc.model.clone(),
        effects: sc.file.effects.clone(),
        input,
    };
    Ok((sc, exp))
}

/// The measured record at `path`.
pub fn record(path: &Path) -> anyhow::Result<MeasuredData> {
    let table = read_table(path)?;
    table
        .require(&["t_s"])
        .map_err(|e| anyhow!("{e}\n   = hint: the record needs a time column `t_s` in seconds"))?;
    let t = table.time_column("t_s", 3)?;
    let mut columns = Vec::new();
    for name in table.columns() {
        if name == "t_s" {
            continue;
        }
        columns.push((name.clone(), table.column(name)?));
    }
    MeasuredData::new(t, columns).map_err(|e| match e {
        MeasureError::Data {
            column,
            index: Some(i),
            problem,
            fix,
        } => anyhow!(
            "{}:{}: {}{problem}; {fix}",
            path.display(),
            table.line_of_row(i),
            column
                .map(|c| format!("column `{c}`: "))
                .unwrap_or_default()
        ),
        other => anyhow!("{}: {other}", path.display()),
    })
}

/// Candidate base entries from `--effect-param kind.field=value` items.
pub fn effect_params(items: &[String]) -> anyhow::Result<Vec<EffectConfig>> {
    let mut bases: Vec<EffectConfig> = Vec::new();
    for item in items {
        let (key, value) = item.split_once('=').ok_or_else(|| {
            anyhow!("--effect-param `{item}`: expected kind.field=value, for example --effect-param wall_effect.offset_m=0.12")
        })?;
        let (kind_name, field) = key.split_once('.').ok_or_else(|| {
            anyhow!("--effect-param `{item}`: expected kind.field=value, for example --effect-param pwm_drive.update_rate_hz=20")
        })?;
        let kind = EffectKind::from_name(kind_name.trim()).ok_or_else(|| {
            anyhow!(
                "--effect-param `{item}`: unknown effect `{kind_name}`; the catalog has {}",
                catalog_names()
            )
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| anyhow!("--effect-param `{item}`: `{value}` is not a number"))?;
        let pos = bases.iter().position(|b| b.kind() == kind);
        let base = match pos {
            Some(i) => &mut bases[i],
            None => {
                bases.push(kind.default_config());
                bases
                    .last_mut()
                    .ok_or_else(|| anyhow!("internal: empty list"))?
            }
        };
        if !base.set(field.trim(), v) {
            let fields: Vec<String> = base
                .fields()
                .iter()
                .map(|(n, _)| format!("`{n}`"))
                .collect();
            return Err(anyhow!(
                "--effect-param `{item}`: `{kind_name}` has no field `{field}`; its fields are {}",
                fields.join(", ")
            ));
        }
        base.validate(&format!("--effect-param {kind_name}"))
            .with_context(|| format!("--effect-param `{item}`"))?;
    }
    Ok(bases)
}

/// The catalog's names, for messages.
pub fn catalog_names() -> String {
    EffectKind::ALL
        .iter()
        .map(|k| format!("`{}`", k.name()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Catalog entries from `--candidates a,b,c`.
pub fn candidates(names: &[String]) -> anyhow::Result<Vec<EffectKind>> {
    names
        .iter()
        .map(|n| {
            EffectKind::from_name(n.trim()).ok_or_else(|| {
                anyhow!(
                    "--candidates: unknown effect `{n}`; the catalog has {}",
                    catalog_names()
                )
            })
        })
        .collect()
}
