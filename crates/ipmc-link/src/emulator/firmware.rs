//! The vehicle side of the protocol, as the ATmega328 firmware implements it: a reference for
//! firmware authors and the heart of `ipmc emulate`.
//!
//! - Every valid command (SetDrive, Stop, Ping) is acknowledged with its sequence number and
//!   restarts the watchdog; SetDrive replaces the waveform without a phase jump (the phase
//!   accumulator keeps running, only its increment changes).
//! - Watchdog: while driving, no valid command for `watchdog_s` (1 s) sets the output to 0 V and
//!   reports `Fault{WatchdogTimeout}` once.
//! - A supply below `low_supply_v` sets the output to 0 V and reports `Fault{LowSupply}`;
//!   drive commands are refused until a Stop with a healthy supply clears it.
//! - Telemetry (supply, applied waveform, state) every `telemetry_period_s`.
//! - The output is the 8-bit PWM staircase of [`super::pwm`].

use super::pwm::Pwm8;
use crate::error::LinkError;
use crate::protocol::{FaultCode, Message, Telemetry, VehicleState, Waveform, PROTOCOL_VERSION};

/// Firmware parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FirmwareConfig {
    /// Watchdog time, s. Default 1.0.
    pub watchdog_s: f64,
    /// Battery voltage, V. Default 6.0: the seed's autonomous vehicle carries two 3 V
    /// batteries (ch 4.5-4.6).
    pub supply_v: f64,
    /// Below this supply the output is cut, V. Default 5.0.
    pub low_supply_v: f64,
    /// PWM duty update rate, Hz. Default 500 (250 samples per period at 2 Hz).
    pub pwm_sample_rate_hz: f64,
    /// Telemetry period, s. Default 0.2.
    pub telemetry_period_s: f64,
    /// Output saturation, V. Default 5.0 (the IPMC limit).
    pub max_output_v: f64,
}

impl Default for FirmwareConfig {
    fn default() -> Self {
        FirmwareConfig {
            watchdog_s: 1.0,
            supply_v: 6.0,
            low_supply_v: 5.0,
            pwm_sample_rate_hz: 500.0,
            telemetry_period_s: 0.2,
            max_output_v: 5.0,
        }
    }
}

impl FirmwareConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LinkError> {
        let check = |field: &'static str, v: f64, ok: bool, reason: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(LinkError::Config {
                    field,
                    value: format!("{v}"),
                    reason: reason.to_string(),
                })
            }
        };
        check(
            "watchdog_s",
            self.watchdog_s,
            self.watchdog_s > 0.0,
            "must be positive",
        )?;
        check(
            "supply_v",
            self.supply_v,
            self.supply_v > 0.0,
            "must be positive",
        )?;
        check(
            "low_supply_v",
            self.low_supply_v,
            self.low_supply_v >= 0.0,
            "must not be negative",
        )?;
        check(
            "pwm_sample_rate_hz",
            self.pwm_sample_rate_hz,
            self.pwm_sample_rate_hz > 0.0,
            "must be positive",
        )?;
        check(
            "telemetry_period_s",
            self.telemetry_period_s,
            self.telemetry_period_s > 0.0,
            "must be positive",
        )?;
        check(
            "max_output_v",
            self.max_output_v,
            self.max_output_v > 0.0 && self.max_output_v <= 5.0,
            "must lie in (0, 5] V",
        )
    }
}

/// The emulated firmware.
#[derive(Debug, Clone)]
pub struct Firmware {
    config: FirmwareConfig,
    state: VehicleState,
    waveform: Waveform,
    applied_seq: u16,
    last_command_s: f64,
    /// Phase accumulator: cycles completed at `phase_ref_t_s`.
    phase_ref_cycles: f64,
    phase_ref_t_s: f64,
    next_telemetry_s: f64,
    supply_v: f64,
    watchdog_trips: u64,
    bad_commands: u64,
}

impl Firmware {
    /// Firmware powered up at `now_s`, output at 0 V.
    pub fn new(config: FirmwareConfig, now_s: f64) -> Result<Self, LinkError> {
        config.validate()?;
        Ok(Firmware {
            config,
            state: VehicleState::Stopped,
            waveform: Waveform::OFF,
            applied_seq: 0,
            last_command_s: now_s,
            phase_ref_cycles: 0.0,
            phase_ref_t_s: now_s,
            next_telemetry_s: now_s,
            supply_v: config.supply_v,
            watchdog_trips: 0,
            bad_commands: 0,
        })
    }

    /// The firmware state.
    pub fn state(&self) -> VehicleState {
        self.state
    }

    /// The waveform being generated (zero when not driving).
    pub fn waveform(&self) -> Waveform {
        self.waveform
    }

    /// Sequence number of the last applied command.
    pub fn applied_seq(&self) -> u16 {
        self.applied_seq
    }

