//! The proof on withheld effects, in `cargo test`: for every catalog effect a record is
//! rendered (3 fps camera, 0.5 mm noise, 0.2 s clock offset, 2 % dropped frames) from the
//! proof experiment with the effect at its weak strength, and diagnosed from the
//! experiment without it. The verdict must name the effect (or a confusable group that
//! contains it); a record without effect must give `none`, one with the tank slosh (not in
//! the catalog) `unexplained`. The probe runs of the experiment are shared by all tests,
//! and each diagnosis runs on one thread, so the test harness runs them side by side. The
//! full matrix (two strengths, three seeds and offsets, pairs) is `ipmc diagnose
//! --validate` (docs/diagnose-validation.md).

use std::sync::OnceLock;

use super::validate::{
    proof_experiment, proof_options, render_case, truth_config, Case, RecordDisturbance, TankSlosh,
    Truth, Withheld,
};
use super::{diagnose_prepared, horizon_for, prepare, DiagnoseOptions, Experiment, NoProgress};
use super::{Diagnosis, Prepared};
use ipmc_model::effects::EffectKind;

const DURATION_S: f64 = 30.0;
const SEED: u64 = 7;
const OFFSET_S: f64 = 0.2;

fn shared() -> &'static (Experiment, Prepared, DiagnoseOptions) {
    static SHARED: OnceLock<(Experiment, Prepared, DiagnoseOptions)> = OnceLock::new();
    SHARED.get_or_init(|| {
        let exp = proof_experiment(DURATION_S);
        // At most four full fits instead of six: the tests' records (seed 7, 0.2 s
        // offset) rank the injected effect among the first three, and the cap keeps the
        // diagnosis's share of `cargo test` within its budget (the `unexplained` record
        // fits the most). The full matrix runs with the defaults.
        let opts = DiagnoseOptions {
            max_refined: 4,
            ..proof_options(20.0, 2)
        };
        let case = Case {
            label: "horizon".into(),
            truth: Truth::None,
            seed: SEED,
            offset_s: OFFSET_S,
        };
        let (data, _) = render_case(&exp, &case, DURATION_S).expect("render");
        let horizon = horizon_for(&exp, &data, &opts) + 1.0;
        let prepared = prepare(&exp, horizon, &opts, &NoProgress).expect("prepare");
        (exp, prepared, opts)
    })
}

fn diagnose_case(truth: Truth) -> Diagnosis {
    let (exp, prepared, opts) = shared();
    let case = Case {
        label: "test".into(),
        truth,
        seed: SEED,
        offset_s: OFFSET_S,
    };
    let (data, _) = render_case(exp, &case, DURATION_S).expect("render");
    let opts = DiagnoseOptions {
        threads: 1,
        ..opts.clone()
    };
    diagnose_prepared(exp, prepared, &data, &opts, &NoProgress).expect("diagnose")
}

fn check_named(kind: EffectKind) {
    let d = diagnose_case(Truth::Effects(vec![truth_config(kind, -0.6)]));
    let v = &d.report.verdict;
    let named = v.effect == kind.name()
        || (v.confusable && v.confusable_with.iter().any(|c| c == kind.name()));
    assert!(
        named,
        "{} injected, verdict {} (confusable with {:?}), ranking {:?}",
        kind.name(),
        v.effect,
        v.confusable_with,
        d.report
            .ranking
            .iter()
            .take(4)
            .map(|r| (r.effect.clone(), r.heldout_gap_after))
            .collect::<Vec<_>>()
    );
    // The gap shrinks to about the noise, and the clock offset is found.
    assert!(
        v.gap_after < 1.3,
        "{}: gap after {}",
        kind.name(),
        v.gap_after
    );
    assert!(
        v.shrink_pct > 20.0,
        "{}: shrink {}",
        kind.name(),
        v.shrink_pct
    );
    assert!(
        (d.report.alignment.offset_after_s - OFFSET_S).abs() < 0.06,
        "{}: offset {}",
        kind.name(),
        d.report.alignment.offset_after_s
    );
}

macro_rules! named {
    ($($test:ident => $kind:expr),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                check_named($kind);
            }
        )*
    };
}

