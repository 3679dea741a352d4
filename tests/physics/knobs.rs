//! The speed–accuracy knobs: what each one does to the critical step, and what rigid bars cost
//! in accuracy against elastic bars in each inertia regime. (Their thread parity is in
//! `thread_parity.rs`.)

use crate::support::{resch, resch_paper, simple_fold, y_creases, y_difference_up_to_symmetry};
use origami_fpm::integrator::critical_dt;
use origami_fpm::scene::{BarMode, OrAuto};
use origami_fpm::{run, Model, NoObserver, State, StopReason};

#[test]
fn dt_auto_is_the_safety_fraction_of_the_critical_step() {
    for bars in [BarMode::Elastic, BarMode::Rigid] {
        let mut s = resch(3);
        s.solver.dt = OrAuto::Auto;
        s.solver.bars = bars;
        let model = origami_fpm::compile(&s).unwrap();
        let c = critical_dt(&model);
        println!("{bars:?}: dt auto = {:.4e} s, critical {:.4e} s", model.opt.dt, c.value);
        assert_eq!(model.opt.dt, 0.5 * c.value);
        match bars {
            BarMode::Elastic => assert_eq!(c.value, c.bars),
            BarMode::Rigid => {
                assert!(c.bars.is_infinite());
                assert_eq!(c.value, c.creases);
                // 1.146e-5 s is the elastic bars' critical step of this scene (3 loops, physical
                // masses), the bar bound, printed by the Elastic line of this test (`cargo test
                // --release -p origami-fpm --test physics dt_auto_is_the_safety_fraction --
                // --nocapture`). The crease bound that takes over with rigid bars must be over
                // 100 times it (it is 1.4e-3 s, the Rigid line): two orders of magnitude.
                assert!(c.creases > 100.0 * 1.146e-5, "rigid bars lift the bar limit");
            }
        }
    }
}

#[test]
fn mass_scaling_auto_makes_the_given_dt_the_safety_fraction() {
    let mut s = resch(3);
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = OrAuto::Auto;
    let model = origami_fpm::compile(&s).unwrap();
    let physical = critical_dt(&origami_fpm::compile(&resch(3)).unwrap());
    let factor = model.opt.mass_scaling;
    let expected = (1e-3 / (0.5 * physical.bars.min(physical.creases))).powi(2);
    println!("mass scaling auto for dt = 1 ms: x{factor:.4e} (the paper's regime uses x4e4)");
    assert!((factor / expected - 1.0).abs() < 1e-12);
    // Masses scale the critical step by √factor: dt is now half of it.
    let c = critical_dt(&model);
    assert!((c.bars.min(c.creases) / 2e-3 - 1.0).abs() < 1e-9, "{c:?}");
    let physical_mass: f64 = origami_fpm::compile(&resch(3)).unwrap().particle_mass.iter().sum();
    let scaled_mass: f64 = model.particle_mass.iter().sum();
    assert!((scaled_mass / physical_mass / factor - 1.0).abs() < 1e-12);
}

#[test]
fn bar_stiffness_scale_raises_the_bar_step_as_one_over_its_root() {
    let base = critical_dt(&origami_fpm::compile(&simple_fold(1.0, 104.05)).unwrap());
    let mut s = simple_fold(1.0, 104.05);
    s.solver.bar_stiffness_scale = 0.01;
    s.solver.dt = OrAuto::Auto;
    let soft = critical_dt(&origami_fpm::compile(&s).unwrap());
    assert!(
        (soft.bars / base.bars - 10.0).abs() < 1e-9,
        "{} vs {}",
        soft.bars,
        base.bars
    );
    assert_eq!(soft.creases, base.creases);
}

