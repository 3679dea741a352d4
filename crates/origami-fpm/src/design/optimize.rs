//! The optimisation of a design: L-BFGS (argmin, Moré–Thuente line search) on the programmed
//! angles, each evaluation a forward rest solve and one adjoint solve for the exact gradient.
//!
//! Bounds are kept by the change of variables θ = c + w·sin s (c, w the bounds' centre and
//! half-width): every s is feasible and dθ/ds = w·cos s, so the unconstrained quasi-Newton
//! method applies; a variable at a bound has a zero gradient in s, which the report names
//! (starts are kept just inside the bounds, so that none begins stuck on one).

use super::forward::{Forward, Rest};
use super::objective::{Fit, Objective};
use super::variables::Variables;
use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, Gradient, State as _};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use std::cell::RefCell;

/// L-BFGS memory (pairs of steps kept).
const MEMORY: usize = 7;

/// One evaluation of the design: a forward solve with its fit.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// The stage: `"uniform"` (one angle for every tuck, the first stage) or `"program"` (the
    /// design's own variables).
    pub stage: &'static str,
    /// The programmed angles (the stage's variables), the paper's dihedral, degrees.
    pub angles_deg: Vec<f64>,
    /// The objective: squared relative RMS plus the smoothness term.
    pub objective: f64,
    /// RMS distance of the axis points to the target over the pattern radius.
    pub rms_relative: f64,
}

/// What the optimisation found.
pub struct Optimum {
    /// The best program (variables), rad.
    pub angles: Vec<f64>,
    /// Its rest shape.
    pub rest: Rest,
    /// Its fit.
    pub fit: Fit,
    /// Every evaluation, in order.
    pub history: Vec<Evaluation>,
    /// L-BFGS iterations.
    pub iterations: u64,
    /// Why the optimiser stopped (argmin's termination status, or the error that stopped it).
    pub stopped: String,
}

/// The bound transform of one variable.
#[derive(Clone, Copy, Debug)]
struct Bound {
    centre: f64,
    half: f64,
}

impl Bound {
    fn theta(&self, s: f64) -> f64 {
        self.centre + self.half * s.sin()
    }
    fn dtheta(&self, s: f64) -> f64 {
        self.half * s.cos()
    }
    fn s(&self, theta: f64) -> f64 {
        ((theta - self.centre) / self.half).clamp(-1.0, 1.0).asin()
    }
}

/// An evaluation kept for argmin's second call at the same point: parameters s, value,
/// gradient in s.
type Cached = (Vec<f64>, f64, Vec<f64>);

/// The evaluation context argmin calls into (through shared references: argmin takes the
/// problem by value and calls cost and gradient separately, so both come from one cached
/// forward solve).
struct Problem<'a, 'p> {
    forward: &'a RefCell<Forward>,
    objective: &'a RefCell<Objective>,
    vars: &'a Variables,
    smoothness: f64,
    bound: Bound,
    stage: &'static str,
    /// The last evaluation.
    last: RefCell<Option<Cached>>,
    history: &'a RefCell<Vec<Evaluation>>,
    /// Called after every evaluation; false stops the optimisation.
    progress: RefCell<&'p mut dyn FnMut(&Evaluation) -> bool>,
}

impl Problem<'_, '_> {
    fn evaluate(&self, s: &[f64]) -> std::result::Result<(f64, Vec<f64>), argmin::core::Error> {
        if let Some((p, v, g)) = self.last.borrow().as_ref() {
            if p.as_slice() == s {
                return Ok((*v, g.clone()));
            }
        }
        let angles: Vec<f64> = s.iter().map(|&si| self.bound.theta(si)).collect();
        let (value, grad_theta, rms) = evaluate(self.forward, self.objective, self.vars, self.smoothness, &angles)?;
        let grad: Vec<f64> = (grad_theta.iter().zip(s))
            .map(|(g, &si)| g * self.bound.dtheta(si))
            .collect();
        let e = Evaluation {
            stage: self.stage,
            angles_deg: angles.iter().map(|a| a.to_degrees()).collect(),
            objective: value,
            rms_relative: rms,
        };
        let best = (self.history.borrow().iter()).all(|h| h.objective > value);
        if best {
            self.forward.borrow_mut().continue_from_last();
        }
        let go_on = (self.progress.borrow_mut())(&e);
        self.history.borrow_mut().push(e);
        if !go_on {
            return Err(Error::Interrupted("the design was interrupted".into()).into());
        }
        *self.last.borrow_mut() = Some((s.to_vec(), value, grad.clone()));
        Ok((value, grad))
    }
}

