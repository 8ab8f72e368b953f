//! End-to-end tests of `ipmc diagnose` and of `ipmc simulate --measure`: a record rendered
//! from a scenario with an effect is diagnosed from the scenario without it (JSON and HTML
//! reports), and bad input gets an error that names the file, the column and the fix.

use crate::util::*;

fn data(name: &str) -> std::path::PathBuf {
    repo_root().join("tests/data/diagnose").join(name)
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

/// Writes `csv` as `file` in a fresh directory, diagnoses it against `scenario`, expects
/// a failure and returns its stderr.
fn diagnose_fails(dir_name: &str, file: &str, csv: &str, scenario: &std::path::Path) -> String {
    let dir = temp_dir(dir_name);
    let p = dir.join(file);
    std::fs::write(&p, csv).expect("write");
    let out = run(
        ipmc()
            .args(["diagnose", "--scenario"])
            .arg(scenario)
            .arg("--real")
            .arg(&p),
        false,
    );
    stderr(&out)
}

#[test]
fn diagnose_help_has_examples() {
    let out = run(ipmc().args(["diagnose", "--help"]), true);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_contains(&text, "Examples:");
    assert_contains(&text, "--real");
    assert_contains(&text, "--effect-param");
    assert_contains(&text, "--validate");
}

#[test]
fn measured_record_names_the_withheld_yaw_damping() {
    let dir = temp_dir("diag-yaw");
    let out = run(
        ipmc()
            .arg("simulate")
            .arg(data("experiment-yaw-damping.yaml"))
            .arg("--out")
            .arg(dir.join("run.csv"))
            .args([
                "--measure",
                "camera:fps=3,noise_mm=0.5,offset_s=0.2,drop=0.02,seed=7",
                "--quiet",
            ]),
        true,
    );
    assert_contains(&String::from_utf8_lossy(&out.stdout), "run.measured.csv");
    let record = dir.join("run.measured.csv");
    let text = std::fs::read_to_string(&record).expect("record");
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap_or("");
    assert_eq!(header, "t_s,x_m,y_m,heading_rad");
    // 91 frames over 30 s at 3 fps, about 2 % dropped; stamped 0.2 s late.
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert!(rows.len() > 80 && rows.len() <= 91, "{}", rows.len());
    assert!(
        rows[0].starts_with("0.2,") || rows[0].starts_with("0.5"),
        "{}",
        rows[0]
    );
    let out = run(
        ipmc()
            .args(["diagnose", "--scenario"])
            .arg(data("experiment.yaml"))
            .arg("--real")
            .arg(&record)
            .arg("--json")
            .arg(dir.join("report.json"))
            .arg("--html")
            .arg(dir.join("report.html"))
            .args([
                "--candidates",
                "yaw_damping,tether_drag,head_drag_scale,moment_gain",
                "--jobs",
                "2",
            ]),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "verdict   yaw_damping");
    assert_contains(&stdout, "- kind: yaw_damping");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).expect("json"))
            .expect("valid json");
    assert_eq!(report["verdict"]["effect"], "yaw_damping");
    assert_eq!(report["verdict"]["effects"][0], "yaw_damping");
    let shrink = report["verdict"]["shrink_pct"].as_f64().unwrap_or(0.0);
    assert!(shrink > 80.0, "{shrink}");
    let ranking = report["ranking"].as_array().expect("ranking");
    assert_eq!(ranking[0]["effect"], "yaw_damping");
    for key in [
        "params",
        "heldout_gap_before",
        "heldout_gap_after",
        "confidence",
    ] {
        assert!(!ranking[0][key].is_null(), "ranking[0].{key}");
    }
    // The true quadratic coefficient was 4e-5 N m s^2/rad^2.
    let c2 = ranking[0]["params"]["quadratic_nms2_per_rad2"]
        .as_f64()
        .unwrap_or(0.0);
    assert!((c2 - 4e-5).abs() < 0.5e-5, "{c2}");
    for key in [
        "channels",
        "regimes",
        "coordinates",
        "frequencies",
        "whiteness",
    ] {
        assert!(report["localization"][key].is_array(), "localization.{key}");
    }
    // The frame check ran and found the camera's frame straight.
    assert_eq!(report["frame"]["turned"], false);
    assert!(
        report["frame"]["scenario"]["rotation_deg"].is_number(),
        "frame.scenario: {}",
        report["frame"]
    );
    // The report's cautions are in the text summary too (the pair search's evidence only
    // in the JSON).
    let caution = report["notes"].as_array().and_then(|notes| {
        notes
            .iter()
            .filter_map(|n| n.as_str())
            .find(|n| !n.starts_with("pair ") && !n.starts_with("joint fit"))
    });
    if let Some(n) = caution {
        assert_contains(&stdout, n);
    }
    let offset = report["alignment"]["offset_after_s"]
        .as_f64()
        .unwrap_or(0.0);
    assert!((offset - 0.2).abs() < 0.05, "{offset}");
    assert_contains(
        report["yaml_snippet"].as_str().unwrap_or(""),
        "kind: yaw_damping",
    );
    // The fits ran on the two worker threads asked for.
    assert_eq!(report["runtime"]["threads"], 2);
    assert!(report["runtime"]["simulations"].as_u64().unwrap_or(0) > 10);
    let html = std::fs::read_to_string(dir.join("report.html")).expect("html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.matches("<svg").count() >= 3, "plots inline");
    assert!(!html.contains("src=\"http"), "self-contained");
}

