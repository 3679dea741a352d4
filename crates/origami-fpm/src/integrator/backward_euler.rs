//! One step of the implicit method: backward Euler on the damped model, each step a Newton
//! minimisation of the incremental potential, with an adaptive step size.
//!
//! M·(v₁ − v₀)/h + μ·M·v₁ = f(x₁) with v₁ = (x₁ − x₀)/h is the stationarity condition of
//! E(x) = (1 + μh)/(2h²)·(x − x̂)ᵀ·M·(x − x̂) + U(x), x̂ = x₀ + h·v₀/(1 + μh), whose Hessian is
//! (1 + μh)/h²·M + ∇²U. Newton's direction comes from the sparse Cholesky factor of that matrix
//! (the element Hessians exact while it stays definite, made definite otherwise), with each
//! bar's transverse stiffness taken from a tension the iteration carries (the mixed form of
//! the bar: see [`attempt`]), and a backtracking line search on E makes every iteration lower
//! E. A step that does not converge is taken again at a quarter of its length; one that
//! converges with few factorisations lets the next one grow, up to `dt_max`.
//!
//! Energy: backward Euler takes out W_num = ½·Δvᵀ·M·Δv + (x₁ − x₀)·∇U(x₁) − (U(x₁) − U(x₀)) per
//! step besides the damping work μ·h·v₁ᵀ·M·v₁, so the ledger closes to the Newton tolerance.

// Per-particle loops index several per-particle arrays by the particle id.
#![allow(clippy::needless_range_loop)]

use super::sparse_system::{Definite, Dofs, SparseSystem, NONE};
use crate::contact::gaps::{self, Gap, Hinge};
use crate::contact::{self, solve::Mobility, ContactWorkspace};
use crate::forces::{self, crease::Tracked, Forces};
use crate::geometry::dihedral_and_gradient;
use crate::model::ContactModel;
use crate::model::Model;
use crate::state::State;
use nalgebra::Vector3;

/// A step that converged with at most this many factorisations lets the next one double (with
/// 3 the step outgrows the fast early unfolding, and its path drifts from the explicit one).
const EASY_FACTORISATIONS: u64 = 2;
/// A step that needed more than this many factorisations halves the next one.
const HARD_FACTORISATIONS: u64 = 6;
/// Most halvings of the line search before the Newton iteration is given up.
const LINE_SEARCH_HALVINGS: u32 = 30;
/// Armijo's sufficient-decrease factor of the line search.
const ARMIJO: f64 = 1e-4;
/// A Newton iteration reusing the factor whose correction is more than this fraction of the
/// last one's makes the next iteration factor anew.
const REFACTOR_RATIO: f64 = 0.25;
/// The next iteration reuses the factor only after a correction that moved no particle
/// farther than this fraction of the shortest bar (52 µm on the Resch pattern of 30 mm): beyond
/// it the bars' turn changes the matrix too much for the old factor to converge.
const CHORD_RANGE: f64 = 3e-3;

/// The pairs within this fraction of the contact margin (17 µm on the Resch pattern of 30 mm,
/// the penalty's offset) at a step's start or its predicted end get a gap penalty in its
/// Newton solve ([`Penalty`]).
const GAP_REACH: f64 = 0.01;

/// The penalty starts this fraction of the shortest bar outside the exact contact layers (the
/// thickness, the hinge margin), so that it holds a pressed pair before the exact correction
/// sees it: 17 µm on the Resch pattern of 30 mm, over which κ carries about 6 N.
const PENALTY_OFFSET: f64 = 1e-3;
/// The penalty's offset, m.
fn penalty_offset(model: &Model) -> f64 {
    PENALTY_OFFSET * model.shortest_bar()
}

/// A step whose exact contact correction moves a particle farther than this fraction of the
/// shortest bar is taken again shorter: the correction is one linearised Newton step, and
/// beyond this it strains the bars it turns.
const CONTACT_RANGE: f64 = 0.05;

/// A pair a failed attempt met keeps its penalty while its gap stays within this fraction of
/// the contact margin.
const MISSED_REACH: f64 = 0.1;

/// A pattern may hold this many contact pairs beyond twice those a step needs before it is
/// analysed anew for fewer.
const SPARE_PAIRS: usize = 64;

