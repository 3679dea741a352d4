//! The contact layers a model needs, and their topology: the panels each particle may not
//! pair with, the creases at each particle, and one representative of every tie group.

use crate::contact::broad_phase::by_particle;
use crate::error::{Error, Result};
use crate::model::{ContactMode, ContactModel, Model};
use crate::pattern::Pattern;
use crate::scene::Scene;
use std::f64::consts::TAU;

/// The contact layers the scene needs (see [`ContactModel`]).
///
/// Rules of `mode = "auto"`: the hinge layer runs if some crease could close through 0 or 2π
/// with the energy the system has ([`can_close`]). The vertex–panel layer runs if some vertex
/// has a panel it shares no crease or panel with. `"on"` runs both, `"off"` neither;
/// `contact.hinge` / `contact.vertex_panel` override.
pub(super) fn contact_model(
    model: &Model,
    scene: &Scene,
    pattern: &Pattern,
    crease_panels: Vec<[u32; 2]>,
) -> Result<Option<ContactModel>> {
    let np = model.particles();
    let mut excluded = excluded_panels(model, pattern, &crease_panels);
    let untied = excluded.clone();
    let tie_rep = merge_ties(model, &mut excluded);
    let (excluded_start, flat, any_pair) = flatten(model, excluded);
    let (untied_excluded_start, untied_flat, any_untied) = flatten(model, untied);
    // A released tie lets its particles pair as themselves, with their own exclusions.
    let releases = model
        .constraints
        .as_ref()
        .is_some_and(|c| c.tie_release.iter().any(|r| r.is_finite()));
    let any_pair = any_pair || (releases && any_untied);
    let (creases_start, creases_of) = by_particle(np, model.crease_nodes.iter().copied());
    let can_close = can_close(model);
    let cfg = &scene.contact;
    let (hinge, vertex_panel) = match cfg.mode {
        ContactMode::Auto => (can_close, any_pair),
        ContactMode::On => (true, true),
        ContactMode::Off => (false, false),
    };
    let hinge = cfg.hinge.unwrap_or(hinge) && model.creases() > 0;
    let vertex_panel = cfg.vertex_panel.unwrap_or(vertex_panel) && any_pair;
    if !hinge && !vertex_panel {
        return Ok(None);
    }
    let shortest = model.shortest_bar();
    let longest = model.bar_rest_length.iter().cloned().fold(0.0, f64::max);
    let margin = cfg.margin.unwrap_or(0.1 * shortest);
    let thickness = cfg.thickness.unwrap_or(1e-6 * shortest);
    if thickness >= 0.5 * margin {
        return Err(Error::invalid(
            "contact.thickness",
            thickness,
            format!("must be below half of contact.margin ({margin:e} m): pairs closer than the margin are the only ones checked"),
        ));
    }
    Ok(Some(ContactModel {
        hinge,
        vertex_panel,
        thickness,
        slack: (1e-3 * thickness).max(1e-12 * longest),
        margin,
        tolerance: 1e-12 * longest,
        max_passes: cfg.max_passes.unwrap_or(2000) as usize,
        crease_panels,
        creases_start,
        creases_of,
        excluded_start,
        excluded: flat,
        untied_excluded_start,
        untied_excluded: untied_flat,
        tie_rep,
    }))
}

/// For every particle, the panels it may not pair with: its own panels, and the panel across
/// each crease it is a wing tip of (which it meets along the hinge).
fn excluded_panels(model: &Model, pattern: &Pattern, crease_panels: &[[u32; 2]]) -> Vec<Vec<u32>> {
    let mut excluded: Vec<Vec<u32>> = vec![Vec::new(); model.particles()];
    for (p, tri) in pattern.panels.iter().enumerate() {
        for &v in tri {
            excluded[v as usize].push(p as u32);
        }
    }
    for (n, panels) in model.crease_nodes.iter().zip(crease_panels) {
        excluded[n[3] as usize].push(panels[0]);
        excluded[n[0] as usize].push(panels[1]);
    }
    excluded
}

/// Tied particles sit at one point while their tie holds: they pair as one particle (the
/// smallest of the group), so no pair is made of features that meet at a tie. Gives every
/// particle's representative, and every tied particle the exclusions of its whole group
/// (the broad phase uses both only while the tie holds).
fn merge_ties(model: &Model, excluded: &mut [Vec<u32>]) -> Vec<u32> {
    let mut tie_rep: Vec<u32> = (0..model.particles() as u32).collect();
    if let Some(c) = &model.constraints {
        for g in c.tie_start.windows(2) {
            let group = &c.tied[g[0] as usize..g[1] as usize];
            let Some(&rep) = group.iter().min() else { continue };
            let union: Vec<u32> = group.iter().flat_map(|&p| excluded[p as usize].clone()).collect();
            for &p in group {
                tie_rep[p as usize] = rep;
                excluded[p as usize].clone_from(&union);
            }
        }
    }
    tie_rep
}

/// The exclusion lists sorted, each panel once, in one array with the start of each
/// particle's list; and whether some particle has a panel it may pair with.
fn flatten(model: &Model, mut excluded: Vec<Vec<u32>>) -> (Vec<u32>, Vec<u32>, bool) {
    let mut excluded_start = vec![0u32];
    let mut flat = Vec::new();
    let mut any_pair = false;
    for list in &mut excluded {
        list.sort_unstable();
        list.dedup();
        any_pair |= list.len() < model.panels();
        flat.extend_from_slice(list);
        excluded_start.push(flat.len() as u32);
    }
    (excluded_start, flat, any_pair)
}

/// Whether some crease could close through 0 or 2π: ½·k·ℓ·θN² (or ½·k·ℓ·(2π − θN)²) ≤ the
/// start energy (spring + strain, with 1 % to spare) — no crease can reach an angle whose
/// spring energy exceeds the total — or its neutral angle is ramped.
fn can_close(model: &Model) -> bool {
    let energy = 1.01 * (model.stored_energy() + model.initial_strain_energy());
    let ramped_to = |c: usize| model.crease_ramps.iter().find(|r| r.crease as usize == c).map(|r| r.to);
    (0..model.creases()).any(|c| {
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        let close = |t: f64| 0.5 * kl * t * t <= energy || 0.5 * kl * (TAU - t) * (TAU - t) <= energy;
        // A ramp adds energy and moves the neutral angle: its target counts as reachable.
        close(model.crease_neutral[c]) || ramped_to(c).is_some()
    })
}
