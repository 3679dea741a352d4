//! Contact events on small hand-built scenes: a closing hinge, and vertices and panels thrown
//! at each other (at a panel, across the margin in one step, pushed by a correction, at a held
//! panel, within a panel's plane, falling flat, through stacked panels). Each must end with no
//! penetration by the independent check of `support::penetration` and, where nothing holds a
//! particle, with the momentum kept.

use crate::support::observers::PenetrationWatch;
use crate::support::{momentum, simple_fold};
use nalgebra::Vector3;
use origami_fpm::analysis::crease_angles;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::model::ContactMode;
use origami_fpm::pattern::Pattern;
use origami_fpm::{run, Flow, Model, Observer, Scene, State, StopReason};
use std::collections::BTreeMap;

#[test]
fn a_fold_driven_past_zero_stops_at_contact_and_settles() {
    // Neutral angle −30°: the spring drives the fold closed and beyond.
    let mut scene = simple_fold(60.0, -30.0);
    scene.contact.mode = ContactMode::Auto;
    scene.solver.t_end = 40.0;
    scene.solver.sample_interval = 1e-3;
    let side = scene.pattern.side;
    let model = origami_fpm::compile(&scene).unwrap();
    let cm = model.contact.as_ref().expect("auto turns the hinge layer on");
    assert!(cm.hinge && !cm.vertex_panel, "two panels need only the hinge layer");
    let mut state = State::new(&model);
    let mut watch = PenetrationWatch::new(1, 1e-9 * side);
    let report = run(&model, &mut state, &mut watch).unwrap();
    assert_eq!(report.stop_reason, StopReason::Rest);
    assert!(
        watch.deepest <= 1e-9 * side,
        "penetration {:e} m at {:?}",
        watch.deepest,
        watch.worst
    );
    assert!(state.contact_max_penetration <= 1e-9 * side);
    let theta = crease_angles(&model, &state)[0];
    assert!(theta.abs() < 1e-9, "rests pressed flat: theta = {theta:e} rad");
    assert!(state.contact_events > 100, "{} contact events", state.contact_events);
    // One row on the crease's angle resolves a closing hinge in one solve: a step with the
    // (single) event takes one more pass, the one that finds nothing left. The bound allows one
    // event step in 1000 a third pass; this run has 2 in 1.86 million (the line printed below
    // gives steps, events and passes, and extra = passes − steps − events: `cargo test
    // --release -p origami-fpm --test physics a_fold_driven_past_zero -- --nocapture`). Rows
    // per wing tip instead, each asking for half its depth, would remove half the depth per
    // solve, and a hinge would take 4–5 passes.
    eprintln!(
        "fold past zero: {} steps, {} events, {} passes",
        report.steps, state.contact_events, state.contact_passes
    );
    let extra = state.contact_passes - report.steps - state.contact_events;
    assert!(
        extra <= state.contact_events / 1000,
        "{extra} passes beyond one per event step"
    );
    let err = report.energy.balance_error();
    assert!(err < 5e-3, "balance error {err:e}");
    // The spring still holds the energy of its last 30°: ½·k·ℓ·θN².
    let k_l = scene.material.crease_stiffness * side;
    let left = report.final_energy().remaining;
    let expect = 0.5 * k_l * (30f64.to_radians()).powi(2);
    assert!(
        (left - expect).abs() < 1e-6 * expect,
        "remaining {left:e} vs {expect:e} J"
    );
}

/// A big panel (particles 0–2) at z = 0 and a small one (3–5) above it, tip 3 down.
fn vertex_and_panel() -> (Pattern, Scene) {
    let a = 0.03;
    let flat = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(a, 0.0, 0.0),
        Vector3::new(0.5 * a, 0.8 * a, 0.0),
        Vector3::new(0.5 * a, 0.3 * a, 0.002),
        Vector3::new(0.45 * a, 0.3 * a, 0.006),
        Vector3::new(0.55 * a, 0.32 * a, 0.006),
    ];
    let pattern = Pattern {
        initial: flat.clone(),
        folded: flat.clone(),
        flat,
        panels: vec![[0, 1, 2], [3, 4, 5]],
        creases: BTreeMap::new(),
        tucks: Vec::new(),
        symmetries: Vec::new(),
    };
    let mut scene = simple_fold(90.0, 90.0);
    scene.contact.mode = ContactMode::Auto;
    scene.solver.dt = 2e-7.into(); // the small panel's bars allow 8e-7 s
    scene.solver.damping = 0.0;
    scene.solver.t_end = 1e-3;
    scene.solver.sample_interval = 2e-7;
    (pattern, scene)
}

