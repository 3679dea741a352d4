//! The tangent stiffness at rest: its lowest eigenvalue against the energy's second difference
//! along the mode, the ring-graded 4-loop scene's symmetric saddle, and `solver.settle =
//! "stable"` running on from it to a minimum.

use crate::support::resch_paper;
use nalgebra::Vector3;
use origami_fpm::analysis::stiffness::{stability, TangentStiffness};
use origami_fpm::forces::{self, Forces, Tracked};
use origami_fpm::model::{Method, Settle};
use origami_fpm::pattern::selection::{OneOrMany, TuckSelection};
use origami_fpm::scene::CreaseGroup;
use origami_fpm::{run, Model, NoObserver, Scene, State, StopReason};

/// The total potential U (bars + springs) at `x`, J.
fn potential(model: &Model, state: &State, x: &[Vector3<f64>]) -> f64 {
    let mut f = Forces::new(model);
    let (mut theta, mut dir) = (state.crease_theta.clone(), state.crease_dir.clone());
    let tracked = Tracked {
        theta: &mut theta,
        dir: &mut dir,
    };
    forces::evaluate(model, (x, state.neutral(model)), tracked, &mut f, false);
    f.bar_energy.iter().sum::<f64>() + f.crease_energy.iter().sum::<f64>()
}

/// The 4-loop paper scene with the Y neutral angles graded by ring: 110°, 125°, 140°, 155°.
fn ring_graded() -> Scene {
    let mut scene = resch_paper(4);
    for (ring, deg) in [(0, 110.0), (1, 125.0), (2, 140.0), (3, 155.0)] {
        scene.crease_group.push(CreaseGroup {
            select: TuckSelection {
                ring: Some(OneOrMany::One(ring)),
                ..TuckSelection::default()
            },
            neutral_angle_deg: Some(deg),
            ..CreaseGroup::default()
        });
    }
    scene.solver.method = Method::Implicit;
    scene.solver.t_end = 3000.0;
    scene
}

#[test]
fn lowest_eigenvalue_matches_the_energys_second_difference_along_its_mode() {
    let scene = ring_graded();
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    assert_eq!(report.stop_reason, StopReason::Rest);
    let s = stability(&model, &state).unwrap();
    // vᵀ·H·v / vᵀ·v by the second difference of U along the mode (unit over the nodes).
    let norm2: f64 = s.mode.iter().map(|m| m.norm_squared()).sum();
    let eps = 1e-6;
    let shifted = |sign: f64| -> Vec<Vector3<f64>> {
        state
            .position
            .iter()
            .zip(&s.mode)
            .map(|(x, m)| x + m * (sign * eps))
            .collect()
    };
    let u0 = potential(&model, &state, &state.position);
    let second = (potential(&model, &state, &shifted(1.0)) + potential(&model, &state, &shifted(-1.0)) - 2.0 * u0)
        / (eps * eps * norm2);
    eprintln!(
        "lowest eigenvalue {:.6e} N/m, second difference along its mode {second:.6e} N/m",
        s.min_eigenvalue
    );
    assert!(s.min_eigenvalue < 0.0 && !s.stable);
    assert!(
        (second - s.min_eigenvalue).abs() < 1e-2 * s.min_eigenvalue.abs(),
        "{second} vs {}",
        s.min_eigenvalue
    );
    // H is not definite: no Cholesky factor.
    let k = TangentStiffness::at(&model, &state).unwrap();
    assert!(!k.definite());
}

#[test]
fn ring_graded_saddle_is_reported_and_settle_runs_on_to_a_minimum() {
    let scene = ring_graded();
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let at_saddle = run(&model, &mut state, &mut NoObserver).unwrap();
    let saddle = at_saddle.rest.expect("a rest check");
    assert!(
        !saddle.stable && saddle.min_eigenvalue < 0.0 && saddle.perturbations == 0,
        "{saddle:?}"
    );

    // Off the saddle the sheet creeps: it rests again at about 4 300 s.
    let mut settled = scene.clone();
    settled.solver.settle = Settle::Stable;
    settled.solver.t_end = 8000.0;
    let model = origami_fpm::compile(&settled).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    assert_eq!(report.stop_reason, StopReason::Rest);
    let rest = report.rest.expect("a rest check");
    let (before, after) = (at_saddle.final_energy(), report.final_energy());
    eprintln!(
        "saddle: lowest eigenvalue {:.3e} N/m at {:.1} s, springs {:.6e} J; settled: {:.3e} N/m after {} push(es) at {:.1} s, \
         springs {:.6e} J",
        saddle.min_eigenvalue,
        at_saddle.sim_time,
        before.remaining,
        rest.min_eigenvalue,
        rest.perturbations,
        report.sim_time,
        after.remaining
    );
    assert!(
        rest.stable && rest.min_eigenvalue > 0.0 && rest.perturbations >= 1,
        "{rest:?}"
    );
    // Off the saddle the springs release more energy, and the symmetry is gone.
    assert!(after.remaining < before.remaining);
    assert!(report.energy.balance_error() < 1e-2);
}

#[test]
fn neutral_angle_sensitivity_matches_central_differences_of_rest_solves() {
    // J = the distance between the two particles farthest apart in the 2-loop rest shape (a
    // rigid-motion-invariant measure of how far the sheet opens); the parameter is every Y
    // crease's neutral angle at once.
    let rest_of = |neutral_deg: f64| {
        let mut scene = resch_paper(2);
        scene.creases.neutral_angle_deg = neutral_deg;
        scene.solver.method = Method::Implicit;
        scene.solver.t_end = 2000.0;
        scene.solver.rest_tolerance = 1e-16;
        scene.solver.newton_tolerance = 1e-10;
        let model = origami_fpm::compile(&scene).unwrap();
        let mut state = State::new(&model);
        let report = run(&model, &mut state, &mut NoObserver).unwrap();
        assert_eq!(report.stop_reason, StopReason::Rest);
        (model, state)
    };
    let (model, state) = rest_of(104.05);
    let x = &state.position;
    let (a, b) = (0..x.len())
        .flat_map(|a| (0..x.len()).map(move |b| (a, b)))
        .max_by(|&(a, b), &(c, d)| (x[a] - x[b]).norm().total_cmp(&(x[c] - x[d]).norm()))
        .unwrap();
    let distance = |x: &[Vector3<f64>]| (x[a] - x[b]).norm();
    let mut dj_dx = vec![Vector3::zeros(); x.len()];
    let u = (x[a] - x[b]) / distance(x);
    dj_dx[a] = u;
    dj_dx[b] = -u;
    let k = TangentStiffness::at(&model, &state).unwrap();
    assert!(k.definite());
    let per_crease = k.neutral_angle_sensitivity(&model, &state, &dj_dx).unwrap();
    let adjoint: f64 = crate::support::y_creases(&model).map(|c| per_crease[c]).sum();
    let step_deg = 0.05;
    let (plus, minus) = (rest_of(104.05 + step_deg), rest_of(104.05 - step_deg));
    let central = (distance(&plus.1.position) - distance(&minus.1.position)) / (2.0 * step_deg.to_radians());
    eprintln!("d(span)/d(Y neutral angle): adjoint {adjoint:.6e} m/rad, central differences {central:.6e} m/rad");
    assert!(
        (adjoint - central).abs() < 1e-3 * central.abs(),
        "{adjoint} vs {central}"
    );
}
