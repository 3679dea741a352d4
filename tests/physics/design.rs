//! Inverse design: the adjoint gradient of the fit against central differences of full rest
//! solves, and planted targets (the unfolded shape of a known program, as a mesh) recovered
//! from the uniform program by the design and verified by a full unfolding from the folded
//! state in the paper's regime with contact.

use crate::support::resch_paper;
use origami_fpm::analysis::curvature::TopMesh;
use origami_fpm::design::file::Settings;
use origami_fpm::design::forward::Forward;
use origami_fpm::design::objective::Objective;
use origami_fpm::design::optimize::evaluate;
use origami_fpm::design::target::{Target, TargetSpec};
use origami_fpm::design::variables::{Tying, Variables};
use origami_fpm::design::{design, verify, Hooks};
use origami_fpm::{compile, simulate, Request, Scene, StopReason};
use rand::{Rng, SeedableRng};
use std::cell::RefCell;
use std::path::Path;

/// The paper's regime, run to rest (contact auto, the default).
fn base(loops: u32) -> Scene {
    let mut s = resch_paper(loops);
    s.solver.t_end = 800.0;
    s
}

/// Largest |adjoint − central difference| over all variables, relative to the largest
/// gradient entry, at a non-uniform program.
fn gradient_error(loops: u32, tying: Tying) -> f64 {
    let scene = base(loops);
    let mut forward = Forward::new(&scene).unwrap();
    if tying != Tying::Tuck {
        assert!(forward.keep_symmetric());
    }
    let vars = Variables::new(forward.model(), tying, (30f64.to_radians(), 170f64.to_radians())).unwrap();
    let target = TargetSpec::Sphere { radius: 0.25 }.load(Path::new(".")).unwrap();
    let objective = RefCell::new(Objective::new(forward.model(), target));
    let forward = RefCell::new(forward);
    let program: Vec<f64> = (0..vars.len())
        .map(|i| (115.0 + 10.0 * (1.7 * i as f64).sin()).to_radians())
        .collect();
    let (_, grad, _) = evaluate(&forward, &objective, &vars, 0.0, &program).unwrap_or_else(|e| panic!("{e}"));
    forward.borrow_mut().continue_from_last();
    let largest = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for i in 0..vars.len() {
        let at = |d: f64| {
            let mut p = program.clone();
            p[i] += d;
            evaluate(&forward, &objective, &vars, 0.0, &p).unwrap().0
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        worst = worst.max((fd - grad[i]).abs() / largest);
    }
    eprintln!(
        "{loops} loops, {tying:?}: {} variables, worst relative error {worst:.2e}",
        vars.len()
    );
    worst
}

#[test]
fn adjoint_gradient_matches_central_differences_on_three_loops() {
    // One variable per tuck: 19 of them, the program not symmetric.
    assert!(gradient_error(3, Tying::Tuck) < 1e-4);
}

#[test]
fn adjoint_gradient_matches_central_differences_on_four_loops() {
    // D3 orbits: the rest states are symmetric saddles, solved through the LU factor.
    assert!(gradient_error(4, Tying::Symmetric) < 1e-4);
}

/// Plants the program `degrees` (per variable of `tying`) on `loops`, takes its unfolded
/// shape's axis points as a target mesh, designs from the uniform 120° program with D3-tied
/// variables, and returns (start RMS, verified RMS) relative to the pattern radius.
fn planted(loops: u32, tying: Tying, degrees: &[f64]) -> (f64, f64) {
    let scene = base(loops);
    let model = compile(&scene).unwrap();
    let vars = Variables::new(&model, tying, (0.5, 3.0)).unwrap();
    let program: Vec<f64> = degrees.iter().map(|d| d.to_radians()).collect();
    let plant = verify::designed_scene(&scene, &vars, &program);
    let sim = simulate(&plant, &compile(&plant).unwrap(), Request::default()).unwrap();
    assert_eq!(
        sim.report.stop_reason,
        StopReason::Rest,
        "the planted unfolding comes to rest"
    );
    let mesh = TopMesh::of(&model);
    let target = Target::mesh(mesh.positions(&sim.state.position), mesh.faces.clone(), "planted").unwrap();
    // Bounds wide enough for the planted programs (some angles below the default 90°).
    let settings = Settings {
        bounds_deg: [30.0, 170.0],
        max_iterations: 40,
        ..Settings::default()
    };
    let d = design(&scene, target, &settings, Hooks::default()).unwrap();
    let r = &d.report;
    let v = r.verification.as_ref().expect("verified");
    eprintln!(
        "{loops} loops, planted {tying:?} program: start {:.3}%, fit {:.4}%, verified {:.4}% ({} forward solves, {:.1} s; \
         verification ended at {}, Y within {:.4}° of the continuation)",
        100.0 * r.start.rms_relative,
        100.0 * r.fit.rms_relative,
        100.0 * v.rms_relative,
        r.forward.solves,
        r.wall_time_s,
        v.stop,
        v.max_y_diff_deg
    );
    assert_eq!(v.stop, "rest");
    assert!(v.same_equilibrium);
    (r.start.rms_relative, v.rms_relative)
}

/// A random program within [80°, 165°], one angle per D3 orbit.
fn random_symmetric(loops: u32, seed: u64) -> Vec<f64> {
    let model = compile(&base(loops)).unwrap();
    let n = Variables::new(&model, Tying::Symmetric, (0.5, 3.0)).unwrap().len();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n).map(|_| rng.gen_range(80.0..165.0)).collect()
}

/// The spec: the verified unfolding matches the target to 1% of the pattern radius; and the
/// design does the work (the uniform start is at least five times farther).
fn assert_recovered((start, verified): (f64, f64)) {
    assert!(verified <= 0.01, "verified RMS {verified}");
    assert!(verified <= 0.2 * start, "verified {verified} against start {start}");
}

#[test]
fn planted_ring_graded_program_on_four_loops() {
    assert_recovered(planted(4, Tying::Ring, &[110.0, 125.0, 140.0, 155.0]));
}

#[test]
fn planted_random_symmetric_program_on_four_loops() {
    assert_recovered(planted(4, Tying::Symmetric, &random_symmetric(4, 7)));
}

#[test]
fn planted_ring_graded_program_on_six_loops() {
    assert_recovered(planted(6, Tying::Ring, &[105.0, 115.0, 125.0, 135.0, 145.0, 155.0]));
}

#[test]
fn planted_random_symmetric_program_on_six_loops() {
    assert_recovered(planted(6, Tying::Symmetric, &random_symmetric(6, 11)));
}
