//! End-to-end tests of `ipmc plan`: the Table 7.1 map plans with the greedy search and
//! writes the ch 7.2 references and a drawing; hard maps report the fallback; an
//! unreachable goal exits with status 1; bad maps exit with status 2 and a message that
//! names the file, the obstacle and the fix.

use crate::util::{assert_contains, ipmc, repo_root, run, temp_dir};

fn map_path(name: &str) -> String {
    repo_root()
        .join("scenarios/maps")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn table_7_1_writes_references_and_drawing() {
    let dir = temp_dir("plan-table-7-1");
    let csv = dir.join("refs.csv");
    let svg = dir.join("map.svg");
    let out = run(
        ipmc()
            // The seed's planner and timing (no envelope): the tethered envelope refuses
            // this map, its last corner held 39 deg from the bias-free heading.
            .args([
                "plan",
                &map_path("table-7-1-lower-corner.yaml"),
                "--no-envelope",
                "--out",
            ])
            .arg(&csv)
            .arg("--svg")
            .arg(&svg),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(
        &stdout,
        "planner:       greedy angular search (seed ch 7, eq 7.1-7.6)",
    );
    for needle in [
        "path length:",
        "clearance:",
        "planning time:",
        "final pose:",
        "references:    601 samples over 300 s",
    ] {
        assert_contains(&stdout, needle);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(
        lines[0],
        "t_s,x_ref_m,y_ref_m,heading_ref_rad,speed_ref_mps"
    );
    assert_eq!(lines.len(), 1 + 601);
    let first: Vec<f64> = lines[1].split(',').map(|c| c.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert!((first[1] - 0.110).abs() < 1e-12 && (first[2] - 0.040).abs() < 1e-12);
    let last: Vec<f64> = lines[601].split(',').map(|c| c.parse().unwrap()).collect();
    assert_eq!(last[0], 300.0);
    // Within the stated goal tolerances: 0.010 m and 5 deg.
    assert!(((last[1] - 1.40).powi(2) + (last[2] - 0.260).powi(2)).sqrt() <= 0.010);
    assert!((last[3] - (-30f64).to_radians()).abs() <= 5f64.to_radians());
    for l in &lines[1..] {
        let v: f64 = l.split(',').nth(4).unwrap().parse().unwrap();
        assert!((1.86e-3 * (1.0 - 1e-9)..=10.6e-3).contains(&v), "{v}");
    }
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg"));
    assert!(drawing.matches("<polygon").count() >= 4 + 4 + 10 + 2);
    assert!(drawing.trim_end().ends_with("</svg>"));
    assert_contains(&drawing, "<polyline");
    assert_contains(&drawing, ">third<");
}

#[test]
fn dead_end_reports_the_fallback() {
    // The planner's report; the tethered envelope refuses this path (34 deg held from the
    // bias-free heading in the pocket), so the seed's limits only.
    let out = run(
        ipmc().args(["plan", &map_path("dead-end.yaml"), "--no-envelope"]),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(&stdout, "planner:       hybrid A* fallback");
    assert_contains(&stdout, "fallback because the greedy search blocked");
    assert_contains(&stdout, "error 0.0000 m, +0.00 deg");
}

#[test]
fn unreachable_goal_exits_with_status_1() {
    let dir = temp_dir("plan-unreachable");
    let svg = dir.join("pen.svg");
    let out = run(
        ipmc()
            .args(["plan", &map_path("unreachable.yaml"), "--svg"])
            .arg(&svg),
        false,
    );
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_contains(&stderr, "no path found");
    assert_contains(&stderr, "not connected");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

const HEADER: &str = "workspace: { x_min_m: 0.0, x_max_m: 1.2, y_min_m: -0.3, y_max_m: 0.3 }
vehicle: { length_m: 0.110, width_m: 0.014 }
start: { x_m: 0.15, y_m: 0.0, heading_deg: 0 }
goal: { x_m: 1.0, y_m: 0.0, heading_deg: 0 }
";

fn bad_map(name: &str, body: &str) -> (i32, String) {
    let dir = temp_dir(&format!("plan-bad-{name}"));
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, format!("{HEADER}{body}")).unwrap();
    let out = run(
        ipmc()
            .arg("plan")
            .arg(&path)
            .arg("--out")
            .arg(dir.join("x.csv")),
        false,
    );
    assert!(
        !dir.join("x.csv").exists(),
        "no CSV may be written for a bad map"
    );
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_contains(&stderr, &format!("{name}.yaml"));
    (out.status.code().unwrap_or(-1), stderr)
}

#[test]
fn self_intersecting_obstacle_is_named() {
    let (code, err) = bad_map(
        "bowtie",
        "obstacles:\n  - name: reef\n    vertices_m: [[0.5, 0.1], [0.6, 0.1], [0.6, 0.2], [0.5, 0.2]]\n  - name: bow tie\n    vertices_m: [[0.5, -0.2], [0.6, -0.1], [0.6, -0.2], [0.5, -0.1]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "obstacles[1]");
    assert_contains(&err, "#1 'bow tie'");
    assert_contains(&err, "self-intersecting");
    assert_contains(&err, "hint:");
}

#[test]
fn start_inside_an_obstacle_is_named() {
    let (code, err) = bad_map(
        "start-inside",
        "obstacles:\n  - name: rock\n    vertices_m: [[0.10, -0.05], [0.20, -0.05], [0.20, 0.05], [0.10, 0.05]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "start");
    assert_contains(&err, "obstacle #0 'rock'");
}

#[test]
fn goal_outside_the_workspace_is_reported() {
    let dir = temp_dir("plan-bad-goal-outside");
    let path = dir.join("goal-outside.yaml");
    std::fs::write(
        &path,
        HEADER.replace("x_m: 1.0, y_m: 0.0", "x_m: 1.5, y_m: 0.0"),
    )
    .unwrap();
    let out = run(ipmc().arg("plan").arg(&path), false);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_contains(&err, "goal");
    assert_contains(&err, "outside the workspace");
}

#[test]
fn holes_degenerate_and_non_finite_inputs_are_rejected() {
    let (code, err) = bad_map(
        "hole",
        "obstacles:\n  - name: ring\n    vertices_m: [[0.5, 0.1], [0.7, 0.1], [0.7, 0.25], [0.5, 0.25]]\n    holes_m: [[[0.55, 0.15], [0.65, 0.15], [0.65, 0.2]]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "'ring'");
    assert_contains(&err, "hole");
    let (code, err) = bad_map(
        "two-vertices",
        "obstacles:\n  - vertices_m: [[0.5, 0.1], [0.7, 0.1]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "obstacle #0 has 2 vertices");
    let (code, err) = bad_map(
        "flat",
        "obstacles:\n  - name: line\n    vertices_m: [[0.5, 0.1], [0.6, 0.1], [0.7, 0.1]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "zero area");
    let (code, err) = bad_map(
        "duplicate",
        "obstacles:\n  - vertices_m: [[0.5, 0.1], [0.6, 0.1], [0.6, 0.2], [0.5, 0.1]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "coincide");
    let (code, err) = bad_map(
        "nan",
        "obstacles:\n  - vertices_m: [[0.5, 0.1], [.nan, 0.1], [0.6, 0.2]]\n",
    );
    assert_eq!(code, 2);
    assert_contains(&err, "not a finite number");
    let (code, err) = bad_map("typo", "planner: { step_mm: 0.005 }\n");
    assert_eq!(code, 2);
    assert_contains(&err, "step_mm");
}

// ---- `ipmc plan --track` (ch 7.3, fig 7.6-7.7) ----

/// The columns of `--track-out`.
const TRACK_HEADER: &str = "t_s,x_m,y_m,heading_rad,speed_mps,x_ref_m,y_ref_m,heading_ref_rad,speed_ref_mps,amplitude_v,bias_v,cross_track_m";

/// Reads a `--track-out` CSV: checks the header, returns the rows, every value finite.
fn read_track_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(lines.next(), Some(TRACK_HEADER));
    lines
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|c| c.parse::<f64>().unwrap_or(f64::NAN))
                .collect();
            assert_eq!(v.len(), 12, "{l}");
            assert!(v.iter().all(|x| x.is_finite()), "non-finite value in: {l}");
            v
        })
        .collect()
}

fn max_abs_cross_track(rows: &[Vec<f64>]) -> f64 {
    rows.iter().map(|r| r[11].abs()).fold(0.0, f64::max)
}

/// Bound on the largest cross-track distance with line-of-sight correction (default
/// look-ahead 0.02 m) on the short map: measured 5.2 mm over its 100 s span (13 mm with the
/// old 50 s span, whose hard braking into the swerve let the tail touch the block); the bound
/// leaves room for solver and platform differences. The seed's scheme drifts 43 mm there.
const LOS_SHORT_BOUND_M: f64 = 0.010;

#[test]
fn track_short_map_with_line_of_sight_stays_on_the_path() {
    let dir = temp_dir("plan-track-los");
    let csv = dir.join("track.csv");
    let svg = dir.join("map.svg");
    let fig = dir.join("fig7-7.svg");
    let out = run(
        ipmc()
            .args([
                "plan",
                &map_path("short-swerve.yaml"),
                "--track",
                "--track-mode",
                "los",
            ])
            .arg("--track-out")
            .arg(&csv)
            .arg("--svg")
            .arg(&svg)
            .arg("--track-svg")
            .arg(&fig),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "tracking:      los (heading reference corrected toward the planned path)",
        "controller pi",
        "cross-track:   max",
        "final pose:",
        "speed   rms error",
        "heading rms error",
        "clearance:     actual path: body",
        "collision:     none",
    ] {
        assert_contains(&stdout, needle);
    }
    let rows = read_track_csv(&csv);
    // Path following ends at the goal line (or after 1.3 x the 100 s plan), 10 rows a second.
    assert!(
        rows.len() > 200 && rows.len() <= 1301,
        "{} rows",
        rows.len()
    );
    assert_eq!(rows[0][0], 0.0);
    // The vehicle starts at the map's start pose.
    assert!((rows[0][1] - 0.13).abs() < 1e-12 && rows[0][2].abs() < 1e-12);
    let max_e = max_abs_cross_track(&rows);
    assert!(max_e < LOS_SHORT_BOUND_M, "max cross-track {max_e} m");
    // It swims forward and ends near the goal (0.44, 0.0): measured 1.4 mm from it.
    let last = rows.last().unwrap();
    assert!(
        (last[1] - 0.44).abs() < 0.025 && last[2].abs() < 0.01,
        "final {last:?}"
    );
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert_contains(&drawing, "actual path (max cross-track");
    assert_contains(&drawing, "tracked in line-of-sight mode (fig 7.6)");
    let panels = std::fs::read_to_string(&fig).unwrap();
    for needle in [
        "(a) Speed",
        "(b) Heading",
        "(c) Voltage",
        "planned heading (ch 7.2)",
    ] {
        assert_contains(&panels, needle);
    }
}

/// `ipmc simulate` warned that the seed's unnormalized MRAC law needs a ~1 kHz loop, but
/// `plan --track` ran the same controller at 20 Hz without a word.
#[test]
fn track_warns_about_the_unnormalized_mrac_law_at_20_hz_like_simulate() {
    let dir = temp_dir("plan-track-mrac-warning");
    let scenario = dir.join("mrac0.yaml");
    std::fs::write(
        &scenario,
        "name: unnormalized MRAC\npreset: tethered\ncontroller:\n  kind: mrac\n  plant: seed-eq-8.2\n  normalization: 0\n",
    )
    .unwrap();
    // The warning comes before the run; whether the 2 s run survives does not matter here.
    let out = ipmc()
        .args(["plan", &map_path("short-swerve.yaml"), "--track"])
        .arg(&scenario)
        .args(["--track-duration", "2"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_contains(
        &stderr,
        "`controller.normalization: 0` is the seed's unnormalized MRAC law",
    );
    assert_contains(&stderr, "mrac0.yaml");
}

#[test]
fn track_short_map_in_seed_mode_with_the_scenarios_controller() {
    // The ch 5 P law of scenarios/control-ch5.yaml, the seed's open-loop-in-position scheme.
    let dir = temp_dir("plan-track-seed");
    let csv = dir.join("track.csv");
    let scenario = repo_root().join("scenarios/control-ch5.yaml");
    let out = run(
        ipmc()
            .args(["plan", &map_path("short-swerve.yaml"), "--track"])
            .arg(&scenario)
            .args(["--track-mode", "seed"])
            .args(["--track-duration", "60", "--track-rate-hz", "5"])
            .arg("--track-out")
            .arg(&csv),
        true,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_contains(
        &stdout,
        "tracking:      seed (speed and heading references in time, ch 7.3)",
    );
    assert_contains(&stdout, "controller proportional");
    let rows = read_track_csv(&csv);
    assert_eq!(rows.len(), 301);
    // In seed mode the heading reference is the planned one: the CSV's reference heading
    // at t = 0 is the start heading, and the speed reference starts at the slowest speed.
    assert_eq!(rows[0][7], 0.0);
    assert!((rows[0][8] - 1.86e-3).abs() < 1e-9, "{}", rows[0][8]);
    // The reference point moves along the plan at the planned pace.
    assert!(rows[300][5] > rows[0][5] + 0.1, "{:?}", rows[300]);
}

#[test]
fn track_with_a_bad_scenario_gives_a_located_error() {
    let dir = temp_dir("plan-track-bad");
    let csv = dir.join("track.csv");
    let check = |name: &str, text: &str, needles: &[&str]| {
        let bad = dir.join(name);
        std::fs::write(&bad, text).unwrap();
        let out = run(
            ipmc()
                .args(["plan", &map_path("short-swerve.yaml"), "--track"])
                .arg(&bad)
                .arg("--track-out")
                .arg(&csv),
            false,
        );
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        for n in needles {
            assert_contains(&err, n);
        }
        assert!(!csv.exists(), "nothing may be written for a bad scenario");
    };
    check(
        "bad-loop.yaml",
        "preset: tethered\nclosed_loop:\n  control_period_s: fast\n",
        &[
            "bad-loop.yaml:3:21",
            "closed_loop.control_period_s",
            "hint:",
        ],
    );
    check(
        "bad-controller.yaml",
        "preset: tethered\ncontroller:\n  kind: pi\n  speed_gain: 3\n",
        &[
            "bad-controller.yaml",
            "unknown field `speed_gain`",
            "speed_gain_v_per_mps",
        ],
    );
    // Tracking options without --track are refused with the fix.
    let out = run(
        ipmc().args([
            "plan",
            &map_path("short-swerve.yaml"),
            "--track-mode",
            "los",
        ]),
        false,
    );
    assert_eq!(out.status.code(), Some(2));
    assert_contains(
        &String::from_utf8_lossy(&out.stderr),
        "--track-mode needs --track",
    );
}

#[test]
fn track_ctrl_c_writes_what_was_computed_and_exits_130() {
    use std::process::{Command, Stdio};
    let dir = temp_dir("plan-track-sigint");
    let csv = dir.join("track.csv");
    let svg = dir.join("map.svg");
    let child = ipmc()
        .args([
            "plan",
            &map_path("table-7-1.yaml"),
            // Refused inside the tethered envelope; the seed's limits give a long run.
            "--no-envelope",
            "--track",
            "--track-out",
        ])
        .arg(&csv)
        .arg("--svg")
        .arg(&svg)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn ipmc plan --track");
    // Wait until the run is under way (the CSV is written in buffered chunks).
    let started = std::time::Instant::now();
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 20_000 {
        assert!(
            started.elapsed().as_secs() < 60,
            "the tracking run wrote no rows"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill -INT");
    assert!(status.success());
    let out = child.wait_with_output().expect("plan output");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert_contains(&stderr, "stopped by Ctrl-C; the part computed was written");
    assert_contains(
        &String::from_utf8_lossy(&out.stdout),
        "(stopped by Ctrl-C: the results below cover the part computed)",
    );
    let rows = read_track_csv(&csv);
    assert!(rows.len() > 50 && rows.len() < 3001, "{} rows", rows.len());
    assert_contains(&std::fs::read_to_string(&svg).unwrap(), "actual path");
}
