//! Energy balance (eq. 10) of the Resch unfolding in both inertia regimes.

use crate::support::{resch, resch_paper};
use origami_fpm::{run, NoObserver, Scene, State};

fn balance(scene: &Scene) -> (f64, f64) {
    let model = origami_fpm::compile(scene).unwrap();
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    let e = report.final_energy();
    eprintln!(
        "{} loops, mass scaling {}: balance error {:.3e}, released {:.3} of stored",
        scene.pattern.loops.unwrap_or(0),
        scene.solver.mass_scaling.value().unwrap(),
        report.energy.balance_error(),
        e.released / e.stored
    );
    (report.energy.balance_error(), e.released / e.stored)
}

#[test]
fn one_loop_balances_in_the_papers_regime() {
    let mut s = resch_paper(1);
    s.solver.t_end = 40.0;
    let (err, released) = balance(&s);
    assert!(err < 5e-3, "balance error {err:e}");
    assert!(released > 0.5, "only {released} of the stored energy released");
}

#[test]
fn three_loops_balance_in_the_papers_regime() {
    let mut s = resch_paper(3);
    s.solver.t_end = 40.0;
    let (err, released) = balance(&s);
    assert!(err < 5e-3, "balance error {err:e}");
    assert!(released > 0.5, "only {released} of the stored energy released");
}

#[test]
fn one_loop_balances_with_physical_masses() {
    let mut s = resch(1);
    s.solver.t_end = 4.0;
    let (err, released) = balance(&s);
    assert!(err < 5e-3, "balance error {err:e}");
    assert!(released > 0.5, "only {released} of the stored energy released");
}

#[test]
fn three_loops_balance_with_physical_masses() {
    let mut s = resch(3);
    s.solver.t_end = 2.0;
    let (err, released) = balance(&s);
    assert!(err < 5e-3, "balance error {err:e}");
    assert!(released > 0.5, "only {released} of the stored energy released");
}