/// What the implicit method keeps between steps.
#[derive(Clone, Debug)]
pub(crate) struct Implicit {
    /// The Newton system of the free degrees of freedom in force.
    system: Option<SparseSystem>,
    /// Tie groups released when `system` was built.
    released: usize,
    /// The next step's length, s.
    pub(crate) h: f64,
    /// Totals over the run.
    pub(crate) stats: ImplicitStats,
    /// Why the last step failed at the smallest step size, if it did.
    pub(crate) failure: Option<String>,
    /// Working buffers: the iterate (particles, m), the x̂ of the step (particles, m), the
    /// Newton right-hand side and direction (3·nodes), the trial positions (particles, m),
    /// tracked crease angles of the trial (creases, rad) and their directions, the neutral
    /// angles at the step's end (creases, rad).
    x: Vec<Vector3<f64>>,
    x_hat: Vec<Vector3<f64>>,
    rhs: Vec<f64>,
    trial: Vec<Vector3<f64>>,
    theta: Vec<f64>,
    dir: Vec<[f64; 2]>,
    neutral: Vec<f64>,
    /// (ramps) neutral angles before the last accepted step's ramp move, rad.
    ramp_old: Vec<f64>,
    /// Whether element loops run on the rayon pool (decided once from the model's size).
    parallel: bool,
    /// Forces and energies at the trial point.
    trial_forces: Forces,
    /// (bars) each bar's tension as the Newton iteration carries it, N.
    tension: Vec<f64>,
    /// (contact) the gaps of the pairs that start the step close, and the creases that start
    /// it near closing ([`Penalty`]).
    gaps: Vec<Gap>,
    hinges: Vec<Hinge>,
    /// (contact) the gaps of the pairs a failed attempt of this step met without a penalty:
    /// the next attempt adds them to its own.
    missed: Vec<Gap>,
    /// (contact) the penalty's stiffness κ, N/m ([`Penalty`]).
    kappa: f64,
}

/// What the implicit steps of a run did (the summary's `solver.implicit`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ImplicitStats {
    /// Factorisations of the Newton matrix, all.
    pub factorisations: u64,
    /// Stored entries of the matrix's upper triangle.
    pub matrix_entries: u64,
    /// Largest step taken, s.
    pub max_step: f64,
    /// Newton iterations, all steps.
    pub newton_iterations: u64,
    /// Factorisations with the element Hessians made positive semi-definite (the exact matrix
    /// was not positive definite, or gave no descent): the bars' compressive transverse term
    /// clamped at 0, and where that was not enough every element's Hessian projected.
    pub projected_factorisations: u64,
    /// Steps taken again at a quarter of their length after Newton failed.
    pub rejected_steps: u64,
    /// Unknowns of the Newton system (3 per free node).
    pub unknowns: u64,
}

impl Implicit {
    /// The solver's buffers for `model`; the system is built at the first step.
    pub(crate) fn new(model: &Model) -> Implicit {
        let (np, nc) = (model.particles(), model.creases());
        Implicit {
            system: None,
            released: 0,
            h: model.opt.dt,
            stats: ImplicitStats::default(),
            failure: None,
            x: vec![Vector3::zeros(); np],
            x_hat: vec![Vector3::zeros(); np],
            rhs: Vec::new(),
            trial: vec![Vector3::zeros(); np],
            theta: vec![0.0; nc],
            dir: vec![[1.0, 0.0]; nc],
            neutral: model.crease_neutral.clone(),
            ramp_old: Vec::with_capacity(model.crease_ramps.len()),
            parallel: crate::parallel::worth_it(model.bars() + model.creases()),
            trial_forces: Forces::new(model),
            tension: vec![0.0; model.bars()],
            gaps: Vec::new(),
            hinges: Vec::new(),
            missed: Vec::new(),
            kappa: Penalty::stiffness(model),
        }
    }
}

/// Advances `state` by one implicit step (of the adaptive length `imp.h`, cut to land on
/// the next scheduled change and on `t_end`); `forces` ends holding the evaluation at the new
/// positions. On failure at the smallest step (`opt.dt`), `imp.failure` says why and `state`
/// is unchanged.
pub(crate) fn step(
    model: &Model,
    state: &mut State,
    imp: &mut Implicit,
    forces: &mut Forces,
    mut contact: Option<&mut ContactWorkspace>,
) {
    if state.step == 0 {
        // The energies at the start, which the first step's ledger entries start from.
        let tracked = (&mut imp.theta[..], &mut imp.dir[..]);
        evaluate(
            model,
            state,
            (&state.position, state.neutral(model)),
            tracked,
            forces,
            imp.parallel,
        );
    }
    let planned = imp.h;
    let mut h = planned.min(until_next_change(model, state.time));
    let cut = h < planned;
    loop {
        let before = imp.stats.factorisations;
        match attempt(model, state, imp, forces, contact.as_deref_mut(), h) {
            Ok(()) => {
                let factorisations = imp.stats.factorisations - before;
                imp.stats.max_step = imp.stats.max_step.max(h);
                // A step cut short to land on a scheduled change says nothing against the
                // planned length.
                let base = if cut { planned.max(h) } else { h };
                let next = if factorisations > HARD_FACTORISATIONS {
                    0.5 * h
                } else if factorisations <= EASY_FACTORISATIONS {
                    2.0 * base
                } else {
                    base
                };
                imp.h = next.clamp(model.opt.dt, model.opt.dt_max);
                return;
            }
            Err(why) => {
                if h <= model.opt.dt {
                    imp.failure = Some(why);
                    return;
                }
                imp.stats.rejected_steps += 1;
                h = (0.25 * h).max(model.opt.dt);
            }
        }
    }
}

