//! The one mapping of core errors to the exceptions of `origami_fpm.errors` (and `OSError`).

use origami_fpm::scene::PatternKind;
use origami_fpm::{Error, Instability, Scene};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::import_exception!(origami_fpm.errors, DesignError);
pyo3::import_exception!(origami_fpm.errors, OrigamiError);
pyo3::import_exception!(origami_fpm.errors, SceneError);
pyo3::import_exception!(origami_fpm.errors, UnstableError);

/// The Python exception of a core error:
/// - a scene or pattern error is a `SceneError` whose `field` is [`Error::field`];
/// - a design error (a `target.*` or `design.*` key, or a design that cannot be carried out)
///   is a `DesignError` whose `field` is the key, where there is one;
/// - an instability is an `UnstableError` (see [`unstable`]);
/// - a file error is an `OSError` (its errno subclass, e.g. `FileNotFoundError`, with the path);
/// - anything else is an `OrigamiError`.
pub fn to_py(py: Python<'_>, e: Error) -> PyErr {
    match &e {
        Error::InvalidDesign { .. } | Error::Design(_) => design_error(py, e.to_string(), e.field()),
        // A target file's syntax error names its `target.*` key: a design input.
        Error::SceneSyntax { field: Some(f), .. } if f.starts_with("target.") => {
            design_error(py, e.to_string(), e.field())
        }
        Error::InvalidField { .. } | Error::SceneSyntax { .. } | Error::InvalidPattern(_) => {
            scene_error(py, e.to_string(), e.field())
        }
        Error::Unstable(i) => unstable(py, i).map_or_else(|err| err, PyErr::from_value),
        Error::Io { path, source } => match source.raw_os_error() {
            Some(errno) => {
                // Python's own text for the errno, as `open()` would raise it.
                let strerror = py
                    .import("os")
                    .and_then(|os| os.call_method1("strerror", (errno,)))
                    .and_then(|s| s.extract::<String>())
                    .unwrap_or_else(|_| source.kind().to_string());
                PyOSError::new_err((errno, strerror, path.to_string_lossy().into_owned()))
            }
            None => PyOSError::new_err(e.to_string()),
        },
        Error::Interrupted(_) => pyo3::exceptions::PyKeyboardInterrupt::new_err(e.to_string()),
        Error::ThreadPool(_) | Error::Stiffness(_) => OrigamiError::new_err(e.to_string()),
    }
}

/// The Python exception of a core error met while building or running `scene`: as [`to_py`],
/// but a pattern error of a FOLD scene names `pattern.path` (the file is what is wrong).
pub fn to_py_in(py: Python<'_>, e: Error, scene: &Scene) -> PyErr {
    match &e {
        Error::InvalidPattern(_) => scene_error(py, e.to_string(), field_in(&e, scene)),
        _ => to_py(py, e),
    }
}

/// The dotted field an error of `scene` names: [`Error::field`], or `pattern.path` for a
/// pattern error of a FOLD scene.
pub fn field_in<'a>(e: &'a Error, scene: &Scene) -> Option<&'a str> {
    match e {
        Error::InvalidPattern(_) if scene.pattern.kind == PatternKind::Fold => Some("pattern.path"),
        _ => e.field(),
    }
}

/// A `SceneError` with its message and the dotted field it names.
pub fn scene_error(py: Python<'_>, message: String, field: Option<&str>) -> PyErr {
    with_field(py, py.get_type::<SceneError>().into_any(), message, field)
}

/// A `DesignError` with its message and the dotted key it names (`design.bounds_deg`,
/// `target.radius`), if any.
pub fn design_error(py: Python<'_>, message: String, field: Option<&str>) -> PyErr {
    with_field(py, py.get_type::<DesignError>().into_any(), message, field)
}

/// An exception of class `class(message, field=field)`.
fn with_field(py: Python<'_>, class: Bound<'_, PyAny>, message: String, field: Option<&str>) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let kwargs = PyDict::new(py);
        kwargs.set_item("field", field)?;
        let err = class.call((message.clone(),), Some(&kwargs))?;
        Ok(PyErr::from_value(err))
    };
    make().unwrap_or_else(|e| e)
}

/// The `UnstableError` of an instability: its message is the core's ([`Error::Unstable`]'s
/// display, with the remedy), `step`, `time`, `element` and `suggested_dt` its data.
pub fn unstable<'py>(py: Python<'py>, i: &Instability) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(py);
    kwargs.set_item("step", i.step)?;
    kwargs.set_item("time", i.time)?;
    kwargs.set_item("element", &i.element)?;
    kwargs.set_item("suggested_dt", i.suggested_dt)?;
    let message = Error::Unstable(i.clone()).to_string();
    py.get_type::<UnstableError>().call((message,), Some(&kwargs))
}
