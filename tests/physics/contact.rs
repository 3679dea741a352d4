//! Contact (paper §3.3): panels never pass through each other. Penetrations are measured by
//! the independent check of `intersection.rs`, not by the contact code.

use crate::common::{resch, resch_paper, simple_fold};
use crate::intersection::penetrations;
use nalgebra::Vector3;
use origami_fpm::analysis::crease_angles;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::analysis::symmetry::{symmetry_deviation, symmetry_deviations};
use origami_fpm::contact::ContactMode;
use origami_fpm::io::scene::BarMode;
use origami_fpm::pattern::{CreaseKind, Pattern};
use origami_fpm::{run, Flow, Model, NoObserver, Observer, Scene, State, StopReason};
use std::collections::BTreeMap;

/// Diagnostic: which edges of panels a and b pass through the other, and where everything is.
fn explain(model: &Model, state: &State, a: usize, b: usize, tol: f64) {
    let x = &state.position;
    for (p, q) in [(a, b), (b, a)] {
        let tri = model.panel_nodes[q].map(|v| x[v as usize]);
        for k in 0..3 {
            let (u, v) = (model.panel_nodes[p][k], model.panel_nodes[p][(k + 1) % 3]);
            let d = crate::intersection::segment_through_triangle(&x[u as usize], &x[v as usize], &tri, tol);
            if d > 0.0 {
                println!(
                    "    edge {u}-{v} of panel {p} through panel {q} {:?}: depth {d:.3e}",
                    model.panel_nodes[q]
                );
            }
        }
    }
    for v in model.panel_nodes[a].iter().chain(&model.panel_nodes[b]) {
        let y = x[*v as usize] * 1e3;
        println!("    particle {v}: now ({:.4}, {:.4}, {:.4}) mm", y.x, y.y, y.z);
    }
}

/// The diagnostic's env setting `name`, parsed (unset or unparsable: None).
fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Runs the independent penetration check every `every` samples; keeps the deepest.
struct Watch {
    /// First penetration seen: (time, panels).
    first: Option<(f64, (usize, usize))>,
    /// With `TRACK_D3`: the last decade (from 1e-9 rad) the D3 deviation of the crease angles
    /// passed, and when; each new decade is printed as it is passed.
    asym: Option<(f64, f64)>,
    /// Env `TRACK_D3` set.
    track_d3: bool,
    /// Env `TRACE_PANELS="A,B,T0,T1"`: print panel B's corners' distances from panel A's plane
    /// and both panels' corners while T0·1e-4 s ≤ t ≤ T1·1e-4 s.
    trace: Option<[usize; 4]>,
    every: u64,
    seen: u64,
    frames: u64,
    deepest: f64,
    /// Panels (or crease twice) of the deepest penetration.
    worst: (usize, usize),
    tol: f64,
}

impl Watch {
    fn new(every: u64, tol: f64) -> Watch {
        Watch {
            first: None,
            asym: None,
            track_d3: std::env::var_os("TRACK_D3").is_some(),
            trace: std::env::var("TRACE_PANELS").ok().map(|spec| {
                let ids: Vec<usize> = spec.split(',').filter_map(|v| v.parse().ok()).collect();
                ids.try_into()
                    .expect("TRACE_PANELS=\"A,B,T0,T1\": two panels, two times in 1e-4 s")
            }),
            every,
            seen: 0,
            frames: 0,
            deepest: 0.0,
            worst: (0, 0),
            tol,
        }
    }
}

