//! End-to-end tests of `ipmc simulate`.

use crate::util::*;

#[test]
fn help_lists_every_verb() {
    let out = run(ipmc().arg("--help"), true);
    let text = String::from_utf8_lossy(&out.stdout);
    for verb in [
        "simulate", "plan", "identify", "drive", "emulate", "diagnose", "sweep",
    ] {
        assert_contains(&text, verb);
    }
}

#[test]
fn simulate_help_has_examples() {
    let out = run(ipmc().args(["simulate", "--help"]), true);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_contains(&text, "Examples:");
    assert_contains(&text, "--set");
}

/// Reads a CSV written by ipmc: `#` comment lines, a header, numeric rows.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("read csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.trim().parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn default_scenario_writes_csv_with_units_and_a_summary() {
    let dir = temp_dir("sim-default");
    let csv = dir.join("run.csv");
    let out = run(
        ipmc()
            .args(["simulate", "--duration", "10", "--out"])
            .arg(&csv),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "tethered vehicle, 4 V");
    assert_contains(&stdout, "real time");
    assert_contains(&stdout, "mean");
    let (header, rows) = read_csv(&csv);
    assert_eq_lines(
        "t_s\nx_m\ny_m\nheading_rad\nspeed_mps\nvoltage_v\ntip_x_m\ntip_y_m\ncurrent_a\nmoment_nm\nyaw_rate_rad_s\ntip_body_x_m\ntip_body_y_m",
        &header.join("\n"),
    );
    // 50 Hz for 10 s, both ends included.
    assert_eq!(rows.len(), 501);
    assert!((rows[1][0] - 0.02).abs() < 1e-12);
    // The vehicle swims forward (+x) and the drive is the 4 V sine.
    let last = rows.last().unwrap();
    assert!(last[1] > 0.01, "x after 10 s: {}", last[1]);
    let vmax = rows.iter().map(|r| r[5]).fold(f64::MIN, f64::max);
    assert!((vmax - 4.0).abs() < 0.01, "peak voltage {vmax}");
}

#[test]
fn cantilever_scenario_writes_node_positions() {
    let dir = temp_dir("sim-cantilever");
    let csv = dir.join("tip.csv");
    let svg = dir.join("tip.svg");
    run(
        ipmc()
            .arg("simulate")
            .arg(repo_root().join("scenarios/cantilever-4v.yaml"))
            .args(["--duration", "5", "--out"])
            .arg(&csv)
            .arg("--svg")
            .arg(&svg),
        true,
    );
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header[..6].join(","),
        "t_s,voltage_v,current_a,moment_nm,tip_x_m,tip_y_m"
    );
    // Four elements: five nodes, root first at the origin.
    assert_eq!(header.len(), 6 + 10);
    let last = rows.last().unwrap();
    assert_eq!(last[6], 0.0);
    assert_eq!(last[7], 0.0);
    // Bends toward +y (the anode side) under +4 V, and the tip shortens in x.
    assert!(last[5] > 0.0 && last[4] < 0.045);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") || svg_text.starts_with("<?xml"));
}

#[test]
fn every_shipped_scenario_loads_and_runs_briefly() {
    let dir = repo_root().join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().map(|e| e == "yaml").unwrap_or(false) {
            run(
                ipmc()
                    .arg("simulate")
                    .arg(&path)
                    .args(["--duration", "0.5", "--quiet"]),
                true,
            );
            count += 1;
        }
    }
    assert!(count >= 6, "only {count} scenarios found");
}

#[test]
fn unknown_key_is_rejected_with_file_line_and_field() {
    let dir = temp_dir("sim-badkey");
    let path = dir.join("bad.yaml");
    std::fs::write(
        &path,
        "preset: tethered\nmodel:\n  fin:\n    lenght_m: 0.05\n",
    )
    .unwrap();
    let out = run(ipmc().arg("simulate").arg(&path), false);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "bad.yaml:4");
    assert_contains(&err, "model.fin");
    assert_contains(&err, "length_m");
}

#[test]
fn physical_validation_names_the_field_and_its_line() {
    let dir = temp_dir("sim-badvalue");
    let path = dir.join("neg.yaml");
    std::fs::write(
        &path,
        "model:\n  elements: 2\n  fin:\n    length_m: -0.04\n",
    )
    .unwrap();
    let out = run(ipmc().arg("simulate").arg(&path), false);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "model.fin.length_m");
    assert_contains(&err, "neg.yaml:4");
    assert_contains(&err, "positive");
}