/// The time from `t` to the next scheduled change (lock release, ramp end), ramp start or
/// `t_end`, s: steps end on them, so that a step's neutral angles and ties are those of its end
/// throughout.
fn until_next_change(model: &Model, t: f64) -> f64 {
    let starts = model.crease_ramps.iter().map(|r| r.t0);
    let next = (model.scheduled_events().into_iter())
        .chain(starts)
        .chain([model.opt.t_end])
        .filter(|&s| s.is_finite() && s > t * (1.0 + 1e-12) + 1e-300)
        .fold(f64::INFINITY, f64::min);
    next - t
}

/// One step of length `h`: Newton on E from x₀ + h·v₀. On success `state` and `forces` are at
/// the step's end; on failure, why (`state` untouched).
///
/// The Newton matrix takes each bar's transverse (geometric) stiffness t/ℓ from a tension t
/// that the iteration carries instead of from the bar's length (the mixed form of the bar
/// with its tension eliminated, which leaves the right-hand side −∇E as it is): t starts at
/// the step's start tension and follows the bar's *linearised* length,
/// t ← t + α·(k·(ℓ − ℓ0 + n·Δd/α) − t). A correction along a soft bending mode turns stiff
/// bars and stretches them to second order; through ℓ that stretch would stiffen the soft
/// modes until it is undone, through t it does not. The iteration converges to the same
/// minimum of E; only its path changes (quadratic from the first iterations instead of
/// several linear ones, docs/design/decisions.md).
fn attempt(
    model: &Model,
    state: &mut State,
    imp: &mut Implicit,
    forces: &mut Forces,
    mut contact: Option<&mut ContactWorkspace>,
    h: f64,
) -> Result<(), String> {
    let t1 = state.time + h;
    let opt = &model.opt;
    let released = model.constraints.as_ref().map_or(0, |c| c.released_by(t1));
    // The gaps of the pairs close at the step's start or at its predicted end x₀ + h·v₀ (the
    // candidate list kept for that sweep), and a pattern that holds their blocks.
    imp.gaps.clear();
    if let (Some(cm), Some(cw)) = (&model.contact, contact.as_deref_mut()) {
        let x0 = &state.position;
        cw.begin(model, cm, x0, state.time);
        if cm.vertex_panel {
            for p in 0..model.particles() {
                imp.trial[p] = x0[p] + state.velocity[p] * h;
            }
            cw.list.maintain(model, cm, x0, &imp.trial);
            gaps::gaps(&cw.list, (x0, &imp.trial), GAP_REACH * cm.margin, &mut imp.gaps);
            // The pairs failed attempts met, linearised again here while they stay near.
            let reach = MISSED_REACH * cm.margin;
            imp.missed
                .retain_mut(|m| match gaps::gap_at(m.edges, m.nodes, x0, reach) {
                    Some(g) => {
                        *m = g;
                        true
                    }
                    None => false,
                });
            let held = |m: &&Gap| !imp.gaps.iter().any(|g| g.nodes == m.nodes);
            let missed: Vec<Gap> = imp.missed.iter().filter(held).copied().collect();
            imp.gaps.extend(missed);
        }
    }
    match &model.contact {
        Some(cm) if cm.hinge => {
            let offset = penalty_offset(model);
            gaps::hinges(
                model,
                cm,
                (&state.position, &state.crease_theta),
                offset,
                &mut imp.hinges,
            )
        }
        _ => imp.hinges.clear(),
    }
    // The pattern is kept while it holds every gap's pair and not many more (its symbolic
    // analysis is redone otherwise).
    let mut pairs: Vec<[u32; 4]> = imp.gaps.iter().map(|g| g.nodes).collect();
    pairs.sort_unstable();
    pairs.dedup();
    let holds = imp.system.as_ref().is_some_and(|s| {
        s.pairs().len() <= 2 * pairs.len() + SPARE_PAIRS && pairs.iter().all(|p| s.pair_slot(p).is_some())
    });
    if imp.system.is_none() || released != imp.released || !holds {
        let system = SparseSystem::with_pairs(model, Dofs::of(model, t1), pairs)?;
        imp.stats.unknowns = 3 * system.dofs.nodes() as u64;
        imp.stats.matrix_entries = system.entries() as u64;
        imp.rhs = vec![0.0; 3 * system.dofs.nodes()];
        imp.system = Some(system);
        imp.released = released;
    }
    // A crease whose wing tips move as one (a lock's tie) cannot close through its neighbour.
    if let Some(system) = &imp.system {
        let node = &system.dofs.node;
        imp.hinges.retain(|h| {
            let [i, _, _, l] = model.crease_nodes[h.crease as usize];
            node[i as usize] != node[l as usize]
        });
    }
    let Implicit {
        system,
        x,
        x_hat,
        rhs,
        trial,
        theta,
        dir,
        neutral,
        trial_forces,
        stats,
        ramp_old,
        parallel,
        tension,
        gaps,
        hinges,
        missed,
        kappa,
        ..
    } = imp;
    let parallel = *parallel;
    let penalty = Penalty::of(model, (gaps, hinges), *kappa);
    for (b, &[p, q]) in model.bar_nodes.iter().enumerate() {
        let len = (state.position[q as usize] - state.position[p as usize]).norm();
        let rest = model.bar_rest_length[b];
        tension[b] = model.bar_ea[b] / rest * (len - rest);
    }
    let system = system.as_mut().expect("built above");
    // The neutral angles at the step's end.
    neutral.clear();
    neutral.extend_from_slice(state.neutral(model));
    for r in &model.crease_ramps {
        neutral[r.crease as usize] = r.at(t1);
    }
    let mu = opt.damping;
    let mass_factor = (1.0 + mu * h) / (h * h);
    // x̂, moved onto the constraints: a tie group to its mass-weighted mean (which keeps its
    // momentum), a held particle to its start.
    for p in 0..model.particles() {
        x_hat[p] = state.position[p] + state.velocity[p] * (h / (1.0 + mu * h));
    }
    hold(model, &system.dofs, x_hat);
    // Newton starts from x₀ + h·v₀, where the step ends if the velocity stays as it is (on the
    // slow, damped path most of a run follows, closer than x̂, which the damping holds back).
    for p in 0..model.particles() {
        x[p] = state.position[p] + state.velocity[p] * h;
    }
    hold(model, &system.dofs, x);
    let tolerance = opt.newton_tolerance * model.shortest_bar();
    let mut e = incremental_potential(
        model,
        state,
        (x, x_hat),
        (neutral, theta, dir),
        trial_forces,
        (mass_factor, parallel),
    ) + penalty.energy(x, theta);
    // The factor is taken anew at a step's first iteration and whenever the corrections stop
    // shrinking fast; in between, iterations reuse it (each then costs a solve, not a
    // factorisation).
    let mut last_correction = f64::INFINITY;
    let mut refactor = true;
    for iteration in 1..=opt.newton_max_iterations {
        // The gradient of E on the nodes: mass_factor·m·(x − x̂) − f.
        gradient(model, &system.dofs, (x, x_hat), trial_forces, mass_factor, rhs);
        penalty.add_gradient(model, &system.dofs, (x, theta), rhs);
        let factored_before = stats.factorisations;
        let slope = newton_direction(
            model,
            system,
            ((x, theta, neutral), tension),
            (mass_factor, &penalty),
            rhs,
            refactor,
            stats,
        )?;
        let fresh = stats.factorisations > factored_before;
        let dofs = &system.dofs;
        // rhs now holds the direction p; slope = ∇E·p < 0.
        let largest = (0..dofs.nodes())
            .map(|n| Dofs::node_vector(rhs, n).norm())
            .fold(0.0, f64::max);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..=LINE_SEARCH_HALVINGS {
            trial.copy_from_slice(x);
            for (n, &p) in dofs.particle.iter().enumerate() {
                trial[p as usize] += Dofs::node_vector(rhs, n) * alpha;
            }
            spread(dofs, trial);
            let e_trial = incremental_potential(
                model,
                state,
                (trial, x_hat),
                (neutral, theta, dir),
                trial_forces,
                (mass_factor, parallel),
            ) + penalty.energy(trial, theta);
            if e_trial.is_finite() && e_trial <= e + ARMIJO * alpha * slope {
                e = e_trial;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        // At rounding level the line search cannot tell E apart: a direction already that short
        // has converged, and its last trial (closer to x than 1e-9 of the tolerance) ends the
        // step with the forces the line search took there.
        let converged_in_rounding = !accepted && largest <= tolerance;
        if !accepted && !converged_in_rounding {
            return Err(format!(
                "the line search of Newton iteration {iteration} found no lower incremental potential \
                 (step h = {h:.3e} s)"
            ));
        }
        follow_tension(model, (x, trial), alpha, tension);
        x.copy_from_slice(trial);
        // A fresh factor is reused only for corrections short enough that the bars barely
        // turned; a reused one as long as the corrections shrink fast.
        refactor = alpha < 1.0
            || largest > CHORD_RANGE * model.shortest_bar()
            || (!fresh && largest > REFACTOR_RATIO * last_correction);
        last_correction = largest;
        stats.newton_iterations += 1;
        if converged_in_rounding || alpha * largest <= tolerance {
            // Converged: E and the forces were taken at x by the line search.
            let mut contact_work = match (&model.contact, contact) {
                (Some(cm), Some(cw)) => {
                    let step = (
                        &mut x[..],
                        &mut theta[..],
                        &mut dir[..],
                        &neutral[..],
                        &mut *trial_forces,
                    );
                    let gaps = (penalty.gaps, &mut *missed);
                    resolve_contact(model, state, (cm, cw, gaps), system, step, (mass_factor, parallel))?
                }
                _ => 0.0,
            };
            contact_work += penalty.work(model, &state.position, (x, theta));
            accept(model, state, (x, trial_forces, forces), (theta, dir), h, ramp_old);
            state.contact_work += contact_work;
            state.contact_power = contact_work / h;
            return Ok(());
        }
    }
    Err(format!(
        "Newton did not converge in solver.newton_max_iterations = {} iterations (step h = {h:.3e} s)",
        opt.newton_max_iterations
    ))
}

/// The one-sided penalty ½·κ·d² on every linearised gap that comes closer than the contact
/// thickness h, d = h − g ([`crate::contact::gaps`]), and on every closing crease whose wing
/// tips come inside the hinge layer's margin (d its depth as a gap): part of the incremental
/// potential of a step with contact, so that a pressed stack and a closed hinge push back
/// within the Newton solve instead of through the exact correction after it. κ is the bars'
/// mean axial stiffness EA/ℓ0: a penalty's penetration is a bar's stretch under the same force.
struct Penalty<'a> {
    gaps: &'a [Gap],
    hinges: &'a [Hinge],
    /// Penalty stiffness κ, N/m.
    kappa: f64,
    /// The contact thickness h widened by the offset, m.
    thickness: f64,
    /// How far outside the exact contact layers the penalty starts, m.
    offset: f64,
}

impl<'a> Penalty<'a> {
    /// κ for `model`: its bars' mean axial stiffness EA/ℓ0, N/m.
    fn stiffness(model: &Model) -> f64 {
        (model.bar_ea.iter().zip(&model.bar_rest_length))
            .map(|(ea, l)| ea / l)
            .sum::<f64>()
            / model.bars().max(1) as f64
    }

    fn of(model: &Model, (gaps, hinges): (&'a [Gap], &'a [Hinge]), kappa: f64) -> Penalty<'a> {
        let offset = penalty_offset(model);
        let thickness = model.contact.as_ref().map_or(0.0, |cm| cm.thickness) + offset;
        Penalty {
            offset,
            gaps,
            hinges,
            kappa,
            thickness,
        }
    }

    /// Each gap's penetration below h at `x` (particles, m), m, with the gap; 0 when clear.
    fn depths<'b>(&'b self, x: &'b [Vector3<f64>]) -> impl Iterator<Item = (usize, &'a Gap, f64)> + 'b {
        (self.gaps.iter().enumerate()).map(move |(k, g)| (k, g, (self.thickness - g.at(x)).max(0.0)))
    }

    /// The closing creases inside their margin at the tracked dihedrals `theta` (creases,
    /// rad), with their depth (m) and the gradient of the depth over the crease's particles
    /// at `x` (particles, m).
    fn hinge_depths<'b>(
        &'b self,
        model: &'b Model,
        x: &'b [Vector3<f64>],
        theta: &'b [f64],
    ) -> impl Iterator<Item = (usize, f64, [Vector3<f64>; 4])> + 'b {
        self.hinges.iter().filter_map(move |h| {
            let c = h.crease as usize;
            let d = h.depth(theta[c]);
            (d > 0.0).then(|| {
                let [xi, xj, xk, xl] = model.crease_nodes[c].map(|p| x[p as usize]);
                let (_, grad) = dihedral_and_gradient(&xi, &xj, &xk, &xl);
                (c, d, grad.map(|g| g * (-h.sign * h.length)))
            })
        })
    }

    /// The penalty of depth d, J, and its first and second derivatives, N and N/m: cubic
    /// κ·d³/(6ε) over the offset ε, then quadratic, so that its stiffness grows continuously
    /// and a Newton iteration does not jump between gaps switched on and off.
    fn phi(&self, d: f64) -> (f64, f64, f64) {
        let (k, e) = (self.kappa, self.offset);
        if d <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if d < e {
            (k * d * d * d / (6.0 * e), k * d * d / (2.0 * e), k * d / e)
        } else {
            (k * (d * d / 2.0 - e * d / 2.0 + e * e / 6.0), k * (d - e / 2.0), k)
        }
    }

    /// The penalty's energy at `x` with its tracked dihedrals `theta`, J.
    fn energy(&self, x: &[Vector3<f64>], theta: &[f64]) -> f64 {
        let gaps: f64 = self.depths(x).map(|(_, _, d)| self.phi(d).0).sum();
        let hinges = (self.hinges.iter()).map(|h| h.depth(theta[h.crease as usize]));
        gaps + hinges.map(|d| self.phi(d).0).sum::<f64>()
    }

    /// The penalty's force on each particle at `x` with `theta`, N, to `f(particle, force)`.
    fn forces(&self, model: &Model, x: &[Vector3<f64>], theta: &[f64], mut f: impl FnMut(usize, Vector3<f64>)) {
        for (_, g, d) in self.depths(x).filter(|&(_, _, d)| d > 0.0) {
            for (&p, &c) in g.nodes.iter().zip(&g.c) {
                f(p as usize, g.n * (self.phi(d).1 * c));
            }
        }
        for (c, d, grad) in self.hinge_depths(model, x, theta) {
            for (&p, g) in model.crease_nodes[c].iter().zip(grad) {
                f(p as usize, g * -self.phi(d).1);
            }
        }
    }

    /// Adds the penalty's gradient at `x` with `theta` to `out` (3·nodes), N.
    fn add_gradient(&self, model: &Model, dofs: &Dofs, (x, theta): (&[Vector3<f64>], &[f64]), out: &mut [f64]) {
        self.forces(model, x, theta, |p, force| dofs.add_to_node(p, &-force, out));
    }

    /// Adds the Gauss–Newton Hessian κ·∇d·∇dᵀ of the penalties active at `x` with `theta` to
    /// the assembled matrix (pair k of the system's pattern is gap k), N/m.
    fn add_hessian(&self, model: &Model, system: &mut SparseSystem, (x, theta): (&[Vector3<f64>], &[f64])) {
        for (_, g, d) in self.depths(x) {
            if let Some(k) = system.pair_slot(&g.nodes).filter(|_| d > 0.0) {
                system.add_pair(k, &g.c, &g.n, self.phi(d).2);
            }
        }
        for (c, d, grad) in self.hinge_depths(model, x, theta) {
            system.add_crease_outer(c, &grad, self.phi(d).2);
        }
    }

    /// The work of the penalty's forces at `x1` (with `theta1`) over the step from `x0`
    /// (particles, m) taken out of the sheet, −Σ F·Δx, J.
    fn work(&self, model: &Model, x0: &[Vector3<f64>], (x1, theta1): (&[Vector3<f64>], &[f64])) -> f64 {
        let mut work = 0.0;
        self.forces(model, x1, theta1, |p, force| work -= force.dot(&(x1[p] - x0[p])));
        work
    }
}

