//! The implicit method (backward Euler with Newton on a sparse Cholesky factor) against the
//! explicit one: the same rest shapes, the pattern's symmetry, the energy ledger closed by the
//! numerical dissipation term, a typed error where Newton cannot converge, and the scene
//! combinations it refuses.

use crate::support::observers::PenetrationWatch;
use crate::support::{resch, resch_paper, simple_fold, y_creases};
use origami_fpm::analysis::crease_angles;
use origami_fpm::model::{BarMode, ContactMode, Method};
use origami_fpm::{run, Error, NoObserver, RunReport, Scene, State, StopReason};

/// Runs `scene` to rest; returns the report and the final crease angles (rad, internal).
fn rest(scene: &Scene) -> (RunReport, Vec<f64>) {
    run_to(scene, StopReason::Rest)
}

/// Runs `scene` until it stops for `reason`; the report and the final crease angles.
fn run_to(scene: &Scene, reason: StopReason) -> (RunReport, Vec<f64>) {
    let model = origami_fpm::compile(scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    assert_eq!(report.stop_reason, reason, "{:?}", report.instability);
    (report, crease_angles(&model, &state))
}

fn implicit(mut scene: Scene) -> Scene {
    scene.solver.method = Method::Implicit;
    scene
}

/// Largest |a − b| over `creases`, degrees.
fn largest_difference_deg(a: &[f64], b: &[f64], creases: impl Iterator<Item = usize>) -> f64 {
    creases.map(|c| (a[c] - b[c]).abs().to_degrees()).fold(0.0, f64::max)
}

#[test]
fn three_loop_paper_scene_rests_where_the_explicit_one_does() {
    let mut scene = resch_paper(3);
    scene.solver.t_end = 400.0;
    let (explicit_report, explicit) = rest(&scene);
    let (report, theta) = rest(&implicit(scene.clone()));
    let model = origami_fpm::compile(&scene).unwrap();
    let dy = largest_difference_deg(&explicit, &theta, y_creases(&model));
    let dall = largest_difference_deg(&explicit, &theta, 0..model.creases());
    let stats = report.implicit.expect("implicit stats");
    eprintln!(
        "3 loops: implicit {} steps ({} Newton iterations, {} factorisations), explicit {} steps; \
         Y dihedrals within {dy:.2e}°, all within {dall:.2e}°; balance {:.2e}",
        report.steps,
        stats.newton_iterations,
        stats.factorisations,
        explicit_report.steps,
        report.energy.balance_error()
    );
    assert!(dy < 0.05, "Y dihedrals {dy}° from the explicit rest");
    assert!(
        report.steps * 100 < explicit_report.steps,
        "{} implicit steps",
        report.steps
    );
    // D3: the final angles of every crease and of its images under the symmetries.
    let worst = (model.crease_symmetries.iter())
        .flat_map(|map| (0..model.creases()).map(move |c| (c, map[c] as usize)))
        .map(|(c, image)| (theta[c] - theta[image]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "D3 deviation {worst:e} rad");
    assert!(
        report.energy.balance_error() < 1e-2,
        "balance {}",
        report.energy.balance_error()
    );
    // Backward Euler dissipates: its term is positive and part of what closes the balance.
    let last = report.final_energy();
    assert!(last.numerical > 0.0 && last.numerical < 0.2 * last.released, "{last:?}");
}

#[test]
fn simple_fold_and_one_loop_unit_rest_at_their_explicit_angles() {
    let mut fold = simple_fold(1.0, 104.05);
    fold.solver.t_end = 40.0;
    let mut unit = resch(1);
    unit.solver.t_end = 40.0;
    for (name, scene) in [("simple fold", fold), ("1-loop unit", unit)] {
        let (_, explicit) = rest(&scene);
        let (report, theta) = rest(&implicit(scene));
        let d = largest_difference_deg(&explicit, &theta, 0..theta.len());
        eprintln!(
            "{name}: {} implicit steps, every dihedral within {d:.2e}° of the explicit rest",
            report.steps
        );
        assert!(d < 0.01, "{name}: {d}°");
        assert!(
            report.energy.balance_error() < 1e-2,
            "{name}: balance {}",
            report.energy.balance_error()
        );
    }
}

#[test]
fn locks_released_and_ramped_neutral_angles_follow_the_explicit_path() {
    // 3 loops: the AD tucks locked until 2 s; the Y creases of ring 1 ramped from 104.05° to
    // 120° over [1 s, 3 s]. Steps land on the release and on the ramp's ends. Still creeping
    // at 400 s (kinetic energy 5e-7 J in both methods): the shapes at 60 s are compared, with
    // steps of at most 1 s along that path (0.02° apart; 0.04° with the default 10 s). With
    // contact too: the locked creases start closed, inside the hinge layer's margin.
    for contact in [ContactMode::Off, ContactMode::Auto] {
        let mut scene = resch_paper(3);
        scene.solver.t_end = 60.0;
        scene.solver.dt_max = 1.0;
        scene.contact.mode = contact;
        scene.crease_group = vec![crate::support::axis_ad_lock(Some(2.0))];
        scene.crease_group.push(origami_fpm::scene::CreaseGroup {
            select: origami_fpm::pattern::selection::TuckSelection {
                ring: Some(origami_fpm::pattern::selection::OneOrMany::One(1)),
                ..Default::default()
            },
            neutral_angle_deg: Some(120.0),
            ramp_from_deg: Some(104.05),
            ramp: Some([1.0, 3.0]),
            ..origami_fpm::scene::CreaseGroup::default()
        });
        // With contact the implicit method's penalty holds pressed flaps up to its offset (1e-3
        // of the shortest bar, 17 µm) apart, where the explicit layer holds them at the contact
        // thickness (17 nm): on this path, still creeping at 60 s, that moves Y by 0.13°. The
        // reference is the explicit run with the thickness at the offset (0.15° from the one at
        // 17 nm).
        let mut reference = scene.clone();
        if contact != ContactMode::Off {
            reference.contact.thickness = Some(1e-3 * scene.pattern.side / 3f64.sqrt());
        }
        let (_, explicit) = run_to(&reference, StopReason::TEnd);
        let (report, theta) = run_to(&implicit(scene.clone()), StopReason::TEnd);
        let model = origami_fpm::compile(&scene).unwrap();
        let dy = largest_difference_deg(&explicit, &theta, y_creases(&model));
        let last = report.final_energy();
        eprintln!(
            "locks and ramps, contact {contact:?}: Y within {dy:.2e}°, actuation {:.4e} J, balance {:.2e}",
            last.actuation,
            report.energy.balance_error()
        );
        assert!(
            dy < 0.05,
            "contact {contact:?}: Y dihedrals {dy}° from the explicit run"
        );
        assert!(last.actuation != 0.0);
        assert!(
            report.energy.balance_error() < 1e-2,
            "balance {}",
            report.energy.balance_error()
        );
    }
}

#[test]
fn newton_that_cannot_converge_stops_with_the_typed_error() {
    // One Newton iteration at a step of 0.5 s cannot reach the tolerance.
    let mut scene = implicit(resch_paper(3));
    scene.solver.dt = 0.5.into();
    scene.solver.newton_max_iterations = 1;
    scene.solver.newton_tolerance = 1e-9;
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    assert_eq!(report.stop_reason, StopReason::Unstable);
    let err = report.check().unwrap_err();
    let Error::Unstable(i) = &err else { panic!("{err}") };
    assert_eq!(i.element, "the implicit step");
    assert!(i.what.contains("solver.newton_max_iterations = 1"), "{}", i.what);
    assert!(state.position.iter().all(|x| x.iter().all(|c| c.is_finite())));
}

#[test]
fn with_contact_the_implicit_method_rests_where_the_explicit_one_does_without_penetrations() {
    // The 3- and 4-loop paper scenes with contact auto: the implicit run, checked for
    // penetrations by the independent all-pairs test after every step, rests where the explicit
    // run with contact does, in a hundredth of its steps and with its ledger closed.
    for loops in [3, 4] {
        let mut scene = resch_paper(loops);
        scene.solver.t_end = 400.0;
        scene.contact.mode = ContactMode::Auto;
        let (explicit_report, explicit) = rest(&scene);
        let model = origami_fpm::compile(&implicit(scene.clone())).unwrap();
        let mut state = State::new(&model);
        let mut watch = PenetrationWatch::new(1, 1e-9 * 0.03);
        let report = run(&model, &mut state, &mut watch).unwrap();
        assert_eq!(report.stop_reason, StopReason::Rest, "{:?}", report.instability);
        let theta = crease_angles(&model, &state);
        let dy = largest_difference_deg(&explicit, &theta, y_creases(&model));
        eprintln!(
            "{loops} loops with contact: implicit {} steps, explicit {}; Y within {dy:.2e}°; \
             {} frames checked, deepest penetration {:e} m; balance {:.2e}",
            report.steps,
            explicit_report.steps,
            watch.frames,
            watch.deepest,
            report.energy.balance_error()
        );
        assert!(dy < 0.05, "{loops} loops: Y dihedrals {dy}° from the explicit rest");
        assert_eq!(watch.deepest, 0.0, "{loops} loops: a penetration at {:?}", watch.first);
        assert!(
            watch.frames + 1 >= report.steps,
            "{} frames for {} steps",
            watch.frames,
            report.steps
        );
        assert!(report.steps * 100 < explicit_report.steps, "{} steps", report.steps);
        assert!(
            report.energy.balance_error() < 1e-2,
            "balance {}",
            report.energy.balance_error()
        );
    }
}

#[test]
fn implicit_refuses_rigid_bars_and_a_short_dt_max_by_field() {
    let mut scene = implicit(resch_paper(3));
    scene.solver.bars = BarMode::Rigid;
    match origami_fpm::compile(&scene) {
        Err(Error::InvalidField { field, .. }) => assert_eq!(field, "solver.bars"),
        other => panic!("{other:?}"),
    }
    let mut scene = implicit(resch_paper(3));
    scene.solver.dt_max = 1e-4;
    match origami_fpm::compile(&scene) {
        Err(Error::InvalidField { field, .. }) => assert_eq!(field, "solver.dt_max"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn implicit_runs_are_bitwise_the_same_on_one_and_two_threads() {
    // Contact off and on (the contact layers' checks run on the pool on large patterns).
    for contact in [ContactMode::Off, ContactMode::Auto] {
        let mut scene = implicit(resch_paper(4));
        scene.solver.t_end = 20.0;
        scene.contact.mode = contact;
        let positions = |threads: usize| {
            let mut s = scene.clone();
            s.solver.threads = threads;
            let model = origami_fpm::compile(&s).unwrap();
            let mut state = State::new(&model);
            run(&model, &mut state, &mut NoObserver).unwrap();
            state.position
        };
        let (one, two) = (positions(1), positions(2));
        let same = one
            .iter()
            .zip(&two)
            .all(|(a, b)| (0..3).all(|k| a[k].to_bits() == b[k].to_bits()));
        assert!(same, "positions differ between 1 and 2 threads (contact {contact:?})");
    }
}
