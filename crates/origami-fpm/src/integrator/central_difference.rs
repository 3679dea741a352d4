//! One step of the explicit central difference with mass-proportional damping (eq. 2).
//!
//! From m·(x⁺ − 2x + x⁻)/Δt² = f − μ·m·(x⁺ − x⁻)/(2Δt):
//! x⁺ = 2Δt²/(2 + μΔt)·f/m + 4/(2 + μΔt)·x − (2 − μΔt)/(2 + μΔt)·x⁻.
//! (Eq. 2 lists f_dmp inside the bracket as well; with the damping already in the
//! coefficients it must not be added again.) Stable for ω_max·Δt ≤ 2 and μ·Δt < 2.
//! Rigid bars ([`super::rigid_bars`]) project the predicted x⁺ onto the bar lengths; contact (§3.3)
//! then corrects it; a contact force f_con moves a free particle q by δx = c1·f_con/m_q in the
//! same formula (the contact solve reports c1·f_con per particle, `ContactWorkspace::impulse`).

use super::rigid_bars::{BarMobility, Projection, RigidBars};
use super::Workspace;
use crate::contact;
use crate::forces::{self, crease::Tracked, Slot};
use crate::model::{ContactModel, Model};
use crate::parallel::CHUNK;
use crate::state::State;
use multiversion::multiversion;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Most rounds of projection and contact in one step with rigid bars
/// ([`contact_with_rigid_bars`]).
const CONTACT_ROUNDS: u32 = 16;

/// Advances `state` by one step of Δt = `model.opt.dt`.
///
/// With rigid bars the step is split into k equal sub-steps when the last step turned some
/// bar by more than `opt.max_step_rotation` (k = the turn over that bound, at most
/// `opt.max_substeps`): rigid bars lift the bar limit on Δt, and a sheet snapping open can
/// then turn bars so far in one step that SHAKE has no solution and the explicit crease forces
/// gain energy. A change of step size is the variable-step leapfrog: the velocity kick spans
/// the mean of the two steps (see `advance`), so splitting keeps the scheme second order.
///
/// With `solver.method = "implicit"` the step is one of backward Euler instead
/// (docs/design/implicit.md), of the adaptive length it chooses.
pub fn step(model: &Model, state: &mut State, ws: &mut Workspace) {
    if let Some(imp) = ws.implicit.as_mut() {
        super::backward_euler::step(model, state, imp, &mut ws.forces, ws.contact.as_mut());
        return;
    }
    let dt = model.opt.dt;
    let k = substeps(model, state);
    if k == 1 {
        advance(model, state, ws, dt, state.time);
    } else {
        let kf = k as f64;
        // The multipliers are displacements of a step (∝ Δt²): rescale the warm start too.
        state.bar_lambda.iter_mut().for_each(|l| *l /= kf * kf);
        let h = dt / kf;
        let t = state.time;
        let mut worst: Option<super::rigid_bars::Projection> = None;
        for i in 0..k {
            advance(model, state, ws, h, t + i as f64 * h);
            // Report the worst projection of the sub-steps (one that did not converge has the
            // larger length error).
            if let Some(pr) = ws.projection {
                if worst.is_none_or(|w| pr.worst_strain > w.worst_strain) {
                    worst = Some(pr);
                }
            }
        }
        ws.projection = worst;
        state.bar_lambda.iter_mut().for_each(|l| *l *= kf * kf);
        if let Some(r) = ws.rigid.as_mut() {
            r.stats.split_steps += 1;
            r.stats.substeps += k as u64;
        }
    }
    state.step += 1;
    state.time = state.step as f64 * dt;
}

/// Sub-steps for the next step: 1 unless bars are rigid and the last step turned a bar by
/// more than `opt.max_step_rotation` (estimated as the relative motion of its ends over its
/// length, scaled from the last step's length to Δt).
fn substeps(model: &Model, state: &State) -> u32 {
    let limit = model.opt.max_step_rotation;
    if model.elastic_bars() || limit <= 0.0 || model.opt.max_substeps <= 1 {
        return 1;
    }
    let (x, xp) = (&state.position, &state.prev_position);
    let mut turn: f64 = 0.0;
    for (b, &[p, q]) in model.bar_nodes.iter().enumerate() {
        let (p, q) = (p as usize, q as usize);
        let rel = (x[p] - xp[p]) - (x[q] - xp[q]);
        turn = turn.max(rel.norm() / model.bar_rest_length[b]);
    }
    let turn = turn * model.opt.dt / state.prev_dt;
    if !turn.is_finite() {
        return 1;
    }
    ((turn / limit).ceil() as u32).clamp(1, model.opt.max_substeps)
}

