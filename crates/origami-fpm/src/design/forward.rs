//! Forward solves of a design: the rest shape of a program of neutral angles. The first is the
//! full unfolding from the folded state (the implicit method, contact off); every later one is
//! a continuation from the nearest rest already solved: Newton on ∇U(x; θN) = 0, whose first
//! step is the tangent predictor x* + (dx*/dθN)·ΔθN, with the implicit unfolding from that rest
//! as the fallback when Newton does not converge. Each rest is polished to a stationary point
//! (saddles included: a D3-symmetric program rests on symmetric states, which can be saddles),
//! so the adjoint's derivatives are those of the rest shape.

use super::variables::Variables;
use crate::analysis::stiffness::TangentStiffness;
use crate::error::{Error, Result};
use crate::forces::{self, crease::Tracked, Forces};
use crate::integrator::sparse_system::Dofs;
use crate::model::{ContactMode, Method, Model, Settle};
use crate::run::{run, NoObserver, StopReason};
use crate::scene::Scene;
use crate::state::State;
use nalgebra::Vector3;

/// Newton has converged when no particle moves farther than this × the shortest bar.
const NEWTON_TOLERANCE: f64 = 1e-10;
/// Newton iterations of one continuation before it falls back on the implicit unfolding.
const NEWTON_ITERATIONS: usize = 25;
/// A Newton step moves no particle farther than this × the shortest bar (a trust region: a
/// long step along a soft mode would stretch the bars and leave the branch).
const MAX_STEP: f64 = 0.5;
/// Newton iterations at the start whose full step may raise the squared residual by up to
/// [`GROWTH`].
const FREE_ITERATIONS: usize = 4;
/// See [`FREE_ITERATIONS`].
const GROWTH: f64 = 1e4;
/// Simulated time the implicit unfoldings may take to come to rest, s.
const UNFOLD_T_END: f64 = 1.0e5;

/// What the forward solves cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ForwardStats {
    /// Rest shapes solved.
    pub solves: u32,
    /// Of them, implicit unfoldings (the first from the folded state, and the fallbacks).
    pub unfoldings: u32,
    /// Newton iterations over all solves (each one factorisation).
    pub newton_iterations: u32,
}

/// A rest shape: the state at a stationary point of the energy and its tangent stiffness.
#[derive(Clone, Debug)]
pub struct Rest {
    /// The state (positions at rest, tracked crease angles), time 0.
    pub state: State,
    /// H = ∇²U there, factored.
    pub stiffness: TangentStiffness,
}

/// The forward model of a design and the rest shapes solved so far.
pub struct Forward {
    /// The design's scene compiled for forward solves: implicit, contact off, no settling.
    model: Model,
    /// (creases) the scene's own neutral angles, rad (the variables replace the Y creases').
    base_neutral: Vec<f64>,
    /// (solves) the neutral angles solved for (creases, rad) and their rest states: by crease,
    /// so that designs with different tyings of the variables share one branch.
    solved: Vec<(Vec<f64>, State)>,
    /// The solve later ones continue from ([`Forward::continue_from_last`]); the nearest
    /// program solved if none.
    base: Option<usize>,
    /// The symmetry group's particle permutations when every program keeps the pattern's
    /// symmetry: each Newton iterate is projected onto the symmetric states, so rounding
    /// cannot feed a saddle's unstable (asymmetric) mode.
    symmetric: Option<Vec<Vec<u32>>>,
    /// The tangent stiffness of the last Newton iterate (its pattern and analyses reused).
    stiffness: Option<TangentStiffness>,
    /// Cost so far.
    pub stats: ForwardStats,
}

impl Forward {
    /// The forward model of `scene` (its pattern, material, supports, locks and solver
    /// settings; run implicitly without contact). Ramps and lock releases are refused: a design
    /// programs constant neutral angles.
    pub fn new(scene: &Scene) -> Result<Forward> {
        for (i, g) in scene.crease_group.iter().enumerate() {
            if g.ramp.is_some() || g.release_at.is_some() {
                let key = if g.ramp.is_some() { "ramp" } else { "release_at" };
                return Err(Error::invalid(
                    &format!("crease_group[{i}].{key}"),
                    "set",
                    "a design programs constant neutral angles: remove the ramp or release from the base scene",
                ));
            }
        }
        let mut forward = scene.clone();
        forward.solver.method = Method::Implicit;
        forward.solver.settle = Settle::Off;
        forward.solver.t_end = UNFOLD_T_END;
        forward.contact.mode = ContactMode::Off;
        forward.output = Default::default();
        let model = crate::compile(&forward)?;
        Ok(Forward {
            base_neutral: model.crease_neutral.clone(),
            model,
            solved: Vec::new(),
            base: None,
            symmetric: None,
            stiffness: None,
            stats: ForwardStats::default(),
        })
    }

