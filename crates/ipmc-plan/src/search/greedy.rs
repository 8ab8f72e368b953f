//! The seed's greedy angular search (ch 7.1.2, eq 7.1): at each step k, try heading
//! changes Delta theta_k in [-theta_s, +theta_s], advance Delta R along the best one,
//! repeat until the centre of mass is within the goal tolerance.
//!
//! theta_s = Delta R / R_min: one step then curves no tighter than the minimum turning
//! radius. The objective is eq 7.5 far from the goal and eq 7.6 within Delta L of it.
//! A candidate is taken only if its line has no edge crossing (t_ij = 0, eq 7.3), the
//! area it sweeps is free of the exact grown obstacles, and (unless disabled) a forward
//! arc of the look-ahead length (straight, half or full turning rate, either side) is free after it: with a bounded turning rate the
//! seed's one-step penalty alone lets the vehicle swim head-on into a wall it can no
//! longer turn away from.
//!
//! The search reports a stall instead of looping: no admissible candidate (blocked), the
//! vehicle leaving the near-goal zone again after entering it (it swam past the goal), no
//! new closest approach to the goal for longer than one full turning circle (circling or
//! a local minimum), or the step limit.

use std::f64::consts::TAU;

use super::objective::{far_objective, near_objective, Candidate, Target, Weights};
use crate::geometry::{unit, wrap_angle};
use crate::map::{
    advance_held, advance_lead, yaw_range, HeldState, LeadState, PlannerConfig, Pose,
};
use crate::path::{Path, PathSample, PlannerKind};
use crate::world::World;

/// How the greedy search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum GreedyOutcome {
    /// Within the position and heading tolerances.
    Reached,
    /// Within the position tolerance but the heading error (rad) is too large.
    HeadingMissed(f64),
    /// Every candidate collides or leads into an unavoidable collision at step `k`.
    Blocked(usize),
    /// No closer approach to the goal for `window` steps (local minimum or circling).
    NoProgress {
        /// Steps without a new closest approach.
        window: usize,
        /// Closest approach so far (m).
        best_distance_m: f64,
    },
    /// The vehicle entered the near-goal zone (D < Delta L), came no closer than
    /// `closest_m`, and left the zone again: it swam past the goal.
    Missed {
        /// Closest approach (m).
        closest_m: f64,
    },
    /// The step limit was hit.
    StepLimit(usize),
}

impl GreedyOutcome {
    /// A one-line explanation for reports.
    pub fn describe(&self) -> String {
        match self {
            GreedyOutcome::Reached => "reached the goal".into(),
            GreedyOutcome::HeadingMissed(e) => format!(
                "reached the goal position but the heading is off by {:.1} deg",
                e.to_degrees()
            ),
            GreedyOutcome::Blocked(k) => format!(
                "blocked at step {k}: every heading within the turning limit collides, runs into an obstacle it cannot turn away from (dead end) or holds the course offset longer than the vehicle can"
            ),
            GreedyOutcome::NoProgress {
                window,
                best_distance_m,
            } => format!(
                "stalled: no closer approach than {best_distance_m:.3} m to the goal for {window} steps (local minimum or circling)"
            ),
            GreedyOutcome::Missed { closest_m } => format!(
                "swam past the goal: closest approach {closest_m:.3} m, outside the goal tolerance"
            ),
            GreedyOutcome::StepLimit(n) => format!("gave up after the step limit of {n} steps"),
        }
    }
}

/// The greedy search's result: the path it swam (possibly partial) and how it ended.
#[derive(Debug, Clone)]
pub struct GreedyResult {
    /// The path up to where the search ended.
    pub path: Path,
    /// How it ended.
    pub outcome: GreedyOutcome,
    /// Steps taken.
    pub steps: usize,
}

