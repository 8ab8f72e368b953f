//! Energetics of the base model and of every catalog effect (issue 11).
//!
//! - The velocity-product terms of every mass-matrix term equal the Christoffel symbols of
//!   the mass matrix, `h_k = sum_ij (dM_ki/dq_j - 1/2 dM_ij/dq_k) q'_i q'_j`, computed by
//!   central differences of `M(q)` at random states.
//! - The conservative system (no drive, no charge, no drag, no damping) conserves energy
//!   and, where no external force acts, linear and angular momentum, to 1e-8 relative over
//!   5 s at tight tolerance, for the base model and with every effect whose energetic
//!   class ([`EnergyClass`]) says it should.
//! - Every damping's power is never positive over random states.
//!
//! The tests iterate [`EffectKind::ALL`], so a new catalog entry is tested by its class.

use std::sync::Arc;

use ipmc_model::dynamics::Medium;
use ipmc_model::effects::{
    build_effects, AddedMass, BuildContext, EffectConfig, EffectKind, EnergyClass,
};
use ipmc_model::math::{DMat, DVec};
use ipmc_model::sim::Simulator;
use ipmc_model::solver::{Method, SolverOptions};
use ipmc_model::{InputConfig, ModelConfig, ModelKind, VehicleModel, VoltageSource};

/// A deterministic generator of numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// The tethered vehicle (or its clamped fin) with every dissipation switched off: no
/// fluid forces (the medium is air; the water's inertia enters through
/// [`added_mass`]'s explicit density) and no internal damping.
fn conservative(kind: ModelKind) -> ModelConfig {
    let mut c = ModelConfig {
        kind,
        elements: 2,
        medium: Some(Medium::Air),
        ..ModelConfig::default()
    };
    c.fin.internal_damping_s = 0.0;
    c
}

/// The `added_mass` entry with coefficient `ca` and the water's density.
fn added_mass(ca: f64) -> EffectConfig {
    EffectConfig::AddedMass(AddedMass {
        coefficient: ca,
        fluid_density_kg_m3: Some(1000.0),
    })
}

fn build(config: &ModelConfig, effects: &[EffectConfig]) -> VehicleModel {
    let ctx = BuildContext {
        model: config,
        horizon_s: 5.0,
    };
    VehicleModel::new(config, build_effects(effects, &ctx).unwrap()).unwrap()
}

fn zero_input() -> Arc<dyn VoltageSource> {
    Arc::new(InputConfig::Step {
        voltage_v: 0.0,
        start_s: 0.0,
        limit_v: 5.0,
    })
}

/// A random state: heading, fin deflections up to 4 mm and slopes up to 0.5 rad, rates of
/// 20 mm/s, 0.5 rad/s and 1 m/s, 30 rad/s on the fin; no charge.
fn random_state(model: &VehicleModel, rng: &mut Rng) -> Vec<f64> {
    let nd = model.dofs();
    let h = model.kinematics().layout().head_dofs();
    let mut y = model.rest_state();
    for k in 0..nd {
        let (q, v) = if k < h {
            ([0.02, 0.02, 1.0][k], [0.02, 0.02, 0.5][k])
        } else if (k - h).is_multiple_of(2) {
            (0.004, 0.1)
        } else {
            (0.5, 10.0)
        };
        y[k] = q * rng.next();
        y[nd + k] = v * rng.next();
    }
    y
}

/// The generalized force besides `M q''` (`Q - h - K q`) at state `y`: `M f_q'`.
fn generalized_force(model: &mut VehicleModel, y: &[f64]) -> DVec {
    let nd = model.dofs();
    let mut dy = vec![0.0; y.len()];
    assert!(model.rhs(0.0, y, &mut dy));
    model.mass_matrix(&y[..nd]) * DVec::from_column_slice(&dy[nd..2 * nd])
}

