//! `origami_fpm._core`: the thin binding layer between Python and the Rust core. Scenes cross
//! the boundary as JSON text (validated here by the core's own rules), results come back as
//! NumPy arrays that own the Rust buffers (no copies). Runs release the GIL; the calling thread
//! waits for them while it polls for signals (Ctrl-C) and calls the progress callback, so a
//! KeyboardInterrupt arrives within 20 ms plus the time to the next sample.
//!
//! Everything user-facing (the `Scene` class, `run`, `sweep`, plots) is Python in `python/`.

use numpy::{IntoPyArray, PyArrayMethods};
use origami_fpm::analysis::crease_angles;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::io::summary;
use origami_fpm::{Error, Flow, FrameClock, Model, Observer, RunReport, Scene, State};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;

/// How often the waiting thread polls for signals and reports progress.
const POLL: Duration = Duration::from_millis(20);

/// Builds an exception of `origami_fpm.errors.<class>` with keyword attributes.
fn py_error(py: Python<'_>, class: &str, message: String, extra: &[(&str, Py<PyAny>)]) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let cls = py.import("origami_fpm.errors")?.getattr(class)?;
        let kwargs = PyDict::new(py);
        for (k, v) in extra {
            kwargs.set_item(k, v)?;
        }
        Ok(PyErr::from_value(cls.call((message.clone(),), Some(&kwargs))?))
    };
    make().unwrap_or_else(|e| e)
}

/// The dotted field a core error names, if any.
fn field_of(e: &Error) -> Option<String> {
    match e {
        Error::InvalidField { field, .. } => Some(field.clone()),
        Error::SceneSyntax { message, .. } => message.split('`').nth(1).map(str::to_string),
        _ => None,
    }
}

/// The Python exception for a core error.
fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let message = e.to_string();
    match &e {
        Error::InvalidField { .. } | Error::SceneSyntax { .. } | Error::InvalidPattern(_) => {
            let field = field_of(&e).into_pyobject(py).map(|f| f.into_any().unbind());
            py_error(
                py,
                "SceneError",
                message,
                &[("field", field.unwrap_or_else(|_| py.None()))],
            )
        }
        Error::Unstable {
            step,
            time,
            element,
            suggested_dt,
            ..
        } => {
            let kv = |v: Bound<'_, PyAny>| v.unbind();
            let extra = [
                ("step", step.into_pyobject(py).map(|v| kv(v.into_any()))),
                ("time", time.into_pyobject(py).map(|v| kv(v.into_any()))),
                ("element", element.into_pyobject(py).map(|v| kv(v.into_any()))),
                ("suggested_dt", suggested_dt.into_pyobject(py).map(|v| kv(v.into_any()))),
            ];
            let extra: Vec<(&str, Py<PyAny>)> = extra
                .into_iter()
                .map(|(k, v)| (k, v.unwrap_or_else(|_| py.None())))
                .collect();
            py_error(py, "UnstableError", message, &extra)
        }
        Error::Io { .. } => pyo3::exceptions::PyOSError::new_err(message),
        _ => py_error(py, "OrigamiError", message, &[]),
    }
}

/// Parses and validates scene JSON; a bad value names its dotted path.
fn scene_from_json(py: Python<'_>, json: &str) -> PyResult<Scene> {
    let de = &mut serde_json::Deserializer::from_str(json);
    let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let message = format!("scene field `{field}`: {}", e.inner());
        let field = field.into_pyobject(py).map(|f| f.into_any().unbind());
        py_error(
            py,
            "SceneError",
            message,
            &[("field", field.unwrap_or_else(|_| py.None()))],
        )
    })?;
    scene.validate().map_err(|e| to_py(py, e))?;
    Ok(scene)
}

fn scene_json(scene: &Scene) -> PyResult<String> {
    serde_json::to_string(scene).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// The default scene as JSON: every table and key a scene has.
#[pyfunction]
fn default_scene() -> PyResult<String> {
    scene_json(&Scene::default())
}

/// Validates scene JSON and returns it normalised (every key present).
#[pyfunction]
fn normalize_scene(py: Python<'_>, json: &str) -> PyResult<String> {
    scene_json(&scene_from_json(py, json)?)
}

/// Reads a scene TOML file, validates it, returns it as normalised JSON.
#[pyfunction]
fn load_scene(py: Python<'_>, path: &str) -> PyResult<String> {
    let scene = Scene::load(Path::new(path)).map_err(|e| to_py(py, e))?;
    scene_json(&scene)
}

/// Model sizes, time step and critical step of a scene (like `origami-fpm check --json`).
#[pyfunction]
fn check(py: Python<'_>, json: &str) -> PyResult<String> {
    let scene = scene_from_json(py, json)?;
    let model = Model::build(&scene).map_err(|e| to_py(py, e))?;
    Ok(summary::check_json(&model).to_string())
}

/// Records frames (positions and dihedrals) every `every` seconds of simulated time, and
/// stops when asked to from the waiting thread.
struct Recorder<'a> {
    clock: FrameClock,
    time: Vec<f64>,
    positions: Vec<f64>,
    dihedral_deg: Vec<f64>,
    stop: &'a AtomicBool,
    now: &'a AtomicU64,
}

