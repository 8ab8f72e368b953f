//! Where the fin's mean thrust comes from in the seed's resistive model (eq 4.10-4.13), and
//! why a fin on a yaw-locked or heavy head makes drag: the force decomposition of
//! docs/model.md, "Thrust of a resistive fin".
//!
//! The chain of evidence, each a test:
//! 1. Known answer (Taylor's resistive theory): a prescribed wave running from root to tip
//!    pushes the body forward, the same wave running to the root pushes it backward, and a
//!    standing wave makes no mean force, computed with the model's own resistive law.
//! 2. The same through the model's kinematics (large-deflection elements, the vehicle's
//!    backward-pointing frame): no projection turns thrust into drag.
//! 3. The strip clamped in still water and driven by its own moment (the body held fixed)
//!    moves with its tip LEADING its root: a uniform moment is a couple at the free end,
//!    the water's drag loads the strip most near the tip and bends the root back against
//!    the moment, late. The wave runs toward the root and the normal force drags.
//! 4. On a free head the yaw recoil turns the clamp against the fin; the wave then runs to
//!    the tip and the fin makes thrust. A yaw-locked head, or the autonomous vehicle's
//!    heavy one, recoils too little and the vehicle swims tail first.
//! 5. The seed's eq 4.9 (no velocity-product terms) violates momentum: in air, with no
//!    water at all, the flapping vehicle propels itself.

use std::f64::consts::PI;
use std::sync::Arc;

use ipmc_model::beam::{BeamKinematics, Layout};
use ipmc_model::effects::{BuildContext, EffectConfig, ReactiveThrust};
use ipmc_model::hydro::{resistive_force, FinCoefficients};
use ipmc_model::math::Vec2;
use ipmc_model::sim::Simulator;
use ipmc_model::solver::SolverOptions;
use ipmc_model::{HydroParams, InputConfig, Medium, ModelConfig, ModelKind, Preset};

const RHO_W: f64 = 1000.0;
const WIDTH_M: f64 = 0.011;
const LENGTH_M: f64 = 0.043;
const OMEGA: f64 = 2.0 * PI * 2.0;

/// Mean forward force, N, of a fin's resistive forces over one period, split into the
/// normal and the tangential parts. `points(t, visit)` calls `visit(velocity, tangent,
/// weight_m)` for every point of the fin at time `t`; forward is `forward`.
fn mean_force(forward: Vec2, points: impl Fn(f64, &mut dyn FnMut(Vec2, Vec2, f64))) -> (f64, f64) {
    let c = FinCoefficients::new(&HydroParams::default());
    let nt = 400;
    let period = 2.0 * PI / OMEGA;
    let (mut normal, mut tangential) = (0.0, 0.0);
    for it in 0..nt {
        let t = period * it as f64 / nt as f64;
        points(t, &mut |v, tangent, w| {
            let f = resistive_force(&c, RHO_W, WIDTH_M, v, tangent);
            let ft = f.dot(&tangent) * tangent;
            normal += w * (f - ft).dot(&forward) / nt as f64;
            tangential += w * ft.dot(&forward) / nt as f64;
        });
    }
    (normal, tangential)
}

/// Known answer: `w(s, t) = A (s/L) cos(omega t - k s)` on a fin pointing backwards (-x)
/// from a root at rest, small-slope kinematics. Thrust needs the wave to run to the tip.
#[test]
fn resistive_fin_thrust_follows_the_wave_direction() {
    let amp = 0.01;
    let thrust = |k: f64| {
        mean_force(Vec2::new(1.0, 0.0), |t, visit| {
            let ns = 200;
            for is in 0..ns {
                let s = LENGTH_M * (is as f64 + 0.5) / ns as f64;
                let ph = OMEGA * t - k * s;
                let env = s / LENGTH_M;
                let ws = amp * (ph.cos() / LENGTH_M + env * k * ph.sin());
                let wt = -amp * env * OMEGA * ph.sin();
                visit(
                    Vec2::new(0.0, wt),
                    Vec2::new(-1.0, ws).normalize(),
                    LENGTH_M / ns as f64,
                );
            }
        })
    };
    let k = PI / LENGTH_M; // half a wavelength on the fin
    let (to_tip, _) = thrust(k);
    let (to_root, _) = thrust(-k);
    let (standing, _) = thrust(0.0);
    println!(
        "wave to the tip {to_tip:.3e} N, to the root {to_root:.3e} N, standing {standing:.3e} N"
    );
    assert!(to_tip > 1e-5 && to_root < -1e-5, "{to_tip} {to_root}");
    assert!((to_tip + to_root).abs() < 1e-9 * to_tip);
    assert!(standing.abs() < 1e-9 * to_tip);
}