/// `h(q, q')` from central differences of the mass matrix.
fn christoffel(model: &mut VehicleModel, q: &[f64], qd: &[f64]) -> DVec {
    let nd = q.len();
    let step = 1e-6;
    let dm: Vec<DMat> = (0..nd)
        .map(|j| {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[j] += step;
            qm[j] -= step;
            (model.mass_matrix(&qp) - model.mass_matrix(&qm)) / (2.0 * step)
        })
        .collect();
    let v = DVec::from_column_slice(qd);
    let mut h = DVec::zeros(nd);
    for k in 0..nd {
        // sum_j (dM/dq_j v)_k v_j - 1/2 v^T dM/dq_k v.
        let mut s = 0.0;
        for (j, d) in dm.iter().enumerate() {
            s += (d * &v)[k] * qd[j];
        }
        h[k] = s - 0.5 * v.dot(&(&dm[k] * &v));
    }
    h
}

/// The largest relative difference between the model's velocity-product force and the
/// Christoffel symbols of its mass matrix over `states` random states.
fn velocity_terms_misfit(config: &ModelConfig, effects: &[EffectConfig], states: usize) -> f64 {
    let mut model = build(config, effects);
    let nd = model.dofs();
    let k = model.stiffness_matrix();
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    for _ in 0..states {
        let y = random_state(&model, &mut rng);
        let q = &y[..nd];
        // The conservative system's force is -h - K q.
        let f = generalized_force(&mut model, &y);
        let h = -(f + &k * DVec::from_column_slice(q));
        let h_fd = christoffel(&mut model, q, &y[nd..2 * nd]);
        worst = worst.max((h - &h_fd).norm() / h_fd.norm());
    }
    eprintln!("velocity terms vs Christoffel symbols: {worst:.2e}");
    worst
}

#[test]
fn added_mass_velocity_terms_are_the_christoffel_symbols_of_its_mass_matrix() {
    for kind in [ModelKind::Vehicle, ModelKind::Cantilever] {
        let cfg = conservative(kind);
        let base = velocity_terms_misfit(&cfg, &[], 8);
        assert!(base < 1e-6, "{kind:?} base model: {base:.2e}");
        for ca in [0.2, 1.0] {
            let e = velocity_terms_misfit(&cfg, &[added_mass(ca)], 8);
            assert!(e < 1e-6, "{kind:?} C_a = {ca}: {e:.2e}");
        }
    }
}

/// Energy `T + V` (kinetic, elastic and the effects' potentials), linear momentum and
/// angular momentum about the origin of state `y` (the momenta are zero on a clamped
/// strip).
fn invariants(model: &mut VehicleModel, y: &[f64]) -> (f64, [f64; 3]) {
    let nd = model.dofs();
    let e = model.energy(y);
    let p = model.mass_matrix(&y[..nd]) * DVec::from_column_slice(&y[nd..2 * nd]);
    let momentum = if model.kinematics().layout().head_dofs() == 3 {
        // Noether: the rotation of everything about the origin moves x by -y, y by x and
        // the heading by 1.
        [p[0], p[1], p[2] - y[1] * p[0] + y[0] * p[1]]
    } else {
        [0.0; 3]
    };
    (e.total_j(), momentum)
}

/// Runs the conservative system for `duration_s` from a bent, resting fin (first elastic
/// mode, 0.3 rad tip slope) with a small initial yaw rate and drift, and returns the worst
/// relative energy drift and the worst momentum change, relative to the momentum scale
/// `sqrt(2 E m)` (m the total mass) and `sqrt(2 E I)` for the angular one.
fn conservation(model: VehicleModel, duration_s: f64) -> (f64, f64) {
    let mut model = model;
    let nd = model.dofs();
    let h = model.kinematics().layout().head_dofs();
    let mut y = model.rest_state();
    let (_, phi) = model.lowest_elastic_mode();
    let amplitude = 0.3 / phi[h + 3];
    for (k, p) in phi.iter().enumerate() {
        y[k] = amplitude * p;
    }
    if h == 3 {
        y[nd] = 2e-3;
        y[nd + 2] = 0.1;
    }
    let (e0, p0) = invariants(&mut model, &y);
    let m0 = model.mass_matrix(&y[..nd]);
    let (mass, inertia) = if h == 3 {
        (m0[(0, 0)], m0[(2, 2)])
    } else {
        (1.0, 1.0)
    };
    let scale = [
        (2.0 * e0 * mass).sqrt(),
        (2.0 * e0 * mass).sqrt(),
        (2.0 * e0 * inertia).sqrt(),
    ];
    let options = SolverOptions {
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-14,
        max_step_s: 1e-3,
        ..SolverOptions::default()
    };
    let mut sim = Simulator::from_state(model, &options, zero_input(), 0.0, &y).unwrap();
    let (mut de, mut dp): (f64, f64) = (0.0, 0.0);
    let mut t = 0.0;
    while t < duration_s - 1e-9 {
        t += 0.25;
        sim.advance_to(t).unwrap();
        let y = sim.state().to_vec();
        let (e, p) = invariants(sim.model_mut(), &y);
        de = de.max((e - e0).abs() / e0);
        for i in 0..3 {
            dp = dp.max((p[i] - p0[i]).abs() / scale[i]);
        }
    }
    (de, dp)
}

