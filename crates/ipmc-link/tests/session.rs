//! The drive session against the emulated vehicle over a fake transport, on a manual clock:
//! the safety behaviour of `ipmc drive` without hardware and without waiting.

mod common;

use common::{all_modes, assert_pose_timeout, idle_telemetry, sine, Rig, DT};
use ipmc_link::emulator::{RadioBridge, RadioIdentity};
use ipmc_link::transport::{fake_pair, FaultConfig};
use ipmc_link::xbee::ApiMode;
use ipmc_link::{
    LinkConfig, LinkMode, Message, PhaseName, RadioFamily, Session, SessionEvent, Setpoint,
    StopReason, SupervisorConfig, Transport, VehicleState, Warning,
};

#[test]
fn drives_the_vehicle_and_stops_it_at_the_end() {
    for mode in all_modes() {
        let mut rig = Rig::clean(mode);
        rig.session.set_setpoint(sine(3.0, 0.5)).unwrap();
        assert!(rig.run_until(3.0, |_| {}).is_none());
        assert_eq!(rig.session.phase(), PhaseName::Driving);
        assert_eq!(rig.firmware.state(), VehicleState::Driving);
        let w = rig.firmware.waveform();
        assert!((w.amplitude_v() - 3.0).abs() < 1e-3 && (w.bias_v() - 0.5).abs() < 1e-3);
        // Keepalives every 0.2 s: about 14 SetDrives in the 2.9 s after the handshake.
        let drives = rig
            .sent()
            .iter()
            .filter(|(_, m)| matches!(m, Message::SetDrive(_)))
            .count();
        assert!(
            (13..=16).contains(&drives),
            "{drives} SetDrive in 3 s ({mode:?})"
        );
        let stats = rig.session.stats();
        assert_eq!(stats.supervisor.acks_missed, 0);
        assert!(stats.supervisor.acks as usize >= drives);
        assert!(stats.supervisor.telemetry >= 10);

        let t = rig.t;
        rig.session.request_stop(t, StopReason::Completed);
        let outcome = rig.run_until(t + 1.0, |_| {}).expect("finished");
        assert_eq!(outcome.reason, StopReason::Completed);
        assert!(outcome.stop_confirmed);
        assert!(outcome.t_s - t < 0.05, "stop took {} s", outcome.t_s - t);
        assert_eq!(rig.firmware.state(), VehicleState::Stopped);
        assert_eq!(rig.firmware.output_v(rig.t), 0.0);
        let telemetry = rig.session.supervisor().last_telemetry().unwrap();
        assert!((telemetry.supply_v() - 6.0).abs() < 1e-9);
    }
}

#[test]
fn limits_are_enforced_before_anything_is_sent() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.session.set_setpoint(sine(2.0, 0.0)).unwrap();
    let err = rig
        .session
        .set_setpoint(sine(4.5, 0.0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("amplitude_v"), "{err}");
    assert!(rig.session.set_setpoint(sine(3.0, 1.5)).is_err());
    assert!(rig.session.set_setpoint(sine(f64::NAN, 0.0)).is_err());
    // A controller's output is saturated instead: bias kept, amplitude cut.
    let applied = rig.session.set_setpoint_clamped(Setpoint {
        amplitude_v: 9.0,
        bias_v: 0.8,
        frequency_hz: 2.0,
    });
    assert_eq!(applied.bias_v, 0.8);
    assert_eq!(applied.amplitude_v, 4.0);
    rig.run_until(1.0, |_| {});
    for (_, m) in rig.sent() {
        if let Message::SetDrive(c) = m {
            assert!(c.amplitude_v() <= 4.0 + 1e-3 && c.bias_v().abs() <= 1.0 + 1e-3);
        }
    }
    assert_eq!(rig.session.stats().supervisor.setpoints_rejected, 3);
}

