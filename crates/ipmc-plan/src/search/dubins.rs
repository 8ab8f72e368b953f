//! Dubins paths: the shortest forward-only curves of bounded curvature between two poses
//! (three pieces, each a turn at the minimum radius or a straight line). Used as the
//! hybrid-A* fallback's heuristic and its final "analytic shot" onto the exact goal pose.
//!
//! The six words are computed in the normalized frame of Shkel and Lumelsky (2001); each
//! candidate is checked by integrating it and comparing the end pose, so a numerically
//! degenerate word can never be returned.

use std::f64::consts::TAU;

use crate::geometry::wrap_two_pi;
use crate::map::Pose;

/// One piece of a Dubins path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// Left turn (counter-clockwise) at the minimum radius.
    Left,
    /// Straight line.
    Straight,
    /// Right turn at the minimum radius.
    Right,
}

/// A Dubins path: three pieces with their lengths in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DubinsPath {
    /// Piece kinds.
    pub pieces: [Piece; 3],
    /// Piece lengths (m).
    pub lengths_m: [f64; 3],
    /// Turning radius used (m).
    pub radius_m: f64,
}

impl DubinsPath {
    /// Total length (m).
    pub fn length_m(&self) -> f64 {
        self.lengths_m.iter().sum()
    }

    /// The pose after travelling `s` metres along the path from `start`.
    pub fn pose_at(&self, start: &Pose, s: f64) -> Pose {
        let mut p = *start;
        let mut left = s.max(0.0);
        for (piece, &len) in self.pieces.iter().zip(&self.lengths_m) {
            let ds = left.min(len);
            p = follow(&p, *piece, ds, self.radius_m);
            left -= ds;
            if left <= 0.0 {
                break;
            }
        }
        p
    }
}

fn follow(p: &Pose, piece: Piece, ds: f64, rho: f64) -> Pose {
    let kappa = match piece {
        Piece::Left => 1.0 / rho,
        Piece::Straight => 0.0,
        Piece::Right => -1.0 / rho,
    };
    super::greedy::advance_arc(p, kappa, ds)
}

/// All valid Dubins paths from `a` to `b` with turning radius `rho`, shortest first.
pub fn dubins_paths(a: &Pose, b: &Pose, rho: f64) -> Vec<DubinsPath> {
    use Piece::{Left as L, Right as R, Straight as S};
    let dx = b.x_m - a.x_m;
    let dy = b.y_m - a.y_m;
    let d = (dx * dx + dy * dy).sqrt() / rho;
    let theta = if d > 0.0 { dy.atan2(dx) } else { 0.0 };
    let al = wrap_two_pi(a.heading_rad - theta);
    let be = wrap_two_pi(b.heading_rad - theta);
    let (sa, ca, sb, cb) = (al.sin(), al.cos(), be.sin(), be.cos());
    let cab = (al - be).cos();
    let mut out = Vec::with_capacity(6);
    let mut push = |pieces: [Piece; 3], t: f64, p: f64, q: f64| {
        if !(t.is_finite() && p.is_finite() && q.is_finite()) || t < 0.0 || p < 0.0 || q < 0.0 {
            return;
        }
        out.push(DubinsPath {
            pieces,
            lengths_m: [t * rho, p * rho, q * rho],
            radius_m: rho,
        });
    };
    // LSL
    let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
    if p2 >= 0.0 {
        let tmp = (cb - ca).atan2(d + sa - sb);
        push(
            [L, S, L],
            wrap_two_pi(tmp - al),
            p2.sqrt(),
            wrap_two_pi(be - tmp),
        );
    }
    // RSR
    let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
    if p2 >= 0.0 {
        let tmp = (ca - cb).atan2(d - sa + sb);
        push(
            [R, S, R],
            wrap_two_pi(al - tmp),
            p2.sqrt(),
            wrap_two_pi(tmp - be),
        );
    }
    // LSR
    let p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
    if p2 >= 0.0 {
        let p = p2.sqrt();
        let tmp = (-ca - cb).atan2(d + sa + sb) - (-2.0f64).atan2(p);
        push([L, S, R], wrap_two_pi(tmp - al), p, wrap_two_pi(tmp - be));
    }
    // RSL
    let p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
    if p2 >= 0.0 {
        let p = p2.sqrt();
        let tmp = (ca + cb).atan2(d - sa - sb) - 2.0f64.atan2(p);
        push([R, S, L], wrap_two_pi(al - tmp), p, wrap_two_pi(be - tmp));
    }
    // RLR
    let tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
    if tmp.abs() <= 1.0 {
        let p = wrap_two_pi(TAU - tmp.acos());
        let t = wrap_two_pi(al - (ca - cb).atan2(d - sa + sb) + p / 2.0);
        push([R, L, R], t, p, wrap_two_pi(al - be - t + p));
    }
    // LRL
    let tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
    if tmp.abs() <= 1.0 {
        let p = wrap_two_pi(TAU - tmp.acos());
        let t = wrap_two_pi(-al - (ca - cb).atan2(d + sa - sb) + p / 2.0);
        push([L, R, L], t, p, wrap_two_pi(be - al - t + p));
    }
    // Keep only words whose integrated end pose is the goal (guards the formulas and
    // their degenerate cases).
    let tol = 1e-6 * rho.max(1.0);
    out.retain(|path| {
        let e = path.pose_at(a, path.length_m());
        (e.x_m - b.x_m).abs() < tol
            && (e.y_m - b.y_m).abs() < tol
            && crate::geometry::wrap_angle(e.heading_rad - b.heading_rad).abs() < 1e-6
    });
    out.sort_by(|x, y| x.length_m().total_cmp(&y.length_m()));
    out
}

/// The shortest Dubins path length (m), or infinity if none was found.
pub fn dubins_length(a: &Pose, b: &Pose, rho: f64) -> f64 {
    dubins_paths(a, b, rho)
        .first()
        .map_or(f64::INFINITY, |p| p.length_m())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn straight_ahead_is_the_distance() {
        let a = Pose::new(0.0, 0.0, 0.3);
        let b = Pose::new(0.3f64.cos(), 0.3f64.sin(), 0.3);
        assert!((dubins_length(&a, &b, 0.05) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn u_turn_is_half_a_circle() {
        // From (0,0) heading +x to (0, 2 rho) heading -x: a left half circle.
        let rho = 0.05;
        let a = Pose::new(0.0, 0.0, 0.0);
        let b = Pose::new(0.0, 2.0 * rho, std::f64::consts::PI);
        assert!((dubins_length(&a, &b, rho) - std::f64::consts::PI * rho).abs() < 1e-9);
    }

    proptest! {
        #[test]
        fn some_word_always_connects(
            x in -1.0f64..1.0, y in -1.0f64..1.0, h0 in -3.1f64..3.1, h1 in -3.1f64..3.1,
            rho in 0.01f64..0.3,
        ) {
            let a = Pose::new(0.0, 0.0, h0);
            let b = Pose::new(x, y, h1);
            let paths = dubins_paths(&a, &b, rho);
            prop_assert!(!paths.is_empty());
            // Never shorter than the straight distance.
            prop_assert!(paths[0].length_m() >= (x * x + y * y).sqrt() - 1e-9);
        }
    }
}