/// The same answer through `BeamKinematics` (large deflection, local element frames) on
/// both layouts: the strip clamped along +x (forward is -x) and the vehicle's fin behind a
/// head held at rest heading +x (its first frame at `Phi_1 + pi`, forward +x). Each
/// element is an arc of curvature `K cos(omega t - j delta)`; `delta > 0` makes the tip
/// lag.
#[test]
fn model_kinematics_carry_the_wave_direction_into_the_thrust() {
    for layout in [
        Layout::Clamped,
        Layout::Vehicle {
            fin_offset_m: 0.035,
        },
    ] {
        let n = 4;
        let kin = BeamKinematics::uniform(layout, LENGTH_M, n, 4);
        let le = LENGTH_M / n as f64;
        let h = layout.head_dofs();
        let forward = match layout {
            Layout::Clamped => Vec2::new(-1.0, 0.0),
            Layout::Vehicle { .. } => Vec2::new(1.0, 0.0),
        };
        let thrust = |delta: f64| {
            mean_force(forward, |t, visit| {
                let mut q = vec![0.0; kin.dofs()];
                let mut qd = vec![0.0; kin.dofs()];
                for j in 0..n {
                    let ph = OMEGA * t - j as f64 * delta;
                    let (kappa, kappa_t) = (12.0 * ph.cos(), -12.0 * OMEGA * ph.sin());
                    q[h + 2 * j] = kappa * le * le / 2.0;
                    q[h + 2 * j + 1] = kappa * le;
                    qd[h + 2 * j] = kappa_t * le * le / 2.0;
                    qd[h + 2 * j + 1] = kappa_t * le;
                }
                let mut s = kin.scratch();
                kin.for_each_point(
                    &q,
                    &qd,
                    &mut s,
                    |p, _| visit(p.velocity, p.tangent, p.weight_m),
                    None,
                );
            })
        };
        let (lag, lag_t) = thrust(0.3);
        let (lead, lead_t) = thrust(-0.3);
        let (standing, standing_t) = thrust(0.0);
        println!(
            "{layout:?}: tip lagging {lag:+.3e} (tangential {lag_t:+.1e}) N, leading {lead:+.3e} \
             ({lead_t:+.1e}) N, standing {standing:+.1e} ({standing_t:+.1e}) N"
        );
        assert!(lag > 0.0 && lead < 0.0, "{layout:?}: {lag} {lead}");
        assert!(standing.abs() < 1e-9 * lag && standing_t.abs() < 1e-9 * lag);
    }
}

/// The fin over the last drive periods of a run: mean forward force of its normal and
/// tangential parts (N), and how far (rad) the tip's lateral motion leads the first
/// interior node's at the drive frequency (positive: the tip moves first, the wave runs to
/// the root). Forward is -x for the clamped strip, the heading for a vehicle.
struct CycleForces {
    normal_n: f64,
    tangential_n: f64,
    tip_lead_rad: f64,
    x_m: f64,
}

