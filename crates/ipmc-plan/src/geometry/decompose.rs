//! Exact convex decomposition of a simple polygon: ear-clipping triangulation followed by
//! parry2d's Hertel-Mehlhorn merge. Unlike an approximate (VHACD) decomposition the parts
//! cover the polygon exactly, so dilating each part by a disk and taking the union gives
//! the exact Minkowski sum of the obstacle with the disk
//! ((A u B) + D = (A + D) u (B + D)).

use super::{cross, signed_area, Vec2};

/// Triangulates a simple counter-clockwise polygon by ear clipping (O(n^3) worst case,
/// fine for obstacle outlines of tens of vertices). Returns CCW index triples.
pub fn triangulate(vertices: &[Vec2]) -> Vec<[u32; 3]> {
    let n = vertices.len();
    let mut idx: Vec<usize> = (0..n).collect();
    if signed_area(vertices) < 0.0 {
        idx.reverse();
    }
    let mut tris = Vec::with_capacity(n.saturating_sub(2));
    let mut guard = 0usize;
    while idx.len() > 3 && guard < n * n + 10 {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (vertices[ia], vertices[ib], vertices[ic]);
            let turn = cross(b - a, c - b);
            if turn < 0.0 {
                continue; // reflex vertex: not an ear
            }
            if turn == 0.0 {
                // Collinear vertex: drop it without emitting a triangle, the outline
                // is unchanged.
                idx.remove(i);
                clipped = true;
                break;
            }
            let blocked = idx
                .iter()
                .any(|&j| j != ia && j != ib && j != ic && point_in_triangle(vertices[j], a, b, c));
            if !blocked {
                tris.push([ia as u32, ib as u32, ic as u32]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        let (a, b, c) = (vertices[idx[0]], vertices[idx[1]], vertices[idx[2]]);
        if cross(b - a, c - b) > 0.0 {
            tris.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
        }
    }
    tris
}

/// Closed point-in-triangle test for a CCW triangle.
fn point_in_triangle(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0
}

/// Splits a simple polygon into convex CCW parts that cover it exactly.
pub fn convex_decomposition(vertices: &[Vec2]) -> Vec<Vec<Vec2>> {
    let tris = triangulate(vertices);
    parry2d_f64::transformation::hertel_mehlhorn(vertices, &tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area_sum(parts: &[Vec<Vec2>]) -> f64 {
        parts.iter().map(|p| signed_area(p)).sum()
    }

    #[test]
    fn l_shape_covers_its_area_with_convex_parts() {
        let l: Vec<Vec2> = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .iter()
        .map(|&(x, y)| Vec2::new(x, y))
        .collect();
        let parts = convex_decomposition(&l);
        assert!(parts.len() >= 2);
        assert!((area_sum(&parts) - 3.0).abs() < 1e-12);
        for p in &parts {
            let n = p.len();
            for i in 0..n {
                assert!(cross(p[(i + 1) % n] - p[i], p[(i + 2) % n] - p[(i + 1) % n]) >= -1e-12);
            }
        }
    }

    #[test]
    fn clockwise_input_is_handled() {
        let sq: Vec<Vec2> = [(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)]
            .iter()
            .map(|&(x, y)| Vec2::new(x, y))
            .collect();
        let tris = triangulate(&sq);
        assert_eq!(tris.len(), 2);
    }

    #[test]
    fn comb_with_many_reflex_vertices() {
        // A comb: 5 teeth, 22 vertices, area = base 5x1 + 5 teeth of 0.5x2.
        let mut pts = vec![Vec2::new(0.0, 0.0), Vec2::new(5.0, 0.0)];
        for k in (0..5).rev() {
            let x = k as f64;
            pts.push(Vec2::new(x + 1.0, 1.0));
            pts.push(Vec2::new(x + 0.75, 1.0));
            pts.push(Vec2::new(x + 0.75, 3.0));
            pts.push(Vec2::new(x + 0.25, 3.0));
            pts.push(Vec2::new(x + 0.25, 1.0));
            pts.push(Vec2::new(x, 1.0));
        }
        // Remove the duplicated corner points at x = 1,2,3,4 (x + 1.0 of tooth k equals x of k+1).
        pts.dedup_by(|a, b| (*a - *b).length() < 1e-12);
        let parts = convex_decomposition(&pts);
        assert!((area_sum(&parts) - (5.0 + 5.0 * 0.5 * 2.0)).abs() < 1e-9);
    }
}
