//! End-to-end tests of `ipmc simulate`.

use crate::util::*;

#[test]
fn help_lists_every_verb() {
    let out = run(ipmc().arg("--help"), true);
    let text = String::from_utf8_lossy(&out.stdout);
    for verb in ["simulate", "plan", "identify", "drive", "emulate", "diagnose", "sweep"] {
        assert_contains(&text, verb);
    }
}