/// Contact (§3.3) on the step's Newton solution `x` (particles, m): the explicit method's
/// detection and coupled correction over the sweep from the step's start to `x`, with the
/// Newton matrix as the mobility ([`NewtonMobility`]), so that a push moves its neighbours as
/// the step's stiffness and inertia would, one Newton step of the step's potential with the
/// contact forces added. The forces and tracked angles are then taken again at the corrected
/// `x`. Returns the contact work of the step, −Σ F·Δx with F = mass_factor·Jᵀμ (J), or why
/// the step must be taken again (a penetration left).
fn resolve_contact(
    model: &Model,
    state: &mut State,
    (cm, cw, (gaps, missed)): (&ContactModel, &mut ContactWorkspace, (&[Gap], &mut Vec<Gap>)),
    system: &SparseSystem,
    (x, theta, dir, neutral, out): StepEnd,
    (mass_factor, parallel): (f64, bool),
) -> Result<f64, String> {
    let x0 = &state.position;
    let mut mobility = NewtonMobility {
        system,
        mass_factor,
        rhs: vec![0.0; 3 * system.dofs.nodes()],
    };
    let before = x.to_vec();
    let sc = contact::resolve_round(model, cm, x0, x, &state.crease_theta, cw, Some(&mut mobility));
    cw.finish(cm, x0, x);
    let (worst, moved) = (x.iter().zip(&before))
        .map(|(a, b)| (a - b).norm())
        .enumerate()
        .fold((0, 0.0), |acc, (p, d)| if d > acc.1 { (p, d) } else { acc });
    let failure = if moved > CONTACT_RANGE * model.shortest_bar() {
        Some(format!(
            "contact moved particle {worst} by {moved:.3e} m, more than the step's linearisation holds"
        ))
    } else if sc.residual > 0.0 || sc.zone_rounds > 0 {
        Some(format!(
            "contact needed the impact zones after {} passes (penetration left: {:.3e} m)",
            sc.passes, sc.residual
        ))
    } else {
        None
    };
    if let Some(why) = failure {
        // The pairs near the Newton solution, within twice the correction, that the penalty
        // did not hold: the next attempt holds them too.
        let reach = (GAP_REACH * cm.margin).max(2.0 * moved);
        let mut near = Vec::new();
        gaps::gaps(&cw.list, (x0, &before), reach, &mut near);
        let new = |m: &&Gap| !gaps.iter().chain(missed.iter()).any(|g| g.nodes == m.nodes);
        let new: Vec<Gap> = near.iter().filter(new).copied().collect();
        missed.extend(new);
        return Err(why);
    }
    super::central_difference::record_contact(state, &sc);
    if cw.touched.is_empty() {
        return Ok(0.0);
    }
    // Impact zones move particles with their own masses: hold the supports and ties again.
    hold(model, &system.dofs, x);
    evaluate(model, state, (x, neutral), (theta, dir), out, parallel);
    let work = (cw.touched.iter())
        .map(|&p| cw.impulse[p as usize].dot(&(x[p as usize] - state.position[p as usize])))
        .sum::<f64>();
    Ok(-mass_factor * work)
}

