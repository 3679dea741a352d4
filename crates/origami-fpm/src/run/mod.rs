//! The run loop: step until `t_end` or rest, sampling energies and calling an observer every
//! `opt.sample_steps` steps (progress bars, logs, recorders).

mod observer;
mod report;
mod stability;

pub use observer::{Flow, FrameClock, NoObserver, Observer};
pub use report::{RestCheck, RunReport, StopReason};

use crate::analysis::{
    self,
    energy::{EnergyLedger, EnergySample},
};
use crate::error::{Error, Result};
use crate::forces::{self, crease::Tracked};
use crate::integrator::{step, Workspace};
use crate::model::{Model, Settle};
use crate::state::State;
use stability::{sample_failure, step_failure};
use std::time::Instant;

/// Runs `state` forward under `model` until rest, `t_end` or the observer stops it. Uses a
/// pool of `model.opt.threads` threads (0 = all cores).
///
/// Never returns non-finite numbers: when a step goes non-finite, the energy accounted for
/// grows beyond `max_energy_growth` of the energy put in, a bar strains beyond
/// `max_bar_strain`, or rigid bars fail to converge, the run stops with
/// [`StopReason::Unstable`], `report.instability` says why, and `state` is the last sample
/// that passed the checks. [`RunReport::check`] turns that into [`Error::Unstable`].
pub fn run(model: &Model, state: &mut State, observer: &mut dyn Observer) -> Result<RunReport> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(model.opt.threads)
        .build()
        .map_err(|e| Error::ThreadPool(e.to_string()))?;
    let threads = pool.current_num_threads();
    pool.install(|| run_in_pool(model, state, observer, threads))
}

fn run_in_pool(model: &Model, state: &mut State, observer: &mut dyn Observer, threads: usize) -> Result<RunReport> {
    let started = Instant::now();
    let mut ws = Workspace::new(model);
    let stored = model.stored_energy();
    let mut ledger = EnergyLedger::default();
    let opt = &model.opt;
    let end_step = (opt.t_end / opt.dt).round() as u64;
    // An implicit step is long and chosen by the solver: each is sampled, and the run ends at
    // t_end (on which the steps land).
    let implicit = model.implicit();
    let mut peak_kinetic: f64 = 0.0;
    let mut quiet_since: Option<f64> = None;
    // The start sample: potentials of the start configuration, at rest.
    let neutral = state.neutral(model).to_vec();
    let tracked = Tracked {
        theta: &mut state.crease_theta,
        dir: &mut state.crease_dir,
    };
    forces::evaluate(model, (&state.position, &neutral), tracked, &mut ws.forces, ws.parallel);
    ledger.record(EnergySample::take(model, state, &ws.forces, stored));
    // Energy put in: the start potentials plus any start motion (x_n − x_{n−1} ≠ 0).
    let input = {
        let first = ledger.history[0];
        let kinetic: f64 = (state.position.iter().zip(&state.prev_position))
            .zip(&model.particle_mass)
            .map(|((x, y), m)| 0.5 * m * ((x - y) / opt.dt).norm_squared())
            .sum();
        first.remaining + first.strain + kinetic
    };
    // A scene that starts at (or next to) rest puts in almost nothing: below 1e-9 of the
    // model's energy scale, energy growth is rounding, not instability.
    let rounding = 1e-9 * model.energy_scale();
    // Lock releases and ramp ends, in time order: the rest check starts afresh after each,
    // and no rest is declared before the last.
    let events = model.scheduled_events();
    let last_event = events.last().copied().unwrap_or(0.0);
    let mut next_event = 0;
    let mut good = state.clone();
    let mut peak_strain: f64 = 0.0;
    let mut instability = None;
    let (mut rest, mut perturbations, mut pushed) = (None, 0, false);
    let stop_reason = loop {
        step(model, state, &mut ws);
        if let Some(i) = step_failure(model, state, &ws) {
            instability = Some(i);
            break StopReason::Unstable;
        }
        let last = if implicit {
            state.time >= opt.t_end * (1.0 - 1e-12)
        } else {
            state.step >= end_step
        };
        if !implicit && state.step % opt.sample_steps != 0 && !last {
            continue;
        }
        let sample = EnergySample::take(model, state, &ws.forces, stored);
        let strain = analysis::max_bar_strain(model, &state.position);
        if let Some(i) = sample_failure(model, state, &sample, (input, rounding), strain) {
            instability = Some(i);
            break StopReason::Unstable;
        }
        ledger.record(sample);
        peak_strain = peak_strain.max(strain.1);
        good.clone_from(state);
        while next_event < events.len() && sample.time >= events[next_event] {
            next_event += 1;
            peak_kinetic = 0.0;
            quiet_since = None;
        }
        peak_kinetic = peak_kinetic.max(sample.kinetic);
        // After a push off a saddle the sheet starts from rest: no rest is declared until it
        // has moved faster than the rest threshold again.
        pushed &= sample.kinetic <= opt.rest_tolerance * peak_kinetic;
        if peak_kinetic > 0.0
            && sample.kinetic <= opt.rest_tolerance * peak_kinetic
            && sample.time > last_event
            && !pushed
        {
            let since = *quiet_since.get_or_insert(sample.time);
            if sample.time - since >= opt.rest_window {
                let check = crate::analysis::stiffness::stability(model, state).ok();
                match check {
                    // (Not at t_end: the run ends there, at rest or not.)
                    Some(s)
                        if !s.stable && opt.settle == Settle::Stable && perturbations < MAX_PERTURBATIONS && !last =>
                    {
                        push_along(model, state, &s.mode);
                        perturbations += 1;
                        pushed = true;
                        quiet_since = None;
                        continue;
                    }
                    _ => {}
                }
                rest = check.map(|s| RestCheck {
                    min_eigenvalue: s.min_eigenvalue,
                    perturbations,
                    stable: s.stable,
                });
                break StopReason::Rest;
            }
        } else {
            quiet_since = None;
        }
        if observer.observe(model, state, &sample) == Flow::Stop {
            break StopReason::Interrupted;
        }
        if last {
            break StopReason::TEnd;
        }
    };
    if instability.is_some() {
        state.clone_from(&good);
    }
    Ok(RunReport {
        stop_reason,
        steps: state.step,
        sim_time: state.time,
        wall_time_s: started.elapsed().as_secs_f64(),
        threads,
        energy: ledger,
        peak_bar_strain: peak_strain,
        rigid: ws.rigid.as_ref().map(|r| r.stats),
        implicit: ws.implicit_stats(),
        instability,
        rest,
    })
}

/// Most pushes along an unstable mode in one run (`solver.settle = "stable"`).
const MAX_PERTURBATIONS: u32 = 8;

/// The largest particle displacement of a push along an unstable mode, as a fraction of the
/// shortest bar: far above rounding, far below any feature of the pattern.
const PUSH: f64 = 1e-3;

/// Moves the state along `mode` (particles) so that its largest particle displacement is
/// [`PUSH`] of the shortest bar, at rest: the previous positions move with it, so no velocity
/// is added. The sign is fixed (the mode as the Lanczos iteration returns it), so a run is
/// repeatable.
fn push_along(model: &Model, state: &mut State, mode: &[nalgebra::Vector3<f64>]) {
    let largest = mode.iter().map(|m| m.norm()).fold(0.0, f64::max);
    if largest == 0.0 {
        return;
    }
    let scale = PUSH * model.shortest_bar() / largest;
    for (p, m) in mode.iter().enumerate() {
        state.position[p] += m * scale;
        state.prev_position[p] += m * scale;
    }
}
