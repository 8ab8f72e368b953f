//! One module per `ipmc` verb.

pub mod bench;
pub mod calibrate;
pub mod diagnose;
pub mod drive;
pub mod emulate;
pub mod envelope;
pub mod identify;
pub mod plan;
pub mod shell;
pub mod simulate;
pub mod sweep;
pub mod track;
