//! Clean stops on Ctrl-C and SIGTERM alike: one process-wide flag that long loops poll.
//!
//! `main` calls [`listen`] before any verb runs, so every verb answers SIGINT (Ctrl-C) and
//! SIGTERM (`kill`, a batch scheduler, systemd). A simulation, sweep or `drive` session
//! calls [`install`] to say that it polls [`requested`] (or `shutdown::check()?`) in its
//! loop: on the first signal the loop stops at the next step, the command flushes its CSV
//! log, finishes its MCAP file (see `mcap_log`), stops the fin (drive sends zero voltage)
//! and returns [`Interrupted`]; `main` then exits with [`exit_code`], 128 + the signal's
//! number as shells report it (130 for SIGINT, 143 for SIGTERM). A verb that does not poll
//! (nothing to save) exits at once with the same code. A second signal exits at once, for
//! a loop that no longer responds.

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGINT, SIGTERM};

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: u8 = 130;

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
/// The signal that requested the stop (0: none, or [`request`]).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// Whether the running verb polls the flag and saves its work on a stop.
static GRACEFUL: AtomicBool = AtomicBool::new(false);

/// The error a command returns when it stopped because of Ctrl-C or SIGTERM.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

fn flag() -> &'static Arc<AtomicBool> {
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

fn signal_name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "Ctrl-C (SIGINT)",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

fn code_of(signal: i32) -> i32 {
    if signal > 0 {
        128 + signal
    } else {
        i32::from(EXIT_INTERRUPTED)
    }
}

/// The exit code after a stop: 130 for SIGINT (and a stop requested by the program),
/// 143 for SIGTERM.
pub fn exit_code() -> u8 {
    u8::try_from(code_of(SIGNAL.load(Ordering::SeqCst))).unwrap_or(EXIT_INTERRUPTED)
}

/// Starts listening for SIGINT and SIGTERM (once per process). Until a verb calls
/// [`install`], a signal ends the process at once with 128 + its number.
pub fn listen() {
    let result = INSTALLED.get_or_init(|| {
        let mut signals =
            signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(|e| e.to_string())?;
        let handler_flag = flag().clone();
        std::thread::Builder::new()
            .name("ipmc-signals".into())
            .spawn(move || {
                for signal in signals.forever() {
                    let name = signal_name(signal);
                    if handler_flag.swap(true, Ordering::SeqCst) {
                        eprintln!("\n{name} again: exiting now");
                        std::process::exit(code_of(signal));
                    }
                    SIGNAL.store(signal, Ordering::SeqCst);
                    if !GRACEFUL.load(Ordering::SeqCst) {
                        eprintln!("\n{name}: stopped");
                        std::process::exit(code_of(signal));
                    }
                    eprintln!(
                        "\n{name}: stopping after the current step and saving what was computed (send it again to quit at once)"
                    );
                }
            })
            .map_err(|e| e.to_string())?;
        Ok(())
    });
    if let Err(e) = result {
        // Printed only by the first caller, since the result is kept.
        static WARNED: AtomicBool = AtomicBool::new(false);
        if !WARNED.swap(true, Ordering::SeqCst) {
            eprintln!(
                "warning: cannot install the Ctrl-C/SIGTERM handler ({e}); a signal will stop without saving"
            );
        }
    }
}

/// Declares that the running verb polls the stop flag and saves its work on a stop;
/// starts listening if `main` did not. Returns the flag (the same on every call).
pub fn install() -> Arc<AtomicBool> {
    GRACEFUL.store(true, Ordering::SeqCst);
    listen();
    flag().clone()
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
            stderr.contains("Ctrl-C (SIGINT): stopping after the current step"),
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
        assert_eq!(exit_code(), 130);
        assert!(flag.load(Ordering::SeqCst));
        assert_eq!(check(), Err(Interrupted));
        assert_eq!(Interrupted.to_string(), "interrupted");
        request();
        assert!(requested());
    }
}
