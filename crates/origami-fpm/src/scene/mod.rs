//! Scenes: what to simulate and how, as the scene file's tables (TOML). Unknown keys are
//! rejected with their name; [`Scene::validate`] checks every value against its range.
//!
//! Angles here are the paper's unsigned dihedral in degrees (0 = pressed together,
//! 180 = flat sheet). Every other value is SI.

mod or_auto;
pub(crate) mod parse;
mod validate;

pub use crate::model::{BarMode, ContactMode, Method, Settle};
pub use crate::pattern::selection::{OneOrMany, TuckSelection};
pub use or_auto::OrAuto;
use serde::{Deserialize, Serialize};

/// A whole scene: pattern, material, crease properties and solver settings.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Which crease pattern, and its size.
    pub pattern: PatternSpec,
    /// Sheet material (default: the paper's Ice paper).
    #[serde(default)]
    pub material: Material,
    /// Neutral angles and stiffness overrides per crease kind.
    #[serde(default)]
    pub creases: Creases,
    /// Time integration, damping, inertia regime and stop rules.
    #[serde(default)]
    pub solver: Solver,
    /// Contact between panels.
    #[serde(default)]
    pub contact: Contact,
    /// `[[crease_group]]`: neutral angle, stiffness or a lock for the Y creases of selected
    /// tucks (Resch patterns), applied in order (a later group overrides an earlier one).
    #[serde(default)]
    pub crease_group: Vec<CreaseGroup>,
    /// `[[support]]`: particles held fixed at their start position.
    #[serde(default)]
    pub support: Vec<Support>,
    /// `[output]`: logs written while the run goes.
    #[serde(default)]
    pub output: Output,
}

/// `[output]`: an MCAP log for Foxglove (off unless `mcap` is given; costs nothing then).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// The MCAP file to write (in a scene file, relative to the scene file's folder).
    pub mcap: Option<String>,
    /// Simulated seconds between logged frames (default 1/60 s: 60 frames per simulated
    /// second).
    pub frame_interval: f64,
    /// Panel colours: `"kind"` (tuck panels / others) or `"tuck"`.
    pub color_by: String,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            mcap: None,
            frame_interval: 1.0 / 60.0,
            color_by: "kind".into(),
        }
    }
}

/// `[[crease_group]]`: the three Y creases of each selected tuck form a group (paper §5.3).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CreaseGroup {
    /// Which tucks (see [`crate::pattern::selection`]).
    pub select: TuckSelection,
    /// Neutral angle of their Y creases, degrees (paper's dihedral).
    #[serde(default)]
    pub neutral_angle_deg: Option<f64>,
    /// Rotational stiffness of their Y creases, N·m/m/rad.
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// Lock their Y creases fully folded (the paper's clips): the tucks are not opened, and
    /// each crease's two wing tips move as one particle, until `release_at`.
    #[serde(default)]
    pub lock: bool,
    /// Simulated time at which the lock is released, s (default: never). The springs of a
    /// locked crease store their energy meanwhile.
    #[serde(default)]
    pub release_at: Option<f64>,
    /// Ramp the neutral angle from this value (degrees) to `neutral_angle_deg` ...
    #[serde(default)]
    pub ramp_from_deg: Option<f64>,
    /// ... linearly over `[t0, t1]` (s): the value is `ramp_from_deg` before t0 and
    /// `neutral_angle_deg` after t1. The work of the ramp enters the energy balance.
    #[serde(default)]
    pub ramp: Option<[f64; 2]>,
}

/// `[[support]]`: fixed particles.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Particle ids held at their start positions.
    pub particles: Vec<u32>,
}

/// `[contact]`: which contact layers run.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// `"auto"` (default: each layer only when the scene can need it), `"on"`, or `"off"`
    /// (panels may pass through each other; faster).
    pub mode: ContactMode,
    /// Force the hinge layer (panels sharing a crease) on or off.
    pub hinge: Option<bool>,
    /// Force the vertex–panel layer (pairs sharing no crease) on or off.
    pub vertex_panel: Option<bool>,
    /// Candidate-list margin, m; default a tenth of the shortest bar.
    pub margin: Option<f64>,
    /// Most detection–correction passes per step before the rigid impact zones; default 2000.
    /// A step that runs out moves the particles of the contacts left as rigid zones (counted
    /// in the summary's `contact.zone_steps`): fewer passes trade time for inelastic, rigid
    /// contact in those steps (docs/design/contact.md, "Rigid impact zones").
    pub max_passes: Option<u32>,
    /// Contact thickness h, m: pairs of features that share no crease are kept h apart (a pair
    /// closer than h is pushed back to h); default 1e-6 of the shortest bar. It must be below
    /// half the margin and below the distance between any two such features at the start.
    pub thickness: Option<f64>,
}

