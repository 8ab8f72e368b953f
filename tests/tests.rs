//! End-to-end tests of the `ipmc` binary: one test binary, one module per verb.

mod util;

mod diagnose;
mod drive;
mod envelope;
mod identify;
mod outputs;
mod plan;
mod plan_camera;
mod plan_proof;
mod plan_replan;
mod simulate;
mod sweep;
mod track;
