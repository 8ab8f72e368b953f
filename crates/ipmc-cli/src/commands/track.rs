//! `ipmc track`: the vehicle's pose from the overhead camera's two LEDs (seed ch 4.5-4.6,
//! 6.4), frame by frame, into a record CSV that `ipmc diagnose` and `ipmc identify` read
//! and a live UDP stream that `ipmc drive --pose udp:` reads. `ipmc track calibrate` makes
//! the camera model; `ipmc track bench` measures the speed. The tracking itself is
//! `ipmc_track`; this module reads the frames and files, paces, prints and sends.

mod bench;
mod calibrate;
mod output;
mod source;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use ipmc_track::{overlay_svg, Calibration, Tracker, TrackerConfig};

use self::output::{Outputs, Summary};
use self::source::{Source, TimeSpec};

const AFTER_HELP: &str = "\
Examples:
  ipmc track calibrate --image grid.png --grid 9x7 --pitch-mm 100 --out calib.yaml
  ipmc track frames/ --calib calib.yaml --time name:ms --out run.csv
  ipmc track camera:/dev/video0 --calib calib.yaml --udp 5005     # then: ipmc drive S.yaml --port DEV --pose udp:5005
  ffmpeg -i run.mp4 -f mjpeg - | ipmc track mjpeg:- --calib calib.yaml --time fps:30 --out run.csv
  ipmc track frames/ --calib calib.yaml --overlay check.svg --overlay-frame 10
  ipmc track bench

Sources: a folder of .png/.jpg frames (sorted by name; --time fps:N (default 3, the seed's
camera), name:s|ms|us (the last number in the file name), index:FILE.csv with `file,t_s`),
an .mjpeg file, mjpeg:- (standard input), mjpeg:http://HOST:PORT/PATH, camera:/dev/videoN.

Outputs: --out writes `t_s,x_m,y_m,heading_rad,confidence`, one row per frame; a frame without
a clear LED pair has empty x_m, y_m, heading_rad and confidence 0 (never a made-up pose).
--udp sends `t_s,x_m,y_m,heading_rad` per tracked frame (t_s = capture time) and a `# missing`
comment line for a lost one. The LED geometry and detector settings: --config track.yaml
(docs/track.md lists every field and its default).";

/// `ipmc track` arguments.
#[derive(Debug, clap::Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = AFTER_HELP
)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Sub>,
    /// Frames: FOLDER, FILE.mjpeg, mjpeg:-, mjpeg:http://HOST:PORT/PATH or camera:/dev/videoN.
    #[arg(required = true)]
    source: Option<String>,
    /// Calibration YAML from `ipmc track calibrate`.
    #[arg(long, value_name = "FILE", required = true)]
    calib: Option<PathBuf>,
    /// Tracker settings YAML (LED spacing and colours, centre-of-mass offset, detector).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Frame times: fps:N, name:s|ms|us, index:FILE.csv, clock (arrival; live sources).
    #[arg(long, value_name = "SPEC")]
    time: Option<TimeSpec>,
    /// Record CSV `t_s,x_m,y_m,heading_rad,confidence`.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Send poses as UDP datagrams to [ADDR:]PORT (loopback when only a port is given).
    #[arg(long, value_name = "[ADDR:]PORT")]
    udp: Option<String>,
    /// Play recorded frames at their capture times (for feeding `ipmc drive` from a recording).
    #[arg(long)]
    realtime: bool,
    /// Write an SVG of one frame with the detection drawn over it.
    #[arg(long, value_name = "FILE.svg")]
    overlay: Option<PathBuf>,
    /// Which frame (0-based) the overlay shows.
    #[arg(long, value_name = "N", default_value_t = 0)]
    overlay_frame: usize,
    /// LED centre-to-centre spacing, mm (overrides the config; default 40).
    #[arg(long, value_name = "MM")]
    led_spacing_mm: Option<f64>,
    /// Both LEDs the same colour: front/back from continuity and the direction of travel.
    #[arg(long)]
    identical_leds: bool,
    /// Print only the summary.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, clap::Subcommand)]
