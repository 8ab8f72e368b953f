//! The complete fallback: hybrid A* over forward circular arcs (curvature in
//! {-1, -1/2, 0, 1/2, 1} x 1/R_min, never backwards) on an (x, y, heading) lattice, with a
//! Dubins "analytic shot" that lands exactly on the goal pose.
//!
//! Heuristic: the larger of the obstacle-free Dubins length and an obstacle-aware grid
//! distance from the goal (8-connected Dijkstra over the cells not wholly inside the grown
//! obstacles: centre and corners blocked), so dead ends and enclosed goals are recognized
//! early. The search is bounded: it stops
//! when the open list is empty (the goal is unreachable at this resolution) or after
//! `max_expansions` expansions, and says which.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};

use super::dubins::dubins_paths;
use super::greedy::advance_arc;
use crate::geometry::{wrap_two_pi, Vec2};
use crate::map::{
    advance_held, advance_lead, yaw_range, HeldState, LatticeConfig, LeadState, Pose,
};
use crate::path::{Path, PathSample, PlannerKind};
use crate::world::{SweptStep, World};

/// How the fallback search ended without a path.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchFailure {
    /// Every reachable lattice state was expanded: the goal is unreachable.
    Exhausted {
        /// States expanded.
        expanded: usize,
    },
    /// The expansion budget ran out first.
    Budget {
        /// States expanded.
        expanded: usize,
    },
    /// The goal's cell is not connected to the start's in the obstacle-aware grid.
    Disconnected,
}

impl SearchFailure {
    /// A one-line explanation for reports.
    pub fn describe(&self) -> String {
        match self {
            SearchFailure::Exhausted { expanded } => format!(
                "hybrid A* expanded all {expanded} reachable states without reaching the goal pose: unreachable for a forward-only vehicle with this turning radius (and, with an envelope, these limits on held course offsets; the lattice keeps the first offset that reaches a cell)"
            ),
            SearchFailure::Budget { expanded } => format!(
                "hybrid A* gave up after its budget of {expanded} expansions (raise planner.lattice.max_expansions, or coarsen cell_m)"
            ),
            SearchFailure::Disconnected => "the goal is not connected to the start: no gap wide enough for the grown vehicle leads there".into(),
        }
    }
}

#[derive(Clone, Copy)]
struct Node {
    pose: Pose,
    g: f64,
    parent: Option<usize>,
    kappa: f64,
    /// The head's lead over its course at this node (carried along, not part of the
    /// lattice key).
    lead: LeadState,
    /// The course's offset from the bias-free heading and how far it has been held
    /// beyond the steady hold (carried along like the lead).
    held: HeldState,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    idx: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.idx.cmp(&self.idx))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Obstacle-aware distance-to-goal grid (m) for the centre of mass.
struct GridHeuristic {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    dist: Vec<f64>,
}

