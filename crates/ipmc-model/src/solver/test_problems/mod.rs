//! Reference problems with known answers, shared by the solver tests and the benchmark.
//!
//! Each problem implements [`OdeSystem`] and [`TestProblem`]: its initial state, a default
//! end time and either an exact solution or a published reference value. The fin-like
//! problem [`FinLike`] mimics the stiffness structure of the vehicle model (eq 4.9 with
//! eq 2.11): 2n + 3 mechanical degrees of freedom (a free "vehicle" mode with a 5 s time
//! constant and 2n + 2 beam modes from 8 Hz up to the top mode of the n-element fin, 300 Hz
//! at n = 2, 700 Hz at n = 3, 1300 Hz at n = 4, with damping ratio 1e-3), their velocities
//! and 2n electrical lag states, all driven by a biased 2 Hz sine voltage. It is linear and
//! written in modal coordinates mixed by an orthogonal matrix, so that its Jacobian is
//! dense like the fin's and its exact solution is known in closed form.
//!
//! One reference problem per file, as diffsol's `test_models`; `run` holds the runner and
//! the benchmark table.

mod blow_up;
mod decay;
mod fin_like;
mod kepler;
mod oscillator;
mod prothero_robinson;
mod robertson;
mod run;
mod switched_decay;
mod van_der_pol;

pub use blow_up::BlowUp;
pub use decay::ExponentialDecay;
pub use fin_like::{fin_top_mode_hz, FinLike};
pub use kepler::Kepler;
pub use oscillator::HarmonicOscillator;
pub use prothero_robinson::ProtheroRobinson;
pub use robertson::{Robertson, ROBERTSON_REFERENCE_AT_40};
pub use run::{bench_report, error_in_tolerances, run_problem, RunSummary};
pub use switched_decay::SwitchedDecay;
pub use van_der_pol::{VanDerPol, VAN_DER_POL_REFERENCE_AT_2};

use super::OdeSystem;

/// A reference problem: an [`OdeSystem`] with an initial state and a known answer.
pub trait TestProblem: OdeSystem {
    /// Short name for reports.
    fn name(&self) -> String;
    /// State at `t = 0`.
    fn initial_state(&self) -> Vec<f64>;
    /// End time of the standard run, seconds.
    fn default_end_s(&self) -> f64;
    /// The exact solution at `t_s`, if it is known in closed form.
    fn exact(&self, _t_s: f64) -> Option<Vec<f64>> {
        None
    }
    /// The solution at [`TestProblem::default_end_s`]: exact, or a published reference.
    fn reference_at_end(&self) -> Vec<f64> {
        self.exact(self.default_end_s())
            .expect("a test problem without a closed form must override reference_at_end")
    }
}
