//! Index tables over the creases and force slots: the pattern's symmetries as maps of
//! creases, and every particle's force slots for the gather of the integrator.

use crate::error::{Error, Result};
use crate::pattern::{edge_key, Pattern};
use std::collections::BTreeMap;

/// Every pattern symmetry (a permutation of particles) as a permutation of creases. Creases
/// are keyed by their hinge; symmetries map hinges to hinges.
pub(super) fn crease_symmetries(pattern: &Pattern, crease_nodes: &[[u32; 4]]) -> Result<Vec<Vec<u32>>> {
    let hinge_index: BTreeMap<(u32, u32), u32> = crease_nodes
        .iter()
        .enumerate()
        .map(|(ci, n)| (edge_key(n[1], n[2]), ci as u32))
        .collect();
    pattern
        .symmetries
        .iter()
        .map(|perm| {
            crease_nodes
                .iter()
                .map(|n| {
                    hinge_index
                        .get(&edge_key(perm[n[1] as usize], perm[n[2] as usize]))
                        .copied()
                        .ok_or_else(|| {
                            Error::InvalidPattern("a pattern symmetry does not map creases to creases".into())
                        })
                })
                .collect::<Result<Vec<u32>>>()
        })
        .collect::<Result<Vec<_>>>()
}

/// The gather index: every particle's force slots, in slot order, as (start of each
/// particle's run, slots). Bar b has slots 2b and 2b + 1 (rigid bars have none), crease c
/// the four slots 2·nb + 4c + s that follow.
pub(super) fn slot_index(
    np: usize,
    bar_nodes: &[[u32; 2]],
    crease_nodes: &[[u32; 4]],
    elastic: bool,
) -> (Vec<u32>, Vec<u32>) {
    let nb = bar_nodes.len();
    let nc = crease_nodes.len();
    let mut per_particle: Vec<Vec<u32>> = vec![Vec::new(); np];
    for (b, n) in bar_nodes.iter().enumerate().filter(|_| elastic) {
        per_particle[n[0] as usize].push(2 * b as u32);
        per_particle[n[1] as usize].push(2 * b as u32 + 1);
    }
    for (ci, n) in crease_nodes.iter().enumerate() {
        for (s, &p) in n.iter().enumerate() {
            per_particle[p as usize].push((2 * nb + 4 * ci + s) as u32);
        }
    }
    let mut particle_slot_start = Vec::with_capacity(np + 1);
    let mut particle_slots = Vec::with_capacity(2 * nb + 4 * nc);
    particle_slot_start.push(0);
    for slots in &per_particle {
        particle_slots.extend_from_slice(slots);
        particle_slot_start.push(particle_slots.len() as u32);
    }
    (particle_slot_start, particle_slots)
}