/// One step of length `dt` from time `t`, the last one having been `state.prev_dt` long.
///
/// Equal steps use eq. 2 as written. After a change of step size (h₋ → h) the damped leapfrog
/// kicks the velocity over the mean τ = (h₋ + h)/2:
/// v_{n+½} = ((2 − μτ)·v_{n−½} + 2τ·f/m)/(2 + μτ), x_{n+1} = x_n + h·v_{n+½}, with
/// v_{n−½} = (x_n − x_{n−1})/h₋; for h₋ = h this is eq. 2.
fn advance(model: &Model, state: &mut State, ws: &mut Workspace, dt: f64, t: f64) {
    let first = state.step == 0 && t == 0.0;
    let k = Coefficients::new(state.prev_dt, dt, model.opt.damping);
    // With elastic bars and no locks or supports nothing moves the prediction but contact.
    let final_prediction = model.elastic_bars() && model.constraints.is_none();
    element_forces(model, state, ws, t);
    predict(model, state, ws, k, final_prediction);
    hold_constraints(model, state, ws, t + dt);
    if !model.elastic_bars() {
        project_rigid_bars(model, state, ws);
    }
    let contacted = resolve_contact(model, state, ws, t, dt);
    let contact_power = velocities(model, state, ws, k, final_prediction, contacted);
    rotate_buffers(state, ws);
    book_work(state, ws, first, contact_power, dt);
}

/// The coefficients of a step of h after one of h₋ (damping μ): the prediction
/// x_{n+1} = c1·f/m + c2·x_n − c3·x_{n−1} (eq. 2) and the velocity
/// v_n = (x_{n+1} − x_{n−1})·inv_2dt.
#[derive(Clone, Copy)]
struct Coefficients {
    c1: f64,
    c2: f64,
    c3: f64,
    inv_2dt: f64,
}

impl Coefficients {
    /// Eq. 2 for equal steps; the variable-step leapfrog (kick over τ = (h₋ + h)/2) otherwise.
    fn new(h_prev: f64, dt: f64, mu: f64) -> Coefficients {
        let (c1, c2, c3, inv_2dt) = if h_prev == dt {
            (
                2.0 * dt * dt / (2.0 + mu * dt),
                4.0 / (2.0 + mu * dt),
                (2.0 - mu * dt) / (2.0 + mu * dt),
                0.5 / dt,
            )
        } else {
            let tau = 0.5 * (h_prev + dt);
            let c3 = dt / h_prev * (2.0 - mu * tau) / (2.0 + mu * tau);
            (2.0 * dt * tau / (2.0 + mu * tau), 1.0 + c3, c3, 1.0 / (h_prev + dt))
        };
        Coefficients { c1, c2, c3, inv_2dt }
    }
}

/// 1. Element forces at x_n into their slots, with the neutral angles at t_n (a ramp's move
///    to t_n books its work).
fn element_forces(model: &Model, state: &mut State, ws: &mut Workspace, t: f64) {
    let ramps = !model.crease_ramps.is_empty();
    if ramps {
        state.ramp_neutral(model, t, &mut ws.ramp_old);
    }
    let neutral: &[f64] = if state.crease_neutral.is_empty() {
        &model.crease_neutral
    } else {
        &state.crease_neutral
    };
    let tracked = Tracked {
        theta: &mut state.crease_theta,
        dir: &mut state.crease_dir,
    };
    forces::evaluate(model, (&state.position, neutral), tracked, &mut ws.forces, ws.parallel);
    if ramps {
        state.book_ramp_work(model, &ws.ramp_old);
    }
}

