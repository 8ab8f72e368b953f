//! `ipmc plan`: obstacle-avoiding path planning on a map (seed ch 7).
//!
//! Loads a map file, validates it (errors point at the file, line and field), plans with
//! the seed's greedy angular search (eq 7.1-7.6) and, when that stalls, with the hybrid-A*
//! fallback; every path is verified collision-free with parry2d before anything is
//! written. Prints length, clearance, planning time, the planner used and the final
//! errors; writes the ch 7.2 time references as CSV and a drawing of the map as SVG.
//!
//! With `--track [SCENARIO]` the nonlinear vehicle then follows those references in closed
//! loop under the ch 5 controller with the PI gains of ch 7 (ch 7.3, see `track`): the
//! drawing gains the actual path over the planned one (fig 7.6), `--track-svg` draws the
//! speed, heading and voltage against time (fig 7.7), and `--track-out` writes the run.

mod limits;
mod report;
mod svg;
mod track;

use limits::{amplitude_reserve_v, head_lead, held_lead, hold, tail_first_note, turn_limits};
use report::{bench, located, print_report, print_schedule, write_csv};

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use ipmc_plan::{
    discretize, plan, MapConfig, PlanError, PlanReport, PlannerKind, SpeedSchedule, TrackMode,
    World,
};

use crate::table::TableWriter;
use crate::yaml::{load_yaml_file, YamlFile};

/// Columns of the reference CSV (ch 7.2).
pub const CSV_COLUMNS: [&str; 5] = [
    "t_s",
    "x_ref_m",
    "y_ref_m",
    "heading_ref_rad",
    "speed_ref_mps",
];

/// Options of `ipmc plan`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc plan scenarios/maps/table-7-1.yaml --no-envelope --out refs.csv --svg map.svg
      # the seed's planner and timing only (Table 7.1, ch 7.2)
  ipmc plan scenarios/maps/narrow-gap.yaml --svg gap.svg      # fallback, inside the envelope
  ipmc plan scenarios/maps/obstacles-100.yaml --bench 20       # timing
  ipmc plan scenarios/maps/narrow-gap.yaml --track --svg fig7-6.svg --track-svg fig7-7.svg
      # ch 7.3: the tethered vehicle follows the path with the ch 7 PI controller
  ipmc plan scenarios/maps/table-7-1.yaml --no-envelope --track --track-mode seed
      # the seed's time-only scheme on the seed's map
  ipmc plan scenarios/maps/short-swerve.yaml --track scenarios/control-ch5.yaml
      # a 100 s path, the scenario's own controller (here the ch 5 P law)

Inside the tethered vehicle's envelope the Table 7.1 map is refused (exit status 1, with the
reason: within the turning limits no path holds its course offsets from the bias-free heading
no longer than the vehicle can; docs/planning-evidence.md, \"the hold rule\").
Put MAP before --track: a bare --track takes the embedded default vehicle (Tables 4.1-4.3).
Tracking defaults come from the map's `tracking:` section (mode: los, lookahead_m: 0.01, 0.02 at the goal).
A collision of the actual path is reported as a warning; it does not change the exit status.

