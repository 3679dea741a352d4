//! One FPM time step (forces, gather, central difference) of the Resch pattern with 1, 3 and
//! 8 loops, on all cores and, for 8 loops, on one core. Target: 8 loops ≤ 100 µs on 2 cores.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use origami_fpm::forces::Workspace;
use origami_fpm::integrator::step;
use origami_fpm::{Model, Scene, State};
use std::time::Instant;

fn resch(loops: u32) -> Model {
    let mut scene = Scene::default(); // Resch, Ice paper, physical masses, dt = 5 µs
    scene.pattern.loops = Some(loops);
    Model::build(&scene).expect("bench scene builds")
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for (loops, threads) in [(1, 0), (3, 0), (8, 0), (8, 1)] {
        let model = resch(loops);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let label = format!("{loops}-loop/{}-threads", pool.current_num_threads());
        group.throughput(Throughput::Elements(
            (model.bars() + model.creases()) as u64,
        ));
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
