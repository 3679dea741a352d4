//! What a run's state means: energy bookkeeping, symmetry measures and surface curvature.

pub mod curvature;
pub mod energy;
pub mod stiffness;
pub mod symmetry;

use crate::geometry::{dihedral, unwrap_near};
use crate::model::Model;
use crate::state::State;
use nalgebra::Vector3;

/// (creases) dihedral at the state's current positions, on the branch tracked by the run,
/// internal convention, rad.
pub fn crease_angles(model: &Model, state: &State) -> Vec<f64> {
    crease_angles_at(&model.crease_nodes, &state.position, &state.crease_theta)
}

/// (creases) dihedrals of creases `nodes` at positions `x`, each on the branch nearest its
/// tracked angle in `near`, internal convention, rad.
pub fn crease_angles_at(nodes: &[[u32; 4]], x: &[Vector3<f64>], near: &[f64]) -> Vec<f64> {
    nodes
        .iter()
        .zip(near)
        .map(|(n, &near)| {
            let raw = dihedral(
                &x[n[0] as usize],
                &x[n[1] as usize],
                &x[n[2] as usize],
                &x[n[3] as usize],
            );
            unwrap_near(raw, near)
        })
        .collect()
}

/// The bar with the largest strain |ℓ − ℓ0|/ℓ0 at positions `x`, and that strain.
pub fn max_bar_strain(model: &Model, x: &[Vector3<f64>]) -> (usize, f64) {
    let mut worst = (0, 0.0);
    for (b, &[p, q]) in model.bar_nodes.iter().enumerate() {
        let rest = model.bar_rest_length[b];
        let strain = ((x[p as usize] - x[q as usize]).norm() - rest).abs() / rest;
        if strain > worst.1 {
            worst = (b, strain);
        }
    }
    worst
}

/// Curvature of the top surface at the state's positions ([`curvature`]); `None` for patterns
/// without a top-surface mesh (no tucks, or no face with three tucks).
pub fn surface_curvature(model: &Model, state: &State) -> Option<curvature::Curvature> {
    let mesh = curvature::TopMesh::of(model);
    if mesh.faces.is_empty() {
        return None;
    }
    Some(curvature::curvature(&mesh.positions(&state.position), &mesh.faces))
}
