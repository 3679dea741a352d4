//! `run`: one scene through the core's run path ([`origami_fpm::simulate`]) with the GIL
//! released, and its result as NumPy arrays (owning the Rust buffers, no copies) and dicts.

use crate::errors::{scene_error, to_py, to_py_in, unstable};
use crate::scene::{scene_from_py, to_dict};
use numpy::{IntoPyArray, PyArrayMethods};
use origami_fpm::analysis::curvature::TopMesh;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::io::mesh::panel_tucks;
use origami_fpm::{simulate, Model, Outputs, Request, Simulation};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// How often the waiting thread polls for signals and reports progress.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` on a scoped thread while this thread (GIL released) polls for signals every
/// 20 ms and calls `tick` (with the GIL). An exception raised by either sets `stop`, which
/// `work` is to act on, and is returned after `work` has ended.
pub fn supervised<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
    tick: impl Fn(Python<'_>) -> PyResult<()> + Send + Sync,
) -> (T, Option<PyErr>) {
    py.detach(|| {
        std::thread::scope(|s| {
            let handle = s.spawn(work);
            let mut raised: Option<PyErr> = None;
            while !handle.is_finished() {
                std::thread::sleep(POLL);
                if raised.is_none() {
                    let r = Python::attach(|py| py.check_signals().and_then(|_| tick(py)));
                    if let Err(e) = r {
                        stop.store(true, Ordering::Relaxed);
                        raised = Some(e);
                    }
                }
            }
            let out = match handle.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            };
            (out, raised)
        })
    })
}

/// Runs a scene to rest or `solver.t_end` (see `origami_fpm.run`): frames every
/// `frame_interval` simulated seconds, `progress(t, t_end)` every 20 ms, the scene's MCAP log,
/// and the files `summary`, `state`, `fold`, `obj`, `vtk` written as the CLI writes them.
/// Returns the arrays, the summary dict, and for a run stopped as unstable its
/// `UnstableError` (in `unstable`, not raised: the arrays are of its last good sample).
#[pyfunction]
#[pyo3(signature = (scene, frame_interval=None, progress=None, *, summary=None, state=None, fold=None, obj=None, vtk=None))]
#[allow(clippy::too_many_arguments)]
pub fn run<'py>(
    scene: &Bound<'py, PyAny>,
    frame_interval: Option<f64>,
    progress: Option<Py<PyAny>>,
    summary: Option<PathBuf>,
    state: Option<PathBuf>,
    fold: Option<PathBuf>,
    obj: Option<PathBuf>,
    vtk: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = scene.py();
    let scene = scene_from_py(scene)?;
    let model = origami_fpm::compile(&scene).map_err(|e| to_py_in(py, e, &scene))?;
    let every = frame_interval.unwrap_or((model.opt.t_end / 200.0).max(scene.solver.sample_interval));
    if !(every.is_finite() && every > 0.0) {
        let message = format!("frame_interval = {every}: must be a number > 0 (s)");
        return Err(scene_error(py, message, Some("frame_interval")));
    }
    let outputs = Outputs {
        summary,
        state,
        fold,
        obj,
        vtk,
        axis_obj: None,
    };
    let stop = AtomicBool::new(false);
    let now = AtomicU64::new(0f64.to_bits());
    let t_end = model.opt.t_end;
    let (sim, raised) = supervised(
        py,
        &stop,
        || {
            let mut tell = |sample: &EnergySample| now.store(sample.time.to_bits(), Ordering::Relaxed);
            let request = Request {
                outputs,
                frames: Some(every),
                progress: Some(&mut tell),
                interrupt: Some(&stop),
            };
            simulate(&scene, &model, request)
        },
        |py| match &progress {
            Some(cb) => cb
                .call1(py, (f64::from_bits(now.load(Ordering::Relaxed)), t_end))
                .map(|_| ()),
            None => Ok(()),
        },
    );
    if let Some(e) = raised {
        return Err(e);
    }
    let sim = sim.map_err(|e| to_py(py, e))?;
    output(py, &model, sim)
}

