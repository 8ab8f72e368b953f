//! The pairs measure of the randomized validation: which members a pair record shows, and
//! whether the verdict names them (`CaseResult::visible_members_found`).

use super::outcome::CaseResult;
use super::proof::{Case, Truth};
use ipmc_model::effects::EffectKind;

fn pair_result(effects: &[&str], group: &[&str], visible: [bool; 2]) -> CaseResult {
    CaseResult {
        case: Case {
            label: "pair".into(),
            truth: Truth::Effects(vec![
                EffectKind::YawDamping.default_config(),
                EffectKind::WallEffect.default_config(),
            ]),
            seed: 1,
            offset_s: 0.0,
        },
        verdict: effects.first().copied().unwrap_or("none").into(),
        summary: String::new(),
        effects: effects.iter().map(|s| s.to_string()).collect(),
        confusable_with: group.iter().map(|s| s.to_string()).collect(),
        possible_second: None,
        pair_notes: Vec::new(),
        shrink_pct: 90.0,
        true_shrink_pct: 90.0,
        gap_before: 5.0,
        offset_found_s: 0.0,
        robust_offset_s: 0.0,
        onset_offset_s: 0.0,
        onset_margin: f64::NAN,
        period_uncertain: false,
        frame: crate::FrameCheck::default(),
        members_visible: visible.to_vec(),
        wall_s: 1.0,
        simulations: 1,
    }
}

/// A pair whose smaller member leaves no trace beside the larger one is right when the
/// verdict names what the record shows (the measure the pairs target was missing).
#[test]
fn a_pair_member_the_record_does_not_show_is_not_asked_for() {
    let r = pair_result(&["yaw_damping"], &[], [true, false]);
    assert!(!r.correct_group());
    assert!(r.visible_members_found());
    let r = pair_result(&["wall_effect"], &[], [true, false]);
    assert!(!r.visible_members_found());
    let r = pair_result(&["tether_drag"], &["yaw_damping"], [true, false]);
    assert!(r.visible_members_found());
    // Neither shows: `none` is right, a name is not.
    assert!(pair_result(&[], &[], [false, false]).visible_members_found());
    assert!(!pair_result(&["yaw_damping"], &[], [false, false]).visible_members_found());
    // Both show: both must be named or flagged.
    assert!(!pair_result(&["yaw_damping"], &[], [true, true]).visible_members_found());
    assert!(pair_result(&["yaw_damping", "wall_effect"], &[], [true, true]).correct_group());
}