impl CostFunction for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, s: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        self.evaluate(s).map(|e| e.0)
    }
}

impl Gradient for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, s: &Self::Param) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        self.evaluate(s).map(|e| e.1)
    }
}

/// The objective at the program `angles` (variables, rad) and its exact gradient (variables,
/// 1/rad) by the adjoint of the rest state, with the relative RMS of the fit.
pub fn evaluate(
    forward: &RefCell<Forward>,
    objective: &RefCell<Objective>,
    vars: &Variables,
    smoothness: f64,
    angles: &[f64],
) -> Result<(f64, Vec<f64>, f64)> {
    let mut fw = forward.borrow_mut();
    let rest = fw.rest(vars, angles)?;
    let mut obj = objective.borrow_mut();
    let fit = obj.fit(&rest.state.position, false);
    let (f, df_dx) = obj.value_and_gradient(&fit, fw.model().particles());
    let per_crease = rest
        .stiffness
        .neutral_angle_sensitivity(fw.model(), &rest.state, &df_dx)?;
    let (rough, drough) = vars.roughness(angles);
    let grad = (vars.gather(&per_crease).iter().zip(&drough))
        .map(|(g, r)| g + smoothness * r)
        .collect();
    Ok((f + smoothness * rough, grad, fit.rms_relative))
}

/// Minimises the objective from the program `start` (variables, rad) in at most
/// `max_iterations` L-BFGS iterations; `stage` labels the evaluations.
pub fn optimise(
    forward: &RefCell<Forward>,
    objective: &RefCell<Objective>,
    (vars, stage): (&Variables, &'static str),
    (start, smoothness, max_iterations): (&[f64], f64, u64),
    progress: &mut dyn FnMut(&Evaluation) -> bool,
) -> Result<Optimum> {
    let (lo, hi) = vars.bounds;
    let bound = Bound {
        centre: 0.5 * (lo + hi),
        half: 0.5 * (hi - lo),
    };
    let history = RefCell::new(Vec::new());
    let problem = Problem {
        forward,
        objective,
        vars,
        smoothness,
        bound,
        stage,
        last: RefCell::new(None),
        history: &history,
        progress: RefCell::new(progress),
    };
    // A start on a bound would have a zero gradient in s (dθ/ds = 0 there) and never leave
    // it: starts are kept 1% of the range inside.
    let inset = 0.01 * (hi - lo);
    let s0: Vec<f64> = start
        .iter()
        .map(|&a| bound.s(a.clamp(lo + inset, hi - inset)))
        .collect();
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), MEMORY)
        .with_tolerance_grad(1e-10)
        .and_then(|s| s.with_tolerance_cost(1e-10))
        .map_err(|e| Error::Design(format!("optimiser settings: {e}")))?;
    let outcome = Executor::new(problem, solver)
        .configure(|state| state.param(s0).max_iters(max_iterations))
        .run();
    let (iterations, stopped) = match outcome {
        Ok(result) => (
            result.state().get_iter(),
            result.state().get_termination_status().to_string(),
        ),
        Err(e) => match e.downcast::<Error>() {
            Ok(Error::Interrupted(m)) => return Err(Error::Interrupted(m)),
            Ok(other) => (0, format!("stopped by an error: {other}")),
            Err(e) => (0, format!("stopped by an error: {e}")),
        },
    };
    let history = history.into_inner();
    let best = (history.iter())
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .ok_or_else(|| Error::Design("no forward solve succeeded".into()))?;
    let angles: Vec<f64> = best.angles_deg.iter().map(|a| a.to_radians()).collect();
    let rest = forward.borrow_mut().rest(vars, &angles)?;
    let fit = objective.borrow_mut().fit(&rest.state.position, false);
    Ok(Optimum {
        angles,
        rest,
        fit,
        history,
        iterations,
        stopped,
    })
}
