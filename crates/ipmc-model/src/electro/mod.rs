//! Electromechanical coupling of an IPMC strip (seed chapter 2, eq 2.1-2.13).
//!
//! Each element i of a (possibly segmented) strip turns its voltage `V_i` into a bending
//! moment `u_i` through the RC charge model (eq 2.1) and the moment model with the
//! relaxation zero (eq 2.5), i.e. the second-order transfer function of eq 2.6, realized in
//! the controllable canonical form of eq 2.9-2.12 and assembled for n elements as
//! `Z' = A_z Z + B_v V`, `u = B_u Z` (eq 2.11-2.13). The terminal current of eq 2.2 is an
//! output with direct feedthrough, so a run can be compared with a measured current.

mod element;
mod response;
mod state_space;

pub use element::ElementElectro;
pub use response::{simulate_strip, StripResponse};
pub use state_space::ElectroStateSpace;
