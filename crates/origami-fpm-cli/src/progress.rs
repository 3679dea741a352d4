//! A one-line progress bar on stderr, drawn only when stderr is a terminal.

use origami_fpm::analysis::energy::EnergySample;
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// Progress bar over the simulated time.
pub struct Progress {
    t_end: f64,
    draw: bool,
    last: Option<Instant>,
}

impl Progress {
    /// A bar over `t_end` simulated seconds; drawn if `enabled` and stderr is a terminal.
    pub fn new(t_end: f64, enabled: bool) -> Progress {
        Progress {
            t_end,
            draw: enabled && std::io::stderr().is_terminal(),
            last: None,
        }
    }

    /// Redraws the bar for `sample`, at most every 100 ms.
    pub fn draw(&mut self, sample: &EnergySample) {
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
    }

    /// Clears the bar's line.
    pub fn finish(&self) {
        if self.draw && self.last.is_some() {
            eprint!("\r{:79}\r", "");
        }
    }
}