#[test]
fn record_without_time_column_is_refused() {
    let e = diagnose_fails(
        "diag-no-t",
        "bad.csv",
        "time,x_m\n0,0\n1,0.001\n2,0.002\n",
        &data("experiment.yaml"),
    );
    assert_contains(&e, "bad.csv");
    assert_contains(&e, "`t_s`");
}

#[test]
fn record_without_a_known_channel_is_refused() {
    let e = diagnose_fails(
        "diag-no-channel",
        "bad.csv",
        "t_s,temperature_c\n0,20\n1,20\n2,21\n3,21\n",
        &data("experiment.yaml"),
    );
    assert_contains(&e, "no usable channel");
    assert_contains(&e, "`x_m`");
}

#[test]
fn record_shorter_than_a_drive_period_is_refused() {
    let csv = "# a quarter of a 2 Hz period\nt_s,x_m,y_m\n\
               0,0,0\n0.1,0.0001,0\n0.2,0.0002,0\n0.25,0.0003,\n";
    let e = diagnose_fails("diag-short", "short.csv", csv, &data("experiment.yaml"));
    assert_contains(&e, "shorter than one drive period");
}

#[test]
fn head_channels_do_not_match_a_clamped_strip() {
    let mut csv = String::from("t_s,x_m,heading_rad\n");
    for k in 0..30 {
        csv.push_str(&format!("{},{},0\n", k as f64 / 3.0, 0.001 * k as f64));
    }
    let e = diagnose_fails(
        "diag-mismatch",
        "tank.csv",
        &csv,
        &repo_root().join("scenarios/cantilever-4v.yaml"),
    );
    assert_contains(&e, "channel `x_m` does not match the scenario");
    assert_contains(&e, "clamped strip");
}

#[test]
fn bad_effect_param_and_measure_spec_name_the_key() {
    let out = run(
        ipmc()
            .args(["diagnose", "--scenario"])
            .arg(data("experiment.yaml"))
            .arg("--real")
            .arg(data("experiment.yaml"))
            .args(["--effect-param", "wall_effect.distance_m=0.1"]),
        false,
    );
    let e = stderr(&out);
    assert_contains(&e, "`wall_effect` has no field `distance_m`");
    assert_contains(&e, "`offset_m`");
    let out = run(
        ipmc().args([
            "simulate",
            "--duration",
            "1",
            "--measure",
            "camera:fps=3,noise_ma=1",
        ]),
        false,
    );
    let e = stderr(&out);
    assert_contains(&e, "`noise_ma` is not a key of `camera`");
    assert_contains(&e, "noise_mm");
}

#[test]
fn scenario_effect_with_a_bad_value_is_located() {
    let dir = temp_dir("diag-bad-effect");
    let p = dir.join("s.yaml");
    std::fs::write(
        &p,
        "name: bad\nduration_s: 1\neffects:\n  - kind: moment_gain\n    factor: -2\n",
    )
    .expect("write");
    let out = run(ipmc().arg("simulate").arg(&p), false);
    let e = stderr(&out);
    assert_contains(&e, "effects[0].factor");
    let p2 = dir.join("s2.yaml");
    std::fs::write(
        &p2,
        "name: bad\nduration_s: 1\neffects:\n  - kind: yaw_dampin\n",
    )
    .expect("write");
    let out = run(ipmc().arg("simulate").arg(&p2), false);
    assert_contains(&stderr(&out), "yaw_damping");
}