/// The step's end as contact corrects it: positions (particles, m), tracked crease angles
/// and their directions, the neutral angles (creases, rad), and the forces there.
type StepEnd<'a> = (
    &'a mut [Vector3<f64>],
    &'a mut [f64],
    &'a mut [[f64; 2]],
    &'a [f64],
    &'a mut Forces,
);

/// The response of the step's Newton matrix H = mass_factor·M + ∇²U to a contact push: a push
/// whose free response is u = M⁻¹·f moves the nodes by H⁻¹·(mass_factor·M·u), which is u itself
/// when the elements are left out. The factor is the step's last one (definite by
/// construction); a tie group's response goes on its first particle, whose row entries stand
/// for the group in the contact solve.
struct NewtonMobility<'a> {
    system: &'a SparseSystem,
    mass_factor: f64,
    /// (3·nodes) the right-hand side and solution of a solve, N then m.
    rhs: Vec<f64>,
}

impl Mobility for NewtonMobility<'_> {
    fn constrain(&mut self, u: &mut [Vector3<f64>]) {
        let dofs = &self.system.dofs;
        for (n, &p) in dofs.particle.iter().enumerate() {
            let f = u[p as usize] * (self.mass_factor * dofs.mass[n]);
            self.rhs[3 * n..3 * n + 3].copy_from_slice(f.as_slice());
        }
        self.system.solve(&mut self.rhs);
        u.fill(Vector3::zeros());
        for (n, &p) in dofs.particle.iter().enumerate() {
            u[p as usize] = Dofs::node_vector(&self.rhs, n);
        }
    }
}

