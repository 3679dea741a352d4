//! Scene files (TOML): what to simulate and how. Unknown keys are rejected with their name.
//!
//! Angles here are the paper's unsigned dihedral in degrees (0 = pressed together,
//! 180 = flat sheet). Every other value is SI.

use crate::contact::ContactMode;
use crate::error::{Error, Result};
use crate::model::selection::TuckSelection;
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    /// The MCAP file to write (relative to the working directory).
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
    /// Which tucks (see [`crate::model::selection`]).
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
    /// contact in those steps (README, "Contact").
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
    /// `"resch"` or `"simple_fold"`.
    pub kind: PatternKind,
    /// Resch: number of loops n ≥ 1 (1 + 3n(n−1) tucks).
    pub loops: Option<u32>,
    /// Resch: top-triangle side `a`; simple fold: triangle side. m.
    pub side: f64,
    /// Simple fold: start dihedral, degrees (paper convention).
    pub initial_dihedral_deg: Option<f64>,
    /// Resch: how far every Y crease is opened from the degenerate fully folded state, degrees.
    pub opening_deg: Option<f64>,
    /// Fold: the FOLD file (relative paths are relative to the scene file).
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

/// A number, or `"auto"` to let the solver pick it from the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OrAuto {
    /// Picked when the model is built (rule documented at the field).
    Auto,
    /// This value, SI units.
    Value(f64),
}

impl From<f64> for OrAuto {
    fn from(v: f64) -> Self {
        OrAuto::Value(v)
    }
}

impl OrAuto {
    /// The number, if one was given.
    pub fn value(self) -> Option<f64> {
        match self {
            OrAuto::Auto => None,
            OrAuto::Value(v) => Some(v),
        }
    }
}

impl Serialize for OrAuto {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            OrAuto::Auto => s.serialize_str("auto"),
            OrAuto::Value(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for OrAuto {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = OrAuto;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or \"auto\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<OrAuto, E> {
                Ok(OrAuto::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<OrAuto, E> {
                if v == "auto" {
                    Ok(OrAuto::Auto)
                } else {
                    Err(E::custom(format!("expected a number or \"auto\", found \"{v}\"")))
                }
            }
        }
        d.deserialize_any(Visitor)
    }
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
    /// step. It changes the dynamics (paper-notes.md, "inertia regime").
    pub mass_scaling: OrAuto,
    /// `"elastic"` (default) or `"rigid"` bars.
    pub bars: BarMode,
    /// Factor on every bar's E·A (elastic bars): below 1 raises the critical step as
    /// 1/√factor at the price of larger in-plane strain.
    pub bar_stiffness_scale: f64,
    /// Rigid bars: largest relative length error |ℓ − ℓ0|/ℓ0 the projection leaves.
    pub rigid_tolerance: f64,
    /// Rigid bars: most projection sweeps per step; not converging stops the run as unstable.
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
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::parse(&text, path)?;
        if let Some(fold) = &scene.pattern.path {
            let p = Path::new(fold);
            if p.is_relative() {
                if let Some(dir) = path.parent() {
                    scene.pattern.path = Some(dir.join(p).to_string_lossy().into_owned());
                }
            }
        }
        Ok(scene)
    }

