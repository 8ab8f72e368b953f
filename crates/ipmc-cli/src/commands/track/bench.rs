//! `ipmc track bench`: how fast the tracker runs on one core, on rendered 640x480 frames of
//! the vehicle crossing the tank (LEDs with bloom, glare, reflection, sensor noise): frames
//! per second of detection and pose alone, of JPEG decoding plus tracking, and the latency
//! from a frame's bytes in hand to its UDP datagram sent, all measured in one run. Speeds
//! are given by the benchmarking thread's CPU time (`/proc/thread-self/schedstat`, which
//! does not count the time other processes take the core away) and by wall time.

use std::net::UdpSocket;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use ipmc_track::synth::{CameraRig, Renderer, Scene};
use ipmc_track::{Frame, Tracker, TrackerConfig};

use crate::commands::bench::{thread_cpu_time, timed};

/// `ipmc track bench` arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Frames rendered (each is tracked once per round).
    #[arg(long, default_value_t = 200)]
    frames: usize,
    /// Rounds; the best round is reported.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.frames > 0 && args.rounds > 0,
        "--frames and --rounds must be positive"
    );
    let rig = CameraRig::lab_640x480();
    let cfg = TrackerConfig::default();
    let mut renderer = Renderer::new(&rig, Scene::default(), cfg.clone(), 1);
    eprintln!("rendering {} frames of 640x480 ...", args.frames);
    let frames: Vec<Frame> = (0..args.frames)
        .map(|k| {
            let s = k as f64 / args.frames as f64;
            let heading = 0.4 + 1.5 * s;
            renderer.render(0.3 + 0.8 * s, 0.3 + 0.4 * s * s, heading, None)
        })
        .collect();
    let jpegs: Vec<Vec<u8>> = frames.iter().map(Frame::to_jpeg).collect();
    let camera = renderer.camera().clone();
    let sink = UdpSocket::bind("127.0.0.1:0")?;
    let to = sink.local_addr()?;
    let sock = UdpSocket::bind("127.0.0.1:0")?;
    let mut best = [(Duration::MAX, Duration::MAX); 2];
    let keep = |b: &mut (Duration, Duration), wall: Duration, cpu: Option<Duration>| {
        b.0 = b.0.min(wall);
        b.1 = b.1.min(cpu.unwrap_or(wall));
    };
    let mut latencies = Vec::new();
    let mut tracked = 0;
    for round in 0..args.rounds {
        let mut tracker = Tracker::new(cfg.clone(), camera.clone())?;
        let (n_ok, wall, cpu) = timed(|| {
            frames
                .iter()
                .enumerate()
                .filter(|(k, f)| tracker.process(f, *k as f64 / 30.0).pose.is_ok())
                .count()
        });
        tracked = n_ok;
        keep(&mut best[0], wall, cpu);
        let mut tracker = Tracker::new(cfg.clone(), camera.clone())?;
        let (lat, wall, cpu) = timed(|| -> anyhow::Result<Vec<Duration>> {
            let mut lat = Vec::with_capacity(jpegs.len());
            for (k, j) in jpegs.iter().enumerate() {
                let t0 = Instant::now();
                let f = Frame::decode(j, "bench")?;
                let r = tracker.process(&f, k as f64 / 30.0);
                if let Ok(p) = r.pose {
                    let line = format!("{},{},{},{}\n", r.t_s, p.x_m, p.y_m, p.heading_rad);
                    sock.send_to(line.as_bytes(), to)?;
                }
                lat.push(t0.elapsed());
            }
            Ok(lat)
        });
        let lat = lat?;
        keep(&mut best[1], wall, cpu);
        if round == 0 {
            latencies = lat;
        }
    }
    latencies.sort();
    let n = args.frames as f64;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "ipmc track bench: {} frames 640x480, {} tracked, best of {} rounds, one thread",
        args.frames, tracked, args.rounds
    );
    let clock = if thread_cpu_time().is_some() {
        "thread CPU"
    } else {
        "wall (no CPU clock)"
    };
    for (label, (wall, cpu)) in ["detect + pose       ", "JPEG decode + track "]
        .iter()
        .zip(best)
    {
        println!(
            "  {label} {:>7.0} frames/s by {clock} time ({:.3} ms per frame), {:.0} frames/s by wall time",
            n / cpu.as_secs_f64(),
            1e3 * cpu.as_secs_f64() / n,
            n / wall.as_secs_f64()
        );
    }
    println!(
        "  latency JPEG in hand -> UDP datagram sent (wall): median {:.3} ms, 99th percentile {:.3} ms",
        latencies[latencies.len() / 2].as_secs_f64() * 1e3,
        latencies[(latencies.len() * 99 / 100).min(latencies.len() - 1)].as_secs_f64() * 1e3
    );
    println!(
        "  load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    Ok(ExitCode::SUCCESS)
}
