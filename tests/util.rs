//! Helpers shared by the end-to-end tests: run the binary, assert with readable diffs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output};

/// The `ipmc` binary under test.
pub fn ipmc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ipmc"))
}

/// The repository root (for `scenarios/` and `tests/data/`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh temporary directory for one test's outputs.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ipmc-e2e-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Sends `signal` (`TERM`, `INT`) to `child` as a terminal's `kill` would.
pub fn send_signal(child: &Child, signal: &str) -> std::io::Result<ExitStatus> {
    Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
}

/// Runs `cmd` and returns its output, printing both streams when `expect_success` is not met.
pub fn run(cmd: &mut Command, expect_success: bool) -> Output {
    let out = cmd.output().expect("spawn ipmc");
    if out.status.success() != expect_success {
        panic!(
            "\n==== command {:?} {} (status {:?})\n---- stdout ----\n{}\n---- stderr ----\n{}\n",
            cmd,
            if expect_success {
                "failed"
            } else {
                "unexpectedly succeeded"
            },
            out.status.code(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    out
}

/// Asserts that `haystack` contains `needle`, printing both when it does not.
#[track_caller]
pub fn assert_contains(haystack: &str, needle: &str) {
    if !haystack.contains(needle) {
        panic!("\n==== expected to find:\n{needle}\n==== in:\n{haystack}\n====\n");
    }
}

/// Asserts two multi-line texts are equal, printing a line diff when they are not.
#[track_caller]
pub fn assert_eq_lines(expected: &str, actual: &str) {
    if expected == actual {
        return;
    }
    let mut diff = String::new();
    let e: Vec<&str> = expected.lines().collect();
    let a: Vec<&str> = actual.lines().collect();
    for k in 0..e.len().max(a.len()) {
        match (e.get(k), a.get(k)) {
            (Some(x), Some(y)) if x == y => diff.push_str(&format!("  {x}\n")),
            (x, y) => {
                if let Some(x) = x {
                    diff.push_str(&format!("- {x}\n"));
                }
                if let Some(y) = y {
                    diff.push_str(&format!("+ {y}\n"));
                }
            }
        }
    }
    panic!("\n==== texts differ (- expected, + actual):\n{diff}");
}
