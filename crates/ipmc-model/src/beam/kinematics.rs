//! Kinematics of the fin: positions, velocities, Jacobians and velocity-product
//! accelerations of points on the elements (eq 3.9-3.12 for the clamped strip, eq 4.1-4.3
//! for the fin on a free head).
//!
//! A point at `x` on element i, in the element's local frame, sits at
//! `l_i(x) = (x + q_i^T N_s(x) q_i, N(x) q_i)` (eq 3.6-3.9). Its global position is
//! `r = p_{i-1} + T(Theta_i) l_i(x)`, where `p_{i-1}` is the element's first node and
//! `Theta_i` the frame angle: the clamp angle plus the accumulated node-2 slopes of the
//! elements before it (eq 3.10, 4.2). On the vehicle the clamp sits a distance `r_o`
//! behind the head's centre of mass and the fin points backwards, `Theta_1 = Phi_1 + pi`.
//!
//! Differentiating, `r' = J(q) q'` with the Jacobian `J` (the seed's `P_i`, eq 3.11/4.3) and
//! `r'' = J q'' + a_c` with the velocity-product acceleration
//! `a_c = a_c(p_{i-1}) - omega_i^2 T l_i + 2 omega_i perp(T l_i') + T (2 q_i'^T N_s q_i', 0)`,
//! where `omega_i = Theta_i'`. The seed's eq 4.3 prints `r_o cos`, `r_o sin` for the head
//! rotation term; the derivative of the clamp position `-r_o (cos Phi, sin Phi)` is
//! `r_o (sin Phi, -cos Phi) Phi'` (docs/model.md, "eq 4.3"). Computing `a_c` exactly is what
//! lets the equations of motion keep the velocity-product terms that eq 4.9 drops.

use super::shape::{axial_matrix, axial_matrix_rate, HermiteElement};
use crate::math::{gauss_legendre_unit, perp, rotation, Mat2, Vec2};

// The second-order kinematics of the analytic Jacobian walk the same private shape data,
// so they are a child module.
#[path = "rates.rs"]
mod rates;

pub use rates::{LocalRates, PointRates, RatesFrame, RatesVisitor};

/// How the fin's root is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layout {
    /// Clamped at the origin, pointing along +x (the bench strip of ch 3). Coordinates
    /// `[v_12, phi_12, ..., v_n2, phi_n2]`.
    Clamped,
    /// Clamped at the rear of a free head, `fin_offset_m` behind its centre of mass.
    /// Coordinates `[x_m, y_m, Phi_1, v_12, phi_12, ..., v_n2, phi_n2]` (eq 4.9).
    Vehicle {
        /// Distance `r_o` from the head's centre of mass to the clamp, m.
        fin_offset_m: f64,
    },
}

impl Layout {
    /// Number of head coordinates before the beam's (3 on a vehicle, 0 when clamped).
    pub fn head_dofs(&self) -> usize {
        match self {
            Layout::Clamped => 0,
            Layout::Vehicle { .. } => 3,
        }
    }
}

/// Everything known about one quadrature point of the fin at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointKinematics {
    /// Element index (0-based).
    pub element: usize,
    /// Quadrature weight times element length: the `dx` this point stands for, m.
    pub weight_m: f64,
    /// Distance of the point from the fin's root along the undeformed strip, m.
    pub arc_m: f64,
    /// Global position, m.
    pub position: Vec2,
    /// Global velocity, m/s.
    pub velocity: Vec2,
    /// Unit tangent of the deformed axis.
    pub tangent: Vec2,
    /// Velocity-product acceleration `a_c` (the part of `r''` not multiplied by `q''`), m/s^2.
    pub convective_accel: Vec2,
}

