//! Axial bar forces (paper app. A).
//!
//! The fictitious-motion procedure removes a bar's rigid motion over a step, adds the
//! incremental axial force `EA/ℓ_a·(ℓ_b − ℓ_a)` to the force at t_a, and rotates the result
//! back onto the current direction (A.3–A.4). For a linear elastic bar with constant E·A the
//! increments add up to `EA·Σ(ℓ_{n+1} − ℓ_n)/ℓ_n = EA·ln(ℓ/ℓ0)`, which equals the closed form
//! `N = EA·(ℓ − ℓ0)/ℓ0` to first order in the strain (strains here are ~1e-5). We use the closed
//! form: it is exact for its own potential ½·(EA/ℓ0)·(ℓ − ℓ0)², so the energy balance
//! (eq. 10) closes, and it accumulates no round-off over millions of steps.

use crate::model::Model;
use nalgebra::Vector3;

/// Forces of bars `first..first + energy.len()` into their two slots each (node 0, node 1),
/// and their strain energies.
// Out of line: inlined into the chunk closure of `evaluate`, the loop compiles to more
// instructions per element (callgrind, bench profile).
#[inline(never)]
pub(crate) fn forces(model: &Model, x: &[Vector3<f64>], first: usize, slots: &mut [Vector3<f64>], energy: &mut [f64]) {
    for (o, e) in energy.iter_mut().enumerate() {
        let b = first + o;
        let [p, q] = model.bar_nodes[b];
        let d = x[q as usize] - x[p as usize];
        let len = d.norm();
        let rest = model.bar_rest_length[b];
        let stiffness = model.bar_ea[b] / rest;
        let stretch = len - rest;
        let f = d * (stiffness * stretch / len);
        slots[2 * o] = f;
        slots[2 * o + 1] = -f;
        *e = 0.5 * stiffness * stretch * stretch;
    }
}
