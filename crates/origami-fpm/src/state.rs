//! The mutable state of a run: everything a step changes, as flat per-particle and
//! per-crease arrays (what is logged and checkpointed).

use crate::model::Model;
use nalgebra::Vector3;

/// State after `step` steps, at time `time`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// (particles) positions x_n, m.
    pub position: Vec<Vector3<f64>>,
    /// (particles) positions x_{n−1} of the previous step, m.
    pub prev_position: Vec<Vector3<f64>>,
    /// (particles) central-difference velocity (x_n − x_{n−2})/(2Δt) at t_{n−1}, m/s: the
    /// newest velocity the scheme defines.
    pub velocity: Vec<Vector3<f64>>,
    /// (creases) dihedral θ tracked continuously through the last force evaluation (at
    /// t_{n−1}), internal convention, rad; may leave [0, 2π) when a crease passes 0 or 2π.
    pub crease_theta: Vec<f64>,
    /// (creases) (cos θ, sin θ) of `crease_theta`: lets the next evaluation find the change
    /// of θ without a full atan2.
    pub crease_dir: Vec<[f64; 2]>,
    /// Simulated time t_n = n·Δt, s.
    pub time: f64,
    /// Steps taken, n.
    pub step: u64,
    /// Work done by the damping forces up to t_{n−1}, Σ_q ∫ μ·m_q·v_q² dt, J.
    pub damping_work: f64,
    /// Damping power Σ μ·m·v² at t_{n−1}, W (for the trapezoidal rule).
    pub damping_power: f64,
    /// Length of the last step, s: Δt, or Δt/k after a step split into k sub-steps.
    pub prev_dt: f64,
    /// Energy taken out by contact forces up to t_{n−1}, −Σ ∫ f_con·v dt, J.
    pub contact_work: f64,
    /// Power −Σ f_con·v of the contact forces at t_{n−1}, W.
    pub contact_power: f64,
    /// (bars; empty for elastic bars) SHAKE multipliers λ of the last rigid-bar projection,
    /// kg·m: the start guess of the next one.
    pub bar_lambda: Vec<f64>,
    /// (creases; empty without ramps) the neutral angles now, rad: the model's, moved by its
    /// ramps ([`crate::model::Ramp`]).
    pub crease_neutral: Vec<f64>,
    /// Work done on the springs by the neutral-angle ramps so far, Σ ∂U/∂θN·dθN, J.
    pub actuation_work: f64,
    /// Energy taken out by the implicit method's numerical dissipation so far (backward
    /// Euler's ½·Δvᵀ·M·Δv and the remainder of its one-sided force work), J; 0 for explicit.
    pub numerical_dissipation: f64,
    /// Contact events so far (penetrations found and removed).
    pub contact_events: u64,
    /// Deepest penetration left after any step so far, m.
    pub contact_max_penetration: f64,
    /// Contact detection passes so far (each step runs at least one).
    pub contact_passes: u64,
    /// Steps that ran out of contact passes (`ContactModel::max_passes`) and fell back on rigid
    /// impact zones.
    pub contact_zone_steps: u64,
    /// Steps left with a penetration that even the impact zones could not remove.
    pub contact_unresolved_steps: u64,
}

impl State {
    /// (creases) the neutral angles in force now, rad.
    pub fn neutral<'a>(&'a self, model: &'a Model) -> &'a [f64] {
        if self.crease_neutral.is_empty() {
            &model.crease_neutral
        } else {
            &self.crease_neutral
        }
    }

    /// Moves the ramped neutral angles to time `t`, keeping the previous values in `old`
    /// (one per ramp) for [`State::book_ramp_work`].
    pub fn ramp_neutral(&mut self, model: &Model, t: f64, old: &mut Vec<f64>) {
        old.clear();
        for r in &model.crease_ramps {
            let c = r.crease as usize;
            old.push(self.crease_neutral[c]);
            self.crease_neutral[c] = r.at(t);
        }
    }

    /// Books the work the last ramp move did on the springs, U(θ, θN new) − U(θ, θN old) at
    /// the angles θ of the evaluation that followed it (`old` from [`State::ramp_neutral`]).
    pub fn book_ramp_work(&mut self, model: &Model, old: &[f64]) {
        for (r, &was) in model.crease_ramps.iter().zip(old) {
            let c = r.crease as usize;
            let now = self.crease_neutral[c];
            if now != was {
                let kl = model.crease_stiffness[c] * model.crease_length[c];
                let th = self.crease_theta[c];
                self.actuation_work += 0.5 * kl * ((th - now).powi(2) - (th - was).powi(2));
            }
        }
    }

    /// The start state: particles at rest at the model's start positions.
    pub fn new(model: &Model) -> State {
        State {
            position: model.particle_initial.clone(),
            prev_position: model.particle_initial.clone(),
            velocity: vec![Vector3::zeros(); model.particles()],
            crease_theta: model.crease_initial.clone(),
            crease_dir: model.crease_initial.iter().map(|t| [t.cos(), t.sin()]).collect(),
            time: 0.0,
            step: 0,
            damping_work: 0.0,
            damping_power: 0.0,
            prev_dt: model.opt.dt,
            contact_work: 0.0,
            contact_power: 0.0,
            bar_lambda: if model.elastic_bars() {
                Vec::new()
            } else {
                vec![0.0; model.bars()]
            },
            crease_neutral: if model.crease_ramps.is_empty() {
                Vec::new()
            } else {
                model.crease_neutral.clone()
            },
            actuation_work: 0.0,
            numerical_dissipation: 0.0,
            contact_events: 0,
            contact_max_penetration: 0.0,
            contact_passes: 0,
            contact_zone_steps: 0,
            contact_unresolved_steps: 0,
        }
    }
}