/// 2. Gathers each particle's slots and predicts x_{n+1} into `ws.next_position`, chunk by
///    chunk. On a `final_prediction` the velocity v_n = (x_{n+1} − x_{n−1})/(2Δt) and the
///    chunk's damping power Σ μ·m·v² are taken in the same pass (contact takes them again in
///    the chunks whose particles it moved). With contact, each chunk records whether its
///    prediction is finite.
fn predict(model: &Model, state: &mut State, ws: &mut Workspace, k: Coefficients, final_prediction: bool) {
    let check_finite = model.contact.is_some();
    let slot_force = &ws.forces.slot_force;
    let x = &state.position;
    let x_prev = &state.prev_position;
    let inputs = PredictInputs {
        model,
        slot_force,
        x,
        x_prev,
        k,
        final_prediction,
        check_finite,
    };
    let predict = |(chunk, ((next, vel), (power, finite))): (usize, ParticleChunk)| {
        (*power, *finite) = predict_chunk(&inputs, chunk * CHUNK, next, vel);
    };
    if ws.parallel {
        let chunks = ws
            .next_position
            .par_chunks_mut(CHUNK)
            .zip(state.velocity.par_chunks_mut(CHUNK));
        let sums = ws.chunk_power.par_iter_mut().zip(ws.chunk_finite.par_iter_mut());
        chunks.zip(sums).enumerate().for_each(predict);
    } else {
        let chunks = ws.next_position.chunks_mut(CHUNK).zip(state.velocity.chunks_mut(CHUNK));
        let sums = ws.chunk_power.iter_mut().zip(ws.chunk_finite.iter_mut());
        chunks.zip(sums).enumerate().for_each(predict);
    }
}

/// What [`predict_chunk`] reads.
struct PredictInputs<'a> {
    model: &'a Model,
    slot_force: &'a [Slot],
    x: &'a [Vector3<f64>],
    x_prev: &'a [Vector3<f64>],
    k: Coefficients,
    final_prediction: bool,
    check_finite: bool,
}

/// The prediction of particles `first..first + next.len()` (see [`predict`]): returns their
/// damping power Σ μ·m·v² (on a final prediction) and whether every prediction is finite.
#[multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn predict_chunk(i: &PredictInputs, first: usize, next: &mut [Vector3<f64>], vel: &mut [Vector3<f64>]) -> (f64, bool) {
    let Coefficients { c1, c2, c3, inv_2dt } = i.k;
    let model = i.model;
    let mu = model.opt.damping;
    let mut p_sum = 0.0;
    for (o, (xn, v)) in next.iter_mut().zip(vel.iter_mut()).enumerate() {
        let p = first + o;
        let f = forces::particle_force(model, i.slot_force, p);
        let m = model.particle_mass[p];
        *xn = f * (c1 / m) + i.x[p] * c2 - i.x_prev[p] * c3;
        if i.final_prediction {
            *v = (*xn - i.x_prev[p]) * inv_2dt;
            p_sum += mu * m * v.norm_squared();
        }
    }
    // (A sum is finite only if every term is: one test per chunk.)
    let finite = !i.check_finite || next.iter().map(|xn| xn.x + xn.y + xn.z).sum::<f64>().is_finite();
    (p_sum, finite)
}

/// 3. Locks and supports as they hold at `t1` = t_{n+1}, before the rigid bars, which keep
///    tied particles together. A release changes the rigid bars' particles: their
///    factorisation is rebuilt and the multipliers' warm start dropped.
fn hold_constraints(model: &Model, state: &mut State, ws: &mut Workspace, t1: f64) {
    if let Some(c) = &model.constraints {
        super::constraints::apply(model, c, &mut ws.next_position, t1);
        let released = c.released_by(t1);
        if let Some(rigid) = ws.rigid.as_mut() {
            if rigid.released() != released {
                // New particles: the old multipliers no longer fit the new groups.
                *rigid = super::rigid_bars::RigidBars::new(model, t1);
                state.bar_lambda.iter_mut().for_each(|l| *l = 0.0);
            }
        }
    }
}

/// 3b. Rigid bars: the prediction back onto the bar lengths.
fn project_rigid_bars(model: &Model, state: &mut State, ws: &mut Workspace) {
    if let Some(rigid) = ws.rigid.as_mut() {
        ws.projection = Some(rigid.project(model, &state.position, &mut ws.next_position, &mut state.bar_lambda));
    }
}

/// Whether the prediction is finite. One that passed its own test in [`predict`] stays finite
/// unless the rigid-bar projection moved it since (locks and supports put particles at
/// finite positions).
fn prediction_finite(model: &Model, ws: &Workspace) -> bool {
    let ok = |x: &Vector3<f64>| x.iter().all(|c| c.is_finite());
    if model.elastic_bars() && ws.chunk_finite.iter().all(|&f| f) {
        true
    } else if ws.parallel {
        ws.next_position.par_iter().with_min_len(CHUNK).all(ok)
    } else {
        ws.next_position.iter().all(ok)
    }
}