impl Recorder<'_> {
    fn record(&mut self, model: &Model, state: &State) {
        self.time.push(state.time);
        for p in &state.position {
            self.positions.extend_from_slice(&[p.x, p.y, p.z]);
        }
        self.dihedral_deg
            .extend(crease_angles(model, state).iter().map(|t| t.to_degrees()));
    }
}

impl Observer for Recorder<'_> {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        if self.clock.due(state.time, model.opt.dt) {
            self.record(model, state);
        }
        self.now.store(state.time.to_bits(), Ordering::Relaxed);
        if self.stop.load(Ordering::Relaxed) {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}

/// Runs `work` on a scoped thread while this thread (GIL released) polls for signals every
/// 20 ms and calls `tick` (with the GIL); a raised exception sets `stop` and is returned
/// after `work` has ended.
fn supervised<T: Send>(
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

/// Runs a scene; returns a dict of NumPy arrays and the summary JSON (see `origami_fpm.run`).
#[pyfunction]
#[pyo3(signature = (json, frame_interval=None, progress=None))]
fn run<'py>(
    py: Python<'py>,
    json: &str,
    frame_interval: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = scene_from_json(py, json)?;
    let model = Model::build(&scene).map_err(|e| to_py(py, e))?;
    let every = frame_interval.unwrap_or((model.opt.t_end / 200.0).max(scene.solver.sample_interval));
    if !(every.is_finite() && every > 0.0) {
        let field = "frame_interval".into_pyobject(py)?.into_any().unbind();
        return Err(py_error(
            py,
            "SceneError",
            format!("frame_interval = {every}: must be a number > 0 (s)"),
            &[("field", field)],
        ));
    }
    let stop = AtomicBool::new(false);
    let now = AtomicU64::new(0f64.to_bits());
    let mut state = State::new(&model);
    // The start state is the first frame; the next is `every` later.
    let mut rec = Recorder {
        clock: FrameClock::new(every, every),
        time: Vec::new(),
        positions: Vec::new(),
        dihedral_deg: Vec::new(),
        stop: &stop,
        now: &now,
    };
    rec.record(&model, &state);
    let t_end = model.opt.t_end;
    let mut log = origami_fpm::io::mcap_log::McapLog::from_scene(&model, &scene).map_err(|e| to_py(py, e))?;
    if let Some(log) = log.as_mut() {
        log.start(&model, &state);
    }
    let (outcome, raised) = supervised(
        py,
        &stop,
        || {
            let report = match log.as_mut() {
                Some(log) => origami_fpm::run(&model, &mut state, &mut origami_fpm::Both(&mut rec, log)),
                None => origami_fpm::run(&model, &mut state, &mut rec),
            };
            if let Ok(r) = &report {
                if rec.time.last() != Some(&state.time) {
                    rec.record(&model, &state);
                }
                if let Some(log) = log.as_mut() {
                    log.log(&model, &state, &r.final_energy());
                }
            }
            // Finish the log whatever happened (an interrupted run leaves a complete file).
            let finished = log.take().map(|l| l.finish());
            (report, finished)
        },
        |py| match &progress {
            Some(cb) => cb
                .call1(py, (f64::from_bits(now.load(Ordering::Relaxed)), t_end))
                .map(|_| ()),
            None => Ok(()),
        },
    );
    let (outcome, finished) = outcome;
    if let Some(Err(e)) = finished {
        return Err(to_py(py, e));
    }
    if let Some(e) = raised {
        return Err(e);
    }
    let report = outcome.map_err(|e| to_py(py, e))?;
    result_dict(py, &model, &state, &report, rec)
}

/// The arrays of a finished run.
fn result_dict<'py>(
    py: Python<'py>,
    model: &Model,
    state: &State,
    report: &RunReport,
    rec: Recorder<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let frames = rec.time.len();
    let (np, nc) = (model.particles(), model.creases());
    d.set_item("time", rec.time.into_pyarray(py))?;
    d.set_item("positions", rec.positions.into_pyarray(py).reshape([frames, np, 3])?)?;
    d.set_item("dihedral_deg", rec.dihedral_deg.into_pyarray(py).reshape([frames, nc])?)?;
    let h = &report.energy.history;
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
    d.set_item(
        "panel_tuck",
        opt(&origami_fpm::io::mesh::panel_tucks(model)).into_pyarray(py),
    )?;
    let panels: Vec<i64> = model.panel_nodes.iter().flatten().map(|&p| p as i64).collect();
    d.set_item("panels", panels.into_pyarray(py).reshape([model.panels(), 3])?)?;
    let flat: Vec<f64> = model.particle_flat.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    d.set_item("flat_positions", flat.into_pyarray(py).reshape([np, 3])?)?;
    let mesh = origami_fpm::analysis::curvature::TopMesh::of(model);
    let nv = mesh.vertex_particles.len();
    let vp: Vec<i64> = mesh.vertex_particles.iter().flatten().map(|&p| p as i64).collect();
    let per = vp.len().checked_div(nv).unwrap_or(3);
    d.set_item("top_vertex_particles", vp.into_pyarray(py).reshape([nv, per])?)?;
    let faces: Vec<i64> = mesh.faces.iter().flatten().map(|&p| p as i64).collect();
    d.set_item("top_faces", faces.into_pyarray(py).reshape([mesh.faces.len(), 3])?)?;
    d.set_item("summary", summary::summary(model, state, report).to_string())?;
    Ok(d)
}