/// The largest |Δθ| of the Y creases between two final states, degrees.
fn y_difference(a: &(Model, State), b: &(Model, State)) -> f64 {
    let ta = origami_fpm::analysis::crease_angles(&a.0, &a.1);
    let tb = origami_fpm::analysis::crease_angles(&b.0, &b.1);
    y_creases(&a.0)
        .map(|c| (ta[c] - tb[c]).abs().to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn rigid_bars_at_20_ms_reach_the_elastic_shape_in_the_paper_regime() {
    let mut finals = Vec::new();
    for (bars, dt) in [(BarMode::Elastic, 1e-3), (BarMode::Rigid, 2e-2)] {
        let mut s = resch_paper(3);
        s.solver.bars = bars;
        s.solver.dt = dt.into();
        s.solver.t_end = 60.0;
        let model = origami_fpm::compile(&s).unwrap();
        let mut state = State::new(&model);
        let report = run(&model, &mut state, &mut NoObserver).unwrap();
        let balance = report.energy.balance_error();
        println!(
            "{bars:?} dt {dt:e}: {} steps, {:.3} s wall, balance {balance:.2e}, peak strain {:.2e}",
            report.steps, report.wall_time_s, report.peak_bar_strain
        );
        assert!(balance < 1e-3, "balance {balance:e}");
        if bars == BarMode::Rigid {
            assert!(report.peak_bar_strain <= model.opt.rigid_tolerance * 1.000001);
        }
        finals.push((model, state));
    }
    let diff = y_difference(&finals[0], &finals[1]);
    println!("paper regime: rigid at 20 ms vs elastic at 1 ms, Y creases differ by {diff:.4}°");
    assert!(diff < 0.5, "{diff}°");
}

#[test]
fn rigid_bars_with_physical_masses_run_at_one_millisecond() {
    // Elastic bars need dt ≈ 1e-5 s here (bar bound 1.15e-5 s); the creases allow 1.4e-3 s.
    let go = |dt: f64, rotation_deg: f64| {
        let mut s = resch(3);
        s.solver.bars = BarMode::Rigid;
        s.solver.dt = dt.into();
        s.solver.max_step_rotation_deg = rotation_deg;
        s.solver.t_end = 30.0;
        let model = origami_fpm::compile(&s).unwrap();
        let mut state = State::new(&model);
        let report = run(&model, &mut state, &mut NoObserver).unwrap();
        let theta = origami_fpm::analysis::crease_angles(&model, &state);
        (model, report, theta)
    };
    // Reference: 2e-4 s, never split.
    let (model, fine, reference) = go(2e-4, 0.0);
    assert_eq!(fine.stop_reason, StopReason::Rest);
    let (_, report, theta) = go(1e-3, 2.0);
    let rigid = report.rigid.unwrap();
    let balance = report.energy.balance_error();
    // The rest shape breaks the pattern's 120° symmetry (by 0.66 rad); which of its symmetric
    // copies a run ends in is decided at rounding level, so the shapes are compared up to the
    // pattern's symmetries.
    let worst = y_difference_up_to_symmetry(&model, &theta, &reference);
    println!(
        "physical, rigid, dt 1e-3: {:?} after {} steps ({} split into {} sub-steps, {} fallbacks), \
         balance {balance:.2e}, Y dihedrals within {worst:.2e}° of dt 2e-4 (balance {:.2e}); \
         wall {:.2} s against {:.2} s",
        report.stop_reason,
        report.steps,
        rigid.split_steps,
        rigid.substeps,
        rigid.fallbacks,
        fine.energy.balance_error(),
        report.wall_time_s,
        fine.wall_time_s
    );
    assert_eq!(report.stop_reason, StopReason::Rest);
    assert!(balance < 0.01, "balance {balance:e}");
    assert!(worst < 0.5, "{worst}°");
    // The splits are what makes it work: the ballistic unfolding (about 15 ms long) turns
    // bars by up to a quarter turn per 1 ms step, and unsplit the run gains energy and stops
    // with the typed error.
    assert!(rigid.split_steps > 0 && rigid.split_steps < report.steps / 2);
    let (_, unsplit, _) = go(1e-3, 0.0);
    let i = unsplit
        .instability
        .expect("unsplit, 1 ms is too coarse with physical masses");
    println!("physical, rigid, dt 1e-3, never split: {} {}", i.element, i.what);
}