    /// How often the watchdog tripped.
    pub fn watchdog_trips(&self) -> u64 {
        self.watchdog_trips
    }

    /// How many payloads were refused.
    pub fn bad_commands(&self) -> u64 {
        self.bad_commands
    }

    /// Sets the measured battery voltage (to emulate a sagging pack).
    pub fn set_supply_v(&mut self, supply_v: f64) {
        self.supply_v = supply_v;
    }

    fn pwm(&self) -> Pwm8 {
        Pwm8 {
            supply_v: self.supply_v,
            sample_rate_hz: self.config.pwm_sample_rate_hz,
            max_output_v: self.config.max_output_v,
        }
    }

    fn cycles_at(&self, t_s: f64) -> f64 {
        self.phase_ref_cycles + self.waveform.frequency_hz() * (t_s - self.phase_ref_t_s)
    }

    fn apply(&mut self, now_s: f64, waveform: Waveform) {
        // Keep the phase continuous across the change.
        self.phase_ref_cycles = self.cycles_at(now_s).fract();
        self.phase_ref_t_s = now_s;
        self.waveform = waveform;
    }

    /// The configuration.
    pub fn config(&self) -> &FirmwareConfig {
        &self.config
    }

    /// The target voltage at `t_s` before the PWM: the current waveform at the phase
    /// accumulator's value, saturated at the output limit and the supply.
    pub fn ideal_output_v(&self, t_s: f64) -> f64 {
        if self.waveform.is_off() {
            return 0.0;
        }
        let cycles = self.cycles_at(t_s.max(self.phase_ref_t_s));
        let v = self.waveform.bias_v()
            + self.waveform.amplitude_v() * (2.0 * std::f64::consts::PI * cycles).sin();
        let limit = self.config.max_output_v.min(self.supply_v);
        v.clamp(-limit, limit)
    }

    /// The averaged fin voltage at `t_s` (the PWM staircase of the current waveform).
    pub fn output_v(&self, t_s: f64) -> f64 {
        if self.waveform.is_off() {
            return 0.0;
        }
        let pwm = self.pwm();
        let ts = pwm.sample_instant(t_s).max(self.phase_ref_t_s);
        let cycles = self.cycles_at(ts);
        let target = self.waveform.bias_v()
            + self.waveform.amplitude_v() * (2.0 * std::f64::consts::PI * cycles).sin();
        pwm.level_v(pwm.duty(target))
    }

    fn telemetry(&self) -> Message {
        Message::Telemetry(Telemetry {
            seq: self.applied_seq,
            supply_mv: (self.supply_v * 1000.0).round().clamp(0.0, 65535.0) as u16,
            applied: self.waveform,
            state: self.state,
        })
    }

    /// Handles one received payload at `now_s`; returns the replies.
    pub fn handle_payload(&mut self, now_s: f64, payload: &[u8]) -> Vec<Message> {
        let message = match Message::parse(payload) {
            Ok(m) => m,
            Err(LinkError::UnsupportedVersion { .. }) => {
                self.bad_commands += 1;
                return vec![Message::Fault {
                    code: FaultCode::UnsupportedVersion,
                    detail: u16::from(PROTOCOL_VERSION),
                }];
            }
            Err(_) => {
                self.bad_commands += 1;
                return vec![Message::Fault {
                    code: FaultCode::BadCommand,
                    detail: u16::from(payload.get(1).copied().unwrap_or(0)),
                }];
            }
        };
        match message {
            Message::SetDrive(cmd) => {
                self.last_command_s = now_s;
                if self.state == VehicleState::Faulted {
                    return vec![Message::Fault {
                        code: FaultCode::LowSupply,
                        detail: (self.supply_v * 1000.0).round().clamp(0.0, 65535.0) as u16,
                    }];
                }
                self.apply(now_s, cmd.waveform);
                self.applied_seq = cmd.seq;
                self.state = VehicleState::Driving;
                vec![Message::Ack { seq: cmd.seq }]
            }
            Message::Stop { seq } => {
                self.last_command_s = now_s;
                self.apply(now_s, Waveform::OFF);
                self.applied_seq = seq;
                self.state = if self.supply_v < self.config.low_supply_v {
                    VehicleState::Faulted
                } else {
                    VehicleState::Stopped
                };
                vec![Message::Ack { seq }]
            }
            Message::Ping { seq } => {
                self.last_command_s = now_s;
                vec![Message::Ack { seq }]
            }
            other => {
                // Vehicle-to-PC messages arriving at the vehicle: refuse them.
                self.bad_commands += 1;
                vec![Message::Fault {
                    code: FaultCode::BadCommand,
                    detail: u16::from(other.type_byte()),
                }]
            }
        }
    }

