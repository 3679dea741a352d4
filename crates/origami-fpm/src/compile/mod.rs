//! Scene → pattern → model (MuJoCo's compile step): the pattern a scene names, bars on every
//! panel edge, a rotational spring on every edge two panels share, lumped masses, the
//! per-particle gather index, the constraints, the contact topology and the resolved
//! `"auto"` choices. It sits above the integrator, whose critical step it uses to pick Δt.
//!
//! The stages, one file each, in the order [`from_pattern`] runs them: `elements` (masses,
//! bars, creases and their springs), `crease_groups` (the scene's `[[crease_group]]` settings
//! and locks), `constraints` (tie groups and supports), `gather` (crease symmetries,
//! per-particle force slots), `contact` (the contact layers) and `time_step` (the `"auto"`
//! mass scaling and Δt). `pattern` builds the pattern [`compile()`] starts from.

mod constraints;
mod contact;
mod crease_groups;
mod elements;
mod gather;
mod pattern;
mod time_step;

use crate::error::Result;
use crate::model::{Constraints, Model, Options};
use crate::pattern::{CreaseKind, Pattern};
use crate::scene::{Scene, Solver};
use std::f64::consts::{PI, TAU};

/// Validates `scene`, builds the pattern it names and compiles its model.
pub fn compile(scene: &Scene) -> Result<Model> {
    scene.validate()?;
    let pattern = pattern::build(scene)?;
    from_pattern(&pattern, scene)
}

/// Builds the crease pattern `scene` names, without its model: for a FOLD scene this reads
/// and checks the file, so a front end can refuse a bad file when the scene is made.
pub fn build_pattern(scene: &Scene) -> Result<Pattern> {
    pattern::build(scene)
}

/// Turns a pattern into a model with the scene's material, crease and solver settings.
///
/// Masses: each panel's mass (areal density × flat area) is lumped in thirds on its
/// particles, then multiplied by `solver.mass_scaling`. Bars: E·A with A = h·w, where the
/// tributary width w = Σ (adjacent panel area)/(3ℓ0) gives every bar a third of the volume of
/// each panel it borders, so the bars together hold the sheet's volume.
pub fn from_pattern(pattern: &Pattern, scene: &Scene) -> Result<Model> {
    // "auto" mass scaling starts from physical masses and is applied in `pick_time_step`.
    let mass_scaling = scene.solver.mass_scaling.value().unwrap_or(1.0);
    let panels = elements::panels(pattern, &scene.material, mass_scaling)?;
    let el = elements::edges(pattern, scene, &panels)?;
    let mut creases = elements::crease_properties(pattern, scene, &el.crease_nodes, &el.crease_info);
    let groups = crease_groups::apply(pattern, scene, &el.crease_info, &mut creases)?;
    let mut warnings = Vec::new();
    let constraints = constraints::build(pattern, scene, &el.crease_nodes, &groups.locks, &mut warnings)?;
    start_locked_folded(&mut creases.initial, constraints.as_ref());
    let crease_symmetries = gather::crease_symmetries(pattern, &el.crease_nodes)?;
    let elastic = scene.solver.bars == crate::model::BarMode::Elastic;
    let (particle_slot_start, particle_slots) =
        gather::slot_index(pattern.flat.len(), &el.bar_nodes, &el.crease_nodes, elastic);

    let info = &el.crease_info;
    let mut model = Model {
        particle_mass: panels.particle_mass,
        particle_flat: pattern.flat.clone(),
        particle_initial: pattern.initial.clone(),
        bar_nodes: el.bar_nodes,
        bar_rest_length: el.bar_rest_length,
        bar_ea: el.bar_ea,
        crease_group: info
            .iter()
            .map(|i| if i.kind == CreaseKind::Y { i.tuck } else { None })
            .collect(),
        crease_tuck: info.iter().map(|i| i.tuck).collect(),
        crease_kind: info.iter().map(|i| i.kind).collect(),
        crease_assignment: info.iter().map(|i| i.assignment).collect(),
        crease_nodes: el.crease_nodes,
        crease_length: creases.length,
        crease_stiffness: creases.stiffness,
        crease_neutral: creases.neutral,
        crease_initial: creases.initial,
        panel_nodes: pattern.panels.clone(),
        tuck_ring: pattern.tucks.iter().map(|t| t.ring).collect(),
        tuck_centre: pattern.tucks.iter().map(|t| t.centre).collect(),
        particle_symmetries: pattern.symmetries.clone(),
        crease_symmetries,
        particle_slot_start,
        particle_slots,
        contact_mode: scene.contact.mode,
        contact: None,
        constraints,
        crease_ramps: groups.ramps,
        warnings,
        opt: options(&scene.solver, mass_scaling),
    };
    model.contact = contact::contact_model(&model, scene, pattern, el.crease_panels)?;
    time_step::pick_time_step(&mut model, &scene.solver)?;
    Ok(model)
}

/// A locked crease starts exactly folded, its wing tips at one point, where its dihedral is
/// 0 or 2π by rounding alone. It starts on the side a Y crease folds to, θ → 0 (2π − ε becomes
/// −ε): on the other, its spring would push the tied flap the wrong way, and once released the
/// flap would open through its neighbours (the hinge layer holds whichever side θ starts on).
fn start_locked_folded(initial: &mut [f64], constraints: Option<&Constraints>) {
    let Some(c) = constraints else { return };
    for (theta, _) in initial
        .iter_mut()
        .zip(&c.locked_crease)
        .filter(|(t, &locked)| locked && **t > PI)
    {
        *theta -= TAU;
    }
}

/// The solver options of the model; an `"auto"` Δt stays NaN until `time_step` picks it.
fn options(s: &Solver, mass_scaling: f64) -> Options {
    Options {
        dt: s.dt.value().unwrap_or(f64::NAN),
        damping: s.damping,
        mass_scaling,
        bar_stiffness_scale: s.bar_stiffness_scale,
        bars: s.bars,
        method: s.method,
        dt_max: s.dt_max,
        newton_tolerance: s.newton_tolerance,
        newton_max_iterations: s.newton_max_iterations,
        settle: s.settle,
        rigid_tolerance: s.rigid_tolerance,
        rigid_max_iterations: s.rigid_max_iterations,
        max_step_rotation: s.max_step_rotation_deg.to_radians(),
        max_substeps: s.max_substeps,
        dt_safety: s.dt_safety,
        t_end: s.t_end,
        rest_tolerance: s.rest_tolerance,
        rest_window: s.rest_window,
        sample_steps: 1,
        threads: s.threads,
        max_bar_strain: s.max_bar_strain,
        max_energy_growth: s.max_energy_growth,
    }
}
