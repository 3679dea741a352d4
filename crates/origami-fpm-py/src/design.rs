//! `design` and `reach`: the inverse design of a crease program ([`origami_fpm::design`]) and
//! the map of what a pattern reaches, with the GIL released; the design's report, scene and
//! verification run come back as dicts and NumPy arrays.

use crate::errors::{design_error, to_py, to_py_in};
use crate::run::{output, supervised};
use crate::scene::{scene_from_py, to_dict};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2};
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::design::file::Settings;
use origami_fpm::design::objective::Objective;
use origami_fpm::design::optimize::Evaluation;
use origami_fpm::design::target::{Target, TargetSpec};
use origami_fpm::design::{design as run_design, reach as reach_map, Hooks};
use origami_fpm::{Error, Request, Scene};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The name a mesh target given as arrays goes by in messages and the report.
const ARRAY_MESH: &str = "given as arrays";

/// What the design's thread tells the polling one, in order.
#[derive(Clone, Copy, Debug)]
enum Event {
    /// Forward solve `n` (from 1) ended with this relative RMS.
    Solve(u32, f64),
    /// The verifying unfolding has reached this simulated time, s.
    Verify(f64),
}

/// Designs the crease program of `scene` whose rest shape fits `target` (see
/// `origami_fpm.design`): `settings` holds the `[design]` table's keys, `progress(stage, done,
/// total)` receives `("solve", n, rms_relative)` after every forward solve and `("verify", t,
/// t_end)` during the verifying unfolding (every 20 ms), whose frames are kept every
/// `frame_interval` simulated seconds.
#[pyfunction]
#[pyo3(signature = (scene, target, settings, progress=None, frame_interval=None))]
pub fn design<'py>(
    scene: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    settings: &Bound<'py, PyAny>,
    progress: Option<Py<PyAny>>,
    frame_interval: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = scene.py();
    let scene = scene_from_py(scene)?;
    let settings = settings_from_py(settings)?;
    settings.validate().map_err(|e| to_py(py, e))?;
    let target = target_from_py(target)?;
    let every = frame_interval.unwrap_or((scene.solver.t_end / 200.0).max(scene.solver.sample_interval));
    if !(every.is_finite() && every > 0.0) {
        let message = format!("frame_interval = {every}: must be a number > 0 (s)");
        return Err(design_error(py, message, Some("frame_interval")));
    }
    let stop = AtomicBool::new(false);
    let events: Mutex<Vec<Event>> = Mutex::new(Vec::new());
    let push = |e: Event| {
        let mut q = events.lock().unwrap_or_else(|p| p.into_inner());
        // Only the latest time of a run of verification samples is worth telling.
        match (q.last_mut(), e) {
            (Some(Event::Verify(t)), Event::Verify(now)) => *t = now,
            _ => q.push(e),
        }
    };
    let t_end = scene.solver.t_end;
    let kept = target.clone();
    let tell = |py: Python<'_>| -> PyResult<()> {
        let drained = std::mem::take(&mut *events.lock().unwrap_or_else(|p| p.into_inner()));
        let Some(cb) = &progress else { return Ok(()) };
        for e in drained {
            match e {
                Event::Solve(n, rms) => cb.call1(py, ("solve", f64::from(n), rms))?,
                Event::Verify(t) => cb.call1(py, ("verify", t, t_end))?,
            };
        }
        Ok(())
    };
    let (outcome, raised) = supervised(
        py,
        &stop,
        || {
            let mut solves = 0u32;
            let mut on_evaluation = |e: &Evaluation| {
                solves += 1;
                push(Event::Solve(solves, e.rms_relative));
                !stop.load(Ordering::Relaxed)
            };
            let mut sample = |s: &EnergySample| push(Event::Verify(s.time));
            let hooks = Hooks {
                on_evaluation: Some(&mut on_evaluation),
                verification: Request {
                    frames: Some(every),
                    progress: Some(&mut sample),
                    interrupt: Some(&stop),
                    ..Request::default()
                },
            };
            run_design(&scene, target, &settings, hooks)
        },
        tell,
    );
    if let Some(e) = raised {
        return Err(e);
    }
    let designed = outcome.map_err(|e| to_py_in(py, e, &scene))?;
    tell(py)?;
    let model = origami_fpm::compile(&designed.scene).map_err(|e| to_py(py, e))?;
    // The achieved shape: the verifying unfolding's end, else the continuation's rest.
    let end = designed.verification.as_ref().map_or(&designed.rest, |v| &v.state);
    let mut objective = Objective::new(&model, kept.clone());
    let fit = objective.fit(&end.position, true);
    let a = &fit.alignment;
    let placed: Vec<_> = fit.points.iter().map(|p| a.rotation * p + a.translation).collect();
    let feet: Vec<_> = placed.iter().map(|q| kept.closest_point(q)).collect();
    let rows = |v: &[nalgebra::Vector3<f64>]| v.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<f64>>();
    let n = placed.len();
    let d = PyDict::new(py);
    d.set_item("report", to_dict(py, &designed.report)?)?;
    d.set_item("scene", to_dict(py, &designed.scene)?)?;
    d.set_item("scene_toml", scene_toml(&designed).map_err(|e| to_py(py, e))?)?;
    d.set_item("achieved_points", rows(&placed).into_pyarray(py).reshape([n, 3])?)?;
    d.set_item("target_points", rows(&feet).into_pyarray(py).reshape([n, 3])?)?;
    d.set_item("residuals", a.residuals.clone().into_pyarray(py))?;
    let tucks: Vec<i64> = objective.mesh.vertex_tuck.iter().map(|&t| i64::from(t)).collect();
    d.set_item("vertex_tuck", tucks.into_pyarray(py))?;
    let faces: Vec<i64> = objective.mesh.faces.iter().flatten().map(|&v| i64::from(v)).collect();
    d.set_item(
        "top_faces",
        faces.into_pyarray(py).reshape([objective.mesh.faces.len(), 3])?,
    )?;
    let result = match designed.verification {
        Some(sim) => Some(output(py, &model, sim)?),
        None => None,
    };
    d.set_item("result", result)?;
    Ok(d)
}

