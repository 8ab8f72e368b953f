//! One module per `ipmc` verb.

pub mod bench;
pub mod diagnose;
pub mod drive;
pub mod emulate;
pub mod envelope;
pub mod identify;
pub mod plan;
pub mod simulate;
pub mod sweep;
