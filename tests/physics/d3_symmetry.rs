//! D3 symmetry: the 3-loop unfolding in the paper's regime keeps it (as the summary reports
//! it, per generator), and a pattern without symmetries reports none. (Following the larger
//! patterns on and off the symmetric states is the `symmetric-projection` diagnostic of
//! `origami-fpm-diagnostics`.)

use crate::support::{resch_paper, simple_fold, y_creases};
use origami_fpm::analysis::{crease_angles, symmetry::symmetry_deviation, symmetry::symmetry_deviations};
use origami_fpm::io::summary::{summary, symmetry_summary};
use origami_fpm::{run, NoObserver, State};

#[test]
fn three_loop_unfolding_stays_d3_symmetric() {
    let mut scene = resch_paper(3);
    scene.solver.t_end = 40.0;
    let model = origami_fpm::compile(&scene).unwrap();
    assert_eq!(model.crease_symmetries.len(), 2, "rotation and mirror");
    let start = symmetry_deviation(&model, &model.crease_initial);
    assert!(start < 1e-9, "start state deviates by {start:e} rad");
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    let theta = crease_angles(&model, &state);
    let dev = symmetry_deviation(&model, &theta);
    eprintln!("3 loops, paper's regime: D3 deviation {dev:.3e} rad at the end");
    assert!(dev < 1e-6, "final dihedrals deviate from D3 by {dev:e} rad");
    // The summary reports the same figures per generator.
    let [rotation, mirror] = symmetry_deviations(&model, &theta)[..] else {
        panic!("two generators")
    };
    let s = summary(&model, &state, &report).symmetry.expect("D3 deviations");
    assert_eq!(s.rotation_rad, rotation);
    assert_eq!(s.mirror_rad, mirror);
    assert_eq!(dev, rotation.max(mirror));
    // It did unfold: every Y crease opened well past 30°.
    let min_y = y_creases(&model)
        .map(|c| theta[c].to_degrees())
        .fold(f64::MAX, f64::min);
    assert!(min_y > 30.0, "a Y crease stayed at {min_y}°");
}

/// A pattern with no symmetries reports none.
#[test]
fn a_pattern_without_symmetries_reports_none() {
    let model = origami_fpm::compile(&simple_fold(1.0, 104.05)).unwrap();
    assert!(model.crease_symmetries.is_empty());
    assert!(symmetry_summary(&model, &model.crease_initial).is_none());
}
