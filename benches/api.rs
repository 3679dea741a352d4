//! The core's API as the benchmarks use it, for the core of this tree and for one whose model is
//! built by `Model::build` (`cfg(model_build)`, set by `build.rs`): an A/B run builds these
//! benches against a baseline commit too. Each bench uses part of it.
#![allow(unused_imports)]

#[cfg(not(model_build))]
pub use origami_fpm::{compile, integrator::Workspace, model::ContactMode, scene::BarMode};
#[cfg(model_build)]
pub use origami_fpm::{contact::ContactMode, forces::Workspace, io::scene::BarMode};

/// The model of a scene (`origami_fpm::compile` in this tree).
#[cfg(model_build)]
pub fn compile(scene: &origami_fpm::Scene) -> origami_fpm::Result<origami_fpm::Model> {
    origami_fpm::Model::build(scene)
}
