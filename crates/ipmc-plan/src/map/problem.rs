//! Validation of a [`MapConfig`] into a [`Problem`]: finite numbers, sensible ranges,
//! simple polygons (no holes, no crossing edges, no duplicate vertices, non-zero area),
//! and the vehicle rectangle resolved from explicit numbers or from a fin envelope.

use std::f64::consts::PI;

use super::config::{MapConfig, ObstacleConfig, PoseConfig, VehicleConfig};
use super::limits::TurnLimits;
use crate::error::PlanError;
use crate::geometry::{polygon_defect, signed_area, unit, PolygonDefect, Vec2};

/// A vehicle pose: centre of mass and heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Centre-of-mass x (m).
    pub x_m: f64,
    /// Centre-of-mass y (m).
    pub y_m: f64,
    /// Heading (rad), from +x counter-clockwise.
    pub heading_rad: f64,
}

impl Pose {
    /// Creates a pose.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
        }
    }

    /// The centre of mass as a vector.
    pub fn com(&self) -> Vec2 {
        Vec2::new(self.x_m, self.y_m)
    }

    /// The unit heading vector.
    pub fn dir(&self) -> Vec2 {
        unit(self.heading_rad)
    }

    /// The tail point (x_k1, y_k1): `length_m` behind the centre of mass along the heading.
    pub fn tail(&self, length_m: f64) -> Vec2 {
        self.com() - self.dir() * length_m
    }
}

/// The vehicle as the planner sees it: a line of length R swept by a disk of radius w/2
/// (which encloses the R x w rectangle), and a turning limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Rectangle length R (m).
    pub length_m: f64,
    /// Rectangle width w (m).
    pub width_m: f64,
    /// Smallest turning radius of the centre of mass (m).
    pub min_turn_radius_m: f64,
    /// Extra clearance kept from obstacles and walls (m).
    pub safety_margin_m: f64,
}

impl Vehicle {
    /// Half the rectangle width (m).
    pub fn half_width_m(&self) -> f64 {
        0.5 * self.width_m
    }

    /// The obstacle dilation radius: half the width plus the safety margin (m).
    pub fn dilation_radius_m(&self) -> f64 {
        0.5 * self.width_m + self.safety_margin_m
    }

    /// Largest curvature of the centre-of-mass path (1/m).
    pub fn max_curvature_per_m(&self) -> f64 {
        1.0 / self.min_turn_radius_m
    }
}

/// The rectangular workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
}

/// A validated obstacle: a simple polygon in counter-clockwise order.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Zero-based index in the map's `obstacles` list.
    pub index: usize,
    /// Optional name from the map.
    pub name: Option<String>,
    /// Counter-clockwise outline vertices (m).
    pub vertices: Vec<Vec2>,
}

impl Obstacle {
    /// `#index` or `#index 'name'`, as used in messages.
    pub fn label(&self) -> String {
        obstacle_label(self.index, self.name.as_deref())
    }
}

pub(crate) fn obstacle_label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(n) => format!("#{index} '{n}'"),
        None => format!("#{index}"),
    }
}

/// A validated planning problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Workspace bounds.
    pub workspace: Workspace,
    /// Vehicle geometry and turning limit.
    pub vehicle: Vehicle,
    /// The manoeuvring envelope, when known (the use fraction applied).
    pub turn_limits: Option<TurnLimits>,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// Original (not expanded) obstacles.
    pub obstacles: Vec<Obstacle>,
}

fn finite_positive(field: &str, v: f64, fix: &str) -> Result<f64, PlanError> {
    if !v.is_finite() || v <= 0.0 {
        return Err(PlanError::config(
            field,
            format!("must be a finite number > 0, got {v}"),
            fix,
        ));
    }
    Ok(v)
}

fn finite(field: &str, v: f64) -> Result<f64, PlanError> {
    if !v.is_finite() {
        return Err(PlanError::config(
            field,
            format!("must be a finite number, got {v}"),
            "write a plain decimal number",
        ));
    }
    Ok(v)
}

fn pose(which: &str, p: &PoseConfig) -> Result<Pose, PlanError> {
    let x = finite(&format!("{which}.x_m"), p.x_m)?;
    let y = finite(&format!("{which}.y_m"), p.y_m)?;
    let heading = match (p.heading_deg, p.heading_rad) {
        (Some(d), None) => finite(&format!("{which}.heading_deg"), d)?.to_radians(),
        (None, Some(r)) => finite(&format!("{which}.heading_rad"), r)?,
        (Some(_), Some(_)) => {
            return Err(PlanError::config(
                which,
                "both heading_deg and heading_rad are given",
                "keep only one of them",
            ))
        }
        (None, None) => {
            return Err(PlanError::config(
                which,
                "no heading given",
                "add heading_deg (degrees) or heading_rad (radians), counter-clockwise from +x",
            ))
        }
    };
    Ok(Pose::new(x, y, heading))
}

