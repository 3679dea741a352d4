//! D3 symmetry of the 3-loop unfolding in the paper's regime.

use crate::common::resch_paper;
use origami_fpm::analysis::{crease_angles, symmetry::symmetry_deviation};
use origami_fpm::{run, Model, NoObserver, State};

#[test]
fn three_loop_unfolding_stays_d3_symmetric() {
    let mut scene = resch_paper(3);
    scene.solver.t_end = 40.0;
    let model = Model::build(&scene).unwrap();
    assert_eq!(model.crease_symmetries.len(), 2, "rotation and mirror");
    let start = symmetry_deviation(&model, &model.crease_initial);
    assert!(start < 1e-9, "start state deviates by {start:e} rad");
    let mut state = State::new(&model);
    run(&model, &mut state, &mut NoObserver).unwrap();
    let theta = crease_angles(&model, &state);
    let dev = symmetry_deviation(&model, &theta);
    eprintln!("3 loops, paper's regime: D3 deviation {dev:.3e} rad at the end");
    assert!(dev < 1e-6, "final dihedrals deviate from D3 by {dev:e} rad");
    // It did unfold: every Y crease opened well past 30°.
    let min_y = (0..model.creases())
        .filter(|&c| model.crease_kind[c] == origami_fpm::pattern::CreaseKind::Y)
        .map(|c| theta[c].to_degrees())
        .fold(f64::MAX, f64::min);
    assert!(min_y > 30.0, "a Y crease stayed at {min_y}°");
}
