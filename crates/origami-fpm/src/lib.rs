//! origami-fpm: free, energy-driven unfolding of origami tessellations with the bar-and-particle
//! finite particle method (the Resch-pattern paper; `docs/design/architecture.md` maps the code).
//!
//! Data flows one way: [`Scene`] (what to simulate) → [`compile()`] → [`Model`] (immutable
//! bars, springs, masses) → [`State`] (positions, velocities, time) → [`run()`] (steps,
//! observers) → [`RunReport`] and the outputs of [`io`]; [`simulate()`] is that whole path, the
//! one `origami-fpm run` and the Python module's `run` and `sweep` call.
//!
//! Modules are layered: each imports only the modules listed before it (`tests/layers.rs`
//! checks this): [`error`], `parallel`, [`geometry`], [`pattern`], [`model`], [`scene`],
//! [`state`], [`forces`], [`contact`], [`integrator`], [`compile`](mod@compile),
//! [`analysis`], [`run`](mod@run), [`io`], [`session`], [`design`].
//!
//! Angles: the scene and the summaries use the paper's unsigned dihedral in degrees
//! (0 = pressed together, 180 = flat); the model and state hold the internal θ in radians,
//! θ ∈ [0, 2π) with π = flat (app. B).
#![warn(missing_docs)]

// The layers, lowest first.
pub mod error;

pub(crate) mod parallel;

pub mod geometry;

pub mod pattern;

pub mod model;

pub mod scene;

pub mod state;

pub mod forces;

pub mod contact;

pub mod integrator;

pub mod compile;

pub mod analysis;

pub mod run;

pub mod io;

pub mod session;

pub mod design;

pub use compile::compile;
pub use error::{Error, Instability, Result};
pub use model::Model;
pub use run::{run, Flow, FrameClock, NoObserver, Observer, RunReport, StopReason};
pub use scene::Scene;
pub use session::{simulate, Outputs, Request, Simulation};
pub use state::State;