#[test]
fn one_percent_corrupted_bytes_do_not_end_the_run() {
    let faults = FaultConfig {
        corrupt_byte_rate: 0.01,
        drop_write_rate: 0.0,
    };
    for mode in all_modes() {
        let mut rig = Rig::new(mode, faults, faults, SupervisorConfig::default());
        rig.session.set_setpoint(sine(3.5, 0.0)).unwrap();
        assert!(
            rig.run_until(20.0, |_| {}).is_none(),
            "{mode:?}: {:?}",
            rig.events.last()
        );
        assert_eq!(rig.firmware.state(), VehicleState::Driving);
        let stats = rig.session.stats();
        assert!(
            stats.codec.frames_rejected() + stats.undecodable_payloads > 10,
            "{stats:?}"
        );
        // About one round trip in three is hit at this rate (30-byte frames both ways).
        assert!(
            stats.supervisor.acks * 10 > stats.supervisor.commands_sent * 4,
            "{stats:?}"
        );
        let t = rig.t;
        rig.session.request_stop(t, StopReason::Completed);
        let outcome = rig.run_until(t + 2.0, |_| {}).unwrap();
        assert_eq!(outcome.reason, StopReason::Completed);
        assert!(outcome.stop_confirmed, "{mode:?}");
    }
}

#[test]
fn dropped_frames_are_retried_by_the_keepalive() {
    let faults = FaultConfig {
        corrupt_byte_rate: 0.0,
        drop_write_rate: 0.2,
    };
    let mut rig = Rig::new(
        LinkMode::Api(ApiMode::Escaped),
        faults,
        faults,
        SupervisorConfig::default(),
    );
    rig.session.set_setpoint(sine(2.5, 0.0)).unwrap();
    assert!(rig.run_until(15.0, |_| {}).is_none());
    let stats = rig.session.stats();
    assert!(stats.supervisor.acks_missed > 5, "{stats:?}");
    assert!(rig.control.counters(0).writes_dropped > 5);
    assert_eq!(rig.firmware.state(), VehicleState::Driving);
}

#[test]
fn a_stalled_link_ends_in_missing_acks_and_the_watchdog_stops_the_vehicle() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    rig.run_until(2.0, |_| {});
    rig.control.set_stalled(true);
    let outcome = rig.run_until(10.0, |_| {}).expect("finished");
    match outcome.reason {
        StopReason::MissingAcks { silent_s, unacked } => {
            assert!((2.0..2.4).contains(&silent_s), "{silent_s}");
            assert!(unacked >= 8, "{unacked}");
        }
        other => panic!("{other:?}"),
    }
    // Stop could not get through: ten attempts, then exit; the firmware had already cut the
    // output one second after the last command.
    assert!(!outcome.stop_confirmed);
    assert_eq!(outcome.stop_attempts, 10);
    assert!(
        (outcome.t_s - 2.0 - 2.0 - 1.0).abs() < 0.4,
        "{}",
        outcome.t_s
    );
    assert_eq!(rig.firmware.state(), VehicleState::WatchdogStopped);
    assert_eq!(rig.firmware.watchdog_trips(), 1);
}

#[test]
fn a_silent_vehicle_ends_in_missing_acks() {
    let mut rig = Rig::clean(LinkMode::Transparent);
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    let outcome = rig
        .run_until(10.0, |r| {
            if r.t >= 1.5 {
                r.vehicle_alive = false;
            }
        })
        .unwrap();
    assert_eq!(outcome.reason.code(), "missing_acks");
    assert!((3.5..4.8).contains(&outcome.t_s), "{}", outcome.t_s);
}

#[test]
fn a_silent_pose_source_stops_the_vehicle() {
    let config = SupervisorConfig {
        pose_timeout_s: Some(1.0),
        ..SupervisorConfig::default()
    };
    let mut rig = Rig::with_config(LinkMode::Api(ApiMode::Unescaped), config);
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    // A camera at 3 frames/s (ch 4.6) that stops at t = 3 s.
    let mut next_pose = 0.0;
    let mut last_pose = 0.0;
    let outcome = rig
        .run_until(10.0, |r| {
            if r.t < 3.0 && r.t >= next_pose {
                r.session.pose_received(r.t);
                last_pose = r.t;
                next_pose += 1.0 / 3.0;
            }
        })
        .unwrap();
    assert_pose_timeout(&outcome, last_pose);
    assert!(outcome.stop_confirmed);
    assert_eq!(rig.firmware.state(), VehicleState::Stopped);
}

