//! The solver options a model is compiled with, and the modes a scene chooses between.

use serde::{Deserialize, Serialize};

/// Solver options from the scene's `[solver]` table with every `"auto"` resolved (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Time step Δt, s.
    pub dt: f64,
    /// Damping factor μ, 1/s.
    pub damping: f64,
    /// Factor applied to every particle mass (already included in `particle_mass`).
    pub mass_scaling: f64,
    /// Factor applied to every bar's E·A (already included in `bar_ea`).
    pub bar_stiffness_scale: f64,
    /// Elastic bars, or rigid bars enforced by projection.
    pub bars: BarMode,
    /// The time integrator.
    pub method: Method,
    /// Implicit: the largest step the adaptive step size grows to, s (`dt` is the smallest).
    pub dt_max: f64,
    /// Implicit: a step's Newton iteration has converged when its last correction moves no
    /// particle farther than this fraction of the shortest bar.
    pub newton_tolerance: f64,
    /// Implicit: most Newton iterations of one step before it is retried with a smaller step.
    pub newton_max_iterations: u32,
    /// What a run does at a rest state that is not a minimum.
    pub settle: Settle,
    /// Rigid bars: relative length tolerance of the projection.
    pub rigid_tolerance: f64,
    /// Rigid bars: most projection sweeps per step.
    pub rigid_max_iterations: u32,
    /// Rigid bars: largest bar turn per (sub-)step before a step is split, rad (0: never).
    pub max_step_rotation: f64,
    /// Rigid bars: most sub-steps a step is split into.
    pub max_substeps: u32,
    /// Fraction of the critical step used by `"auto"` choices and suggested after a failure.
    pub dt_safety: f64,
    /// Stop time, s.
    pub t_end: f64,
    /// Rest when kinetic energy ≤ `rest_tolerance` × peak ...
    pub rest_tolerance: f64,
    /// ... for this long, s.
    pub rest_window: f64,
    /// Steps between energy samples, stability checks, rest checks and observer calls.
    pub sample_steps: u64,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Instability bound on any bar's strain |ℓ − ℓ0|/ℓ0.
    pub max_bar_strain: f64,
    /// Instability bound on the energy accounted for beyond the energy put in, as a fraction.
    pub max_energy_growth: f64,
}

/// The time integrator (`solver.method`).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The damped central difference of eq. (2): follows the dynamics, Δt below the critical step.
    #[default]
    Explicit,
    /// Backward Euler, each step a Newton minimisation of the incremental potential on a sparse
    /// Cholesky factor: steps far beyond the critical one along the damped path to rest
    /// (docs/design/implicit.md).
    Implicit,
}

impl Method {
    /// Name used in scenes and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Method::Explicit => "explicit",
            Method::Implicit => "implicit",
        }
    }
}

/// What a run does on coming to rest (`solver.settle`).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Settle {
    /// Stop at the first rest; the summary's `rest` says whether it is a minimum.
    #[default]
    Off,
    /// At a rest state that is not a minimum (a saddle, which a symmetric run can stop on), push
    /// the sheet along its unstable mode and run on, until the rest state is a minimum.
    Stable,
}

/// How bars resist stretching.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BarMode {
    /// Linear elastic bars (app. A): exact for the model, but their axial stiffness sets the
    /// critical time step (~1e-5 s with physical masses).
    #[default]
    Elastic,
    /// Inextensible bars: lengths enforced after every step by iterated projection (SHAKE), so
    /// only the creases and the damping limit Δt. Drops the in-plane strain of the sheet.
    Rigid,
}

impl BarMode {
    /// Name used in summaries.
    pub fn name(self) -> &'static str {
        match self {
            BarMode::Elastic => "elastic",
            BarMode::Rigid => "rigid",
        }
    }
}

/// What the scene asked for. The default, `Auto`, keeps panels from passing through each
/// other wherever the scene can make them; `Off` trades that for speed (contact costs several
/// times the step on large folded patterns while they open: docs/design/contact.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactMode {
    /// Run each layer only when the scene can need it (rules in `compile/contact.rs`).
    #[default]
    Auto,
    /// Run both layers (unless a per-layer switch turns one off).
    On,
    /// No contact: panels may pass through each other.
    Off,
}

impl ContactMode {
    /// Name used in scenes and summaries.
    pub fn name(self) -> &'static str {
        match self {
            ContactMode::Auto => "auto",
            ContactMode::On => "on",
            ContactMode::Off => "off",
        }
    }
}