#[test]
fn added_mass_conserves_energy_and_momentum() {
    // C_a = 0 is the base model, run by `conservative_catalog_effects_conserve_energy`.
    for ca in [0.05, 1.0] {
        let cfg = conservative(ModelKind::Vehicle);
        let (de, dp) = conservation(build(&cfg, &[added_mass(ca)]), 5.0);
        eprintln!("C_a = {ca}: energy drift {de:.2e}, momentum drift {dp:.2e} over 5 s");
        assert!(de < 1e-8, "C_a = {ca}: energy drift {de:.2e} over 5 s");
        assert!(dp < 1e-8, "C_a = {ca}: momentum drift {dp:.2e} over 5 s");
    }
}

/// The added mass lowers the first clamped mode of the 43 mm strip (n = 2, in water):
/// `f = f_0 / sqrt(1 + m_a / rho)` for a mass added uniformly along the normal, with
/// `m_a / rho = 0.0950 C_a / 0.00895` (10.6 at `C_a = 1`). The issue prints the
/// frequencies truncated to two decimals (4.8167 Hz is printed 4.81).
#[test]
fn added_mass_shifts_the_first_clamped_mode() {
    for (ca, f_hz) in [(0.0, 4.81), (0.05, 3.89), (0.2, 2.72), (1.0, 1.41)] {
        let cfg = conservative(ModelKind::Cantilever);
        let mut model = build(&cfg, &[added_mass(ca)]);
        let (omega, _) = model.lowest_elastic_mode();
        let f = omega / std::f64::consts::TAU;
        eprintln!("C_a = {ca}: {f:.4} Hz");
        assert!(
            f >= f_hz && f < f_hz + 0.01,
            "C_a = {ca}: {f:.4} Hz vs {f_hz}"
        );
    }
}

/// The vehicle (or strip) in water with the seed's drag (the default fin has no internal
/// damping since issue 11), the model every catalog effect is added to below.
fn in_water(kind: ModelKind) -> ModelConfig {
    ModelConfig {
        kind,
        elements: 2,
        medium: Some(Medium::Water),
        ..ModelConfig::default()
    }
}

/// `dE/dt` at state `y` with `E = T + V_elastic + V_effects`, from the model's own
/// accelerations: `q'^T M q'' + 1/2 q'^T M' q' + q'^T K q + dV_effects/dt`, with `M'` and
/// `dV/dt` by central differences along `q'`. It is the power of every non-conservative
/// force (fluid, damping, non-conservative effects).
fn energy_rate(model: &mut VehicleModel, y: &[f64]) -> (f64, f64) {
    let nd = model.dofs();
    let q = &y[..nd];
    let v = DVec::from_column_slice(&y[nd..2 * nd]);
    let f = generalized_force(model, y);
    let eps = 1e-7;
    let shifted = |s: f64| -> Vec<f64> {
        let mut z = y.to_vec();
        for k in 0..nd {
            z[k] += s * y[nd + k];
        }
        z
    };
    let (yp, ym) = (shifted(eps), shifted(-eps));
    let mdot = (model.mass_matrix(&yp[..nd]) - model.mass_matrix(&ym[..nd])) / (2.0 * eps);
    let vdot = (model.energy(&yp).effects_j - model.energy(&ym).effects_j) / (2.0 * eps);
    let kq = model.stiffness_matrix() * DVec::from_column_slice(q);
    let terms = [v.dot(&f), 0.5 * v.dot(&(&mdot * &v)), v.dot(&kq), vdot];
    // The scale of the balance, for tolerances.
    let scale = terms.iter().map(|t| t.abs()).sum::<f64>();
    (terms.iter().sum(), scale)
}

