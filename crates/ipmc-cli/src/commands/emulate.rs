//! `ipmc emulate`: a vehicle on a serial port or a pseudo-terminal, for driving without
//! hardware.
//!
//! The emulator stands in for the PC's XBee, the air, the vehicle's XBee and the vehicle: it
//! answers transmit requests and AT commands like the local radio, hands payloads to the
//! emulated ATmega firmware of `ipmc_link::emulator` (acks, 1 s watchdog, 8-bit PWM sine), feeds
//! the firmware's output voltage to the vehicle physics, and publishes camera poses at 3
//! frames/s (ch 4.6) with configurable noise to a UDP address, so that
//! `ipmc drive --pose udp:...` runs end to end on one machine. Faults can be injected on the
//! serial side (corrupted bytes, dropped frames) and into the pose stream (a stall).
//!
//! The physics sits behind [`VehiclePhysics`]: `--physics model` is the vehicle of
//! `ipmc-model` (eq 4.16) built from the scenario, `--physics surrogate` the seed's identified
//! linear plant (eq 6.2 and 6.5), which is fast and deterministic.

mod model;
mod surrogate;

use std::io::{IsTerminal, Write};
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Context};
use ipmc_link::emulator::{Firmware, FirmwareConfig, RadioBridge, RadioIdentity};
use ipmc_link::transport::{
    FaultConfig, FaultyTransport, SerialConfig, SerialTransport, SplitMix64,
};
use ipmc_link::{
    Clock, LinkConfig, LinkMode, Message, MonotonicClock, RadioFamily, Transport, VehicleState,
    Waveform,
};

use self::model::ModelPhysics;
use self::surrogate::SeedLinearSurrogate;

const AFTER_HELP: &str = "\
Examples:
  ipmc emulate --pty --pose-udp 127.0.0.1:5005
      prints `PTY /dev/pts/N`; then in another terminal:
      ipmc drive scenarios/vehicle-4v.yaml --port /dev/pts/N --pose udp:127.0.0.1:5005
  ipmc emulate --port /dev/ttyUSB1 --api 1 scenarios/autonomous-6v.yaml --out vehicle.csv
  ipmc emulate --pty --physics surrogate --corrupt-rate 0.01 --drop-rate 0.05 --pose-stall-after 10

The emulator speaks the vehicle protocol of docs/protocol.md with the firmware's behaviour:
every command acknowledged, a 1 s watchdog (--watchdog), telemetry every 0.2 s, and the fin
driven by an 8-bit PWM approximation of the commanded sine from a --supply volt battery.
It runs until Ctrl-C or --duration.";