    /// Keeps every rest state symmetric, for programs that keep the pattern's symmetry, where
    /// the rest of the scene keeps it too (no locks or supports, symmetric neutral angles and
    /// stiffnesses); false where it does not, and nothing changes.
    pub fn keep_symmetric(&mut self) -> bool {
        let m = &self.model;
        let invariant = |field: &[f64]| {
            (m.crease_symmetries.iter()).all(|perm| {
                perm.iter()
                    .enumerate()
                    .all(|(c, &i)| (field[c] - field[i as usize]).abs() <= 1e-9 * field[c].abs().max(1.0))
            })
        };
        let group = crate::analysis::symmetry::group(m);
        let symmetric = group.len() > 1
            && m.constraints.is_none()
            && invariant(&self.base_neutral)
            && invariant(&m.crease_stiffness);
        self.symmetric = symmetric.then_some(group);
        symmetric
    }

    /// The forward model (its neutral angles those of the last solve).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The rest shape of the program `angles` (variables of `vars`, rad).
    pub fn rest(&mut self, vars: &Variables, angles: &[f64]) -> Result<Rest> {
        let neutral = vars.neutral(&self.base_neutral, angles);
        self.model.crease_neutral.clone_from(&neutral);
        self.stats.solves += 1;
        let nearest = match self.base {
            Some(b) => self.solved.get(b),
            None => (self.solved.iter()).min_by(|a, b| distance(&a.0, &neutral).total_cmp(&distance(&b.0, &neutral))),
        }
        .map(|(a, s)| (a.clone(), s.clone()));
        let state = match nearest {
            None => self.unfold(State::new(&self.model))?,
            Some((from, start)) => match self.continuation((&from, &neutral), &start) {
                Ok(state) => state,
                Err(_) => {
                    self.model.crease_neutral.clone_from(&neutral);
                    self.unfold(at_rest(&self.model, &start))?
                }
            },
        };
        let stiffness = self.stiffness_at(&state)?.clone();
        self.solved.push((neutral, state.clone()));
        Ok(Rest { state, stiffness })
    }

    /// The tangent stiffness at `state`, on the pattern analysed once.
    fn stiffness_at(&mut self, state: &State) -> Result<&TangentStiffness> {
        match &mut self.stiffness {
            Some(k) => k.update(&self.model, state)?,
            None => self.stiffness = Some(TangentStiffness::at(&self.model, state)?),
        }
        Ok(self.stiffness.as_ref().expect("just set"))
    }

    /// Adds `state` (a rest of the program `angles` reached another way, e.g. by the
    /// verifying unfolding from the folded state) as a solve, polished by Newton, and makes it
    /// the base later solves continue from: the optimisation goes on on that branch.
    pub fn anchor(&mut self, vars: &Variables, angles: &[f64], state: &State) -> Result<()> {
        self.model.crease_neutral = vars.neutral(&self.base_neutral, angles);
        let mut start = at_rest(&self.model, state);
        if let Some(group) = &self.symmetric {
            start.position = crate::analysis::symmetry::symmetrize(group, &start.position);
            start.prev_position.clone_from(&start.position);
        }
        let mut polished = start.clone();
        let rest = match self.newton(&mut polished) {
            Ok(()) => polished,
            Err(_) => self.unfold(start)?,
        };
        self.solved.push((self.model.crease_neutral.clone(), rest));
        self.continue_from_last();
        Ok(())
    }

    /// The solve later ones continue from (an index of the solves, in order).
    pub fn base(&self) -> Option<usize> {
        self.base
    }

    /// Makes solve `base` (an index from [`Forward::base`], or 0: the first) the one later
    /// solves continue from; `None`: the nearest solved program.
    pub fn set_base(&mut self, base: Option<usize>) {
        self.base = base.filter(|&b| b < self.solved.len());
    }

    /// Makes the last solve the one later solves continue from. A program can have several
    /// rest shapes; continuing from one base (the optimiser's best point so far) makes the
    /// forward map one branch of them, continuous wherever that branch goes on.
    pub fn continue_from_last(&mut self) {
        self.base = self.solved.len().checked_sub(1);
    }

    /// Newton from the rest `start` of the neutral angles `from` to `to` (creases, rad), in 1,
    /// 2, 4 or 8 equal steps (the first division whose every step converges).
    fn continuation(&mut self, (from, to): (&[f64], &[f64]), start: &State) -> Result<State> {
        let mut last = None;
        for pieces in [1u32, 2, 4, 8] {
            let mut state = start.clone();
            let mut ok = true;
            for k in 1..=pieces {
                let t = k as f64 / pieces as f64;
                self.model.crease_neutral = from.iter().zip(to).map(|(f, g)| f + t * (g - f)).collect();
                if let Err(e) = self.newton(&mut state) {
                    last = Some(e);
                    ok = false;
                    break;
                }
            }
            if ok {
                return Ok(state);
            }
        }
        Err(last.unwrap_or_else(|| Error::Stiffness("no continuation step converged".into())))
    }