named! {
    names_yaw_damping => EffectKind::YawDamping,
    names_tether_drag => EffectKind::TetherDrag,
    names_wall_effect => EffectKind::WallEffect,
    names_surface_resistance => EffectKind::SurfaceResistance,
    names_added_mass => EffectKind::AddedMass,
    names_reactive_thrust => EffectKind::ReactiveThrust,
    names_supply_sag => EffectKind::SupplySag,
    names_pwm_drive => EffectKind::PwmDrive,
    names_current_limit => EffectKind::CurrentLimit,
    names_moment_gain => EffectKind::MomentGain,
    names_fin_drag_scale => EffectKind::FinDragScale,
    names_head_drag_scale => EffectKind::HeadDragScale,
    names_head_drag_law => EffectKind::HeadDragLaw,
    names_relaxation_time => EffectKind::RelaxationTime,
    names_fin_stiffness_scale => EffectKind::FinStiffnessScale,
}

#[test]
fn every_catalog_effect_has_a_test() {
    // The list above must follow the catalog.
    assert_eq!(EffectKind::ALL.len(), 15);
}

#[test]
fn no_effect_gives_none() {
    let d = diagnose_case(Truth::None);
    let v = &d.report.verdict;
    assert_eq!(v.effect, "none", "{}", v.summary);
    assert!(v.gap_before < 1.3, "{}", v.gap_before);
    assert!(d.report.fitted_effects.is_empty());
}

#[test]
fn an_effect_outside_the_catalog_is_unexplained() {
    let d = diagnose_case(Truth::Withheld(Withheld::Slosh(TankSlosh {
        force_n: 5e-6,
        period_s: 12.0,
    })));
    let v = &d.report.verdict;
    assert_eq!(v.effect, "unexplained", "{}", v.summary);
    assert!(v.effects.is_empty());
    // It says where the gap lies: the sway of the head, in y.
    let top = d
        .report
        .localization
        .channels
        .iter()
        .max_by(|a, b| a.share_pct.total_cmp(&b.share_pct))
        .map(|c| c.channel.clone());
    assert_eq!(top.as_deref(), Some("y_m"));
    assert!(!v.remaining.is_empty());
}

#[test]
fn a_turned_camera_is_unexplained_with_its_angle() {
    // 2 deg: about two heading standard errors per frame at 0.5 mm of LED noise, so the
    // start check alone passes it (and `wall_effect` mimics part of it); the whole path
    // shows it (docs/diagnose.md, "The frame check").
    let turn_deg: f64 = 2.0;
    let d = diagnose_case(Truth::Withheld(Withheld::Record(
        RecordDisturbance::CameraRotation {
            angle_rad: turn_deg.to_radians(),
        },
    )));
    let v = &d.report.verdict;
    let frame = &d.report.frame;
    assert_eq!(v.effect, "unexplained", "{}", v.summary);
    assert!(frame.turned, "{frame:?}");
    let alone = frame.scenario.as_ref().expect("a fit");
    assert!(
        (alone.rotation_deg - turn_deg).abs() < (3.0 * alone.rotation_std_deg).max(0.1),
        "{frame:?}"
    );
    assert!(v.summary.contains("turned by"), "{}", v.summary);
}

#[test]
fn an_effect_leaves_no_turn_of_the_frame() {
    // The regression the frame check must not make: a wall turns the vehicle and pushes
    // it sideways (the one catalog effect tied to the tank's directions), yet once fitted
    // it leaves no turn of the whole path.
    let d = diagnose_case(Truth::Effects(vec![truth_config(
        EffectKind::WallEffect,
        -0.6,
    )]));
    let frame = &d.report.frame;
    assert_eq!(
        d.report.verdict.effect, "wall_effect",
        "{}",
        d.report.verdict.summary
    );
    assert!(!frame.turned, "{frame:?}");
    let on_top = frame.selection.as_ref().expect("a fit on the selection");
    assert!(on_top.evidence < 10.0, "{frame:?}");
}

