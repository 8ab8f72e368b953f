//! `ipmc plan --track --replan`: when the vehicle is off the planned path by more than
//! `tracking.replan_cross_track_m`, plan again from its actual pose (the head's centre of
//! mass and heading averaged over the last stroke, what an overhead camera averaging over
//! a stroke sees) with the same planner, margin and envelope, the way an operator restarts
//! a run that drifted. The new path's speeds keep the first plan's mean pace (ch 7.2:
//! the span scales with the remaining length). A replan that finds no path (the vehicle
//! too close to an obstacle for the margin, or no feasible path inside the envelope) is
//! recorded with the reason and the vehicle keeps following the path it has.

use ipmc_plan::{
    plan, Path, PlannerConfig, Pose, Problem, Projection, SpeedSchedule, TimingConfig, World,
};

/// What a replan needs: the map's problem (its start is replaced by the actual pose), the
/// planner settings and the timing.
#[derive(Debug, Clone)]
pub struct ReplanSetup {
    /// The validated map, with the envelope's limits.
    pub problem: Problem,
    /// The map's planner settings.
    pub planner: PlannerConfig,
    /// The map's timing (speed range, ramps, sample period).
    pub timing: TimingConfig,
    /// Cross-track distance that triggers a replan, m.
    pub threshold_m: f64,
    /// Shortest time between replans, s.
    pub min_interval_s: f64,
    /// The first plan's mean pace (length / planned duration), m/s.
    pub pace_mps: f64,
}

/// One replan: when, from where, why and what came of it.
#[derive(Debug, Clone)]
pub struct ReplanEvent {
    /// Time, s.
    pub t_s: f64,
    /// The pose it planned from.
    pub from: Pose,
    /// The cross-track distance that triggered it, m.
    pub cross_track_m: f64,
    /// The new path's length (m), or why there is none.
    pub outcome: Result<f64, String>,
}

/// At most this many replans in one run (a vehicle that keeps leaving every new path
/// needs a different map or vehicle, not more plans).
const MAX_REPLANS: usize = 50;

/// Decides when to replan and plans.
#[derive(Debug)]
pub struct Replanner {
    setup: ReplanSetup,
    last_t_s: f64,
    /// Every replan tried.
    pub events: Vec<ReplanEvent>,
}

impl Replanner {
    /// A replanner that has not replanned yet.
    pub fn new(setup: ReplanSetup) -> Self {
        Self {
            setup,
            last_t_s: f64::NEG_INFINITY,
            events: Vec::new(),
        }
    }

    /// At a control instant: replans from `pose` (x, y, heading) when the projection `p`
    /// is further off the path than the threshold and the last replan is old enough.
    pub fn check(
        &mut self,
        t_s: f64,
        p: &Projection,
        pose: (f64, f64, f64),
    ) -> Option<(Path, SpeedSchedule)> {
        if p.cross_track_m.abs() <= self.setup.threshold_m
            || t_s - self.last_t_s < self.setup.min_interval_s
            || self.events.len() >= MAX_REPLANS
        {
            return None;
        }
        self.last_t_s = t_s;
        let from = Pose::new(pose.0, pose.1, pose.2);
        let result = self.plan_from(from);
        self.events.push(ReplanEvent {
            t_s,
            from,
            cross_track_m: p.cross_track_m,
            outcome: match &result {
                Ok((path, _)) => Ok(path.length_m()),
                Err(why) => Err(why.clone()),
            },
        });
        result.ok()
    }

    fn plan_from(&self, from: Pose) -> Result<(Path, SpeedSchedule), String> {
        let mut problem = self.setup.problem.clone();
        problem.start = from;
        let limits = problem
            .turn_limits
            .clone()
            .ok_or_else(|| "no envelope to plan inside".to_string())?;
        let world =
            World::new(problem, self.setup.planner.edge_error_m).map_err(|e| e.to_string())?;
        let schedule_of = |path: &Path| {
            let mut timing = self.setup.timing.clone();
            timing.time_span_s = path.length_m() / self.setup.pace_mps;
            timing.ramp_s = None;
            SpeedSchedule::new(path, &timing, &limits).map_err(|e| e.to_string())
        };
        let report = plan(&world, &self.setup.planner).map_err(|e| e.to_string())?;
        match schedule_of(&report.path) {
            Ok(s) => Ok((report.path, s)),
            // As for the first plan: the fine lattice when the coarse path is refused.
            Err(why) if self.setup.planner.lattice.coarse_first => {
                let mut fine = self.setup.planner.clone();
                fine.lattice.coarse_first = false;
                let r = plan(&world, &fine).map_err(|_| why.clone())?;
                let s = schedule_of(&r.path).map_err(|_| why)?;
                Ok((r.path, s))
            }
            Err(why) => Err(why),
        }
    }
}
