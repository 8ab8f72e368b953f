//! Validation of a [`MapConfig`] into a [`Problem`]: the workspace, start and goal, the
//! vehicle and every obstacle checked field by field (the validators are in `validate`).

use std::f64::consts::PI;

use super::config::MapConfig;
use super::types::{Problem, Vehicle, Workspace};
use super::validate::{finite, finite_positive, obstacle, pose, vehicle};
use crate::error::PlanError;
use crate::geometry::Vec2;

impl MapConfig {
    /// Validates the map into a problem. Geometric checks that need the expanded obstacles
    /// (start or goal inside an obstacle) are done by [`crate::World::new`].
    pub fn to_problem(&self) -> Result<Problem, PlanError> {
        let w = &self.workspace;
        let x_min = finite("workspace.x_min_m", w.x_min_m)?;
        let x_max = finite("workspace.x_max_m", w.x_max_m)?;
        let y_min = finite("workspace.y_min_m", w.y_min_m)?;
        let y_max = finite("workspace.y_max_m", w.y_max_m)?;
        if x_max <= x_min || y_max <= y_min {
            return Err(PlanError::config(
                "workspace",
                format!("empty area: x from {x_min} to {x_max}, y from {y_min} to {y_max} m"),
                "make x_max_m > x_min_m and y_max_m > y_min_m",
            ));
        }
        let start = pose("start", &self.start)?;
        let goal = pose("goal", &self.goal)?;
        let mean_speed = (goal.com() - start.com()).length() / self.timing.time_span_s.max(1e-9);
        let (vehicle, turn_limits) = vehicle(&self.vehicle, mean_speed)?;
        let obstacles = self
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| obstacle(i, o))
            .collect::<Result<Vec<_>, _>>()?;
        self.check_planner(&vehicle)?;
        self.check_timing()?;
        Ok(Problem {
            workspace: Workspace {
                min: Vec2::new(x_min, y_min),
                max: Vec2::new(x_max, y_max),
            },
            vehicle,
            turn_limits,
            start,
            goal,
            obstacles,
        })
    }

    fn check_planner(&self, vehicle: &Vehicle) -> Result<(), PlanError> {
        let p = &self.planner;
        for (field, v) in [
            ("planner.w1", p.w1),
            ("planner.w2", p.w2),
            ("planner.w3", p.w3),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(PlanError::config(
                    field,
                    format!("must be a finite number >= 0, got {v}"),
                    "Table 7.1 uses w1 = 100, w2 = 10, w3 = 1",
                ));
            }
        }
        finite_positive(
            "planner.near_goal_distance_m",
            p.near_goal_distance_m,
            "Table 7.1 uses 0.075",
        )?;
        finite_positive("planner.step_m", p.step_m, "Table 7.1 uses 0.005")?;
        finite_positive(
            "planner.goal_tolerance_m",
            p.goal_tolerance_m,
            "the default is 0.010",
        )?;
        finite_positive(
            "planner.goal_heading_tolerance_deg",
            p.goal_heading_tolerance_deg,
            "the default is 5",
        )?;
        finite_positive(
            "planner.edge_error_m",
            p.edge_error_m,
            "the default is 5e-5",
        )?;
        if p.step_m > 0.5 * vehicle.length_m {
            return Err(PlanError::config(
                "planner.step_m",
                format!(
                    "{} m is more than half the vehicle length {} m",
                    p.step_m, vehicle.length_m
                ),
                "use a step much smaller than the vehicle (Table 7.1: 0.005 m for R = 0.110 m)",
            ));
        }
        if p.search_half_angle_rad(vehicle.min_turn_radius_m) > PI / 2.0 {
            return Err(PlanError::config(
                "vehicle.min_turn_radius_m",
                format!(
                    "{} m with step_m {} m gives a heading search wider than 90 degrees",
                    vehicle.min_turn_radius_m, p.step_m
                ),
                "use a turning radius of at least 2/pi x step_m",
            ));
        }
        if p.heading_candidates < 3 || p.heading_candidates.is_multiple_of(2) {
            return Err(PlanError::config(
                "planner.heading_candidates",
                format!(
                    "must be odd and >= 3 (so that 'straight on' is tried), got {}",
                    p.heading_candidates
                ),
                "the default is 21",
            ));
        }
        if let Some(l) = p.lookahead_m {
            if !l.is_finite() || l < 0.0 {
                return Err(PlanError::config(
                    "planner.lookahead_m",
                    format!("must be a finite number >= 0, got {l}"),
                    "use 0 for the seed's pure method or leave it out for a quarter turn",
                ));
            }
        }
        let lat = &p.lattice;
        finite_positive("planner.lattice.cell_m", lat.cell_m, "the default is 0.010")?;
        finite_positive(
            "planner.lattice.primitive_length_m",
            lat.primitive_length_m,
            "the default is 0.020",
        )?;
        if lat.primitive_length_m < lat.cell_m * std::f64::consts::SQRT_2 {
            return Err(PlanError::config(
                "planner.lattice.primitive_length_m",
                format!(
                    "{} m does not leave a {} m cell",
                    lat.primitive_length_m, lat.cell_m
                ),
                "use a primitive at least 1.42 x cell_m long",
            ));
        }
        if lat.heading_bins < 8 {
            return Err(PlanError::config(
                "planner.lattice.heading_bins",
                format!("{} is too coarse", lat.heading_bins),
                "use at least 8 (the default is 72)",
            ));
        }
        if lat.max_expansions == 0 {
            return Err(PlanError::config(
                "planner.lattice.max_expansions",
                "must be at least 1",
                "the default is 20000",
            ));
        }
        Ok(())
    }

    fn check_timing(&self) -> Result<(), PlanError> {
        let t = &self.timing;
        finite_positive(
            "timing.time_span_s",
            t.time_span_s,
            "the seed's example uses 300",
        )?;
        finite_positive(
            "timing.speed_min_mps",
            t.speed_min_mps,
            "eq 5.3 is valid from 1.86e-3",
        )?;
        finite_positive(
            "timing.speed_max_mps",
            t.speed_max_mps,
            "eq 5.3 is valid up to 10.6e-3",
        )?;
        finite_positive(
            "timing.sample_period_s",
            t.sample_period_s,
            "the default is 0.5",
        )?;
        if t.speed_max_mps < t.speed_min_mps {
            return Err(PlanError::config(
                "timing.speed_max_mps",
                format!(
                    "{} is below speed_min_mps {}",
                    t.speed_max_mps, t.speed_min_mps
                ),
                "give the reachable speed range in increasing order",
            ));
        }
        if let Some(r) = t.ramp_s {
            if !r.is_finite() || r < 0.0 || 2.0 * r > t.time_span_s {
                return Err(PlanError::config(
                    "timing.ramp_s",
                    format!("{r} s does not fit twice in the {} s span", t.time_span_s),
                    "use a ramp between 0 and half the time span",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::signed_area;
    use crate::map::{FinEnvelope, PlannerConfig, TimingConfig, WorkspaceConfig};
    use crate::map::{ObstacleConfig, PoseConfig, VehicleConfig};

    fn map() -> MapConfig {
        MapConfig {
            description: None,
            workspace: WorkspaceConfig {
                x_min_m: 0.0,
                x_max_m: 1.0,
                y_min_m: 0.0,
                y_max_m: 0.5,
            },
            vehicle: VehicleConfig {
                length_m: Some(0.110),
                width_m: Some(0.014),
                envelope: None,
                min_turn_radius_m: Some(0.05),
                safety_margin_m: 0.0,
                turn_limits: None,
            },
            start: PoseConfig {
                x_m: 0.2,
                y_m: 0.2,
                heading_deg: Some(90.0),
                heading_rad: None,
            },
            goal: PoseConfig {
                x_m: 0.8,
                y_m: 0.2,
                heading_deg: None,
                heading_rad: Some(-0.5),
            },
            obstacles: vec![],
            planner: PlannerConfig::default(),
            timing: TimingConfig::default(),
            tracking: Default::default(),
        }
    }

    #[test]
    fn headings_in_degrees_or_radians() {
        let p = map().to_problem().unwrap();
        assert!((p.start.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(p.goal.heading_rad, -0.5);
        let mut m = map();
        m.goal.heading_deg = Some(10.0);
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("keep only one"));
        m.goal.heading_deg = None;
        m.goal.heading_rad = None;
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("no heading"));
    }

    #[test]
    fn envelope_gives_the_enclosing_rectangle() {
        let mut m = map();
        m.vehicle.length_m = None;
        m.vehicle.width_m = None;
        m.vehicle.envelope = Some(FinEnvelope {
            head_length_m: 0.06,
            head_width_m: 0.012,
            fin_length_m: 0.05,
            fin_max_deflection_m: 0.009,
        });
        let v = m.to_problem().unwrap().vehicle;
        assert!((v.length_m - 0.110).abs() < 1e-15);
        assert!((v.width_m - 0.018).abs() < 1e-15); // 2 x 9 mm deflection beats the head
        m.vehicle.width_m = Some(0.01);
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("both envelope"));
    }

    #[test]
    fn clockwise_obstacles_are_reoriented_and_holes_rejected() {
        let mut m = map();
        m.obstacles.push(ObstacleConfig {
            name: Some("cw".into()),
            vertices_m: vec![[0.4, 0.1], [0.4, 0.2], [0.5, 0.2], [0.5, 0.1]],
            holes_m: None,
        });
        let p = m.to_problem().unwrap();
        assert!(signed_area(&p.obstacles[0].vertices) > 0.0);
        m.obstacles[0].holes_m = Some(vec![vec![[0.42, 0.12], [0.45, 0.12], [0.45, 0.15]]]);
        let e = m.to_problem().unwrap_err().to_string();
        assert!(e.contains("obstacle #0 'cw'") && e.contains("hole"), "{e}");
    }

    #[test]
    fn nonsense_numbers_name_their_field() {
        let mut m = map();
        m.vehicle.min_turn_radius_m = Some(-1.0);
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("vehicle.min_turn_radius_m"));
        let mut m = map();
        m.workspace.x_max_m = f64::NAN;
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("workspace.x_max_m"));
        let mut m = map();
        m.planner.heading_candidates = 20;
        assert!(m.to_problem().unwrap_err().to_string().contains("odd"));
        let mut m = map();
        m.timing.speed_max_mps = 1e-3;
        assert!(m
            .to_problem()
            .unwrap_err()
            .to_string()
            .contains("timing.speed_max_mps"));
    }
}