/// Throws particles `moving` of [`vertex_and_panel`] with velocity `v` and returns the run's
/// deepest penetration of vertex 3 below panel 0 (independent check), the momentum drift, and
/// the contact events.
fn throw(moving: &[usize], v: Vector3<f64>) -> (f64, f64, u64, Model, State) {
    let (pattern, scene) = vertex_and_panel();
    throw_in(&pattern, &scene, moving, v)
}

/// [`throw`] with a given two-panel pattern and scene.
fn throw_in(pattern: &Pattern, scene: &Scene, moving: &[usize], v: Vector3<f64>) -> (f64, f64, u64, Model, State) {
    let model = origami_fpm::compile::from_pattern(pattern, scene).unwrap();
    let cm = model.contact.as_ref().expect("auto turns contact on");
    assert!(cm.vertex_panel && !cm.hinge);
    let mut state = State::new(&model);
    for &p in moving {
        state.prev_position[p] -= v * model.opt.dt;
    }
    let mut watch = PenetrationWatch::new(1, 1e-9 * 0.03);
    let p0 = momentum(&model, &state);
    run(&model, &mut state, &mut watch).unwrap();
    let drift = (momentum(&model, &state) - p0).norm() / p0.norm();
    (watch.deepest, drift, state.contact_events, model, state)
}

#[test]
fn a_vertex_thrown_at_a_panel_is_stopped() {
    // 10 m/s down: 2 mm in 0.2 ms, then 0.8 ms in contact with the panel.
    let (deepest, drift, events, _, state) = throw(&[3, 4, 5], Vector3::new(0.0, 0.0, -10.0));
    assert!(events >= 1);
    assert!(deepest <= 1e-9 * 0.03, "penetration {deepest:e} m");
    assert!(
        state.position[3].z >= -1e-9 * 0.03,
        "tip at z = {:e}",
        state.position[3].z
    );
    assert!(drift < 1e-6, "momentum drift {drift:e}"); // rounding of absolute positions
}

#[test]
fn a_vertex_that_crosses_the_margin_in_one_step_is_stopped() {
    // contact.margin 0.8 µm against 2 µm per step: the pair is farther than the margin when the
    // list is built, and this step's own motion brings it into contact (a list that kept only
    // pairs within the margin at the start of the step would lose it: the tip would end 1 mm
    // below).
    let (mut pattern, mut scene) = vertex_and_panel();
    scene.contact.margin = Some(8e-7);
    scene.solver.t_end = 3e-4;
    for x in [&mut pattern.initial, &mut pattern.folded, &mut pattern.flat] {
        x[3].z += 1e-6;
    }
    let (deepest, _, events, _, state) = throw_in(&pattern, &scene, &[3, 4, 5], Vector3::new(0.0, 0.0, -10.0));
    assert!(events >= 1, "no contact event");
    assert!(deepest <= 1e-9 * 0.03, "penetration {deepest:e} m");
    assert!(state.position[3].z >= 0.0, "tip at z = {:e}", state.position[3].z);
}