/// A quadrature point with its Jacobian in compact form. With `i` the point's element,
/// `p_(i-1)` its first node and [`ChainFrame`] the chain at that node, the Jacobian column
/// of coordinate `k` is
///
/// - `node_jac[k] + perp(lever)` for the columns that turn the element's frame
///   (`angle_cols`: the heading and the node-2 slopes of the elements before),
/// - `node_jac[k]` for the other columns before the element's own,
/// - `d_v` and `d_phi` for the element's own `v_i2` and `phi_i2`,
/// - zero for the columns of the elements after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPoint {
    /// Position, velocity, tangent and velocity-product acceleration of the point.
    pub kin: PointKinematics,
    /// The point relative to the element's first node, `r - p_(i-1)`, m.
    pub lever: Vec2,
    /// `d r / d v_i2`.
    pub d_v: Vec2,
    /// `d r / d phi_i2`.
    pub d_phi: Vec2,
    /// `n . d t / d v_i2` and `n . d t / d phi_i2`: the turn of the unit tangent with the
    /// element's own coordinates (it turns by `1` per radian of every angle column), so
    /// the gradient of the tangent's angle is `1` on the angle columns and these two on
    /// the element's own (the added mass's velocity-product term needs it).
    pub turn_v: f64,
    pub turn_phi: f64,
    /// The tangent angle's rate `theta' = omega_i + turn_v v_i2' + turn_phi phi_i2'`, rad/s.
    pub turn_rate: f64,
}

/// The chain at the first node of an element, shared by the element's points.
#[derive(Debug, Clone, Copy)]
pub struct ChainFrame<'a> {
    /// Element index (0-based).
    pub element: usize,
    /// `d p_(i-1) / d q_k` for the coordinates before the element's own (its length is the
    /// index of `v_i2`).
    pub node_jac: &'a [Vec2],
    /// The coordinates whose rate turns the element's frame.
    pub angle_cols: &'a [usize],
    /// The frame's angular rate `Theta_i'`, rad/s.
    pub omega: f64,
}

/// Receives the points of [`BeamKinematics::visit_chain`], element after element.
pub trait ChainVisitor {
    /// One quadrature point of the element `frame.element`.
    fn point(&mut self, point: &ChainPoint, frame: &ChainFrame);
    /// After the last point of an element.
    fn element_end(&mut self, _frame: &ChainFrame) {}
    /// Node `k` (0 = root) sits at `position`.
    fn node(&mut self, _k: usize, _position: Vec2) {}
}

/// Per-point shape data, precomputed once.
#[derive(Debug, Clone, Copy)]
struct PointShape {
    x_m: f64,
    weight_m: f64,
    n: (f64, f64),
    dn: (f64, f64),
    ns: Mat2,
    ns_rate: Mat2,
}

/// `n . d t / d v_i2` and `n . d t / d phi_i2` at a point whose local (unnormalized)
/// tangent is `slope = (1 + q_i^T N_s' q_i, N' q_i)`: the rotation is the same for `t` and
/// `n`, so `n . dt/dq = perp(slope) . dslope/dq / |slope|^2`.
#[inline]
fn tangent_turn(slope: Vec2, ps: &PointShape, qi: nalgebra::Vector2<f64>) -> (f64, f64) {
    let nsr = ps.ns_rate * qi;
    let inv2 = 1.0 / slope.norm_squared();
    let ps_ = perp(slope);
    (
        ps_.dot(&Vec2::new(2.0 * nsr.x, ps.dn.0)) * inv2,
        ps_.dot(&Vec2::new(2.0 * nsr.y, ps.dn.1)) * inv2,
    )
}

/// Scratch space for [`BeamKinematics::for_each_point`]: the Jacobian columns of the
/// current element's first node and of the current point.
#[derive(Debug, Clone)]
pub struct KinematicsScratch {
    node_jac: Vec<Vec2>,
    point_jac: Vec<Vec2>,
    angle_cols: Vec<usize>,
    /// Directional derivatives of `node_jac` for [`BeamKinematics::visit_chain_rates`].
    node_rate: Vec<Vec2>,
    node_rate_a: Vec<Vec2>,
    node_accel: Vec<Vec2>,
}