/// The catalog entry of `kind` with a nonzero strength where its default is off (the
/// wall's moment, the tether's pull, a factor of 1.5 on a parameter), for a test that
/// exercises every term.
fn exercised(kind: EffectKind) -> EffectConfig {
    let mut c = kind.default_config();
    if kind.energy_class() == EnergyClass::Parameter {
        c.set("factor", 1.5);
    }
    match kind {
        EffectKind::WallEffect => {
            c.set("moment_nm", 3e-7);
        }
        EffectKind::TetherDrag => {
            c.set("tension_n", 3e-6);
        }
        EffectKind::HeadDragLaw => {
            c.set("fraction", 0.7);
        }
        _ => {}
    }
    c
}

/// Asserts that the power of the non-conservative forces is never positive (beyond
/// `1e-7` of the balance's scale) at `n` random states of `model`.
fn assert_dissipates(model: &mut VehicleModel, rng: &mut Rng, n: usize, label: &str) {
    for _ in 0..n {
        let y = random_state(model, rng);
        let (p, scale) = energy_rate(model, &y);
        assert!(p <= 1e-7 * scale, "{label}: power {p:e} W");
    }
}

#[test]
fn base_model_dissipates_in_water() {
    for kind in [ModelKind::Vehicle, ModelKind::Cantilever] {
        let mut model = build(&in_water(kind), &[]);
        let mut rng = Rng(3);
        assert_dissipates(
            &mut model,
            &mut rng,
            64,
            &format!("{kind:?}: fluid and damping"),
        );
        // The Kelvin-Voigt term a user with a measured loss factor switches on (off by
        // default): alone, without the fluid, and with it, its power is never positive.
        for medium in [Medium::Air, Medium::Water] {
            let mut cfg = in_water(kind);
            cfg.medium = Some(medium);
            cfg.fin.internal_damping_s = 0.002;
            let mut model = build(&cfg, &[]);
            let label = format!("{kind:?} in {medium:?}, eta/E = 0.002 s");
            assert_dissipates(&mut model, &mut rng, 32, &label);
        }
        // Without drag and damping the balance closes: the energy rate is zero.
        let mut model = build(&conservative(kind), &[]);
        for _ in 0..16 {
            let y = random_state(&model, &mut rng);
            let (p, scale) = energy_rate(&mut model, &y);
            assert!(
                p.abs() <= 1e-7 * scale,
                "{kind:?}: conservative power {p:e} W"
            );
        }
    }
}

/// Every catalog effect, by its energetic class, at random states of the vehicle in water.
#[test]
fn every_catalog_effect_passes_its_energetics() {
    let base_cfg = in_water(ModelKind::Vehicle);
    let mut base = build(&base_cfg, &[]);
    let nd = base.dofs();
    for kind in EffectKind::ALL {
        if kind.applicable(&base_cfg).is_err() {
            continue;
        }
        let entry = exercised(kind);
        let mut with = build(&base_cfg, std::slice::from_ref(&entry));
        let class = kind.energy_class();
        let mut rng = Rng(5);
        for _ in 0..32 {
            let mut y = random_state(&base, &mut rng);
            // Some charge, so that drive-chain effects have something to act on.
            let n = y.len() - 2 * nd;
            for k in 0..n {
                y[2 * nd + k] = 1e-3 * rng.next();
            }
            let (p0, s0) = energy_rate(&mut base, &y);
            let (p1, s1) = energy_rate(&mut with, &y);
            let tol = 1e-7 * (s0 + s1);
            let name = kind.name();
            let same_mass = (with.mass_matrix(&y[..nd]) - base.mass_matrix(&y[..nd])).norm()
                <= 1e-14 * base.mass_matrix(&y[..nd]).norm();
            match class {
                EnergyClass::Inertial => {
                    assert!((p1 - p0).abs() <= tol, "{name}: does work {:e} W", p1 - p0);
                }
                EnergyClass::Potential => {
                    assert!(same_mass, "{name} changes the mass matrix");
                    assert!((p1 - p0).abs() <= tol, "{name}: does work {:e} W", p1 - p0);
                }
                EnergyClass::Dissipative => {
                    assert!(same_mass, "{name} changes the mass matrix");
                    assert!(p1 - p0 <= tol, "{name}: adds {:e} W", p1 - p0);
                }
                EnergyClass::Parameter => {
                    assert!(same_mass, "{name} changes the mass matrix");
                    assert!(p1 <= tol, "{name}: the changed model adds {p1:e} W");
                }
                EnergyClass::Drive => {
                    // The voltages act on the electrical rows only.
                    let (mut d0, mut d1) = (vec![0.0; y.len()], vec![0.0; y.len()]);
                    assert!(base.rhs(0.0, &y, &mut d0) && with.rhs(0.0, &y, &mut d1));
                    assert_eq!(d0[..2 * nd], d1[..2 * nd], "{name} adds a mechanical force");
                }
                EnergyClass::NonConservative(reason) => {
                    assert!(reason.len() > 40, "{name}: say why");
                }
            }
        }
        // Only inertial effects may touch the mass matrix, and their velocity-product
        // terms are its Christoffel symbols.
        if class == EnergyClass::Inertial {
            let misfit = velocity_terms_misfit(&conservative(ModelKind::Vehicle), &[entry], 4);
            assert!(misfit < 1e-6, "{}: {misfit:.2e}", kind.name());
        }
    }
}

