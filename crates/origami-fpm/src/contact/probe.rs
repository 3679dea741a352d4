//! Counters and phase timers of the contact passes, for the contact-cost study (`make
//! contact-cost`, docs/results/contact-cost.md). They are compiled in only with the
//! `contact-probe` feature; without it every call below is empty and the passes are the same
//! code as without this file.
//!
//! The figures are process-wide (atomic counters): a study runs one scene at a time.

/// A part of a contact step, timed.
#[derive(Clone, Copy, Debug)]
pub enum Phase {
    /// Candidate-list builds (at the step's start and inside a round) and the reaches.
    Build,
    /// The triggers and the first pass's selection (`ContactWorkspace::fire`).
    Select,
    /// The hinge layer's detection.
    Hinges,
    /// The vertex–panel and edge–edge detection (resting-plane tests and pair checks).
    Pairs,
    /// The events' rows, their solves and re-linearisations, and the impact zones.
    Events,
}

/// Number of [`Phase`]s.
pub const PHASES: usize = 5;

/// Something counted.
#[derive(Clone, Copy, Debug)]
pub enum Count {
    /// Vertex–panel pairs a first pass selected (fired by the triggers, or woken).
    FirstPassVertexPanel,
    /// Edge–edge pairs a first pass selected.
    FirstPassEdgeEdge,
    /// Pair checks, all passes.
    Checks,
    /// Checks that the reaches cleared.
    ReachClear,
    /// Checks that the distance bound less the relative motion cleared.
    TravelClear,
    /// Checks that the separating plane cleared.
    PlaneClear,
    /// Checks that the distances at the step's ends cleared.
    EndsClear,
    /// Coupled solves of a pass's rows.
    Solves,
    /// Rows in those solves.
    Rows,
    /// Conjugate-gradient iterations of those solves.
    Iterations,
}

/// Number of [`Count`]s.
pub const COUNTS: usize = 10;

/// The figures so far.
#[derive(Clone, Copy, Debug, Default)]
pub struct Figures {
    /// Time per [`Phase`], ns.
    pub nanos: [u64; PHASES],
    /// Per [`Count`].
    pub counts: [u64; COUNTS],
}

/// Whether the probe is compiled in (the `contact-probe` feature).
pub const ENABLED: bool = cfg!(feature = "contact-probe");

#[cfg(feature = "contact-probe")]
mod on {
    use std::sync::atomic::AtomicU64;
    pub(super) static NANOS: [AtomicU64; super::PHASES] = [const { AtomicU64::new(0) }; super::PHASES];
    pub(super) static COUNTS: [AtomicU64; super::COUNTS] = [const { AtomicU64::new(0) }; super::COUNTS];
}

/// Adds `n` to count `c`.
#[inline(always)]
pub(crate) fn count(c: Count, n: usize) {
    #[cfg(feature = "contact-probe")]
    on::COUNTS[c as usize].fetch_add(n as u64, std::sync::atomic::Ordering::Relaxed);
    #[cfg(not(feature = "contact-probe"))]
    let _ = (c, n);
}

/// A clock over the phases of a step: each [`Clock::lap`] books the time since the last one.
pub(crate) struct Clock {
    #[cfg(feature = "contact-probe")]
    last: std::time::Instant,
}

impl Clock {
    /// A clock started now.
    #[inline(always)]
    pub(crate) fn start() -> Clock {
        Clock {
            #[cfg(feature = "contact-probe")]
            last: std::time::Instant::now(),
        }
    }

    /// Books the time since the last lap (or the start) to `phase`.
    #[inline(always)]
    pub(crate) fn lap(&mut self, phase: Phase) {
        #[cfg(feature = "contact-probe")]
        {
            let now = std::time::Instant::now();
            let ns = (now - self.last).as_nanos() as u64;
            on::NANOS[phase as usize].fetch_add(ns, std::sync::atomic::Ordering::Relaxed);
            self.last = now;
        }
        #[cfg(not(feature = "contact-probe"))]
        let _ = phase;
    }
}

/// The figures since the last [`reset`] (zeros without the feature).
pub fn figures() -> Figures {
    #[allow(unused_mut)]
    let mut f = Figures::default();
    #[cfg(feature = "contact-probe")]
    {
        use std::sync::atomic::Ordering::Relaxed;
        for (n, a) in f.nanos.iter_mut().zip(&on::NANOS) {
            *n = a.load(Relaxed);
        }
        for (n, a) in f.counts.iter_mut().zip(&on::COUNTS) {
            *n = a.load(Relaxed);
        }
    }
    f
}

/// Sets every figure to zero.
pub fn reset() {
    #[cfg(feature = "contact-probe")]
    {
        use std::sync::atomic::Ordering::Relaxed;
        on::NANOS.iter().chain(&on::COUNTS).for_each(|a| a.store(0, Relaxed));
    }
}
