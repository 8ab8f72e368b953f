//! Issue 13, item 4: on the shipped maps, with the default tethered vehicle and with the
//! autonomous vehicle (Table 4.4), `ipmc plan MAP --track` either reaches the goal within
//! 2 cm and 10 deg with the actual body clear of every original obstacle (its minimum
//! clearance, checked with parry2d by the tracker, above 0), or refuses the plan up front
//! (exit status 1) with the reason. Four cases run in the normal suite; the whole matrix is
//! `cargo test --release -p ipmc-cli --test tests plan_proof -- --ignored --nocapture`.

use std::process::Output;

use crate::util::{ipmc, repo_root};

/// The goal tolerances of the issue.
const GOAL_M: f64 = 0.02;
const GOAL_DEG: f64 = 10.0;

/// What one `ipmc plan --track` run came to.
#[derive(Debug)]
enum Outcome {
    /// Exit 1 before tracking, with the reason the planner gave.
    Refused(String),
    /// Tracked: distance and heading error to the goal at the end, minimum clearance of
    /// the actual body to the original obstacles, whether a contact was reported.
    Tracked {
        to_goal_m: f64,
        heading_err_deg: f64,
        body_clearance_m: f64,
        contact: bool,
    },
}

impl Outcome {
    fn passes(&self) -> bool {
        match self {
            Outcome::Refused(_) => true,
            Outcome::Tracked {
                to_goal_m,
                heading_err_deg,
                body_clearance_m,
                contact,
            } => {
                *to_goal_m <= GOAL_M
                    && heading_err_deg.abs() <= GOAL_DEG
                    && *body_clearance_m > 0.0
                    && !contact
            }
        }
    }
}

/// The number before `unit` after `key` on the first line that contains `key`.
fn number_after(text: &str, key: &str, unit: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.contains(key))?;
    let rest = &line[line.find(key)? + key.len()..];
    rest[..rest.find(unit)?].trim().parse().ok()
}

fn outcome(map: &str, vehicle: Option<&str>) -> (Outcome, Output) {
    let root = repo_root();
    let mut cmd = ipmc();
    cmd.arg("plan")
        .arg(root.join("scenarios/maps").join(map))
        .arg("--track");
    if let Some(v) = vehicle {
        cmd.arg(root.join("scenarios").join(v));
    }
    let out = cmd.output().expect("ipmc runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let o = match out.status.code() {
        Some(1) => {
            let reason = stderr
                .lines()
                .find(|l| {
                    l.contains("infeasible") || l.contains("refused") || l.contains("no path")
                })
                .unwrap_or_else(|| panic!("{map}: exit 1 without a reason:\n{stderr}"));
            assert!(
                !stdout.contains("tracking:"),
                "{map}: refused after tracking started:\n{stdout}"
            );
            Outcome::Refused(reason.to_string())
        }
        Some(0) => {
            // "to the goal 0.0014 m, +2.20 deg" on the tracking's final-pose line.
            let line = stdout
                .lines()
                .find(|l| l.contains("to the goal "))
                .unwrap_or_else(|| {
                    panic!(
                        "{map}: no final pose:
{stdout}"
                    )
                });
            let tail = &line[line.find("to the goal ").unwrap() + "to the goal ".len()..];
            let (d, h) = tail.split_once(", ").expect("distance, heading");
            Outcome::Tracked {
                to_goal_m: d.trim_end_matches(" m").parse().expect("distance"),
                heading_err_deg: h.trim_end_matches(" deg").parse().expect("heading"),
                body_clearance_m: number_after(&stdout, "actual path: body ", " m")
                    .unwrap_or_else(|| panic!("{map}: no actual clearance:\n{stdout}")),
                contact: !stdout.contains("collision:     none"),
            }
        }
        c => panic!("{map}: exit {c:?}:\n{stdout}\n{stderr}"),
    };
    (o, out)
}