#[test]
fn a_panel_pushed_past_the_margin_by_a_correction_is_stopped_by_the_panel_below() {
    // A heavy panel's tip (6) falls at 20 m/s (4 µm per step) onto a small light panel (3–5)
    // 1 µm below it, which lies 1.5 µm above a big panel (0–2) with one corner (3) over it and
    // its centre, where the tip lands, beside it; contact.margin 0.8 µm. The small panel is at
    // rest and farther than the margin from the big one when the list is built, so their pairs
    // are not candidates; the tip's correction then pushes it about 3 µm down within the step,
    // corner 3 through the big panel. The list must be rebuilt inside the step for that push to
    // meet the big panel (without, corner 3 ends the five steps 15 µm below it). Five steps: the
    // corner is still over the big panel.
    let a = 0.03;
    let lift = 1.5e-6;
    let flat = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(a, 0.0, 0.0),
        Vector3::new(0.5 * a, 0.8 * a, 0.0),
        Vector3::new(0.5 * a, 0.02 * a, lift),
        Vector3::new(0.4 * a, -0.1 * a, lift),
        Vector3::new(0.6 * a, -0.1 * a, lift),
        Vector3::new(0.5 * a, -0.06 * a, lift + 1e-6),
        Vector3::new(0.1 * a, -0.06 * a, 0.02),
        Vector3::new(0.9 * a, -0.05 * a, 0.02),
    ];
    let pattern = Pattern {
        initial: flat.clone(),
        folded: flat.clone(),
        flat,
        panels: vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]],
        creases: BTreeMap::new(),
        tucks: Vec::new(),
        symmetries: Vec::new(),
    };
    let (_, mut scene) = vertex_and_panel();
    scene.contact.margin = Some(8e-7);
    scene.solver.t_end = 1e-6;
    let (deepest, _, events, _, state) = throw_in(&pattern, &scene, &[6, 7, 8], Vector3::new(0.0, 0.0, -20.0));
    assert!(events >= 1, "no contact event");
    assert!(deepest <= 1e-9 * a, "penetration {deepest:e} m");
    // Signed distance of particle p above the plane of panel (a, b, c) (upward normal), m.
    let above = |p: usize, [a, b, c]: [usize; 3]| {
        let x = &state.position;
        let n = (x[b] - x[a]).cross(&(x[c] - x[a])).normalize();
        n.dot(&(x[p] - x[a]))
    };
    let d = above(3, [0, 1, 2]);
    assert!(d > 0.0, "small panel's corner 3 {d:e} m above the big panel");
    let d = above(6, [3, 4, 5]);
    assert!(d > 0.0, "tip {d:e} m above the small panel");
}

#[test]
fn a_moving_panel_is_stopped_by_a_vertex() {
    let (deepest, drift, events, _, state) = throw(&[0, 1, 2], Vector3::new(0.0, 0.0, 10.0));
    assert!(events >= 1);
    assert!(deepest <= 1e-9 * 0.03, "penetration {deepest:e} m");
    let tri = [0, 1, 2].map(|p| state.position[p]);
    let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).normalize();
    let d = n.dot(&(state.position[3] - tri[0]));
    assert!(d >= -1e-9 * 0.03, "tip {d:e} m below the panel");
    assert!(drift < 1e-6, "momentum drift {drift:e}"); // rounding of absolute positions
}

/// A held panel (a support) does not move under contact: the vertex alone gives way, by the
/// whole depth. (Contact that moved the held panel by its share, which the support then puts
/// back, would leave the vertex 2 mm inside it.)
#[test]
fn a_vertex_thrown_at_a_held_panel_is_stopped_by_it_alone() {
    let (pattern, mut scene) = vertex_and_panel();
    scene.support.push(origami_fpm::scene::Support {
        particles: vec![0, 1, 2],
    });
    let model = origami_fpm::compile::from_pattern(&pattern, &scene).unwrap();
    let mut state = State::new(&model);
    for p in [3, 4, 5] {
        state.prev_position[p] -= Vector3::new(0.0, 0.0, -10.0) * model.opt.dt;
    }
    let mut watch = PenetrationWatch::new(1, 1e-9 * 0.03);
    run(&model, &mut state, &mut watch).unwrap();
    println!(
        "held panel: {} events, deepest {:.1e} m, tip at z = {:.3e} m",
        state.contact_events, watch.deepest, state.position[3].z
    );
    assert!(state.contact_events >= 1);
    assert!(watch.deepest <= 1e-9 * 0.03, "penetration {:e} m", watch.deepest);
    assert!(
        state.position[3].z >= -1e-9 * 0.03,
        "tip at z = {:e}",
        state.position[3].z
    );
    for p in 0..3 {
        assert_eq!(state.position[p], model.particle_initial[p], "held particle {p} moved");
    }
}

