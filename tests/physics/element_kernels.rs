//! The vectorised element kernels against the element formulas one element at a time: bar
//! forces EA/ℓ0·(ℓ − ℓ0) along the bar (app. A), crease forces −k·ℓ·(θ − θN)·∂θ/∂x (eqs. 3–5)
//! with θ and ∂θ/∂x of the scalar dihedral (app. B), on a perturbed pattern whose bar and
//! crease counts leave a partial block.

// Elements are indexed by number across several per-element arrays.
#![allow(clippy::needless_range_loop)]

use crate::support::resch;
use nalgebra::Vector3;
use origami_fpm::forces::{self, Forces, Tracked};
use origami_fpm::geometry::{dihedral, dihedral_and_gradient, unwrap_near};
use origami_fpm::State;
use rand::{Rng, SeedableRng};

#[test]
fn kernels_give_the_element_formulas_for_every_bar_and_crease() {
    let model = origami_fpm::compile(&resch(3)).unwrap();
    let (nb, nc) = (model.bars(), model.creases());
    assert!(nb % 8 != 0 && nc % 8 != 0, "{nb} bars, {nc} creases: no partial block");
    let state = State::new(&model);
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    // Moved by up to 0.3 mm (side 30 mm): every crease turns, by up to a few degrees.
    let x: Vec<Vector3<f64>> = state
        .position
        .iter()
        .map(|p| p + Vector3::from_fn(|_, _| rng.gen_range(-3e-4..3e-4)))
        .collect();
    let (mut theta, mut dir) = (state.crease_theta.clone(), state.crease_dir.clone());
    let mut out = Forces::new(&model);
    let tracked = Tracked {
        theta: &mut theta,
        dir: &mut dir,
    };
    forces::evaluate(&model, (&x, &model.crease_neutral), tracked, &mut out, false);

    let mut worst_bar: f64 = 0.0;
    for b in 0..nb {
        let [p, q] = model.bar_nodes[b].map(|p| p as usize);
        let d = x[q] - x[p];
        let rest = model.bar_rest_length[b];
        let f = d * (model.bar_ea[b] / rest * (d.norm() - rest) / d.norm());
        let got = [out.slot_force[2 * b].0, out.slot_force[2 * b + 1].0];
        for a in 0..3 {
            worst_bar = worst_bar.max((got[0][a] - f[a]).abs() / f.norm());
            assert_eq!(got[1][a], -got[0][a], "bar {b}: node 1 takes −f");
        }
    }
    let (mut worst_theta, mut worst_force): (f64, f64) = (0.0, 0.0);
    for c in 0..nc {
        let [i, j, k, l] = model.crease_nodes[c].map(|p| p as usize);
        let reference = unwrap_near(dihedral(&x[i], &x[j], &x[k], &x[l]), state.crease_theta[c]);
        worst_theta = worst_theta.max((theta[c] - reference).abs());
        let (_, grad) = dihedral_and_gradient(&x[i], &x[j], &x[k], &x[l]);
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        // The moment and energy at the kernel's θ (checked against the reference above).
        let dev = theta[c] - model.crease_neutral[c];
        let moment = kl * dev;
        let energy = 0.5 * kl * dev * dev;
        assert!(
            (out.crease_energy[c] - energy).abs() <= 1e-15 * energy,
            "crease {c} energy"
        );
        let scale = grad.iter().map(|g| g.norm()).fold(0.0, f64::max) * moment.abs();
        for (s, g) in grad.iter().enumerate() {
            let got = out.slot_force[2 * nb + 4 * c + s].0;
            for a in 0..3 {
                worst_force = worst_force.max((got[a] + moment * g[a]).abs() / scale);
            }
        }
    }
    println!("bars: force within {worst_bar:.1e} (relative); creases: θ within {worst_theta:.1e} rad, force within {worst_force:.1e} (relative)");
    assert!(worst_bar < 1e-14, "bars {worst_bar:e}");
    assert!(worst_theta < 1e-13, "θ {worst_theta:e} rad");
    assert!(worst_force < 1e-15, "creases {worst_force:e}");
}
