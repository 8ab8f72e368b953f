//! Drive voltages: sine with amplitude and bias (ch 5-6, eq 5.5), step, chirp (eq 3.22),
//! a piecewise schedule of sines (the step experiments of ch 6.1), and a sampled time
//! series; saturated at +/-5 V by default (ch 5).

mod signal;
mod source;

pub use signal::{InputConfig, ScheduleSegment};
pub use source::{ConstantVoltages, SineDrive, VoltageSource};