Exit status: 0 with a verified path, 1 when no path exists (unreachable goal or search
budget exhausted), 2 for a bad map, scenario or option, 130 when Ctrl-C stopped --track
(the part computed is written).")]
pub struct Args {
    /// Map file (YAML): workspace, obstacles, start, goal, vehicle; see scenarios/maps/.
    pub map: PathBuf,
    /// Write the time references (t_s, x_ref_m, y_ref_m, heading_ref_rad, speed_ref_mps) here.
    #[arg(long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Draw the workspace, obstacles (original and grown), vehicle poses and path here.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
    /// Time to cover the path (s); overrides timing.time_span_s of the map (default 300).
    #[arg(long, value_name = "SECONDS")]
    pub time_span_s: Option<f64>,
    /// Reference sample period (s); overrides timing.sample_period_s (default 0.5).
    #[arg(long, value_name = "SECONDS")]
    pub sample_period_s: Option<f64>,
    /// The vehicle whose manoeuvring envelope (`ipmc envelope`, cached) limits the plan:
    /// turns, the heading a bias can hold, reachable speeds. Default: the --track scenario,
    /// else the embedded tethered vehicle of Tables 4.1-4.3.
    #[arg(long, value_name = "SCENARIO")]
    pub vehicle: Option<PathBuf>,
    /// Plan with the map's numbers only (the seed's planner: min_turn_radius_m, the
    /// timing's speed range), without the vehicle's envelope.
    #[arg(long, conflicts_with = "vehicle")]
    pub no_envelope: bool,
    /// Plan this many times and print planning-time statistics (min, median, max).
    #[arg(long, value_name = "RUNS")]
    pub bench: Option<usize>,
    /// Follow the planned references in closed loop with the vehicle of SCENARIO (default:
    /// the embedded tethered vehicle of Tables 4.1-4.3) and its `controller:` (default: the
    /// ch 7 PI law), starting at the map's start pose (seed ch 7.3, fig 7.6-7.7).
    #[arg(long, value_name = "SCENARIO", num_args = 0..=1)]
    pub track: Option<Option<PathBuf>>,
    /// Tracking mode: `seed` (speed and heading references in time, as ch 7.3) or `los`
    /// (heading corrected toward the planned path); overrides tracking.mode of the map.
    #[arg(long, value_name = "MODE", value_enum)]
    pub track_mode: Option<TrackModeArg>,
    /// Look-ahead distance of the line-of-sight correction (m); overrides
    /// tracking.lookahead_m (default 0.01; tracking.goal_lookahead_m, 0.02, near the goal).
    #[arg(long, value_name = "METRES")]
    pub lookahead_m: Option<f64>,
    /// Simulated tracking time (s). Default: the references' time span.
    #[arg(long, value_name = "SECONDS")]
    pub track_duration: Option<f64>,
    /// Write the tracking run as CSV (t_s, x_m, y_m, heading_rad, speed_mps, x_ref_m,
    /// y_ref_m, heading_ref_rad, speed_ref_mps, amplitude_v, bias_v, cross_track_m).
    #[arg(long, value_name = "PATH")]
    pub track_out: Option<PathBuf>,
    /// Rows per second of --track-out and of the drawn actual path.
    #[arg(long, value_name = "HZ", default_value_t = 10.0)]
    pub track_rate_hz: f64,
    /// Draw speed, heading, voltage and cross-track against time (fig 7.7) here.
    #[arg(long, value_name = "PATH")]
    pub track_svg: Option<PathBuf>,
    /// Plan again from the actual pose whenever the vehicle is further off the path than
    /// tracking.replan_cross_track_m (default 0.010 m; at most every
    /// tracking.replan_interval_s, default 5 s). Needs `los` mode and the envelope.
    #[arg(long)]
    pub replan: bool,
    /// Place the vehicle here instead of the map's start (x_m,y_m,heading_deg), as when it
    /// is put in the tank by hand a little off; the plan still starts at the map's start.
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub track_start: Option<String>,
    /// Close the loop on an overhead camera instead of the true pose (issue 13 item 5):
    /// `camera:fps=3,noise_mm=0.5,drop=0.02,seed=7` (the keys of `ipmc simulate
    /// --measure`); the controller and the line-of-sight law see the latest frame.
    #[arg(long, value_name = "SPEC")]
    pub track_camera: Option<String>,
    /// Time from a frame's capture to the controller, s. Default: one frame period.
    #[arg(long, value_name = "SECONDS", requires = "track_camera")]
    pub camera_latency_s: Option<f64>,
}

/// Parses `--track-start X,Y,DEG`.
fn parse_track_start(text: &str) -> anyhow::Result<ipmc_plan::Pose> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.parse().ok()).collect();
    match nums {
        Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            Ok(ipmc_plan::Pose::new(v[0], v[1], v[2].to_radians()))
        }
        _ => anyhow::bail!(
            "--track-start {text}: give x_m,y_m,heading_deg as three numbers, e.g. --track-start 0.11,0.06,10"
        ),
    }
}

/// `--track-mode` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TrackModeArg {
    /// Speed and heading references in time only (seed ch 7.3).
    Seed,
    /// Line-of-sight heading correction toward the planned path.
    Los,
}