impl GridHeuristic {
    fn new(world: &World, cell: f64) -> Self {
        let b = world.free_box;
        let nx = ((b.max.x - b.min.x) / cell).ceil().max(1.0) as usize;
        let ny = ((b.max.y - b.min.y) / cell).ceil().max(1.0) as usize;
        let origin = b.min;
        let center = |i: usize, j: usize| {
            origin + Vec2::new((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell)
        };
        // A cell counts as blocked when its centre and its four corners are all inside the
        // grown obstacles (or outside the free box): a centre of mass close to an obstacle
        // keeps a finite heuristic, while walls thicker than a cell stay closed.
        let half = 0.5 * cell;
        let free: Vec<bool> = (0..nx * ny)
            .map(|k| {
                let c = center(k % nx, k / nx);
                ![
                    c,
                    c + Vec2::new(-half, -half),
                    c + Vec2::new(half, -half),
                    c + Vec2::new(half, half),
                    c + Vec2::new(-half, half),
                ]
                .iter()
                .all(|&p| world.point_blocked(p))
            })
            .collect();
        let mut dist = vec![f64::INFINITY; nx * ny];
        let goal = world.problem.goal.com();
        let gi = (((goal.x - origin.x) / cell).floor().max(0.0) as usize).min(nx - 1);
        let gj = (((goal.y - origin.y) / cell).floor().max(0.0) as usize).min(ny - 1);
        let mut heap = BinaryHeap::new();
        // The goal cell is seeded even if its centre is blocked (the goal itself is free).
        dist[gj * nx + gi] = 0.0;
        heap.push(Open {
            f: 0.0,
            idx: gj * nx + gi,
        });
        let diag = cell * std::f64::consts::SQRT_2;
        while let Some(Open { f, idx }) = heap.pop() {
            if f > dist[idx] {
                continue;
            }
            let (i, j) = ((idx % nx) as i64, (idx / nx) as i64);
            for (di, dj, c) in [
                (1, 0, cell),
                (-1, 0, cell),
                (0, 1, cell),
                (0, -1, cell),
                (1, 1, diag),
                (1, -1, diag),
                (-1, 1, diag),
                (-1, -1, diag),
            ] {
                let (a, bb) = (i + di, j + dj);
                if a < 0 || bb < 0 || a >= nx as i64 || bb >= ny as i64 {
                    continue;
                }
                let k = bb as usize * nx + a as usize;
                if !free[k] {
                    continue;
                }
                let nd = f + c;
                if nd < dist[k] {
                    dist[k] = nd;
                    heap.push(Open { f: nd, idx: k });
                }
            }
        }
        Self {
            origin,
            cell,
            nx,
            ny,
            dist,
        }
    }

    fn at(&self, p: Vec2) -> f64 {
        let i = ((p.x - self.origin.x) / self.cell).floor() as i64;
        let j = ((p.y - self.origin.y) / self.cell).floor() as i64;
        // The smallest distance over the cell and its eight neighbours, less the largest
        // distance from p to a neighbour's centre: close to a lower bound, and finite for
        // a point next to (not only inside) a connected cell.
        let mut best = f64::INFINITY;
        for dj in -1..=1 {
            for di in -1..=1 {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= self.nx as i64 || b >= self.ny as i64 {
                    continue;
                }
                best = best.min(self.dist[b as usize * self.nx + a as usize]);
            }
        }
        (best - 1.5 * self.cell * std::f64::consts::SQRT_2).max(0.0)
    }
}

/// Runs the fallback search from the start to the exact goal pose.
pub fn hybrid_astar(
    world: &World,
    lat: &LatticeConfig,
    step_m: f64,
) -> Result<Path, SearchFailure> {
    let prob = &world.problem;
    let v = prob.vehicle;
    let rho = v.min_turn_radius_m;
    let kmax = 1.0 / rho;
    let start = prob.start;
    let goal = prob.goal;
    let grid = GridHeuristic::new(world, lat.cell_m);
    if !grid.at(start.com()).is_finite() {
        return Err(SearchFailure::Disconnected);
    }
    let heuristic = |p: &Pose| {
        let dub = super::dubins::dubins_length(p, &goal, rho);
        let g = grid.at(p.com());
        if dub.is_finite() {
            dub.max(g)
        } else {
            g
        }
    };
    let b = world.free_box;
    let key = |p: &Pose| {
        let i = ((p.x_m - b.min.x) / lat.cell_m).floor() as i64;
        let j = ((p.y_m - b.min.y) / lat.cell_m).floor() as i64;
        let h = (wrap_two_pi(p.heading_rad) / std::f64::consts::TAU * lat.heading_bins as f64)
            .floor() as i64
            % lat.heading_bins as i64;
        (i, j, h)
    };
    let curvatures = [0.0, 0.5 * kmax, -0.5 * kmax, kmax, -kmax];
    let len = lat.primitive_length_m;
    let sub = (len / step_m).ceil().max(1.0) as usize;
    let ds = len / sub as f64;

    let mut nodes = vec![Node {
        pose: start,
        g: 0.0,
        parent: None,
        kappa: 0.0,
        lead: LeadState::default(),
        held: HeldState::default(),
    }];
    let mut best_g: HashMap<(i64, i64, i64), f64> = HashMap::new();
    let mut closed: HashSet<(i64, i64, i64)> = HashSet::new();
    best_g.insert(key(&start), 0.0);
    let mut open = BinaryHeap::new();
    open.push(Open {
        f: heuristic(&start),
        idx: 0,
    });
    let mut expanded = 0usize;
    while let Some(Open { idx, .. }) = open.pop() {
        let node = nodes[idx];
        let k = key(&node.pose);
        if !closed.insert(k) {
            continue;
        }
        expanded += 1;
        if expanded > lat.max_expansions {
            return Err(SearchFailure::Budget {
                expanded: expanded - 1,
            });
        }
        // Analytic shot: often when close, now and then when far.
        let to_goal = (node.pose.com() - goal.com()).length();
        if to_goal < 6.0 * rho || expanded % 10 == 1 {
            if let Some(shot) = dubins_shot(world, &node, &goal, rho, step_m) {
                return Ok(assemble(&nodes, idx, shot, sub, ds));
            }
        }
        for &kappa in &curvatures {
            // A piece that holds the course offset longer than the vehicle can is not
            // an edge (the cheap test first).
            let Some(held) = advance_held(world.held(), &node.held, kappa * len, len) else {
                continue;
            };
            let end = (0..sub).fold(node.pose, |p, _| advance_arc(&p, kappa, ds));
            let held_rad = [node.held.offset_rad, held.offset_rad];
            if !primitive_free(
                world, &node.pose, &end, &node.lead, held_rad, kappa, sub, ds,
            ) {
                continue;
            }
            let p = end;
            let ck = key(&p);
            if closed.contains(&ck) {
                continue;
            }
            // Arc length, plus small costs for turning and for changing the turn, which
            // keep the path smooth for the tracking controller.
            let turn_cost = 0.05 * len * (kappa.abs() / kmax);
            let switch_cost = if (kappa - node.kappa).abs() > 1e-12 {
                0.02 * len
            } else {
                0.0
            };
            let g = node.g + len + turn_cost + switch_cost;
            if best_g.get(&ck).is_some_and(|&old| old <= g) {
                continue;
            }
            let h = heuristic(&p);
            if !h.is_finite() {
                continue;
            }
            best_g.insert(ck, g);
            nodes.push(Node {
                pose: p,
                g,
                parent: Some(idx),
                kappa,
                lead: advance_lead(world.head_lead(), &node.lead, kappa, len),
                held,
            });
            open.push(Open {
                f: g + h,
                idx: nodes.len() - 1,
            });
        }
    }
    Err(SearchFailure::Exhausted { expanded })
}

/// Whether the arc of curvature `kappa` from `start` to `end` (`sub` sub-steps of `ds`)
/// is free, with the same answer as testing every sub-step's swept region (the test the
/// verification repeats): first one region for the whole arc, the sub-steps only when it
/// touches something. Every sub-step's region lies within the whole arc's hull grown by
/// the arc's own margin plus one sub-step (the sub-step's turned-in-place line is its end
/// line moved back by at most `ds`) plus a sub-step's margin, so a free whole-arc region
/// grown by that much proves every sub-step free. In open water that is one query
/// instead of `sub`.
///
/// With the head's lead, every sub-step's yaw range lies within the arc's
/// (`HeadLead::advance` never exceeds `HeadLead::range`), so the whole-arc region uses the
/// arc's range and its margin adds the sub-step's term for that range's width. The held
/// course offset along the arc lies between its ends (`held_rad`): both ranges use them.
#[allow(clippy::too_many_arguments)]
fn primitive_free(
    world: &World,
    start: &Pose,
    end: &Pose,
    lead: &LeadState,
    held_rad: [f64; 2],
    kappa: f64,
    sub: usize,
    ds: f64,
) -> bool {
    let r = world.problem.vehicle.length_m;
    let model = world.head_lead();
    let yaw = yaw_range(model, lead, kappa, held_rad);
    let dth = kappa.abs() * ds;
    let w = yaw.width_rad();
    let fine_margin = (ds * dth + r * dth * dth + r * w * w) / 8.0;
    let mut whole = SweptStep::with_yaw(start, end, ds * sub as f64, r, yaw);
    whole.margin_m += ds + fine_margin;
    if world.swept_hit(&whole).is_none() {
        return true;
    }
    let mut p = *start;
    let mut st = *lead;
    for _ in 0..sub {
        let q = advance_arc(&p, kappa, ds);
        if world
            .step_hit_yaw(&p, &q, ds, yaw_range(model, &st, kappa, held_rad))
            .is_some()
        {
            return false;
        }
        st = advance_lead(model, &st, kappa, ds);
        p = q;
    }
    true
}

/// The first collision-free Dubins path from `from` to `goal`, sampled every `step_m` or
/// finer, as poses after `from`.
fn dubins_shot(
    world: &World,
    node: &Node,
    goal: &Pose,
    rho: f64,
    step_m: f64,
) -> Option<Vec<(Pose, f64)>> {
    let from = &node.pose;
    for path in dubins_paths(from, goal, rho).into_iter().take(3) {
        let total = path.length_m();
        let n = (total / step_m).ceil().max(1.0) as usize;
        let ds = total / n as f64;
        let mut prev = *from;
        let mut st = node.lead;
        let mut held = node.held;
        let model = world.head_lead();
        let mut out = Vec::with_capacity(n);
        let mut ok = true;
        for k in 1..=n {
            let p = if k == n {
                *goal
            } else {
                path.pose_at(from, k as f64 * ds)
            };
            // The curvature as the verification sees it: heading change over arc length.
            let dpsi = crate::geometry::wrap_angle(p.heading_rad - prev.heading_rad);
            let k = dpsi / ds;
            let before = held.offset_rad;
            match advance_held(world.held(), &held, dpsi, ds) {
                Some(h) => held = h,
                None => {
                    ok = false;
                    break;
                }
            }
            if world
                .step_hit_yaw(
                    &prev,
                    &p,
                    ds,
                    yaw_range(model, &st, k, [before, held.offset_rad]),
                )
                .is_some()
            {
                ok = false;
                break;
            }
            st = advance_lead(model, &st, k, ds);
            out.push((p, ds));
            prev = p;
        }
        if ok {
            return Some(out);
        }
    }
    None
}

fn assemble(nodes: &[Node], last: usize, shot: Vec<(Pose, f64)>, sub: usize, ds: f64) -> Path {
    let mut chain = vec![last];
    let mut cur = last;
    while let Some(p) = nodes[cur].parent {
        chain.push(p);
        cur = p;
    }
    chain.reverse();
    let mut samples = vec![PathSample {
        pose: nodes[chain[0]].pose,
        s_m: 0.0,
    }];
    for w in chain.windows(2) {
        let (a, b) = (&nodes[w[0]], &nodes[w[1]]);
        // Re-create the primitive's sub-steps exactly as they were checked.
        let mut p = a.pose;
        for _ in 0..sub {
            p = advance_arc(&p, b.kappa, ds);
            let s = samples.last().map_or(0.0, |x| x.s_m) + ds;
            samples.push(PathSample { pose: p, s_m: s });
        }
    }
    for (p, ds) in shot {
        let s = samples.last().map_or(0.0, |x| x.s_m) + ds;
        samples.push(PathSample { pose: p, s_m: s });
    }
    Path {
        samples,
        planner: PlannerKind::HybridAStar,
    }
}