/// Curvatures of a triangle mesh: points (V × 3, m) and faces (F × 3); returns Gaussian (1/m²)
/// and mean (1/m) curvature per vertex (NaN on the boundary), k1, k2 (1/m), the radius (m)
/// and the class.
#[pyfunction]
fn mesh_curvature<'py>(
    py: Python<'py>,
    points: numpy::PyReadonlyArray2<'py, f64>,
    faces: numpy::PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = points.as_array();
    let f = faces.as_array();
    if p.ncols() != 3 || f.ncols() != 3 {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "points and faces must have 3 columns",
        ));
    }
    let nv = p.nrows();
    let x: Vec<nalgebra::Vector3<f64>> = p
        .rows()
        .into_iter()
        .map(|r| nalgebra::Vector3::new(r[0], r[1], r[2]))
        .collect();
    let mut tri = Vec::with_capacity(f.nrows());
    for r in f.rows() {
        if r.iter().any(|&i| i < 0 || i as usize >= nv) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "face {:?} names a vertex outside 0..{nv}",
                r.to_vec()
            )));
        }
        tri.push([r[0] as u32, r[1] as u32, r[2] as u32]);
    }
    let c = origami_fpm::analysis::curvature::curvature(&x, &tri);
    let d = PyDict::new(py);
    d.set_item("gaussian", c.gaussian.clone().into_pyarray(py))?;
    d.set_item("mean", c.mean.clone().into_pyarray(py))?;
    d.set_item("k1", c.k1)?;
    d.set_item("k2", c.k2)?;
    d.set_item("radius", c.radius)?;
    d.set_item("class", c.class)?;
    Ok(d)
}

/// Runs scenes in parallel on this machine (one thread each, GIL released); returns each
/// case's summary JSON, or `{"error": message}` for a case that could not run.
#[pyfunction]
#[pyo3(signature = (jsons, threads=0, progress=None))]
fn sweep(py: Python<'_>, jsons: Vec<String>, threads: usize, progress: Option<Py<PyAny>>) -> PyResult<Vec<String>> {
    // A case that does not parse becomes an error row; the others still run.
    let mut scenes = Vec::with_capacity(jsons.len());
    for j in &jsons {
        let scene = serde_json::from_str::<Scene>(j)
            .map_err(|e| e.to_string())
            .and_then(|s| s.validate().map(|_| s).map_err(|e| e.to_string()));
        scenes.push(scene.map(|mut s| {
            s.solver.threads = 1;
            s
        }));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let total = scenes.len();
    let (rows, raised) = supervised(
        py,
        &stop,
        || {
            pool.install(|| {
                scenes
                    .par_iter()
                    .map(|scene| {
                        let row = match scene {
                            Ok(scene) => run_case(scene, &stop),
                            Err(e) => serde_json::json!({"error": e}).to_string(),
                        };
                        done.fetch_add(1, Ordering::Relaxed);
                        row
                    })
                    .collect::<Vec<String>>()
            })
        },
        |py| match &progress {
            Some(cb) => cb.call1(py, (done.load(Ordering::Relaxed), total)).map(|_| ()),
            None => Ok(()),
        },
    );
    if let Some(e) = raised {
        return Err(e);
    }
    Ok(rows)
}

/// One sweep case: its summary JSON, or `{"error": ...}`.
fn run_case(scene: &Scene, stop: &AtomicBool) -> String {
    struct Watch<'a>(&'a AtomicBool);
    impl Observer for Watch<'_> {
        fn observe(&mut self, _: &Model, _: &State, _: &EnergySample) -> Flow {
            if self.0.load(Ordering::Relaxed) {
                Flow::Stop
            } else {
                Flow::Continue
            }
        }
    }
    let out = Model::build(scene).and_then(|model| {
        let mut state = State::new(&model);
        let report = origami_fpm::run(&model, &mut state, &mut Watch(stop))?;
        Ok(summary::summary(&model, &state, &report))
    });
    match out {
        Ok(v) => v.to_string(),
        Err(e) => serde_json::json!({"error": e.to_string(), "field": field_of(&e)}).to_string(),
    }
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(default_scene, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_scene, m)?)?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_curvature, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