enum Sub {
    /// Camera model of the tank plane from the grid sheet's image or from point pairs.
    Calibrate(calibrate::Args),
    /// Tracking speed and frame-to-UDP latency on rendered 640x480 frames.
    Bench(bench::Args),
}

/// Runs `ipmc track`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Some(Sub::Calibrate(a)) => return calibrate::run(a),
        Some(Sub::Bench(a)) => return bench::run(a),
        None => {}
    }
    let (Some(spec), Some(calib_path)) = (args.source.as_deref(), args.calib.as_ref()) else {
        anyhow::bail!("give a frame source and --calib FILE (see ipmc track --help)");
    };
    let calib: Calibration = crate::yaml::load_yaml(calib_path)?;
    let camera = calib
        .camera()
        .with_context(|| format!("{}", calib_path.display()))?;
    let mut cfg: TrackerConfig = match &args.config {
        Some(p) => crate::yaml::load_yaml(p)?,
        None => TrackerConfig::default(),
    };
    if let Some(mm) = args.led_spacing_mm {
        cfg.led_spacing_m = mm * 1e-3;
    }
    if args.identical_leds {
        cfg.rear_led = cfg.front_led;
    }
    let mut tracker = Tracker::new(cfg, camera).context("tracker settings")?;
    let mut src = Source::open(spec, args.time.as_ref())?;
    let mut out = Outputs::open(args.out.as_deref(), args.udp.as_deref())?;
    crate::shutdown::install();
    let realtime = args.realtime && !src.is_live();
    let mut summary = Summary::default();
    let started = Instant::now();
    let mut first_t: Option<f64> = None;
    let mut index = 0usize;
    let mut busy = Duration::ZERO;
    while let Some(item) = src.next_item()? {
        if crate::shutdown::requested() {
            break;
        }
        if realtime {
            let t0 = *first_t.get_or_insert(item.t_s);
            let due = Duration::from_secs_f64((item.t_s - t0).max(0.0));
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        let arrived = if realtime {
            Instant::now()
        } else {
            item.arrived
        };
        let work = Instant::now();
        let frame = item.frame.and_then(|f| {
            calib
                .check_size(f.width, f.height, &item.name)
                .map(|_| f)
                .map_err(|e| e.to_string())
        });
        match frame {
            Err(reason) => {
                out.missing(item.t_s, "unreadable")?;
                summary.missing(&item.name, item.t_s, "unreadable", &reason, args.quiet);
            }
            Ok(frame) => {
                let result = tracker.process(&frame, item.t_s);
                match &result.pose {
                    Ok(p) => {
                        out.pose(item.t_s, p)?;
                        summary.tracked(p, arrived.elapsed());
                    }
                    Err(m) => {
                        out.missing(item.t_s, m.kind())?;
                        summary.missing(&item.name, item.t_s, m.kind(), &m.to_string(), args.quiet);
                    }
                }
                if index == args.overlay_frame {
                    if let Some(path) = &args.overlay {
                        let svg = overlay_svg(&frame, &result, tracker.camera(), None, &item.name);
                        std::fs::write(path, svg)
                            .with_context(|| format!("writing the overlay {}", path.display()))?;
                    }
                }
            }
        }
        busy += work.elapsed();
        index += 1;
        if index.is_multiple_of(100) {
            out.flush()?;
        }
    }
    out.flush()?;
    summary.print(index, busy, out.describe());
    if crate::shutdown::requested() {
        return Err(crate::shutdown::Interrupted.into());
    }
    if args.overlay.is_some() && index <= args.overlay_frame {
        anyhow::bail!(
            "--overlay-frame {}: the source had only {index} frame(s)",
            args.overlay_frame
        );
    }
    Ok(ExitCode::SUCCESS)
}