    /// The implicit unfolding from `start` to rest, polished by Newton.
    fn unfold(&mut self, mut state: State) -> Result<State> {
        self.stats.unfoldings += 1;
        let report = run(&self.model, &mut state, &mut NoObserver)?.check()?;
        if report.stop_reason != StopReason::Rest {
            return Err(Error::Stiffness(format!(
                "the forward unfolding did not come to rest within {UNFOLD_T_END} s"
            )));
        }
        let mut state = at_rest(&self.model, &state);
        if let Some(group) = &self.symmetric {
            state.position = crate::analysis::symmetry::symmetrize(group, &state.position);
            state.prev_position.clone_from(&state.position);
        }
        self.newton(&mut state)?;
        Ok(state)
    }

    /// Newton on ∇U = 0 from `state` (moved in place), with a backtracking line search on the
    /// residual force.
    fn newton(&mut self, state: &mut State) -> Result<()> {
        let tolerance = NEWTON_TOLERANCE * self.model.shortest_bar();
        let dofs = Dofs::of(&self.model, state.time);
        let mut forces = Forces::new(&self.model);
        let mut current = residual(&self.model, state, &dofs, &mut forces);
        for iteration in 0..NEWTON_ITERATIONS {
            self.stats.newton_iterations += 1;
            let k = self.stiffness_at(state)?;
            let definite = k.definite();
            let mut u = k.solve(&current.1)?;
            let model = &self.model;
            let largest = u.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let limit = MAX_STEP * model.shortest_bar();
            if largest > limit {
                u.iter_mut().for_each(|v| *v *= limit / largest);
            }
            let step = largest.min(limit);
            // U's derivative along u, J (negative: u = H⁻¹·f with f = −∇U).
            let slope: f64 = -current.1.iter().zip(&u).map(|(f, d)| f.dot(d)).sum::<f64>();
            let mut alpha = 1.0;
            let accepted = loop {
                let mut trial = state.clone();
                for (x, du) in trial.position.iter_mut().zip(&u) {
                    *x += du * alpha;
                }
                if let Some(group) = &self.symmetric {
                    trial.position = crate::analysis::symmetry::symmetrize(group, &trial.position);
                }
                let r = residual(model, &mut trial, &dofs, &mut forces);
                // Full steps may raise the residual for a few iterations (the bars' second-order
                // stretch along a rotation), which the next corrections undo.
                // At a minimum (H definite) the energy is the merit (Armijo), which a long step
                // along a soft mode can lower while the residual first grows.
                let allowed = if iteration < FREE_ITERATIONS {
                    GROWTH * current.0
                } else {
                    current.0
                };
                let lower = definite && r.2 <= current.2 + 1e-4 * alpha * slope;
                if r.0 < allowed || lower || step * alpha < tolerance {
                    trial.prev_position.clone_from(&trial.position);
                    *state = trial;
                    current = r;
                    break true;
                }
                alpha *= 0.5;
                if alpha < 1.0 / 64.0 {
                    break false;
                }
            };
            if !accepted {
                return Err(Error::Stiffness("Newton made no progress on the residual force".into()));
            }
            if step * alpha < tolerance {
                return Ok(());
            }
        }
        Err(Error::Stiffness(format!(
            "Newton did not converge in {NEWTON_ITERATIONS} iterations"
        )))
    }
}

/// The free nodes' residual force −∇U (summed over tie groups; held particles dropped) at
/// `state`: its squared norm, N², the force per particle, N, and U, J. Advances the tracked
/// angles.
fn residual(model: &Model, state: &mut State, dofs: &Dofs, forces: &mut Forces) -> (f64, Vec<Vector3<f64>>, f64) {
    let tracked = Tracked {
        theta: &mut state.crease_theta,
        dir: &mut state.crease_dir,
    };
    forces::evaluate(model, (&state.position, &model.crease_neutral), tracked, forces, false);
    let f: Vec<Vector3<f64>> = (0..model.particles())
        .map(|p| forces::particle_force(model, &forces.slot_force, p))
        .collect();
    let mut reduced = vec![0.0; 3 * dofs.nodes()];
    for (p, fp) in f.iter().enumerate() {
        dofs.add_to_node(p, fp, &mut reduced);
    }
    (reduced.iter().map(|v| v * v).sum(), f, forces::potential(forces))
}

/// `state`'s positions and tracked angles at rest at time 0 (a fresh start for a run).
fn at_rest(model: &Model, state: &State) -> State {
    let mut s = State::new(model);
    s.position.clone_from(&state.position);
    s.prev_position.clone_from(&state.position);
    s.crease_theta.clone_from(&state.crease_theta);
    s.crease_dir.clone_from(&state.crease_dir);
    s
}

/// Euclidean distance of two sets of neutral angles, rad.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}
