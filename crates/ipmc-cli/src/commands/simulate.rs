//! `ipmc simulate`: run a scenario (the vehicle of ch 4 or the clamped strip of ch 3) and
//! write what a tank experiment would record: CSV with units in the column names, an MCAP
//! file for Foxglove or PlotJuggler, an SVG overview, and a summary on stdout.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use ipmc_model::sim::{Simulator, Summary};
use ipmc_model::{ModelKind, Sample, VoltageSource};

use crate::mcap_log::{LogLevel, McapLog};
use crate::progress::Progress;
use crate::scenario::{self, Scenario};
use crate::shutdown;
use crate::table::TableWriter;

use self::output::{
    cantilever_columns, cantilever_row, log_mcap, overview_svg, print_summary, run_meta,
    summary_json, vehicle_row, VEHICLE_COLUMNS,
};

mod output;

/// Options of `ipmc simulate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc simulate                                   # embedded default: Tables 4.1-4.3 vehicle, 4 V, 2 Hz, 60 s
  ipmc simulate scenarios/vehicle-5v.yaml --out run.csv --mcap run.mcap
  ipmc simulate scenarios/cantilever-4v.yaml --set model.elements=3 --svg tip.svg
  ipmc simulate --duration 20 --set input.amplitude_v=3 --set model.velocity_terms=false
  ipmc simulate --effect moment_gain:factor=0.8 --duration 10 --quiet

Scenario keys are documented in docs/scenarios.md; every field has the seed's default.")]
pub struct Args {
    /// Scenario YAML file; without it the embedded default scenario runs.
    pub scenario: Option<PathBuf>,
    /// Write the samples as CSV (units in the column names).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write an MCAP log (pose, fin shape, scalar series) for Foxglove or PlotJuggler.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Write an SVG overview plot.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Override the scenario's duration, seconds.
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Override any scenario field, e.g. `--set model.elements=3` (repeatable); `[+]`
    /// appends to a list: `--set 'effects[+]={kind: supply_sag}'`.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub sets: Vec<String>,
    /// Add a catalog effect (repeatable), e.g. `--effect tether_drag` or
    /// `--effect moment_gain:factor=0.8` (fields in docs/diagnose.md).
    #[arg(long = "effect", value_name = "KIND:FIELD=VALUE,...")]
    pub effects: Vec<String>,
    /// Print only the summary's numbers, no banner.
    #[arg(long)]
    pub quiet: bool,
    /// Also render what a rig would record (repeatable), e.g.
    /// `camera:fps=3,noise_mm=0.5,offset_s=0.2,drop=0.02,seed=7`, `tip:fps=2,noise_mm=0.2`,
    /// `current:fps=50,noise_ma=1` (keys in docs/diagnose.md).
    #[arg(long = "measure", value_name = "SPEC")]
    pub measure: Vec<String>,
    /// Where the rendered record goes. Default: beside `--out` as `<stem>.measured.csv`,
    /// else `measured.csv` in the current directory.
    #[arg(long, value_name = "FILE")]
    pub measure_out: Option<PathBuf>,
}

/// The extra columns of a closed-loop run.
const CONTROL_COLUMNS: [&str; 4] = ["speed_ref_mps", "heading_ref_rad", "amplitude_v", "bias_v"];

