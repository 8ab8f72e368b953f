//! The manoeuvring envelope of a vehicle: what steady motions the fin can hold within the
//! voltage limits, measured on the nonlinear model (eq 4.16) of any scenario.
//!
//! Each point of an amplitude x bias grid (`V = B + A sin(2 pi f t)`, `A + |B| <= peak`,
//! eq 5.5) is one open-loop experiment shaped like a turn in a planned run: the vehicle
//! swims straight at `(A, 0)` until its speed has settled, then the bias steps to `B`. The
//! stroke-averaged motion after the step gives
//!
//! - the steady speed `v(A, B)` and yaw rate `omega(A, B)`, hence the turning radius
//!   `v / omega` of the centre of mass (the seed's fig 5.2 and 5.5 maps, in the turn),
//! - the speed lost while turning, `v(A, 0) - v(A, B)`,
//! - the heading the transient after the step buys beyond the steady turn (the lead: on
//!   the seed's vehicle most of what a bias does), the time to establish the turn (90 % of
//!   the lead) and the distance swum meanwhile, hence the curvature of the transient turn.
//!
//! [`TurnFrontier`] reduces the grid to what a planner needs: the largest curvature the
//! vehicle can hold at or above each speed (slowing down to turn tighter where the model
//! says it works) and the reachable straight speeds. The CLI runs the points in parallel
//! and caches the result under [`EnvelopeSpec::key`], a hash of everything the numbers
//! depend on (model, effects, solver, limits, grid).

mod config;
mod frontier;
mod run;

pub use config::EnvelopeSpec;
pub use frontier::{Envelope, EnvelopePoint, FrontierPoint, TurnFrontier};
pub use run::{straight_run, turn_run, StraightRun, TurnMeasure};