/// Options of `ipmc emulate`.
#[derive(Debug, clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// Scenario whose `model:` is the emulated vehicle (default: the autonomous vehicle of
    /// Table 4.4); its `input:` is ignored, the drive comes over the link.
    pub scenario: Option<PathBuf>,
    /// Create a pseudo-terminal pair and print the path to open with `ipmc drive --port`.
    #[arg(long, conflicts_with = "port", required_unless_present = "port")]
    pub pty: bool,
    /// Serial port to serve (e.g. one end of a null-modem cable or a socat pair).
    #[arg(long)]
    pub port: Option<String>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = 9600)]
    pub baud: u32,
    /// API mode the PC side speaks: 1, 2 or transparent.
    #[arg(long, default_value = "2", value_parser = parse_api)]
    pub api: LinkMode,
    /// Radio family: zigbee (0x10/0x90) or 802.15.4 (0x00/0x80).
    #[arg(long, default_value = "zigbee", value_parser = parse_radio)]
    pub radio: RadioFamily,
    /// Vehicle physics: model (ipmc-model, eq 4.16) or surrogate (eq 6.2/6.5).
    #[arg(long, default_value = "model", value_parser = ["model", "surrogate"])]
    pub physics: String,
    /// Publish camera poses `t_s, x_m, y_m, heading_rad` as UDP datagrams to this address.
    #[arg(long)]
    pub pose_udp: Option<SocketAddr>,
    /// Camera frame rate, Hz (ch 4.6: 3 frames/s).
    #[arg(long, default_value_t = 3.0)]
    pub pose_rate: f64,
    /// Standard deviation of the position noise, m (LED centroid jitter).
    #[arg(long, default_value_t = 0.0005)]
    pub pose_noise: f64,
    /// Standard deviation of the heading noise, degrees.
    #[arg(long, default_value_t = 0.5)]
    pub heading_noise_deg: f64,
    /// Stop publishing poses after this many seconds (a stalled tracker).
    #[arg(long)]
    pub pose_stall_after: Option<f64>,
    /// Probability that a byte on the serial side is corrupted, both ways (e.g. 0.01).
    #[arg(long, default_value_t = 0.0)]
    pub corrupt_rate: f64,
    /// Probability that a whole frame is dropped, both ways.
    #[arg(long, default_value_t = 0.0)]
    pub drop_rate: f64,
    /// Seed of the fault and noise generators.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Firmware watchdog, s.
    #[arg(long, default_value_t = 1.0)]
    pub watchdog: f64,
    /// Battery voltage, V (the seed's vehicle: two 3 V batteries).
    #[arg(long, default_value_t = 6.0)]
    pub supply: f64,
    /// Exit after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Write the vehicle's state at 20 Hz to this CSV (t_s, x_m, y_m, heading_rad, speed_mps,
    /// voltage_v, amplitude_v, bias_v, frequency_hz, state, watchdog_trips).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn parse_api(s: &str) -> Result<LinkMode, String> {
    LinkMode::parse_cli(s).ok_or_else(|| format!("`{s}`: use 1, 2 or transparent"))
}

fn parse_radio(s: &str) -> Result<RadioFamily, String> {
    RadioFamily::parse_cli(s).ok_or_else(|| format!("`{s}`: use zigbee, digimesh or 802.15.4"))
}

/// The vehicle's state as the physics reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhysicsState {
    /// Time, s.
    pub t_s: f64,
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
    /// Heading, rad.
    pub heading_rad: f64,
    /// Speed of the centre of mass (eq 5.1), m/s.
    pub speed_mps: f64,
    /// Fin voltage, V.
    pub voltage_v: f64,
}

/// The emulated vehicle's physics, driven by the firmware's output voltage.
pub trait VehiclePhysics {
    /// Advances to `t_s` with the firmware's current output.
    fn advance_to(&mut self, t_s: f64, firmware: &Firmware) -> anyhow::Result<()>;
    /// The firmware's waveform changed at the current time.
    fn drive_changed(&mut self, firmware: &Firmware);
    /// The current state.
    fn state(&self) -> PhysicsState;
    /// A description for the log.
    fn name(&self) -> String;
}

/// Publishes noisy camera poses over UDP.
struct Camera {
    socket: UdpSocket,
    to: SocketAddr,
    period_s: f64,
    next_s: f64,
    noise_m: f64,
    heading_noise_rad: f64,
    stall_after_s: Option<f64>,
    rng: SplitMix64,
    frames: u64,
}

impl Camera {
    fn publish(&mut self, now: f64, s: &PhysicsState) {
        if now < self.next_s {
            return;
        }
        self.next_s += self.period_s;
        if self.next_s < now {
            self.next_s = now + self.period_s;
        }
        if self.stall_after_s.is_some_and(|t| now >= t) {
            return;
        }
        let x = s.x_m + self.noise_m * self.rng.next_gaussian();
        let y = s.y_m + self.noise_m * self.rng.next_gaussian();
        let h = s.heading_rad + self.heading_noise_rad * self.rng.next_gaussian();
        let line = format!("{now:.4}, {x:.6}, {y:.6}, {h:.6}\n");
        // A tracker that cannot deliver drops the frame, like a camera would.
        if self.socket.send_to(line.as_bytes(), self.to).is_ok() {
            self.frames += 1;
        }
    }
}