/// Whether a forward arc of length `len` and curvature `kappa` from `start` is free,
/// checked in pieces of about `piece` metres.
/// `lead` is the head's lead over its course at `start` (see `HeadLead`), `held_rad` the
/// held course offset there (kept over the arc: a look-ahead, not part of the path).
pub(crate) fn arc_free(
    world: &World,
    start: &Pose,
    lead: &LeadState,
    held_rad: f64,
    kappa: f64,
    len: f64,
    piece: f64,
) -> bool {
    if len <= 0.0 {
        return true;
    }
    let n = (len / piece).ceil().max(1.0) as usize;
    let ds = len / n as f64;
    let model = world.head_lead();
    let mut prev = *start;
    let mut st = *lead;
    for _ in 0..n {
        let next = advance_arc(&prev, kappa, ds);
        let yaw = yaw_range(model, &st, kappa, [held_rad; 2]);
        if world.step_hit_yaw(&prev, &next, ds, yaw).is_some() {
            return false;
        }
        st = advance_lead(model, &st, kappa, ds);
        prev = next;
    }
    true
}

/// The pose after following a circular arc of curvature `kappa` (1/m) for `ds` metres.
pub(crate) fn advance_arc(p: &Pose, kappa: f64, ds: f64) -> Pose {
    let th = p.heading_rad;
    if (kappa * ds).abs() < 1e-12 {
        return Pose::new(p.x_m + ds * th.cos(), p.y_m + ds * th.sin(), th);
    }
    let th2 = th + kappa * ds;
    Pose::new(
        p.x_m + (th2.sin() - th.sin()) / kappa,
        p.y_m - (th2.cos() - th.cos()) / kappa,
        th2,
    )
}