/// Runs `ipmc plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let file: YamlFile<MapConfig> = load_yaml_file(&args.map)?;
    let (start, goal) = (&file.value.start, &file.value.goal);
    if (goal.x_m - start.x_m).hypot(goal.y_m - start.y_m) < 1e-6 {
        return Err(file
            .field_error(
                "goal",
                &format!(
                    "the goal is the start (x = {} m, y = {} m): there is no path to plan",
                    goal.x_m, goal.y_m
                ),
            )
            .with_hint("move `goal` (or `start`) to where the vehicle should swim")
            .into());
    }
    let mut map = file.value.clone();
    if let Some(t) = args.time_span_s {
        if !t.is_finite() || t <= 0.0 {
            anyhow::bail!("--time-span-s {t}: must be a positive number of seconds (the seed's example uses 300)");
        }
        map.timing.time_span_s = t;
    }
    if let Some(p) = args.sample_period_s {
        if !p.is_finite() || p <= 0.0 {
            anyhow::bail!(
                "--sample-period-s {p}: must be a positive number of seconds (default 0.5)"
            );
        }
        map.timing.sample_period_s = p;
    }
    if args.bench == Some(0) {
        anyhow::bail!("--bench 0: give the number of planning runs, at least 1");
    }
    if let Some(m) = args.track_mode {
        map.tracking.mode = match m {
            TrackModeArg::Seed => TrackMode::Seed,
            TrackModeArg::Los => TrackMode::Los,
        };
    }
    if let Some(l) = args.lookahead_m {
        if !(l.is_finite() && l > 0.0) {
            anyhow::bail!(
                "--lookahead-m {l}: must be a positive distance in metres (default 0.01)"
            );
        }
        map.tracking.lookahead_m = l;
    }
    if let Some(d) = args.track_duration {
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--track-duration {d}: must be a positive number of seconds (default: the references' time span)");
        }
    }
    if !(args.track_rate_hz.is_finite() && args.track_rate_hz > 0.0) {
        anyhow::bail!(
            "--track-rate-hz {}: must be a positive rate in Hz (default 10)",
            args.track_rate_hz
        );
    }
    let tracking_only = [
        (args.track_out.is_some(), "--track-out"),
        (args.track_svg.is_some(), "--track-svg"),
        (args.track_mode.is_some(), "--track-mode"),
        (args.lookahead_m.is_some(), "--lookahead-m"),
        (args.track_duration.is_some(), "--track-duration"),
        (args.replan, "--replan"),
        (args.track_start.is_some(), "--track-start"),
        (args.track_camera.is_some(), "--track-camera"),
    ];
    if args.track.is_none() {
        if let Some((_, flag)) = tracking_only.iter().find(|(given, _)| *given) {
            anyhow::bail!(
                "{flag} needs --track: add `--track` (the default vehicle) or `--track SCENARIO`"
            );
        }
    }
    map.tracking.validate().map_err(|e| located(&file, e))?;
    // Load the scenario before planning so that a bad one fails at once.
    let scenario = match &args.track {
        Some(path) => Some(track::load_scenario(path.as_deref())?),
        None => None,
    };
    if let Some(sc) = &scenario {
        let r = &sc.file.reference;
        if !(r.speed.is_empty() && r.heading.is_empty()) {
            eprintln!(
                "note: {}: its `reference:` section is not used; the vehicle follows the planned references",
                sc.source
            );
        }
    }
    let mut tail_first = None;
    if !args.no_envelope && map.vehicle.turn_limits.is_none() {
        let vehicle_sc = match (&args.vehicle, &scenario) {
            (Some(p), _) => track::load_scenario(Some(p))?,
            (None, Some(sc)) => sc.clone(),
            (None, None) => track::load_scenario(None)?,
        };
        let loaded = super::envelope::load_or_compute(&vehicle_sc, false)?;
        super::envelope::print_summary(&vehicle_sc, &loaded);
        let mut limits = turn_limits(&vehicle_sc.name(), &loaded.envelope);
        limits.head_lead = head_lead(&map, &loaded.envelope);
        let reserve_v = amplitude_reserve_v(scenario.as_ref().unwrap_or(&vehicle_sc));
        limits.hold = hold(&loaded.envelope, reserve_v, limits.head_lead.as_ref());
        if let (Some(h), Some(l)) = (&limits.hold, limits.head_lead.as_mut()) {
            held_lead(&loaded.envelope, h, l);
        }
        if let Some(h) = &limits.hold {
            println!(
                "hold:          a course offset from the bias-free heading of {:.1} deg for good (the established course lead at the {:.1} V amplitude left at the bias limit), more up to a bias step's lead only for a while (decaying with the course lag, {:.1} s; envelope)",
                h.steady_rad.to_degrees(),
                h.amplitude_v,
                h.settle_s
            );
        }
        map.vehicle.turn_limits = Some(limits);
        tail_first = tail_first_note(&loaded.envelope);
    }
    let problem = match map.to_problem() {
        Ok(p) => p,
        Err(PlanError::NoPath { reason }) => {
            let why = tail_first
                .as_deref()
                .filter(|_| reason.contains("no turn"))
                .map_or(String::new(), |t| format!("; {t}"));
            eprintln!("{}: {reason}{why}", args.map.display());
            return Ok(ExitCode::from(1));
        }
        Err(e) => return Err(located(&file, e)),
    };
    let world = World::new(problem, map.planner.edge_error_m).map_err(|e| located(&file, e))?;

    let report = match plan(&world, &map.planner) {
        Ok(r) => r,
        Err(PlanError::NoPath { reason }) => {
            eprintln!("{}: no path found: {reason}", args.map.display());
            if let Some(why) = narrower_than_margin(&map, &world, reason.contains("budget")) {
                eprintln!("               {why}");
            }
            if let Some(svg_path) = &args.svg {
                svg::write_svg(svg_path, &world, None, None)?;
                eprintln!("drew the map without a path: {}", svg_path.display());
            }
            return Ok(ExitCode::from(1));
        }
        Err(e) => return Err(e.into()),
    };

    // Inside the envelope: when the coarse lattice's path holds a heading the vehicle
    // cannot (its arcs turn in 40 mm pieces), the fine lattice may find one it can.
    let mut report = report;
    let mut schedule = world
        .problem
        .turn_limits
        .as_ref()
        .map(|limits| SpeedSchedule::new(&report.path, &map.timing, limits));
    if matches!(schedule, Some(Err(PlanError::NoPath { .. })))
        && map.planner.lattice.coarse_first
        && report.path.planner == ipmc_plan::PlannerKind::HybridAStar
    {
        let mut fine = map.planner.clone();
        fine.lattice.coarse_first = false;
        if let Ok(r) = plan(&world, &fine) {
            let limits = world.problem.turn_limits.as_ref().expect("checked above");
            let s = SpeedSchedule::new(&r.path, &map.timing, limits);
            if s.is_ok() {
                println!("note:          the coarse lattice's path was refused inside the envelope; planned again on the fine lattice");
                report = r;
                schedule = Some(s);
            }
        }
    }
    print_report(&args.map, &map, &world, &report);
    let schedule = match schedule {
        Some(Ok(s)) => Some(s),
        Some(Err(PlanError::NoPath { reason })) => {
            eprintln!("{}: the plan is refused: {reason}", args.map.display());
            if let Some(svg_path) = &args.svg {
                svg::write_svg(svg_path, &world, Some(&report), None)?;
                eprintln!("drew the refused path: {}", svg_path.display());
            }
            return Ok(ExitCode::from(1));
        }
        Some(Err(e)) => return Err(located(&file, e)),
        None => None,
    };
    let refs = match &schedule {
        Some(s) => {
            print_schedule(s);
            s.references(&report.path, map.timing.sample_period_s)
        }
        None => discretize(&report.path, &map.timing).map_err(|e| located(&file, e))?,
    };
    if let Some(runs) = args.bench {
        bench(&world, &map, runs)?;
    }
    let cruise = refs.iter().map(|r| r.speed_ref_mps).fold(0.0, f64::max);
    println!(
        "references:    {} samples over {} s, cruise {:.2} mm/s (reachable {:.2} to {:.2} mm/s)",
        refs.len(),
        // To the millisecond: a stretched schedule ends at an arbitrary time.
        (refs.last().map_or(0.0, |r| r.t_s) * 1e3).round() / 1e3,
        cruise * 1e3,
        map.timing.speed_min_mps * 1e3,
        map.timing.speed_max_mps * 1e3
    );
    if let Some(out) = &args.out {
        write_csv(out, &args.map, &report, &refs)?;
        println!("csv:           {}", out.display());
    }
    let track_start = args
        .track_start
        .as_deref()
        .map(parse_track_start)
        .transpose()?;
    let tracked = match &scenario {
        Some(sc) => {
            crate::shutdown::install();
            let planned_s = refs.last().map_or(map.timing.time_span_s, |r| r.t_s);
            let opts = track::TrackOptions {
                tracking: map.tracking,
                // Path following may arrive late: the run ends at the goal, or after 30 %
                // more than the plan's time.
                duration_s: args.track_duration.unwrap_or(match map.tracking.mode {
                    TrackMode::Seed => planned_s,
                    TrackMode::Los => 1.3 * planned_s,
                }),
                schedule: schedule.clone(),
                out: args.track_out.clone(),
                rate_hz: args.track_rate_hz,
                map_path: args.map.clone(),
                profile: match &schedule {
                    Some(_) => None,
                    None => Some(
                        ipmc_plan::speed_profile(report.path.length_m(), &map.timing)
                            .map_err(|e| located(&file, e))?,
                    ),
                },
                speed_range_mps: (map.timing.speed_min_mps, map.timing.speed_max_mps),
                start: track_start,
                camera: match &args.track_camera {
                    Some(text) => {
                        let spec: ipmc_diagnose::measure::MeasureSpec = text
                            .parse()
                            .map_err(|e| anyhow::anyhow!("--track-camera {text}: {e}"))?;
                        let latency = args.camera_latency_s.unwrap_or(1.0 / spec.rate_hz);
                        Some((spec, latency))
                    }
                    None => None,
                },
                replan: replan_setup(args.replan, &map, &world, schedule.as_ref())?,
            };
            let run = track::run_tracking(sc, &world, &report.path, &refs, &opts)?;
            track::print_report(&run, &world);
            if let Some(p) = &args.track_out {
                println!("track csv:     {} ({} rows)", p.display(), run.rows.len());
            }
            if let Some(p) = &args.track_svg {
                crate::svg::save_svg(p, &track::tracking_figure(&run))?;
                println!("track svg:     {}", p.display());
            }
            Some(run)
        }
        None => None,
    };
    if let Some(svg_path) = &args.svg {
        svg::write_svg(svg_path, &world, Some(&report), tracked.as_ref())?;
        println!("svg:           {}", svg_path.display());
    }
    if tracked.as_ref().is_some_and(|r| r.interrupted) {
        return Err(anyhow::Error::new(crate::shutdown::Interrupted)
            .context("ipmc plan --track stopped by Ctrl-C; the part computed was written"));
    }
    Ok(ExitCode::SUCCESS)
}

