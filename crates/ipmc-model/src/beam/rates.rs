//! Second-order kinematics of the fin for the analytic Jacobian of the equations of motion
//! (eq 3.9-3.12, 4.1-4.3 differentiated once more): the derivatives of each point's
//! compact Jacobian along the rates, along the accelerations and twice along the rates,
//! with the same chain recursion as [`super::BeamKinematics::visit_chain`].

use super::PointKinematics;
use super::{tangent_turn, BeamKinematics, ChainFrame, ChainPoint, KinematicsScratch, Layout};
use crate::math::{perp, rotation, Mat2, Vec2};

/// The lever and the element's own Jacobian columns at one abscissa, with their
/// derivatives along the rates `qd`, along a second direction `qa`, and twice along `qd`
/// (see [`BeamKinematics::visit_chain_rates`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalRates {
    /// `d = r - p_(i-1)`, m.
    pub lever: Vec2,
    /// `u = d r / d v_i2`.
    pub d_v: Vec2,
    /// `g = d r / d phi_i2`.
    pub d_phi: Vec2,
    /// `D_qd d`: the velocity relative to the first node, m/s.
    pub lever_rate: Vec2,
    /// `D_qa d`.
    pub lever_rate_a: Vec2,
    /// `D_qd D_qd d`: the velocity-product acceleration relative to the first node.
    pub lever_accel: Vec2,
    /// `D_qd u`, `D_qd g`.
    pub d_v_rate: Vec2,
    pub d_phi_rate: Vec2,
    /// `D_qa u`, `D_qa g`.
    pub d_v_rate_a: Vec2,
    pub d_phi_rate_a: Vec2,
    /// `D_qd D_qd u`, `D_qd D_qd g`.
    pub d_v_accel: Vec2,
    pub d_phi_accel: Vec2,
}

/// A quadrature point for [`BeamKinematics::visit_chain_rates`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointRates {
    /// The point's kinematics and compact Jacobian (`arc_m` is not filled).
    pub base: ChainPoint,
    /// `J qa`, the acceleration of the point without its velocity-product part when
    /// `qa` is the vector of accelerations.
    pub accel_linear: Vec2,
    /// `N_s(x)` of the point (its Hessian's own block is `2 N_s[c][d]` along the frame's
    /// x axis).
    pub ns: Mat2,
    /// Derivatives of the lever and of the own columns.
    pub rates: LocalRates,
}

/// The chain at the first node of an element for [`BeamKinematics::visit_chain_rates`].
#[derive(Debug, Clone, Copy)]
pub struct RatesFrame<'a> {
    /// Node Jacobian and angle columns.
    pub base: ChainFrame<'a>,
    /// `D_qd`, `D_qa` and `D_qd D_qd` of the node Jacobian columns.
    pub node_rate: &'a [Vec2],
    pub node_rate_a: &'a [Vec2],
    pub node_accel: &'a [Vec2],
    /// The frame angle's derivative along `qa`.
    pub omega_a: f64,
    /// The frame's x axis `T e_x`.
    pub axis: Vec2,
}

/// Receives the points of [`BeamKinematics::visit_chain_rates`].
pub trait RatesVisitor {
    /// One quadrature point of the element `frame.base.element`.
    fn point(&mut self, point: &PointRates, frame: &RatesFrame);
    /// After the last point of an element: its end node's lever and columns (`end`) and
    /// `N_s(L_i)` (`end_ns`).
    fn element_end(&mut self, frame: &RatesFrame, end: &LocalRates, end_ns: &Mat2);
}

