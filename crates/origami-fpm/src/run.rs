//! The run loop: step until `t_end` or rest, sampling energies and calling an observer every
//! `opt.sample_steps` steps (progress bars now, logging later).

use crate::analysis::{
    self,
    energy::{EnergyLedger, EnergySample},
};
use crate::error::{Error, Result};
use crate::forces::{self, Workspace};
use crate::integrator::{critical_dt, step};
use crate::model::Model;
use crate::state::State;
use std::time::Instant;

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Kinetic energy stayed below `rest_tolerance` × its peak for `rest_window` seconds
    /// (counted after the last lock release or ramp).
    Rest,
    /// Simulated time reached `t_end`.
    TEnd,
    /// The observer asked to stop (e.g. Ctrl-C).
    Interrupted,
    /// The solver stopped before producing non-finite or unphysical numbers
    /// ([`RunReport::instability`] says why).
    Unstable,
}

impl StopReason {
    /// Name used in summaries.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Rest => "rest",
            StopReason::TEnd => "t_end",
            StopReason::Interrupted => "interrupted",
            StopReason::Unstable => "unstable",
        }
    }
}

/// What the observer wants after a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Keep going.
    Continue,
    /// Stop now (the run ends with [`StopReason::Interrupted`]).
    Stop,
}

/// Called every `opt.sample_steps` steps with the newest energy sample.
pub trait Observer: Send {
    /// Sees the model, the state and the sample; may stop the run.
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow;
}

/// Which samples are frames: one every `every` simulated seconds, the first at `next`
/// (shared by the observers that record or log frames).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameClock {
    /// Simulated seconds between frames.
    pub every: f64,
    /// Time of the next frame, s.
    pub next: f64,
}

impl FrameClock {
    /// Frames every `every` s from `first`.
    pub fn new(every: f64, first: f64) -> FrameClock {
        FrameClock { every, next: first }
    }

    /// Whether the sample at `time` is a frame (allowing rounding of a part of a step `dt`);
    /// if so, moves on to the next frame time after it.
    pub fn due(&mut self, time: f64, dt: f64) -> bool {
        if time < self.next - 1e-9 * dt {
            return false;
        }
        while self.next <= time + 1e-9 * dt {
            self.next += self.every;
        }
        true
    }
}

/// Two observers in turn (e.g. a progress bar and a log); stops if either asks to.
pub struct Both<'a>(pub &'a mut dyn Observer, pub &'a mut dyn Observer);

impl Observer for Both<'_> {
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow {
        let a = self.0.observe(model, state, sample);
        let b = self.1.observe(model, state, sample);
        if a == Flow::Stop || b == Flow::Stop {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}

/// An observer that only watches.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _: &Model, _: &State, _: &EnergySample) -> Flow {
        Flow::Continue
    }
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Why it ended.
    pub stop_reason: StopReason,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Wall-clock time of the loop, s.
    pub wall_time_s: f64,
    /// Threads of the pool the run used.
    pub threads: usize,
    /// Energy samples and the balance (finite samples only).
    pub energy: EnergyLedger,
    /// Rigid bars: what the projection cost.
    pub rigid: Option<RigidStats>,
    /// Largest bar strain |ℓ − ℓ0|/ℓ0 over the samples.
    pub peak_bar_strain: f64,
    /// Why the run was stopped as unstable, if it was.
    pub instability: Option<Instability>,
}

/// The cost of the rigid-bar projection over a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RigidStats {
    /// Factorisations of the bar coupling matrix.
    pub factorisations: u64,
    /// Linear solves (Newton iterations).
    pub solves: u64,
    /// Stored entries of the factor.
    pub factor_size: usize,
    /// Projections SHAKE could not solve, done by the nearest-point fallback.
    pub fallbacks: u64,
    /// Steps split into sub-steps (`solver.max_step_rotation_deg`).
    pub split_steps: u64,
    /// Sub-steps of those steps.
    pub substeps: u64,
    /// Projections after contact corrections (contact with rigid bars).
    pub contact_projections: u64,
    /// Steps that ended on contact with bars strained (rigid bars and contact could not both
    /// hold within the rounds of a step).
    pub contact_strained_steps: u64,
    /// Largest relative bar length error those steps left.
    pub contact_strain: f64,
}

/// What made the solver stop a run (NaN/Inf, energy growth, bar strain, rigid bars that do not
/// converge), where, and a time step that should work.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Instability {
    /// Step at which it was detected.
    pub step: u64,
    /// Simulated time of that step, s.
    pub time: f64,
    /// The worst element, e.g. `bar 17` or `particle 3`.
    pub element: String,
    /// What was detected, with the numbers.
    pub what: String,
    /// A time step that should be stable: min(dt_safety × critical step, Δt/2), s.
    pub suggested_dt: f64,
}

impl RunReport {
    /// `Err(Error::Unstable)` if the run was stopped as unstable, else the report.
    pub fn check(self) -> Result<RunReport> {
        match self.instability {
            Some(i) => Err(Error::Unstable {
                step: i.step,
                time: i.time,
                element: i.element,
                what: i.what,
                suggested_dt: i.suggested_dt,
            }),
            None => Ok(self),
        }
    }

