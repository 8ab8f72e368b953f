//! A small LTI toolbox: polynomials, SISO transfer functions and transfer-function matrices,
//! state-space realizations with minimal realization (Kalman decomposition), discretization
//! (zero-order hold and Tustin), the discrete Riccati equation, and exact simulation of a
//! linear plant under a sampled controller.

mod discretize;
mod minreal;
mod poly;
mod riccati;
mod sim;
mod state_space;
mod tf;
mod tf_matrix;

pub use discretize::{discretize, DiscreteSs, Discretization};
pub use minreal::{controllable_basis, MINREAL_TOL};
pub use poly::{Poly, Sig, C64};
pub use riccati::{dare, spectral_radius};
pub use sim::LtiSim;
pub use state_space::{numerical_rank, Mat, StateSpace};
pub use tf::{Tf, CANCEL_TOL};
pub use tf_matrix::TfMatrix;