#[test]
fn bad_overrides_and_missing_files_fail_cleanly() {
    let out = run(
        ipmc().args(["simulate", "--set", "model.elements=0"]),
        false,
    );
    assert_contains(&String::from_utf8_lossy(&out.stderr), "model.elements");
    let out = run(ipmc().args(["simulate", "--set", "model.elements"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "key.path=value");
    let out = run(ipmc().args(["simulate", "does-not-exist.yaml"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "does-not-exist.yaml");
    let out = run(ipmc().args(["simulate", "--duration=-3"]), false);
    assert_contains(&String::from_utf8_lossy(&out.stderr), "--duration");
}

#[test]
fn mcap_log_has_foxglove_channels_and_one_message_per_sample() {
    let dir = temp_dir("sim-mcap");
    let path = dir.join("run.mcap");
    run(
        ipmc()
            .args([
                "simulate",
                "--duration",
                "2",
                "--set",
                "output.sample_rate_hz=10",
                "--mcap",
            ])
            .arg(&path),
        true,
    );
    let bytes = std::fs::read(&path).expect("mcap written");
    let summary = mcap::Summary::read(&bytes)
        .expect("valid mcap")
        .expect("a finished file has a summary");
    let mut topics: Vec<(String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default();
            (c.topic.clone(), schema, c.message_encoding.clone())
        })
        .collect();
    topics.sort();
    let names: Vec<String> = topics
        .iter()
        .map(|t| format!("{} {} {}", t.0, t.1, t.2))
        .collect();
    assert_eq_lines(
        "/fin/shape foxglove.SceneUpdate json\n/tf foxglove.FrameTransform json\n/vehicle/pose foxglove.PoseInFrame json\n/vehicle/state ipmc.vehicle.state json",
        &names.join("\n"),
    );
    // 2 s at 10 Hz with both ends: 21 samples on each of the four topics.
    let stats = summary.stats.expect("statistics record");
    assert_eq!(stats.message_count, 4 * 21);
    let mut count = 0;
    for msg in mcap::MessageStream::new(&bytes).expect("stream") {
        let msg = msg.expect("message");
        assert_eq!(msg.log_time, msg.publish_time);
        let v: serde_json::Value = serde_json::from_slice(&msg.data).expect("json");
        if msg.channel.topic == "/vehicle/pose" {
            assert!(v["pose"]["position"]["x"].is_number());
            count += 1;
        }
    }
    assert_eq!(count, 21);
}

#[test]
fn closed_loop_scenario_writes_references_commands_and_metrics() {
    let dir = temp_dir("sim-closed-loop");
    let csv = dir.join("cl.csv");
    let out = run(
        ipmc()
            .arg("simulate")
            .arg(repo_root().join("scenarios/control-ch5.yaml"))
            .args(["--duration", "20", "--out"])
            .arg(&csv),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "closed-loop metrics (proportional)");
    assert_contains(&stdout, "coupling");
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header[header.len() - 4..].join(","),
        "speed_ref_mps,heading_ref_rad,amplitude_v,bias_v"
    );
    // The reference steps to 10 deg at 15 s and the controller turns the vehicle toward it.
    let last = rows.last().unwrap();
    let n = header.len();
    assert!((last[n - 3] - 10f64.to_radians()).abs() < 1e-9);
    assert!(last[3] > 5f64.to_radians(), "heading at 20 s: {}", last[3]);
    let metrics = std::fs::read_to_string(csv.with_extension("metrics.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&metrics).unwrap();
    assert_eq!(v["controller"], "proportional");
}

/// A closed-loop scenario (ch 5 laws, 12 s) with an `effects:` list, written to `dir`.
fn closed_loop_scenario_with_effects(
    dir: &std::path::Path,
    name: &str,
    effects: &str,
) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo_root().join("scenarios/control-ch5.yaml")).unwrap();
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, format!("{text}effects: {effects}\n")).unwrap();
    path
}

/// Column `name` of a CSV read by `read_csv`.
fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

#[test]
fn closed_loop_applies_the_scenario_effects() {
    let dir = temp_dir("sim-closed-loop-effects");
    let mut runs = Vec::new();
    for (name, effects) in [
        ("plain", "[]"),
        ("weak-moment", "[{kind: moment_gain, factor: 0.6}]"),
        (
            "coarse-pwm",
            "[{kind: pwm_drive, update_rate_hz: 10, bits: 3}]",
        ),
    ] {
        let scenario = closed_loop_scenario_with_effects(&dir, name, effects);
        let csv = dir.join(format!("{name}.csv"));
        run(
            ipmc()
                .arg("simulate")
                .arg(&scenario)
                .args(["--duration", "12", "--quiet", "--out"])
                .arg(&csv),
            true,
        );
        let (header, rows) = read_csv(&csv);
        let t = column(&header, &rows, "t_s");
        let late: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 8.0).collect();
        let mean = |c: &[f64]| late.iter().map(|&i| c[i]).sum::<f64>() / late.len() as f64;
        let amplitude = mean(&column(&header, &rows, "amplitude_v"));
        let speed = mean(&column(&header, &rows, "speed_mps"));
        runs.push((name, amplitude, speed, column(&header, &rows, "voltage_v")));
    }
    // A strip bending less per volt: the speed loop of eq 5.2 asks for a larger amplitude.
    let (plain, weak) = (&runs[0], &runs[1]);
    assert!(
        weak.1 > plain.1 + 0.1,
        "amplitude over 8-12 s: {:.3} V with moment x0.6, {:.3} V without",
        weak.1,
        plain.1
    );
    // The firmware's 10 Hz, 3-bit PWM reaches the fin in closed loop too: its voltage
    // record differs from the ideal sine drive by a good fraction of a volt.
    let pwm = &runs[2];
    let n = plain.3.len().min(pwm.3.len());
    let mean_diff = (0..n).map(|i| (plain.3[i] - pwm.3[i]).abs()).sum::<f64>() / n as f64;
    assert!(
        mean_diff > 0.1,
        "mean voltage difference with the PWM drive {mean_diff} V"
    );
}

