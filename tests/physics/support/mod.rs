//! Shared helpers of the physics tests: the scene builders (`scenes`), the independent penetration check
//! (`penetration`), the observers that watch a run (`observers`), and small measurements of a
//! state (momentum, Y-crease angles). No test lives here.

pub mod observers;
pub mod penetration;
pub mod scenes;

pub use scenes::{axis_ad_lock, resch, resch_paper, simple_fold};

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

/// A random crease (i, j, k, l) in the unit cube whose two panels have an area of at least 0.1
/// (twice the triangle's), m: a non-degenerate input for the dihedral's derivatives.
pub fn random_crease(rng: &mut impl rand::Rng) -> [Vector3<f64>; 4] {
    let area = |a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>| (b - a).cross(&(c - a)).norm();
    loop {
        let p: [Vector3<f64>; 4] = std::array::from_fn(|_| {
            Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            )
        });
        if area(p[0], p[1], p[2]) >= 0.1 && area(p[3], p[2], p[1]) >= 0.1 {
            return p;
        }
    }
}

/// The creases of kind Y (the tucks' opening creases), in crease order.
pub fn y_creases(model: &Model) -> impl Iterator<Item = usize> + '_ {
    (0..model.creases()).filter(|&c| model.crease_kind[c] == CreaseKind::Y)
}

/// Every crease permutation of the pattern's symmetry group, the identity first: the closure of
/// the model's generators under composition.
pub fn crease_symmetry_group(model: &Model) -> Vec<Vec<u32>> {
    origami_fpm::analysis::symmetry::closure(&model.crease_symmetries, model.creases())
}

/// The largest difference (degrees) between the Y-crease angles `a` and `b` (rad), taken for
/// the symmetric copy of `a` (image under the pattern's symmetry group) nearest to `b`: two
/// runs that end in mirror or rotated copies of one symmetry-breaking shape differ by 0.
pub fn y_difference_up_to_symmetry(model: &Model, a: &[f64], b: &[f64]) -> f64 {
    crease_symmetry_group(model)
        .iter()
        .map(|g| {
            y_creases(model)
                .map(|c| (a[g[c] as usize] - b[c]).abs().to_degrees())
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}
