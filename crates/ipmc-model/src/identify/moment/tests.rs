//! The moment fit on synthetic records of the seed's two strips (Table 3.2 without
//! relaxation, Table 4.3 with it), and the errors for bad options and signs.

use super::{identify_moment, MomentFit, MomentModel, MomentOptions};
use crate::electro::simulate_strip;
use crate::identify::estimate::Estimate;
use crate::identify::synth::{step_record, Rng};
use crate::params::ElectricalParams;

fn force(
    p: &ElectricalParams,
    t: &[f64],
    v: &[f64],
    length_m: f64,
    noise_frac: f64,
    offset_n: f64,
    seed: u64,
) -> Vec<f64> {
    let f = simulate_strip(p, t, v).unwrap().blocking_force_n(length_m);
    let peak = f.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut rng = Rng::new(seed);
    f.iter()
        .map(|x| x + offset_n + noise_frac * peak * rng.normal())
        .collect()
}

fn close(e: &Estimate, truth: f64, rel: f64) {
    let err = (e.value - truth).abs();
    assert!(
        err < rel * truth.abs(),
        "{}: {} vs {truth}",
        e.name,
        e.value
    );
    assert!(
        err < 5.0 * e.std_error,
        "{}: error {err} vs se {}",
        e.name,
        e.std_error
    );
}

/// Fits a 4 V step after 1 s at rest, sampled at 20 Hz until `t_end_s`, on a strip of
/// `length_m` with 1 % noise and a transducer offset of `offset_n`.
fn fit_4_v_step(
    p: &ElectricalParams,
    t_end_s: f64,
    length_m: f64,
    offset_n: f64,
    seed: u64,
) -> MomentFit {
    let (t, v) = step_record(4.0, 1.0, t_end_s, 0.05);
    let f = force(p, &t, &v, length_m, 0.01, offset_n, seed);
    identify_moment(&t, &v, &f, p, &MomentOptions::new(length_m)).unwrap()
}

fn assert_chosen(fit: &MomentFit, model: MomentModel) {
    assert_eq!(fit.evidence.chosen, model, "{:#?}", fit.evidence.reasons);
}

/// Table 3.2 (with the RC of Table 3.4): the 4 V step of Fig. 3.6 on the 45 mm strip,
/// 20 Hz for 30 s after 1 s at rest, 1 % noise and a 0.02 mN offset. No relaxation:
/// eq 2.3 must be chosen.
#[test]
fn table_3_2_from_a_4_v_step_chooses_first_order() {
    let p = ElectricalParams::table_3_2_3_4();
    let fit = fit_4_v_step(&p, 31.0, 0.045, 2e-5, 32);
    assert_chosen(&fit, MomentModel::FirstOrder);
    let c = fit.chosen();
    close(&c.k_u_nm_per_c, 3.6e-4, 0.02);
    close(&c.tau_u_s, 2.371, 0.02);
    close(c.force_offset_n.as_ref().unwrap(), 2e-5, 0.5);
    assert!(c.fit_percent > 95.0);
    assert_eq!(fit.params().tau_u2_s, 0.0);
    let r = fit.evidence.measured_overshoot_ratio.unwrap();
    assert!(r < 1.05, "{r}");
}

/// Table 4.3: the 4 V step of Fig. 4.18 on the 43 mm strip, 20 Hz for 40 s after 1 s
/// at rest, 1 % noise, -0.5 mN offset. Strong relaxation: eq 2.5 must be chosen and
/// tau_u2 = 57.38 s recovered.
#[test]
fn table_4_3_from_a_4_v_step_chooses_relaxation() {
    let p = ElectricalParams::table_4_3();
    let fit = fit_4_v_step(&p, 41.0, 0.043, -5e-4, 43);
    assert_chosen(&fit, MomentModel::Relaxation);
    let c = fit.chosen();
    close(&c.k_u_nm_per_c, 3.3012e-4, 0.03);
    close(&c.tau_u_s, 1.5129, 0.03);
    close(c.tau_u2_s.as_ref().unwrap(), 57.3786, 0.03);
    assert!(fit.evidence.f_test.unwrap().p_value < 1e-10);
    assert!(fit.evidence.delta_bic.unwrap() < -100.0);
    // The overshoot of Table 4.3: peak about 13 times the final moment.
    let r = fit.evidence.measured_overshoot_ratio.unwrap();
    assert!(r > 8.0, "{r}");
    assert!(
        (c.step_overshoot_ratio - r).abs() < 0.15 * r,
        "{} vs {r}",
        c.step_overshoot_ratio
    );
    let out = fit.params();
    assert_eq!(out.capacitance_f, p.capacitance_f);
    assert!(out.has_relaxation());
}

#[test]
fn bad_options_and_signs_are_explained() {
    let p = ElectricalParams::table_3_2_3_4();
    let (t, v) = step_record(4.0, 1.0, 20.0, 0.05);
    let f = force(&p, &t, &v, 0.045, 0.01, 0.0, 1);
    let e = identify_moment(&t, &v, &f, &p, &MomentOptions::new(0.0)).unwrap_err();
    assert!(e.to_string().contains("length_m"), "{e}");
    let neg: Vec<f64> = f.iter().map(|x| -x).collect();
    let e = identify_moment(&t, &v, &neg, &p, &MomentOptions::new(0.045)).unwrap_err();
    assert!(e.to_string().contains("opposite sign"), "{e}");
    // Imposing relaxation on data without it is refused or gives tau_u2 ~ 0.
    let opts = MomentOptions {
        model: Some(MomentModel::Relaxation),
        ..MomentOptions::new(0.045)
    };
    match identify_moment(&t, &v, &f, &p, &opts) {
        Ok(fit) => {
            let t2 = fit.chosen().tau_u2_s.clone().unwrap();
            assert!(t2.value.abs() < 3.0 * t2.std_error + 0.1, "{t2:?}");
        }
        Err(e) => assert!(e.to_string().contains("no relaxation"), "{e}"),
    }
}