fn cycle_forces(
    config: &ModelConfig,
    effects: Vec<EffectConfig>,
    amplitude_v: f64,
    settle_s: f64,
) -> CycleForces {
    let f_hz = OMEGA / (2.0 * PI);
    let input = Arc::new(InputConfig::sine(amplitude_v, 0.0, f_hz));
    let solver = SolverOptions {
        rtol: 1e-6,
        ..SolverOptions::default()
    };
    let ctx = BuildContext {
        model: config,
        horizon_s: settle_s + 1.0,
    };
    let effects = effects.iter().map(|e| e.build(&ctx).unwrap()).collect();
    let mut sim = Simulator::new(config, effects, &solver, input).unwrap();
    sim.advance_to(settle_s).unwrap();
    let c = FinCoefficients::new(&config.hydro);
    let kin = sim.model().kinematics().clone();
    let mut scratch = kin.scratch();
    let nd = kin.dofs();
    let steps = 400; // two periods
    let dt = 2.0 / (f_hz * steps as f64);
    let (mut normal, mut tangential) = (0.0, 0.0);
    let nodes = kin.n_elements() + 1;
    let mut fourier = vec![Vec2::zeros(); nodes];
    for k in 1..=steps {
        let t = settle_s + k as f64 * dt;
        sim.advance_to(t).unwrap();
        let y = sim.state().to_vec();
        let (q, qd) = (&y[..nd], &y[nd..2 * nd]);
        let (forward, lateral) = match config.kind {
            ModelKind::Cantilever => (Vec2::new(-1.0, 0.0), Vec2::new(0.0, 1.0)),
            ModelKind::Vehicle => (
                Vec2::new(q[2].cos(), q[2].sin()),
                Vec2::new(-q[2].sin(), q[2].cos()),
            ),
        };
        let mut node_pos = vec![Vec2::zeros(); nodes];
        kin.for_each_point(
            q,
            qd,
            &mut scratch,
            |p, _| {
                let f = resistive_force(
                    &c,
                    config.hydro.water_density_kg_m3,
                    config.fin.width_m,
                    p.velocity,
                    p.tangent,
                );
                let ft = f.dot(&p.tangent) * p.tangent;
                normal += p.weight_m * (f - ft).dot(&forward) / steps as f64;
                tangential += p.weight_m * ft.dot(&forward) / steps as f64;
            },
            Some(&mut |i: usize, r: Vec2| node_pos[i] = r),
        );
        let wt = OMEGA * t;
        for (acc, r) in fourier.iter_mut().zip(&node_pos) {
            let w = r.dot(&lateral);
            *acc += w * Vec2::new(wt.cos(), wt.sin());
        }
    }
    // `w = a cos(omega t - lag)`: the Fourier pair's angle is the lag.
    let lag = |a: Vec2| a.y.atan2(a.x);
    let lead = lag(fourier[1]) - lag(fourier[nodes - 1]);
    CycleForces {
        normal_n: normal,
        tangential_n: tangential,
        tip_lead_rad: (lead + PI).rem_euclid(2.0 * PI) - PI,
        x_m: sim.state()[0],
    }
}

fn report(label: &str, f: &CycleForces) {
    println!(
        "{label}: normal {:+.3e} N, tangential {:+.3e} N, tip leads by {:+.3} rad, x {:+.4} m",
        f.normal_n, f.tangential_n, f.tip_lead_rad, f.x_m
    );
}

/// The body held fixed: the strip clamped in still water (4 elements, the vehicle's fin
/// and electrics) at 2 and 4 V, 2 Hz. Measured: the tip leads the first interior node by
/// 0.208 / 0.336 rad, the normal force is -2.2e-6 / -1.9e-5 N (drag), the tangential
/// +2e-9 / +3e-8 N.
#[test]
fn clamped_fin_in_still_water_makes_drag_because_its_tip_leads() {
    let clamped = ModelConfig {
        kind: ModelKind::Cantilever,
        medium: Some(Medium::Water),
        elements: 4,
        ..ModelConfig::default()
    };
    for (a, lead) in [(2.0, 0.208), (4.0, 0.336)] {
        let f = cycle_forces(&clamped, vec![], a, 8.0);
        report(&format!("clamped in water, {a} V"), &f);
        assert!((f.tip_lead_rad - lead).abs() < 0.03, "{}", f.tip_lead_rad);
        assert!(f.normal_n < 0.0 && f.tangential_n.abs() < 0.01 * f.normal_n.abs());
    }
}

/// The tethered vehicle at 4 V: with its head free to yaw the wave runs to the tip (the
/// tip lags the first interior node by 1.01 rad) and the fin makes +3.0e-5 N of thrust
/// (x +0.146 m after 21 s); with the head's yaw locked (1e-2 kg m^2) the tip leads by 0.16
/// rad, the fin drags (-1.2e-5 N) and the vehicle has gone -0.101 m. Regression test for the finding that the locked vehicle
/// swims backwards: it is the resistive model's answer, not a sign slip (the tests above).
#[test]
fn yaw_locked_vehicle_swims_backwards_in_the_resistive_model() {
    let free = cycle_forces(&ModelConfig::default(), vec![], 4.0, 20.0);
    report("free vehicle, 4 V", &free);
    let mut locked = ModelConfig::default();
    locked.head.yaw_inertia_kgm2 = Some(1e-2);
    let locked = cycle_forces(&locked, vec![], 4.0, 20.0);
    report("yaw-locked vehicle, 4 V", &locked);
    assert!(free.tip_lead_rad < -0.7 && free.normal_n > 2e-5 && free.x_m > 0.1);
    assert!(locked.tip_lead_rad > 0.1 && locked.normal_n < -0.8e-5 && locked.x_m < -0.08);
}

