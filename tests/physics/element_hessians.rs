//! The implicit solver's element Hessians against central finite differences of the element
//! gradients: the dihedral's (app. B) on random creases and next to θ = 0, π and 2π, the
//! bar's in tension and compression.

use nalgebra::Vector3;
use origami_fpm::forces::hessian::{bar_stiffness, dihedral_hessian};
use origami_fpm::geometry::dihedral_and_gradient;
use rand::SeedableRng;

/// Largest |analytic − central difference| of ∂²θ/∂x² over the 144 entries, relative to the
/// largest analytic entry.
fn dihedral_hessian_error(p: [Vector3<f64>; 4]) -> f64 {
    let (grad, h) = dihedral_hessian(&p[0], &p[1], &p[2], &p[3]);
    let (_, g) = dihedral_and_gradient(&p[0], &p[1], &p[2], &p[3]);
    for q in 0..4 {
        assert!(
            (grad[q] - g[q]).norm() <= 1e-14 * g[q].norm().max(1.0),
            "gradient of particle {q}"
        );
    }
    let step = 1e-6;
    let scale = h.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let mut worst: f64 = 0.0;
    for q in 0..4 {
        for d in 0..3 {
            let (mut plus, mut minus) = (p, p);
            plus[q][d] += step;
            minus[q][d] -= step;
            let (_, gp) = dihedral_and_gradient(&plus[0], &plus[1], &plus[2], &plus[3]);
            let (_, gm) = dihedral_and_gradient(&minus[0], &minus[1], &minus[2], &minus[3]);
            for r in 0..4 {
                for e in 0..3 {
                    let fd = (gp[r][e] - gm[r][e]) / (2.0 * step);
                    worst = worst.max((fd - h[(3 * r + e, 3 * q + d)]).abs() / scale);
                }
            }
        }
    }
    worst
}

#[test]
fn dihedral_hessian_matches_central_differences_on_random_creases() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for checked in 0..500 {
        let err = dihedral_hessian_error(crate::support::random_crease(&mut rng));
        assert!(err < 1e-6, "crease {checked}: relative error {err:e}");
    }
}

#[test]
fn dihedral_hessian_matches_central_differences_next_to_flat_and_closed() {
    // Hinge j–k on the x axis; the wing tip l turned by θ about it from i's half-plane.
    let (j, k) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
    let i = Vector3::new(0.3, 0.8, 0.05);
    for theta in [
        1e-3,
        0.02,
        std::f64::consts::PI - 1e-3,
        std::f64::consts::PI,
        2.0 * std::f64::consts::PI - 1e-3,
    ] {
        let l = Vector3::new(0.6, 0.9 * theta.cos(), 0.9 * theta.sin());
        let err = dihedral_hessian_error([i, j, k, l]);
        assert!(err < 1e-6, "θ = {theta}: relative error {err:e}");
    }
}

#[test]
fn bar_hessian_matches_central_differences_in_tension_and_compression() {
    let (ea, rest) = (3.0e4, 0.02);
    let xp = Vector3::new(0.001, -0.002, 0.0005);
    // Bar force on q: −(EA/ℓ0)·(ℓ − ℓ0)·d/ℓ, its gradient ∂U/∂x_q = (EA/ℓ0)·(ℓ − ℓ0)·d/ℓ.
    let grad_q = |xq: Vector3<f64>| {
        let d = xq - xp;
        d * (ea / rest * (d.norm() - rest) / d.norm())
    };
    for stretch in [0.7, 0.999, 1.0, 1.3] {
        let xq = xp + Vector3::new(0.6, 0.7, -0.39).normalize() * (rest * stretch);
        let k = bar_stiffness(&xp, &xq, ea, rest, false);
        let step = 1e-9;
        let scale = k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for d in 0..3 {
            let (mut plus, mut minus) = (xq, xq);
            plus[d] += step;
            minus[d] -= step;
            let fd = (grad_q(plus) - grad_q(minus)) / (2.0 * step);
            for e in 0..3 {
                let err = (fd[e] - k[(e, d)]).abs() / scale;
                assert!(err < 1e-6, "stretch {stretch}: entry ({e}, {d}) relative error {err:e}");
            }
        }
        // The definite form drops only the negative transverse term of compression.
        let definite = bar_stiffness(&xp, &xq, ea, rest, true);
        let eig = definite.symmetric_eigenvalues();
        assert!(eig.iter().all(|&v| v >= -1e-9 * scale), "stretch {stretch}: {eig}");
        if stretch >= 1.0 {
            assert_eq!(definite, k);
        }
    }
}
