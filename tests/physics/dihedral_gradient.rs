//! The B.2 gradient of the dihedral angle against central finite differences.

use nalgebra::Vector3;
use origami_fpm::geometry::{dihedral, dihedral_and_gradient};
use rand::SeedableRng;

#[test]
fn gradient_matches_central_differences() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut checked = 0;
    while checked < 2000 {
        // Non-degenerate panels, and θ away from the 0/2π cut of the atan2 branch.
        let p = crate::support::random_crease(&mut rng);
        let (theta, grad) = dihedral_and_gradient(&p[0], &p[1], &p[2], &p[3]);
        if !(0.05..=std::f64::consts::TAU - 0.05).contains(&theta) {
            continue;
        }
        let h = 1e-6;
        for q in 0..4 {
            for d in 0..3 {
                let mut plus = p;
                let mut minus = p;
                plus[q][d] += h;
                minus[q][d] -= h;
                let fd = (dihedral(&plus[0], &plus[1], &plus[2], &plus[3])
                    - dihedral(&minus[0], &minus[1], &minus[2], &minus[3]))
                    / (2.0 * h);
                let scale = grad.iter().map(|g| g.norm()).fold(0.0, f64::max);
                let err = (fd - grad[q][d]).abs() / scale;
                assert!(
                    err < 1e-6,
                    "particle {q}, axis {d}: analytic {} vs fd {fd} (rel {err:e})",
                    grad[q][d]
                );
            }
        }
        checked += 1;
    }
}

#[test]
fn flat_sheet_reads_pi_and_folding_towards_plus_z_lowers_theta() {
    let j = Vector3::zeros();
    let k = Vector3::new(1.0, 0.0, 0.0);
    let i = Vector3::new(0.5, 1.0, 0.0);
    let flat = dihedral(&i, &j, &k, &Vector3::new(0.5, -1.0, 0.0));
    assert!((flat - std::f64::consts::PI).abs() < 1e-15);
    let lifted = dihedral(&i, &j, &k, &Vector3::new(0.5, -0.9, 0.1));
    assert!(lifted < std::f64::consts::PI);
}
