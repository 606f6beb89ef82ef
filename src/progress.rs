//! A progress bar of model time with speed and ETA, shown only when stderr is a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// Progress of a run from `t0` to `t_end` (s of model time).
pub struct Progress {
    bar: Option<ProgressBar>,
    t0: f64,
    t_end: f64,
    start: Instant,
    last: Instant,
}

impl Progress {
    /// A bar, hidden when `quiet` or when stderr is not a terminal.
    pub fn new(label: &str, t0: f64, t_end: f64, quiet: bool) -> Self {
        let show = !quiet && std::io::stderr().is_terminal();
        let bar = show.then(|| {
            let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{elapsed_precise}] {bar:30} {msg} (ETA {eta})",
                )
                .expect("a valid template"),
            );
            b.set_prefix(label.to_string());
            b
        });
        Self {
            bar,
            t0,
            t_end,
            start: Instant::now(),
            last: Instant::now(),
        }
    }

    /// Updates at model time `t` (s), at most ten times a second.
    pub fn update(&mut self, t: f64) {
        let Some(bar) = &self.bar else { return };
        let now = Instant::now();
        if now.duration_since(self.last).as_millis() < 100 {
            return;
        }
        self.last = now;
        let frac = ((t - self.t0) / (self.t_end - self.t0).max(1e-300)).clamp(0.0, 1.0);
        bar.set_position((1000.0 * frac) as u64);
        let wall = now.duration_since(self.start).as_secs_f64().max(1e-9);
        bar.set_message(format!(
            "t = {t:.4} / {:.4} s, {:.3e} model s per s",
            self.t_end,
            (t - self.t0) / wall
        ));
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
