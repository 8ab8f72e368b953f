//! End-to-end tests of `ipmc track` on rendered camera frames (no camera needed): frames of
//! an `ipmc simulate` run drawn by `ipmc_track::synth` through a tilted, distorting camera
//! (LED bloom, a lamp's glare, a dim reflection of the LEDs, sensor noise, the rear LED
//! covered for a few frames), calibrated by `ipmc track calibrate` from a rendered image of
//! the dot-grid sheet, tracked back to the record CSV; and rendered frames -> `ipmc track`
//! -> UDP -> `ipmc drive` against `ipmc emulate --pty`.

use std::path::{Path, PathBuf};
use std::process::Stdio;

use ipmc_track::synth::{CameraRig, Led, Renderer, Scene};
use ipmc_track::TrackerConfig;

use crate::util::{assert_contains, ipmc, run, temp_dir};

/// The vehicle geometry of the tests: the head's centre of mass 12 mm behind the LEDs'
/// midpoint (passed to the tracker in track.yaml).
fn geometry() -> TrackerConfig {
    TrackerConfig {
        com_forward_m: -0.012,
        ..TrackerConfig::default()
    }
}

/// A simulated run's `t_s, x_m, y_m, heading_rad`.
fn simulate(dir: &Path, duration_s: f64) -> Vec<[f64; 4]> {
    run(
        ipmc().current_dir(dir).args([
            "simulate",
            "--set",
            "input.bias_v=0.8",
            "--duration",
            &duration_s.to_string(),
            "--out",
            "sim.csv",
        ]),
        true,
    );
    let text = std::fs::read_to_string(dir.join("sim.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ct, cx, cy, ch) = (col("t_s"), col("x_m"), col("y_m"), col("heading_rad"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[ct], v[cx], v[cy], v[ch]]
        })
        .collect()
}

