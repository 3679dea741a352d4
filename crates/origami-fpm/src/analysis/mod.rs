//! What a run's state means: energy bookkeeping and symmetry measures.

pub mod energy;
pub mod symmetry;

use crate::forces::dihedral::{dihedral, unwrap_near};
use crate::model::Model;
use crate::state::State;

/// (creases) dihedral at the state's current positions, on the branch tracked by the run,
/// internal convention, rad.
pub fn crease_angles(model: &Model, state: &State) -> Vec<f64> {
    let x = &state.position;
    model
        .crease_nodes
        .iter()
        .zip(&state.crease_theta)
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
