//! Element forces: bars (app. A) and rotational springs (§3.2, app. B), computed per element
//! into per-element force slots. Particles gather their slots in a fixed order
//! ([`crate::integrator`]), so the result does not depend on the number of threads.
//!
//! The kernels run blocks of elements at a time as plain loops over per-coordinate arrays,
//! which the compiler vectorises; [`multiversion`] picks the AVX2 build of each kernel at run
//! time where the CPU has it. Neither the SIMD width nor the thread count changes a single
//! operation, so every CPU and thread count gives the same bits.

pub(crate) mod bar;
pub(crate) mod crease;
pub mod hessian;

pub use crease::Tracked;

use crate::model::Model;
use crate::parallel::CHUNK;
use nalgebra::Vector3;
use rayon::prelude::*;

/// The force (x, y, z) of one element on one of its particles, N.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Slot(pub [f64; 3]);

impl Slot {
    /// The slot holding force `f`, N.
    #[inline(always)]
    pub fn new(f: [f64; 3]) -> Slot {
        Slot(f)
    }
}

/// The element forces and energies of the last evaluation, overwritten by every evaluation.
#[derive(Clone, Debug)]
pub struct Forces {
    /// (2·bars + 4·creases) force on one particle from one element (layout: see
    /// [`Model::particle_slots`]).
    pub slot_force: Vec<Slot>,
    /// (bars) strain energy ½·(EA/ℓ0)·(ℓ − ℓ0)² at the last evaluation, J.
    pub bar_energy: Vec<f64>,
    /// (creases) spring energy ½·k·ℓ·(θ − θN)² at the last evaluation, J.
    pub crease_energy: Vec<f64>,
}

impl Forces {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Forces {
        Forces {
            slot_force: vec![Slot::default(); model.slots()],
            bar_energy: vec![0.0; model.bars()],
            crease_energy: vec![0.0; model.creases()],
        }
    }
}

/// Evaluates every element at `position`: fills `out`'s slots and element energies, and
/// advances the tracked crease angles and their directions; `neutral` (creases, rad) are the
/// neutral angles in force; the loops run on the rayon pool if `parallel`.
/// Rigid bars carry no force (their slots stay zero and are gathered by nobody).
pub fn evaluate(
    model: &Model,
    (position, neutral): (&[Vector3<f64>], &[f64]),
    tracked: crease::Tracked,
    out: &mut Forces,
    parallel: bool,
) {
    let crease::Tracked {
        theta: crease_theta,
        dir: crease_dir,
    } = tracked;
    let nb = model.bars();
    let (bar_slots, crease_slots) = out.slot_force.split_at_mut(2 * nb);
    let bar_work = |(c, (slots, energy)): (usize, BarChunk)| bar::forces(model, position, c * CHUNK, slots, energy);
    let crease_work = |(c, (((slots, energy), theta), dir)): (usize, CreaseChunk)| {
        let tracked = crease::Tracked { theta, dir };
        crease::forces(model, position, neutral, c * CHUNK, slots, energy, tracked)
    };
    let nb_eval = if model.elastic_bars() { nb } else { 0 };
    let (bar_slots, bar_energy) = (&mut bar_slots[..2 * nb_eval], &mut out.bar_energy[..nb_eval]);
    if parallel {
        bar_slots
            .par_chunks_mut(2 * CHUNK)
            .zip(bar_energy.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(bar_work);
        crease_slots
            .par_chunks_mut(4 * CHUNK)
            .zip(out.crease_energy.par_chunks_mut(CHUNK))
            .zip(crease_theta.par_chunks_mut(CHUNK))
            .zip(crease_dir.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(crease_work);
    } else {
        bar_slots
            .chunks_mut(2 * CHUNK)
            .zip(bar_energy.chunks_mut(CHUNK))
            .enumerate()
            .for_each(bar_work);
        crease_slots
            .chunks_mut(4 * CHUNK)
            .zip(out.crease_energy.chunks_mut(CHUNK))
            .zip(crease_theta.chunks_mut(CHUNK))
            .zip(crease_dir.chunks_mut(CHUNK))
            .enumerate()
            .for_each(crease_work);
    }
}

/// One work item of bars: their slots and energies.
type BarChunk<'a> = (&'a mut [Slot], &'a mut [f64]);
/// One work item of creases: slots, energies, tracked θ and directions.
type CreaseChunk<'a> = (((&'a mut [Slot], &'a mut [f64]), &'a mut [f64]), &'a mut [[f64; 2]]);

/// The first `N` items of `s` as an array (a kernel block's constants).
fn exact<T, const N: usize>(s: &[T]) -> &[T; N] {
    s[..N].try_into().expect("N items")
}

/// `s`, of length `N`, as an array (a kernel block's outputs).
fn exact_mut<T, const N: usize>(s: &mut [T]) -> &mut [T; N] {
    s.try_into().expect("N items")
}

/// The force on particle `p`: the sum of its slots in `slot_force` ([`gather`]), N.
#[inline]
pub fn particle_force(model: &Model, slot_force: &[Slot], p: usize) -> Vector3<f64> {
    let (a, b) = (
        model.particle_slot_start[p] as usize,
        model.particle_slot_start[p + 1] as usize,
    );
    gather(&model.particle_slots[a..b], slot_force)
}

/// Σ ½·(EA/ℓ0)·(ℓ − ℓ0)² + Σ ½·k·ℓ·(θ − θN)² of the last evaluation: the potential U, J.
pub fn potential(f: &Forces) -> f64 {
    f.bar_energy.iter().sum::<f64>() + f.crease_energy.iter().sum::<f64>()
}

/// The sum of the force slots `slots` of `slot_force`, N: the even-numbered and the
/// odd-numbered ones in two running sums (two independent add chains), then the two added.
#[inline]
pub fn gather(slots: &[u32], slot_force: &[Slot]) -> Vector3<f64> {
    let mut f = [[0.0; 3]; 2];
    let pairs = slots.chunks_exact(2);
    let last = pairs.remainder();
    for pair in pairs {
        for (f, &s) in f.iter_mut().zip(pair) {
            let add = &slot_force[s as usize].0;
            for a in 0..3 {
                f[a] += add[a];
            }
        }
    }
    if let [s] = last {
        let add = &slot_force[*s as usize].0;
        for a in 0..3 {
            f[0][a] += add[a];
        }
    }
    Vector3::new(f[0][0] + f[1][0], f[0][1] + f[1][1], f[0][2] + f[1][2])
}
