//! End-to-end tests of what a researcher meets first: CSVs that pandas reads (header on
//! the first line, metadata in a sidecar), numbers in their shortest form, outputs of one
//! verb read by another, inputs that cannot hang a run, signals that stop it cleanly, plain
//! error messages, the shell integration and the examples of `--help`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{assert_contains, ipmc, repo_root, run, temp_dir};

fn stderr_of(cmd: &mut Command) -> (Option<i32>, String) {
    let out = cmd.output().expect("spawn ipmc");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// A CSV as a strict reader (pandas, polars) sees it: the first line is the header, every
/// other line has as many cells, every cell is empty or a number.
fn strict_csv(path: &Path) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::to_string)
        .collect();
    assert!(
        header.iter().all(|h| !h.starts_with('#') && !h.is_empty()),
        "{}: first line is not a header: {header:?}",
        path.display()
    );
    let rows: Vec<Vec<Option<f64>>> = lines
        .map(|l| {
            let cells: Vec<Option<f64>> = l
                .split(',')
                .map(|c| {
                    (!c.is_empty()).then(|| {
                        c.parse::<f64>()
                            .unwrap_or_else(|_| panic!("{}: cell `{c}` in `{l}`", path.display()))
                    })
                })
                .collect();
            assert_eq!(cells.len(), header.len(), "{}: `{l}`", path.display());
            cells
        })
        .collect();
    (header, rows)
}

fn sidecar(csv: &Path) -> serde_json::Value {
    let name = csv
        .file_name()
        .unwrap()
        .to_string_lossy()
        .replace(".csv", ".meta.json");
    let path = csv.with_file_name(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("sidecar JSON")
}

#[test]
fn csv_outputs_start_with_their_header_and_keep_metadata_in_a_sidecar() {
    let dir = temp_dir("out-header");
    let root = repo_root();
    let sim = dir.join("run.csv");
    run(
        ipmc()
            .args(["simulate", "--duration", "2", "--quiet", "--out"])
            .arg(&sim)
            .args(["--measure", "camera:fps=5,noise_mm=0.5,seed=3"])
            .args(["--mcap"])
            .arg(dir.join("run.mcap")),
        true,
    );
    let plan = dir.join("refs.csv");
    run(
        ipmc()
            .arg("plan")
            .arg(root.join("scenarios/maps/table-7-1.yaml"))
            .arg("--no-envelope")
            .arg("--out")
            .arg(&plan),
        true,
    );
    let map = dir.join("map.csv");
    run(
        ipmc()
            .arg("sweep")
            .arg(root.join("scenarios/vehicle-4v.yaml"))
            .args([
                "--amplitude",
                "3:4:2",
                "--bias",
                "0:0:1",
                "--duration",
                "4",
                "--out",
            ])
            .arg(&map),
        true,
    );
    for csv in [&sim, &dir.join("run.measured.csv"), &plan, &map] {
        let (header, rows) = strict_csv(csv);
        assert_eq!(
            header[0],
            if csv == &map { "amplitude_v" } else { "t_s" },
            "{header:?}"
        );
        assert!(!rows.is_empty(), "{}", csv.display());
        let meta = sidecar(csv);
        assert_eq!(meta["complete"], true, "{meta}");
        assert_eq!(meta["rows"], rows.len(), "{meta}");
        assert_eq!(meta["columns"].as_array().unwrap().len(), header.len());
        assert!(
            meta["command"].as_str().unwrap().starts_with("ipmc "),
            "{meta}"
        );
        assert!(meta["ipmc_version"].is_string());
    }
    let meta = sidecar(&sim);
    assert_eq!(meta["columns"][4]["name"], "speed_mps");
    assert_eq!(meta["columns"][4]["unit"], "m/s");
    assert_eq!(meta["solver"]["method"], "rosenbrock", "{meta}");
    assert!(
        meta["summary"]["mean_speed_mps"].as_f64().unwrap() > 0.0,
        "{meta}"
    );
    assert!(meta["effects"].is_array());
    // The same provenance is in the MCAP file's metadata.
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut names = Vec::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, index).expect("a metadata record");
        if m.name == "run" {
            assert!(
                m.metadata["solver"].contains("rosenbrock"),
                "{:?}",
                m.metadata
            );
            assert!(m.metadata.contains_key("ipmc_version"));
        }
        names.push(m.name);
    }
    assert!(names.contains(&"run".to_string()), "{names:?}");
}

