//! A one-line progress bar on stderr, drawn only when stderr is a terminal; it is also the
//! run's observer and turns Ctrl-C into a clean stop.

use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::{Flow, Model, Observer, State};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Progress bar and interrupt check.
pub struct Progress {
    t_end: f64,
    draw: bool,
    last: Option<Instant>,
    interrupted: Arc<AtomicBool>,
}

impl Progress {
    /// A bar over `t_end` simulated seconds; drawn if `enabled` and stderr is a terminal.
    pub fn new(t_end: f64, enabled: bool, interrupted: Arc<AtomicBool>) -> Progress {
        Progress {
            t_end,
            draw: enabled && std::io::stderr().is_terminal(),
            last: None,
            interrupted,
        }
    }

    /// Clears the bar's line.
    pub fn finish(&self) {
        if self.draw && self.last.is_some() {
            eprint!("\r{:79}\r", "");
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, _: &Model, _: &State, sample: &EnergySample) -> Flow {
        if self.interrupted.load(Ordering::SeqCst) {
            return Flow::Stop;
        }
        if self.draw && self.last.is_none_or(|t| t.elapsed() > Duration::from_millis(100)) {
            self.last = Some(Instant::now());
            let frac = (sample.time / self.t_end).clamp(0.0, 1.0);
            let filled = (frac * 30.0) as usize;
            eprint!(
                "\r[{}{}] {:5.1}%  t = {:.3} s  kinetic {:.2e} J",
                "#".repeat(filled),
                ".".repeat(30 - filled),
                100.0 * frac,
                sample.time,
                sample.kinetic
            );
            let _ = std::io::stderr().flush();
        }
        Flow::Continue
    }
}