/// Runs the greedy angular search on `world` with `cfg`.
pub fn greedy_search(world: &World, cfg: &PlannerConfig) -> GreedyResult {
    let prob = &world.problem;
    let v = prob.vehicle;
    let r = v.length_m;
    let dr = cfg.step_m;
    let theta_s = cfg.search_half_angle_rad(v.min_turn_radius_m);
    let goal = prob.goal.com();
    let l_straight = (prob.start.com() - goal).length();
    let target = Target {
        goal,
        goal_tail: prob.goal.tail(r),
        goal_heading_rad: prob.goal.heading_rad,
        norm_length_m: l_straight.max(r),
        length_m: r,
        near_distance_m: cfg.near_goal_distance_m,
    };
    let weights = Weights {
        w1: cfg.w1,
        w2: cfg.w2,
        w3: cfg.w3,
    };
    let lookahead = cfg.lookahead_length_m(v.min_turn_radius_m);
    let kappa = v.max_curvature_per_m();
    let max_steps = cfg
        .max_greedy_steps
        .unwrap_or(((4.0 * (l_straight + TAU * v.min_turn_radius_m)) / dr).ceil() as usize + 10);
    // A full turning circle plus the near-goal zone: a vehicle that has not come closer to
    // the goal for that long is circling or stuck in a local minimum.
    let window =
        ((TAU * v.min_turn_radius_m + 2.0 * cfg.near_goal_distance_m) / dr).ceil() as usize + 10;
    let heading_tol = cfg.goal_heading_tolerance_deg.to_radians();
    let n = cfg.heading_candidates;

    let mut pose = prob.start;
    let model = world.head_lead();
    let mut lead = LeadState::default();
    let mut held = HeldState::default();
    let mut samples = vec![PathSample { pose, s_m: 0.0 }];
    let mut best_d = (pose.com() - goal).length();
    let mut since_best = 0usize;
    let mut scored: Vec<(f64, Pose, f64)> = Vec::with_capacity(n);
    let finish = |samples: Vec<PathSample>, outcome: GreedyOutcome, steps: usize| GreedyResult {
        path: Path {
            samples,
            planner: PlannerKind::Greedy,
        },
        outcome,
        steps,
    };

    let arrived = |samples: Vec<PathSample>, steps: usize| {
        let end = samples.last().map_or(prob.start, |s| s.pose);
        let err = wrap_angle(end.heading_rad - prob.goal.heading_rad).abs();
        let outcome = if err <= heading_tol {
            GreedyOutcome::Reached
        } else {
            GreedyOutcome::HeadingMissed(err)
        };
        finish(samples, outcome, steps)
    };
    let mut d_prev = best_d;
    if best_d <= cfg.goal_tolerance_m
        && wrap_angle(pose.heading_rad - prob.goal.heading_rad).abs() <= heading_tol
    {
        return finish(samples, GreedyOutcome::Reached, 0);
    }

    for step in 0..max_steps {
        let com = pose.com();
        let d = (com - goal).length();
        let near = d < cfg.near_goal_distance_m;
        scored.clear();
        for j in 0..n {
            let dth = -theta_s + 2.0 * theta_s * j as f64 / (n - 1) as f64;
            let heading = pose.heading_rad + dth;
            let c = Candidate {
                com: com + unit(heading) * dr,
                heading_rad: heading,
            };
            let tail = c.com - unit(heading) * r;
            let severity = world.penalty(tail, c.com); // eq 7.3-7.4
            let f = if near {
                near_objective(&c, &target, &weights, severity, com) // eq 7.6
            } else {
                far_objective(&c, &target, &weights, severity) // eq 7.5
            };
            scored.push((f, Pose::new(c.com.x, c.com.y, heading), severity));
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut chosen = None;
        for (_, cand, severity) in &scored {
            if *severity > 0.0 {
                // Sorted by f, and any crossing costs at least w2: the rest collide too,
                // unless w2 is zero; keep scanning in that case.
                if cfg.w2 > 0.0 {
                    break;
                }
                continue;
            }
            let dpsi = wrap_angle(cand.heading_rad - pose.heading_rad);
            // A step that holds the course offset longer than the vehicle can is not
            // admissible (the hold rule, docs/planning-evidence.md).
            let Some(held_after) = advance_held(world.held(), &held, dpsi, dr) else {
                continue;
            };
            let k_step = dpsi / dr;
            let yaw = yaw_range(
                model,
                &lead,
                k_step,
                [held.offset_rad, held_after.offset_rad],
            );
            if world.step_hit_yaw(&pose, cand, dr, yaw).is_some() {
                continue;
            }
            let lead_after = advance_lead(model, &lead, k_step, dr);
            let remaining = ((cand.com() - goal).length() - cfg.goal_tolerance_m).max(0.0);
            let la = lookahead.min(remaining);
            if la > 0.0 {
                let piece = 2.0 * dr;
                let free = [0.0, 0.5 * kappa, -0.5 * kappa, kappa, -kappa]
                    .iter()
                    .any(|&k| {
                        arc_free(
                            world,
                            cand,
                            &lead_after,
                            held_after.offset_rad,
                            k,
                            la,
                            piece,
                        )
                    });
                if !free {
                    continue;
                }
            }
            chosen = Some((*cand, lead_after, held_after));
            break;
        }
        let Some((next, next_lead, next_held)) = chosen else {
            if d <= cfg.goal_tolerance_m {
                return arrived(samples, step);
            }
            return finish(samples, GreedyOutcome::Blocked(step), step);
        };
        pose = next;
        lead = next_lead;
        held = next_held;
        let s = samples.last().map_or(0.0, |p| p.s_m) + dr;
        samples.push(PathSample { pose, s_m: s });
        let d_new = (pose.com() - goal).length();
        if d_prev <= cfg.goal_tolerance_m && d_new >= d_prev {
            // Inside the tolerance the vehicle swims on while the distance still shrinks;
            // this step moved away again, so the previous sample was the closest approach.
            samples.pop();
            return arrived(samples, step);
        }
        if d_prev < cfg.near_goal_distance_m && d_new >= cfg.near_goal_distance_m {
            return finish(
                samples,
                GreedyOutcome::Missed {
                    closest_m: best_d.min(d_prev),
                },
                step + 1,
            );
        }
        d_prev = d_new;
        if d_new <= cfg.goal_tolerance_m {
            continue;
        }
        if d_new < best_d - 1e-3 * dr {
            best_d = d_new;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best > window {
                return finish(
                    samples,
                    GreedyOutcome::NoProgress {
                        window,
                        best_distance_m: best_d,
                    },
                    step + 1,
                );
            }
        }
    }
    finish(samples, GreedyOutcome::StepLimit(max_steps), max_steps)
}
