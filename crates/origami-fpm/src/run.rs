//! The run loop: step until `t_end` or rest, sampling energies and calling an observer every
//! `opt.sample_steps` steps (progress bars now, logging later).

use crate::analysis::energy::{EnergyLedger, EnergySample};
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
    /// Kinetic energy stayed below `rest_tolerance` × its peak for `rest_window` seconds.
    Rest,
    /// Simulated time reached `t_end`.
    TEnd,
    /// The observer asked to stop (e.g. Ctrl-C).
    Interrupted,
}

impl StopReason {
    /// Name used in summaries.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Rest => "rest",
            StopReason::TEnd => "t_end",
            StopReason::Interrupted => "interrupted",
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
    /// Energy samples and the balance.
    pub energy: EnergyLedger,
}

impl RunReport {
    /// The last energy sample.
    pub fn final_energy(&self) -> EnergySample {
        self.energy.history.last().copied().unwrap_or_default()
    }
}

/// Runs `state` forward under `model` until rest, `t_end` or the observer stops it. Uses a
/// pool of `model.opt.threads` threads (0 = all cores). Stops with [`Error::Unstable`]
/// instead of returning non-finite numbers.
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
    forces::evaluate(
        model,
        &state.position,
        &mut state.crease_theta,
        &mut state.crease_dir,
        &mut ws,
    );
    ledger.record(EnergySample::take(model, state, &ws, stored));
    let stop_reason = loop {
        step(model, state, &mut ws);
        let last = state.step >= end_step;
        if state.step % opt.sample_steps != 0 && !last {
            continue;
        }
        let sample = EnergySample::take(model, state, &ws, stored);
        check_finite(model, state, &sample)?;
        ledger.record(sample);
        peak_kinetic = peak_kinetic.max(sample.kinetic);
        if peak_kinetic > 0.0 && sample.kinetic <= opt.rest_tolerance * peak_kinetic {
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
    Ok(RunReport {
        stop_reason,
        steps: state.step,
        sim_time: state.time,
        wall_time_s: started.elapsed().as_secs_f64(),
        threads,
        energy: ledger,
    })
}

/// Fails with [`Error::Unstable`] naming the first non-finite particle or energy.
fn check_finite(model: &Model, state: &State, sample: &EnergySample) -> Result<()> {
    let bad_particle = state.position.iter().position(|x| !x.iter().all(|c| c.is_finite()));
    let energies_ok = [sample.remaining, sample.strain, sample.kinetic, sample.damping]
        .iter()
        .all(|e| e.is_finite());
    if bad_particle.is_none() && energies_ok {
        return Ok(());
    }
    let what = match bad_particle {
        Some(p) => format!("particle {p} has a non-finite position"),
        None => "an energy term is not finite".to_string(),
    };
    Err(Error::Unstable {
        step: state.step,
        time: state.time,
        what,
        suggested_dt: 0.5 * critical_dt(model).value,
    })
}
