//! How a caller follows a long run and stops it, in the manner of argmin's observers and
//! Clarabel's stop callback: the library reports to a [`Monitor`] — evaluations and
//! iterations (through a [`Bar`] or progress lines), finished jobs, news — hands it the text
//! of its results, and polls it for a stop at evaluation and iteration boundaries. The program
//! decides what is drawn and where (the `optimize` binary: indicatif bars on a terminal, plain
//! lines on stderr otherwise, nothing but the results with `--quiet`) and when to stop (Ctrl-C,
//! SIGTERM). The library itself prints nothing.

/// A drawn progress bar (thread-safe: rayon workers advance it).
pub trait Bar: Send + Sync {
    fn set_length(&self, len: u64);
    fn set_position(&self, pos: u64);
    fn inc(&self, delta: u64);
    fn set_message(&self, message: String);
    /// Removes the bar.
    fn finish(&self);
}

/// What a long run (a study, a batch, a chart, a sizing, a report) reports to and asks of its
/// caller. Called from worker threads.
pub trait Monitor: Send + Sync {
    /// True once the run should end at the next evaluation boundary (after a checkpoint).
    fn should_stop(&self) -> bool {
        false
    }
    /// A bar labelled `prefix` over `len` units named `unit` ("evaluations", "jobs"), at
    /// `done`; `None` (the default) reports progress as [`Monitor::progress`] lines instead.
    fn bar(&self, _prefix: &str, _unit: &str, _len: u64, _done: u64) -> Option<Box<dyn Bar>> {
        None
    }
    /// One line of progress or news for the log: an iteration's best, a finished job, a
    /// resumed run, a cell being evaluated. Not wanted by a quiet caller.
    fn progress(&self, line: &str);
    /// A line the reader must see even when quiet: what an interrupted run kept.
    fn notice(&self, line: &str);
    /// The text of a result for the reader (whole lines, each ending in a newline).
    fn output(&self, text: &str);
}

/// A monitor that shows nothing and never stops: tests, and callers that only want the
/// returned values.
pub struct Silent;

impl Monitor for Silent {
    fn progress(&self, _line: &str) {}
    fn notice(&self, _line: &str) {}
    fn output(&self, _text: &str) {}
}

/// A stop flag as a monitor (raised by another thread, e.g. a signal handler): shows nothing.
impl Monitor for std::sync::atomic::AtomicBool {
    fn should_stop(&self) -> bool {
        self.load(std::sync::atomic::Ordering::SeqCst)
    }
    fn progress(&self, _line: &str) {}
    fn notice(&self, _line: &str) {}
    fn output(&self, _text: &str) {}
}
