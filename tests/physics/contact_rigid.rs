//! Contact with rigid bars: each contact pass solved with the bars' mobility and alternated
//! with the projection (no penetration, no strained bars, the elastic bars' shape), converging
//! without impact zones on 8 loops, and a clear error when the bars cannot make room.

use crate::support::observers::PenetrationWatch;
use crate::support::penetration::deepest_now;
use crate::support::{axis_ad_lock, resch, resch_paper, y_creases};
use origami_fpm::analysis::crease_angles;
use origami_fpm::analysis::symmetry::symmetry_deviation;
use origami_fpm::model::ContactMode;
use origami_fpm::scene::BarMode;
use origami_fpm::{run, NoObserver, Scene, State};

/// Rigid bars with contact: each pass is solved with the bars' mobility (a push moves the
/// particles only as the bars let them) and alternates with the projection, so both hold. 3
/// loops at 104.05°, in the paper's regime at Δt = 20 ms (rigid bars only) and with physical
/// masses at 10 µs (ballistic): no penetration on checked frames or at the end, every step's
/// projection converged (the run would stop otherwise) and none ended with bars strained by
/// contact, the energy balance holds, and in the paper's regime the shape is that of elastic
/// bars with contact at Δt = 1 ms.
#[test]
fn rigid_bars_and_contact_hold_together() {
    let go = |mut scene: Scene, every: u64| {
        scene.contact.mode = ContactMode::On;
        scene.creases.neutral_angle_deg = 104.05;
        let model = origami_fpm::compile(&scene).unwrap();
        let mut state = State::new(&model);
        let tol = 1e-9 * scene.pattern.side;
        let mut watch = PenetrationWatch::new(every, tol);
        let report = run(&model, &mut state, &mut watch).unwrap();
        let deepest = watch.deepest.max(deepest_now(&model, &state, tol));
        let theta = crease_angles(&model, &state);
        (model, state, report, deepest, theta, watch.frames)
    };
    let mut paper = resch_paper(3);
    paper.solver.t_end = 30.0;
    let elastic = go(paper.clone(), 10).4;
    paper.solver.bars = BarMode::Rigid;
    paper.solver.dt = 2e-2.into();
    let mut physical = resch(3);
    physical.solver.bars = BarMode::Rigid;
    physical.solver.dt = 1e-5.into();
    physical.solver.t_end = 0.1;
    physical.solver.sample_interval = 1e-4;
    for (name, scene) in [("paper's regime, 20 ms", paper), ("physical masses, 10 µs", physical)] {
        let (model, state, report, deepest, theta, frames) = go(scene, 5);
        let rigid = report.rigid.unwrap();
        let balance = report.energy.balance_error();
        let sym = symmetry_deviation(&model, &theta);
        let off = y_creases(&model)
            .map(|c| (theta[c] - elastic[c]).abs().to_degrees())
            .fold(0.0, f64::max);
        println!(
            "rigid bars with contact, {name}: {} steps, {} events, {} projections after contact, \
             {} strained steps, {frames} frames, deepest {deepest:.1e} m, balance {balance:.2e}, \
             D3 {sym:.1e} rad, Y within {off:.2e}° of elastic bars at 1 ms",
            report.steps, state.contact_events, rigid.contact_projections, rigid.contact_strained_steps
        );
        assert!(report.instability.is_none(), "{:?}", report.instability);
        assert!(
            state.contact_events > 0 && rigid.contact_projections > 0,
            "contact acted"
        );
        assert_eq!(rigid.contact_strained_steps, 0);
        assert!(frames >= 100, "{frames} frames checked");
        assert_eq!(deepest, 0.0, "penetration {deepest:e} m");
        assert!(balance < 5e-3, "balance {balance:e}");
        if name.starts_with("paper") {
            assert!(sym < 1e-6, "D3 {sym:e} rad");
            assert!(off < 0.5, "{off}°");
        }
    }
}

/// Rigid bars with contact on 8 loops at 20 ms: the bars couple every particle, so a pass
/// that corrected only its own events would break the last pass's again (1 428, 714,
/// 1 428, … events) until the passes ran out and the rigid impact zones took over (208 passes
/// and 4 zone steps in the first 10 steps). Each pass keeps the last one's events as
/// inequalities: the passes converge (41 in the same steps, 4.1 per step against the bound of
/// 8; the test prints it: `cargo test --release -p origami-fpm --test physics
/// rigid_bars_with_contact_converge -- --nocapture`), with no zone step, no penetration, and
/// the energy balance held.
#[test]
fn rigid_bars_with_contact_converge_without_impact_zones_on_8_loops() {
    let mut scene = resch_paper(8);
    scene.contact.mode = ContactMode::Auto;
    scene.solver.bars = BarMode::Rigid;
    scene.solver.dt = 2e-2.into();
    scene.solver.t_end = 0.2;
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    let per_step = state.contact_passes as f64 / report.steps as f64;
    let balance = report.energy.balance_error();
    let deepest = deepest_now(&model, &state, 1e-9 * scene.pattern.side);
    println!(
        "8 loops, rigid, 20 ms: {} steps, {} events, {per_step:.1} passes per step, {} zone steps, \
         deepest {deepest:.1e} m, balance {balance:.2e}",
        report.steps, state.contact_events, state.contact_zone_steps
    );
    assert_eq!(report.steps, 10);
    assert!(state.contact_events > 10_000, "{} events", state.contact_events);
    assert!(per_step < 8.0, "{per_step} passes per step");
    assert_eq!(state.contact_zone_steps, 0);
    assert_eq!(deepest, 0.0, "penetration {deepest:e} m");
    assert!(balance < 5e-3, "balance {balance:e}");
}

/// Rigid bars that cannot make room for a contact (4 loops at 120°, Δt = 20 ms, the AD locks
/// released at t = 0, which leaves creases held at 0°): every step runs out of its rounds of
/// contact and projection and ends with the bars strained (1.9e-6 to 3.4e-4 over the first 8
/// steps, 0.3–1 s each). The run stops after 10 such steps in a row with an error that names a
/// bar and says to use elastic bars, instead of crawling on with a drifting energy balance.
#[test]
#[ignore = "needs a scene whose rigid bars jam under contact: this one jammed only because three locked creases started on the 2π side, which compile now prevents"]
fn rigid_bars_that_cannot_make_room_for_contact_stop_with_a_clear_error() {
    let mut scene = resch_paper(4);
    scene.contact.mode = ContactMode::Auto;
    scene.creases.neutral_angle_deg = 120.0;
    scene.solver.bars = BarMode::Rigid;
    scene.solver.dt = 2e-2.into();
    scene.solver.t_end = 2.0;
    scene.crease_group.push(axis_ad_lock(Some(0.0)));
    let model = origami_fpm::compile(&scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut origami_fpm::NoObserver).unwrap();
    let rigid = report.rigid.unwrap();
    let why = report.instability.expect("the run stops");
    eprintln!("stopped at step {}: {} {}", why.step, why.element, why.what);
    assert_eq!(why.step, 10, "stops at the 10th strained step in a row");
    assert_eq!(rigid.contact_strained_steps, 10);
    assert!(why.element.starts_with("bar "), "{}", why.element);
    assert!(why.what.contains("bars = \"elastic\""), "{}", why.what);
}
