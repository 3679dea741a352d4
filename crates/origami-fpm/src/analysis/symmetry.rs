//! How far a crease-angle field is from the pattern's symmetry.

use crate::model::Model;
use nalgebra::{Matrix3, Vector3};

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

/// Every element of the group the permutations `generators` (of `n` items) generate, the
/// identity first: their closure under composition (`out[g][i]` the image of item i).
pub fn closure(generators: &[Vec<u32>], n: usize) -> Vec<Vec<u32>> {
    let identity: Vec<u32> = (0..n as u32).collect();
    let mut elements = vec![identity];
    let mut k = 0;
    while k < elements.len() {
        for generator in generators {
            let composed: Vec<u32> = elements[k].iter().map(|&i| generator[i as usize]).collect();
            if !elements.contains(&composed) {
                elements.push(composed);
            }
        }
        k += 1;
    }
    elements
}

/// Every element of the model's symmetry group acting on particles ([`closure`] of its
/// particle symmetries), the identity first.
pub fn group(model: &Model) -> Vec<Vec<u32>> {
    closure(&model.particle_symmetries, model.particles())
}

/// The symmetric part of positions `x` (particles, m) under `group` ([`group`]):
/// x̄_p = (1/|G|)·Σ_g A_g⁻¹(x_g(p)), with A_g the isometry (rotation or reflection, and a
/// translation) that best maps every x_p onto x_g(p) (orthogonal Procrustes). A state that is
/// symmetric up to a rigid motion is returned as it is (to rounding); an asymmetric one is
/// moved to the nearest symmetric state in its frame.
pub fn symmetrize(group: &[Vec<u32>], x: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    // The fitted isometries of an asymmetric state are a group only approximately: the mean
    // is repeated until it stops moving (each pass shrinks the asymmetry by orders).
    let size = x.iter().map(|p| p.norm()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mut y = average(group, x);
    for _ in 0..PASSES {
        let next = average(group, &y);
        let moved = (next.iter().zip(&y)).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        y = next;
        if moved <= 1e-15 * size {
            break;
        }
    }
    y
}

/// Most repetitions of the group mean in [`symmetrize`].
const PASSES: usize = 20;

/// One group mean of [`symmetrize`].
fn average(group: &[Vec<u32>], x: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = x.len() as f64;
    let centroid = x.iter().sum::<Vector3<f64>>() / n;
    let mut out = vec![Vector3::zeros(); x.len()];
    for g in group {
        // A_g(y) = Q·(y − c) + c maps x_p to x_g(p) (a permutation keeps the centroid).
        let cov = (x.iter().enumerate()).fold(Matrix3::zeros(), |m, (p, xp)| {
            m + (x[g[p] as usize] - centroid) * (xp - centroid).transpose()
        });
        let svd = cov.svd(true, true);
        let q = match (svd.u, svd.v_t) {
            (Some(u), Some(v_t)) => u * v_t,
            _ => Matrix3::identity(),
        };
        for (p, o) in out.iter_mut().enumerate() {
            *o += q.transpose() * (x[g[p] as usize] - centroid) + centroid;
        }
    }
    out.iter().map(|o| o / group.len() as f64).collect()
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

    /// D3 has six elements; a symmetric state moved rigidly stays itself under the projection,
    /// and a perturbed one is brought back to a state whose crease angles keep D3 to rounding.
    #[test]
    fn symmetrize_keeps_symmetric_states_and_restores_symmetry() {
        let mut scene = Scene::default();
        scene.pattern.loops = Some(3);
        let model = crate::compile(&scene).unwrap();
        let g = group(&model);
        assert_eq!(g.len(), 6);
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.7);
        let x: Vec<Vector3<f64>> = (model.particle_initial.iter())
            .map(|p| r * p + Vector3::new(0.01, -0.02, 0.03))
            .collect();
        let same = symmetrize(&g, &x);
        let moved = (same.iter().zip(&x)).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        assert!(moved < 1e-15, "{moved}");
        let bumped: Vec<Vector3<f64>> = (x.iter().enumerate())
            .map(|(p, v)| v + Vector3::new(1e-4 * (p as f64).sin(), 0.0, 1e-4 * (p as f64).cos()))
            .collect();
        let theta = |y: &[Vector3<f64>]| {
            let mut s = crate::state::State::new(&model);
            s.position = y.to_vec();
            crate::analysis::crease_angles(&model, &s)
        };
        assert!(symmetry_deviation(&model, &theta(&bumped)) > 1e-3);
        let fixed = symmetrize(&g, &bumped);
        assert!(symmetry_deviation(&model, &theta(&fixed)) < 1e-12);
    }
}
