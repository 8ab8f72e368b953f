//! Clean stops on Ctrl-C (and SIGTERM): one process-wide flag that long loops poll.
//!
//! A simulation, sweep or `drive` session calls [`install`] once and checks [`requested`]
//! (or `shutdown::check()?`) in its loop. On the first Ctrl-C the loop stops at the next
//! step, the command flushes its CSV log, finishes its MCAP file (see `mcap_log`), stops
//! the fin (drive sends zero voltage) and returns [`Interrupted`], which exits non-zero
//! with "interrupted". A second Ctrl-C exits at once with code 130, for a loop that no
//! longer responds.

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: u8 = 130;

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// The error a command returns when it stopped because of Ctrl-C.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

fn flag() -> &'static Arc<AtomicBool> {
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Installs the Ctrl-C / SIGTERM handler (once per process; later calls return the same
/// flag) and returns the flag it sets.
///
/// Should the handler not be installable (another library installed one), a warning is
/// printed and the flag still works for [`request`]; Ctrl-C then ends the process the
/// default way.
pub fn install() -> Arc<AtomicBool> {
    let flag = flag().clone();
    let result = INSTALLED.get_or_init(|| {
        let handler_flag = flag.clone();
        ctrlc::set_handler(move || {
            if handler_flag.swap(true, Ordering::SeqCst) {
                eprintln!("\ninterrupted again: exiting now");
                std::process::exit(i32::from(EXIT_INTERRUPTED));
            }
            eprintln!("\nstopping after the current step (press Ctrl-C again to quit at once)");
        })
        .map_err(|e| e.to_string())
    });
    if let Err(e) = result {
        // Printed only by the first caller, since the result is kept.
        static WARNED: AtomicBool = AtomicBool::new(false);
        if !WARNED.swap(true, Ordering::SeqCst) {
            eprintln!(
                "warning: cannot install the Ctrl-C handler ({e}); Ctrl-C will stop without saving"
            );
        }
    }
    flag
}

/// Whether a stop was requested (Ctrl-C, SIGTERM or [`request`]).
pub fn requested() -> bool {
    flag().load(Ordering::SeqCst)
}

/// `Err(Interrupted)` once a stop was requested, for `shutdown::check()?` in loops.
pub fn check() -> Result<(), Interrupted> {
    if requested() {
        Err(Interrupted)
    } else {
        Ok(())
    }
}

/// Requests a stop from inside the program (an emergency stop from the link watchdog,
/// or a test).
pub fn request() {
    flag().store(true, Ordering::SeqCst);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    const CHILD_ENV: &str = "IPMC_SHUTDOWN_TEST_CHILD";

    /// The flag is process-wide, so a real signal would stop the loops of other tests in
    /// this test binary: the signal test runs in a child process of its own.
    #[test]
    fn ctrl_c_sets_the_flag_that_loops_poll() {
        let exe = std::env::current_exe().expect("the test binary knows its path");
        let out = std::process::Command::new(exe)
            .args([
                "--ignored",
                "--exact",
                "shutdown::tests::signal_child",
                "--test-threads=1",
                "--nocapture",
            ])
            .env(CHILD_ENV, "1")
            .output()
            .expect("the test binary can run itself");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "child failed:\n{stdout}\n{stderr}");
        assert!(stdout.contains("1 passed"), "the child test ran:\n{stdout}");
        assert!(
            stderr.contains("stopping after the current step"),
            "{stderr}"
        );
        // This process was not touched.
        assert!(!requested());
    }

    /// Run only by `ctrl_c_sets_the_flag_that_loops_poll`, in its own process.
    #[test]
    #[ignore = "run in a child process by ctrl_c_sets_the_flag_that_loops_poll"]
    fn signal_child() {
        assert!(
            std::env::var_os(CHILD_ENV).is_some(),
            "run through the parent test"
        );
        assert!(!requested());
        assert_eq!(check(), Ok(()));
        let flag = install();
        let again = install();
        assert!(Arc::ptr_eq(&flag, &again), "installed once");
        assert!(INSTALLED.get().is_some_and(Result::is_ok));

        // A real SIGINT to this process, as the terminal sends on Ctrl-C.
        let status = std::process::Command::new("kill")
            .args(["-INT", &std::process::id().to_string()])
            .status()
            .expect("the kill command exists on Linux");
        assert!(status.success());
        let deadline = Instant::now() + Duration::from_secs(5);
        while !requested() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(requested(), "the handler set the flag");
        assert!(flag.load(Ordering::SeqCst));
        assert_eq!(check(), Err(Interrupted));
        assert_eq!(Interrupted.to_string(), "interrupted");
        request();
        assert!(requested());
    }
}