/// 4. Contact (§3.3): removes penetrations from the prediction, and books the step's contact
///    statistics. Skipped for a non-finite prediction, which the run loop reports as an
///    instability. Returns whether contact ran (then `ws.contact` holds its corrections).
fn resolve_contact(model: &Model, state: &mut State, ws: &mut Workspace, t: f64, dt: f64) -> bool {
    let Some(cm) = &model.contact else { return false };
    if ws.contact.is_none() || !prediction_finite(model, ws) {
        return false;
    }
    let Some(cw) = ws.contact.as_mut() else { return false };
    let (x0, x1) = (&state.position, &mut ws.next_position);
    cw.begin(model, cm, x0, t);
    let rigid = ws.rigid.as_mut().filter(|_| !model.elastic_bars());
    let sc = match rigid {
        None => contact::resolve_round(model, cm, x0, x1, &state.crease_theta, cw, None),
        Some(rigid) => {
            let theta0 = &state.crease_theta;
            let lambda = &mut state.bar_lambda;
            contact_with_rigid_bars(
                model,
                cm,
                (x0, t + dt),
                x1,
                theta0,
                cw,
                rigid,
                lambda,
                &mut ws.projection,
            )
        }
    };
    cw.finish(cm, x0, x1);
    record_contact(state, &sc);
    // Impact zones move particles with their own masses: hold the supports and ties again.
    if let Some(c) = &model.constraints {
        super::constraints::apply(model, c, &mut ws.next_position, t + dt);
    }
    true
}

/// Adds a step's contact figures to the run's totals in `state`.
pub(super) fn record_contact(state: &mut State, sc: &contact::StepContact) {
    state.contact_events += sc.events as u64;
    state.contact_max_penetration = state.contact_max_penetration.max(sc.residual);
    state.contact_passes += sc.passes as u64;
    state.contact_zone_steps += (sc.zone_rounds > 0) as u64;
    state.contact_unresolved_steps += (sc.residual > 0.0) as u64;
}

/// 5. Velocities v_n of the corrected prediction with each chunk's damping power, and the
///    power −Σ f_con·v of the contact forces f_con = impulse/c1. Returns the contact power.
///
/// After a final prediction only the chunks contact touched are taken again: a chunk's sum is
/// taken in the same order either way, so the result is bitwise the same as taking all again.
fn velocities(
    model: &Model,
    state: &mut State,
    ws: &mut Workspace,
    k: Coefficients,
    final_prediction: bool,
    contacted: bool,
) -> f64 {
    let contact = ws.contact.as_ref().filter(|_| contacted);
    let mu = model.opt.damping;
    let mut contact_power = 0.0;
    let only_touched = final_prediction && contact.is_some();
    if only_touched {
        ws.chunk_touched.fill(false);
        for &p in contact.map_or(&[][..], |cw| &cw.touched) {
            ws.chunk_touched[p as usize / CHUNK] = true;
        }
    }
    let touched_chunks = ws.chunk_touched.iter().filter(|&&t| t).count();
    if !final_prediction || (only_touched && touched_chunks > 0) {
        let next = &ws.next_position;
        let x_prev = &state.prev_position;
        let touched = &ws.chunk_touched;
        let inv_2dt = k.inv_2dt;
        let velocities = |(c, (vel, power)): (usize, (&mut [Vector3<f64>], &mut f64))| {
            if only_touched && !touched[c] {
                return;
            }
            let mut p_sum = 0.0;
            for (o, v) in vel.iter_mut().enumerate() {
                let p = c * CHUNK + o;
                *v = (next[p] - x_prev[p]) * inv_2dt;
                p_sum += mu * model.particle_mass[p] * v.norm_squared();
            }
            *power = p_sum;
        };
        // (A few chunks are cheaper in a plain loop than a parallel loop's start.)
        if ws.parallel && (!only_touched || 2 * touched_chunks > ws.chunk_touched.len()) {
            let chunks = state.velocity.par_chunks_mut(CHUNK);
            chunks
                .zip(ws.chunk_power.par_iter_mut())
                .enumerate()
                .for_each(velocities);
        } else {
            let chunks = state.velocity.chunks_mut(CHUNK);
            chunks.zip(ws.chunk_power.iter_mut()).enumerate().for_each(velocities);
        }
    }
    if let Some(cw) = contact {
        for &p in &cw.touched {
            let p = p as usize;
            let force = cw.impulse[p] / k.c1;
            contact_power -= force.dot(&state.velocity[p]);
        }
    }
    contact_power
}