#[test]
fn interrupt_sends_stop_first() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    rig.run_until(1.0, |_| {});
    let t = rig.t;
    rig.session.request_stop(t, StopReason::Interrupted);
    let outcome = rig.run_until(3.0, |_| {}).unwrap();
    assert_eq!(outcome.reason, StopReason::Interrupted);
    assert!(outcome.stop_confirmed);
    assert_eq!(outcome.stop_attempts, 1);
    let last = rig.vehicle_rx.last().unwrap().1;
    assert!(matches!(last, Message::Stop { .. }), "{last:?}");
}

#[test]
fn a_lost_port_is_reopened_with_backoff_and_the_vehicle_kept_stopped() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    rig.run_until(2.0, |_| {});
    rig.pull_port();
    let lost_at = rig.t;
    assert!(rig
        .run_until(6.0, |r| {
            if r.t >= 6.0 - 0.5 {
                r.control.set_connectable(true);
            }
        })
        .is_none());
    assert!(rig
        .events
        .iter()
        .any(|(_, e)| matches!(e, SessionEvent::LinkLost { .. })));
    // Backoff doubles from 0.25 s up to 2 s.
    let retries: Vec<f64> = rig
        .events
        .iter()
        .filter_map(|(_, e)| match e {
            SessionEvent::Warning(Warning::ReconnectFailed { retry_in_s, .. }) => Some(*retry_in_s),
            _ => None,
        })
        .collect();
    assert_eq!(&retries[..3], &[0.5, 1.0, 2.0], "{retries:?}");
    // While the port was gone the firmware watchdog held the fin at 0 V.
    assert_eq!(rig.firmware.watchdog_trips(), 1);
    // Run on: the port is back.
    rig.run_until(9.0, |_| {});
    let restored_at = rig
        .events
        .iter()
        .find(|(_, e)| matches!(e, SessionEvent::LinkRestored))
        .map(|(t, _)| *t)
        .expect("restored");
    assert!(restored_at > lost_at + 3.0);
    // The first thing the vehicle heard after the reconnect was a Stop.
    let first_after = rig
        .vehicle_rx
        .iter()
        .find(|(t, _)| *t >= restored_at)
        .unwrap()
        .1;
    assert!(
        matches!(first_after, Message::Stop { .. }),
        "{first_after:?}"
    );
    assert_eq!(rig.session.phase(), PhaseName::Driving);
    assert_eq!(rig.firmware.state(), VehicleState::Driving);
    assert_eq!(rig.session.stats().supervisor.reconnects, 1);
}

