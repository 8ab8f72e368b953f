//! The supervisor's timing and safety parameters (seed ch. 4.5: the vehicle firmware stops the
//! fin when no command arrives for 1 s, so the keepalive period must stay well below that) and
//! their validation, so a bad configuration is refused before the port is opened.

use serde::Serialize;

use crate::error::LinkError;
use crate::safety::limits::DriveLimits;

/// Timing and safety parameters of the supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Setpoint limits, checked before anything is sent.
    pub limits: DriveLimits,
    /// Period of setpoint resends while driving, s. Default 0.2: five chances per 1 s
    /// firmware watchdog period.
    pub keepalive_period_s: f64,
    /// A command without ack after this long counts as missed, s. Default 0.5.
    pub ack_timeout_s: f64,
    /// Stop the run when no ack has arrived for this long, s. Default 2.0.
    pub max_ack_silence_s: f64,
    /// The vehicle must answer a Ping within this long after start, s. Default 3.0.
    pub handshake_timeout_s: f64,
    /// Stop the run when the pose source is silent for this long, s; `None` (the default)
    /// when there is no pose source.
    pub pose_timeout_s: Option<f64>,
    /// Period of Stop retries, s. Default 0.1.
    pub stop_retry_period_s: f64,
    /// Number of Stop sends before giving up. Default 10.
    pub stop_attempts: u32,
    /// First delay before reopening a lost port, s; doubles each failure. Default 0.25.
    pub reconnect_initial_backoff_s: f64,
    /// Largest delay between reopening attempts, s. Default 2.0.
    pub reconnect_max_backoff_s: f64,
    /// Give up reopening after this long, s; 0 ends the run at once. Default 30.
    pub reconnect_timeout_s: f64,
    /// After a successful reconnect (and an acknowledged Stop), resume the setpoint (default
    /// true) or end the run.
    pub resume_after_reconnect: bool,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        SupervisorConfig {
            limits: DriveLimits::default(),
            keepalive_period_s: 0.2,
            ack_timeout_s: 0.5,
            max_ack_silence_s: 2.0,
            handshake_timeout_s: 3.0,
            pose_timeout_s: None,
            stop_retry_period_s: 0.1,
            stop_attempts: 10,
            reconnect_initial_backoff_s: 0.25,
            reconnect_max_backoff_s: 2.0,
            reconnect_timeout_s: 30.0,
            resume_after_reconnect: true,
        }
    }
}

impl SupervisorConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LinkError> {
        self.limits.validate()?;
        let positive = [
            ("keepalive_period_s", self.keepalive_period_s),
            ("ack_timeout_s", self.ack_timeout_s),
            ("max_ack_silence_s", self.max_ack_silence_s),
            ("handshake_timeout_s", self.handshake_timeout_s),
            ("stop_retry_period_s", self.stop_retry_period_s),
            (
                "reconnect_initial_backoff_s",
                self.reconnect_initial_backoff_s,
            ),
            ("reconnect_max_backoff_s", self.reconnect_max_backoff_s),
        ];
        for (field, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err(LinkError::Config {
                    field,
                    value: format!("{value}"),
                    reason: "must be a positive number of seconds".into(),
                });
            }
        }
        if self.keepalive_period_s >= 1.0 {
            return Err(LinkError::Config {
                field: "keepalive_period_s",
                value: format!("{}", self.keepalive_period_s),
                reason: "must be well below the firmware's 1 s watchdog, or the vehicle stops itself between commands; use 0.2".into(),
            });
        }
        if let Some(t) = self.pose_timeout_s {
            if !(t > 0.0 && t.is_finite()) {
                return Err(LinkError::Config {
                    field: "pose_timeout_s",
                    value: format!("{t}"),
                    reason: "must be a positive number of seconds".into(),
                });
            }
        }
        if self.reconnect_timeout_s.is_nan() || self.reconnect_timeout_s < 0.0 {
            return Err(LinkError::Config {
                field: "reconnect_timeout_s",
                value: format!("{}", self.reconnect_timeout_s),
                reason: "must be zero (no reconnect) or a positive number of seconds".into(),
            });
        }
        if self.stop_attempts == 0 {
            return Err(LinkError::Config {
                field: "stop_attempts",
                value: "0".into(),
                reason: "at least one Stop must be sent".into(),
            });
        }
        Ok(())
    }
}
