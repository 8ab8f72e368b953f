//! Disturbances outside the catalog, injected only by the validation (never offered to
//! the diagnosis): the diagnosis must answer `unexplained` for them, not a wrong name.
//!
//! Physical ones act in the simulation: a tank slosh (a lateral seiche force on the
//! head) and a fin stall (the fin's normal drag collapses above a stall speed, the drag
//! crisis of a flat plate). Measurement ones act on the record: a uniform water current
//! (drift: by Galilean invariance a uniform current only adds `u_c t` to the positions),
//! a camera scale error (a wrong pixel size), a camera rotation (the camera's axes turned
//! against the tank's), and a heading drift of the tracker.

use ipmc_model::beam::PointKinematics;
use ipmc_model::effects::{Effect, FinPointTerms, ForceContext};
use ipmc_model::math::Vec2;

use crate::measure::{Channel, MeasuredData};

/// A lateral force on the head oscillating with a tank's first sloshing mode (a seiche):
/// `F_y = F sin(2 pi t / T)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TankSlosh {
    /// Force amplitude, N.
    pub force_n: f64,
    /// Slosh period, s.
    pub period_s: f64,
}

impl Effect for TankSlosh {
    fn name(&self) -> &str {
        "tank_slosh"
    }

    fn generalized_forces(&self, ctx: &ForceContext<'_>, forces: &mut [f64]) {
        if ctx.head_dofs >= 3 {
            forces[1] += self.force_n * (std::f64::consts::TAU * ctx.t_s / self.period_s).sin();
        }
    }
}

/// A stalling fin: above the stall speed `v_s` of the fin's normal velocity the normal
/// drag loses `F = 1/2 rho b C (|v_n| - v_s)^2` per unit length (acting along the motion,
/// against the model's resistive force). Not a drag factor: it grows with the excess
/// speed, so it cuts the strokes' fast middle and leaves their slow ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinStall {
    /// Coefficient of the lost drag, 1.
    pub coefficient: f64,
    /// Normal speed above which the flow separates, m/s.
    pub stall_speed_mps: f64,
    /// Fin width `b`, m.
    pub width_m: f64,
}

impl Effect for FinStall {
    fn name(&self) -> &str {
        "fin_stall"
    }

    fn uses_fin_points(&self) -> bool {
        true
    }

    fn fin_point(&self, _t_s: f64, p: &PointKinematics, terms: &mut FinPointTerms) {
        let n = Vec2::new(-p.tangent.y, p.tangent.x);
        let vn = p.velocity.dot(&n);
        let excess = vn.abs() - self.stall_speed_mps;
        if excess > 0.0 {
            let f = 0.5 * 1000.0 * self.width_m * self.coefficient * excess * excess;
            terms.force_n_per_m += f * vn.signum() * n;
        }
    }
}

/// A disturbance of the record itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RecordDisturbance {
    /// A uniform water current carrying the vehicle, m/s.
    Drift {
        /// Along x.
        u_mps: f64,
        /// Along y.
        v_mps: f64,
    },
    /// Positions scaled by `1 + k` about the camera's centre (a wrong pixel size).
    CameraScale {
        /// Relative scale error.
        k: f64,
        /// Camera centre in the tank frame, m.
        center_m: (f64, f64),
    },
    /// The camera's axes turned by an angle against the tank's, rad.
    CameraRotation {
        /// Angle, rad.
        angle_rad: f64,
    },
    /// The tracker's heading drifting at a constant rate, rad/s.
    HeadingDrift {
        /// Rate, rad/s.
        rate_rad_s: f64,
    },
}

