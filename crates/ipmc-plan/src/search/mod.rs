//! The planners: the seed's greedy angular search (eq 7.1-7.6) and the complete
//! hybrid-A* fallback with Dubins shots.

mod dubins;
mod greedy;
mod hybrid_astar;
mod objective;

pub use dubins::{dubins_length, dubins_paths, DubinsPath, Piece};
pub use greedy::{greedy_search, GreedyOutcome, GreedyResult};
pub use hybrid_astar::{hybrid_astar, SearchFailure};
pub use objective::{
    far_distance_terms, far_objective, near_objective, Candidate, Target, Weights,
};