#[test]
fn mrac_scenario_tracks_in_closed_loop() {
    let dir = temp_dir("sim-closed-loop-mrac");
    let csv = dir.join("mrac.csv");
    let out = run(
        ipmc()
            .arg("simulate")
            .arg(repo_root().join("scenarios/control-mrac.yaml"))
            .args(["--duration", "30", "--out"])
            .arg(&csv),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "closed-loop metrics (mrac)");
    let (header, rows) = read_csv(&csv);
    let t = column(&header, &rows, "t_s");
    let heading = column(&header, &rows, "heading_rad");
    let late: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 25.0).collect();
    let h = late.iter().map(|&i| heading[i]).sum::<f64>() / late.len() as f64;
    assert!(
        (h.to_degrees() - 10.0).abs() < 0.5,
        "mean heading over 25-30 s: {} deg",
        h.to_degrees()
    );
    let metrics = std::fs::read_to_string(csv.with_extension("metrics.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&metrics).unwrap();
    assert_eq!(v["controller"], "mrac");
}

#[test]
fn bad_controller_configurations_fail_with_the_scenario_and_the_fix() {
    let dir = temp_dir("sim-closed-loop-bad");
    std::fs::write(
        dir.join("no-heading.yaml"),
        "description: the bias does not move the heading\n\
         g11: { num: [0.002176], den: [12.3, 7.8955, 1.0] }\n\
         g12: { num: [-0.00094248, 0.0], den: [1.0, 0.5, 0.3948] }\n\
         g21: { num: [0.0], den: [1.0] }\n\
         g22: { num: [0.0], den: [1.0] }\n",
    )
    .unwrap();
    let base = std::fs::read_to_string(repo_root().join("scenarios/control-ch5.yaml")).unwrap();
    for (name, controller, expected) in [
        (
            "unknown-plant",
            "{kind: mrac, plant: seed-eq-9}",
            "unknown plant `seed-eq-9`",
        ),
        ("singular-b-o", "{kind: mrac, plant: no-heading.yaml}", "singular"),
        (
            "improper-q",
            "{kind: decoupling, plant: seed-eq-8.2, speed_response: {transfer_function: {num: [1], den: [1, 1]}}}",
            "not proper",
        ),
    ] {
        let text = base.replace("controller:\n  kind: proportional", &format!("controller: {controller}"));
        assert!(text.contains(controller), "the scenario template changed");
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, text).unwrap();
        let out = run(
            ipmc().arg("simulate").arg(&path).args(["--duration", "1"]),
            false,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_contains(&stderr, &format!("{name}.yaml"));
        assert_contains(&stderr, "`controller:` section");
        assert_contains(&stderr, expected);
    }
}
