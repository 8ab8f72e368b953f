//! The closed-loop runs shared by the acceptance tests of ch 5, 6 and 8 on the seed's printed
//! linear plant (eq 8.2-8.4): the seed's test schedule, a 5 mm/s speed step at 0 s and a
//! 10 degree heading step later, through [`run_linear`], with the metrics printed so that a
//! failing test shows the whole table.

use ipmc_control::closed_loop::{run_linear, ClosedLoopRecord, LinearRunOptions};
use ipmc_control::controller::Controller;
use ipmc_control::metrics::{compute, RunMetrics};
use ipmc_control::plant::LinearPlant;
use ipmc_control::reference::ReferenceSchedule;

/// The speed command of the seed's test schedule, m/s.
pub const V_REF: f64 = 5e-3;

/// Runs `controller` on `plant` through the seed's schedule with the heading step at
/// `heading_step_s`, sampled every `dt_s` for `duration_s`; prints and returns the metrics.
pub fn run_steps(
    plant: &LinearPlant,
    controller: &mut dyn Controller,
    heading_step_s: f64,
    dt_s: f64,
    duration_s: f64,
) -> (ClosedLoopRecord, RunMetrics) {
    let r =
        ReferenceSchedule::speed_and_heading_step(V_REF, 0.0, 10f64.to_radians(), heading_step_s);
    let rec = run_linear(plant, controller, &r, LinearRunOptions { dt_s, duration_s }).unwrap();
    let m = compute(&rec);
    println!("{}", m.table());
    (rec, m)
}

/// Asserts `value < bound`, naming the quantity when it is not.
#[track_caller]
pub fn assert_below(what: &str, value: f64, bound: f64) {
    assert!(value < bound, "{what} = {value}, expected below {bound}");
}
