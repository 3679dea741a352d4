//! The stepper's working buffers: everything a step needs besides the model and the state,
//! overwritten or carried from step to step (the contact lists, the rigid-bar factorisation).

use super::backward_euler::Implicit;
use super::rigid_bars::{Projection, RigidBars};
use crate::contact::ContactWorkspace;
use crate::forces::Forces;
use crate::model::Model;
use crate::parallel::{self, CHUNK};
use nalgebra::Vector3;

/// Working buffers owned by the stepper; contents are overwritten every step.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// The element forces and energies of the last evaluation.
    pub forces: Forces,
    /// (particles) positions being computed for the next step, m.
    pub(crate) next_position: Vec<Vector3<f64>>,
    /// (particle chunks) damping power Σ μ·m·v² of each chunk of [`CHUNK`] particles, W.
    pub(crate) chunk_power: Vec<f64>,
    /// (particle chunks) whether each chunk's predicted positions are all finite (contact
    /// skips a non-finite prediction, which the run loop reports as an instability).
    pub(crate) chunk_finite: Vec<bool>,
    /// (particle chunks) whether contact moved a particle of the chunk this step, so that its
    /// velocities and damping power are taken again.
    pub(crate) chunk_touched: Vec<bool>,
    /// Whether element loops run on the rayon pool (large models) or inline (small ones).
    pub(crate) parallel: bool,
    /// The contact solver's candidate lists and working buffers, when the model has contact.
    pub contact: Option<ContactWorkspace>,
    /// Rigid bars: how the projection of the last step ended.
    pub(crate) projection: Option<Projection>,
    /// Rigid bars: the projection's factorisation and working buffers.
    pub(crate) rigid: Option<RigidBars>,
    /// (ramps) neutral angles before the last ramp move, rad.
    pub(crate) ramp_old: Vec<f64>,
    /// The implicit method's system, step size and buffers (`solver.method = "implicit"`).
    pub(crate) implicit: Option<Implicit>,
}

impl Workspace {
    /// What the implicit steps did so far; `None` for the explicit method.
    pub fn implicit_stats(&self) -> Option<super::ImplicitStats> {
        self.implicit.as_ref().map(|i| i.stats)
    }

    /// Why the last implicit step failed at the smallest step size, if it did.
    pub(crate) fn implicit_failure(&self) -> Option<&str> {
        self.implicit.as_ref().and_then(|i| i.failure.as_deref())
    }

    /// Buffers sized for `model`; `parallel` is decided once from its size and the pool.
    pub fn new(model: &Model) -> Workspace {
        let chunks = model.particles().div_ceil(CHUNK);
        Workspace {
            forces: Forces::new(model),
            next_position: vec![Vector3::zeros(); model.particles()],
            chunk_power: vec![0.0; chunks],
            chunk_finite: vec![true; chunks],
            chunk_touched: vec![false; chunks],
            parallel: parallel::worth_it(model.bars() + model.creases()),
            contact: model.contact.as_ref().map(|_| ContactWorkspace::new(model)),
            projection: None,
            rigid: (!model.elastic_bars()).then(|| RigidBars::new(model, 0.0)),
            ramp_old: Vec::with_capacity(model.crease_ramps.len()),
            implicit: model.implicit().then(|| Implicit::new(model)),
        }
    }
}