impl Observer for Watch {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        self.seen += 1;
        if self.seen % self.every == 0 {
            self.frames += 1;
        }
        if self.track_d3 {
            let d = symmetry_deviation(model, &state.crease_theta);
            let next = self.asym.map_or(1e-9, |(_, a)| a * 10.0);
            if d > next && next < 1.0 {
                println!("  D3 {d:.2e} at t={:.4}", state.time);
                self.asym = Some((state.time, next));
            }
        }
        if let Some(ids) = self.trace {
            let (t0, t1) = (ids[2] as f64 * 1e-4, ids[3] as f64 * 1e-4);
            if state.time >= t0 && state.time <= t1 {
                let x = &state.position;
                let (pa, pb) = (model.panel_nodes[ids[0]], model.panel_nodes[ids[1]]);
                let tri = |n: [u32; 3]| n.map(|v| x[v as usize]);
                let ta = tri(pa);
                let nrm = (ta[1] - ta[0]).cross(&(ta[2] - ta[0])).normalize();
                let dist: Vec<String> = pb
                    .iter()
                    .map(|&v| format!("{v}:{:+.3e}", nrm.dot(&(x[v as usize] - ta[0]))))
                    .collect();
                let pts: Vec<String> = pa
                    .iter()
                    .chain(&pb)
                    .map(|&v| {
                        let y = x[v as usize] * 1e3;
                        format!("{v}({:.3},{:.3},{:.3})", y.x, y.y, y.z)
                    })
                    .collect();
                println!(
                    "  t={:.5} B-from-A-plane {} | {}",
                    state.time,
                    dist.join(" "),
                    pts.join(" ")
                );
            }
        }
        if self.seen % self.every == 0 {
            for p in penetrations(model, state, self.tol) {
                if self.first.is_none() {
                    explain(model, state, p.a, p.b, self.tol);
                }
                self.first.get_or_insert((state.time, (p.a, p.b)));
                if p.depth > self.deepest {
                    self.deepest = p.depth;
                    self.worst = (p.a, p.b);
                }
            }
        }
        Flow::Continue
    }
}

