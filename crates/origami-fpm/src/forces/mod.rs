//! Element forces: bars (app. A) and rotational springs (§3.2, app. B), computed per element
//! into per-element force slots. Particles gather their slots in a fixed order
//! ([`crate::integrator`]), so the result does not depend on the number of threads.

pub mod bar;
pub mod crease;
pub mod dihedral;

use crate::model::Model;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Elements per work item; fixed, so that the work split never depends on the thread count.
pub const CHUNK: usize = 128;

/// Scratch buffers owned by the stepper; contents are overwritten every step.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// (2·bars + 4·creases) force on one particle from one element, N (layout: see
    /// [`Model::particle_slots`]).
    pub slot_force: Vec<Vector3<f64>>,
    /// (bars) strain energy ½·(EA/ℓ0)·(ℓ − ℓ0)² at the last evaluation, J.
    pub bar_energy: Vec<f64>,
    /// (creases) spring energy ½·k·ℓ·(θ − θN)² at the last evaluation, J.
    pub crease_energy: Vec<f64>,
    /// (particles) positions being computed for the next step, m.
    pub next_position: Vec<Vector3<f64>>,
    /// (particle chunks) damping power Σ μ·m·v² of each chunk of [`CHUNK`] particles, W.
    pub chunk_power: Vec<f64>,
    /// (particle chunks) whether each chunk's predicted positions are all finite (contact
    /// skips a non-finite prediction, which the run loop reports as an instability).
    pub chunk_finite: Vec<bool>,
    /// (particle chunks) whether contact moved a particle of the chunk this step, so that its
    /// velocities and damping power are taken again.
    pub chunk_touched: Vec<bool>,
    /// Whether element loops run on the rayon pool (large models) or inline (small ones).
    pub parallel: bool,
    /// Contact solver scratch, when the model has contact.
    pub contact: Option<crate::contact::ContactWorkspace>,
    /// Rigid bars: how the projection of the last step ended.
    pub projection: Option<crate::integrator::rigid_bars::Projection>,
    /// Rigid bars: the projection's factorisation and scratch.
    pub rigid: Option<crate::integrator::rigid_bars::RigidBars>,

    /// (ramps) neutral angles before the last ramp move, rad.
    pub ramp_old: Vec<f64>,
}

/// Whether the element and particle loops of `model` run on the rayon pool: more than one
/// thread, and enough elements that a parallel loop pays for its start.
pub fn runs_parallel(model: &Model) -> bool {
    rayon::current_num_threads() > 1 && model.bars() + model.creases() >= 4 * CHUNK
}

impl Workspace {
    /// Buffers sized for `model`; `parallel` is decided once from its size and the pool.
    pub fn new(model: &Model) -> Workspace {
        Workspace {
            slot_force: vec![Vector3::zeros(); model.slots()],
            bar_energy: vec![0.0; model.bars()],
            crease_energy: vec![0.0; model.creases()],
            next_position: vec![Vector3::zeros(); model.particles()],
            chunk_power: vec![0.0; model.particles().div_ceil(CHUNK)],
            chunk_finite: vec![true; model.particles().div_ceil(CHUNK)],
            chunk_touched: vec![false; model.particles().div_ceil(CHUNK)],
            parallel: runs_parallel(model),
            contact: model
                .contact
                .as_ref()
                .map(|_| crate::contact::ContactWorkspace::new(model)),
            projection: None,

            rigid: (!model.elastic_bars()).then(|| crate::integrator::rigid_bars::RigidBars::new(model, 0.0)),
            ramp_old: Vec::with_capacity(model.crease_ramps.len()),
        }
    }
}

/// Evaluates every element at `position`: fills `ws.slot_force`, the element energies, and
/// advances the tracked crease angles `crease_theta` and their directions `crease_dir`;
/// `neutral` (creases, rad) are the neutral angles in force.
/// Rigid bars carry no force (their slots stay zero and are gathered by nobody).
pub fn evaluate(
    model: &Model,
    position: &[Vector3<f64>],
    neutral: &[f64],
    crease_theta: &mut [f64],
    crease_dir: &mut [[f64; 2]],
    ws: &mut Workspace,
) {
    let nb = model.bars();
    let (bar_slots, crease_slots) = ws.slot_force.split_at_mut(2 * nb);
    let bar_work = |(c, (slots, energy)): (usize, BarChunk)| bar::forces(model, position, c * CHUNK, slots, energy);
    let crease_work = |(c, (((slots, energy), theta), dir)): (usize, CreaseChunk)| {
        let tracked = crease::Tracked { theta, dir };
        crease::forces(model, position, neutral, c * CHUNK, slots, energy, tracked)
    };
    let nb_eval = if model.elastic_bars() { nb } else { 0 };
    let (bar_slots, bar_energy) = (&mut bar_slots[..2 * nb_eval], &mut ws.bar_energy[..nb_eval]);
    if ws.parallel {
        bar_slots
            .par_chunks_mut(2 * CHUNK)
            .zip(bar_energy.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(bar_work);
        crease_slots
            .par_chunks_mut(4 * CHUNK)
            .zip(ws.crease_energy.par_chunks_mut(CHUNK))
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
            .zip(ws.crease_energy.chunks_mut(CHUNK))
            .zip(crease_theta.chunks_mut(CHUNK))
            .zip(crease_dir.chunks_mut(CHUNK))
            .enumerate()
            .for_each(crease_work);
    }
}

/// One work item of bars: their slots and energies.
type BarChunk<'a> = (&'a mut [Vector3<f64>], &'a mut [f64]);
/// One work item of creases: slots, energies, tracked θ and directions.
type CreaseChunk<'a> = (
    ((&'a mut [Vector3<f64>], &'a mut [f64]), &'a mut [f64]),
    &'a mut [[f64; 2]],
);