fn vehicle(
    v: &VehicleConfig,
    mean_speed_mps: f64,
) -> Result<(Vehicle, Option<TurnLimits>), PlanError> {
    let (length, width) = match (&v.envelope, v.length_m, v.width_m) {
        (None, Some(l), Some(w)) => (
            finite_positive("vehicle.length_m", l, "Table 7.1 uses R = 0.110 m")?,
            finite_positive("vehicle.width_m", w, "Table 7.1 uses w = 0.014 m")?,
        ),
        (Some(e), None, None) => {
            let head_l = finite_positive(
                "vehicle.envelope.head_length_m",
                e.head_length_m,
                "give the head length from the centre of mass to the fin root",
            )?;
            let head_w = finite_positive(
                "vehicle.envelope.head_width_m",
                e.head_width_m,
                "give the head width",
            )?;
            let fin_l = finite_positive(
                "vehicle.envelope.fin_length_m",
                e.fin_length_m,
                "give the free IPMC strip length",
            )?;
            let defl = e.fin_max_deflection_m;
            if !defl.is_finite() || defl < 0.0 {
                return Err(PlanError::config(
                    "vehicle.envelope.fin_max_deflection_m",
                    format!("must be a finite number >= 0, got {defl}"),
                    "give the largest lateral fin deflection at steady state",
                ));
            }
            (head_l + fin_l, head_w.max(2.0 * defl))
        }
        (Some(_), _, _) => {
            return Err(PlanError::config(
                "vehicle",
                "both envelope and length_m/width_m are given",
                "keep either the envelope or length_m and width_m",
            ))
        }
        _ => {
            return Err(PlanError::config(
                "vehicle",
                "the vehicle rectangle is incomplete",
                "give both length_m and width_m (Table 7.1: 0.110 and 0.014), or an envelope",
            ))
        }
    };
    let floor = match v.min_turn_radius_m {
        Some(r) => Some(finite_positive(
            "vehicle.min_turn_radius_m",
            r,
            "give the smallest turning radius of the centre of mass, e.g. 0.050, or leave it out",
        )?),
        None => None,
    };
    let turn_limits = v.turn_limits.as_ref().map(|t| t.validate()).transpose()?;
    // With an envelope: the curvature it allows at the path's mean speed (slower parts may
    // turn tighter; the speed schedule slows them down), floored by the map's radius.
    let r_min = match &turn_limits {
        Some(l) => {
            let k = l.max_curvature_at(mean_speed_mps.max(l.speed_min_mps));
            let r_env = if k > 0.0 { 1.0 / k } else { f64::INFINITY };
            if !r_env.is_finite() {
                // Say how slow the vehicle must be to turn at all, so the user knows
                // whether a longer span would do.
                let fastest_turn = v.turn_limits.as_ref().and_then(|c| {
                    c.points
                        .iter()
                        .filter(|p| p.curvature_per_m > 0.0)
                        .max_by(|a, b| a.speed_mps.total_cmp(&b.speed_mps))
                });
                let hint = match fastest_turn {
                    Some(p) => format!(
                        "; it turns only at {:.2} mm/s or slower (radius {:.3} m there): a span {:.0} times longer would be needed",
                        p.speed_mps * 1e3,
                        1.0 / p.curvature_per_m,
                        (mean_speed_mps / p.speed_mps).ceil()
                    ),
                    None => "; it turns at no speed of its grid".to_string(),
                };
                return Err(PlanError::NoPath {
                    reason: format!(
                        "infeasible for this vehicle: at the mean speed this map needs ({:.2} mm/s) the envelope allows no turn at all{hint}",
                        mean_speed_mps * 1e3
                    ),
                });
            }
            r_env.max(floor.unwrap_or(0.0))
        }
        None => floor.unwrap_or(super::config::SEED_MIN_TURN_RADIUS_M),
    };
    let margin = v.safety_margin_m;
    if !margin.is_finite() || margin < 0.0 {
        return Err(PlanError::config(
            "vehicle.safety_margin_m",
            format!("must be a finite number >= 0, got {margin}"),
            "use 0 for none, or the expected tracking error in metres",
        ));
    }
    Ok((
        Vehicle {
            length_m: length,
            width_m: width,
            min_turn_radius_m: r_min,
            safety_margin_m: margin,
        },
        turn_limits,
    ))
}

fn obstacle(index: usize, o: &ObstacleConfig) -> Result<Obstacle, PlanError> {
    let label = obstacle_label(index, o.name.as_deref());
    let err = |problem: String, fix: &str| PlanError::Obstacle {
        index,
        label: label.clone(),
        problem,
        fix: fix.to_string(),
    };
    if let Some(holes) = &o.holes_m {
        if !holes.is_empty() {
            return Err(err(
                format!("has {} hole(s) (holes_m), which the planner does not support", holes.len()),
                "split the obstacle into simple polygons that leave the hole open (a ring becomes two C shapes), or drop holes_m if the hole is not navigable",
            ));
        }
    }
    let vertices: Vec<Vec2> = o.vertices_m.iter().map(|p| Vec2::new(p[0], p[1])).collect();
    if let Some(defect) = polygon_defect(&vertices) {
        return Err(match defect {
            PolygonDefect::TooFewVertices(n) => err(
                format!("has {n} vertices in vertices_m"),
                "a polygon needs at least 3 vertices [x, y]",
            ),
            PolygonDefect::NonFinite(i) => err(
                format!("vertex {i} {:?} is not a finite number", o.vertices_m[i]),
                "write plain decimal coordinates in metres",
            ),
            PolygonDefect::DuplicateVertex(i, j) => err(
                format!("vertices {i} and {j} coincide at {:?}", o.vertices_m[i]),
                "remove the repeated vertex (do not close the outline by repeating the first vertex)",
            ),
            PolygonDefect::ZeroArea => err(
                "has zero area (all vertices on one line)".into(),
                "give the outline of a solid region; model a thin wall as a narrow rectangle",
            ),
            PolygonDefect::SelfIntersecting(i, j) => err(
                format!(
                    "is self-intersecting: edge {i}-{} crosses edge {j}-{}",
                    i + 1,
                    (j + 1) % vertices.len()
                ),
                "list the vertices in order around the outline, or split it into simple polygons",
            ),
        });
    }
    let mut vertices = vertices;
    if signed_area(&vertices) < 0.0 {
        vertices.reverse();
    }
    Ok(Obstacle {
        index,
        name: o.name.clone(),
        vertices,
    })
}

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
    use crate::map::{FinEnvelope, PlannerConfig, TimingConfig, WorkspaceConfig};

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