/// The conservative system with every potential and parameter effect (and the wall's
/// moment) conserves energy and, where no external force acts, momentum over 5 s.
#[test]
fn conservative_catalog_effects_conserve_energy() {
    let cfg = conservative(ModelKind::Vehicle);
    let (de, dp) = conservation(build(&cfg, &[]), 5.0);
    assert!(de < 1e-8 && dp < 1e-8, "base: {de:.2e} {dp:.2e}");
    for kind in EffectKind::ALL {
        let class = kind.energy_class();
        if !matches!(class, EnergyClass::Potential | EnergyClass::Parameter)
            || kind.applicable(&cfg).is_err()
        {
            continue;
        }
        let (de, dp) = conservation(build(&cfg, &[exercised(kind)]), 5.0);
        eprintln!("{}: energy drift {de:.2e}, momentum {dp:.2e}", kind.name());
        assert!(de < 1e-8, "{}: energy drift {de:.2e} over 5 s", kind.name());
        if class == EnergyClass::Parameter {
            assert!(dp < 1e-8, "{}: momentum drift {dp:.2e}", kind.name());
        }
    }
}

/// Reactive thrust is declared non-conservative; its power is the slender-body value
/// `C_r m w^2 u / 2` at the trailing edge.
#[test]
fn reactive_thrust_power_is_the_slender_body_value() {
    let cfg = in_water(ModelKind::Vehicle);
    let mut base = build(&cfg, &[]);
    let mut with = build(&cfg, &[EffectKind::ReactiveThrust.default_config()]);
    let mut rng = Rng(9);
    for _ in 0..16 {
        let y = random_state(&base, &mut rng);
        let nd = base.dofs();
        let v = DVec::from_column_slice(&y[nd..2 * nd]);
        let p = v.dot(&(generalized_force(&mut with, &y) - generalized_force(&mut base, &y)));
        // The tip point's velocity and tangent, as the effect sees them.
        let (mut vel, mut tan) = (None, None);
        let mut s = base.kinematics().scratch();
        base.kinematics().for_each_point(
            &y[..nd],
            &y[nd..2 * nd],
            &mut s,
            |pk, _| {
                vel = Some(pk.velocity);
                tan = Some(pk.tangent);
            },
            None,
        );
        let (vel, tan) = (vel.unwrap(), tan.unwrap());
        let u = vel.dot(&tan);
        let w = vel.dot(&ipmc_model::math::perp(tan));
        let m = 1000.0 * std::f64::consts::PI * 0.011f64.powi(2) / 4.0;
        let expect = m * w * w * u / 2.0;
        assert!(
            (p - expect).abs() <= 1e-7 * expect.abs().max(1e-12),
            "{p:e} vs {expect:e}"
        );
    }
}

