//! Axial bar forces (paper app. A).
//!
//! The fictitious-motion procedure removes a bar's rigid motion over a step, adds the
//! incremental axial force `EA/ℓ_a·(ℓ_b − ℓ_a)` to the force at t_a, and rotates the result
//! back onto the current direction (A.3–A.4). For a linear elastic bar with constant E·A the
//! increments add up to `EA·Σ(ℓ_{n+1} − ℓ_n)/ℓ_n = EA·ln(ℓ/ℓ0)`, which equals the closed form
//! `N = EA·(ℓ − ℓ0)/ℓ0` to first order in the strain (strains here are ~1e-5). We use the closed
//! form: it is exact for its own potential ½·(EA/ℓ0)·(ℓ − ℓ0)², so the energy balance
//! (eq. 10) closes, and it accumulates no round-off over millions of steps.

// Lane loops index several per-lane arrays by the lane number.
#![allow(clippy::needless_range_loop)]

use super::{exact, exact_mut, Slot};
use crate::model::Model;
use multiversion::multiversion;
use nalgebra::Vector3;

/// Bars per block of the vectorised loop.
const L: usize = 8;

/// Forces of bars `first..first + energy.len()` into their two slots each (node 0, node 1),
/// and their strain energies, J: blocks of `L` bars, then the rest one by one.
pub(crate) fn forces(model: &Model, x: &[Vector3<f64>], first: usize, slots: &mut [Slot], energy: &mut [f64]) {
    let n = energy.len();
    let full = n - n % L;
    let blocks = slots[..2 * full]
        .chunks_exact_mut(2 * L)
        .zip(energy[..full].chunks_exact_mut(L));
    for (o, (slots, energy)) in blocks.enumerate() {
        let b = first + o * L;
        let block = Block {
            nodes: exact(&model.bar_nodes[b..]),
            rest: exact(&model.bar_rest_length[b..]),
            ea: exact(&model.bar_ea[b..]),
            slots: exact_mut(slots),
            energy: exact_mut(energy),
        };
        block_forces(x, block);
    }
    for o in full..n {
        let b = first + o;
        let [p, q] = model.bar_nodes[b].map(|p| p as usize);
        let d = x[q] - x[p];
        let (f, e) = bar_lane([d.x, d.y, d.z], model.bar_rest_length[b], model.bar_ea[b]);
        slots[2 * o] = Slot::new(f);
        slots[2 * o + 1] = Slot::new(f.map(|f| -f));
        energy[o] = e;
    }
}

/// `L` consecutive bars: their constants and outputs.
struct Block<'a> {
    /// (bars × 2) end particles.
    nodes: &'a [[u32; 2]; L],
    /// (bars) rest length ℓ0, m, and axial rigidity E·A, N.
    rest: &'a [f64; L],
    ea: &'a [f64; L],
    /// (bars × 2) force slots.
    slots: &'a mut [Slot; 2 * L],
    /// (bars) strain energies, J.
    energy: &'a mut [f64; L],
}

/// The force on node 1 of a bar along `d` = x₁ − x₀ (m), N = EA/ℓ0·(ℓ − ℓ0), and the strain
/// energy ½·(EA/ℓ0)·(ℓ − ℓ0)² (J); node 0 takes −f.
#[inline(always)]
fn bar_lane(d: [f64; 3], rest: f64, ea: f64) -> ([f64; 3], f64) {
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let stiffness = ea / rest;
    let stretch = len - rest;
    let s = stiffness * stretch / len;
    ([d[0] * s, d[1] * s, d[2] * s], 0.5 * stiffness * stretch * stretch)
}

/// One block of bars: the bar vectors gathered into lanes, then [`bar_lane`] in a loop over
/// them that the compiler vectorises.
#[multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn block_forces(x: &[Vector3<f64>], b: Block) {
    let mut d = [[0.0; L]; 3];
    for q in 0..L {
        let [p, r] = b.nodes[q].map(|p| p as usize);
        for a in 0..3 {
            d[a][q] = x[r][a] - x[p][a];
        }
    }
    let mut f = [[0.0; L]; 3];
    let mut e = [0.0; L];
    for q in 0..L {
        let (fq, eq) = bar_lane([d[0][q], d[1][q], d[2][q]], b.rest[q], b.ea[q]);
        [f[0][q], f[1][q], f[2][q]] = fq;
        e[q] = eq;
    }
    *b.energy = e;
    for (q, pair) in b.slots.chunks_exact_mut(2).enumerate() {
        pair[0] = Slot::new([f[0][q], f[1][q], f[2][q]]);
        pair[1] = Slot::new([-f[0][q], -f[1][q], -f[2][q]]);
    }
}
