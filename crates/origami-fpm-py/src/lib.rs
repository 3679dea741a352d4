//! `origami_fpm._core`: the thin binding layer between Python and the Rust core. Scenes cross
//! the boundary as Python dicts (validated here by the core's own rules), summaries come back
//! as dicts and frames as NumPy arrays that own the Rust buffers (no copies). Runs release the
//! GIL; the calling thread waits for them while it polls for signals (Ctrl-C) and calls the
//! progress callback, so a KeyboardInterrupt arrives within 20 ms plus the time to the next
//! sample.
//!
//! - [`errors`]: core errors as the exceptions of `origami_fpm.errors`;
//! - [`scene`]: the default scene, validation, scene files, `check` and its text;
//! - [`run`]: one run, through the core's run path;
//! - [`sweep`]: many runs in parallel;
//! - [`design`]: the inverse design of a crease program, and what a pattern reaches;
//! - [`curvature`]: curvatures of a triangle mesh;
//! - [`pattern`]: a Resch crease pattern written as SVG and FOLD.
//!
//! Everything user-facing (the `Scene` class, `run`, `sweep`, plots) is Python in `python/`;
//! `python/origami_fpm/_core.pyi` types this module.

mod curvature;
mod design;
mod errors;
mod pattern;
mod run;
mod scene;
mod sweep;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scene::default_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene::normalize_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene::load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene::check, m)?)?;
    m.add_function(wrap_pyfunction!(scene::check_text, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(design::design, m)?)?;
    m.add_function(wrap_pyfunction!(design::reach, m)?)?;
    m.add_function(wrap_pyfunction!(design::flat_pattern, m)?)?;
    m.add_function(wrap_pyfunction!(curvature::mesh_curvature, m)?)?;
    m.add_function(wrap_pyfunction!(pattern::resch_pattern, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
