//! How far a crease-angle field is from the pattern's symmetry.

use crate::model::Model;

/// max over symmetry generators s and creases c of |θ_c − θ_s(c)|, rad (0 for a pattern with
/// no symmetries).
pub fn symmetry_deviation(model: &Model, theta: &[f64]) -> f64 {
    symmetry_deviations(model, theta).into_iter().fold(0.0, f64::max)
}

/// Per symmetry generator s (`Model::crease_symmetries`; for D3 the 120° rotation, then the
/// mirror), max over creases c of |θ_c − θ_s(c)|, rad: which part of the symmetry a field
/// keeps (a chiral state keeps the rotation and breaks the mirror).
pub fn symmetry_deviations(model: &Model, theta: &[f64]) -> Vec<f64> {
    model
        .crease_symmetries
        .iter()
        .map(|perm| {
            perm.iter()
                .enumerate()
                .map(|(c, &img)| (theta[c] - theta[img as usize]).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    /// A field constant on the rotation's orbits, with different values on an orbit and its
    /// mirror image, keeps the rotation exactly and breaks the mirror by the difference.
    #[test]
    fn a_chiral_field_keeps_the_rotation_and_breaks_the_mirror() {
        let mut scene = Scene::default();
        scene.pattern.loops = Some(2);
        let model = crate::compile(&scene).unwrap();
        let [rotation, mirror] = [&model.crease_symmetries[0], &model.crease_symmetries[1]];
        // θ_c: the smallest crease id on c's rotation orbit, in mrad.
        let n = model.creases();
        let orbit_min = |c: usize| {
            let (mut least, mut k) = (c, rotation[c] as usize);
            while k != c {
                least = least.min(k);
                k = rotation[k] as usize;
            }
            least
        };
        let theta: Vec<f64> = (0..n).map(|c| 1e-3 * orbit_min(c) as f64).collect();
        let expected = (0..n)
            .map(|c| (theta[c] - theta[mirror[c] as usize]).abs())
            .fold(0.0, f64::max);
        assert!(expected > 0.0, "some orbit is not its own mirror image");
        assert_eq!(symmetry_deviations(&model, &theta), vec![0.0, expected]);
        assert_eq!(symmetry_deviation(&model, &theta), expected);
    }
}