/// The autonomous preset (Table 4.4: 0.07 kg, yaw inertia 9.9e-5 kg m^2) at 6 V, 2 Hz
/// swims tail first in the resistive model, as measured for the 60 s scenario (x = -0.483
/// m); Lighthill's reactive force at the trailing edge (the `reactive_thrust` effect, which
/// the seed's model lacks) turns it head first. Measured after 21 s: x -0.078 m (fin
/// normal force -2.4e-5 N, tip leads by 0.34 rad) and, with `reactive_thrust`, +0.535 m.
#[test]
fn autonomous_preset_swims_tail_first_in_the_resistive_model() {
    let config = Preset::Autonomous.config();
    let f = cycle_forces(&config, vec![], 6.0, 20.0);
    report("autonomous, 6 V", &f);
    assert!(f.x_m < -0.05 && f.normal_n < -1e-5 && f.tip_lead_rad > 0.2);
    let reactive = EffectConfig::ReactiveThrust(ReactiveThrust::default());
    let r = cycle_forces(&config, vec![reactive], 6.0, 20.0);
    report("autonomous, 6 V, reactive_thrust", &r);
    assert!(r.x_m > 0.3);
}

/// The seed's eq 4.9 drops the velocity-product terms `M' q' - 1/2 d(q'^T M q')/dq`. The
/// fin's own inertia then makes a mean force: in air, with no fluid force at all, the
/// flapping tethered vehicle (4 V, 2 Hz) has moved +0.069 m after 10 s (0.27 m after 20 s:
/// a steady push of about 2.8e-5 N, as large as the fin's resistive thrust in water),
/// while the full model keeps its centre of mass within 1.2e-5 m (momentum is conserved).
#[test]
fn dropping_the_velocity_terms_propels_the_vehicle_in_air() {
    let air = ModelConfig {
        medium: Some(Medium::Air),
        ..ModelConfig::default()
    };
    let seed_form = ModelConfig {
        velocity_terms: false,
        ..air.clone()
    };
    let run = |c: &ModelConfig| {
        let input = Arc::new(InputConfig::sine(4.0, 0.0, 2.0));
        let mut sim = Simulator::new(c, vec![], &SolverOptions::default(), input).unwrap();
        sim.advance_to(10.0).unwrap();
        sim.state()[0]
    };
    let (full, seed) = (run(&air), run(&seed_form));
    println!("in air after 10 s: x {full:+.2e} m with the velocity terms, {seed:+.3} m without");
    assert!(full.abs() < 1e-4);
    assert!(seed > 0.05);
}

/// The run summary says which way the vehicle goes: its `net_speed_mps` is a distance over
/// time and reads the same for a vehicle swimming tail first, so `surge_speed_mps` projects
/// the progress on the heading. Measured over the last 4 s of 20 s: the autonomous preset
/// (6 V) net +5.91 mm/s, surge -5.91 mm/s; the tethered default (4 V) both +9.87 mm/s.
#[test]
fn summary_surge_speed_is_negative_for_a_vehicle_swimming_tail_first() {
    let run = |config: &ModelConfig, a: f64| {
        let input = Arc::new(InputConfig::sine(a, 0.0, 2.0));
        let solver = SolverOptions::default();
        ipmc_model::sim::run(config, vec![], &solver, input, 20.0, 10.0, &mut |_| {})
            .unwrap()
            .summary
    };
    let auto = run(&Preset::Autonomous.config(), 6.0);
    let tethered = run(&ModelConfig::default(), 4.0);
    println!(
        "autonomous: net {:.3} surge {:.3} mm/s; tethered: net {:.3} surge {:.3} mm/s",
        auto.net_speed_mps * 1e3,
        auto.surge_speed_mps * 1e3,
        tethered.net_speed_mps * 1e3,
        tethered.surge_speed_mps * 1e3
    );
    assert!(auto.net_speed_mps > 0.0 && auto.surge_speed_mps < -0.99 * auto.net_speed_mps);
    assert!(tethered.surge_speed_mps > 0.99 * tethered.net_speed_mps);
}
