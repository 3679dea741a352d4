//! Shared helpers of the physics tests: the scene builders (`scenes`), the independent penetration check
//! (`penetration`), the observers that watch a run (`observers`), and small measurements of a
//! state (momentum, Y-crease angles). No test lives here.

pub mod observers;
pub mod penetration;
pub mod scenes;

pub use scenes::{resch, resch_paper, simple_fold};

use nalgebra::Vector3;
use origami_fpm::pattern::CreaseKind;
use origami_fpm::{Model, State};

/// Σ m·(x_n − x_{n−1})/Δt: the half-step momentum, which the scheme conserves exactly when
/// all forces come in pairs.
pub fn momentum(model: &Model, state: &State) -> Vector3<f64> {
    (state.position.iter().zip(&state.prev_position))
        .zip(&model.particle_mass)
        .map(|((x, y), m)| (x - y) * (*m / model.opt.dt))
        .sum()
}

/// The creases of kind Y (the tucks' opening creases), in crease order.
pub fn y_creases(model: &Model) -> impl Iterator<Item = usize> + '_ {
    (0..model.creases()).filter(|&c| model.crease_kind[c] == CreaseKind::Y)
}