#[test]
fn a_port_that_stays_gone_ends_the_run() {
    let config = SupervisorConfig {
        reconnect_timeout_s: 1.5,
        ..SupervisorConfig::default()
    };
    let mut rig = Rig::with_config(LinkMode::Api(ApiMode::Escaped), config);
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    rig.run_until(1.0, |_| {});
    rig.pull_port();
    let outcome = rig.run_until(10.0, |_| {}).unwrap();
    match &outcome.reason {
        StopReason::PortLost { after_s, error } => {
            assert!((1.5..1.6).contains(after_s), "{after_s}");
            assert!(
                error.contains("unplugged") || error.contains("disconnected"),
                "{error}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(!outcome.stop_confirmed);
    // Ctrl-C while reconnecting ends at once.
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.run_until(1.0, |_| {});
    rig.pull_port();
    rig.run_until(1.5, |_| {});
    let t = rig.t;
    rig.session.request_stop(t, StopReason::Interrupted);
    let o = rig.run_until(2.0, |_| {}).unwrap();
    assert_eq!(o.reason, StopReason::Interrupted);
    assert!(o.t_s - t < 0.02);
}

#[test]
fn a_vehicle_fault_stops_the_run() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    let outcome = rig
        .run_until(5.0, |r| {
            if r.t >= 2.0 {
                r.firmware.set_supply_v(4.6);
            }
        })
        .unwrap();
    match outcome.reason {
        StopReason::VehicleFault { code, detail, .. } => {
            assert_eq!(code, 2);
            assert_eq!(detail, 4600);
        }
        other => panic!("{other:?}"),
    }
    assert!(outcome.stop_confirmed);
    assert_eq!(rig.firmware.output_v(rig.t), 0.0);
}

#[test]
fn an_unanswered_handshake_is_reported() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    rig.vehicle_alive = false;
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    let outcome = rig.run_until(10.0, |_| {}).unwrap();
    assert_eq!(outcome.reason.code(), "vehicle_not_responding");
    assert!(outcome.reason.to_string().contains("did not answer a ping"));
    // Nothing but Pings and Stops went out: no drive command before the vehicle answered.
    assert!(rig
        .sent()
        .iter()
        .all(|(_, m)| matches!(m, Message::Ping { .. } | Message::Stop { .. })));
    // The radio itself answered with delivery reports all along.
    assert!(rig
        .events
        .iter()
        .any(|(_, e)| matches!(e, SessionEvent::Delivery { ok: true, .. })));
}

#[test]
fn radio_queries_are_answered() {
    let mut rig = Rig::clean(LinkMode::Api(ApiMode::Escaped));
    let id = rig.session.query_radio(*b"AP").unwrap();
    rig.run_until(0.1, |_| {});
    let ap = rig.events.iter().find_map(|(_, e)| match e {
        SessionEvent::RadioFrame {
            frame: ipmc_link::xbee::Frame::AtResponse(r),
        } if r.frame_id == id => Some(r.data.clone()),
        _ => None,
    });
    assert_eq!(ap, Some(vec![2]));
}

#[test]
fn the_pose_timeout_applies_while_the_port_is_reconnecting() {
    let config = SupervisorConfig {
        pose_timeout_s: Some(1.0),
        reconnect_timeout_s: 30.0,
        ..SupervisorConfig::default()
    };
    let mut rig = Rig::with_config(LinkMode::Api(ApiMode::Escaped), config);
    rig.session.set_setpoint(sine(3.0, 0.0)).unwrap();
    let mut last_pose = 0.0;
    // Poses until t = 2 s; the port is pulled at 1.5 s and stays gone.
    let outcome = rig
        .run_until(20.0, |r| {
            if r.t < 2.0 {
                r.session.pose_received(r.t);
                last_pose = r.t;
            }
            if (r.t - 1.5).abs() < DT / 2.0 {
                r.pull_port();
            }
        })
        .expect("the run ends long before the 30 s reconnect timeout");
    assert_pose_timeout(&outcome, last_pose);
    // Nothing can be sent on a lost port: the vehicle's watchdog stopped it.
    assert!(!outcome.stop_confirmed);
}

#[test]
fn bytes_waiting_on_open_and_telemetry_of_an_earlier_run_are_ignored() {
    let link = LinkConfig::new(LinkMode::Api(ApiMode::Escaped), RadioFamily::Zigbee);
    let (pc_end, mut vehicle_end, _control, connector) =
        fake_pair("fake-xbee", FaultConfig::NONE, FaultConfig::NONE, 7);
    let mut bridge = RadioBridge::new(link, RadioIdentity::default());
    // An earlier run ended at command #157; the vehicle kept reporting it while idle.
    let stale = idle_telemetry(157);
    let queued = bridge.to_pc(&stale.to_bytes());
    for _ in 0..20 {
        vehicle_end.write_all(&queued).unwrap();
    }
    let mut session =
        Session::new(connector, pc_end, link, SupervisorConfig::default(), 0.0).unwrap();
    assert_eq!(
        session.stats().stale_bytes_discarded,
        20 * queued.len() as u64
    );
    // One more in flight after the open: decoded, but not this run's.
    vehicle_end.write_all(&queued).unwrap();
    let events = session.step(0.01);
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, SessionEvent::Received { .. })),
        "{events:?}"
    );
    assert_eq!(session.stats().stale_telemetry, 1);
    assert_eq!(session.stats().supervisor.telemetry, 0);
    assert!(session.supervisor().last_telemetry().is_none());
    // The vehicle's own "no command yet" (0) and this run's numbers are kept.
    let fresh = idle_telemetry(0);
    vehicle_end
        .write_all(&bridge.to_pc(&fresh.to_bytes()))
        .unwrap();
    session.step(0.02);
    assert_eq!(session.stats().supervisor.telemetry, 1);
    assert!(session.supervisor().is_own_seq(1));
    assert!(!session.supervisor().is_own_seq(157));
}

#[test]
fn warnings_read_as_sentences() {
    let w = Warning::ReconnectFailed {
        error: "No such file or directory".into(),
        retry_in_s: 0.5,
    };
    assert_eq!(
        w.to_string(),
        "reopening the port failed (No such file or directory); retrying in 0.50 s"
    );
    assert!(!w.to_string().contains('{'));
}