/// The pattern kinds a scene can ask for.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PatternKind {
    /// The triangular Resch pattern with `loops` loops.
    #[default]
    Resch,
    /// Two equilateral triangles and one crease (validation).
    SimpleFold,
    /// Any crease pattern from a FOLD file (`path`; `side` = metres per FOLD unit).
    Fold,
}

/// `[pattern]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PatternSpec {
    /// `"resch"`, `"simple_fold"` or `"fold"` (a FOLD file at `path`).
    pub kind: PatternKind,
    /// Resch: number of loops n ≥ 1 (1 + 3n(n−1) tucks).
    pub loops: Option<u32>,
    /// Resch: top-triangle side `a`; simple fold: triangle side. m.
    pub side: f64,
    /// Simple fold: start dihedral, degrees (paper convention).
    pub initial_dihedral_deg: Option<f64>,
    /// Resch: how far every Y crease is opened from the degenerate fully folded state, degrees.
    pub opening_deg: Option<f64>,
    /// Fold: the FOLD file (in a scene file, relative to the scene file's folder).
    #[serde(default)]
    pub path: Option<String>,
    /// Fold: `"frame"` (default) starts from the file's first 3D folded frame, `"flat"` from
    /// the flat crease pattern.
    #[serde(default)]
    pub start: Option<String>,
}

impl Default for PatternSpec {
    fn default() -> Self {
        PatternSpec {
            kind: PatternKind::Resch,
            loops: Some(1),
            side: 0.03,
            initial_dihedral_deg: None,
            opening_deg: None,
            path: None,
            start: None,
        }
    }
}

/// Default Y-crease opening of the fully folded Resch state, degrees.
pub const DEFAULT_OPENING_DEG: f64 = 0.02;

/// `[material]`: defaults are the paper's Ice paper (§4, app. D).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Sheet thickness h, m.
    pub thickness: f64,
    /// Areal density, kg/m².
    pub areal_density: f64,
    /// Rotational stiffness of a crease per unit length, N·m/m/rad.
    pub crease_stiffness: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            youngs_modulus: 1.30e9,
            thickness: 0.9e-3,
            areal_density: 0.320,
            crease_stiffness: 0.102,
        }
    }
}

/// `[creases]`: neutral angles (paper's unsigned dihedral, degrees) and stiffness overrides.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Creases {
    /// Neutral angle of the Y creases (Resch) or of the crease (simple fold), degrees.
    pub neutral_angle_deg: f64,
    /// Neutral angle of the axis creases; default: their folded angle (120°).
    pub axis_neutral_angle_deg: Option<f64>,
    /// Neutral angle of the tuck edges; default: their folded angle (90°).
    pub tuck_edge_neutral_angle_deg: Option<f64>,
    /// Stiffness of the axis creases, N·m/m/rad; default: `material.crease_stiffness`.
    pub axis_stiffness: Option<f64>,
    /// Stiffness of the tuck edges, N·m/m/rad; default: `material.crease_stiffness`.
    pub tuck_edge_stiffness: Option<f64>,
}

impl Default for Creases {
    fn default() -> Self {
        Creases {
            neutral_angle_deg: 104.05,
            axis_neutral_angle_deg: None,
            tuck_edge_neutral_angle_deg: None,
            axis_stiffness: None,
            tuck_edge_stiffness: None,
        }
    }
}

