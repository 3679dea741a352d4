//! The simple fold (two triangles, one crease) against analytic results: it rests at its
//! neutral angle, swings with the free hinge's period, and keeps its energy without damping.

use crate::support::observers::CreaseTrace;
use crate::support::simple_fold;
use origami_fpm::{run, NoObserver, State, StopReason};

#[test]
fn unfolds_to_the_neutral_angle() {
    let mut scene = simple_fold(1.0, 104.05);
    scene.solver.t_end = 40.0;
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    assert_eq!(report.stop_reason, StopReason::Rest);
    let theta = origami_fpm::analysis::crease_angles(&model, &state)[0].to_degrees();
    eprintln!("simple fold: final dihedral {theta:.6}° (neutral 104.05°)");
    assert!((theta - 104.05).abs() < 0.01, "final dihedral {theta}°");
    assert!(
        report.energy.balance_error() < 1e-3,
        "balance {}",
        report.energy.balance_error()
    );
}

#[test]
fn small_oscillation_period_matches_the_free_hinge() {
    // Free two-panel hinge with lumped masses: wing tips m = ρA/3, hinge particles 2m each.
    // In the plane normal to the hinge, the hinge (4m) and the tips (m, m, at distance h)
    // keep their centre of mass; with dihedral θ, T = ½·I·θ̇² where
    // I = m·h²·(sin²(θ/2)/3 + cos²(θ/2)/2), and V = ½·k·ℓ·(θ − θN)², so ω² = k·ℓ/I.
    let neutral = 100.0_f64;
    let mut scene = simple_fold(neutral + 0.5, neutral);
    scene.solver.damping = 0.0;
    scene.solver.dt = 1e-6.into();
    scene.solver.t_end = 0.1;
    scene.solver.sample_interval = 1e-6;
    let model = origami_fpm::compile(&scene).unwrap();
    let side = scene.pattern.side;
    let area = 3f64.sqrt() / 4.0 * side * side;
    let m = scene.material.areal_density * area / 3.0;
    let h = side * 3f64.sqrt() / 2.0;
    let half = neutral.to_radians() / 2.0;
    let inertia = m * h * h * (half.sin().powi(2) / 3.0 + half.cos().powi(2) / 2.0);
    let period = 2.0 * std::f64::consts::PI * (inertia / (scene.material.crease_stiffness * side)).sqrt();

    let mut state = State::new(&model);
    let mut trace = CreaseTrace(Vec::new());
    run(&model, &mut state, &mut trace).unwrap();
    // Upward zero crossings of θ − θN, linearly interpolated.
    let target = neutral.to_radians();
    let crossings: Vec<f64> = trace
        .0
        .windows(2)
        .filter(|w| w[0].1 < target && w[1].1 >= target)
        .map(|w| w[0].0 + (target - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .collect();
    assert!(crossings.len() >= 5, "only {} periods seen", crossings.len());
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let rel = (measured - period).abs() / period;
    eprintln!(
        "simple fold: period {measured:.6e} s, analytic {period:.6e} s ({:.4}%)",
        100.0 * rel
    );
    assert!(
        rel < 0.01,
        "period {measured:.6e} s vs analytic {period:.6e} s ({:.3}%)",
        100.0 * rel
    );
}

#[test]
fn total_energy_is_conserved_without_damping() {
    let mut scene = simple_fold(30.0, 150.0);
    scene.solver.damping = 0.0;
    scene.solver.dt = 2e-6.into();
    scene.solver.t_end = 0.2;
    scene.solver.sample_interval = 1e-5;
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    let e0 = report.energy.history[0].total();
    let worst = report
        .energy
        .history
        .iter()
        .map(|s| (s.total() - e0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "simple fold, mu = 0: energy drift {:.3e} of the start energy",
        worst / e0
    );
    assert!(e0 > 0.0);
    assert!(worst / e0 < 1e-3, "energy drift {:.3e} of {e0:.3e} J", worst);
    // and it really swings: the crease passes its neutral angle many times.
    let max_kinetic = report.energy.history.iter().map(|s| s.kinetic).fold(0.0, f64::max);
    assert!(max_kinetic > 0.5 * e0, "max kinetic {max_kinetic:e} of {e0:e}");
}
