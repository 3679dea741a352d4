//! What a run calls every sample: observers (progress bars, logs, recorders) and the frame
//! clock they share.

use crate::analysis::energy::EnergySample;
use crate::model::Model;
use crate::state::State;

/// What the observer wants after a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Keep going.
    Continue,
    /// Stop now (the run ends with [`crate::run::StopReason::Interrupted`]).
    Stop,
}

/// Called every `opt.sample_steps` steps with the newest energy sample.
pub trait Observer: Send {
    /// Sees the model, the state and the sample; may stop the run.
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow;
}

/// Which samples are frames: one every `every` simulated seconds, the first at `next`
/// (shared by the observers that record or log frames).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameClock {
    /// Simulated seconds between frames.
    pub every: f64,
    /// Time of the next frame, s.
    pub next: f64,
}

impl FrameClock {
    /// Frames every `every` s from `first`.
    pub fn new(every: f64, first: f64) -> FrameClock {
        FrameClock { every, next: first }
    }

    /// Whether the sample at `time` is a frame (allowing rounding of a part of a step `dt`);
    /// if so, moves on to the next frame time after it.
    pub fn due(&mut self, time: f64, dt: f64) -> bool {
        if time < self.next - 1e-9 * dt {
            return false;
        }
        while self.next <= time + 1e-9 * dt {
            self.next += self.every;
        }
        true
    }
}

/// An observer that only watches.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _: &Model, _: &State, _: &EnergySample) -> Flow {
        Flow::Continue
    }
}