/// `--replan`'s settings, or `None` without the flag; an error when the mode or the
/// missing envelope cannot replan.
fn replan_setup(
    on: bool,
    map: &MapConfig,
    world: &World,
    schedule: Option<&SpeedSchedule>,
) -> anyhow::Result<Option<track::ReplanSetup>> {
    if !on {
        return Ok(None);
    }
    if map.tracking.mode != TrackMode::Los {
        anyhow::bail!("--replan needs path following: drop `--track-mode seed` (the seed's scheme never looks at the position)");
    }
    let Some(s) = schedule else {
        anyhow::bail!("--replan plans inside the vehicle's envelope: drop --no-envelope");
    };
    Ok(Some(track::ReplanSetup {
        problem: world.problem.clone(),
        planner: map.planner.clone(),
        timing: map.timing.clone(),
        threshold_m: map.tracking.replan_cross_track_m,
        min_interval_s: map.tracking.replan_interval_s,
        pace_mps: s.length_m() / s.duration_s().max(1e-9),
    }))
}

/// When no path exists with the safety margin: does one exist without it? Then the
/// passages are narrower than the body plus the margin, which is the reason to report.
fn narrower_than_margin(map: &MapConfig, world: &World, budget: bool) -> Option<String> {
    let v = world.problem.vehicle;
    if v.safety_margin_m <= 0.0 {
        return None;
    }
    let mut bare = world.problem.clone();
    bare.vehicle.safety_margin_m = 0.0;
    let w = World::new(bare, map.planner.edge_error_m).ok()?;
    let r = plan(&w, &map.planner).ok()?;
    let swept = world.head_lead().map_or(String::new(), |h| {
        format!(
            ", the body swept over the head's lead into the turns (up to {:.1} deg at the tightest turn, +/-{:.1} deg wobble){}",
            h.lead_for(v.max_curvature_per_m()).to_degrees(),
            h.wobble_rad.to_degrees(),
            if h.limit_lead_rad > 0.0 {
                format!(
                    " and over the lead it keeps while a course offset is held (up to {:.1} deg with the bias at its limit)",
                    h.limit_lead_rad.to_degrees()
                )
            } else {
                String::new()
            }
        )
    });
    Some(format!(
        "reason: {} narrower than the body plus the margin ({:.1} mm wide + 2 x {:.1} mm{swept}); without the margin a path exists with {:.1} mm of clearance: lower vehicle.safety_margin_m to plan it, at the risk of touching",
        if budget {
            "within the search budget every way found was"
        } else {
            "every way through is"
        },
        v.width_m * 1e3,
        v.safety_margin_m * 1e3,
        r.clearance_m * 1e3
    ))
}
