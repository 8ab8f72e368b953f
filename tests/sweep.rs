//! End-to-end tests of `ipmc sweep`: a small grid of open-loop runs of the embedded vehicle,
//! the CSV and SVG outputs, the A_ss(v_ref) fit, and the errors for bad ranges.

use crate::util::{assert_contains, ipmc, run, temp_dir};

#[test]
fn small_map_writes_csv_svg_and_fits_a_ss() {
    let dir = temp_dir("sweep-map");
    let csv = dir.join("map.csv");
    let svg = dir.join("map.svg");
    let out = run(
        ipmc()
            .args([
                "sweep",
                "--amplitude",
                "2:4:3",
                "--bias",
                "0:0.5:2",
                "--duration",
                "6",
                "--degree",
                "1",
                "--out",
            ])
            .arg(&csv)
            .arg("--svg")
            .arg(&svg),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "A_ss(v) fitted at B = 0 V");
    assert_contains(&stdout, "steady_amplitude:");
    let text = std::fs::read_to_string(&csv).expect("map.csv");
    assert_contains(
        &text,
        "amplitude_v,bias_v,mean_speed_mps,net_speed_mps,speed_ripple_mps,heading_rate_rad_s",
    );
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("amplitude_v"))
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 6);
    // The speed grows with the amplitude at zero bias (fig 5.2).
    let zero_bias: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 0.0).collect();
    assert!(
        zero_bias[0][2] < zero_bias[1][2] && zero_bias[1][2] < zero_bias[2][2],
        "{zero_bias:?}"
    );
    // A bias turns the vehicle: the yaw rate at B = 0.5 V differs from the one at 0 V.
    let biased: Vec<&Vec<f64>> = rows.iter().filter(|r| r[1] == 0.5).collect();
    assert!(
        (biased[1][5] - zero_bias[1][5]).abs() > 1e-4,
        "{biased:?} vs {zero_bias:?}"
    );
    let svg_text = std::fs::read_to_string(&svg).expect("map.svg");
    assert_contains(&svg_text, "steady speed (fig 5.2)");
    assert_contains(&svg_text, "A_ss(v_ref)");
}

#[test]
fn bad_ranges_are_explained() {
    let out = run(ipmc().args(["sweep", "--amplitude", "2:4"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "start:stop:count");
    let out = run(ipmc().args(["sweep", "--amplitude", "2:9:3"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "outside 0..5 V");
}

/// SIGTERM (and Ctrl-C) in the middle of a long sweep: the points already running finish,
/// no new one starts, the map of the finished points is written with its header and a
/// sidecar that says it is partial, and the exit code is 128 + the signal.
fn sweep_stopped_by(signal: &str, code: i32) {
    use std::io::Read;
    use std::process::{Command, Stdio};
    use std::sync::{Arc, Mutex};
    use std::time::{Duration, Instant};

    let dir = temp_dir(&format!("sweep-{signal}"));
    let csv = dir.join("map.csv");
    // 3600 points of 5 s each: a minute or more on two cores, so the signal comes mid-run.
    let mut child = ipmc()
        .args([
            "sweep",
            "--amplitude",
            "0.5:5:60",
            "--bias=-1:1:60",
            "--duration",
            "5",
            "--out",
        ])
        .arg(&csv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sweep");
    let stderr = Arc::new(Mutex::new(String::new()));
    let reader = {
        let stderr = stderr.clone();
        let mut pipe = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                stderr
                    .lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        })
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while !stderr.lock().unwrap().contains("sweeping 3600 points") {
        assert!(Instant::now() < deadline, "the sweep did not start");
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "the sweep ended early ({status}): {}",
                stderr.lock().unwrap()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // A point takes some 50 ms: after 2 s some have finished, far from all 3600.
    std::thread::sleep(Duration::from_secs(2));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let stopped = Instant::now();
    let out = child.wait_with_output().expect("sweep output");
    reader.join().unwrap();
    assert!(stopped.elapsed() < Duration::from_secs(20), "slow to stop");
    let err = stderr.lock().unwrap().clone();
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert_contains(&err, "the map of those was written");

    let text = std::fs::read_to_string(&csv).expect("the partial map.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("amplitude_v,bias_v,mean_speed_mps,net_speed_mps,speed_ripple_mps,heading_rate_rad_s"),
        "the header is the first line"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().expect("a number in every cell"))
                .collect()
        })
        .collect();
    assert!(!rows.is_empty(), "some points finished before the signal");
    assert!(
        rows.len() < 3600,
        "the sweep stopped early: {} rows",
        rows.len()
    );
    assert!(rows
        .iter()
        .all(|r| r.len() == 6 && r.iter().all(|v| v.is_finite())));
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("map.meta.json")).expect("the sidecar"),
    )
    .expect("the sidecar is JSON");
    assert_eq!(meta["rows"], rows.len());
    assert_eq!(meta["partial"]["points_done"], rows.len());
    assert_eq!(meta["partial"]["points_planned"], 3600);
}

#[test]
fn sigterm_and_ctrl_c_stop_a_sweep_and_keep_the_finished_points() {
    sweep_stopped_by("TERM", 143);
    sweep_stopped_by("INT", 130);
}
