//! Determinism across thread counts: serial (1 thread) and parallel (2 threads) runs give
//! bitwise identical states, with elastic bars without and with contact, and with rigid bars.

use crate::support::{resch, resch_paper};
use origami_fpm::model::ContactMode;
use origami_fpm::scene::BarMode;
use origami_fpm::{run, NoObserver, State};

#[test]
fn one_and_two_threads_agree_to_the_bit() {
    agree_to_the_bit(ContactMode::Off, 2000);
}

/// With contact, whose per-particle and per-crease passes and first-pass pair checks also run
/// on the pool: 8 loops, the first 600 steps of the ballistic unfolding (the release of the
/// folded stacks, about 72 000 events, printed by `cargo test --release -p origami-fpm --test
/// physics one_and_two_threads_agree_to_the_bit_with_contact -- --nocapture`; the bound of
/// 10 000 only asks that contact acted throughout; with two threads, many of its first passes
/// check more than 512 pairs of a layer, so they check them on the pool).
#[test]
fn one_and_two_threads_agree_to_the_bit_with_contact() {
    agree_to_the_bit(ContactMode::On, 600);
}

fn agree_to_the_bit(contact: ContactMode, steps: u32) {
    let mut finals = Vec::new();
    for threads in [1, 2] {
        let mut scene = resch(8);
        scene.contact.mode = contact;
        scene.solver.threads = threads;
        scene.solver.t_end = f64::from(steps) * scene.solver.dt.value().unwrap();
        let model = origami_fpm::compile(&scene).unwrap();
        let mut state = State::new(&model);
        let report = run(&model, &mut state, &mut NoObserver).unwrap();
        assert_eq!(report.threads, threads);
        finals.push((state, report.final_energy()));
    }
    let (a, b) = (&finals[0], &finals[1]);
    let moved = a.0.position.iter().zip(&a.0.prev_position).any(|(x, y)| x != y);
    assert!(moved, "the run did not move");
    for (p, (x, y)) in a.0.position.iter().zip(&b.0.position).enumerate() {
        for d in 0..3 {
            assert_eq!(x[d].to_bits(), y[d].to_bits(), "particle {p} axis {d}");
        }
    }
    assert_eq!(a.0.crease_theta, b.0.crease_theta);
    assert_eq!(a.1, b.1, "energy samples differ");
    if contact != ContactMode::Off {
        eprintln!(
            "8 loops, {steps} steps with contact: {} events on 1 thread, {} on 2",
            a.0.contact_events, b.0.contact_events
        );
        assert!(a.0.contact_events > 10_000, "{} contact events", a.0.contact_events);
        assert_eq!(a.0.contact_events, b.0.contact_events);
    }
}

#[test]
fn rigid_bars_are_bitwise_identical_on_one_and_two_threads() {
    let mut finals = Vec::new();
    for threads in [1, 2] {
        let mut s = resch_paper(8);
        s.solver.bars = BarMode::Rigid;
        s.solver.dt = 2e-2.into();
        s.solver.threads = threads;
        s.solver.t_end = 4.0;
        let model = origami_fpm::compile(&s).unwrap();
        let mut state = State::new(&model);
        run(&model, &mut state, &mut NoObserver).unwrap();
        finals.push(state);
    }
    assert!(finals[0].position != State::new(&origami_fpm::compile(&resch_paper(8)).unwrap()).position);
    for (x, y) in finals[0].position.iter().zip(&finals[1].position) {
        for d in 0..3 {
            assert_eq!(x[d].to_bits(), y[d].to_bits());
        }
    }
    assert_eq!(finals[0].bar_lambda, finals[1].bar_lambda);
}