/// A configuration the Newton matrix is assembled at: positions (particles, m), tracked crease
/// angles (creases, rad), neutral angles (creases, rad).
type Configuration<'a> = (&'a [Vector3<f64>], &'a [f64], &'a [f64]);

/// Moves the carried bar tensions (bars, N) along the line-search step from `x` to `trial`
/// (particles, m) of length `alpha`: t ← (1 − α)·t + k·(α·(ℓ − ℓ0) + n·Δd), the tension of the
/// bar's length linearised at `x`.
fn follow_tension(model: &Model, (x, trial): (&[Vector3<f64>], &[Vector3<f64>]), alpha: f64, tension: &mut [f64]) {
    for (b, &[p, q]) in model.bar_nodes.iter().enumerate() {
        let (p, q) = (p as usize, q as usize);
        let d = x[q] - x[p];
        let len = d.norm();
        let moved = (trial[q] - x[q]) - (trial[p] - x[p]);
        let rest = model.bar_rest_length[b];
        let k = model.bar_ea[b] / rest;
        tension[b] = (1.0 - alpha) * tension[b] + k * (alpha * (len - rest) + d.dot(&moved) / len);
    }
}

/// Newton's direction −H⁻¹·∇E into `rhs` (which holds ∇E), and the slope ∇E·p: with the last
/// factor unless `refactor` (or it gives no descent), else with the exact Hessian at the
/// carried bar tensions, else with the bars' compression clamped, else with every element's
/// Hessian projected, each where the one before is not definite or gives no descent.
fn newton_direction(
    model: &Model,
    system: &mut SparseSystem,
    (at, tension): (Configuration, &[f64]),
    (mass_factor, penalty): (f64, &Penalty),
    rhs: &mut [f64],
    refactor: bool,
    stats: &mut ImplicitStats,
) -> Result<f64, String> {
    let grad = rhs.to_vec();
    // −H⁻¹·∇E with the factor at hand into `rhs`, and its slope if it descends.
    let descent = |system: &SparseSystem, rhs: &mut [f64]| {
        rhs.copy_from_slice(&grad);
        system.solve(rhs);
        rhs.iter_mut().for_each(|v| *v = -*v);
        let slope: f64 = grad.iter().zip(rhs.iter()).map(|(g, p)| g * p).sum();
        (slope < 0.0 && slope.is_finite()).then_some(slope)
    };
    if !refactor && system.factored() {
        if let Some(slope) = descent(system, rhs) {
            return Ok(slope);
        }
    }
    for definite in [Definite::Exact, Definite::BarsClamped, Definite::Projected] {
        stats.factorisations += 1;
        if definite != Definite::Exact {
            stats.projected_factorisations += 1;
        }
        system.assemble_at_tension(model, at, mass_factor, definite, Some(tension));
        penalty.add_hessian(model, system, (at.0, at.1));
        if !system.factor() {
            continue;
        }
        if let Some(slope) = descent(system, rhs) {
            return Ok(slope);
        }
    }
    Err("the Newton matrix is not positive definite even with every element's Hessian projected".into())
}