/// Analytic limit: a straight vehicle spinning in air under yaw damping alone decays as
/// `I r' = -(c_1 r + c_2 r |r|)` with `I` the yaw inertia about the system's centre of mass
/// (the Schur complement of the rigid block of `M`): `r(t) = c_1 r_0 e^{-kt} /
/// (c_1 + c_2 r_0 (1 - e^{-kt}))`, `k = c_1 / I`.
#[test]
fn yaw_rate_decays_as_the_analytic_law_under_yaw_damping_alone() {
    let cfg = conservative(ModelKind::Vehicle);
    let damping = EffectKind::YawDamping.default_config();
    let (c1, c2) = (
        damping.get("linear_nms_per_rad").unwrap(),
        damping.get("quadratic_nms2_per_rad2").unwrap(),
    );
    // The law is that of a rigid body: a 100 times stiffer fin bends 100 times less
    // under the deceleration (the seed's fin lags by 6e-5 rad after 2 s and makes the
    // head's rate 0.2 % lower than the law while the angular momentum follows it).
    let stiff =
        EffectConfig::FinStiffnessScale(ipmc_model::effects::FinStiffnessScale { factor: 100.0 });
    let mut model = build(&cfg, &[damping, stiff]);
    let nd = model.dofs();
    let m = model.mass_matrix(&vec![0.0; nd]);
    let rigid = m.view((0, 0), (3, 3)).into_owned();
    let mxy = rigid.view((0, 0), (2, 2)).into_owned();
    let b = rigid.view((0, 2), (2, 1)).into_owned();
    let minv = mxy.try_inverse().unwrap();
    let inertia = rigid[(2, 2)] - (b.transpose() * &minv * &b)[(0, 0)];
    // Start spinning rigidly about the system's centre of mass: v_head = -r perp(c).
    let r0 = 1.0;
    let mut y = model.rest_state();
    let vxy = -(&minv * &b) * r0;
    y[nd] = vxy[0];
    y[nd + 1] = vxy[1];
    y[nd + 2] = r0;
    let options = SolverOptions {
        method: Method::Rosenbrock,
        rtol: 1e-9,
        atol: 1e-14,
        ..SolverOptions::default()
    };
    let mut sim = Simulator::from_state(model, &options, zero_input(), 0.0, &y).unwrap();
    let k = c1 / inertia;
    for t in [1.0, 2.0, 5.0] {
        sim.advance_to(t).unwrap();
        let r = sim.state()[nd + 2];
        let e = (-k * t).exp();
        let expect = c1 * r0 * e / (c1 + c2 * r0 * (1.0 - e));
        eprintln!("yaw decay t = {t}: {r} vs {expect}");
        // The stiffened fin's remaining lag: 3e-4 of the rate (3.4e-3 with the seed's fin).
        assert!(
            (r - expect).abs() < 1e-3 * expect,
            "t = {t}: {r} vs {expect}"
        );
    }
}

/// Analytic limit: a straight vehicle gliding forward in air with a linear tether drag
/// alone slows as `m V' = -c V` (`m` head plus fin), `V = V_0 e^{-c t / m}`: the force at
/// the head acts along the axis through the system's centre of mass, so nothing turns.
#[test]
fn speed_decays_as_the_analytic_law_under_a_linear_tether() {
    let cfg = conservative(ModelKind::Vehicle);
    let tether = EffectKind::TetherDrag.default_config();
    let c = tether.get("linear_n_per_mps").unwrap();
    let mut model = build(&cfg, &[tether]);
    let nd = model.dofs();
    let mass = model.mass_matrix(&vec![0.0; nd])[(0, 0)];
    let mut y = model.rest_state();
    let v0 = 0.01;
    y[nd] = v0;
    let options = SolverOptions {
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-14,
        max_step_s: 1e-3,
        ..SolverOptions::default()
    };
    let mut sim = Simulator::from_state(model, &options, zero_input(), 0.0, &y).unwrap();
    for t in [2.0, 5.0, 10.0] {
        sim.advance_to(t).unwrap();
        let v = sim.state()[nd];
        let expect = v0 * (-c * t / mass).exp();
        assert!((v - expect).abs() < 1e-6 * v0, "t = {t}: {v} vs {expect}");
        assert!(sim.state()[2].abs() < 1e-12, "it turned");
    }
}
