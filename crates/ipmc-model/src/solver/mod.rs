//! Error-controlled integrators for the vehicle and cantilever models (issue 2, part 6).
//!
//! The fin model (eq 4.9 with the electromechanics of eq 2.11) is stiff and lightly
//! damped: its highest beam mode sits near 300 Hz at n = 2, 720 Hz at n = 3 and 1300 Hz at
//! n = 4 elements, while the motion of interest is a 2 Hz flapping and a 5-60 s vehicle
//! response. Two schemes are offered (the reasoning is in `docs/solver.md`):
//!
//! - [`Method::Rosenbrock`] (default): Rodas5P, a linearly implicit, L-stable Rosenbrock
//!   method of order 5 with an L-stable order-4 error estimate. Its step is set by
//!   accuracy, not by the top mode, and it stays convergent (order 2) with a
//!   finite-difference Jacobian reused over up to `jacobian_max_age` steps.
//! - [`Method::Ros34pw2`]: ROS34PW2, a Rosenbrock-W method of order 3 for any Jacobian.
//! - [`Method::Dopri5`]: the explicit Dormand-Prince 5(4) pair, for non-stiff problems and
//!   for verification.
//!
//! Both use the weighted RMS error norm with `sc_i = atol + rtol max(|y_i|, |y_new_i|)`, a
//! PI step-size controller (in closed loop the vehicle's top beam modes weighted down in
//! modal coordinates by an [`ErrorTransform`], `solver.top_mode_weight`), dense output, and report divergence (non-finite values, step
//! collapse, step budget) with the time and the state. Steps allocate nothing: all work
//! space is reserved by [`Integrator::new`].

mod controller;
mod dopri5;
mod error_transform;
mod integrator;
mod jacobian;
mod linear;
mod lu;
mod options;
mod rosenbrock;
mod system;
mod tableau;
pub mod test_problems;
#[cfg(test)]
mod tests;

pub use error_transform::ErrorTransform;
pub use integrator::{Integrator, SolverStats};
pub use options::{Accuracy, Method, SolverOptions, Tolerances, CLOSED_LOOP_TOP_MODE_WEIGHT};
pub use system::{JacobianStructure, OdeSystem};