#[test]
fn numbers_are_written_in_their_shortest_round_trip_form() {
    let dir = temp_dir("out-numbers");
    let csv = dir.join("run.csv");
    run(
        ipmc()
            .args(["simulate", "--duration", "1", "--quiet", "--out"])
            .arg(&csv),
        true,
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    for cell in text.lines().skip(1).flat_map(|l| l.split(',')) {
        let v: f64 = cell.parse().unwrap();
        let plain = format!("{v}");
        let exp = format!("{v:e}");
        assert_eq!(
            cell.len(),
            plain.len().min(exp.len()),
            "`{cell}` is not the shortest"
        );
        assert!(!cell.starts_with("0.0000"), "{cell}");
    }
}

#[test]
fn a_rendered_force_and_current_record_is_read_by_identify_moment() {
    let dir = temp_dir("out-chain");
    let scen = repo_root().join("scenarios/cantilever-4v.yaml");
    run(
        ipmc()
            .arg("simulate")
            .arg(&scen)
            .args([
                "--quiet",
                "--measure",
                "force",
                "--measure",
                "current",
                "--out",
            ])
            .arg(dir.join("bench.csv")),
        true,
    );
    let record = dir.join("bench.measured.csv");
    let (header, rows) = strict_csv(&record);
    assert!(header.contains(&"force_n".to_string()) && header.contains(&"current_a".to_string()));
    // The instruments sample at their own rates, so some cells are empty...
    assert!(rows.iter().any(|r| r.iter().any(Option::is_none)));
    // ...and identify moment still reads the record, current included.
    let out = run(
        ipmc()
            .args(["identify", "moment"])
            .arg(&record)
            .args(["--length-m", "0.045"]),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "RC constants from the current_a column");
    assert_contains(&stdout, "k_u_nm_per_c");
    assert_contains(
        &String::from_utf8_lossy(&out.stderr),
        "rows where t_s, voltage_v, force_n all have a value",
    );
}

fn scenario_file(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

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

/// Sends `signal` to a long `simulate` once it has started writing, and checks the stop:
/// the exit code, the message, and a CSV that holds the rows computed so far.
fn stopped_by(signal: &str, code: i32) {
    let dir = temp_dir(&format!("out-{signal}"));
    let csv = dir.join("long.csv");
    let child = ipmc()
        .args(["simulate", "--duration", "3000", "--quiet", "--out"])
        .arg(&csv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::fs::metadata(&csv).map(|m| m.len()).unwrap_or(0) < 20_000 {
        assert!(Instant::now() < deadline, "the run wrote nothing");
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let stopped = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(stopped.elapsed() < Duration::from_secs(10), "slow to stop");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert_contains(&err, "stopping after the current step");
    assert_contains(&err, "the samples so far were written");
    let (_, rows) = strict_csv(&csv);
    assert!(rows.len() > 100, "{} rows", rows.len());
    let meta = sidecar(&csv);
    assert_eq!(meta["rows"], rows.len());
}

#[test]
fn sigterm_stops_a_long_run_like_ctrl_c_and_keeps_what_was_computed() {
    stopped_by("TERM", 143);
    stopped_by("INT", 130);
}

#[test]
fn sigterm_stops_a_verb_that_saves_nothing_at_once() {
    // `envelope --refresh` recomputes for many seconds and has nothing partial to keep.
    let cache = temp_dir("out-envelope-cache");
    let child = ipmc()
        .args(["envelope", "--refresh"])
        .env("IPMC_CACHE_DIR", &cache)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn sigterm_stops_bench_after_the_current_run_and_prints_the_rows_measured() {
    let mut child = ipmc()
        .args(["bench", "--repeat", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The title line comes before the first run; the signal then lands during the runs.
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut title = String::new();
    std::io::BufRead::read_line(&mut stdout, &mut title).unwrap();
    assert_contains(&title, "ipmc bench:");
    std::thread::sleep(Duration::from_millis(500));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut rest).unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert_contains(&err, "runs; the rows above are complete");
    assert_contains(&rest, "default accuracy target");
    assert!(
        !rest.contains("target: n ="),
        "no verdict on a partial table:\n{rest}"
    );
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

#[test]
fn the_shell_completes_the_verbs_and_man_documents_them() {
    for shell in ["bash", "zsh", "fish"] {
        let out = run(ipmc().args(["completions", shell]), true);
        let text = String::from_utf8_lossy(&out.stdout);
        for verb in ["simulate", "identify", "plan", "drive", "diagnose"] {
            assert_contains(&text, verb);
        }
        assert_contains(&text, "measure");
    }
    let out = run(ipmc().arg("man"), true);
    let page = String::from_utf8_lossy(&out.stdout);
    assert_contains(&page, ".TH ipmc");
    assert_contains(&page, "simulate");
    let dir = temp_dir("out-man");
    run(ipmc().args(["man", "--dir"]).arg(&dir), true);
    assert!(dir.join("ipmc-simulate.1").is_file());
    // A bash that loads the script completes `ipmc sim` to `simulate`.
    if Command::new("bash").arg("--version").output().is_ok() {
        let script =
            String::from_utf8_lossy(&run(ipmc().args(["completions", "bash"]), true).stdout)
                .to_string();
        let probe = format!(
            "{script}\nCOMP_WORDS=(ipmc sim); COMP_CWORD=1; _ipmc ipmc sim ipmc; printf '%s\\n' \"${{COMPREPLY[@]}}\""
        );
        let out = Command::new("bash").args(["-c", &probe]).output().unwrap();
        assert_contains(&String::from_utf8_lossy(&out.stdout), "simulate");
    }
}

#[test]
fn help_wraps_at_the_terminal_width() {
    let widest = |columns: &str| -> usize {
        let out = run(
            ipmc().args(["simulate", "--help"]).env("COLUMNS", columns),
            true,
        );
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| l.chars().count())
            .max()
            .unwrap()
    };
    // Words wrap at the width; only a single long token (a path in an example) may stick out.
    assert!(widest("60") <= 72, "{}", widest("60"));
    assert!(widest("160") > 100, "{}", widest("160"));
}

/// Every example line of every verb's `--help` that reads a file reads one the repository
/// ships; the examples that write nothing long run as written. The diagnose examples run
/// with the candidate list cut to the effect in `examples/tank.csv` (seconds instead of half
/// a minute each); the `--baseline`, `--isolability` and `--validate` ones, a minute or
/// more each, are only checked for their files.
#[test]
fn help_examples_run_as_written() {
    let root = repo_root();
    let verbs: &[&[&str]] = &[
        &["simulate"],
        &["identify", "electrical"],
        &["identify", "moment"],
        &["identify", "drag"],
        &["identify", "hydro"],
        &["plan"],
        &["diagnose"],
    ];
    let dir = temp_dir("out-examples");
    let mut ran = 0;
    for verb in verbs {
        // A wide terminal, so that no example line is wrapped.
        let out = run(
            ipmc().args(*verb).arg("--help").env("COLUMNS", "1000"),
            true,
        );
        let help = String::from_utf8_lossy(&out.stdout).to_string();
        let examples = help
            .split("Examples:")
            .nth(1)
            .unwrap_or_else(|| panic!("{verb:?} --help has no examples"));
        for line in examples.lines() {
            let line = line.split("  #").next().unwrap().trim();
            let Some(rest) = line.strip_prefix("ipmc ") else {
                continue;
            };
            let args: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            // Inputs: every argument that names a data or scenario file must exist.
            for (k, a) in args.iter().enumerate() {
                let written = k > 0
                    && [
                        "--out",
                        "--mcap",
                        "--svg",
                        "--measure-out",
                        "--track-out",
                        "--track-svg",
                    ]
                    .contains(&args[k - 1].as_str());
                let looks_like_input = (a.ends_with(".yaml") || a.ends_with(".csv"))
                    && !written
                    && !a.starts_with("--");
                if looks_like_input && !a.contains("strip.yaml") {
                    assert!(
                        root.join(a).is_file(),
                        "`{line}` ({verb:?} --help) reads `{a}`, which the repository does not ship"
                    );
                }
            }
            let long = args.iter().any(|a| {
                [
                    "--validate",
                    "--track",
                    "--bench",
                    "--baseline",
                    "--isolability",
                ]
                .contains(&a.as_str())
            });
            if long {
                continue;
            }
            let mut cmd = ipmc();
            cmd.current_dir(&dir);
            for a in &args {
                let p = root.join(a);
                if p.is_file() {
                    cmd.arg(p);
                } else {
                    cmd.arg(a);
                }
            }
            if verb[0] == "simulate" && !args.iter().any(|a| a == "--duration") {
                cmd.args(["--duration", "2"]);
            }
            if args[0] == "diagnose" {
                // The shortest variant: the one candidate that explains the record.
                let mut shortened = ipmc();
                shortened.current_dir(&dir);
                let mut k = 0;
                while k < args.len() {
                    if args[k] == "--candidates" {
                        k += 2;
                        continue;
                    }
                    let p = root.join(&args[k]);
                    shortened.arg(if p.is_file() {
                        p.into_os_string()
                    } else {
                        args[k].clone().into()
                    });
                    k += 1;
                }
                shortened.args(["--candidates", "tether_drag", "--quiet"]);
                cmd = shortened;
            }
            let out = cmd.output().unwrap();
            assert!(
                out.status.success(),
                "`{line}` failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} examples ran");
}