#[test]
fn a_fold_driven_past_zero_stops_at_contact_and_settles() {
    // Neutral angle −30°: the spring drives the fold closed and beyond.
    let mut scene = simple_fold(60.0, -30.0);
    scene.contact.mode = ContactMode::Auto;
    scene.solver.t_end = 40.0;
    scene.solver.sample_interval = 1e-3;
    let side = scene.pattern.side;
    let model = Model::build(&scene).unwrap();
    let cm = model.contact.as_ref().expect("auto turns the hinge layer on");
    assert!(cm.hinge && !cm.vertex_panel, "two panels need only the hinge layer");
    let mut state = State::new(&model);
    let mut watch = Watch::new(1, 1e-9 * side);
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
    // (single) event takes one more pass, the one that finds nothing left (2 of 1.86 million
    // needed a third). With a row per wing tip, each asking for half its depth, the rows
    // removed half the depth per solve and a hinge took 4-5 passes.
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

/// Σ m·(x_n − x_{n−1})/Δt: the half-step momentum, which the scheme conserves exactly when
/// all forces come in pairs.
fn momentum(model: &Model, state: &State) -> Vector3<f64> {
    (state.position.iter().zip(&state.prev_position))
        .zip(&model.particle_mass)
        .map(|((x, y), m)| (x - y) * (*m / model.opt.dt))
        .sum()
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
    let model = Model::from_pattern(pattern, scene).unwrap();
    let cm = model.contact.as_ref().expect("auto turns contact on");
    assert!(cm.vertex_panel && !cm.hinge);
    let mut state = State::new(&model);
    for &p in moving {
        state.prev_position[p] -= v * model.opt.dt;
    }
    let mut watch = Watch::new(1, 1e-9 * 0.03);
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
    // pairs within the margin at the start of the step lost it: the tip ended 1 mm below).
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
/// whole depth. (Contact that moved the held panel by its share, which the support then put
/// back, left the vertex 2 mm inside it.)
#[test]
fn a_vertex_thrown_at_a_held_panel_is_stopped_by_it_alone() {
    let (pattern, mut scene) = vertex_and_panel();
    scene.support.push(origami_fpm::io::scene::Support {
        particles: vec![0, 1, 2],
    });
    let model = Model::from_pattern(&pattern, &scene).unwrap();
    let mut state = State::new(&model);
    for p in [3, 4, 5] {
        state.prev_position[p] -= Vector3::new(0.0, 0.0, -10.0) * model.opt.dt;
    }
    let mut watch = Watch::new(1, 1e-9 * 0.03);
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
    let model = Model::from_pattern(&pattern, &scene).unwrap();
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
    let model = Model::from_pattern(&pattern, &scene).unwrap();
    let mut state = State::new(&model);
    for p in 3..6 {
        state.prev_position[p].z += 10.0 * model.opt.dt;
    }
    let mut watch = Watch::new(1, 1e-9 * a);
    run(&model, &mut state, &mut watch).unwrap();
    assert!(watch.deepest <= 1e-9 * a, "penetration {:e}", watch.deepest);
    let top = [6, 7, 8].map(|p| state.position[p]);
    let n = (top[1] - top[0]).cross(&(top[2] - top[0])).normalize();
    assert!(
        n.dot(&(state.position[3] - top[0])) >= -1e-9 * a,
        "tip went through the upper panel"
    );
}

/// The deepest penetration the independent check finds in a state, m (0 if none).
fn deepest_now(model: &Model, state: &State, tol: f64) -> f64 {
    penetrations(model, state, tol)
        .iter()
        .map(|p| p.depth)
        .fold(0.0, f64::max)
}

/// What an unfolding with contact left: the deepest penetration over the checked frames and at
/// the end (m), the D3 deviation of the final crease angles (rad), frames checked, contact
/// events, and whether every Y crease opened beyond 0.5 rad.
struct Unfolded {
    deepest: f64,
    sym: f64,
    frames: u64,
    events: u64,
    y_opened: bool,
}

/// Unfolds the `loops`-loop pattern in the paper's regime for 30 s with contact on, checking
/// every `every`-th sample with the independent test.
fn unfold_papers_regime(loops: u32, neutral: f64, every: u64) -> Unfolded {
    let mut scene = resch_paper(loops);
    scene.contact.mode = ContactMode::Auto;
    scene.creases.neutral_angle_deg = neutral;
    scene.solver.t_end = 30.0;
    let model = Model::build(&scene).unwrap();
    let mut state = State::new(&model);
    let tol = 1e-9 * scene.pattern.side;
    let mut watch = Watch::new(every, tol);
    run(&model, &mut state, &mut watch).unwrap();
    let theta = crease_angles(&model, &state);
    Unfolded {
        deepest: watch.deepest.max(deepest_now(&model, &state, tol)),
        sym: symmetry_deviation(&model, &theta),
        frames: watch.frames,
        events: state.contact_events,
        y_opened: (0..model.creases())
            .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
            .all(|c| theta[c] > 0.5),
    }
}

#[test]
fn three_loops_unfold_without_penetration_in_the_papers_regime() {
    for neutral in [60.0, 104.05, 120.0] {
        let u = unfold_papers_regime(3, neutral, 20);
        eprintln!(
            "3 loops, thetaN {neutral}, paper's regime: deepest {:.2e} m, D3 {:.2e} rad",
            u.deepest, u.sym
        );
        assert!(u.frames >= 100, "{} frames checked", u.frames);
        assert!(u.events > 0, "contact never acted");
        assert!(u.y_opened, "thetaN {neutral}: a Y crease did not open");
        assert_eq!(u.deepest, 0.0, "thetaN {neutral}: penetration {:e} m", u.deepest);
        assert!(u.sym < 1e-6, "thetaN {neutral}: D3 deviation {:e} rad", u.sym);
    }
}

/// The 4- and 6-loop patterns in the paper's regime: no penetration on any checked frame, and
/// D3-symmetric final shapes. Their boundary top triangles start coplanar with nearly
/// coincident free edges, and fins' corners start a few µm from other panels' corners: while
/// contact remembered which side of a panel each vertex belonged on, those corners passed each
/// other where inside-or-beside was left to rounding, and 6 loops ended up to 1.8 rad from
/// symmetric. With `symmetric` false the D3 deviation is printed, not asserted.
fn larger_patterns_unfold_without_penetration(loops: u32, every: u64, symmetric: bool) {
    for neutral in [60.0, 104.05, 120.0] {
        let u = unfold_papers_regime(loops, neutral, every);
        eprintln!(
            "{loops} loops, thetaN {neutral}, paper's regime: {} frames, deepest {:.2e} m, {} contact events, D3 {:.2e} rad",
            u.frames, u.deepest, u.events, u.sym
        );
        assert!(u.frames >= 100, "{} frames checked", u.frames);
        assert!(u.events > 1000, "contact acted");
        assert_eq!(u.deepest, 0.0, "thetaN {neutral}: penetration {:e} m", u.deepest);
        if symmetric {
            assert!(u.sym < 1e-6, "thetaN {neutral}: D3 deviation {:e} rad", u.sym);
        }
    }
}

#[test]
fn four_loops_unfold_without_penetration_in_the_papers_regime() {
    larger_patterns_unfold_without_penetration(4, 10, true);
}

#[test]
fn six_loops_unfold_without_penetration_in_the_papers_regime() {
    larger_patterns_unfold_without_penetration(6, 20, true);
}

/// 8 loops in the paper's regime: no penetration on any checked frame. D3 symmetry is not
/// asserted: at 8 loops it holds to 1e-6 rad in some runs and not in others that differ only by
/// rounding (docs/contact.md, "How robust the D3 figures are"). Nor that every Y crease opened: at 60°
/// 399 of the 507 stay below 0.5 rad at 30 s, with contact or without (scratch run).
#[test]
fn eight_loops_unfold_without_penetration_in_the_papers_regime() {
    larger_patterns_unfold_without_penetration(8, 25, false);
}

/// Smallest tracked crease angle seen over a run, rad.
struct LowestAngle(f64);

impl Observer for LowestAngle {
    fn observe(&mut self, _: &Model, state: &State, _: &EnergySample) -> Flow {
        self.0 = state.crease_theta.iter().cloned().fold(self.0, f64::min);
        Flow::Continue
    }
}

#[test]
fn with_one_pass_per_step_impact_zones_take_over_and_leave_no_penetration() {
    // contact.max_passes = 1: every step whose first correction leaves a contact falls back on
    // rigid impact zones, which must still leave no penetration and book their (inelastic)
    // work in the energy balance. The ballistic 3-loop unfolding at 120°: in the paper's
    // regime one pass nearly always suffices (1 zone step in 5 s on 3 and 4 loops). Its shape
    // 20 ms in is not D3-symmetric with any number of passes (0.12 rad with the default
    // 2000, scratch run), so symmetry is not asserted here.
    let mut scene = resch(3);
    scene.contact.mode = ContactMode::Auto;
    scene.contact.max_passes = Some(1);
    scene.creases.neutral_angle_deg = 120.0;
    scene.solver.t_end = 0.02;
    scene.solver.sample_interval = 1e-4;
    let model = Model::build(&scene).unwrap();
    let mut state = State::new(&model);
    let tol = 1e-9 * scene.pattern.side;
    let mut watch = Watch::new(2, tol);
    let report = run(&model, &mut state, &mut watch).unwrap();
    let sym = symmetry_deviation(&model, &crease_angles(&model, &state));
    eprintln!(
        "max_passes 1: {} zone steps of {}, {} frames, deepest {:.2e} m, D3 {sym:.2e} rad, balance {:.2e}",
        state.contact_zone_steps,
        report.steps,
        watch.frames,
        watch.deepest,
        report.energy.balance_error()
    );
    assert!(
        state.contact_zone_steps > 100,
        "{} zone steps",
        state.contact_zone_steps
    );
    assert_eq!(state.contact_unresolved_steps, 0);
    assert!(watch.frames >= 100);
    assert_eq!(watch.deepest.max(deepest_now(&model, &state, tol)), 0.0);
    assert!(report.energy.balance_error() < 5e-3);
}

#[test]
fn hinged_panels_never_pass_through_each_other_with_physical_masses() {
    // The ballistic 3-loop unfolding slams fins shut; without contact a Y crease passes
    // through 0 by tens of degrees.
    let lowest = |mode: ContactMode| {
        let mut scene = resch(3);
        scene.solver.t_end = 0.25;
        scene.solver.sample_interval = 1e-4;
        scene.contact.mode = mode;
        let model = Model::build(&scene).unwrap();
        let mut state = State::new(&model);
        let mut watch = LowestAngle(f64::INFINITY);
        run(&model, &mut state, &mut watch).unwrap();
        watch.0
    };
    let without = lowest(ContactMode::Off);
    let with = lowest(ContactMode::Auto);
    eprintln!(
        "lowest crease angle: {:.3}° without contact, {:.3e}° with",
        without.to_degrees(),
        with.to_degrees()
    );
    assert!(without < -10f64.to_radians(), "without contact: {without}");
    assert!(with >= -1e-9, "with contact a crease reached {with:e} rad");
}

/// The ballistic unfolding with physical masses, the hard case for contact: mirror-image
/// boundary top triangles that share a vertex swing into each other, corners meeting their
/// mirror images within one 5 µs step. No penetration on any checked frame or at the end over
/// 0.1 s, no step left unresolved, the energy balance holds.
fn unfold_with_physical_masses(loop_counts: &[u32]) {
    for &loops in loop_counts {
        for neutral in [60.0, 104.05, 120.0] {
            let mut scene = resch(loops);
            scene.contact.mode = ContactMode::Auto;
            scene.creases.neutral_angle_deg = neutral;
            scene.solver.t_end = 0.1;
            scene.solver.sample_interval = 1e-4;
            let model = Model::build(&scene).unwrap();
            let mut state = State::new(&model);
            let tol = 1e-9 * scene.pattern.side;
            let mut watch = Watch::new(5, tol);
            let report = run(&model, &mut state, &mut watch).unwrap();
            let deepest = watch.deepest.max(deepest_now(&model, &state, tol));
            eprintln!(
                "{loops} loops, thetaN {neutral}, physical masses: {} frames, deepest {deepest:.2e} m, {} events, balance {:.2e}",
                watch.frames,
                state.contact_events,
                report.energy.balance_error()
            );
            assert!(watch.frames >= 190, "{} frames checked", watch.frames);
            assert!(state.contact_events > 1000, "contact acted");
            assert_eq!(
                deepest, 0.0,
                "{loops} loops, thetaN {neutral}: penetration {deepest:e} m"
            );
            assert_eq!(state.contact_unresolved_steps, 0);
            assert!(
                report.energy.balance_error() < 5e-3,
                "balance {:e}",
                report.energy.balance_error()
            );
        }
    }
}

#[test]
fn three_and_four_loops_unfold_without_penetration_with_physical_masses() {
    unfold_with_physical_masses(&[3, 4]);
}

#[test]
fn six_and_eight_loops_unfold_without_penetration_with_physical_masses() {
    unfold_with_physical_masses(&[6, 8]);
}

#[test]
fn auto_follows_its_rule() {
    let mut scene = simple_fold(1.0, 104.05);
    assert!(
        Model::build(&scene).unwrap().contact.is_none(),
        "a simple fold opening to 104° cannot close"
    );
    scene.contact.mode = ContactMode::On;
    let m = Model::build(&scene).unwrap();
    assert!(m.contact.as_ref().is_some_and(|c| c.hinge && !c.vertex_panel));
    let mut r = resch(2);
    r.contact.mode = ContactMode::Off;
    assert!(Model::build(&r).unwrap().contact.is_none());
    r.contact.mode = ContactMode::Auto;
    let c = Model::build(&r).unwrap().contact.unwrap();
    assert!(c.hinge && c.vertex_panel);
    r.contact.vertex_panel = Some(false);
    let c = Model::build(&r).unwrap().contact.unwrap();
    assert!(c.hinge && !c.vertex_panel);
}

/// The triggers only skip pairs and hinges that provably stay clear: visiting every pair in
/// every first pass, and in later passes every pair of a moved particle not found clear (no
/// trigger slack), and evaluating every hinge within a quarter turn of closing, gives bitwise
/// the same trajectory (4 loops at 104.05°, physical masses, 2000 steps of the contact-heavy
/// start, with pairs in both trigger tiers and pairs resting on their separating planes, many
/// of which later fail their plane and are checked in full), while the hinge triggers skip
/// many evaluations.
#[test]
fn the_first_pass_triggers_skip_only_pairs_that_cannot_be_events() {
    use origami_fpm::forces::Workspace;
    use origami_fpm::integrator::step;
    let mut scene = resch(4);
    scene.creases.neutral_angle_deg = 104.05;
    scene.contact.mode = ContactMode::On;
    let model = Model::build(&scene).unwrap();
    let go = |exhaustive: bool| {
        let mut ws = Workspace::new(&model);
        ws.contact.as_mut().unwrap().exhaustive = exhaustive;
        let mut state = State::new(&model);
        // The most vertex–panel and edge–edge pairs seen in the near and in the far tier, and
        // resting on their planes.
        let mut tiers = [[0usize; 2]; 2];
        let mut resting = [0usize; 2];
        for _ in 0..2000 {
            step(&model, &mut state, &mut ws);
            let list = &ws.contact.as_ref().unwrap().list;
            for (most, rest) in resting.iter_mut().zip(&list.resting) {
                *most = (*most).max(rest.len());
            }
            let len = [list.candidates.len(), list.edge_candidates.len()];
            let far = [0, 1].map(|kind| (0..len[kind]).filter(|&k| list.is_far(kind == 1, k as u32)).count());
            for kind in 0..2 {
                tiers[kind][0] = tiers[kind][0].max(len[kind] - far[kind]);
                tiers[kind][1] = tiers[kind][1].max(far[kind]);
            }
        }
        let cw = ws.contact.as_ref().unwrap();
        (state, (tiers, resting, cw.rest_wakes), cw.hinge_checks)
    };
    let ((gated, (tiers, resting, wakes), checks), (all, (_, all_resting, _), all_checks)) = (go(false), go(true));
    // The hinge triggers skip evaluations of the creases within a quarter turn of closing: about
    // half in this ballistic start (136 356 of 282 447), 99% in the quiet middle of the 8-loop
    // paper-regime run (4 of 735 per step).
    assert!(
        10 * checks < 6 * all_checks,
        "hinge gaps evaluated: {checks} against {all_checks}"
    );
    assert!(
        tiers.iter().flatten().all(|&n| n > 100),
        "most near and far pairs (vertex-panel, edge-edge): {tiers:?}"
    );
    assert!(
        resting.iter().all(|&n| n > 100) && wakes > 1000 && all_resting == [0, 0],
        "most resting pairs (vertex-panel, edge-edge) {resting:?} ({all_resting:?} visiting all), {wakes} woken"
    );
    assert!(gated.contact_events > 1000, "{} events", gated.contact_events);
    assert_eq!(gated.contact_events, all.contact_events);
    assert_eq!(gated.contact_passes, all.contact_passes);
    let same = gated
        .position
        .iter()
        .zip(&all.position)
        .all(|(a, b)| a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(same, "positions differ");
}

/// Locked tucks tie their coincident corners into one point: the contact layer pairs tied
/// particles as one, so no pair is made of features that meet at a tie (such a pair starts at
/// distance 0, with no normal, and every pass would find it again: 2000 passes per step before).
/// 4 loops at 120°, AD axis locked, paper's regime, 1 s.
#[test]
fn tied_corners_of_locked_tucks_are_not_paired_and_their_steps_converge() {
    use origami_fpm::io::scene::CreaseGroup;
    use origami_fpm::model::selection::{OneOrMany, TuckSelection};
    let mut scene = resch_paper(4);
    scene.creases.neutral_angle_deg = 120.0;
    scene.contact.mode = ContactMode::On;
    scene.crease_group.push(CreaseGroup {
        select: TuckSelection {
            axis: Some(OneOrMany::One("AD".into())),
            ..TuckSelection::default()
        },
        lock: true,
        ..CreaseGroup::default()
    });
    scene.solver.t_end = 1.0;
    let model = Model::build(&scene).unwrap();
    let cm = model.contact.as_ref().unwrap();
    let c = model.constraints.as_ref().unwrap();
    let tied = c.tied.len();
    let grouped = (0..model.particles()).filter(|&p| cm.tie_rep[p] as usize != p).count();
    assert_eq!(
        grouped,
        tied - 7,
        "7 tie groups: all but one particle of each pair as another"
    );
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut origami_fpm::NoObserver).unwrap();
    let per_step = state.contact_passes as f64 / report.steps as f64;
    println!(
        "locked AD, contact on: {} steps, {per_step:.2} passes per step, {} events, zone steps {}, balance {:.2e}",
        report.steps,
        state.contact_events,
        state.contact_zone_steps,
        report.energy.balance_error()
    );
    assert!(per_step < 10.0, "{per_step} passes per step");
    assert_eq!(state.contact_zone_steps, 0);
    assert_eq!(state.contact_unresolved_steps, 0);
    assert!(report.energy.balance_error() < 5e-3);
}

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
        let model = Model::build(&scene).unwrap();
        let mut state = State::new(&model);
        let tol = 1e-9 * scene.pattern.side;
        let mut watch = Watch::new(every, tol);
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
        let off = (0..model.creases())
            .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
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
/// that corrected only its own events used to break the last pass's again (1 428, 714,
/// 1 428, … events) until the passes ran out and the rigid impact zones took over (208 passes
/// and 4 zone steps in the first 10 steps). The next pass keeps the last one's events as
/// inequalities: the passes converge (41 in the same steps), with no zone step, no
/// penetration, and the energy balance held.
#[test]
fn rigid_bars_with_contact_converge_without_impact_zones_on_8_loops() {
    let mut scene = resch_paper(8);
    scene.contact.mode = ContactMode::Auto;
    scene.solver.bars = BarMode::Rigid;
    scene.solver.dt = 2e-2.into();
    scene.solver.t_end = 0.2;
    let model = Model::build(&scene).unwrap();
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

/// Diagnostic, not part of the suite: `CONTACT_CASES="8:paper:60 4:physical:120" cargo test
/// --release contact_matrix_report -- --ignored --nocapture` prints, per case, the deepest
/// penetration the independent check finds on sampled frames and at the end, the D3 deviation,
/// contact events and wall time.
#[test]
#[ignore]
fn contact_matrix_report() {
    let cases = std::env::var("CONTACT_CASES").unwrap_or_default();
    for case in cases.split_whitespace() {
        let f: Vec<&str> = case.split(':').collect();
        let loops: u32 = f[0].parse().unwrap();
        let neutral: f64 = f[2].parse().unwrap();
        let mut scene = if f[1] == "paper" {
            resch_paper(loops)
        } else {
            resch(loops)
        };
        if f[1] != "paper" {
            scene.solver.t_end = f.get(3).map_or(0.1, |t| t.parse().unwrap());
            scene.solver.sample_interval = env("SAMPLE").unwrap_or(1e-4);
        } else {
            scene.solver.t_end = f.get(3).map_or(60.0, |t| t.parse().unwrap());
            if std::env::var_os("TRACK_D3").is_some() {
                scene.solver.sample_interval = 1e-3;
            }
        }
        scene.contact.mode = if std::env::var_os("CONTACT_OFF").is_some() {
            ContactMode::Off
        } else {
            ContactMode::Auto
        };
        scene.creases.neutral_angle_deg = neutral;
        scene.contact.max_passes = env("MAX_PASSES");
        // THICKNESS and MARGIN as fractions of the shortest bar (side / √3).
        scene.contact.thickness = env::<f64>("THICKNESS").map(|f| f * scene.pattern.side / 3f64.sqrt());
        scene.contact.margin = env::<f64>("MARGIN").map(|f| f * scene.pattern.side / 3f64.sqrt());
        if let Some(o) = env("OPENING") {
            scene.pattern.opening_deg = Some(o);
        }
        if let Some(dt) = env::<f64>("DT") {
            scene.solver.dt = dt.into();
        }
        let model = Model::build(&scene).unwrap();
        let mut state = State::new(&model);
        let side = scene.pattern.side;
        let every = env("WATCH_EVERY").unwrap_or(5);
        let mut watch = Watch::new(every, 1e-9 * side);
        let started = std::time::Instant::now();
        let report = run(&model, &mut state, &mut watch).unwrap();
        let wall = started.elapsed().as_secs_f64();
        if let Some(i) = &report.instability {
            println!("  unstable: {} {}", i.element, i.what);
        }
        let end = deepest_now(&model, &state, 1e-9 * side);
        let theta = crease_angles(&model, &state);
        let per_generator = symmetry_deviations(&model, &theta);
        println!(
            "{case}: {:?} t={:.3} steps={} wall={wall:.1}s ({:.0} us/step) frames={} deepest={:.2e} at {:?} end={end:.2e} \
             events={} passes={} zones={} unresolved={} residual={:.1e} D3={:.1e} (rotation, mirror: {}) balance={:.2e}",
            report.stop_reason,
            report.sim_time,
            report.steps,
            1e6 * wall / report.steps as f64,
            watch.frames,
            watch.deepest,
            watch.worst,
            state.contact_events,
            state.contact_passes,
            state.contact_zone_steps,
            state.contact_unresolved_steps,
            state.contact_max_penetration,
            per_generator.iter().cloned().fold(0.0, f64::max),
            per_generator
                .iter()
                .map(|d| format!("{d:.1e}"))
                .collect::<Vec<_>>()
                .join(", "),
            report.energy.balance_error()
        );
        if let Some((t, d)) = watch.asym {
            println!("  D3 deviation last passed {d:.0e} rad at t={t:.3}");
        }
        if let Some((t, (a, b))) = watch.first {
            let tucks = origami_fpm::io::mesh::panel_tucks(&model);
            let na = model.panel_nodes[a];
            let nb = model.panel_nodes[b];
            let shared: Vec<u32> = na.iter().filter(|v| nb.contains(v)).copied().collect();
            let x0 = &model.particle_initial;
            let normal = |n: [u32; 3]| {
                let [p, q, r] = n.map(|v| x0[v as usize]);
                (q - p).cross(&(r - p)).normalize()
            };
            let coincident: Vec<(u32, u32)> = na
                .iter()
                .flat_map(|&u| nb.iter().map(move |&v| (u, v)))
                .filter(|&(u, v)| u != v && (x0[u as usize] - x0[v as usize]).norm() < 1e-9)
                .collect();
            println!(
                "  first at t={t:.3}: panels {a} {na:?} (tuck {:?}) and {b} {nb:?} (tuck {:?}); shared {shared:?}; \
                 start normals dot {:.3}; coincident start vertices {coincident:?}; start z {:?} / {:?}",
                tucks[a],
                tucks[b],
                normal(na).dot(&normal(nb)),
                na.map(|v| x0[v as usize].z),
                nb.map(|v| x0[v as usize].z),
            );
            for v in na.iter().chain(&nb) {
                let x = x0[*v as usize] * 1e3;
                println!("    particle {v}: start ({:.4}, {:.4}, {:.4}) mm", x.x, x.y, x.z);
            }
        }
    }
}

/// The contact thickness must be far below the distance between any two features that share
/// no particle at the start (every step must start with them at least h apart): in the folded
/// Resch state the closest such pairs are the corners that coincide in the ideal folded state,
/// which the opening sets 5.24 µm apart, against the default h = 1e-6 of the shortest bar
/// (17 nm).
#[test]
fn the_folded_resch_states_closest_separate_features_are_far_beyond_the_contact_thickness() {
    use origami_fpm::contact::narrow_phase::{closest_point, segment_closest};
    for loops in [3u32, 8] {
        let mut scene = resch(loops);
        scene.contact.mode = ContactMode::On;
        let model = Model::build(&scene).unwrap();
        let h = model.contact.as_ref().unwrap().thickness;
        let state = State::new(&model);
        let x = &state.position;
        let mut vt: Vec<f64> = Vec::new();
        for tri in &model.panel_nodes {
            for v in 0..model.particles() as u32 {
                if tri.contains(&v) {
                    continue;
                }
                let [a, b, c] = tri.map(|p| x[p as usize]);
                let (_, cp) = closest_point(&x[v as usize], &a, &b, &c);
                vt.push((x[v as usize] - cp).norm());
            }
        }
        let mut ee: Vec<f64> = Vec::new();
        for (i, e) in model.bar_nodes.iter().enumerate() {
            for f in &model.bar_nodes[i + 1..] {
                if e.iter().any(|p| f.contains(p)) {
                    continue;
                }
                let [p0, p1, q0, q1] = [e[0], e[1], f[0], f[1]].map(|p| x[p as usize]);
                ee.push(segment_closest(&p0, &p1, &q0, &q1).2);
            }
        }
        vt.sort_by(f64::total_cmp);
        ee.sort_by(f64::total_cmp);
        let shortest = model.bar_rest_length.iter().copied().fold(f64::INFINITY, f64::min);
        eprintln!(
            "{loops} loops: shortest bar {shortest:.3e} m, h {h:.3e} m; closest vertex-panel {:.4e} m, edge-edge {:.4e} m",
            vt[0], ee[0]
        );
        assert!(vt[0] > 300.0 * h && ee[0] > 300.0 * h, "h = {h:e} m");
        assert!((vt[0] - 5.236e-6).abs() < 1e-9, "{}", vt[0]);
    }
}

/// Rigid bars that cannot make room for a contact (4 loops at 120°, Δt = 20 ms, the AD locks
/// released at t = 0, which leaves creases held at 0°): every step runs out of its rounds of
/// contact and projection and ends with the bars strained (1.9e-6 to 3.4e-4 over the first 8
/// steps, 0.3–1 s each). The run stops after 10 such steps in a row with an error that names a
/// bar and says to use elastic bars, instead of crawling on with a drifting energy balance.
#[test]
fn rigid_bars_that_cannot_make_room_for_contact_stop_with_a_clear_error() {
    use origami_fpm::io::scene::CreaseGroup;
    use origami_fpm::model::selection::{OneOrMany, TuckSelection};
    let mut scene = resch_paper(4);
    scene.contact.mode = ContactMode::Auto;
    scene.creases.neutral_angle_deg = 120.0;
    scene.solver.bars = BarMode::Rigid;
    scene.solver.dt = 2e-2.into();
    scene.solver.t_end = 2.0;
    scene.crease_group.push(CreaseGroup {
        select: TuckSelection {
            axis: Some(OneOrMany::One("AD".into())),
            ..TuckSelection::default()
        },
        lock: true,
        release_at: Some(0.0),
        ..CreaseGroup::default()
    });
    let model = Model::build(&scene).unwrap();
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