/// The fin's discretization and the precomputed shape data at its quadrature points.
#[derive(Debug, Clone)]
pub struct BeamKinematics {
    layout: Layout,
    elements: Vec<HermiteElement>,
    points: Vec<Vec<PointShape>>,
    end_ns: Vec<Mat2>,
}

impl BeamKinematics {
    /// `n` equal elements over `length_m`, `gauss_points` quadrature points per element.
    pub fn uniform(layout: Layout, length_m: f64, n: usize, gauss_points: usize) -> Self {
        let lengths = vec![length_m / n as f64; n];
        Self::new(layout, &lengths, gauss_points)
    }

    /// Elements of the given lengths.
    pub fn new(layout: Layout, lengths_m: &[f64], gauss_points: usize) -> Self {
        let (gx, gw) = gauss_legendre_unit(gauss_points);
        let elements: Vec<HermiteElement> = lengths_m
            .iter()
            .map(|&l| HermiteElement { length_m: l })
            .collect();
        let points = elements
            .iter()
            .map(|e| {
                gx.iter()
                    .zip(&gw)
                    .map(|(xi, wi)| {
                        let x = xi * e.length_m;
                        PointShape {
                            x_m: x,
                            weight_m: wi * e.length_m,
                            n: e.n(x),
                            dn: e.dn(x),
                            ns: axial_matrix(e, x),
                            ns_rate: axial_matrix_rate(e, x),
                        }
                    })
                    .collect()
            })
            .collect();
        let end_ns = elements
            .iter()
            .map(|e| axial_matrix(e, e.length_m))
            .collect();
        Self {
            layout,
            elements,
            points,
            end_ns,
        }
    }

    /// The layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Element lengths, m.
    pub fn element_length(&self, i: usize) -> f64 {
        self.elements[i].length_m
    }

    /// Number of generalized coordinates: `2n` clamped, `2n + 3` on a vehicle.
    pub fn dofs(&self) -> usize {
        self.layout.head_dofs() + 2 * self.elements.len()
    }

    /// Index of `v_i2` in the coordinate vector (`phi_i2` follows it).
    #[inline]
    pub fn beam_index(&self, element: usize) -> usize {
        self.layout.head_dofs() + 2 * element
    }

    /// A scratch buffer sized for this beam.
    pub fn scratch(&self) -> KinematicsScratch {
        let n = self.dofs();
        KinematicsScratch {
            node_jac: vec![Vec2::zeros(); n],
            point_jac: vec![Vec2::zeros(); n],
            angle_cols: Vec::with_capacity(self.elements.len() + 1),
            node_rate: vec![Vec2::zeros(); n],
            node_rate_a: vec![Vec2::zeros(); n],
            node_accel: vec![Vec2::zeros(); n],
        }
    }

