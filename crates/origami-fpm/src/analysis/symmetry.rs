//! How far a crease-angle field is from the pattern's symmetry.

use crate::model::Model;

/// max over symmetry generators s and creases c of |θ_c − θ_s(c)|, rad (0 for a pattern with
/// no symmetries).
pub fn symmetry_deviation(model: &Model, theta: &[f64]) -> f64 {
    model
        .crease_symmetries
        .iter()
        .flat_map(|perm| {
            perm.iter()
                .enumerate()
                .map(move |(c, &img)| (theta[c] - theta[img as usize]).abs())
        })
        .fold(0.0, f64::max)
}
