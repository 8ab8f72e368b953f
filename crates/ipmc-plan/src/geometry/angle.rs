//! Angle helpers: wrapping to (-pi, pi], unit heading vectors and unwrapping a heading
//! sequence so that time references never jump by 2 pi.

use std::f64::consts::PI;

use super::Vec2;

/// Wraps an angle to the interval (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let mut w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// Wraps an angle to [0, 2 pi).
pub fn wrap_two_pi(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w >= 2.0 * PI {
        0.0
    } else {
        w
    }
}

/// The unit vector pointing along `heading_rad` (measured from +x, counter-clockwise).
#[inline]
pub fn unit(heading_rad: f64) -> Vec2 {
    Vec2::new(heading_rad.cos(), heading_rad.sin())
}

/// Unwraps a heading sequence: each value differs from the previous one by the wrapped
/// difference, so the sequence is continuous and starts at `headings[0]`.
pub fn unwrap_angles(headings: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(headings.len());
    for (k, &h) in headings.iter().enumerate() {
        if k == 0 {
            out.push(h);
        } else {
            let prev = out[k - 1];
            out.push(prev + wrap_angle(h - prev));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_covers_both_ends() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_two_pi(-0.5) - (2.0 * PI - 0.5)).abs() < 1e-12);
    }

    #[test]
    fn unwrap_removes_jumps() {
        let u = unwrap_angles(&[3.0, -3.0, -2.9]);
        assert!((u[1] - (2.0 * PI - 3.0)).abs() < 1e-12);
        assert!((u[2] - (2.0 * PI - 2.9)).abs() < 1e-12);
    }
}
