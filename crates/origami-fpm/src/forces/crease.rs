//! Rotational springs on creases (paper §3.2, eqs. 3–5): U = ½·k·ℓ·(θ − θN)², moment
//! M = k·ℓ·(θ − θN), particle forces f = −M·∂θ/∂x. (App. C drops the ½ of U; we keep it so that
//! M = ∂U/∂θ holds, and use the same U in the energy bookkeeping.)
//!
//! Creases are evaluated [`LANES`] at a time: their wing and hinge vectors are gathered into
//! per-coordinate arrays, and the dihedral and its gradient (app. B) run as plain loops over
//! those arrays, which the compiler turns into SIMD code (AVX2 where the CPU has it, chosen
//! at run time by [`multiversion`]). Each lane is [`crate::geometry::crease_lane`], the same
//! arithmetic as the scalar [`crate::geometry::tracked_dihedral_and_gradient`], so every CPU
//! gives the same bits.

// Lane loops index several per-lane arrays by the lane number.
#![allow(clippy::needless_range_loop)]

use super::{exact, exact_mut, Slot};
use crate::geometry::{crease_lane, tracked_dihedral_and_gradient, SERIES_COS};
use crate::model::Model;
use multiversion::multiversion;
use nalgebra::Vector3;

/// The tracked angle of a run of creases: θ (rad) and (cos θ, sin θ), updated in place.
pub struct Tracked<'a> {
    /// (creases) θ, continuous in time, rad.
    pub theta: &'a mut [f64],
    /// (creases) (cos θ, sin θ).
    pub dir: &'a mut [[f64; 2]],
}

/// Creases per block of the vectorised loops.
const LANES: usize = 8;

/// Forces of creases `first..first + energy.len()` into their four slots each (i, j, k, l),
/// their spring energies, and their tracked angles; `neutral` (creases, rad) are the neutral
/// angles in force.
///
/// Without contact (`contact.mode = "off"`), θ is tracked continuously (previous θ plus its
/// change over the step), so a crease closing through 0 reads negative and its spring pushes
/// it back open instead of wrapping to 2π and driving the panels through each other.
pub(crate) fn forces(
    model: &Model,
    x: &[Vector3<f64>],
    neutral: &[f64],
    first: usize,
    slots: &mut [Slot],
    energy: &mut [f64],
    tracked: Tracked,
) {
    let n = energy.len();
    let full = n - n % LANES;
    let Tracked { theta, dir } = tracked;
    let blocks = slots[..4 * full]
        .chunks_exact_mut(4 * LANES)
        .zip(energy[..full].chunks_exact_mut(LANES))
        .zip(
            theta[..full]
                .chunks_exact_mut(LANES)
                .zip(dir[..full].chunks_exact_mut(LANES)),
        );
    for (o, ((slots, energy), (theta, dir))) in blocks.enumerate() {
        let c = first + o * LANES;
        let block = Block {
            nodes: exact(&model.crease_nodes[c..]),
            stiffness: exact(&model.crease_stiffness[c..]),
            length: exact(&model.crease_length[c..]),
            neutral: exact(&neutral[c..]),
            slots: exact_mut(slots),
            energy: exact_mut(energy),
            theta: exact_mut(theta),
            dir: exact_mut(dir),
        };
        block_forces(x, block);
    }
    for o in full..n {
        let c = first + o;
        let [i, j, k, l] = model.crease_nodes[c].map(|p| p as usize);
        let (delta, grad) = tracked_dihedral_and_gradient(&x[i], &x[j], &x[k], &x[l], &mut dir[o]);
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        theta[o] += delta;
        let dev = theta[o] - neutral[c];
        let moment = kl * dev;
        energy[o] = 0.5 * kl * dev * dev;
        for (slot, g) in slots[4 * o..4 * o + 4].iter_mut().zip(&grad) {
            *slot = Slot((*g * (-moment)).into());
        }
    }
}

/// [`LANES`] consecutive creases: their constants and outputs.
struct Block<'a> {
    /// (lanes × 4) particles i, j, k, l.
    nodes: &'a [[u32; 4]; LANES],
    /// (lanes) stiffness per unit length k, N·m/m/rad, and hinge length ℓ, m.
    stiffness: &'a [f64; LANES],
    length: &'a [f64; LANES],
    /// (lanes) neutral angles in force, rad.
    neutral: &'a [f64; LANES],
    /// (lanes × 4) force slots.
    slots: &'a mut [Slot; 4 * LANES],
    /// (lanes) spring energies, J.
    energy: &'a mut [f64; LANES],
    /// (lanes) tracked θ, rad.
    theta: &'a mut [f64; LANES],
    /// (lanes) (cos θ, sin θ).
    dir: &'a mut [[f64; 2]; LANES],
}

/// A [`LANES`]-wide array of one coordinate.
type Lane = [f64; LANES];

/// One block of creases: the wing and hinge vectors gathered into lanes, the dihedral and
/// gradient in a loop over the lanes that the compiler vectorises, a scalar atan2 for the rare
/// lanes whose θ moved too far for the series, then the moments, energies and slots.
#[multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn block_forces(x: &[Vector3<f64>], b: Block) {
    // r_ij, r_kj, r_kl by coordinate (m); the previous, then the new (cos θ, sin θ).
    let mut r = [[0.0; LANES]; 9];
    let (mut c, mut s): (Lane, Lane) = ([0.0; LANES], [0.0; LANES]);
    for q in 0..LANES {
        let [i, j, k, l] = b.nodes[q].map(|p| p as usize);
        let (xi, xj, xk, xl) = (&x[i], &x[j], &x[k], &x[l]);
        for a in 0..3 {
            r[a][q] = xi[a] - xj[a];
            r[3 + a][q] = xk[a] - xj[a];
            r[6 + a][q] = xk[a] - xl[a];
        }
        [c[q], s[q]] = b.dir[q];
    }
    // ∂θ/∂x of i, j, k, l by coordinate (rad/m); the turn's cos and sin, and its size (rad).
    let mut g = [[0.0; LANES]; 12];
    let (mut cd, mut sd, mut delta): (Lane, Lane, Lane) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for q in 0..LANES {
        let v = |o: usize| [r[o][q], r[o + 1][q], r[o + 2][q]];
        let lane = crease_lane(v(0), v(3), v(6), [c[q], s[q]]);
        [cd[q], sd[q]] = lane.turn;
        [c[q], s[q]] = lane.dir;
        delta[q] = lane.delta;
        for (n, grad) in lane.grad.iter().enumerate() {
            for a in 0..3 {
                g[3 * n + a][q] = grad[a];
            }
        }
    }
    for q in 0..LANES {
        b.dir[q] = [c[q], s[q]];
        let series = cd[q] > SERIES_COS;
        if !series {
            delta[q] = sd[q].atan2(cd[q]);
        }
    }
    let mut moment: Lane = [0.0; LANES];
    for q in 0..LANES {
        let kl = b.stiffness[q] * b.length[q];
        b.theta[q] += delta[q];
        let dev = b.theta[q] - b.neutral[q];
        moment[q] = -(kl * dev);
        b.energy[q] = 0.5 * kl * dev * dev;
    }
    for g in g.iter_mut() {
        for q in 0..LANES {
            g[q] *= moment[q];
        }
    }
    for (q, four) in b.slots.chunks_exact_mut(4).enumerate() {
        for (n, slot) in four.iter_mut().enumerate() {
            *slot = Slot::new([g[3 * n][q], g[3 * n + 1][q], g[3 * n + 2][q]]);
        }
    }
}