/// One seed of the validation matrix (seed 23, clock offset +1.3 s: the seed whose
/// flapping-path effects the full matrix confused most), every catalog effect at both
/// strengths. A long run, kept out of `cargo test`:
/// `cargo test -p ipmc-diagnose --release --lib -- --ignored validation_seed_23 --nocapture`.
#[test]
#[ignore]
fn validation_seed_23_singles() {
    use super::validate::{run_cases, ValidationConfig};
    let config = ValidationConfig {
        seeds: vec![(23, 1.3)],
        pairs: Vec::new(),
        withheld_n: Vec::new(),
        none_per_seed: 0,
        ..ValidationConfig::full(true)
    };
    let results = run_cases(&config, &|r| {
        eprintln!(
            "{} -> {} (confusable with {:?}), shrink {:.1} % (true {:.1} %), {:.1} s",
            r.case.label, r.verdict, r.confusable_with, r.shrink_pct, r.true_shrink_pct, r.wall_s
        );
    })
    .expect("validation");
    let n = results.len() as f64;
    let strict = results.iter().filter(|r| r.correct_strict()).count() as f64;
    let group = results.iter().filter(|r| r.correct_group()).count() as f64;
    eprintln!(
        "seed 23: top-1 {:.1} %, correct or in the group {:.1} % of {n}",
        100.0 * strict / n,
        100.0 * group / n
    );
    assert!(group / n >= 0.9, "{group} of {n}");
    for r in &results {
        if r.correct_group() && r.true_shrink_pct.is_finite() {
            assert!(
                (r.shrink_pct - r.true_shrink_pct).abs() <= 10.0,
                "{}",
                r.case.label
            );
        }
    }
}

/// CPU time of this process so far (every thread), s, from Linux's `/proc/self/stat`
/// (`utime + stime` in ticks of 1/100 s); `None` elsewhere.
fn process_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &text[text.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
}

/// The validation's 60 s whole-catalog benchmark (`ipmc diagnose --validate`'s
/// "Performance" section: a weak `yaw_damping`, 3 fps camera, from scratch on every core),
/// run without the joint pair search (`pair_leading: 0`, the greedy search alone) and
/// with the defaults, one after the other in one process, so that the two wall times see
/// the same machine. A measurement, kept out of `cargo test`:
/// `cargo test -p ipmc-diagnose --release --lib -- --ignored whole_catalog_benchmark --nocapture`.
#[test]
#[ignore = "a benchmark of about a minute, run by hand"]
fn whole_catalog_benchmark() {
    use super::diagnose;
    let exp = proof_experiment(60.0);
    let case = Case {
        label: "benchmark".into(),
        truth: Truth::Effects(vec![truth_config(EffectKind::YawDamping, -0.6)]),
        seed: 5,
        offset_s: 0.3,
    };
    let (data, _) = render_case(&exp, &case, 60.0).expect("render");
    let load = || std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    for (label, pair_leading) in [("greedy only", 0), ("with the pair search", 4)] {
        let opts = DiagnoseOptions {
            pair_leading,
            ..proof_options(20.0, 0)
        };
        let (load0, cpu0) = (load(), process_cpu_s());
        let t0 = std::time::Instant::now();
        let d = diagnose(&exp, &data, &opts, &NoProgress).expect("diagnose");
        let wall = t0.elapsed().as_secs_f64();
        let cpu = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
        eprintln!(
            "{label}: {wall:.1} s wall, {} s CPU, {} simulations, verdict {} ({:?}); load {} -> {}",
            cpu.map(|c| format!("{c:.1}")).unwrap_or("?".into()),
            d.report.runtime.simulations,
            d.report.verdict.effect,
            d.report.verdict.effects,
            load0.split_whitespace().next().unwrap_or("?"),
            load().split_whitespace().next().unwrap_or("?"),
        );
        assert_eq!(d.report.verdict.effect, "yaw_damping");
    }
}

/// A pair whose greedy path starts from a look-alike: `relaxation_time` and
/// `reactive_thrust` at their probe strengths (the proof record, seed 7). The best single
/// is `fin_drag_scale`, the greedy adds `reactive_thrust` to it and leaves 1.62x the
/// noise, so with the greedy search alone (`pair_leading: 0`) the verdict was
/// `unexplained`; the joint fit of the leading singles' pair reactive_thrust +
/// relaxation_time leaves 0.96x (delta BIC 221 over the single) and is named.
#[test]
fn a_pair_the_greedy_path_misses_is_named_by_the_joint_search() {
    let d = diagnose_case(Truth::Effects(vec![
        truth_config(EffectKind::RelaxationTime, 1.0),
        truth_config(EffectKind::ReactiveThrust, 1.0),
    ]));
    let v = &d.report.verdict;
    let mut named = v.effects.clone();
    named.sort();
    assert_eq!(named, ["reactive_thrust", "relaxation_time"], "{v:?}");
    assert!(v.gap_after < 1.1, "{v:?}");
}