/// The elements at `x` with the neutral angles `neutral` into `out`, the crease angles tracked
/// from the start of the step (`state`) into `theta`/`dir`; returns U there, J.
fn evaluate(
    model: &Model,
    state: &State,
    (x, neutral): (&[Vector3<f64>], &[f64]),
    (theta, dir): (&mut [f64], &mut [[f64; 2]]),
    out: &mut Forces,
    parallel: bool,
) -> f64 {
    theta.copy_from_slice(&state.crease_theta);
    dir.copy_from_slice(&state.crease_dir);
    forces::evaluate(model, (x, neutral), Tracked { theta, dir }, out, parallel);
    forces::potential(out)
}

/// E at `x` (J), with the forces and energies there into `out` (see [`evaluate`]).
fn incremental_potential(
    model: &Model,
    state: &State,
    (x, x_hat): (&[Vector3<f64>], &[Vector3<f64>]),
    (neutral, theta, dir): (&[f64], &mut [f64], &mut [[f64; 2]]),
    out: &mut Forces,
    (mass_factor, parallel): (f64, bool),
) -> f64 {
    let potential = evaluate(model, state, (x, neutral), (theta, dir), out, parallel);
    let inertia: f64 = (x.iter().zip(x_hat))
        .zip(&model.particle_mass)
        .map(|((x, xh), m)| m * (x - xh).norm_squared())
        .sum();
    0.5 * mass_factor * inertia + potential
}

