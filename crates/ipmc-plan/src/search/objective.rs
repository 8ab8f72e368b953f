//! The objective functions of the greedy search (eq 7.2, 7.5, 7.6), with the resolutions
//! of the printed equations documented in docs/planning.md:
//!
//! - eq 7.2 / 7.5 (far from the goal): printed with the candidate's centre of mass and
//!   tail both measured to the goal G. For a rigid line whose tail is R behind the centre
//!   of mass, and a step Delta R < R/2, that sum is 2|M' - G|^2 + R^2/2 with the midpoint
//!   M' = P + (Delta R - R/2) u': it is smallest when the vehicle faces *away* from the
//!   goal. We evaluate the printed terms one body length further along the candidate
//!   heading, where the tail sits on the candidate centre of mass P' and the centre of mass
//!   on P' + R u'; both then pull the heading toward G, as the seed describes ("the path
//!   mostly follows the Euclidean norm").
//! - eq 7.6 (near the goal): the printed distance terms (centre of mass to G, tail to the
//!   goal tail G1) are used as printed. The orientation term divides signed angle errors by
//!   theta_G, which is undefined for theta_G = 0, depends on where the x axis points, and
//!   a signed error is not smallest at zero; we divide by pi instead and take the
//!   magnitude of the bracket, |wrap(theta' - theta_G) + wrap(theta' - theta_v)| / pi.
//!   theta_v, undefined in the seed, is the bearing from the current centre of mass to the
//!   goal. The term vanishes for the heading midway between the goal heading and the
//!   bearing, so the vehicle is steered onto the goal line instead of merely parallel to
//!   the goal heading, which is what the seed says the term is for. (A sum of two
//!   separate magnitudes would cost the same for every heading between the two angles and
//!   leave the lateral offset uncorrected.)

use std::f64::consts::PI;

use crate::geometry::{wrap_angle, Vec2};

/// Weights w1, w2, w3 of eq 7.2-7.6 (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Distance weight w1.
    pub w1: f64,
    /// Collision-penalty weight w2.
    pub w2: f64,
    /// Orientation weight w3.
    pub w3: f64,
}

/// Fixed quantities of one planning problem used by the objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Goal centre of mass G.
    pub goal: Vec2,
    /// Goal tail point G1 (R behind G along the goal heading).
    pub goal_tail: Vec2,
    /// Goal heading theta_G (rad).
    pub goal_heading_rad: f64,
    /// Normalizing length L_g (m): the start-to-goal distance (at least R).
    pub norm_length_m: f64,
    /// Vehicle length R (m).
    pub length_m: f64,
    /// Nearness distance Delta L (m) where eq 7.6 takes over.
    pub near_distance_m: f64,
}

/// One candidate of the search: the pose after turning by Delta theta_k and advancing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Centre of mass after the step.
    pub com: Vec2,
    /// Heading theta_k + Delta theta_k (rad).
    pub heading_rad: f64,
}

impl Candidate {
    fn dir(&self) -> Vec2 {
        Vec2::new(self.heading_rad.cos(), self.heading_rad.sin())
    }
}

/// Eq 7.2 at the look-ahead line (far from the goal, no obstacles).
pub fn far_distance_terms(c: &Candidate, t: &Target, w: &Weights) -> f64 {
    let lg2 = t.norm_length_m * t.norm_length_m;
    let com_ahead = c.com + c.dir() * t.length_m;
    let tail_ahead = c.com;
    w.w1 * (com_ahead - t.goal).length_squared() / lg2
        + w.w1 * (tail_ahead - t.goal).length_squared() / lg2
}

/// Eq 7.5: eq 7.2 plus w2 times the largest collision severity max t_ij (eq 7.3).
pub fn far_objective(c: &Candidate, t: &Target, w: &Weights, max_severity: f64) -> f64 {
    far_distance_terms(c, t, w) + w.w2 * max_severity
}