fn describe(map: &str, vehicle: &str, o: &Outcome) -> String {
    let verdict = if o.passes() { "ok  " } else { "FAIL" };
    match o {
        Outcome::Refused(r) => format!("{verdict} {map:28} {vehicle:10} refused: {r}"),
        Outcome::Tracked {
            to_goal_m,
            heading_err_deg,
            body_clearance_m,
            contact,
        } => format!(
            "{verdict} {map:28} {vehicle:10} to the goal {:.1} mm, {heading_err_deg:+.1} deg; body clearance {:.1} mm{}",
            to_goal_m * 1e3,
            body_clearance_m * 1e3,
            if *contact { ", CONTACT" } else { "" }
        ),
    }
}

#[test]
fn narrow_gap_tethered_reaches_the_goal_without_contact() {
    let (o, _) = outcome("narrow-gap.yaml", None);
    // Measured (fin damping off, K_u x 0.0567, the hold rule in the searches): 1.3 mm and
    // +2.0 deg from the goal, the body 7.7 mm from the wall below the gap.
    assert!(
        o.passes(),
        "{}",
        describe("narrow-gap.yaml", "tethered", &o)
    );
    assert!(matches!(o, Outcome::Tracked { .. }), "{o:?}");
}

#[test]
fn table_7_1_autonomous_is_refused_up_front_with_the_reason() {
    // The autonomous vehicle's envelope (peak 5 V under the ch 7 PI law) has no settled
    // course turn above 0.5 mm/s, so no speed covers the map in its span and still turns:
    // straight, it swims tail first at every amplitude.
    let (o, out) = outcome("table-7-1.yaml", Some("autonomous-6v.yaml"));
    match &o {
        Outcome::Refused(r) => {
            assert!(r.contains("infeasible for this vehicle"), "{r}");
            assert!(r.contains("mm/s"), "{r}");
            // And why: its straight strokes drive it tail first (course ~180 deg from the
            // heading), the seed's resistive fin model.
            assert!(r.contains("swims tail first"), "{r}");
        }
        other => panic!("{other:?}\n{}", String::from_utf8_lossy(&out.stdout)),
    }
}

#[test]
fn table_7_1_tethered_is_refused_up_front_with_the_reason() {
    // Within the turning limits and the hold rule (a course offset beyond the 20.6 deg the
    // vehicle holds at its bias limit only for about the course lag) the fine lattice's
    // reachable set is exhausted without reaching the goal: not a search budget. Before
    // the rule was in the searches, the path found held 32 deg, more than a bias buys.
    let (o, out) = outcome("table-7-1.yaml", None);
    match &o {
        Outcome::Refused(r) => {
            assert!(r.contains("no path found"), "{r}");
            assert!(r.contains("reachable states"), "{r}");
            assert!(!r.contains("budget"), "{r}");
        }
        other => panic!("{other:?}\n{}", String::from_utf8_lossy(&out.stdout)),
    }
}

#[test]
fn obstacles_100_tethered_is_refused_for_offsets_held_too_long() {
    // Regression: admitted with a course offset of 21-29 deg held for 10-15 s (the first
    // envelope rules: within the 30-32 deg a bias step buys), the closed loop added the
    // line-of-sight correction for the 5-9 mm cross-track the turn left, drove the bias to
    // its 4 V limit, the allocation cut the amplitude to its 1 V reserve, the head held
    // ~29 deg while the course stayed lower and the vehicle crawled at 0.8-1.4 mm/s:
    // 0.61-0.74 m short of the goal. With the hold rule in the searches no path is left.
    let (o, out) = outcome("obstacles-100.yaml", None);
    match &o {
        Outcome::Refused(r) => {
            assert!(r.contains("reachable states"), "{r}");
            assert!(!r.contains("budget"), "{r}");
        }
        other => panic!("{other:?}\n{}", String::from_utf8_lossy(&out.stdout)),
    }
}

