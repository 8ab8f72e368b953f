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
            .args(["plan", &map_path("table-7-1.yaml"), "--out"])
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
    let out = run(ipmc().args(["plan", &map_path("dead-end.yaml")]), true);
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