    /// Runs the watchdog, the supply check and the telemetry timer at `now_s`.
    pub fn poll(&mut self, now_s: f64) -> Vec<Message> {
        let mut out = Vec::new();
        if self.state == VehicleState::Driving
            && now_s - self.last_command_s > self.config.watchdog_s
        {
            self.apply(now_s, Waveform::OFF);
            self.state = VehicleState::WatchdogStopped;
            self.watchdog_trips += 1;
            out.push(Message::Fault {
                code: FaultCode::WatchdogTimeout,
                detail: self.applied_seq,
            });
        }
        if self.supply_v < self.config.low_supply_v && self.state != VehicleState::Faulted {
            self.apply(now_s, Waveform::OFF);
            self.state = VehicleState::Faulted;
            out.push(Message::Fault {
                code: FaultCode::LowSupply,
                detail: (self.supply_v * 1000.0).round().clamp(0.0, 65535.0) as u16,
            });
        }
        if now_s >= self.next_telemetry_s {
            out.push(self.telemetry());
            self.next_telemetry_s = now_s + self.config.telemetry_period_s;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::SetDrive;

    fn drive(seq: u16, a: f64, b: f64) -> Vec<u8> {
        Message::SetDrive(SetDrive::new(seq, a, b, 2.0).unwrap()).to_bytes()
    }

    #[test]
    fn applies_acks_and_generates_the_staircase() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        assert_eq!(
            fw.handle_payload(0.0, &drive(5, 3.0, 0.5)),
            vec![Message::Ack { seq: 5 }]
        );
        assert_eq!(fw.state(), VehicleState::Driving);
        // Sample the output over one period: extremes within one PWM step of 3.5 and -2.5 V,
        // mean within a step of the bias.
        let step = 2.0 * 6.0 / 255.0;
        let n = 5000;
        let vs: Vec<f64> = (0..n)
            .map(|k| fw.output_v(0.5 * k as f64 / n as f64))
            .collect();
        let max = vs.iter().cloned().fold(f64::MIN, f64::max);
        let min = vs.iter().cloned().fold(f64::MAX, f64::min);
        let mean = vs.iter().sum::<f64>() / n as f64;
        assert!((max - 3.5).abs() <= step, "{max}");
        assert!((min + 2.5).abs() <= step, "{min}");
        assert!((mean - 0.5).abs() <= step, "{mean}");
    }

    #[test]
    fn watchdog_zeroes_the_output_after_one_second() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        fw.handle_payload(0.0, &drive(1, 3.0, 0.0));
        assert!(fw
            .poll(0.9)
            .iter()
            .all(|m| !matches!(m, Message::Fault { .. })));
        assert_eq!(fw.state(), VehicleState::Driving);
        let out = fw.poll(1.01);
        assert!(out.contains(&Message::Fault {
            code: FaultCode::WatchdogTimeout,
            detail: 1
        }));
        assert_eq!(fw.state(), VehicleState::WatchdogStopped);
        assert_eq!(fw.output_v(1.2), 0.0);
        // A new command revives it.
        fw.handle_payload(1.5, &drive(2, 3.0, 0.0));
        assert_eq!(fw.state(), VehicleState::Driving);
        assert_eq!(fw.watchdog_trips(), 1);
    }

    #[test]
    fn phase_is_continuous_across_commands() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        fw.handle_payload(0.0, &drive(1, 3.0, 0.0));
        let before = fw.output_v(0.3);
        fw.handle_payload(0.3, &drive(2, 3.0, 0.0));
        let after = fw.output_v(0.3);
        assert!(
            (before - after).abs() <= 2.0 * 6.0 / 255.0,
            "{before} {after}"
        );
    }

    #[test]
    fn low_supply_faults_and_refuses_drive() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        fw.handle_payload(0.0, &drive(1, 3.0, 0.0));
        fw.set_supply_v(4.6);
        let out = fw.poll(0.1);
        assert!(out.contains(&Message::Fault {
            code: FaultCode::LowSupply,
            detail: 4600
        }));
        assert_eq!(fw.output_v(0.2), 0.0);
        assert!(matches!(
            fw.handle_payload(0.2, &drive(2, 1.0, 0.0))[0],
            Message::Fault { .. }
        ));
    }

    #[test]
    fn garbage_and_wrong_version_are_reported() {
        let mut fw = Firmware::new(FirmwareConfig::default(), 0.0).unwrap();
        assert_eq!(
            fw.handle_payload(0.0, &[0x09, 0x01, 0, 0]),
            vec![Message::Fault {
                code: FaultCode::UnsupportedVersion,
                detail: 1
            }]
        );
        assert_eq!(
            fw.handle_payload(0.0, &[0x01, 0x01, 0]),
            vec![Message::Fault {
                code: FaultCode::BadCommand,
                detail: 1
            }]
        );
        assert_eq!(fw.bad_commands(), 2);
    }
}