impl BeamKinematics {
    /// Visits every quadrature point with the second-order kinematics that the analytic
    /// Jacobian of the equations of motion needs: besides [`ChainPoint`], the derivatives
    /// of the compact Jacobian along the rates `qd` (its time derivative `J'`, so that
    /// `d r'/d q = J'` and `d a_c/d q' = 2 J'`), along a second direction `qa` (the
    /// accelerations: `d (J qa)/d q`) and twice along `qd` (`d a_c / d q`), and the turn
    /// of the tangent. The structure is that of [`ChainPoint`]: for a column `k` before
    /// the element's own, each derivative is the node part in [`RatesFrame`] plus
    /// `perp(...)` of the matching lever derivative on the angle columns.
    pub fn visit_chain_rates(
        &self,
        q: &[f64],
        qd: &[f64],
        qa: &[f64],
        scratch: &mut KinematicsScratch,
        visitor: &mut impl RatesVisitor,
    ) {
        let h = self.layout.head_dofs();
        let KinematicsScratch {
            node_jac,
            angle_cols,
            node_rate,
            node_rate_a,
            node_accel,
            ..
        } = scratch;
        for buf in [
            &mut *node_jac,
            &mut *node_rate,
            &mut *node_rate_a,
            &mut *node_accel,
        ] {
            buf.iter_mut().for_each(|c| *c = Vec2::zeros());
        }
        angle_cols.clear();
        // Root node: position, velocity, J qa, velocity-product acceleration, frame angle
        // and its rates along qd and qa.
        let (mut p, mut pd, mut pq, mut pa, mut theta, mut omega, mut omega_a) = match self.layout {
            Layout::Clamped => (
                Vec2::zeros(),
                Vec2::zeros(),
                Vec2::zeros(),
                Vec2::zeros(),
                0.0,
                0.0,
                0.0,
            ),
            Layout::Vehicle { fin_offset_m } => {
                let pm = Vec2::new(q[0], q[1]);
                let phi = q[2];
                let (phid, phia) = (qd[2], qa[2]);
                let d = -fin_offset_m * Vec2::new(phi.cos(), phi.sin());
                node_jac[0] = Vec2::new(1.0, 0.0);
                node_jac[1] = Vec2::new(0.0, 1.0);
                node_jac[2] = perp(d);
                // Derivatives of perp(d(Phi)) along qd, qa, and twice along qd.
                node_rate[2] = -phid * d;
                node_rate_a[2] = -phia * d;
                node_accel[2] = -phid * phid * perp(d);
                angle_cols.push(2);
                (
                    pm + d,
                    Vec2::new(qd[0], qd[1]) + phid * perp(d),
                    Vec2::new(qa[0], qa[1]) + phia * perp(d),
                    -phid * phid * d,
                    phi + std::f64::consts::PI,
                    phid,
                    phia,
                )
            }
        };
        for (i, elem) in self.elements.iter().enumerate() {
            let cv = h + 2 * i;
            let cp = cv + 1;
            let qi = nalgebra::Vector2::new(q[cv], q[cp]);
            let qdi = nalgebra::Vector2::new(qd[cv], qd[cp]);
            let qai = nalgebra::Vector2::new(qa[cv], qa[cp]);
            let rot = rotation(theta);
            let axis = Vec2::new(rot[(0, 0)], rot[(1, 0)]);
            // Everything at local abscissa x with shape data (n, ns).
            let local = |x: f64, n: (f64, f64), ns: &Mat2| {
                let nsq = ns * qi;
                let nsd = ns * qdi;
                let nsa = ns * qai;
                let l = Vec2::new(x + qi.dot(&nsq), n.0 * qi.x + n.1 * qi.y);
                let rl = rot * l;
                let u = rot * Vec2::new(2.0 * nsq.x, n.0);
                let g = rot * Vec2::new(2.0 * nsq.y, n.1);
                let rld = u * qdi.x + g * qdi.y;
                let rla = u * qai.x + g * qai.y;
                let ldd = 2.0 * qdi.dot(&nsd) * axis;
                let pax = perp(axis);
                LocalRates {
                    lever: rl,
                    d_v: u,
                    d_phi: g,
                    lever_rate: omega * perp(rl) + rld,
                    lever_rate_a: omega_a * perp(rl) + rla,
                    lever_accel: -omega * omega * rl + 2.0 * omega * perp(rld) + ldd,
                    d_v_rate: omega * perp(u) + 2.0 * nsd.x * axis,
                    d_phi_rate: omega * perp(g) + 2.0 * nsd.y * axis,
                    d_v_rate_a: omega_a * perp(u) + 2.0 * nsa.x * axis,
                    d_phi_rate_a: omega_a * perp(g) + 2.0 * nsa.y * axis,
                    d_v_accel: -omega * omega * u + 4.0 * omega * nsd.x * pax,
                    d_phi_accel: -omega * omega * g + 4.0 * omega * nsd.y * pax,
                }
            };
            let frame = RatesFrame {
                base: ChainFrame {
                    element: i,
                    node_jac: &node_jac[..cv],
                    angle_cols,
                    omega,
                },
                node_rate: &node_rate[..cv],
                node_rate_a: &node_rate_a[..cv],
                node_accel: &node_accel[..cv],
                omega_a,
                axis,
            };
            for ps in &self.points[i] {
                let lr = local(ps.x_m, ps.n, &ps.ns);
                let slope = Vec2::new(
                    1.0 + qi.dot(&(ps.ns_rate * qi)),
                    ps.dn.0 * qi.x + ps.dn.1 * qi.y,
                );
                let tangent = (rot * slope).normalize();
                let (turn_v, turn_phi) = tangent_turn(slope, ps, qi);
                let point = PointRates {
                    base: ChainPoint {
                        kin: PointKinematics {
                            element: i,
                            weight_m: ps.weight_m,
                            arc_m: 0.0,
                            position: p + lr.lever,
                            velocity: pd + lr.lever_rate,
                            tangent,
                            convective_accel: pa + lr.lever_accel,
                        },
                        lever: lr.lever,
                        d_v: lr.d_v,
                        d_phi: lr.d_phi,
                        turn_v,
                        turn_phi,
                        turn_rate: omega + turn_v * qdi.x + turn_phi * qdi.y,
                    },
                    accel_linear: pq + lr.lever_rate_a,
                    ns: ps.ns,
                    rates: lr,
                };
                visitor.point(&point, &frame);
            }
            let end = local(elem.length_m, (1.0, 0.0), &self.end_ns[i]);
            visitor.element_end(&frame, &end, &self.end_ns[i]);
            // Advance to node i+1.
            for &c in angle_cols.iter() {
                node_jac[c] += perp(end.lever);
                node_rate[c] += perp(end.lever_rate);
                node_rate_a[c] += perp(end.lever_rate_a);
                node_accel[c] += perp(end.lever_accel);
            }
            node_jac[cv] = end.d_v;
            node_jac[cp] = end.d_phi;
            node_rate[cv] = end.d_v_rate;
            node_rate[cp] = end.d_phi_rate;
            node_rate_a[cv] = end.d_v_rate_a;
            node_rate_a[cp] = end.d_phi_rate_a;
            node_accel[cv] = end.d_v_accel;
            node_accel[cp] = end.d_phi_accel;
            pa += end.lever_accel;
            pd += end.lever_rate;
            pq += end.lever_rate_a;
            p += end.lever;
            theta += qi.y;
            omega += qdi.y;
            omega_a += qai.y;
            angle_cols.push(cp);
        }
    }
}
