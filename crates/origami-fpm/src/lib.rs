//! origami-fpm: free, energy-driven unfolding of origami tessellations with the bar-and-particle
//! finite particle method (Resch-pattern paper, `paper-resch-fpm.txt`).
//!
//! Data flows one way: [`Scene`] (what to simulate) → [`Model`] (immutable bars, springs,
//! masses) → [`State`] (positions, velocities, time) → [`run()`] (steps, observers) →
//! [`RunReport`] and [`io::summary`].
//!
//! Angles: the scene and the summaries use the paper's unsigned dihedral in degrees
//! (0 = pressed together, 180 = flat); the model and state hold the internal θ in radians,
//! θ ∈ [0, 2π) with π = flat (app. B).
#![warn(missing_docs)]

pub mod analysis;
pub mod contact;
pub mod error;
pub mod forces;
pub mod integrator;
pub mod io;
pub mod model;
pub mod pattern;
pub mod run;
pub mod state;

pub use error::{Error, Result};
pub use io::scene::Scene;
pub use model::Model;
pub use run::{run, Both, Flow, FrameClock, NoObserver, Observer, RunReport, StopReason};
pub use state::State;