/// `[solver]`: time integration, the speed–accuracy knobs, stop rules and safety bounds.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// Time step Δt, s, or `"auto"` (default) = `dt_safety` × the critical step of the model.
    pub dt: OrAuto,
    /// Fraction of the critical step that `dt = "auto"` and `mass_scaling = "auto"` aim at.
    pub dt_safety: f64,
    /// Accept a `dt` above the critical step (the run then usually stops as unstable).
    pub allow_unstable_dt: bool,
    /// Damping factor μ of f = −μ·m·v, 1/s.
    pub damping: f64,
    /// Factor on every particle mass (and so on the damping force): 1 = physical inertia;
    /// larger values make a larger Δt stable (dynamic-relaxation mass scaling). `"auto"`:
    /// the smallest factor ≥ 1 that makes the given `dt` equal to `dt_safety` × the critical
    /// step. It changes the dynamics (docs/design/model.md, "Inertia regimes").
    pub mass_scaling: OrAuto,
    /// `"elastic"` (default) or `"rigid"` bars.
    pub bars: BarMode,
    /// `"explicit"` (default: the central difference of eq. 2) or `"implicit"` (backward
    /// Euler with Newton's method: large steps along the damped path to rest).
    pub method: Method,
    /// Implicit: the largest step, s; the step size adapts between `dt` and this.
    pub dt_max: f64,
    /// Implicit: Newton has converged when its last correction moves no particle farther than
    /// this fraction of the shortest bar.
    pub newton_tolerance: f64,
    /// Implicit: most Newton iterations of one step before it is retried with a smaller step.
    pub newton_max_iterations: u32,
    /// `"off"` (default: stop at the first rest) or `"stable"` (at a rest that is not a minimum
    /// of the energy, push along the unstable mode and run on).
    pub settle: Settle,
    /// Factor on every bar's E·A (elastic bars): below 1 raises the critical step as
    /// 1/√factor at the price of larger in-plane strain.
    pub bar_stiffness_scale: f64,
    /// Rigid bars: largest relative length error |ℓ − ℓ0|/ℓ0 the projection leaves.
    pub rigid_tolerance: f64,
    /// Rigid bars: most Newton iterations of the projection per step; not converging stops the run as unstable.
    pub rigid_max_iterations: u32,
    /// Rigid bars: a step that would turn some bar by more than this (estimated from the last
    /// step, degrees) is split into equal sub-steps; 0 never splits. Splitting costs only
    /// while the sheet moves that fast (a ballistic snap); it keeps SHAKE solvable and the
    /// explicit crease forces accurate there.
    pub max_step_rotation_deg: f64,
    /// Rigid bars: most sub-steps one step is split into.
    pub max_substeps: u32,
    /// Simulated time at which the run stops if it has not come to rest, s.
    pub t_end: f64,
    /// Worker threads; 0 = all cores.
    pub threads: usize,
    /// At rest when the kinetic energy stays below `rest_tolerance` × its peak ...
    pub rest_tolerance: f64,
    /// ... for `rest_window` simulated seconds (longer than half the slowest fold period).
    pub rest_window: f64,
    /// Simulated time between energy samples, stability checks, rest checks and observer
    /// calls (the output rate), s.
    pub sample_interval: f64,
    /// Instability bound: a bar strain |ℓ − ℓ0|/ℓ0 above this stops the run.
    pub max_bar_strain: f64,
    /// Instability bound: the energy accounted for (springs + strain + kinetic + dissipated)
    /// exceeding the energy put in by more than this fraction stops the run.
    pub max_energy_growth: f64,
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            dt: OrAuto::Auto,
            dt_safety: 0.5,
            allow_unstable_dt: false,
            damping: 1.6,
            mass_scaling: OrAuto::Value(1.0),
            bars: BarMode::Elastic,
            method: Method::Explicit,
            dt_max: 10.0,
            newton_tolerance: 1e-6,
            newton_max_iterations: 30,
            settle: Settle::Off,
            bar_stiffness_scale: 1.0,
            rigid_tolerance: 1e-10,
            rigid_max_iterations: 1000,
            max_step_rotation_deg: 2.0,
            max_substeps: 64,
            t_end: 10.0,
            threads: 0,
            rest_tolerance: 1e-10,
            rest_window: 2.0,
            sample_interval: 0.01,
            max_bar_strain: 0.1,
            max_energy_growth: 0.05,
        }
    }
}

impl Scene {
    /// Y-crease opening of the Resch start state, degrees.
    pub fn opening_deg(&self) -> f64 {
        self.pattern.opening_deg.unwrap_or(DEFAULT_OPENING_DEG)
    }
}
