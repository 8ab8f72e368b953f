//! The test rig of the drive session: the PC's [`Session`] on one end of a fake serial pair,
//! the emulated radio and vehicle firmware on the other, stepped on a manual clock so the
//! safety behaviour of `ipmc drive` (seed ch. 4.5) runs without hardware and without waiting.

use ipmc_link::emulator::{Firmware, FirmwareConfig, RadioBridge, RadioIdentity};
use ipmc_link::transport::{fake_pair, FakeConnector, FakeControl, FakeTransport, FaultConfig};
use ipmc_link::xbee::ApiMode;
use ipmc_link::{
    LinkConfig, LinkMode, Message, Outcome, RadioFamily, Session, SessionEvent, Setpoint,
    StopReason, SupervisorConfig, Transport, VehicleState,
};

/// The rig's time step, s.
pub const DT: f64 = 0.01;

/// The PC session and the emulated vehicle, joined by a fake serial pair.
pub struct Rig {
    pub session: Session<FakeConnector>,
    pub vehicle_end: FakeTransport,
    pub control: FakeControl,
    pub bridge: RadioBridge,
    pub firmware: Firmware,
    /// The vehicle's microcontroller answers (false: powered off behind a live radio).
    pub vehicle_alive: bool,
    pub t: f64,
    pub events: Vec<(f64, SessionEvent)>,
    /// Messages the firmware received, with their times.
    pub vehicle_rx: Vec<(f64, Message)>,
}

pub fn sine(a: f64, b: f64) -> Setpoint {
    Setpoint {
        amplitude_v: a,
        bias_v: b,
        frequency_hz: 2.0,
    }
}

impl Rig {
    pub fn new(
        mode: LinkMode,
        to_vehicle: FaultConfig,
        to_pc: FaultConfig,
        config: SupervisorConfig,
    ) -> Rig {
        let link = LinkConfig::new(mode, RadioFamily::Zigbee);
        let (pc_end, vehicle_end, control, connector) =
            fake_pair("fake-xbee", to_vehicle, to_pc, 7);
        Rig {
            session: Session::new(connector, pc_end, link, config, 0.0).unwrap(),
            vehicle_end,
            control,
            bridge: RadioBridge::new(link, RadioIdentity::default()),
            firmware: Firmware::new(FirmwareConfig::default(), 0.0).unwrap(),
            vehicle_alive: true,
            t: 0.0,
            events: Vec::new(),
            vehicle_rx: Vec::new(),
        }
    }

    /// A rig on clean wires with the default supervisor.
    pub fn clean(mode: LinkMode) -> Rig {
        Rig::with_config(mode, SupervisorConfig::default())
    }

    /// A rig on clean wires with this supervisor configuration.
    pub fn with_config(mode: LinkMode, config: SupervisorConfig) -> Rig {
        Rig::new(mode, FaultConfig::NONE, FaultConfig::NONE, config)
    }

    /// Pulls the cable and keeps the port from reopening until `set_connectable(true)`.
    pub fn pull_port(&mut self) {
        self.control.disconnect();
        self.control.set_connectable(false);
    }

    fn vehicle_step(&mut self) {
        let mut buf = [0u8; 512];
        let n = match self.vehicle_end.read(&mut buf) {
            Ok(n) => n,
            Err(_) => {
                // The cable is out; once it is back, the emulator's end works again.
                self.vehicle_end = self.control.reopen_b();
                0
            }
        };
        let out = self.bridge.from_pc(&buf[..n]);
        let mut reply = out.to_pc;
        if self.vehicle_alive {
            for p in out.to_vehicle {
                if let Ok(m) = Message::parse(&p) {
                    self.vehicle_rx.push((self.t, m));
                }
                for m in self.firmware.handle_payload(self.t, &p) {
                    reply.extend(self.bridge.to_pc(&m.to_bytes()));
                }
            }
            for m in self.firmware.poll(self.t) {
                reply.extend(self.bridge.to_pc(&m.to_bytes()));
            }
        }
        if !reply.is_empty() {
            let _ = self.vehicle_end.write_all(&reply);
        }
    }

    /// Runs until `t_end` or the end of the run; `each` is called every step before it.
    pub fn run_until(&mut self, t_end: f64, mut each: impl FnMut(&mut Rig)) -> Option<Outcome> {
        while self.t < t_end - 1e-9 {
            each(self);
            self.vehicle_step();
            let t = self.t;
            for e in self.session.step(t) {
                let done = match &e {
                    SessionEvent::Finished(o) => Some(o.clone()),
                    _ => None,
                };
                self.events.push((t, e));
                if let Some(o) = done {
                    // Let the vehicle read the last Stop.
                    self.vehicle_step();
                    return Some(o);
                }
            }
            self.t += DT;
        }
        None
    }

    /// The messages the session sent, with their times.
    pub fn sent(&self) -> Vec<(f64, Message)> {
        self.events
            .iter()
            .filter_map(|(t, e)| match e {
                SessionEvent::Sent { message, .. } => Some((*t, *message)),
                _ => None,
            })
            .collect()
    }
}

pub fn all_modes() -> [LinkMode; 3] {
    [
        LinkMode::Api(ApiMode::Unescaped),
        LinkMode::Api(ApiMode::Escaped),
        LinkMode::Transparent,
    ]
}

/// Telemetry of an idle, stopped vehicle that last saw command `seq`.
pub fn idle_telemetry(seq: u16) -> Message {
    Message::Telemetry(ipmc_link::Telemetry {
        seq,
        supply_mv: 6000,
        applied: ipmc_link::Waveform::OFF,
        state: VehicleState::Stopped,
    })
}

/// Checks that the run ended on the pose timeout (1 s) one timeout after the last pose.
pub fn assert_pose_timeout(outcome: &Outcome, last_pose_s: f64) {
    match outcome.reason {
        StopReason::PoseTimeout { silent_s } => {
            assert!((1.0..1.05).contains(&silent_s), "{silent_s}")
        }
        ref other => panic!("{other:?}"),
    }
    assert!(
        (outcome.t_s - last_pose_s - 1.0).abs() < 0.05,
        "{} {last_pose_s}",
        outcome.t_s
    );
}
