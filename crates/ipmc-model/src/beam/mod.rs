//! Large-deflection finite-element beam with a local frame per element (seed ch 3.1,
//! eq 3.1-3.20, and its vehicle form eq 4.1-4.3).
//!
//! Each element is described in a frame fixed at its first node and rotated by the head's
//! angle plus the accumulated node-2 slopes of the elements before it (eq 3.10, 4.2). In
//! that frame the first node's displacement and slope are zero, so an element contributes
//! two coordinates, `v_i2` and `phi_i2`; lateral deflection uses the Hermite shape
//! functions (eq 3.1-3.2, typos resolved) and the axial shortening is the quadratic form
//! `q^T N_s(x) q` (eq 3.6-3.8).

mod kinematics;
mod shape;
mod stiffness;

pub use kinematics::{
    BeamKinematics, ChainFrame, ChainPoint, ChainVisitor, KinematicsScratch, Layout, LocalRates,
    PointKinematics, PointRates, RatesFrame, RatesVisitor,
};
pub use shape::{axial_matrix, axial_matrix_rate, HermiteElement};
pub use stiffness::element_stiffness;
