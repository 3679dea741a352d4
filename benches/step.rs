//! One FPM time step (forces, gather, central difference, contact, rigid-bar projection) of
//! the Resch pattern, stepping on from the fully folded start: with physical masses at
//! Δt = 5 µs (the ballistic, contact-heavy phase) without contact for 1, 3 and 8 loops (8 also
//! on one core) and with contact for 4, 8 and 16 loops; and rigid bars in the paper's regime
//! (masses ×4e4) at Δt = 20 ms for 3 and 8 loops, next to elastic bars there at 1 ms (8 loops
//! also with contact: the contact-heavy first seconds of the paper's unfolding).
//! Targets: 8 loops ≤ 100 µs on 2 cores; contact ≤ +30% on 8 loops.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use origami_fpm::contact::ContactMode;
use origami_fpm::forces::Workspace;
use origami_fpm::integrator::step;
use origami_fpm::io::scene::BarMode;
use origami_fpm::{Model, Scene, State};
use std::time::Instant;

/// How a case is set up.
#[derive(Clone, Copy, PartialEq)]
enum Case {
    /// Physical masses, elastic bars, Δt = 5 µs, with or without contact.
    Physical(ContactMode),
    /// Paper's regime (masses ×4e4), elastic bars, Δt = 1 ms.
    PaperElastic,
    /// The same with contact (`auto`).
    PaperContact,
    /// Paper's regime, rigid bars, Δt = 20 ms.
    PaperRigid,
}

fn resch(loops: u32, case: Case) -> Model {
    let mut scene = Scene::default(); // Resch, Ice paper
    scene.pattern.loops = Some(loops);
    match case {
        Case::Physical(contact) => {
            scene.solver.dt = 5e-6.into();
            scene.contact.mode = contact;
        }
        Case::PaperElastic | Case::PaperContact | Case::PaperRigid => {
            if case == Case::PaperContact {
                scene.contact.mode = ContactMode::Auto;
            }
            scene.solver.mass_scaling = 4e4.into();
            scene.solver.dt = 1e-3.into();
            if case == Case::PaperRigid {
                scene.solver.bars = BarMode::Rigid;
                scene.solver.dt = 2e-2.into();
            }
        }
    }
    Model::build(&scene).expect("bench scene builds")
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    let (off, auto) = (Case::Physical(ContactMode::Off), Case::Physical(ContactMode::Auto));
    let (elastic, rigid) = (Case::PaperElastic, Case::PaperRigid);
    let cases = [
        (1, 0, off),
        (3, 0, off),
        (8, 0, off),
        (8, 1, off),
        (4, 0, auto),
        (8, 0, auto),
        (16, 0, auto),
        (3, 0, elastic),
        (3, 0, rigid),
        (8, 0, elastic),
        (8, 0, Case::PaperContact),
        (8, 0, rigid),
    ];
    for (loops, threads, case) in cases {
        let model = resch(loops, case);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let with = match case {
            Case::Physical(ContactMode::Off) => "no-contact",
            Case::Physical(_) => "contact",
            Case::PaperElastic => "paper-elastic-1ms",
            Case::PaperContact => "paper-contact-1ms",
            Case::PaperRigid => "paper-rigid-20ms",
        };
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