/// Eq 7.6 (near the goal): distances of the centre of mass to G and of the tail to G1,
/// the penalty, and the orientation term weighted by (L_g - D) / L_g, where D is the
/// current distance to the goal and `current_com` the centre of mass before the step.
pub fn near_objective(
    c: &Candidate,
    t: &Target,
    w: &Weights,
    max_severity: f64,
    current_com: Vec2,
) -> f64 {
    let lg = t.norm_length_m;
    let lg2 = lg * lg;
    let tail = c.com - c.dir() * t.length_m;
    let d = (current_com - t.goal).length();
    let bearing = (t.goal - current_com).y.atan2((t.goal - current_com).x);
    // The printed bracket (theta' - theta_G)/theta_G + (theta' - theta_v)/theta_G, with the
    // denominator replaced by pi and its magnitude taken: zero when the heading is midway
    // between the goal heading and the bearing to the goal.
    let fade = (d / t.near_distance_m).clamp(0.0, 1.0);
    let orientation = (wrap_angle(c.heading_rad - t.goal_heading_rad)
        + fade * wrap_angle(c.heading_rad - bearing))
    .abs()
        / PI;
    w.w1 * (c.com - t.goal).length_squared() / lg2
        + w.w1 * (tail - t.goal_tail).length_squared() / lg2
        + w.w2 * max_severity
        + w.w3 * ((lg - d) / lg).max(0.0) * orientation
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target() -> Target {
        // Table 7.1: goal (1.40, 0.260) m at -30 deg, start (0.110, 0.040) m, R = 0.110 m.
        let th = (-30f64).to_radians();
        let g = Vec2::new(1.40, 0.260);
        Target {
            goal: g,
            goal_tail: g - Vec2::new(th.cos(), th.sin()) * 0.110,
            goal_heading_rad: th,
            norm_length_m: (g - Vec2::new(0.110, 0.040)).length(),
            length_m: 0.110,
            near_distance_m: 0.075,
        }
    }

    const W: Weights = Weights {
        w1: 100.0,
        w2: 10.0,
        w3: 1.0,
    };

    fn best_heading(f: impl Fn(f64) -> f64) -> f64 {
        (-1800..=1800)
            .map(|k| k as f64 * PI / 1800.0)
            .min_by(|a, b| f(*a).total_cmp(&f(*b)))
            .unwrap()
    }

    #[test]
    fn far_objective_points_at_the_goal() {
        let t = target();
        let p = Vec2::new(0.110, 0.040);
        let best = best_heading(|h| {
            let c = Candidate {
                com: p + Vec2::new(h.cos(), h.sin()) * 0.005,
                heading_rad: h,
            };
            far_objective(&c, &t, &W, 0.0)
        });
        let bearing = (t.goal - p).y.atan2((t.goal - p).x);
        assert!(
            (best - bearing).abs() < 2.0 * PI / 3600.0,
            "{best} vs {bearing}"
        );
    }

    #[test]
    fn printed_far_terms_would_point_away() {
        // The literal eq 7.2 at the candidate pose, tail R behind: its minimum faces away
        // from the goal, which is why the look-ahead evaluation is used.
        let t = target();
        let p = Vec2::new(0.110, 0.040);
        let literal = |h: f64| {
            let u = Vec2::new(h.cos(), h.sin());
            let com = p + u * 0.005;
            let tail = com - u * 0.110;
            (com - t.goal).length_squared() + (tail - t.goal).length_squared()
        };
        let best = best_heading(literal);
        let away = (p - t.goal).y.atan2((p - t.goal).x);
        assert!(wrap_angle(best - away).abs() < 1e-2);
    }

    #[test]
    fn penalty_dominates_distance_differences() {
        // Across candidates within +/-theta_s the distance terms differ by far less than
        // w2 x 1 (the smallest non-zero severity), so a free candidate always wins.
        let t = target();
        let p = Vec2::new(0.110, 0.040);
        let f = |h: f64| {
            far_objective(
                &Candidate {
                    com: p + Vec2::new(h.cos(), h.sin()) * 0.005,
                    heading_rad: h,
                },
                &t,
                &W,
                0.0,
            )
        };
        let spread = (f(0.1) - f(-0.1)).abs();
        assert!(spread < 0.1 * W.w2, "{spread}");
    }

    #[test]
    fn near_objective_is_smallest_at_the_goal_pose() {
        let t = target();
        let at_goal = Candidate {
            com: t.goal,
            heading_rad: t.goal_heading_rad,
        };
        let current =
            t.goal - Vec2::new(t.goal_heading_rad.cos(), t.goal_heading_rad.sin()) * 0.005;
        let f0 = near_objective(&at_goal, &t, &W, 0.0, current);
        assert!(f0.abs() < 1e-9, "{f0}");
        for dh in [-0.2, -0.05, 0.05, 0.2] {
            let c = Candidate {
                com: t.goal,
                heading_rad: t.goal_heading_rad + dh,
            };
            assert!(near_objective(&c, &t, &W, 0.0, current) > f0);
        }
    }

    #[test]
    fn zero_goal_heading_is_well_defined() {
        let mut t = target();
        t.goal_heading_rad = 0.0;
        let c = Candidate {
            com: t.goal,
            heading_rad: 0.1,
        };
        assert!(near_objective(&c, &t, &W, 0.0, t.goal - Vec2::new(0.01, 0.0)).is_finite());
    }
}