/// The designed scene as TOML: the core's text, its first line naming this front end.
fn scene_toml(designed: &origami_fpm::design::Design) -> origami_fpm::Result<String> {
    let text = designed.scene_toml("")?;
    let body = text.split_once('\n').map_or("", |(_, rest)| rest);
    Ok(format!(
        "# Crease program designed by `origami_fpm.design` (Python).\n{body}"
    ))
}

/// The `[design]` settings of the given keys (the others take their defaults); a bad key or
/// value raises a `DesignError` naming `design.<key>`.
fn settings_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Settings> {
    let py = obj.py();
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let key = e.path().to_string();
        let field = format!("design.{key}");
        let shown = obj
            .get_item(&key)
            .and_then(|v| v.repr())
            .map_or_else(|_| "?".to_string(), |r| r.to_string());
        let reason = origami_fpm::error::in_user_terms(&e.inner().to_string());
        design_error(
            py,
            Error::invalid_design(&field, shown, reason).to_string(),
            Some(&field),
        )
    })
}

/// The target of a `[target]`-like dict: a kind and its parameters as a design file gives
/// them (files relative to the working directory), or a mesh given as `vertices` (n × 3, m)
/// and `faces` (m × 3, vertex indices from 0).
fn target_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Target> {
    let py = obj.py();
    let map = obj
        .cast::<PyMapping>()
        .map_err(|_| design_error(py, "target: must be a dict with a `kind` key".into(), Some("target")))?;
    if map.contains("vertices")? || map.contains("faces")? {
        return mesh_from_arrays(map);
    }
    let spec: TargetSpec = spec_from_py(obj).map_err(|raw| {
        let key = culprit(map, &raw);
        let field = format!("target.{key}");
        let message = format!("design field `{field}`: {}", origami_fpm::error::in_user_terms(&raw));
        design_error(py, message, Some(&field))
    })?;
    spec.load(Path::new("")).map_err(|e| to_py(py, e))
}

/// The target spec of the given table, or the deserializer's message.
fn spec_from_py(obj: &Bound<'_, PyAny>) -> Result<TargetSpec, String> {
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde::Deserialize::deserialize(&mut de).map_err(|e: pythonize::PythonizeError| e.to_string())
}

/// The key of `table` that the deserializer's message `raw` is about. A tagged enum's
/// deserializer gives no path, so a missing or unknown key is read from the message, and a
/// value of the wrong type is found by deserializing the kind with one key at a time.
fn culprit(table: &Bound<'_, PyMapping>, raw: &str) -> String {
    let named = raw.split('`').nth(1).unwrap_or("kind");
    if raw.contains("variant") || raw.contains("field `kind`") {
        return "kind".into();
    }
    if raw.starts_with("missing field") || raw.starts_with("unknown field") {
        return named.into();
    }
    let py = table.py();
    let keys: Vec<String> = table
        .keys()
        .map(|k| k.iter().filter_map(|k| k.extract().ok()).collect())
        .unwrap_or_default();
    for key in keys.iter().filter(|k| *k != "kind") {
        let one = PyDict::new(py);
        let picked = (|| -> PyResult<()> {
            one.set_item("kind", table.get_item("kind")?)?;
            one.set_item(key, table.get_item(key)?)?;
            Ok(())
        })();
        if picked.is_ok() {
            if let Err(m) = spec_from_py(one.as_any()) {
                if !m.starts_with("missing field") {
                    return key.clone();
                }
            }
        }
    }
    "kind".into()
}