    /// Visits every quadrature point with its kinematics and Jacobian columns
    /// (`jac[k] = d r / d q_k`). With `nodes`, also reports node positions (root first).
    pub fn for_each_point(
        &self,
        q: &[f64],
        qd: &[f64],
        scratch: &mut KinematicsScratch,
        visit: impl FnMut(&PointKinematics, &[Vec2]),
        nodes: Option<&mut dyn FnMut(usize, Vec2)>,
    ) {
        /// Expands the compact Jacobian of each point into full columns.
        struct Expand<'a, 'b, F: FnMut(&PointKinematics, &[Vec2])> {
            point_jac: &'a mut [Vec2],
            visit: F,
            nodes: Option<&'a mut (dyn FnMut(usize, Vec2) + 'b)>,
        }
        impl<F: FnMut(&PointKinematics, &[Vec2])> ChainVisitor for Expand<'_, '_, F> {
            fn point(&mut self, p: &ChainPoint, chain: &ChainFrame) {
                let prev = chain.node_jac.len();
                self.point_jac[..prev].copy_from_slice(chain.node_jac);
                let prl = perp(p.lever);
                for &c in chain.angle_cols {
                    self.point_jac[c] += prl;
                }
                self.point_jac[prev] = p.d_v;
                self.point_jac[prev + 1] = p.d_phi;
                self.point_jac[prev + 2..].fill(Vec2::zeros());
                (self.visit)(&p.kin, self.point_jac);
            }
            fn node(&mut self, k: usize, position: Vec2) {
                if let Some(f) = self.nodes.as_deref_mut() {
                    f(k, position);
                }
            }
        }
        let KinematicsScratch {
            node_jac,
            point_jac,
            angle_cols,
            ..
        } = scratch;
        let mut expand = Expand {
            point_jac,
            visit,
            nodes,
        };
        self.walk(q, qd, node_jac, angle_cols, &mut expand);
    }

    /// Visits every quadrature point with its kinematics and its Jacobian in the compact
    /// form of [`ChainPoint`] and [`ChainFrame`]: `O(1)` work per point instead of one
    /// column per coordinate, which lets the assembly of eq 4.9 sum per element.
    pub fn visit_chain(
        &self,
        q: &[f64],
        qd: &[f64],
        scratch: &mut KinematicsScratch,
        visitor: &mut impl ChainVisitor,
    ) {
        let KinematicsScratch {
            node_jac,
            angle_cols,
            ..
        } = scratch;
        self.walk(q, qd, node_jac, angle_cols, visitor);
    }

    /// The recursion along the chain shared by [`BeamKinematics::for_each_point`] and
    /// [`BeamKinematics::visit_chain`].
    fn walk(
        &self,
        q: &[f64],
        qd: &[f64],
        node_jac: &mut [Vec2],
        angle_cols: &mut Vec<usize>,
        visitor: &mut impl ChainVisitor,
    ) {
        let h = self.layout.head_dofs();
        node_jac.iter_mut().for_each(|c| *c = Vec2::zeros());
        angle_cols.clear();
        // Root node: position, velocity, velocity-product acceleration, frame angle and rate.
        let (mut p, mut pd, mut pa, mut theta, mut omega) = match self.layout {
            Layout::Clamped => (Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), 0.0, 0.0),
            Layout::Vehicle { fin_offset_m } => {
                let pm = Vec2::new(q[0], q[1]);
                let phi = q[2];
                let phid = qd[2];
                let d = -fin_offset_m * Vec2::new(phi.cos(), phi.sin());
                node_jac[0] = Vec2::new(1.0, 0.0);
                node_jac[1] = Vec2::new(0.0, 1.0);
                node_jac[2] = perp(d);
                angle_cols.push(2);
                (
                    pm + d,
                    Vec2::new(qd[0], qd[1]) + phid * perp(d),
                    -phid * phid * d,
                    phi + std::f64::consts::PI,
                    phid,
                )
            }
        };
        visitor.node(0, p);
        let mut arc0 = 0.0;
        for (i, elem) in self.elements.iter().enumerate() {
            let cv = h + 2 * i;
            let cp = cv + 1;
            let qi = nalgebra::Vector2::new(q[cv], q[cp]);
            let qdi = nalgebra::Vector2::new(qd[cv], qd[cp]);
            let rot = rotation(theta);
            // Local kinematics at x, with its shape data.
            let local = |x: f64, n: (f64, f64), ns: &Mat2| {
                let nsq = ns * qi;
                let l = Vec2::new(x + qi.dot(&nsq), n.0 * qi.x + n.1 * qi.y);
                let ld = Vec2::new(2.0 * nsq.dot(&qdi), n.0 * qdi.x + n.1 * qdi.y);
                let ldd = Vec2::new(2.0 * qdi.dot(&(ns * qdi)), 0.0);
                let dl_dv = Vec2::new(2.0 * nsq.x, n.0);
                let dl_dphi = Vec2::new(2.0 * nsq.y, n.1);
                (l, ld, ldd, dl_dv, dl_dphi)
            };
            let frame = ChainFrame {
                element: i,
                node_jac: &node_jac[..cv],
                angle_cols,
                omega,
            };
            for ps in &self.points[i] {
                let (l, ld, ldd, dl_dv, dl_dphi) = local(ps.x_m, ps.n, &ps.ns);
                let rl = rot * l;
                let rld = rot * ld;
                let prl = perp(rl);
                let slope = Vec2::new(
                    1.0 + qi.dot(&(ps.ns_rate * qi)),
                    ps.dn.0 * qi.x + ps.dn.1 * qi.y,
                );
                let (turn_v, turn_phi) = tangent_turn(slope, ps, qi);
                let point = ChainPoint {
                    kin: PointKinematics {
                        element: i,
                        weight_m: ps.weight_m,
                        arc_m: arc0 + ps.x_m,
                        position: p + rl,
                        velocity: pd + omega * prl + rld,
                        tangent: (rot * slope).normalize(),
                        convective_accel: pa - omega * omega * rl
                            + 2.0 * omega * perp(rld)
                            + rot * ldd,
                    },
                    lever: rl,
                    d_v: rot * dl_dv,
                    d_phi: rot * dl_dphi,
                    turn_v,
                    turn_phi,
                    turn_rate: omega + turn_v * qdi.x + turn_phi * qdi.y,
                };
                visitor.point(&point, &frame);
            }
            visitor.element_end(&frame);
            // Advance to node i+1 (x = L_i, N = (1, 0)).
            let (l, ld, ldd, dl_dv, dl_dphi) = local(elem.length_m, (1.0, 0.0), &self.end_ns[i]);
            let rl = rot * l;
            let rld = rot * ld;
            let prl = perp(rl);
            for &c in angle_cols.iter() {
                node_jac[c] += prl;
            }
            node_jac[cv] += rot * dl_dv;
            node_jac[cp] += rot * dl_dphi;
            pa += -omega * omega * rl + 2.0 * omega * perp(rld) + rot * ldd;
            pd += omega * prl + rld;
            p += rl;
            theta += qi.y;
            omega += qdi.y;
            angle_cols.push(cp);
            arc0 += elem.length_m;
            visitor.node(i + 1, p);
        }
    }

    /// Node positions (root first, tip last) for coordinates `q`.
    pub fn node_positions(&self, q: &[f64], scratch: &mut KinematicsScratch) -> Vec<Vec2> {
        let zeros = vec![0.0; q.len()];
        let mut out = vec![Vec2::zeros(); self.elements.len() + 1];
        self.for_each_point(
            q,
            &zeros,
            scratch,
            |_, _| {},
            Some(&mut |k: usize, p: Vec2| out[k] = p),
        );
        out
    }

    /// Global slope angle of the deformed axis at the tip (frame angle plus local slope), rad.
    pub fn tip_angle(&self, q: &[f64]) -> f64 {
        let mut theta = match self.layout {
            Layout::Clamped => 0.0,
            Layout::Vehicle { .. } => q[2] + std::f64::consts::PI,
        };
        for i in 0..self.elements.len() {
            theta += q[self.beam_index(i) + 1];
        }
        theta
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_state(n_dofs: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        // A small deterministic pseudo-random configuration.
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let q: Vec<f64> = (0..n_dofs).map(|_| 0.02 * next()).collect();
        let qd: Vec<f64> = (0..n_dofs).map(|_| 0.5 * next()).collect();
        (q, qd)
    }

    fn all_points(k: &BeamKinematics, q: &[f64], qd: &[f64]) -> Vec<(PointKinematics, Vec<Vec2>)> {
        let mut s = k.scratch();
        let mut out = Vec::new();
        k.for_each_point(q, qd, &mut s, |p, j| out.push((*p, j.to_vec())), None);
        out
    }

    /// The Jacobian, the velocity and the velocity-product acceleration must be the exact
    /// derivatives of the position: checked by central differences along a trajectory.
    #[test]
    fn jacobian_velocity_and_convective_acceleration_are_exact_derivatives() {
        for layout in [
            Layout::Clamped,
            Layout::Vehicle {
                fin_offset_m: 0.035,
            },
        ] {
            let k = BeamKinematics::uniform(layout, 0.043, 3, 3);
            let (mut q, qd) = sample_state(k.dofs(), 7);
            if let Layout::Vehicle { .. } = layout {
                q[2] = 0.4;
                // Larger local slopes exercise the large-rotation terms.
                q[4] = 0.6;
                q[6] = -0.5;
            }
            let base = all_points(&k, &q, &qd);
            let h = 1e-6;
            for c in 0..k.dofs() {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[c] += h;
                qm[c] -= h;
                let pp = all_points(&k, &qp, &qd);
                let pm = all_points(&k, &qm, &qd);
                for (idx, (b, jac)) in base.iter().enumerate() {
                    let fd = (pp[idx].0.position - pm[idx].0.position) / (2.0 * h);
                    assert!(
                        (fd - jac[c]).norm() < 1e-7,
                        "layout {layout:?} col {c} point {idx}: {fd} vs {}",
                        jac[c]
                    );
                    let _ = b;
                }
            }
            // Velocity = J qd.
            for (p, jac) in &base {
                let v: Vec2 = jac.iter().zip(&qd).map(|(j, d)| j * *d).sum();
                assert!((v - p.velocity).norm() < 1e-12);
            }
            // Second derivative along q(t) = q + qd t (so qdd = 0): r''(0) = a_c.
            let dt = 1e-4;
            let qt = |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + b * t).collect() };
            let p0 = all_points(&k, &qt(0.0), &qd);
            let pp = all_points(&k, &qt(dt), &qd);
            let pm = all_points(&k, &qt(-dt), &qd);
            for idx in 0..p0.len() {
                let acc = (pp[idx].0.position - 2.0 * p0[idx].0.position + pm[idx].0.position)
                    / (dt * dt);
                let ac = p0[idx].0.convective_accel;
                assert!(
                    (acc - ac).norm() < 1e-5 * (1.0 + ac.norm()),
                    "point {idx}: {acc} vs {ac}"
                );
            }
        }
    }

    #[test]
    fn straight_fin_lies_behind_the_head() {
        let k = BeamKinematics::uniform(
            Layout::Vehicle {
                fin_offset_m: 0.035,
            },
            0.043,
            2,
            4,
        );
        let mut s = k.scratch();
        let q = vec![0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0];
        let nodes = k.node_positions(&q, &mut s);
        assert!((nodes[0] - Vec2::new(0.1 - 0.035, 0.2)).norm() < 1e-15);
        assert!((nodes[2] - Vec2::new(0.1 - 0.035 - 0.043, 0.2)).norm() < 1e-15);
    }

    #[test]
    fn arc_length_is_preserved_to_second_order() {
        // A pure-moment arc: every element bent by the same curvature keeps the fin's length
        // up to the small-slope approximation of eq 3.5.
        let k = BeamKinematics::uniform(Layout::Clamped, 0.045, 4, 4);
        let mut s = k.scratch();
        let kappa = 2.0; // 1/m
        let le = 0.045 / 4.0;
        let mut q = vec![0.0; 8];
        for i in 0..4 {
            q[2 * i] = kappa * le * le / 2.0;
            q[2 * i + 1] = kappa * le;
        }
        let nodes = k.node_positions(&q, &mut s);
        // The exact arc's chord from the root to the tip.
        let theta = kappa * 0.045;
        let chord = 2.0 / kappa * (theta / 2.0).sin();
        let tip = nodes[4];
        assert!(
            (tip.norm() - chord).abs() < 2e-5,
            "{} vs {chord}",
            tip.norm()
        );
        assert!((tip.y.atan2(tip.x) - theta / 2.0).abs() < 1e-3);
    }
}