    /// The last energy sample.
    pub fn final_energy(&self) -> EnergySample {
        self.energy.history.last().copied().unwrap_or_default()
    }
}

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
    let mut peak_kinetic: f64 = 0.0;
    let mut quiet_since: Option<f64> = None;
    // The start sample: potentials of the start configuration, at rest.
    let neutral = state.neutral(model).to_vec();
    forces::evaluate(
        model,
        &state.position,
        &neutral,
        &mut state.crease_theta,
        &mut state.crease_dir,
        &mut ws,
    );
    ledger.record(EnergySample::take(model, state, &ws, stored));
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
    let stop_reason = loop {
        step(model, state, &mut ws);
        if let Some(i) = step_failure(model, state, &ws) {
            instability = Some(i);
            break StopReason::Unstable;
        }
        let last = state.step >= end_step;
        if state.step % opt.sample_steps != 0 && !last {
            continue;
        }
        let sample = EnergySample::take(model, state, &ws, stored);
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
        if peak_kinetic > 0.0 && sample.kinetic <= opt.rest_tolerance * peak_kinetic && sample.time > last_event {
            let since = *quiet_since.get_or_insert(sample.time);
            if sample.time - since >= opt.rest_window {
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
        rigid: ws.rigid.as_ref().map(|r| RigidStats {
            factorisations: r.factorisations,
            solves: r.solves,
            factor_size: r.factor_size(),
            fallbacks: r.fallbacks,
            split_steps: r.split_steps,
            substeps: r.substeps,
            contact_projections: r.contact_projections,
            contact_strained_steps: r.contact_strained_steps,
            contact_strain: r.contact_strain,
        }),
        instability,
    })
}

/// An [`Instability`] at the current step of `state`.
fn unstable(model: &Model, state: &State, element: String, what: String) -> Instability {
    let dt = model.opt.dt;
    Instability {
        step: state.step,
        time: state.time,
        element,
        what,
        suggested_dt: (model.opt.dt_safety * critical_dt(model).value).min(0.5 * dt),
    }
}

/// Steps in a row that contact with rigid bars may end with the bars strained before the run
/// stops: an isolated one is removed by the next projection, but where the bars cannot make
/// room for a contact (flat-folded stacks) every step ends so, each costing its full rounds
/// (about 1 s per step on 4 loops) while the energy balance drifts (9% there).
const CONTACT_STRAINED_STEPS: u32 = 10;

/// Checked every step: positions finite, rigid bars converged, and contact with rigid bars
/// not leaving them strained step after step.
fn step_failure(model: &Model, state: &State, ws: &Workspace) -> Option<Instability> {
    if let Some(p) = state.position.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
        return Some(unstable(
            model,
            state,
            format!("particle {p}"),
            "position is not finite".into(),
        ));
    }
    if let Some((n, strain, bar)) = ws.rigid.as_ref().map(|r| r.contact_strained_run) {
        if n >= CONTACT_STRAINED_STEPS {
            return Some(unstable(
                model,
                state,
                format!("bar {bar}"),
                format!(
                    "contact with rigid bars left the bars strained in {n} steps in a row (relative length error {strain:.2e} > \
                     solver.rigid_tolerance {:.1e}): the bars cannot make room for the contact, as near flat-folded stacks; \
                     use solver.bars = \"elastic\" there (or contact.mode = \"off\", if panels may pass through each other)",
                    model.opt.rigid_tolerance
                ),
            ));
        }
    }
    match ws.projection {
        Some(pr) if !pr.converged => Some(unstable(
            model,
            state,
            format!("bar {}", pr.worst_bar),
            format!(
                "rigid bars did not converge in {} iterations (relative length error {:.2e} > solver.rigid_tolerance {:.1e}; \
                 raise solver.rigid_max_iterations or lower dt)",
                pr.iterations, pr.worst_strain, model.opt.rigid_tolerance
            ),
        )),
        _ => None,
    }
}

/// Checked at every sample: energies finite, energy not growing beyond what was put in (`input`,
/// J; growth below `rounding`, J, is ignored), bar strains within bound.
fn sample_failure(
    model: &Model,
    state: &State,
    sample: &EnergySample,
    (input, rounding): (f64, f64),
    (bar, strain): (usize, f64),
) -> Option<Instability> {
    let fastest = || {
        let p = (0..model.particles())
            .max_by(|&a, &b| {
                let e = |p: usize| model.particle_mass[p] * state.velocity[p].norm_squared();
                e(a).total_cmp(&e(b))
            })
            .unwrap_or(0);
        format!("particle {p}")
    };
    let energies = [
        sample.remaining,
        sample.strain,
        sample.kinetic,
        sample.damping,
        sample.contact,
    ];
    if !energies.iter().all(|e| e.is_finite()) {
        return Some(unstable(model, state, fastest(), "an energy term is not finite".into()));
    }
    let accounted = sample.remaining + sample.strain + sample.kinetic + sample.damping + sample.contact;
    let growth = accounted - input - sample.actuation;
    if growth > (model.opt.max_energy_growth * (input + sample.actuation.max(0.0))).max(rounding) {
        return Some(unstable(
            model,
            state,
            fastest(),
            format!(
                "energy grew by {:.2e} J beyond the {:.3e} J put in (bound solver.max_energy_growth = {})",
                growth,
                input + sample.actuation,
                model.opt.max_energy_growth
            ),
        ));
    }
    if model.elastic_bars() && strain > model.opt.max_bar_strain {
        return Some(unstable(
            model,
            state,
            format!("bar {bar}"),
            format!(
                "strain {strain:.3e} exceeds solver.max_bar_strain = {}",
                model.opt.max_bar_strain
            ),
        ));
    }
    None
}