/// A mesh target from `vertices` and `faces` arrays (and `name`, what the report calls it); a
/// bad array raises a `DesignError` naming `target.vertices` or `target.faces`.
fn mesh_from_arrays(map: &Bound<'_, PyMapping>) -> PyResult<Target> {
    let py = map.py();
    let bad = |field: &str, reason: String| {
        let f = format!("target.{field}");
        design_error(py, format!("design field `{f}`: {reason}"), Some(&f))
    };
    for key in map.keys()?.iter() {
        let key: String = key.extract()?;
        if !matches!(key.as_str(), "kind" | "vertices" | "faces" | "name") {
            return Err(bad(
                &key,
                "unknown key: a mesh given as arrays takes `vertices`, `faces` and `name`".into(),
            ));
        }
    }
    let name: String = match map.get_item("name") {
        Ok(n) => n.extract().map_err(|_| bad("name", "must be a string".into()))?,
        Err(_) => ARRAY_MESH.to_string(),
    };
    let kind: Option<String> = map.get_item("kind").ok().and_then(|k| k.extract().ok());
    if kind.as_deref() != Some("mesh") {
        return Err(bad(
            "kind",
            "`vertices` and `faces` make a target of kind \"mesh\"".into(),
        ));
    }
    let (Ok(v), Ok(f)) = (map.get_item("vertices"), map.get_item("faces")) else {
        return Err(bad(
            "faces",
            "a mesh given as arrays needs both `vertices` and `faces`".into(),
        ));
    };
    let v: PyReadonlyArray2<'_, f64> = v
        .extract()
        .map_err(|_| bad("vertices", "must be a (n, 3) array of float64 coordinates, m".into()))?;
    let f: PyReadonlyArray2<'_, i64> = f
        .extract()
        .map_err(|_| bad("faces", "must be a (m, 3) array of int64 vertex indices".into()))?;
    let (v, f) = (v.as_array(), f.as_array());
    if v.ncols() != 3 || v.nrows() < 3 {
        return Err(bad("vertices", format!("shape {:?}: must be (n ≥ 3, 3)", v.shape())));
    }
    if let Some(k) = v.rows().into_iter().position(|r| !r.iter().all(|c| c.is_finite())) {
        return Err(bad("vertices", format!("row {k} is not finite")));
    }
    if f.ncols() != 3 || f.nrows() == 0 {
        return Err(bad("faces", format!("shape {:?}: must be (m ≥ 1, 3)", f.shape())));
    }
    let nv = v.nrows();
    let mut faces = Vec::with_capacity(f.nrows());
    for (k, r) in f.rows().into_iter().enumerate() {
        if r.iter().any(|&i| i < 0 || i as usize >= nv) {
            return Err(bad(
                "faces",
                format!("row {k} = {:?} names a vertex outside 0..{nv}", r.to_vec()),
            ));
        }
        faces.push([r[0] as u32, r[1] as u32, r[2] as u32]);
    }
    let vertices = v
        .rows()
        .into_iter()
        .map(|r| nalgebra::Vector3::new(r[0], r[1], r[2]))
        .collect();
    Target::mesh(vertices, faces, &name).map_err(|e| match e {
        // The core names the file key; here the faces are what is wrong.
        Error::SceneSyntax { message, .. } => bad("faces", message),
        e => to_py(py, e),
    })
}

/// The map of what `scene`'s pattern reaches over `angles_deg` (see `origami_fpm.reach`): one
/// dict per uniform and ring-graded program.
#[pyfunction]
pub fn reach<'py>(scene: &Bound<'py, PyAny>, angles_deg: Vec<f64>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let py = scene.py();
    let scene: Scene = scene_from_py(scene)?;
    if let Some(a) = angles_deg.iter().find(|a| !(a.is_finite() && **a > 0.0 && **a < 180.0)) {
        let message = format!("reach: `angles_deg` = {a}: every angle must lie in (0, 180) degrees");
        return Err(design_error(py, message, Some("angles_deg")));
    }
    if angles_deg.is_empty() {
        let message = "reach: `angles_deg` = []: give at least one angle, degrees".to_string();
        return Err(design_error(py, message, Some("angles_deg")));
    }
    let stop = AtomicBool::new(false);
    let (points, raised) = supervised(py, &stop, || reach_map::map(&scene, &angles_deg), |_| Ok(()));
    if let Some(e) = raised {
        return Err(e);
    }
    let points = points.map_err(|e| to_py_in(py, e, &scene))?;
    points.iter().map(|p| to_dict(py, p)).collect()
}

/// (particles × 3) the flat crease pattern of `scene`, m: the extent a height field given as
/// a function is sampled over.
#[pyfunction]
pub fn flat_pattern<'py>(scene: &Bound<'py, PyAny>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let py = scene.py();
    let mut scene: Scene = scene_from_py(scene)?;
    // Only the pattern is needed: no contact topology to build.
    scene.contact.mode = origami_fpm::scene::ContactMode::Off;
    let model = origami_fpm::compile(&scene).map_err(|e| to_py_in(py, e, &scene))?;
    let flat: Vec<f64> = model.particle_flat.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    flat.into_pyarray(py).reshape([model.particles(), 3])
}
