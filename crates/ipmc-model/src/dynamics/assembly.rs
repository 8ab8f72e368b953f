//! The fin's share of the mass matrix and the generalized force (eq 3.13, 4.4-4.6,
//! 4.12-4.13), summed element by element: the resistive fin forces of eq 4.10-4.11 and the
//! effects' fin-point terms mapped by virtual work, the velocity-product force `-rho a_c`
//! of the Lagrange equations, and the added mass's normal inertia with its own
//! velocity-product terms (docs/model.md, "Added mass").

use std::sync::Arc;

use super::Water;
use crate::beam::{ChainFrame, ChainPoint, ChainVisitor};
use crate::effects::{Effect, FinPointTerms};
use crate::hydro::resistive_force;
use crate::math::{perp, Mat2, Vec2};

/// Sums over the quadrature points of one element that the compact assembly needs. With
/// the point's inertia weight `G = rho I + m_a n n^T` (the added mass of an effect acts
/// along the normal `n` only), lever `d`, own columns `u = dr/dv_i2`, `g = dr/dphi_i2`
/// and force per length `f`, every sum is `sum_p w_p (...)`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ElementSums {
    /// `G` (symmetric).
    g0: Mat2,
    /// `G perp(d)`.
    g1: Vec2,
    /// `perp(d)^T G perp(d)`.
    g2: f64,
    /// `G u`, `G g`.
    gu: Vec2,
    gg: Vec2,
    /// `perp(d)^T G u`, `perp(d)^T G g`.
    eu: f64,
    eg: f64,
    /// `u^T G u`, `u^T G g`, `g^T G g`.
    uu: f64,
    ug: f64,
    gg2: f64,
    /// `f`, `perp(d) . f`, `u . f`, `g . f`; the last three also carry the added mass's
    /// force along the gradient of the tangent's angle (times 1, `turn_v`, `turn_phi`).
    f0: Vec2,
    f1: f64,
    fu: f64,
    fg: f64,
}

/// The visitor of [`super::VehicleModel::assemble`]: accumulates [`ElementSums`] over an
/// element's points and adds the element's blocks of `M` (upper triangle) and of the
/// generalized force when the element ends.
pub(super) struct FinAssembly<'a> {
    pub(super) t_s: f64,
    pub(super) rho: f64,
    pub(super) width: f64,
    pub(super) with_forces: bool,
    pub(super) velocity_terms: bool,
    pub(super) fin_point_effects: bool,
    pub(super) water: Option<&'a Water>,
    pub(super) effects: &'a [Arc<dyn Effect>],
    pub(super) nd: usize,
    pub(super) mass: &'a mut [f64],
    pub(super) force: &'a mut [f64],
    pub(super) cols: &'a mut [ColumnTerms],
    pub(super) sums: ElementSums,
}

