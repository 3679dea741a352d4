//! Scenes as Python dicts: the default scene, validation (a bad value names its dotted field),
//! scene files, and `check`.

use crate::errors::{scene_error, to_py};
use origami_fpm::io::summary;
use origami_fpm::Scene;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyMapping, PyString, PyTuple};
use serde::Serialize;
use std::path::PathBuf;

/// A typed record as a Python dict, with the JSON file's values: structs become dicts, arrays
/// lists, `None` and non-finite numbers `None` (through `serde_json::Value`, as the CLI's files).
pub fn to_dict<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyDict>> {
    let value = serde_json::to_value(value).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(pythonize::pythonize(py, &value)?.cast_into::<PyDict>()?)
}

/// The scene of nested tables `obj`, validated by the core's rules; a bad value raises a
/// `SceneError` naming its dotted field.
pub fn scene_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Scene> {
    let py = obj.py();
    let mut de = pythonize::Depythonizer::from_object(obj);
    let scene: Scene = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        scene_error(py, format!("scene field `{field}`: {}", e.inner()), Some(&field))
    })?;
    strict_booleans(obj, &to_dict(py, &scene)?.into_any(), String::new())?;
    scene.validate().map_err(|e| to_py(py, e))?;
    Ok(scene)
}

/// Refuses what Python's truthiness would otherwise let through: a non-boolean where the
/// scene has a boolean (`"no"` would read as true), a boolean where it has a number. Walks
/// the given tables `given` beside their parsed form `parsed`.
fn strict_booleans(given: &Bound<'_, PyAny>, parsed: &Bound<'_, PyAny>, path: String) -> PyResult<()> {
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    if let (Ok(given), Ok(parsed)) = (given.cast::<PyMapping>(), parsed.cast::<PyDict>()) {
        for item in given.items()?.iter() {
            let (key, value) = item.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?;
            let Ok(key) = key.cast::<PyString>() else { continue };
            if let Some(parsed) = parsed.get_item(key)? {
                strict_booleans(&value, &parsed, join(&key.to_cow()?))?;
            }
        }
        return Ok(());
    }
    let is_seq = |v: &Bound<'_, PyAny>| v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>();
    if is_seq(given) && is_seq(parsed) {
        for (k, (value, parsed)) in given.try_iter()?.zip(parsed.try_iter()?).enumerate() {
            strict_booleans(&value?, &parsed?, format!("{path}[{k}]"))?;
        }
        return Ok(());
    }
    let (want_bool, is_bool) = (parsed.is_instance_of::<PyBool>(), given.is_instance_of::<PyBool>());
    let want_number = !want_bool && parsed.extract::<f64>().is_ok();
    let expected = match (want_bool, want_number, is_bool) {
        (true, _, false) => "true or false",
        (_, true, true) => "a number",
        _ => return Ok(()),
    };
    let message = format!(
        "scene field `{path}`: invalid type: {}, expected {expected}",
        given.repr()?
    );
    Err(scene_error(given.py(), message, Some(&path)))
}

/// The default scene: every table and key a scene has.
#[pyfunction]
pub fn default_scene(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    to_dict(py, &Scene::default())
}

/// Validates a scene given as nested tables and returns it normalised (every key present).
#[pyfunction]
pub fn normalize_scene<'py>(scene: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    to_dict(scene.py(), &scene_from_py(scene)?)
}

/// Reads and validates a scene TOML file; returns it normalised.
#[pyfunction]
pub fn load_scene(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let scene = Scene::load(&path).map_err(|e| to_py(py, e))?;
    to_dict(py, &scene)
}

/// Model sizes, time step and critical steps of a scene (`origami-fpm check --json`).
#[pyfunction]
pub fn check<'py>(scene: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let py = scene.py();
    let model = origami_fpm::compile(&scene_from_py(scene)?).map_err(|e| to_py(py, e))?;
    to_dict(py, &summary::check(&model))
}
