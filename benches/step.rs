//! One FPM time step (forces, gather, central difference, contact) of the Resch pattern,
//! stepping on from the fully folded start (the ballistic, contact-heavy phase): without
//! contact for 1, 3 and 8 loops (8 also on one core), with contact for 4, 8 and 16 loops.
//! Targets: 8 loops ≤ 100 µs on 2 cores; contact ≤ +30% on 8 loops.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use origami_fpm::contact::ContactMode;
use origami_fpm::forces::Workspace;
use origami_fpm::integrator::step;
use origami_fpm::{Model, Scene, State};
use std::time::Instant;

fn resch(loops: u32, contact: ContactMode) -> Model {
    let mut scene = Scene::default(); // Resch, Ice paper, physical masses, dt = 5 µs
    scene.pattern.loops = Some(loops);
    scene.contact.mode = contact;
    Model::build(&scene).expect("bench scene builds")
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    let (off, auto) = (ContactMode::Off, ContactMode::Auto);
    let cases = [
        (1, 0, off),
        (3, 0, off),
        (8, 0, off),
        (8, 1, off),
        (4, 0, auto),
        (8, 0, auto),
        (16, 0, auto),
    ];
    for (loops, threads, contact) in cases {
        let model = resch(loops, contact);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let with = if contact == off { "no-contact" } else { "contact" };
        let label = format!("{loops}-loop/{}-threads/{with}", pool.current_num_threads());
        group.throughput(Throughput::Elements((model.bars() + model.creases()) as u64));
        // Steps run inside the pool, as in `origami_fpm::run`: a parallel loop started from a
        // thread outside the pool would pay a cross-thread wake-up per loop.
        let mut ws = pool.install(|| Workspace::new(&model));
        let mut state = State::new(&model);
        group.bench_function(BenchmarkId::from_parameter(label), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let started = Instant::now();
                    for _ in 0..iters {
                        step(&model, &mut state, &mut ws);
                    }
                    started.elapsed()
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