/// The physics, the camera and the state log, advanced in real time on their own thread.
struct PhysicsThread {
    physics: Box<dyn VehiclePhysics + Send>,
    firmware: Firmware,
    updates: Receiver<(f64, Firmware)>,
    camera: Option<Camera>,
    table_path: Option<PathBuf>,
    stop: Arc<AtomicBool>,
    tty: bool,
}

impl PhysicsThread {
    /// Runs until stopped; returns the final state and the camera's frame count.
    fn run(
        mut self,
        clock: MonotonicClock,
    ) -> anyhow::Result<(PhysicsState, Option<(u64, SocketAddr)>)> {
        let mut table = match &self.table_path {
            Some(p) => Some(crate::table::TableWriter::create_with_comments(
                p,
                &[
                    &format!(
                        "ipmc {} emulate: {}",
                        env!("CARGO_PKG_VERSION"),
                        self.physics.name()
                    ),
                    "state: 0 stopped, 1 driving, 2 watchdog-stopped, 3 faulted",
                ],
                &[
                    "t_s",
                    "x_m",
                    "y_m",
                    "heading_rad",
                    "speed_mps",
                    "voltage_v",
                    "amplitude_v",
                    "bias_v",
                    "frequency_hz",
                    "state",
                    "watchdog_trips",
                ],
            )?),
            None => None,
        };
        let mut next_row_s = 0.0;
        let mut next_status_s = 0.0;
        let mut behind_warned = false;
        let result = loop {
            if self.stop.load(Ordering::SeqCst) {
                break Ok(());
            }
            let now = clock.now_s();
            // Apply the drive changes in order, each at its own time.
            let mut failure = None;
            while let Ok((t, fw)) = self.updates.try_recv() {
                if let Err(e) = self.physics.advance_to(t, &self.firmware) {
                    failure = Some(e);
                    break;
                }
                self.firmware = fw;
                self.physics.drive_changed(&self.firmware);
            }
            if let Some(e) = failure {
                break Err(e);
            }
            if let Err(e) = self.physics.advance_to(now, &self.firmware) {
                break Err(e);
            }
            let lag = clock.now_s() - now;
            if lag > 0.5 && !behind_warned {
                behind_warned = true;
                eprintln!(
                    "warning: the {} needed {lag:.2} s for one step and falls behind real time; poses will lag (use --physics surrogate)",
                    self.physics.name()
                );
            }
            let state = self.physics.state();
            if let Some(c) = self.camera.as_mut() {
                c.publish(now, &state);
            }
            if let Some(t) = table.as_mut() {
                if now >= next_row_s {
                    next_row_s = now + 0.05;
                    let w = self.firmware.waveform();
                    if let Err(e) = t.write_row(&[
                        now,
                        state.x_m,
                        state.y_m,
                        state.heading_rad,
                        state.speed_mps,
                        state.voltage_v,
                        w.amplitude_v(),
                        w.bias_v(),
                        w.frequency_hz(),
                        f64::from(self.firmware.state().code()),
                        self.firmware.watchdog_trips() as f64,
                    ]) {
                        break Err(e.into());
                    }
                    if t.rows() % 20 == 0 {
                        let _ = t.flush();
                    }
                }
            }
            if self.tty && now >= next_status_s {
                next_status_s = now + 0.5;
                let w = self.firmware.waveform();
                eprint!(
                    "\r\x1b[2K{now:7.1} s {} A={:.2} B={:+.2} f={:.2} | x={:.3} y={:.3} m heading {:.1} deg | {:.2} mm/s",
                    self.firmware.state().name(),
                    w.amplitude_v(),
                    w.bias_v(),
                    w.frequency_hz(),
                    state.x_m,
                    state.y_m,
                    state.heading_rad.to_degrees(),
                    state.speed_mps * 1e3
                );
                let _ = std::io::stderr().flush();
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        if self.tty {
            eprintln!();
        }
        if let Some(t) = table.take() {
            t.finish()?;
        }
        if let Err(e) = result {
            // Make the serial loop end too.
            self.stop.store(true, Ordering::SeqCst);
            return Err(e);
        }
        Ok((self.physics.state(), self.camera.map(|c| (c.frames, c.to))))
    }
}

/// Runs `ipmc emulate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    for (name, v) in [
        ("--corrupt-rate", args.corrupt_rate),
        ("--drop-rate", args.drop_rate),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(anyhow!("{name} {v}: must be a probability between 0 and 1"));
        }
    }
    if !(args.pose_rate > 0.0 && args.pose_rate.is_finite()) {
        return Err(anyhow!(
            "--pose-rate {}: must be a positive frame rate in Hz",
            args.pose_rate
        ));
    }
    let firmware_config = FirmwareConfig {
        watchdog_s: args.watchdog,
        supply_v: args.supply,
        low_supply_v: FirmwareConfig::default()
            .low_supply_v
            .min(args.supply * 0.8),
        ..FirmwareConfig::default()
    };
    firmware_config.validate().context("--watchdog/--supply")?;

    // The vehicle.
    let (model, solver) = match &args.scenario {
        Some(path) => {
            let s = crate::scenario::load(Some(path), &[])?;
            (s.model, s.file.solver)
        }
        None => (ipmc_model::Preset::Autonomous.config(), Default::default()),
    };

    // The port.
    let mut pty_slave = None;
    let transport: SerialTransport = if args.pty {
        let (master, slave) =
            serialport::TTYPort::pair().context("creating a pseudo-terminal pair")?;
        let name = serialport::SerialPort::name(&slave)
            .ok_or_else(|| anyhow!("the pseudo-terminal has no name"))?;
        println!("PTY {name}");
        std::io::stdout().flush().ok();
        // Keep the slave open so the master never sees a hang-up while `drive` reconnects.
        pty_slave = Some(slave);
        SerialTransport::from_port(
            Box::new(master),
            format!("pty master of {name}"),
            Duration::from_millis(5),
        )
    } else {
        let path = args.port.clone().unwrap_or_default();
        let mut cfg = SerialConfig::new(path, args.baud);
        cfg.read_timeout = Duration::from_millis(5);
        SerialTransport::open(&cfg)?
    };
    // Nobody may be reading the other end yet (or any more): lose replies rather than stall.
    let mut transport = transport;
    transport.set_write_timeout(Duration::from_millis(5));
    let faults = FaultConfig {
        corrupt_byte_rate: args.corrupt_rate,
        drop_write_rate: args.drop_rate,
    };
    let mut port = FaultyTransport::new(transport, faults, faults, args.seed);

    let clock = MonotonicClock::new();
    let mut firmware = Firmware::new(firmware_config, 0.0)?;
    let physics: Box<dyn VehiclePhysics + Send> = match args.physics.as_str() {
        "surrogate" => Box::new(SeedLinearSurrogate::new(0.0)),
        _ => Box::new(ModelPhysics::new(&model, &solver, &firmware, args.supply)?),
    };
    let link = LinkConfig::new(args.api, args.radio);
    let mut bridge = RadioBridge::new(link, RadioIdentity::default());

    let camera = match args.pose_udp {
        Some(to) => Some(Camera {
            socket: UdpSocket::bind(if to.is_ipv4() {
                "127.0.0.1:0"
            } else {
                "[::1]:0"
            })
            .or_else(|_| UdpSocket::bind("0.0.0.0:0"))
            .context("opening the pose socket")?,
            to,
            period_s: 1.0 / args.pose_rate,
            next_s: 0.0,
            noise_m: args.pose_noise.max(0.0),
            heading_noise_rad: args.heading_noise_deg.max(0.0).to_radians(),
            stall_after_s: args.pose_stall_after,
            rng: SplitMix64::new(args.seed ^ 0xCA3E_5A11),
            frames: 0,
        }),
        None => None,
    };

    // The state log is written by the physics thread; check now that the file can be made.
    if let Some(p) = &args.out {
        std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?;
    }

    // Ctrl-C ends the emulation; a separate flag lets the physics thread end the serial loop.
    let interrupted = crate::shutdown::install();
    let stop = Arc::new(AtomicBool::new(false));
    let tty = std::io::stderr().is_terminal();
    eprintln!(
        "ipmc emulate: {} on {} (api {}, {:?}); watchdog {} s, supply {} V",
        physics.name(),
        port.name(),
        args.api.cli_name(),
        args.radio,
        args.watchdog,
        args.supply
    );

    // The physics runs in its own thread, so a slow model delays the poses but never the
    // firmware's answers on the serial port.
    let (updates_tx, updates_rx) = mpsc::channel::<(f64, Firmware)>();
    let world = PhysicsThread {
        physics,
        firmware: firmware.clone(),
        updates: updates_rx,
        camera,
        table_path: args.out.clone(),
        stop: stop.clone(),
        tty,
    };
    let physics_thread = std::thread::Builder::new()
        .name("physics".into())
        .spawn(move || world.run(clock))
        .context("starting the physics thread")?;

    let mut buf = [0u8; 512];
    let mut last_drive: (Waveform, VehicleState) = (firmware.waveform(), firmware.state());
    let mut commands = 0u64;
    let result: anyhow::Result<()> = loop {
        let now = clock.now_s();
        if interrupted.load(Ordering::SeqCst)
            || stop.load(Ordering::SeqCst)
            || args.duration.is_some_and(|d| now >= d)
            || physics_thread.is_finished()
        {
            break Ok(());
        }
        let n = match port.read(&mut buf) {
            Ok(n) => n,
            Err(e) => break Err(anyhow!(e)),
        };
        let out = bridge.from_pc(&buf[..n]);
        // One write per frame, so that dropped frames are dropped one at a time.
        let mut replies = Vec::new();
        if !out.to_pc.is_empty() {
            replies.push(out.to_pc);
        }
        for payload in out.to_vehicle {
            commands += 1;
            for m in firmware.handle_payload(now, &payload) {
                replies.push(bridge.to_pc(&m.to_bytes()));
            }
        }
        for m in firmware.poll(now) {
            if let Message::Fault { code, detail } = m {
                eprintln!(
                    "[{now:8.2} s] firmware fault: {} (detail {detail})",
                    code.name()
                );
            }
            replies.push(bridge.to_pc(&m.to_bytes()));
        }
        let mut lost = None;
        for r in replies {
            if let Err(e) = port.write_all(&r) {
                if e.is_disconnect() {
                    lost = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = lost {
            break Err(anyhow!(e));
        }
        let drive = (firmware.waveform(), firmware.state());
        if drive != last_drive {
            last_drive = drive;
            if updates_tx.send((now, firmware.clone())).is_err() {
                // The physics thread ended (an error); its result is reported below.
                break Ok(());
            }
        }
    };
    stop.store(true, Ordering::SeqCst);
    drop(updates_tx);
    let physics_result = physics_thread
        .join()
        .map_err(|_| anyhow!("the physics thread panicked"))?;
    drop(pty_slave);
    result?;
    let (s, poses) = physics_result?;
    let (out_faults, in_faults) = port.counters();
    println!(
        "ipmc emulate: {:.1} s, {commands} payloads, {} watchdog trips, {} bad commands; vehicle at x = {:.4} m, y = {:.4} m, {:.2} mm/s",
        s.t_s,
        firmware.watchdog_trips(),
        firmware.bad_commands(),
        s.x_m,
        s.y_m,
        s.speed_mps * 1e3
    );
    if faults.is_active() {
        println!(
            "  injected: {} + {} bytes corrupted, {} + {} frames dropped (out + in)",
            out_faults.bytes_corrupted,
            in_faults.bytes_corrupted,
            out_faults.writes_dropped,
            in_faults.writes_dropped
        );
    }
    if let Some((frames, to)) = poses {
        println!("  {frames} poses published to {to}");
    }
    Ok(ExitCode::SUCCESS)
}
