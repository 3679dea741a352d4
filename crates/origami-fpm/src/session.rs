//! The one run path of the front ends (`origami-fpm run`, the Python module's `run` and
//! `sweep`, `python -m origami_fpm run`): a compiled scene run to
//! its end with the outputs it asks for — the scene's MCAP log, frames kept in memory, a
//! progress callback, an interrupt flag — and the files of [`Outputs`] written afterwards.

use crate::analysis::crease_angles;
use crate::analysis::energy::EnergySample;
use crate::error::{Error, Result};
use crate::io::mcap_log::McapLog;
use crate::io::summary::{self, Summary};
use crate::io::{check_writable, fold, mesh, write_atomic};
use crate::model::Model;
use crate::run::{run, Flow, FrameClock, Observer, RunReport};
use crate::scene::Scene;
use crate::state::State;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Files written when the run has ended (for an unstable run: of its last good sample), each
/// through a temporary name and a rename.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// The summary as pretty-printed JSON ([`Summary`]).
    pub summary: Option<PathBuf>,
    /// The final state (positions, panels) as JSON.
    pub state: Option<PathBuf>,
    /// The pattern with its start and final states as FOLD 1.2.
    pub fold: Option<PathBuf>,
    /// The final shape as a Wavefront OBJ mesh.
    pub obj: Option<PathBuf>,
    /// The final shape as a legacy VTK mesh (panel kinds, curvature).
    pub vtk: Option<PathBuf>,
    /// The tuck axis points over the top triangles as a Wavefront OBJ mesh: the mid-surface
    /// the curvature analysis and the inverse design measure (a design's mesh target).
    pub axis_obj: Option<PathBuf>,
}

impl Outputs {
    /// The requested paths, in the order they are written.
    fn paths(&self) -> impl Iterator<Item = &PathBuf> {
        [
            &self.summary,
            &self.state,
            &self.fold,
            &self.obj,
            &self.vtk,
            &self.axis_obj,
        ]
        .into_iter()
        .flatten()
    }

    /// Checks, before a run starts, that every requested file can be written: its folder
    /// exists and takes a new file (a probe file is created and removed), so a typo in a path
    /// does not lose a long run.
    pub fn check(&self) -> Result<()> {
        self.paths().try_for_each(|p| check_writable(p))
    }
}

/// What a front end asks of a run besides the scene.
#[derive(Default)]
pub struct Request<'a> {
    /// Files to write at the end.
    pub outputs: Outputs,
    /// Keep a frame in memory every this many simulated seconds ([`Frames`]): the start
    /// state, then one every interval, and the final state.
    pub frames: Option<f64>,
    /// Called with every energy sample (progress bars).
    pub progress: Option<&'a mut (dyn FnMut(&EnergySample) + Send)>,
    /// Stops the run cleanly at the next sample once set (Ctrl-C); it ends `interrupted`.
    pub interrupt: Option<&'a AtomicBool>,
}

/// The frames a run kept in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frames {
    /// (frames) simulated time, s.
    pub time: Vec<f64>,
    /// (frames × particles × 3) positions, m.
    pub positions: Vec<f64>,
    /// (frames × creases) dihedrals, the paper's convention, degrees.
    pub dihedral_deg: Vec<f64>,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The final state (an unstable run's last good sample).
    pub state: State,
    /// How the run went; `report.instability` says why a run stopped as unstable.
    pub report: RunReport,
    /// Its summary.
    pub summary: Summary,
    /// The frames kept, if [`Request::frames`] asked for them.
    pub frames: Option<Frames>,
}

impl Simulation {
    /// `Err(Error::Unstable)` if the run was stopped as unstable, else the simulation.
    pub fn check(self) -> Result<Simulation> {
        match &self.report.instability {
            Some(i) => Err(Error::Unstable(i.clone())),
            None => Ok(self),
        }
    }
}