#[test]
fn blocking_force_does_not_match_a_free_vehicle() {
    let mut csv = String::from("t_s,force_n\n");
    for k in 0..40 {
        csv.push_str(&format!("{},{}\n", k as f64 / 20.0, 1e-4));
    }
    let e = diagnose_fails(
        "diag-force-vehicle",
        "tank.csv",
        &csv,
        &data("experiment.yaml"),
    );
    assert_contains(&e, "channel `force_n` does not match the scenario");
    assert_contains(&e, "free vehicle");
    assert_contains(&e, "cantilever");
}

#[test]
fn time_going_backwards_names_the_line() {
    let e = diagnose_fails(
        "diag-t-backwards",
        "tank.csv",
        "# camera log\nt_s,x_m,y_m\n0.0,0,0\n0.5,0.001,0\n0.4,0.002,0\n1.0,0.003,0\n",
        &data("experiment.yaml"),
    );
    assert_contains(&e, "tank.csv");
    assert_contains(&e, "t_s");
    // The third data row is on line 5 of the file (after the comment and the header).
    assert_contains(&e, ":5");
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn isolability_refuses_a_bad_strength_and_a_missing_scenario_by_name() {
    let out = run(
        ipmc()
            .args(["diagnose", "--isolability"])
            .arg(repo_root().join("scenarios/vehicle-4v.yaml"))
            .args(["--strength", "0"]),
        false,
    );
    assert_contains(&stderr(&out), "--strength");
    let out = run(
        ipmc().args(["diagnose", "--isolability", "no-such-scenario.yaml"]),
        false,
    );
    assert_contains(&stderr(&out), "no-such-scenario.yaml");
}

/// `ipmc calibrate`: a baseline rendered from the experiment with the moment per volt 8 %
/// low is calibrated back (within 0.03), and the scenario written keeps the user's YAML
/// with the calibrated `effects:` entry added.
#[test]
fn calibrate_writes_the_scenario_with_the_fitted_moment_gain() {
    let dir = temp_dir("calibrate-moment");
    let base = std::fs::read_to_string(data("experiment.yaml")).expect("scenario");
    let truth = dir.join("truth.yaml");
    std::fs::write(
        &truth,
        format!("{base}effects:\n- kind: moment_gain\n  factor: 0.92\n"),
    )
    .expect("write");
    run(
        ipmc()
            .arg("simulate")
            .arg(&truth)
            .arg("--out")
            .arg(dir.join("run.csv"))
            .args([
                "--measure",
                "camera:fps=3,noise_mm=0.5,offset_s=0.3,drop=0.02,seed=5",
                "--quiet",
            ]),
        true,
    );
    let out_yaml = dir.join("calibrated.yaml");
    let out_json = dir.join("calibration.json");
    let out = run(
        ipmc()
            .args(["calibrate", "--scenario"])
            .arg(data("experiment.yaml"))
            .arg("--real")
            .arg(dir.join("run.measured.csv"))
            .args(["--only", "moment_gain", "--out"])
            .arg(&out_yaml)
            .arg("--json")
            .arg(&out_json),
        true,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_contains(&text, "moment_gain");
    assert_contains(&text, "fitted");
    let written = std::fs::read_to_string(&out_yaml).expect("calibrated scenario");
    // The user's file is kept, comments included, and the entry added.
    assert_contains(&written, "# The diagnosis experiment of the proof");
    assert_contains(&written, "name: diagnosis experiment (30 s)");
    assert_contains(&written, "kind: moment_gain");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_json).expect("json")).expect("parse");
    let value = json["parameters"][0]["value"].as_f64().expect("value");
    assert!((value - 0.92).abs() < 0.03, "calibrated factor {value}");
    assert!(json["gap_after"].as_f64().expect("gap") < 1.3, "{json}");
}

#[test]
fn calibrate_refuses_an_effect_that_is_not_a_base_parameter() {
    let out = run(
        ipmc()
            .args(["calibrate", "--scenario"])
            .arg(data("experiment.yaml"))
            .arg("--real")
            .arg(data("experiment.yaml"))
            .args(["--only", "yaw_damping"]),
        false,
    );
    assert_contains(&stderr(&out), "not a base parameter");
}
