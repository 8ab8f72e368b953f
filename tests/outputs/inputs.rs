//! Inputs that cannot hang a run and plain error messages: physical ranges checked with the
//! line, clipping reported, empty or malformed scenarios refused with the field and the
//! line, effects added from the command line.

use std::time::{Duration, Instant};

use super::{scenario_file, stderr_of};
use crate::util::{assert_contains, ipmc, repo_root, run, temp_dir};

#[test]
fn physical_ranges_are_checked_with_the_line_and_clipping_is_reported() {
    let dir = temp_dir("out-ranges");
    let f = scenario_file(
        &dir,
        "fast.yaml",
        "name: too fast\ninput:\n  kind: sine\n  amplitude_v: 4\n  frequency_hz: 1e300\nduration_s: 5\n",
    );
    let started = Instant::now();
    let (code, err) = stderr_of(ipmc().arg("simulate").arg(&f));
    assert!(started.elapsed() < Duration::from_secs(10), "the run hung");
    assert_eq!(code, Some(2), "{err}");
    assert_contains(&err, "fast.yaml:5");
    assert_contains(&err, "`input.frequency_hz`");
    assert_contains(&err, "1e300 Hz is above the 100 Hz");

    let f = scenario_file(&dir, "long.yaml", "name: long\nduration_s: 1e200\n");
    let (code, err) = stderr_of(ipmc().arg("simulate").arg(&f));
    assert_eq!(code, Some(2), "{err}");
    assert_contains(&err, "long.yaml:2");
    assert_contains(&err, "`duration_s`");
    let (code, err) = stderr_of(ipmc().args(["simulate", "--duration", "1e200"]));
    assert_eq!(code, Some(2), "{err}");
    assert_contains(&err, "--duration 1e200");

    let f = scenario_file(
        &dir,
        "loud.yaml",
        "name: loud\ninput:\n  kind: sine\n  amplitude_v: 1e308\nduration_s: 1\n",
    );
    let out = run(ipmc().arg("simulate").arg(&f).arg("--quiet"), true);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "warning: ");
    assert_contains(&err, "loud.yaml:4: `input.amplitude_v`");
    assert_contains(&err, "clipped to +/-5 V");
}

#[test]
fn an_empty_scenario_file_is_refused() {
    let dir = temp_dir("out-empty");
    for text in ["", "# only a comment\n\n"] {
        let f = scenario_file(&dir, "empty.yaml", text);
        let (code, err) = stderr_of(ipmc().arg("simulate").arg(&f));
        assert_eq!(code, Some(2), "{err}");
        assert_contains(&err, "empty.yaml: the scenario file is empty");
    }
}

#[test]
fn poor_messages_of_the_issue_name_the_field_the_line_and_say_it_plainly() {
    let dir = temp_dir("out-messages");
    // A number too large for a f64, given on the command line.
    let (_, err) = stderr_of(ipmc().args(["simulate", "--set", "input.amplitude_v=1e400"]));
    assert_contains(&err, "`input.amplitude_v`");
    assert_contains(&err, "`1e400` is too large for a number");
    assert!(!err.contains("expected f64"), "{err}");
    // A file that exists but is not text.
    let bin = dir.join("binary.yaml");
    std::fs::write(&bin, b"name: x\n\xff\xfe\x00\x01").unwrap();
    let (_, err) = stderr_of(ipmc().arg("simulate").arg(&bin));
    assert_contains(
        &err,
        "is not a text file ipmc can read: byte 0xff on line 2",
    );
    assert!(!err.contains("check the spelling"), "{err}");
    // A NaN cell is not called empty.
    let csv = dir.join("step.csv");
    let mut text = String::from("t_s,voltage_v,current_a\n");
    for k in 0..40 {
        let t = f64::from(k) * 0.01;
        let i = if k == 7 {
            "NaN".to_string()
        } else {
            format!("{}", 0.01 * (-t).exp())
        };
        text.push_str(&format!("{t},4,{i}\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let (_, err) = stderr_of(ipmc().args(["identify", "electrical"]).arg(&csv));
    assert_contains(&err, "step.csv:9: column `current_a` holds `NaN`");
    // Start on the goal.
    let table = std::fs::read_to_string(repo_root().join("scenarios/maps/table-7-1.yaml")).unwrap();
    let goal_line = table.lines().position(|l| l.starts_with("goal:")).unwrap() + 1;
    let same = table.replace(
        "goal: { x_m: 1.40, y_m: 0.260, heading_deg: -30 }",
        "goal: { x_m: 0.110, y_m: 0.040 }",
    );
    let map = scenario_file(&dir, "same.yaml", &same);
    let (code, err) = stderr_of(ipmc().arg("plan").arg(&map));
    assert_eq!(code, Some(2), "{err}");
    assert_contains(&err, &format!("same.yaml:{goal_line}"));
    assert_contains(&err, "`goal`");
    assert_contains(&err, "the goal is the start");
    // A negative number for an option reaches the option's own check.
    let (code, err) = stderr_of(ipmc().args(["simulate", "--duration", "-5"]));
    assert_eq!(code, Some(2), "{err}");
    assert_contains(
        &err,
        "--duration -5: the duration must be a positive number",
    );
    assert!(!err.contains("'-- -5'"), "{err}");
    // No Rust type names.
    let f = scenario_file(&dir, "types.yaml", "model: 3\n");
    let (_, err) = stderr_of(ipmc().arg("simulate").arg(&f));
    assert_contains(&err, "types.yaml:1");
    assert_contains(&err, "expected a section of `key: value` lines");
    assert!(!err.contains("struct"), "{err}");
    let f = scenario_file(&dir, "count.yaml", "model:\n  elements: -2\n");
    let (_, err) = stderr_of(ipmc().arg("simulate").arg(&f));
    assert_contains(&err, "count.yaml:2");
    assert!(
        !err.contains("usize") && !err.contains("u32") && !err.contains("i64"),
        "{err}"
    );
    // An unclosed list.
    let f = scenario_file(
        &dir,
        "open.yaml",
        "name: open list\ninput:\n  kind: schedule\n  segments: [1, 2\nduration_s: 5\n",
    );
    let (_, err) = stderr_of(ipmc().arg("simulate").arg(&f));
    assert_contains(&err, "open.yaml:4");
    assert_contains(&err, "`[` on line 4 is never closed");
}

#[test]
fn effects_are_added_from_the_command_line() {
    let plain = run(
        ipmc().args(["simulate", "--duration", "4", "--quiet"]),
        true,
    );
    let weak = run(
        ipmc().args([
            "simulate",
            "--duration",
            "4",
            "--quiet",
            "--effect",
            "moment_gain:factor=0.5",
        ]),
        true,
    );
    let appended = run(
        ipmc().args([
            "simulate",
            "--duration",
            "4",
            "--quiet",
            "--set",
            "effects[+]={kind: moment_gain, factor: 0.5}",
        ]),
        true,
    );
    let speed = |o: &std::process::Output| -> f64 {
        let s = String::from_utf8_lossy(&o.stdout).to_string();
        let rest = &s[s.find("mean ").unwrap() + 5..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    assert!(
        speed(&weak) < 0.8 * speed(&plain),
        "{} vs {}",
        speed(&weak),
        speed(&plain)
    );
    assert_eq!(speed(&weak), speed(&appended));
    let (code, err) = stderr_of(ipmc().args(["simulate", "--effect", "moment_gain:factor"]));
    assert_eq!(code, Some(2));
    assert_contains(&err, "is not field=value");
}