/// Runs `model` (compiled from `scene`: the caller compiles first, to see the model's
/// warnings) to rest, `t_end`, an interrupt or an instability, with the scene's MCAP log and
/// what `request` asks for; then writes the requested files. A run stopped as unstable still
/// writes them and returns `Ok`: [`Simulation::check`] turns it into the error.
pub fn simulate(scene: &Scene, model: &Model, request: Request) -> Result<Simulation> {
    request.outputs.check()?;
    let mut state = State::new(model);
    let mut frames = request.frames.map(|every| Recorder::new(every, model, &state));
    let mut log = McapLog::from_scene(model, scene)?;
    if let Some(log) = log.as_mut() {
        log.start(model, &state);
    }
    let mut watch = Watch {
        progress: request.progress,
        interrupt: request.interrupt,
        frames: frames.as_mut(),
        log: log.as_mut(),
    };
    let report = run(model, &mut state, &mut watch);
    if let Ok(r) = &report {
        // The final state is the last frame, even if it falls between frame times.
        if let Some(frames) = frames.as_mut() {
            frames.last(model, &state);
        }
        if let Some(log) = log.as_mut() {
            log.log(model, &state, &r.final_energy());
        }
    }
    // The log is finished whatever happened: an interrupted run leaves a complete file.
    if let Some(log) = log {
        log.finish()?;
    }
    let report = report?;
    let summary = summary::summary(model, &state, &report);
    write_outputs(model, &state, &summary, &request.outputs)?;
    Ok(Simulation {
        state,
        report,
        summary,
        frames: frames.map(|f| f.frames),
    })
}

/// Writes the files `outputs` asks for.
fn write_outputs(model: &Model, state: &State, summary: &Summary, outputs: &Outputs) -> Result<()> {
    let json = |path: &PathBuf, text: serde_json::Result<String>| {
        let text = text.map_err(|e| Error::Io {
            path: path.clone(),
            source: std::io::Error::other(e),
        })?;
        write_atomic(path, text.as_bytes())
    };
    if let Some(path) = &outputs.summary {
        json(path, serde_json::to_string_pretty(summary))?;
    }
    if let Some(path) = &outputs.state {
        json(path, serde_json::to_string(&summary::state_file(model, state)))?;
    }
    if let Some(path) = &outputs.fold {
        let end = crease_angles(model, state);
        let states = [
            ("start", &model.particle_initial[..], &model.crease_initial[..]),
            ("final", &state.position[..], &end[..]),
        ];
        json(path, serde_json::to_string_pretty(&fold::fold_json(model, &states)))?;
    }
    if let Some(path) = &outputs.obj {
        write_atomic(path, mesh::obj(model, &state.position).as_bytes())?;
    }
    if let Some(path) = &outputs.vtk {
        let title = format!("origami-fpm final state, t = {} s", state.time);
        write_atomic(path, mesh::vtk(model, &state.position, &title).as_bytes())?;
    }
    if let Some(path) = &outputs.axis_obj {
        let top = crate::analysis::curvature::TopMesh::of(model);
        if top.faces.is_empty() {
            return Err(Error::Io {
                path: path.clone(),
                source: std::io::Error::other("the pattern has no tucks: it has no axis-point mesh"),
            });
        }
        write_atomic(
            path,
            mesh::target_obj(&top.positions(&state.position), &top.faces).as_bytes(),
        )?;
    }
    Ok(())
}

/// Keeps frames in memory: the start state, one every `every` simulated seconds, the last.
struct Recorder {
    clock: FrameClock,
    frames: Frames,
}

impl Recorder {
    /// Frames every `every` s, the start state the first.
    fn new(every: f64, model: &Model, start: &State) -> Recorder {
        let mut r = Recorder {
            clock: FrameClock::new(every, every),
            frames: Frames::default(),
        };
        r.record(model, start);
        r
    }

    fn record(&mut self, model: &Model, state: &State) {
        let f = &mut self.frames;
        f.time.push(state.time);
        for p in &state.position {
            f.positions.extend_from_slice(&[p.x, p.y, p.z]);
        }
        f.dihedral_deg
            .extend(crease_angles(model, state).iter().map(|t| t.to_degrees()));
    }

    /// Records the final state unless it is a frame already.
    fn last(&mut self, model: &Model, state: &State) {
        if self.frames.time.last() != Some(&state.time) {
            self.record(model, state);
        }
    }
}

/// The observer of [`simulate`]: frames, the MCAP log, the progress callback, the interrupt.
struct Watch<'a, 'r> {
    progress: Option<&'a mut (dyn FnMut(&EnergySample) + Send)>,
    interrupt: Option<&'a AtomicBool>,
    frames: Option<&'r mut Recorder>,
    log: Option<&'r mut McapLog>,
}

impl Observer for Watch<'_, '_> {
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow {
        if let Some(frames) = self.frames.as_deref_mut() {
            if frames.clock.due(state.time, model.opt.dt) {
                frames.record(model, state);
            }
        }
        if let Some(log) = self.log.as_deref_mut() {
            log.observe(model, state, sample);
        }
        if let Some(progress) = self.progress.as_deref_mut() {
            progress(sample);
        }
        if self.interrupt.is_some_and(|stop| stop.load(Ordering::Relaxed)) {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}
