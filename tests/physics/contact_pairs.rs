//! Which features contact pairs and checks: the `auto` rule for its layers, the contact
//! thickness against the folded state's closest separate features, the triggers that skip only
//! pairs and hinges that stay clear (bitwise the same trajectory as visiting all), and tied
//! corners of locked tucks paired as one.

use crate::support::{axis_ad_lock, resch, resch_paper, simple_fold};
use origami_fpm::model::ContactMode;
use origami_fpm::{run, State};

#[test]
fn auto_follows_its_rule() {
    let mut scene = simple_fold(1.0, 104.05);
    assert!(
        origami_fpm::compile(&scene).unwrap().contact.is_none(),
        "a simple fold opening to 104° cannot close"
    );
    scene.contact.mode = ContactMode::On;
    let m = origami_fpm::compile(&scene).unwrap();
    assert!(m.contact.as_ref().is_some_and(|c| c.hinge && !c.vertex_panel));
    let mut r = resch(2);
    r.contact.mode = ContactMode::Off;
    assert!(origami_fpm::compile(&r).unwrap().contact.is_none());
    r.contact.mode = ContactMode::Auto;
    let c = origami_fpm::compile(&r).unwrap().contact.unwrap();
    assert!(c.hinge && c.vertex_panel);
    r.contact.vertex_panel = Some(false);
    let c = origami_fpm::compile(&r).unwrap().contact.unwrap();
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
    use origami_fpm::contact::broad_phase::TIERS;
    use origami_fpm::integrator::step;
    use origami_fpm::integrator::Workspace;
    let mut scene = resch(4);
    scene.creases.neutral_angle_deg = 104.05;
    scene.contact.mode = ContactMode::On;
    let model = origami_fpm::compile(&scene).unwrap();
    let go = |exhaustive: bool| {
        let mut ws = Workspace::new(&model);
        ws.contact.as_mut().unwrap().exhaustive = exhaustive;
        let mut state = State::new(&model);
        // The most vertex–panel and edge–edge pairs seen in each trigger tier (near, then the
        // far ones), and resting on their planes.
        let mut tiers = [[0usize; TIERS]; 2];
        let mut resting = [0usize; 2];
        for _ in 0..2000 {
            step(&model, &mut state, &mut ws);
            let list = &ws.contact.as_ref().unwrap().list;
            for (most, rest) in resting.iter_mut().zip(&list.resting) {
                *most = (*most).max(rest.len());
            }
            let len = [list.candidates.len(), list.edge_candidates.len()];
            for (kind, most) in tiers.iter_mut().enumerate() {
                let mut count = [0usize; TIERS];
                for k in 0..len[kind] {
                    if let Some(tier) = list.trigger_tier(kind == 1, k as u32) {
                        count[tier] += 1;
                    }
                }
                for (m, c) in most.iter_mut().zip(count) {
                    *m = (*m).max(c);
                }
            }
        }
        let cw = ws.contact.as_ref().unwrap();
        (state, (tiers, resting, cw.rest_wakes), cw.hinge_checks)
    };
    let ((gated, (tiers, resting, wakes), checks), (all, (_, all_resting, _), all_checks)) = (go(false), go(true));
    eprintln!(
        "triggers, 4 loops, 2000 steps: {} events, {} passes; hinge gaps evaluated {checks} against {all_checks}; \
         most pairs per tier {tiers:?}; most resting {resting:?}, {wakes} woken",
        gated.contact_events, gated.contact_passes
    );
    // The hinge triggers skip evaluations of the creases within a quarter turn of closing: about
    // half in this ballistic start (136 356 of 282 447, printed by `cargo test --release -p
    // origami-fpm --test physics the_first_pass_triggers -- --nocapture`; the bound asks for
    // at least 40% skipped), 99% in the quiet middle of the 8-loop paper-regime run (4 of 735
    // per step, by the same counter `hinge_checks`; not asserted).
    assert!(
        10 * checks < 6 * all_checks,
        "hinge gaps evaluated: {checks} against {all_checks}"
    );
    assert!(
        tiers.iter().flatten().all(|&n| n > 100),
        "most pairs per trigger tier (vertex-panel, edge-edge): {tiers:?}"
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
/// distance 0, with no normal, and every pass would find it again, up to the 2000-pass limit of
/// every step).
/// 4 loops at 120°, AD axis locked, paper's regime, 1 s.
#[test]
fn tied_corners_of_locked_tucks_are_not_paired_and_their_steps_converge() {
    let mut scene = resch_paper(4);
    scene.creases.neutral_angle_deg = 120.0;
    scene.contact.mode = ContactMode::On;
    scene.crease_group.push(axis_ad_lock(None));
    scene.solver.t_end = 1.0;
    let model = origami_fpm::compile(&scene).unwrap();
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

/// The contact thickness must be far below the distance between any two features that share
/// no particle at the start (every step must start with them at least h apart): in the folded
/// Resch state the closest such pairs are the corners that coincide in the ideal folded state,
/// which the opening sets 5.24 µm apart, against the default h = 1e-6 of the shortest bar
/// (17 nm).
///
/// The expected 5.236e-6 m is that closest vertex–panel distance as this test measures and
/// prints it (`cargo test --release -p origami-fpm --test physics
/// the_folded_resch_states_closest -- --nocapture`), the same for 3 and 8 loops: the corners
/// half a side (15 mm) from their Y crease, swung apart by the default opening of 0.02°
/// (0.015 m × 0.02° in rad = 5.236e-6 m). It depends on the geometry of the start state only,
/// not on any dynamics; the tolerance of 1e-9 m is one unit in its last quoted digit, so a
/// change of the generator or of the default opening fails it.
#[test]
fn the_folded_resch_states_closest_separate_features_are_far_beyond_the_contact_thickness() {
    use origami_fpm::contact::narrow_phase::{closest_point, segment_closest};
    for loops in [3u32, 8] {
        let mut scene = resch(loops);
        scene.contact.mode = ContactMode::On;
        let model = origami_fpm::compile(&scene).unwrap();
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
