//! Shared helpers of the physics tests: the scene builders, the independent penetration check
//! (`penetration`), the observers that watch a run (`observers`), and small measurements of a
//! state (momentum, Y-crease angles). No test lives here.

pub mod observers;
pub mod penetration;

use nalgebra::Vector3;
use origami_fpm::model::ContactMode;
use origami_fpm::pattern::CreaseKind;
use origami_fpm::scene::{PatternKind, PatternSpec, Scene};
use origami_fpm::{Model, State};

/// Mass scaling of the paper's regime: makes Δt = 1e-3 s stable for the Ice-paper Resch
/// pattern (about 0.6 of the critical step), see `examples/resch-3-paper.toml`.
pub const PAPER_MASS_SCALING: f64 = 4.0e4;

/// The n-loop Resch pattern with the paper's Ice paper, physical masses, Δt = 5 µs, contact
/// off: the tests built on it check the model without contact (its symmetry, energy, curvature,
/// the paper's figures) in a fraction of the time; the `contact_*` tests turn it on.
pub fn resch(loops: u32) -> Scene {
    let mut s = Scene {
        pattern: PatternSpec {
            kind: PatternKind::Resch,
            loops: Some(loops),
            ..PatternSpec::default()
        },
        ..Scene::default()
    };
    s.solver.threads = 1;
    s.solver.dt = 5e-6.into();
    s.contact.mode = ContactMode::Off;
    s
}

/// The same in the paper's regime: Δt = 1e-3 s with masses scaled to make it stable.
pub fn resch_paper(loops: u32) -> Scene {
    let mut s = resch(loops);
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = PAPER_MASS_SCALING.into();
    s.solver.sample_interval = 0.01;
    s
}

/// The simple fold of side 30 mm opened to `initial_deg`.
pub fn simple_fold(initial_deg: f64, neutral_deg: f64) -> Scene {
    let mut s = Scene {
        pattern: PatternSpec {
            kind: PatternKind::SimpleFold,
            loops: None,
            side: 0.03,
            initial_dihedral_deg: Some(initial_deg),
            opening_deg: None,
            path: None,
            start: None,
        },
        ..Scene::default()
    };
    s.creases.neutral_angle_deg = neutral_deg;
    s.solver.threads = 1;
    s.solver.dt = 5e-6.into();
    s
}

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