/// Runs the scenario's controller against the simulated vehicle (ch 5, 6, 8): the same
/// `Controller::step` code that `ipmc drive` runs against the real vehicle.
fn run_closed_loop(
    sc: &Scenario,
    args: &Args,
    mut csv: Option<TableWriter>,
    mut mcap: Option<McapLog>,
    effects: Vec<Arc<dyn ipmc_model::effects::Effect>>,
) -> anyhow::Result<ExitCode> {
    use ipmc_control::closed_loop::{self, SimVehicle};
    use ipmc_control::reference::ReferenceSchedule;
    let ctrl_cfg = sc.file.controller.as_ref().expect("checked by the caller");
    let mut controller = sc.build_controller(ctrl_cfg).with_context(|| {
        format!(
            "{}: the `controller:` section (kind: {}) cannot be built",
            sc.source,
            ctrl_cfg.kind()
        )
    })?;
    if let Some(w) = sc.sampling_warning(ctrl_cfg) {
        eprintln!("{w}");
    }
    let reference = ReferenceSchedule::from_config(&sc.file.reference, "reference")?;
    let limit_v = sc.file.input.limit_v();
    // Every drive the controller installs goes through the effects that wrap the voltage
    // source (pwm_drive), the first one included; the other effects act in the simulator.
    let start = ipmc_model::effects::wrap_source(&effects, SimVehicle::rest_drive(limit_v));
    let sim = Simulator::new(&sc.model, effects.clone(), &sc.file.solver, start)?;
    let mut vehicle = SimVehicle::with_effects(sim, limit_v, effects);
    let dt_out = 1.0 / sc.file.output.sample_rate_hz;
    let mut next_out = 0.0;
    let mut samples: Vec<Sample> = Vec::new();
    let mut write_err: Option<anyhow::Error> = None;
    let started = Instant::now();
    let record = closed_loop::run(
        &mut vehicle,
        controller.as_mut(),
        &reference,
        &sc.file.closed_loop,
        sc.file.duration_s,
        &mut |s: &Sample, r, c| {
            if s.t_s + 1e-9 < next_out {
                return;
            }
            next_out += dt_out;
            let mut row = vehicle_row(s);
            row.extend([r.speed_ref_mps, r.heading_ref_rad, c.amplitude_v, c.bias_v]);
            if let Some(w) = csv.as_mut() {
                if let Err(e) = w.write_row(&row) {
                    write_err.get_or_insert(e.into());
                }
            }
            if let Some(log) = mcap.as_mut() {
                let res = log_mcap(log, ModelKind::Vehicle, s).and_then(|_| {
                    log.scalars(
                        "/control",
                        s.t_s,
                        &[
                            ("speed_ref_mps", r.speed_ref_mps),
                            ("heading_ref_rad", r.heading_ref_rad),
                            ("amplitude_v", c.amplitude_v),
                            ("bias_v", c.bias_v),
                        ],
                    )
                    .map_err(anyhow::Error::from)
                });
                if let Err(e) = res {
                    write_err.get_or_insert(e);
                }
            }
            samples.push(s.clone());
        },
    );
    let wall = started.elapsed();
    let csv_result = csv.map(|w| w.finish());
    let mcap_result = mcap.as_mut().map(|m| m.finish());
    let record = record.map_err(|e| anyhow::anyhow!("closed-loop run of {}: {e}", sc.name()))?;
    if let Some(e) = write_err {
        return Err(e);
    }
    if let Some(r) = csv_result {
        r?;
    }
    if let Some(r) = mcap_result {
        r?;
    }
    let summary = Summary::from_samples(&samples, 2.0, wall, vehicle.simulator().stats());
    print_summary(sc, &summary, args, &samples);
    let metrics = ipmc_control::metrics::compute(&record);
    println!("{}", metrics.table());
    if let Some(p) = &args.out {
        let mpath = p.with_extension("metrics.json");
        std::fs::write(&mpath, serde_json::to_string_pretty(&metrics)?)
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", mpath.display()))?;
        println!("  metrics   {}", mpath.display());
    }
    if let Some(p) = &args.svg {
        // The controller changes the drive; its strokes are the default 2 Hz fin.
        crate::svg::save_svg(p, &overview_svg(sc, &samples, Some(2.0)))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `ipmc simulate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut sets = args.sets.clone();
    for e in &args.effects {
        sets.push(scenario::effect_set(e)?);
    }
    let mut sc = scenario::load(args.scenario.as_deref(), &sets)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--duration {d}: the duration must be a positive number of seconds");
        }
        scenario::ranges::check_duration("--duration", d).map_err(|e| {
            anyhow::anyhow!("--duration {}: {}", crate::csv_meta::fmt_f64(d), e.message)
        })?;
        sc.file.duration_s = d;
    }
    let specs = crate::commands::diagnose::parse_measure_specs(&args.measure)?;
    let kind = sc.model.kind;
    let n = sc.model.elements;
    let mut columns: Vec<String> = match kind {
        ModelKind::Vehicle => VEHICLE_COLUMNS.iter().map(|s| s.to_string()).collect(),
        ModelKind::Cantilever => cantilever_columns(n),
    };
    if sc.file.controller.is_some() {
        if kind != ModelKind::Vehicle {
            anyhow::bail!(
                "{}: a `controller:` needs `model.kind: vehicle` (a clamped strip has no speed or heading)",
                sc.source
            );
        }
        columns.extend(CONTROL_COLUMNS.iter().map(|s| s.to_string()));
    }
    let column_refs: Vec<&str> = columns.iter().map(String::as_str).collect();
    let meta = run_meta(&sc);
    let mut csv = match &args.out {
        Some(p) => Some(
            TableWriter::create_with_meta(p, meta.clone(), &column_refs)
                .with_context(|| format!("creating {}", p.display()))?,
        ),
        None => None,
    };
    let mut mcap = match &args.mcap {
        Some(p) => {
            let mut log = McapLog::create(p)?;
            log.metadata(
                "scenario",
                &[("name", sc.name().as_str()), ("source", sc.source.as_str())],
            )?;
            let entries: Vec<(String, String)> = meta
                .fields
                .iter()
                .map(|(k, v)| {
                    let text = match v {
                        serde_json::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    };
                    (k.clone(), text)
                })
                .chain([
                    (
                        "ipmc_version".to_string(),
                        env!("CARGO_PKG_VERSION").to_string(),
                    ),
                    ("command".to_string(), crate::csv_meta::command_line()),
                ])
                .collect();
            let refs: Vec<(&str, &str)> = entries
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            log.metadata("run", &refs)?;
            Some(log)
        }
        None => None,
    };
    shutdown::install();
    let input: Arc<dyn VoltageSource> = match &sc.file.segments {
        Some(segs) => Arc::new(segs.clone()),
        None => Arc::new(sc.file.input.clone()),
    };
    let input_frequency_hz = input.frequency_hz();
    let frequency_hz = input_frequency_hz.unwrap_or(2.0);
    let effects = ipmc_model::effects::build_effects(
        &sc.file.effects,
        &ipmc_model::effects::BuildContext {
            model: &sc.model,
            horizon_s: sc.file.duration_s,
        },
    )?;
    if sc.file.controller.is_some() {
        // The controller sets the drive itself; the closed loop wraps each drive it
        // installs with the effects, as `input` is wrapped below for an open-loop run.
        return run_closed_loop(&sc, &args, csv, mcap, effects);
    }
    let input = ipmc_model::effects::wrap_source(&effects, input);
    let mut sim = Simulator::new(&sc.model, effects, &sc.file.solver, input)?;
    let rate = sc.file.output.sample_rate_hz;
    let duration = sc.file.duration_s;
    let mut samples: Vec<Sample> = Vec::with_capacity((duration * rate) as usize + 2);
    let started = Instant::now();
    let mut write_err: Option<anyhow::Error> = None;
    let mut t = 0.0;
    // Advance in one-second chunks so long runs can report progress and stop cleanly.
    let mut outcome: anyhow::Result<()> = Ok(());
    let progress = Progress::new(duration.ceil() as u64, "simulating (s)");
    while t < duration {
        if shutdown::requested() {
            outcome = Err(anyhow::Error::new(shutdown::Interrupted).context(format!(
                "stopped at t = {:.3} s; the samples so far were written",
                sim.t_s()
            )));
            break;
        }
        let next = (t + 1.0).min(duration);
        let res = sim.advance_sampled(next, Some(rate), &mut |s| {
            if let Some(log) = mcap.as_mut() {
                if let Err(e) = log_mcap(log, kind, s) {
                    write_err.get_or_insert(e);
                }
            }
            if let Some(w) = csv.as_mut() {
                let row = match kind {
                    ModelKind::Vehicle => vehicle_row(s),
                    ModelKind::Cantilever => cantilever_row(s),
                };
                if let Err(e) = w.write_row(&row) {
                    write_err.get_or_insert(e.into());
                }
            }
            samples.push(s.clone());
        });
        progress.set_position(next.ceil() as u64);
        if let Err(e) = res {
            if let Some(log) = mcap.as_mut() {
                let _ = log.log(sim.t_s(), LogLevel::Error, &e.to_string());
            }
            outcome = Err(anyhow::Error::new(e).context(format!(
                "the simulation of {} failed; the samples up to t = {:.3} s were written",
                sc.name(),
                sim.t_s()
            )));
            break;
        }
        if let Some(e) = write_err.take() {
            outcome = Err(e);
            break;
        }
        t = next;
    }
    progress.finish();
    let wall = started.elapsed();
    let summary = Summary::from_samples(&samples, frequency_hz, wall, sim.stats());
    if let (Some(w), true) = (csv.as_mut(), outcome.is_ok()) {
        if let Some(m) = w.meta_mut() {
            m.set("summary", summary_json(&summary));
        }
    }
    // Flush and finalize the logs on every path, including errors and Ctrl-C.
    let csv_result = csv.map(|w| w.finish());
    let mcap_result = mcap.as_mut().map(|m| m.finish());
    outcome?;
    if let Some(r) = csv_result {
        r?;
    }
    if let Some(r) = mcap_result {
        r?;
    }
    print_summary(&sc, &summary, &args, &samples);
    if !specs.is_empty() {
        crate::commands::diagnose::write_measured(
            &specs,
            args.measure_out.as_deref(),
            args.out.as_deref(),
            &sc,
            &samples,
        )?;
    }
    if let Some(p) = &args.svg {
        let svg = overview_svg(&sc, &samples, input_frequency_hz);
        crate::svg::save_svg(p, &svg)?;
    }
    Ok(ExitCode::SUCCESS)
}