/// The dict of a finished run: frames, energy history, the model's tables, the summary and
/// the lines the CLI prints of it.
pub fn output<'py>(py: Python<'py>, model: &Model, sim: Simulation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let frames = sim.frames.unwrap_or_default();
    let n = frames.time.len();
    let (np, nc) = (model.particles(), model.creases());
    d.set_item("time", frames.time.into_pyarray(py))?;
    d.set_item("positions", frames.positions.into_pyarray(py).reshape([n, np, 3])?)?;
    d.set_item("dihedral_deg", frames.dihedral_deg.into_pyarray(py).reshape([n, nc])?)?;
    let h = &sim.report.energy.history;
    let energy = PyDict::new(py);
    let column = |f: fn(&EnergySample) -> f64| h.iter().map(f).collect::<Vec<f64>>();
    energy.set_item("time", column(|s| s.time).into_pyarray(py))?;
    energy.set_item("stored", column(|s| s.stored).into_pyarray(py))?;
    energy.set_item("released", column(|s| s.released).into_pyarray(py))?;
    energy.set_item("remaining", column(|s| s.remaining).into_pyarray(py))?;
    energy.set_item("strain", column(|s| s.strain).into_pyarray(py))?;
    energy.set_item("kinetic", column(|s| s.kinetic).into_pyarray(py))?;
    energy.set_item("damping", column(|s| s.damping).into_pyarray(py))?;
    energy.set_item("contact", column(|s| s.contact).into_pyarray(py))?;
    energy.set_item("actuation", column(|s| s.actuation).into_pyarray(py))?;
    energy.set_item("numerical", column(|s| s.numerical).into_pyarray(py))?;
    d.set_item("energy", energy)?;
    let kinds: Vec<&str> = model.crease_kind.iter().map(|k| k.name()).collect();
    d.set_item("crease_kind", kinds)?;
    let opt = |v: &[Option<u32>]| v.iter().map(|t| t.map_or(-1, |t| t as i64)).collect::<Vec<i64>>();
    d.set_item("crease_tuck", opt(&model.crease_tuck).into_pyarray(py))?;
    d.set_item("crease_group", opt(&model.crease_group).into_pyarray(py))?;
    let ring: Vec<Option<u32>> = model
        .crease_tuck
        .iter()
        .map(|t| t.map(|t| model.tuck_ring[t as usize]))
        .collect();
    d.set_item("crease_ring", opt(&ring).into_pyarray(py))?;
    let locked: Vec<bool> = match &model.constraints {
        Some(c) => c.locked_crease.clone(),
        None => vec![false; nc],
    };
    d.set_item("crease_locked", locked.into_pyarray(py))?;
    let nodes: Vec<i64> = model.crease_nodes.iter().flatten().map(|&p| p as i64).collect();
    d.set_item("crease_nodes", nodes.into_pyarray(py).reshape([nc, 4])?)?;
    d.set_item("panel_tuck", opt(&panel_tucks(model)).into_pyarray(py))?;
    let panels: Vec<i64> = model.panel_nodes.iter().flatten().map(|&p| p as i64).collect();
    d.set_item("panels", panels.into_pyarray(py).reshape([model.panels(), 3])?)?;
    let flat: Vec<f64> = model.particle_flat.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    d.set_item("flat_positions", flat.into_pyarray(py).reshape([np, 3])?)?;
    let mesh = TopMesh::of(model);
    let nv = mesh.vertex_particles.len();
    let vp: Vec<i64> = mesh.vertex_particles.iter().flatten().map(|&p| p as i64).collect();
    let per = vp.len().checked_div(nv).unwrap_or(3);
    d.set_item("top_vertex_particles", vp.into_pyarray(py).reshape([nv, per])?)?;
    let faces: Vec<i64> = mesh.faces.iter().flatten().map(|&p| p as i64).collect();
    d.set_item("top_faces", faces.into_pyarray(py).reshape([mesh.faces.len(), 3])?)?;
    d.set_item("summary", to_dict(py, &sim.summary)?)?;
    d.set_item("report", origami_fpm::io::report::run_lines(&sim.summary, &sim.report))?;
    let error = match &sim.report.instability {
        Some(i) => Some(unstable(py, i)?),
        None => None,
    };
    d.set_item("unstable", error)?;
    Ok(d)
}