#[test]
fn a_panel_sliding_into_a_coplanar_panel_within_their_plane_is_stopped_at_its_edge() {
    // The folded Resch state's top triangles are coplanar: a vertex moving within the plane of
    // a panel has no coplanarity root to find, and must be stopped by its distance alone.
    let (mut pattern, scene) = vertex_and_panel();
    let a = 0.03;
    for (p, x) in [(3, [0.5, -0.05]), (4, [0.4, -0.3]), (5, [0.6, -0.3])] {
        pattern.flat[p] = Vector3::new(x[0] * a, x[1] * a, 0.0);
    }
    pattern.initial = pattern.flat.clone();
    pattern.folded = pattern.flat.clone();
    let model = origami_fpm::compile::from_pattern(&pattern, &scene).unwrap();
    let h = model.contact.as_ref().expect("auto turns contact on").thickness;
    let mut state = State::new(&model);
    // 10 m/s along +y: the tip reaches the panel's edge y = 0 after 0.15 ms of the 1 ms.
    for p in [3, 4, 5] {
        state.prev_position[p] -= Vector3::new(0.0, 10.0, 0.0) * model.opt.dt;
    }
    /// The smallest distance over the run of the sliding triangle from the panel's edge 0–1
    /// (which it pushes along).
    struct Gap(f64);
    impl Observer for Gap {
        fn observe(&mut self, _: &Model, state: &State, _: &EnergySample) -> Flow {
            let x = &state.position;
            let edge = x[0].y.min(x[1].y);
            for p in [3, 4, 5] {
                assert!(x[p].z.abs() < 1e-12, "particle {p} left the plane");
                self.0 = self.0.min(edge - x[p].y);
            }
            Flow::Continue
        }
    }
    let mut gap = Gap(f64::INFINITY);
    run(&model, &mut state, &mut gap).unwrap();
    assert!(state.contact_events >= 1);
    // The tip reaches the edge, pushes the panel along and is kept the thickness h from it (to
    // the solve's 5%).
    assert!(gap.0 >= 0.95 * h, "tip {:e} m from the edge, h = {h:e} m", gap.0);
    assert!(gap.0 < 2.0 * h, "the tip stopped {:e} m short of the edge", gap.0);
}

#[test]
fn a_panel_falling_flat_touches_with_three_vertices_at_once() {
    // Tilt the small panel level: its three corners reach the big one in the same step.
    let (mut pattern, scene) = vertex_and_panel();
    for p in 3..6 {
        pattern.flat[p].z = 0.002;
    }
    pattern.flat[4].z = 0.0020013; // not exactly level, so it does not land exactly flat
    pattern.flat[5].z = 0.0020027;
    pattern.initial = pattern.flat.clone();
    pattern.folded = pattern.flat.clone();
    let (deepest, _, _, _, state) = throw_in(&pattern, &scene, &[3, 4, 5], Vector3::new(0.0, 0.0, -10.0));
    assert!(deepest <= 1e-9 * 0.03, "penetration {deepest:e}");
    let big = [0, 1, 2].map(|p| state.position[p]);
    let n = (big[1] - big[0]).cross(&(big[2] - big[0])).normalize();
    for p in 3..6 {
        let d = n.dot(&(state.position[p] - big[0]));
        assert!(d >= -1e-9 * 0.03, "corner {p} {d:e} m below the panel");
    }
    assert!(state.contact_events >= 3, "{} events", state.contact_events);
}

#[test]
fn a_vertex_crossing_two_stacked_panels_in_one_step_stays_above_both() {
    // Two parallel panels 1 µm apart; a tip at 10 m/s crosses both within one step.
    let (mut pattern, mut scene) = vertex_and_panel();
    let a = 0.03;
    pattern.flat.extend([
        Vector3::new(0.0, 0.0, 1e-6),
        Vector3::new(a, 0.0, 1e-6),
        Vector3::new(0.5 * a, 0.8 * a, 1e-6),
    ]);
    pattern.flat[3].z = 3e-6;
    pattern.panels.push([6, 7, 8]);
    pattern.initial = pattern.flat.clone();
    pattern.folded = pattern.flat.clone();
    scene.solver.dt = 5e-7.into(); // 5 µm per step: from 3 µm above, through both panels at once
    scene.solver.sample_interval = 5e-7;
    scene.solver.t_end = 1e-5;
    let model = origami_fpm::compile::from_pattern(&pattern, &scene).unwrap();
    let mut state = State::new(&model);
    for p in 3..6 {
        state.prev_position[p].z += 10.0 * model.opt.dt;
    }
    let mut watch = PenetrationWatch::new(1, 1e-9 * a);
    run(&model, &mut state, &mut watch).unwrap();
    assert!(watch.deepest <= 1e-9 * a, "penetration {:e}", watch.deepest);
    let top = [6, 7, 8].map(|p| state.position[p]);
    let n = (top[1] - top[0]).cross(&(top[2] - top[0])).normalize();
    assert!(
        n.dot(&(state.position[3] - top[0])) >= -1e-9 * a,
        "tip went through the upper panel"
    );
}
