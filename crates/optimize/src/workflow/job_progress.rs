//! Progress of a phase made of independent jobs (the report's flutter analyses, time
//! histories and sweep points): a bar when stderr is a terminal and the program installed a
//! [`crate::progress_display`], otherwise one plain
//! line per finished job (for log files and cluster jobs), nothing when quiet. Thread-safe, so
//! rayon workers report as they finish.

use crate::progress_display::Bar;
use std::sync::Mutex;
use std::time::Instant;

/// How progress is shown.
enum Display {
    Bar(Box<dyn Bar>),
    Lines,
    Hidden,
}

/// Progress of `total` jobs.
pub struct JobProgress {
    display: Display,
    label: String,
    total: u64,
    /// Jobs finished; the lock also keeps the plain lines in order.
    done: Mutex<u64>,
    started: Instant,
}

impl JobProgress {
    /// A bar on a terminal, plain lines otherwise, nothing if `quiet`.
    pub fn new(label: &str, total: u64, quiet: bool) -> JobProgress {
        let display = if quiet {
            Display::Hidden
        } else {
            match crate::progress_display::bar(label, "jobs", total, 0) {
                Some(bar) => Display::Bar(bar),
                None => Display::Lines,
            }
        };
        JobProgress {
            display,
            label: label.to_string(),
            total,
            done: Mutex::new(0),
            started: Instant::now(),
        }
    }

    /// Records one finished job, described by `what` (e.g. "h-0.1pct at 65 m/s").
    pub fn finished(&self, what: &str) {
        let mut count = self.done.lock().unwrap_or_else(|e| e.into_inner());
        *count += 1;
        let done = *count;
        match &self.display {
            Display::Bar(b) => {
                b.set_message(what.to_string());
                b.inc(1);
            }
            Display::Lines => eprintln!(
                "{}: {done}/{} done, {what} ({:.0} s elapsed)",
                self.label,
                self.total,
                self.started.elapsed().as_secs_f64()
            ),
            Display::Hidden => {}
        }
    }

    /// Removes the bar (the plain lines stay).
    pub fn finish(&self) {
        if let Display::Bar(b) = &self.display {
            b.finish();
        }
    }
}