#[test]
fn los_sideslip_offset_no_longer_touches_rock_54_on_tuning_map_44() {
    // Regression (a random tuning map, `scenarios/maps/tuning/`, not a held-out one): with
    // a 0.02 m look-ahead the head's lead over its course in the turn at 34-42 s (10-20
    // deg of sideslip and course lag) left the centre of mass where line of sight supplies
    // that lead, e = Delta tan(lead), 5.4 mm off, beyond the 5 mm margin; the loop then
    // drove the bias to its 4 V limit with no authority left, the body touched 'rock 54'
    // from t = 57 s and the vehicle crawled, 0.51 m short. With 0.01 m (0.02 m at the
    // goal) it reaches the goal with the body 1.0 mm clear and stays within 4.2 mm.
    let map = "tuning/random-60-seed-44.yaml";
    let (o, out) = outcome(map, None);
    assert!(o.passes(), "{}", describe(map, "tethered", &o));
    assert!(matches!(o, Outcome::Tracked { .. }), "{o:?}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let max_mm = number_after(&stdout, "cross-track:   max ", " mm").expect("cross-track line");
    assert!(max_mm < 5.0, "max cross-track {max_mm} mm:\n{stdout}");
}

#[test]
fn head_lead_held_at_the_bias_limit_no_longer_touches_rock_9_on_tuning_map_77() {
    // Regression (tuning map, not held-out): the plan turned to +21 deg and held it for
    // 0.15 m; the heading loop's bias sat at its 4 V limit from 58 s to 110 s with the
    // amplitude at its 1 V reserve, the head 11 deg ahead of its course the whole time
    // (head at 32 deg, course at 21: the envelope's largest established lead minus the
    // 20.6 deg steady hold), while the swept body assumed only the turn-in lead decaying
    // over 59 mm; the centre of mass stayed within 4.1 mm of the path but the rear of the
    // body touched 'rock 9' from 87 s (198 poses). The planner now sweeps the body over
    // the lead held at the bias limit: the goal is reached with the body clear (parry2d,
    // original obstacles).
    let map = "tuning/random-60-seed-77.yaml";
    let (o, out) = outcome(map, None);
    assert!(o.passes(), "{}", describe(map, "tethered", &o));
    match o {
        Outcome::Tracked {
            body_clearance_m, ..
        } => assert!(body_clearance_m > 0.0, "{body_clearance_m}"),
        other => panic!("{other:?}\n{}", String::from_utf8_lossy(&out.stdout)),
    }
}

#[test]
fn tuning_map_55_rock_33_contact_is_refused_up_front() {
    // Regression (tuning map): admitted with a brief 24 deg swerve near the start and a
    // -21 deg hold past 'rock 33', flown with the bias at its limit and the head 15-20
    // deg ahead of its course; the body touched 'rock 33' at 71.5 s (7 poses). With the
    // lead held at the bias limit in the swept body, and the searches counting the part
    // of a lattice arc beyond the steady hold, no path within the margin is left: refused
    // before tracking, with the reason.
    let (o, out) = outcome("tuning/random-60-seed-55.yaml", None);
    let stderr = String::from_utf8_lossy(&out.stderr);
    match &o {
        Outcome::Refused(r) => {
            assert!(r.contains("no path found"), "{r}");
            assert!(
                stderr.contains("lead it keeps while a course offset is held"),
                "{stderr}"
            );
        }
        other => panic!("{other:?}\n{}", String::from_utf8_lossy(&out.stdout)),
    }
}

#[test]
#[ignore = "the full matrix, about 20 s: --ignored --nocapture"]
fn plan_proof_matrix() {
    let maps = [
        "table-7-1.yaml",
        "table-7-1-lower-corner.yaml",
        "short-swerve.yaml",
        "narrow-gap.yaml",
        "obstacles-50.yaml",
        "obstacles-100.yaml",
    ];
    let vehicles = [
        ("tethered", None),
        ("autonomous", Some("autonomous-6v.yaml")),
    ];
    let mut lines = Vec::new();
    let mut failed = 0;
    for map in maps {
        for (name, v) in vehicles {
            let (o, _) = outcome(map, v);
            failed += usize::from(!o.passes());
            let line = describe(map, name, &o);
            println!("{line}");
            lines.push(line);
        }
    }
    assert_eq!(failed, 0, "{failed} cases fail:\n{}", lines.join("\n"));
}