/// 6. Rotates the position buffers: x_{n−1} ← x_n, x_n ← x_{n+1}.
fn rotate_buffers(state: &mut State, ws: &mut Workspace) {
    std::mem::swap(&mut state.prev_position, &mut state.position);
    std::mem::swap(&mut state.position, &mut ws.next_position);
}

/// 7. Damping and contact work by the trapezoidal rule over the previous step (the powers are
///    at t_{n−1} and t_n, `state.prev_dt` apart; none before the first step), with the chunks'
///    damping powers summed in a fixed order.
fn book_work(state: &mut State, ws: &Workspace, first: bool, contact_power: f64, dt: f64) {
    let power: f64 = ws.chunk_power.iter().sum();
    if !first {
        state.damping_work += 0.5 * (state.damping_power + power) * state.prev_dt;
        state.contact_work += 0.5 * (state.contact_power + contact_power) * state.prev_dt;
    }
    state.damping_power = power;
    state.contact_power = contact_power;
    state.prev_dt = dt;
}

/// Contact with rigid bars: rounds of contact solved with the bars' mobility (so a push moves
/// the particles only as the bars let them, [`BarMobility`]) and of projection back onto the
/// bar lengths, until a round finds no event or leaves the bars within `opt.rigid_tolerance`.
/// Near a flat-folded stack the bars can hardly make room for a contact; if the rounds run out
/// ([`CONTACT_ROUNDS`]), the step ends on contact (no penetration) with the bars strained,
/// which `RigidStats::contact_strained_steps` and `contact_strain` report and the next step's
/// projection removes; the run stops when that happens in many steps in a row
/// (`crate::run`). `x0` is the start of the step and `t1` its end (s).
#[allow(clippy::too_many_arguments)]
fn contact_with_rigid_bars(
    model: &Model,
    cm: &ContactModel,
    (x0, t1): (&[Vector3<f64>], f64),
    x1: &mut [Vector3<f64>],
    theta0: &[f64],
    cw: &mut contact::ContactWorkspace,
    rigid: &mut RigidBars,
    lambda: &mut [f64],
    projection: &mut Option<Projection>,
) -> contact::StepContact {
    let mut round = |rigid: &mut RigidBars, x1: &mut [Vector3<f64>]| {
        let mut m = BarMobility { rigid, model };
        contact::resolve_round(model, cm, x0, x1, theta0, cw, Some(&mut m))
    };
    let mut sc = round(rigid, x1);
    // A round that found events moved particles (it needed 2 passes or more).
    let mut moved = sc.passes > 1;
    let mut rounds = 0;
    let strained_before = rigid.stats.contact_strained_steps;
    while moved {
        // Impact zones move particles with their own masses: hold the supports and ties
        // again, then the bar lengths.
        if let Some(c) = &model.constraints {
            super::constraints::apply(model, c, x1, t1);
        }
        let pr = rigid.project_again(model, x0, x1, lambda);
        let before = projection.take();
        *projection = Some(Projection {
            iterations: pr.iterations + before.map_or(0, |b| b.iterations),
            fallback: pr.fallback || before.is_some_and(|b| b.fallback),
            ..pr
        });
        if pr.iterations == 0 || !pr.converged {
            break;
        }
        let again = round(rigid, x1);
        sc.passes += again.passes;
        sc.zone_rounds += again.zone_rounds;
        sc.residual = again.residual;
        moved = again.passes > 1;
        if moved {
            rounds += 1;
            let (strain, bar) = rigid.worst_strain(model, x1);
            if strain <= model.opt.rigid_tolerance {
                break;
            }
            if rounds == CONTACT_ROUNDS {
                rigid.stats.contact_strained_steps += 1;
                rigid.stats.contact_strain = rigid.stats.contact_strain.max(strain);
                rigid.contact_strained_run = (rigid.contact_strained_run.0 + 1, strain, bar);
                break;
            }
        }
    }
    if rigid.stats.contact_strained_steps == strained_before {
        rigid.contact_strained_run = (0, 0.0, 0);
    }
    sc
}

/// One work item of particles: next positions, velocities, and the chunk's damping power and
/// whether its predictions are finite.
type ParticleChunk<'a> = (
    (&'a mut [Vector3<f64>], &'a mut [Vector3<f64>]),
    (&'a mut f64, &'a mut bool),
);
