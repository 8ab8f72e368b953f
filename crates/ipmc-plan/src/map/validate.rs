//! Field validators of the map file: finite numbers, poses with exactly one heading, the
//! vehicle rectangle resolved from explicit numbers or from a fin envelope, and simple
//! polygons (no holes, no crossing edges, no duplicate vertices, non-zero area).

use super::config::{ObstacleConfig, PoseConfig, VehicleConfig};
use super::limits::TurnLimits;
use super::types::{obstacle_label, Obstacle, Pose, Vehicle};
use crate::error::PlanError;
use crate::geometry::{polygon_defect, signed_area, PolygonDefect, Vec2};

pub(super) fn finite_positive(field: &str, v: f64, fix: &str) -> Result<f64, PlanError> {
    if !v.is_finite() || v <= 0.0 {
        return Err(PlanError::config(
            field,
            format!("must be a finite number > 0, got {v}"),
            fix,
        ));
    }
    Ok(v)
}

pub(super) fn finite(field: &str, v: f64) -> Result<f64, PlanError> {
    if !v.is_finite() {
        return Err(PlanError::config(
            field,
            format!("must be a finite number, got {v}"),
            "write a plain decimal number",
        ));
    }
    Ok(v)
}

pub(super) fn pose(which: &str, p: &PoseConfig) -> Result<Pose, PlanError> {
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

pub(super) fn vehicle(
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

pub(super) fn obstacle(index: usize, o: &ObstacleConfig) -> Result<Obstacle, PlanError> {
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
