//! Progress bars for long work (simulations, sweeps, fits), on standard error.
//!
//! A bar appears only when standard error is a terminal and the work has already taken
//! longer than [`REVEAL_AFTER`]: short runs, pipes, log files and CI stay free of bar
//! output, and standard output stays clean for tables. Otherwise every method is a cheap
//! no-op, so commands call them unconditionally.
//!
//! [`Progress`] is `Clone + Send + Sync` (it shares one bar), so parallel sweep workers can
//! each call [`Progress::inc`].

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Work shorter than this shows no bar.
pub const REVEAL_AFTER: Duration = Duration::from_millis(700);

const BAR_TEMPLATE: &str =
    "{prefix:.bold} [{bar:32.cyan/blue}] {pos}/{len} {percent:>3}% eta {eta} {msg}";

#[derive(Debug)]
struct Inner {
    bar: ProgressBar,
    started: Instant,
    /// Whether the bar may ever be drawn (standard error is a terminal).
    enabled: bool,
    revealed: AtomicBool,
}

/// A progress bar on standard error that shows itself only for long work on a terminal.
#[derive(Debug, Clone)]
pub struct Progress {
    inner: Arc<Inner>,
}

impl Progress {
    /// A bar for `total` steps, labelled `label` (`simulate`, `sweep 5 x 7`).
    pub fn new(total: u64, label: &str) -> Self {
        Self::build(total, label, std::io::stderr().is_terminal())
    }

    fn build(total: u64, label: &str, enabled: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        // The templates are constants; should one ever fail to parse, the default style
        // still shows progress.
        let style = ProgressStyle::with_template(BAR_TEMPLATE)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(label.to_string());
        Progress {
            inner: Arc::new(Inner {
                bar,
                started: Instant::now(),
                enabled,
                revealed: AtomicBool::new(false),
            }),
        }
    }

    /// Draws the bar once the work has run long enough.
    fn maybe_reveal(&self) {
        let inner = &self.inner;
        if inner.enabled
            && !inner.revealed.load(Ordering::Relaxed)
            && inner.started.elapsed() >= REVEAL_AFTER
            && !inner.revealed.swap(true, Ordering::Relaxed)
        {
            inner.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Advances by `delta` steps.
    pub fn inc(&self, delta: u64) {
        self.inner.bar.inc(delta);
        self.maybe_reveal();
    }

    /// Sets the number of steps done.
    pub fn set_position(&self, position: u64) {
        self.inner.bar.set_position(position);
        self.maybe_reveal();
    }

    /// The text after the bar (`t = 12.5 s`, `best 7.2 mm/s`).
    pub fn set_message(&self, message: impl Into<String>) {
        self.inner.bar.set_message(message.into());
        self.maybe_reveal();
    }

    /// Removes the bar; the command then prints its own summary.
    pub fn finish(&self) {
        self.inner.bar.finish_and_clear();
    }
}

impl Drop for Inner {
    fn drop(&mut self) {
        // A bar left behind by an early return would otherwise stay on the screen.
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_steps_without_a_terminal() {
        let p = Progress::build(100, "simulate", false);
        let worker = p.clone();
        std::thread::spawn(move || worker.inc(40)).join().unwrap();
        p.inc(2);
        p.set_message("t = 1.0 s");
        assert_eq!(p.inner.bar.position(), 42);
        p.set_position(99);
        assert_eq!(p.inner.bar.position(), 99);
        assert!(!p.inner.revealed.load(Ordering::Relaxed));
        p.finish();
        assert!(p.inner.bar.is_finished());
    }

    #[test]
    fn short_work_stays_hidden_even_on_a_terminal() {
        let p = Progress::build(10, "sweep", true);
        p.inc(10);
        // Under REVEAL_AFTER has passed, so nothing was drawn.
        assert!(!p.inner.revealed.load(Ordering::Relaxed));
        p.finish();
    }

    #[test]
    fn long_work_is_revealed_on_a_terminal_only() {
        let on_terminal = Progress::build(10, "fit", true);
        let off_terminal = Progress::build(10, "fit", false);
        std::thread::sleep(REVEAL_AFTER + Duration::from_millis(20));
        on_terminal.inc(1);
        off_terminal.inc(1);
        assert!(on_terminal.inner.revealed.load(Ordering::Relaxed));
        assert!(!off_terminal.inner.revealed.load(Ordering::Relaxed));
        on_terminal.finish();
        off_terminal.finish();
    }
}