    /// Parses and validates scene text; `path` only labels messages.
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let scene: Scene = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().replace('\n', " ");
            Error::SceneSyntax {
                path: path.to_path_buf(),
                message: match e.span() {
                    Some(span) => format!("{}{message}", locate(text, span.start)),
                    None => message,
                },
            }
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Checks every value against its physical range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let p = &self.pattern;
        positive("pattern.side", p.side)?;
        if p.side > 1e3 {
            return Err(Error::field("pattern.side", p.side, "must be at most 1000 m"));
        }
        match p.kind {
            PatternKind::Resch => {
                let loops = p
                    .loops
                    .ok_or_else(|| Error::field("pattern.loops", "missing", "a Resch pattern needs `loops` (>= 1)"))?;
                if loops == 0 {
                    return Err(Error::field("pattern.loops", loops, "needs at least 1 loop"));
                }
                let need = crate::pattern::resch::estimated_bytes(loops);
                let have = available_memory();
                if need > have {
                    return Err(Error::field(
                        "pattern.loops",
                        loops,
                        format!(
                            "needs about {} GiB but {} GiB are available; use fewer loops",
                            need >> 30,
                            have >> 30
                        ),
                    ));
                }
                not_for("pattern.initial_dihedral_deg", p.initial_dihedral_deg, "resch")?;
                not_for("pattern.path", p.path.clone(), "resch")?;
                not_for("pattern.start", p.start.clone(), "resch")?;
                if let Some(o) = p.opening_deg {
                    range("pattern.opening_deg", o, 0.0, 10.0, "must be in (0, 10] degrees")?;
                }
            }
            PatternKind::Fold => {
                not_for("pattern.loops", p.loops, "fold")?;
                not_for("pattern.opening_deg", p.opening_deg, "fold")?;
                not_for("pattern.initial_dihedral_deg", p.initial_dihedral_deg, "fold")?;
                if p.path.is_none() {
                    return Err(Error::field(
                        "pattern.path",
                        "missing",
                        "a FOLD pattern needs the path of its .fold file",
                    ));
                }
                if let Some(start) = &p.start {
                    if start != "frame" && start != "flat" {
                        return Err(Error::field("pattern.start", start, "must be \"frame\" or \"flat\""));
                    }
                }
            }
            PatternKind::SimpleFold => {
                not_for("pattern.path", p.path.clone(), "simple_fold")?;
                not_for("pattern.start", p.start.clone(), "simple_fold")?;
                not_for("pattern.loops", p.loops, "simple_fold")?;
                not_for("pattern.opening_deg", p.opening_deg, "simple_fold")?;
                let d = p.initial_dihedral_deg.ok_or_else(|| {
                    Error::field(
                        "pattern.initial_dihedral_deg",
                        "missing",
                        "a simple fold needs its start dihedral in degrees",
                    )
                })?;
                range(
                    "pattern.initial_dihedral_deg",
                    d,
                    0.0,
                    360.0,
                    "must be in (0, 360) degrees",
                )?;
            }
        }
        let m = &self.material;
        positive("material.youngs_modulus", m.youngs_modulus)?;
        positive("material.thickness", m.thickness)?;
        positive("material.areal_density", m.areal_density)?;
        positive("material.crease_stiffness", m.crease_stiffness)?;
        let c = &self.creases;
        angle("creases.neutral_angle_deg", Some(c.neutral_angle_deg))?;
        angle("creases.axis_neutral_angle_deg", c.axis_neutral_angle_deg)?;
        angle("creases.tuck_edge_neutral_angle_deg", c.tuck_edge_neutral_angle_deg)?;
        if let Some(k) = c.axis_stiffness {
            positive("creases.axis_stiffness", k)?;
        }
        if let Some(k) = c.tuck_edge_stiffness {
            positive("creases.tuck_edge_stiffness", k)?;
        }
        let s = &self.solver;
        if s.threads > 1024 {
            return Err(Error::field(
                "solver.threads",
                s.threads,
                "must be at most 1024 (0 = all cores)",
            ));
        }
        if let Some(dt) = s.dt.value() {
            positive("solver.dt", dt)?;
        }
        match s.mass_scaling {
            OrAuto::Value(m) => positive("solver.mass_scaling", m)?,
            OrAuto::Auto if s.dt == OrAuto::Auto => {
                return Err(Error::field(
                    "solver.mass_scaling",
                    "\"auto\"",
                    "picks masses for a given time step; set solver.dt to a number",
                ))
            }
            OrAuto::Auto => {}
        }
        range("solver.dt_safety", s.dt_safety, 0.0, 1.0, "must be in (0, 1]")?;
        positive("solver.bar_stiffness_scale", s.bar_stiffness_scale)?;
        if s.bars == BarMode::Rigid && s.bar_stiffness_scale != 1.0 {
            return Err(Error::field(
                "solver.bar_stiffness_scale",
                s.bar_stiffness_scale,
                "does not apply to bars = \"rigid\"; remove it",
            ));
        }
        range(
            "solver.rigid_tolerance",
            s.rigid_tolerance,
            0.0,
            1e-3,
            "must be in (0, 1e-3] (relative bar-length error)",
        )?;
        if s.rigid_max_iterations == 0 {
            return Err(Error::field("solver.rigid_max_iterations", 0, "must be at least 1"));
        }
        if !(s.max_step_rotation_deg.is_finite() && (0.0..=90.0).contains(&s.max_step_rotation_deg)) {
            return Err(Error::field(
                "solver.max_step_rotation_deg",
                s.max_step_rotation_deg,
                "must be in [0, 90] degrees (0 never splits a step)",
            ));
        }
        if !(1..=4096).contains(&s.max_substeps) {
            return Err(Error::field(
                "solver.max_substeps",
                s.max_substeps,
                "must be in [1, 4096]",
            ));
        }
        positive("solver.t_end", s.t_end)?;
        positive("solver.rest_tolerance", s.rest_tolerance)?;
        positive("solver.rest_window", s.rest_window)?;
        positive("solver.sample_interval", s.sample_interval)?;
        positive("solver.max_bar_strain", s.max_bar_strain)?;
        positive("solver.max_energy_growth", s.max_energy_growth)?;
        if !(s.damping.is_finite() && s.damping >= 0.0) {
            return Err(Error::field(
                "solver.damping",
                s.damping,
                "must be finite and >= 0 (1/s)",
            ));
        }
        if let Some(m) = self.contact.margin {
            positive("contact.margin", m)?;
        }
        if let Some(h) = self.contact.thickness {
            positive("contact.thickness", h)?;
        }
        if self.contact.max_passes == Some(0) {
            return Err(Error::field("contact.max_passes", 0, "needs at least 1 pass per step"));
        }
        positive("output.frame_interval", self.output.frame_interval)?;
        if self.output.color_by != "kind" && self.output.color_by != "tuck" {
            return Err(Error::field(
                "output.color_by",
                &self.output.color_by,
                "must be \"kind\" or \"tuck\"",
            ));
        }
        for (g, group) in self.crease_group.iter().enumerate() {
            if p.kind != PatternKind::Resch {
                return Err(Error::field(
                    &format!("crease_group[{g}]"),
                    "…",
                    "crease groups select tucks: they need pattern.kind = \"resch\"",
                ));
            }
            crate::model::selection::check(&group.select, &format!("crease_group[{g}].select"))?;
            angle(&format!("crease_group[{g}].neutral_angle_deg"), group.neutral_angle_deg)?;
            if let Some(k) = group.stiffness {
                positive(&format!("crease_group[{g}].stiffness"), k)?;
            }
            let f = |k: &str| format!("crease_group[{g}].{k}");
            if let Some(t) = group.release_at {
                if !group.lock {
                    return Err(Error::field(&f("release_at"), t, "needs lock = true"));
                }
                if !(t.is_finite() && t >= 0.0) {
                    return Err(Error::field(&f("release_at"), t, "must be a time >= 0 (s)"));
                }
            }
            match (group.ramp_from_deg, group.ramp) {
                (None, None) => {}
                (Some(from), Some([t0, t1])) => {
                    angle(&f("ramp_from_deg"), Some(from))?;
                    if group.neutral_angle_deg.is_none() {
                        return Err(Error::field(
                            &f("ramp"),
                            format!("[{t0}, {t1}]"),
                            "needs neutral_angle_deg (the angle the ramp ends at)",
                        ));
                    }
                    if !(t0.is_finite() && t1.is_finite() && 0.0 <= t0 && t0 < t1) {
                        return Err(Error::field(
                            &f("ramp"),
                            format!("[{t0}, {t1}]"),
                            "must be [t0, t1] with 0 <= t0 < t1 (s)",
                        ));
                    }
                }
                (Some(from), None) => {
                    return Err(Error::field(&f("ramp_from_deg"), from, "needs ramp = [t0, t1]"));
                }
                (None, Some([t0, t1])) => {
                    return Err(Error::field(&f("ramp"), format!("[{t0}, {t1}]"), "needs ramp_from_deg"));
                }
            }
            if group.neutral_angle_deg.is_none() && group.stiffness.is_none() && !group.lock {
                return Err(Error::field(
                    &format!("crease_group[{g}]"),
                    "…",
                    "changes nothing: give neutral_angle_deg, stiffness or lock = true",
                ));
            }
        }
        if let Some(dt) = s.dt.value() {
            if s.damping * dt >= 2.0 {
                return Err(Error::field(
                    "solver.damping",
                    s.damping,
                    format!(
                        "mu*dt = {:.3} must stay below 2 for the central difference; lower damping or dt",
                        s.damping * dt
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Y-crease opening of the Resch start state, degrees.
    pub fn opening_deg(&self) -> f64 {
        self.pattern.opening_deg.unwrap_or(DEFAULT_OPENING_DEG)
    }
}

/// "line N: `table.key`: " for a byte offset into scene text (the key when the offset is on
/// a `key = value` line).
fn locate(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_no = text[..offset].matches('\n').count() + 1;
    let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
    let table = text[..offset]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    match (line.split_once('='), table) {
        (Some((key, _)), Some(t)) if !line.starts_with('[') => {
            format!("line {line_no}: `{t}.{}`: ", key.trim())
        }
        (Some((key, _)), None) => format!("line {line_no}: `{}`: ", key.trim()),
        _ => format!("line {line_no}: "),
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::field(field, v, "must be a finite number > 0"))
    }
}

fn range(field: &str, v: f64, lo: f64, hi: f64, reason: &str) -> Result<()> {
    if v.is_finite() && v > lo && v <= hi && !(hi == 360.0 && v == hi) {
        Ok(())
    } else {
        Err(Error::field(field, v, reason))
    }
}

fn angle(field: &str, v: Option<f64>) -> Result<()> {
    match v {
        Some(v) if !(v.is_finite() && v > -180.0 && v < 360.0) => Err(Error::field(
            field,
            v,
            "must be a dihedral in degrees in (-180, 360); 180 = flat",
        )),
        _ => Ok(()),
    }
}

fn not_for<T: std::fmt::Debug>(field: &str, v: Option<T>, kind: &str) -> Result<()> {
    match v {
        Some(v) => Err(Error::field(
            field,
            format!("{v:?}"),
            format!("does not apply to pattern.kind = \"{kind}\"; remove it"),
        )),
        None => Ok(()),
    }
}

/// Memory available to a run, bytes (Linux `MemAvailable`; 8 GiB where it cannot be read).
fn available_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(8 << 30)
}
