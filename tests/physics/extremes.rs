//! The solver at the extremes of its parameters (time step, damping, stiffness, neutral angle,
//! modulus, size, pattern size): every case either comes to rest with the energy balance error
//! below 1%, or stops with the typed instability error and a finite last state. Never NaN,
//! never a panic.

use crate::support::{resch_paper, simple_fold};
use origami_fpm::model::ContactMode;
use origami_fpm::scene::{BarMode, OrAuto, Scene};
use origami_fpm::{run, NoObserver, State, StopReason};

/// How a case ended.
#[derive(Debug, PartialEq)]
enum End {
    /// At rest, with this balance error.
    Rest(f64),
    /// Stopped as unstable (typed error, finite state).
    Unstable,
    /// Reached t_end with this relative drift of the total energy (only for μ = 0).
    Conserved(f64),
}

/// Runs a case and checks what every case must hold: no panic, finite state and energies.
fn outcome(name: &str, scene: &Scene) -> End {
    let model = origami_fpm::compile(scene).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        state.position.iter().all(|x| x.iter().all(|c| c.is_finite())),
        "{name}: non-finite state"
    );
    let e = report.final_energy();
    assert!(
        [e.remaining, e.strain, e.kinetic, e.damping]
            .iter()
            .all(|v| v.is_finite()),
        "{name}: non-finite energy"
    );
    let end = match report.stop_reason {
        StopReason::Rest => End::Rest(report.energy.balance_error()),
        StopReason::Unstable => {
            let i = report.instability.as_ref().unwrap();
            assert!(i.suggested_dt > 0.0 && i.suggested_dt < model.opt.dt, "{name}: {i:?}");
            assert!(matches!(
                report.clone().check(),
                Err(origami_fpm::Error::Unstable { .. })
            ));
            End::Unstable
        }
        StopReason::TEnd if model.opt.damping == 0.0 => {
            let first = report.energy.history[0].total();
            let drift = report
                .energy
                .history
                .iter()
                .map(|s| (s.total() - first).abs() / first)
                .fold(0.0, f64::max);
            End::Conserved(drift)
        }
        other => panic!("{name}: ended with {other:?} at t = {}", report.sim_time),
    };
    println!(
        "{name:<34} dt {:.2e} s, {:>9} steps: {end:?}",
        model.opt.dt, report.steps
    );
    end
}

/// The simple fold, 1° → 104.05°, dt "auto" at 0.3 of the critical step, resting when the
/// kinetic energy stays below 1e-8 of its peak for 0.5 s (the fold period is 12 ms). (At the
/// default 0.5, E = 1 MPa, whose soft bars carry much of the energy, balances to 1.2%.)
fn fold() -> Scene {
    let mut s = simple_fold(1.0, 104.05);
    s.solver.dt = OrAuto::Auto;
    s.solver.dt_safety = 0.3;
    s.solver.rest_tolerance = 1e-8;
    s.solver.rest_window = 0.5;
    s.solver.t_end = 200.0;
    // (The matrix checks the integrator without contact; θN = 0.5° would turn the hinge on.)
    s.contact.mode = ContactMode::Off;
    s
}

fn at_rest(name: &str, scene: &Scene) {
    match outcome(name, scene) {
        End::Rest(balance) => assert!(balance < 0.01, "{name}: balance error {balance:e}"),
        other => panic!("{name}: {other:?}"),
    }
}

#[test]
fn time_steps_from_1e7_s_to_the_bound() {
    let bound = origami_fpm::integrator::critical_dt(&origami_fpm::compile(&fold()).unwrap()).value;
    for dt in [1e-7, 1e-6, 0.5 * bound, bound] {
        let mut s = fold();
        s.solver.dt = dt.into();
        s.solver.damping = 20.0; // rest in a second even at 1e-7 s
        at_rest(&format!("dt = {dt:.3e} s"), &s);
    }
    // Beyond the bound: refused, or, when allowed, the typed instability.
    let mut s = fold();
    s.solver.dt = (4.0 * bound).into();
    assert!(origami_fpm::compile(&s).is_err());
    s.solver.allow_unstable_dt = true;
    assert_eq!(outcome("dt = 4 x bound (allowed)", &s), End::Unstable);
}

#[test]
fn damping_from_zero_to_the_central_difference_limit() {
    let mut s = fold();
    s.solver.damping = 0.0;
    s.solver.t_end = 0.5;
    match outcome("mu = 0", &s) {
        End::Conserved(drift) => assert!(drift < 1e-3, "energy drift {drift:e}"),
        other => panic!("mu = 0: {other:?}"),
    }
    // μ·Δt → 2: heavily overdamped, the fold creeps open.
    let mut s = fold();
    s.solver.dt = 5e-6.into();
    s.solver.damping = 1.99 / 5e-6;
    s.solver.rest_window = 5.0;
    s.solver.t_end = 2000.0;
    at_rest("mu*dt = 1.99", &s);
    s.solver.damping = 2.001 / 5e-6;
    assert!(origami_fpm::compile(&s).is_err(), "mu*dt > 2 is refused");
}

/// A change to a scene.
type Change = Box<dyn Fn(&mut Scene)>;

#[test]
fn crease_stiffness_neutral_angle_modulus_and_size() {
    let cases: Vec<(&str, Change)> = vec![
        (
            "crease stiffness 1e-5 N*m/m/rad",
            Box::new(|s| s.material.crease_stiffness = 1e-5),
        ),
        (
            "crease stiffness 10 N*m/m/rad",
            Box::new(|s| s.material.crease_stiffness = 10.0),
        ),
        ("neutral angle 0.5 deg", Box::new(|s| s.creases.neutral_angle_deg = 0.5)),
        (
            "neutral angle 179.5 deg",
            Box::new(|s| s.creases.neutral_angle_deg = 179.5),
        ),
        ("E = 1 MPa", Box::new(|s| s.material.youngs_modulus = 1e6)),
        ("E = 200 GPa", Box::new(|s| s.material.youngs_modulus = 200e9)),
        ("side 1 mm", Box::new(|s| s.pattern.side = 1e-3)),
        ("side 1 m", Box::new(|s| s.pattern.side = 1.0)),
    ];
    for (name, change) in cases {
        let mut s = fold();
        change(&mut s);
        if s.material.crease_stiffness < 1e-3 || s.pattern.side > 0.5 {
            s.solver.rest_window = 5.0; // periods of seconds
        }
        at_rest(name, &s);
    }
}

#[test]
fn resch_patterns_from_1_to_12_loops() {
    // The paper's regime with rigid bars at 20 ms: to rest in a few thousand steps. The
    // 12-loop pattern's slowest modes are overdamped at μ = 1.6/s (900 s to settle); at
    // 0.4/s it rests (kinetic energy 1e-4 of its peak) after 190 s.
    for loops in [1, 2, 4, 12] {
        let mut s = resch_paper(loops);
        s.solver.bars = BarMode::Rigid;
        s.solver.dt = 2e-2.into();
        s.solver.threads = 0;
        s.solver.rest_tolerance = 1e-6;
        s.solver.t_end = 1000.0;
        if loops == 12 {
            s.solver.damping = 0.4;
            s.solver.rest_tolerance = 1e-4;
        }
        at_rest(&format!("Resch {loops} loops, rigid, dt 20 ms"), &s);
    }
}