impl RecordDisturbance {
    /// A short name.
    pub fn name(&self) -> &'static str {
        match self {
            RecordDisturbance::Drift { .. } => "drift",
            RecordDisturbance::CameraScale { .. } => "camera_scale",
            RecordDisturbance::CameraRotation { .. } => "camera_rotation",
            RecordDisturbance::HeadingDrift { .. } => "heading_drift",
        }
    }

    /// Applies the disturbance to a rendered record.
    pub fn apply(&self, data: &mut MeasuredData) {
        let t0 = data.t_s.first().copied().unwrap_or(0.0);
        let t: Vec<f64> = data.t_s.iter().map(|t| t - t0).collect();
        let col =
            |data: &MeasuredData, ch: Channel| data.series.iter().position(|s| s.channel == ch);
        let (ix, iy, ih) = (
            col(data, Channel::X),
            col(data, Channel::Y),
            col(data, Channel::Heading),
        );
        match *self {
            RecordDisturbance::Drift { u_mps, v_mps } => {
                for (i, rate) in [(ix, u_mps), (iy, v_mps)] {
                    if let Some(i) = i {
                        for (v, t) in data.series[i].values.iter_mut().zip(&t) {
                            if let Some(x) = v {
                                *x += rate * t;
                            }
                        }
                    }
                }
            }
            RecordDisturbance::CameraScale { k, center_m } => {
                for (i, c) in [(ix, center_m.0), (iy, center_m.1)] {
                    if let Some(i) = i {
                        for x in data.series[i].values.iter_mut().flatten() {
                            *x = c + (1.0 + k) * (*x - c);
                        }
                    }
                }
            }
            RecordDisturbance::CameraRotation { angle_rad } => {
                let (s, c) = angle_rad.sin_cos();
                if let (Some(ix), Some(iy)) = (ix, iy) {
                    for k in 0..data.t_s.len() {
                        if let (Some(x), Some(y)) =
                            (data.series[ix].values[k], data.series[iy].values[k])
                        {
                            data.series[ix].values[k] = Some(c * x - s * y);
                            data.series[iy].values[k] = Some(s * x + c * y);
                        }
                    }
                }
                if let Some(ih) = ih {
                    for x in data.series[ih].values.iter_mut().flatten() {
                        *x += angle_rad;
                    }
                }
            }
            RecordDisturbance::HeadingDrift { rate_rad_s } => {
                if let Some(ih) = ih {
                    for (v, t) in data.series[ih].values.iter_mut().zip(&t) {
                        if let Some(x) = v {
                            *x += rate_rad_s * t;
                        }
                    }
                }
            }
        }
    }
}

/// An out-of-catalog disturbance of a validation record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Withheld {
    /// A lateral seiche force.
    Slosh(TankSlosh),
    /// A stalling fin.
    Stall(FinStall),
    /// A disturbance of the record.
    Record(RecordDisturbance),
}

impl Withheld {
    /// A short name.
    pub fn name(&self) -> &'static str {
        match self {
            Withheld::Slosh(_) => "tank_slosh",
            Withheld::Stall(_) => "fin_stall",
            Withheld::Record(r) => r.name(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> MeasuredData {
        let t = vec![1.0, 2.0, 3.0, 4.0];
        let x = vec![Some(0.0), Some(0.01), Some(0.02), Some(0.03)];
        let y = vec![Some(0.0), None, Some(0.01), Some(0.02)];
        let h = vec![Some(0.0), Some(0.1), Some(0.2), Some(0.3)];
        MeasuredData::new(
            t,
            vec![
                ("x_m".into(), x),
                ("y_m".into(), y),
                ("heading_rad".into(), h),
            ],
        )
        .expect("valid record")
    }

    fn values(d: &MeasuredData, ch: Channel) -> Vec<Option<f64>> {
        d.get(ch).map(|s| s.values.clone()).unwrap_or_default()
    }

    #[test]
    fn drift_adds_the_current_times_the_elapsed_time() {
        let mut d = record();
        RecordDisturbance::Drift {
            u_mps: 1e-3,
            v_mps: -2e-3,
        }
        .apply(&mut d);
        let x = values(&d, Channel::X);
        assert!((x[2].unwrap_or(f64::NAN) - (0.02 + 2e-3)).abs() < 1e-15);
        let y = values(&d, Channel::Y);
        assert_eq!(y[1], None);
        assert!((y[2].unwrap_or(f64::NAN) - (0.01 - 4e-3)).abs() < 1e-15);
    }

    #[test]
    fn rotation_turns_positions_and_heading_together_and_scale_keeps_the_centre() {
        let mut d = record();
        let a = 0.1f64;
        RecordDisturbance::CameraRotation { angle_rad: a }.apply(&mut d);
        let x = values(&d, Channel::X)[2].unwrap_or(f64::NAN);
        let y = values(&d, Channel::Y)[2].unwrap_or(f64::NAN);
        assert!((x.hypot(y) - 0.02f64.hypot(0.01)).abs() < 1e-15);
        assert!((values(&d, Channel::Heading)[0].unwrap_or(f64::NAN) - a).abs() < 1e-15);
        let mut d = record();
        RecordDisturbance::CameraScale {
            k: 0.04,
            center_m: (0.01, 0.0),
        }
        .apply(&mut d);
        assert!((values(&d, Channel::X)[1].unwrap_or(f64::NAN) - 0.01).abs() < 1e-15);
        assert!((values(&d, Channel::X)[2].unwrap_or(f64::NAN) - 0.0204).abs() < 1e-15);
    }
}
