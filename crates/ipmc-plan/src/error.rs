//! Errors of the planner library. Every variant names what is wrong (the map field, the
//! obstacle by index and name, the pose) and says how to fix it.

/// Anything that stops a plan from being made or written.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A configuration value is out of range or inconsistent.
    #[error("{field}: {problem}; {fix}")]
    Config {
        /// Field path in the map file, e.g. `vehicle.width_m`.
        field: String,
        /// What is wrong, with the offending value.
        problem: String,
        /// How to fix it.
        fix: String,
    },
    /// An obstacle outline cannot be used.
    #[error("obstacle {label}: {problem}; {fix}")]
    Obstacle {
        /// Zero-based index in `obstacles`.
        index: usize,
        /// `#index` or `#index 'name'`.
        label: String,
        /// What is wrong.
        problem: String,
        /// How to fix it.
        fix: String,
    },
    /// The start or goal pose is not a valid vehicle placement.
    #[error("{which} pose ({x_m:.4} m, {y_m:.4} m, {heading_deg:.1} deg): {problem}; {fix}")]
    Pose {
        /// `start` or `goal`.
        which: &'static str,
        /// Centre-of-mass x.
        x_m: f64,
        /// Centre-of-mass y.
        y_m: f64,
        /// Heading.
        heading_deg: f64,
        /// What is wrong.
        problem: String,
        /// How to fix it.
        fix: String,
    },
    /// No planner found a path.
    #[error("no path: {reason}")]
    NoPath {
        /// Why each planner gave up.
        reason: String,
    },
    /// A produced path failed the parry2d verification; it is never written.
    #[error("path rejected by verification at sample {sample}: {problem}")]
    Verification {
        /// Index of the first offending path sample.
        sample: usize,
        /// What the check found.
        problem: String,
    },
    /// The path cannot be covered in the requested time within the reachable speeds.
    #[error("time discretization: {problem}; {fix}")]
    Timing {
        /// What is wrong.
        problem: String,
        /// How to fix it.
        fix: String,
    },
}

impl PlanError {
    pub(crate) fn config(field: &str, problem: impl Into<String>, fix: impl Into<String>) -> Self {
        PlanError::Config {
            field: field.to_string(),
            problem: problem.into(),
            fix: fix.into(),
        }
    }
}
