//! Safety of the drive loop: setpoint limits, the supervisor state machine and clocks.

mod clock;
mod limits;
mod supervisor;

pub use clock::{Clock, ManualClock, MonotonicClock};
pub use limits::{DriveLimits, Setpoint};
pub use supervisor::{
    Action, Outcome, PhaseName, StopReason, Supervisor, SupervisorConfig, SupervisorStats, Warning,
};
