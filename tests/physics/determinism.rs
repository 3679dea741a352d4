//! Serial (1 thread) and parallel (2 threads) runs give bitwise identical states.

use crate::common::resch;
use origami_fpm::contact::ContactMode;
use origami_fpm::{run, Model, NoObserver, State};

#[test]
fn one_and_two_threads_agree_to_the_bit() {
    agree_to_the_bit(ContactMode::Off, 2000);
}

/// With contact, whose per-particle and per-crease passes and first-pass pair checks also run
/// on the pool: 8 loops, the first 600 steps of the ballistic unfolding (the release of the
/// folded stacks, about 72 000 events; with two threads, many of its first passes check more
/// than 512 pairs of a layer, so they check them on the pool).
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
        let model = Model::build(&scene).unwrap();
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
        assert!(a.0.contact_events > 10_000, "{} contact events", a.0.contact_events);
        assert_eq!(a.0.contact_events, b.0.contact_events);
    }
}