/// The run placed in the tank (rotated by 0.5 rad, started at (0.35, 0.30) m) and sampled
/// at `fps` by linear interpolation.
fn sample(run: &[[f64; 4]], fps: f64) -> Vec<[f64; 4]> {
    let (phi, x0, y0) = (0.5f64, 0.35, 0.30);
    let t_end = run.last().unwrap()[0];
    let mut out = Vec::new();
    let mut j = 0;
    for k in 0.. {
        let t = k as f64 / fps;
        if t > t_end {
            break;
        }
        while j + 2 < run.len() && run[j + 1][0] < t {
            j += 1;
        }
        let (a, b) = (run[j], run[j + 1]);
        let s = ((t - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
        let p: Vec<f64> = (1..4).map(|i| a[i] + s * (b[i] - a[i])).collect();
        out.push([
            t,
            x0 + phi.cos() * p[0] - phi.sin() * p[1],
            y0 + phi.sin() * p[0] + phi.cos() * p[1],
            p[2] + phi,
        ]);
    }
    out
}

/// Renders the grid sheet and calibrates from it with `ipmc track calibrate`.
fn calibrate(dir: &Path, r: &mut Renderer) -> PathBuf {
    let sheet = r.render_sheet(13, 9, 0.1, [0.15, 0.09], 0.012);
    std::fs::write(dir.join("grid.png"), sheet.to_png()).unwrap();
    let out = run(
        ipmc().current_dir(dir).args([
            "track",
            "calibrate",
            "--image",
            "grid.png",
            "--grid",
            "13x9",
            "--pitch-mm",
            "100",
            "--origin-mm",
            "150,90",
            "--distortion",
            "k1k2",
            "--out",
            "calib.yaml",
        ]),
        true,
    );
    assert_contains(&String::from_utf8_lossy(&out.stdout), "117 points");
    std::fs::write(dir.join("track.yaml"), "com_forward_m: -0.012\n").unwrap();
    dir.join("calib.yaml")
}

/// Writes frames `frames/frame_<ms>.png` of `truth`, hiding the rear LED in `covered`.
fn render_frames(dir: &Path, r: &mut Renderer, truth: &[[f64; 4]], covered: &[usize]) {
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    for (k, p) in truth.iter().enumerate() {
        let hidden = covered.contains(&k).then_some(Led::Rear);
        let f = r.render(p[1], p[2], p[3], hidden);
        let name = format!("frame_{:06}.png", (p[0] * 1e3).round() as u64);
        std::fs::write(frames.join(name), f.to_png()).unwrap();
    }
}

#[test]
fn track_recovers_a_simulated_run_from_rendered_frames() {
    let dir = temp_dir("track-accuracy");
    let truth = sample(&simulate(&dir, 30.0), 3.0);
    let mut r = Renderer::new(&CameraRig::lab_640x480(), Scene::default(), geometry(), 31);
    calibrate(&dir, &mut r);
    let covered: Vec<usize> = (40..44).collect();
    render_frames(&dir, &mut r, &truth, &covered);
    // One unreadable frame among them: reported, marked missing, tracking goes on.
    std::fs::write(dir.join("frames/frame_000500.png"), b"not a PNG").unwrap();
    let out = run(
        ipmc().current_dir(&dir).args([
            "track",
            "frames",
            "--calib",
            "calib.yaml",
            "--config",
            "track.yaml",
            "--time",
            "name:ms",
            "--out",
            "track.csv",
            "--overlay",
            "frame.svg",
            "--overlay-frame",
            "41",
        ]),
        true,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_contains(&stderr, "frame_000500.png (t = 0.5 s): missing: frame");
    assert_contains(&stderr, "no LED pair at the configured spacing");
    let svg = std::fs::read_to_string(dir.join("frame.svg")).unwrap();
    assert_contains(&svg, "missing: no LED pair");

    let text = std::fs::read_to_string(dir.join("track.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,x_m,y_m,heading_rad,confidence"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), truth.len() + 1, "one row per frame");
    let (mut se, mut hmax, mut n) = (0.0, 0.0f64, 0);
    let mut k = 0;
    for row in &rows {
        let t: f64 = row[0].parse().unwrap();
        if (t - 0.5).abs() < 1e-9 {
            assert_eq!(row[1..], ["", "", "", "0"], "the unreadable frame");
            continue;
        }
        let p = truth[k];
        assert!((t - p[0]).abs() < 1e-3);
        if covered.contains(&k) {
            assert_eq!(row[1..], ["", "", "", "0"], "covered frame {k}: {row:?}");
        } else {
            assert!(!row[1].is_empty(), "frame {k} at {t} s is missing");
            let v: Vec<f64> = row[1..].iter().map(|c| c.parse().unwrap()).collect();
            se += (v[0] - p[1]).powi(2) + (v[1] - p[2]).powi(2);
            let dh = (v[2] - p[3] + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            assert!(
                dh.abs() < 0.5,
                "frame {k}: front and back swapped ({dh} rad)"
            );
            hmax = hmax.max(dh.abs());
            assert!(v[3] > 0.05 && v[3] <= 1.0, "confidence {}", v[3]);
            n += 1;
        }
        k += 1;
    }
    let rms_mm = 1e3 * (se / n as f64).sqrt();
    eprintln!(
        "{n} frames: position RMS {rms_mm:.3} mm, heading max {:.3} deg",
        hmax.to_degrees()
    );
    assert!(rms_mm < 1.0, "position RMS {rms_mm} mm");
    assert!(
        hmax.to_degrees() < 1.0,
        "heading error {} deg",
        hmax.to_degrees()
    );
}

#[test]
fn collinear_calibration_points_are_refused_with_the_reason() {
    let dir = temp_dir("track-collinear");
    std::fs::write(
        dir.join("points.yaml"),
        "image_width_px: 640\nimage_height_px: 480\npoints:\n  - { pixel: [10, 10], world_m: [0.0, 0.0] }\n  - { pixel: [110, 12], world_m: [0.1, 0.0] }\n  - { pixel: [210, 13], world_m: [0.2, 0.0] }\n  - { pixel: [310, 15], world_m: [0.3, 0.0] }\n  - { pixel: [410, 16], world_m: [0.4, 0.0] }\n",
    )
    .unwrap();
    let out = run(
        ipmc()
            .current_dir(&dir)
            .args(["track", "calibrate", "--points", "points.yaml"]),
        false,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "world points lie on one line");
    assert_contains(&err, "points.yaml");
}

#[test]
fn rendered_frames_drive_the_emulated_vehicle_over_udp() {
    let dir = temp_dir("track-drive");
    let truth = sample(&simulate(&dir, 9.0), 3.0);
    let mut r = Renderer::new(&CameraRig::lab_640x480(), Scene::default(), geometry(), 32);
    calibrate(&dir, &mut r);
    render_frames(&dir, &mut r, &truth, &[]);
    let port = std::net::UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .unwrap()
        .port();
    let mut emu = ipmc()
        .args([
            "emulate",
            "--pty",
            "--physics",
            "surrogate",
            "--duration",
            "12",
        ])
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut reader = std::io::BufReader::new(emu.stdout.take().unwrap());
    let mut first = String::new();
    std::io::BufRead::read_line(&mut reader, &mut first).unwrap();
    // Keep draining the emulator's output so that it never blocks on a full pipe.
    std::thread::spawn(move || std::io::copy(&mut reader, &mut std::io::sink()));
    let pty = first
        .trim()
        .strip_prefix("PTY ")
        .expect("PTY line")
        .to_string();
    std::fs::write(
        dir.join("drive.yaml"),
        "name: track drive\npreset: autonomous\ninput:\n  kind: sine\n  amplitude_v: 3.5\n  frequency_hz: 2.0\nduration_s: 5\n",
    )
    .unwrap();
    let track = ipmc()
        .current_dir(&dir)
        .args([
            "track",
            "frames",
            "--calib",
            "calib.yaml",
            "--config",
            "track.yaml",
            "--time",
            "name:ms",
            "--realtime",
            "--udp",
            &port.to_string(),
            "--quiet",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = run(
        ipmc().current_dir(&dir).args([
            "drive",
            "drive.yaml",
            "--port",
            &pty,
            "--pose",
            &format!("udp:127.0.0.1:{port}"),
            "--out",
            "drive.csv",
            "--no-stdin",
            "--quiet",
        ]),
        true,
    );
    assert_contains(
        &String::from_utf8_lossy(&out.stdout),
        "the scenario's input schedule completed (completed)",
    );
    let tracked = track.wait_with_output().unwrap();
    assert!(
        tracked.status.success(),
        "{}",
        String::from_utf8_lossy(&tracked.stderr)
    );
    assert_contains(
        &String::from_utf8_lossy(&tracked.stdout),
        &format!("{} tracked, 0 missing", truth.len()),
    );
    let _ = emu.kill();
    let _ = emu.wait();

    // Every pose the drive logged is one of the rendered frames' poses, tracked to 1 mm.
    let log = std::fs::read_to_string(dir.join("drive.csv")).unwrap();
    let mut lines = log.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ce, cx, cy) = (col("event"), col("x_m"), col("y_m"));
    let poses: Vec<[f64; 2]> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[ce] == "pose")
        .map(|c| [c[cx].parse().unwrap(), c[cy].parse().unwrap()])
        .collect();
    assert!(
        poses.len() >= 12,
        "{} poses reached the drive in 5 s",
        poses.len()
    );
    for p in &poses {
        let d = truth
            .iter()
            .map(|q| (q[1] - p[0]).hypot(q[2] - p[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 1e-3,
            "pose {p:?} is {:.2} mm from every rendered pose",
            d * 1e3
        );
    }
}