impl ChainVisitor for FinAssembly<'_> {
    #[inline]
    fn point(&mut self, cp: &ChainPoint, _frame: &ChainFrame) {
        let p = &cp.kin;
        let w = p.weight_m;
        let mut terms = FinPointTerms::default();
        if self.fin_point_effects {
            for e in self.effects {
                e.fin_point(self.t_s, p, &mut terms);
            }
        }
        let normal = perp(p.tangent);
        let ma = terms.normal_added_mass_kg_m;
        let pd = perp(cp.lever);
        let (u, g) = (cp.d_v, cp.d_phi);
        let s = &mut self.sums;
        // G x = rho x + m_a (n . x) n.
        let gmul = |x: Vec2| -> Vec2 {
            if ma != 0.0 {
                self.rho * x + ma * normal.dot(&x) * normal
            } else {
                self.rho * x
            }
        };
        let gpd = gmul(pd);
        let gu = gmul(u);
        let gg = gmul(g);
        let mut g0 = Mat2::new(self.rho, 0.0, 0.0, self.rho);
        if ma != 0.0 {
            g0 += ma * normal * normal.transpose();
        }
        s.g0 += w * g0;
        s.g1 += w * gpd;
        s.g2 += w * pd.dot(&gpd);
        s.gu += w * gu;
        s.gg += w * gg;
        s.eu += w * pd.dot(&gu);
        s.eg += w * pd.dot(&gg);
        s.uu += w * u.dot(&gu);
        s.ug += w * u.dot(&gg);
        s.gg2 += w * g.dot(&gg);
        if !self.with_forces {
            return;
        }
        let mut f = terms.force_n_per_m;
        if let Some(wt) = self.water {
            f += resistive_force(
                &wt.coefficients,
                wt.params.water_density_kg_m3,
                self.width,
                p.velocity,
                p.tangent,
            );
        }
        // The part of the velocity-product force along the gradient of the tangent's
        // angle (not of the form `J^T f`), N.
        let mut turn_force = 0.0;
        if self.velocity_terms {
            f -= self.rho * p.convective_accel;
            if ma != 0.0 {
                // The Lagrange terms of `T_a = 1/2 m_a (n . r')^2` besides `M q''`, with
                // `n' = -theta' t` and `dn/dq = -t (grad theta)^T`:
                // `m_a [(n . a_c - theta' (t . r')) J^T n - w theta' J^T t
                //  + w (t . r') grad theta]`, `w = n . r'` (docs/model.md, "Added mass").
                let wn = normal.dot(&p.velocity);
                let st = p.tangent.dot(&p.velocity);
                let th = cp.turn_rate;
                f -= ma
                    * ((normal.dot(&p.convective_accel) - th * st) * normal
                        - (wn * th) * p.tangent);
                turn_force = -ma * wn * st;
            }
        }
        s.f0 += w * f;
        s.f1 += w * (pd.dot(&f) + turn_force);
        s.fu += w * (u.dot(&f) + turn_force * cp.turn_v);
        s.fg += w * (g.dot(&f) + turn_force * cp.turn_phi);
    }

    fn element_end(&mut self, frame: &ChainFrame) {
        let s = std::mem::take(&mut self.sums);
        let nd = self.nd;
        let prev = frame.node_jac.len();
        let (cv, cp) = (prev, prev + 1);
        // Column a of the earlier coordinates is e_a = (J_node[a], s_a) with the angle
        // flag s_a; its entries are e_a^T Q e_b with the symmetric
        // Q = [[G, G perp(d)], [(G perp(d))^T, perp(d)^T G perp(d)]] summed over the
        // points. Q e_b is computed once per column.
        let cols = &mut self.cols[..prev];
        for (c, ja) in cols.iter_mut().zip(frame.node_jac) {
            *c = ColumnTerms {
                e: [ja.x, ja.y, 0.0],
                qe: [0.0; 3],
            };
        }
        for &a in frame.angle_cols {
            cols[a].e[2] = 1.0;
        }
        for c in cols.iter_mut() {
            let [x, y, sa] = c.e;
            c.qe = [
                s.g0[(0, 0)] * x + s.g0[(0, 1)] * y + s.g1.x * sa,
                s.g0[(1, 0)] * x + s.g0[(1, 1)] * y + s.g1.y * sa,
                s.g1.x * x + s.g1.y * y + s.g2 * sa,
            ];
        }
        let cols = &self.cols[..prev];
        for (a, ca) in cols.iter().enumerate() {
            let [x, y, sa] = ca.e;
            let row = &mut self.mass[a * nd..(a + 1) * nd];
            for (m, cb) in row[a..prev].iter_mut().zip(&cols[a..]) {
                *m += x * cb.qe[0] + y * cb.qe[1] + sa * cb.qe[2];
            }
            row[cv] += x * s.gu.x + y * s.gu.y + sa * s.eu;
            row[cp] += x * s.gg.x + y * s.gg.y + sa * s.eg;
            if self.with_forces {
                self.force[a] += x * s.f0.x + y * s.f0.y + sa * s.f1;
            }
        }
        self.mass[cv * nd + cv] += s.uu;
        self.mass[cv * nd + cp] += s.ug;
        self.mass[cp * nd + cp] += s.gg2;
        if self.with_forces {
            self.force[cv] += s.fu;
            self.force[cp] += s.fg;
        }
    }
}

/// An earlier column of an element's block: `e = (J_node[a], s_a)` and `Q e`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ColumnTerms {
    pub(super) e: [f64; 3],
    pub(super) qe: [f64; 3],
}