/// ∇E on the nodes into `out` (3·nodes): mass_factor·m·(x − x̂) − f, summed over each node's
/// particles.
fn gradient(
    model: &Model,
    dofs: &Dofs,
    (x, x_hat): (&[Vector3<f64>], &[Vector3<f64>]),
    f: &Forces,
    mass_factor: f64,
    out: &mut [f64],
) {
    out.fill(0.0);
    for p in (0..model.particles()).filter(|&p| dofs.node[p] != NONE) {
        let force = forces::particle_force(model, &f.slot_force, p);
        let g = (x[p] - x_hat[p]) * (mass_factor * model.particle_mass[p]) - force;
        dofs.add_to_node(p, &g, out);
    }
}

/// Moves every tie group to its mass-weighted mean and every held particle to its start.
fn hold(model: &Model, dofs: &Dofs, x: &mut [Vector3<f64>]) {
    let mut sum = vec![Vector3::zeros(); dofs.nodes()];
    for p in 0..model.particles() {
        let n = dofs.node[p];
        if n == NONE {
            x[p] = model.particle_initial[p];
        } else {
            sum[n as usize] += x[p] * model.particle_mass[p];
        }
    }
    for (n, &p) in dofs.particle.iter().enumerate() {
        x[p as usize] = sum[n] / dofs.mass[n];
    }
    spread(dofs, x);
}

/// Puts every tied particle at its node's particle.
fn spread(dofs: &Dofs, x: &mut [Vector3<f64>]) {
    for (p, &n) in dofs.node.iter().enumerate() {
        if n != NONE {
            let q = dofs.particle[n as usize] as usize;
            if q != p {
                x[p] = x[q];
            }
        }
    }
}

/// Ends the step at `x1` (its forces in `trial`, its tracked crease angles in `theta`/`dir`):
/// books the damping, numerical and ramp work, and moves the state to t + h. `forces` holds
/// the evaluation at the step's start (the neutral angles of its start), and that at `x1` on
/// return; `ramp_old` is a buffer for the ramps' previous neutral angles.
fn accept(
    model: &Model,
    state: &mut State,
    (x1, trial, forces): (&[Vector3<f64>], &Forces, &mut Forces),
    (theta, dir): (&[f64], &[[f64; 2]]),
    h: f64,
    ramp_old: &mut Vec<f64>,
) {
    let mu = model.opt.damping;
    // The ramps move to the step's end at the start configuration (state.crease_theta is still
    // θ₀): their work is U(x₀) with the end's neutral angles less U(x₀) with the start's.
    let actuation_before = state.actuation_work;
    if !model.crease_ramps.is_empty() {
        state.ramp_neutral(model, state.time + h, ramp_old);
        state.book_ramp_work(model, ramp_old);
    }
    let u0 = forces::potential(forces) + (state.actuation_work - actuation_before);
    let u1 = forces::potential(trial);
    let (mut damping, mut kick, mut work) = (0.0, 0.0, 0.0);
    for p in 0..model.particles() {
        let m = model.particle_mass[p];
        let dx = x1[p] - state.position[p];
        let v1 = dx / h;
        damping += mu * h * m * v1.norm_squared();
        kick += 0.5 * m * (v1 - state.velocity[p]).norm_squared();
        work -= dx.dot(&forces::particle_force(model, &trial.slot_force, p));
        state.velocity[p] = v1;
    }
    state.damping_work += damping;
    state.numerical_dissipation += kick + work - (u1 - u0);
    state.damping_power = damping / h;
    std::mem::swap(&mut state.prev_position, &mut state.position);
    state.position.copy_from_slice(x1);
    state.crease_theta.copy_from_slice(theta);
    state.crease_dir.copy_from_slice(dir);
    forces.clone_from(trial);
    state.prev_dt = h;
    state.step += 1;
    state.time += h;
}
