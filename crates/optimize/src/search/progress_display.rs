//! How progress is drawn, kept out of the library: the program installs a
//! [`ProgressDisplay`] once at start-up (the `optimize` binary: indicatif bars on a terminal),
//! in the manner of a logging facade. Without one — or off a terminal — progress is one plain
//! line per iteration or job on stderr (log files, cluster jobs), and nothing when quiet.

use std::sync::OnceLock;

/// A drawn progress bar (thread-safe: rayon workers advance it).
pub trait Bar: Send + Sync {
    fn set_length(&self, len: u64);
    fn set_position(&self, pos: u64);
    fn inc(&self, delta: u64);
    fn set_message(&self, message: String);
    /// Removes the bar.
    fn finish(&self);
}

/// Makes bars.
pub trait ProgressDisplay: Send + Sync {
    /// A bar labelled `prefix` over `len` units named `unit` ("evaluations", "jobs"), at `done`.
    fn bar(&self, prefix: &str, unit: &str, len: u64, done: u64) -> Box<dyn Bar>;
}

static DISPLAY: OnceLock<Box<dyn ProgressDisplay>> = OnceLock::new();

/// Installs the display (once; later calls are ignored).
pub fn install(display: Box<dyn ProgressDisplay>) {
    let _ = DISPLAY.set(display);
}

/// A bar from the installed display, if there is one and stderr is a terminal.
pub fn bar(prefix: &str, unit: &str, len: u64, done: u64) -> Option<Box<dyn Bar>> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    DISPLAY.get().map(|d| d.bar(prefix, unit, len, done))
}
