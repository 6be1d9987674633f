//! The progress bars of `optimize` on a terminal (indicatif), installed into the library's
//! [`optimize::progress_display`]: studies count evaluations, the report counts jobs (with an
//! ETA).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use optimize::progress_display::{Bar, ProgressDisplay};
use std::time::Duration;

struct Indicatif;

struct IndicatifBar(ProgressBar);

impl Bar for IndicatifBar {
    fn set_length(&self, len: u64) {
        self.0.set_length(len);
    }
    fn set_position(&self, pos: u64) {
        self.0.set_position(pos);
    }
    fn inc(&self, delta: u64) {
        self.0.inc(delta);
    }
    fn set_message(&self, message: String) {
        self.0.set_message(message);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl ProgressDisplay for Indicatif {
    fn bar(&self, prefix: &str, unit: &str, len: u64, done: u64) -> Box<dyn Bar> {
        let b = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        let template = if unit == "evaluations" {
            format!("{{prefix}} {{bar:30}} {{pos}}/{{len}} {unit} {{msg}}")
        } else {
            format!("{{prefix}} {{bar:30}} {{pos}}/{{len}} {unit} {{elapsed_precise}} (ETA {{eta}}) {{wide_msg}}")
        };
        b.set_style(
            ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_prefix(prefix.to_string());
        b.set_position(done);
        if unit == "evaluations" {
            b.enable_steady_tick(Duration::from_secs(1));
        }
        Box::new(IndicatifBar(b))
    }
}

/// Installs the terminal bars.
pub fn install() {
    optimize::progress_display::install(Box::new(Indicatif));
}
