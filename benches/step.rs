//! One FPM time step (forces, gather, central difference, contact, rigid-bar projection) of
//! the Resch pattern, as the mean over a fixed window of steps: each case steps from a
//! snapshot taken at the window's start and goes back to it every `WINDOW` steps, so a sample
//! measures the same phase of the unfolding however many iterations criterion runs (the cost
//! of contact depends strongly on the phase, and a window this long holds a share of the
//! candidate-list rebuilds close to the run's). Windows:
//! * with physical masses at Δt = 5 µs, from 1 to 6 ms after the fully folded start (the ballistic,
//!   contact-heavy phase): without contact for 1, 3 and 8 loops (8 also on one core), with
//!   contact for 4, 8 and 16 loops;
//! * in the paper's regime (masses ×4e4) from the start: rigid bars at Δt = 20 ms for 3 and 8
//!   loops, elastic bars at 1 ms; and for 8 loops, elastic bars with and without contact for 1 s from
//!   t = 3 s (stacks opening, about 100 contact events per step), from t = 20 s (the quiet
//!   middle of the unfolding, no contact event) and from t = 48 s (late, a few contacts
//!   sustained every step: 6 events per step in 2 passes).
//!
//! Targets: 8 loops ≤ 100 µs on 2 cores; contact ≤ +30% on 8 loops.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use origami_fpm::integrator::step;
use origami_fpm::integrator::Workspace;
use origami_fpm::model::ContactMode;
use origami_fpm::scene::BarMode;
use origami_fpm::{Model, Scene, State};
use std::time::Instant;

/// How a case is set up.
#[derive(Clone, Copy, PartialEq)]
enum Case {
    /// Physical masses, elastic bars, Δt = 5 µs, with or without contact.
    Physical(ContactMode),
    /// Paper's regime (masses ×4e4), elastic bars, Δt = 1 ms, no contact.
    PaperElastic,
    /// The same with contact (`auto`).
    PaperContact,
    /// Paper's regime, rigid bars, Δt = 20 ms, no contact.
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
            scene.contact.mode = if case == Case::PaperContact {
                ContactMode::Auto
            } else {
                ContactMode::Off
            };
            scene.solver.mass_scaling = 4e4.into();
            scene.solver.dt = 1e-3.into();
            if case == Case::PaperRigid {
                scene.solver.bars = BarMode::Rigid;
                scene.solver.dt = 2e-2.into();
            }
        }
    }
    origami_fpm::compile(&scene).expect("bench scene builds")
}

/// Steps per window: the snapshot is restored after this many.
const WINDOW: u64 = 1000;

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    let (off, auto) = (Case::Physical(ContactMode::Off), Case::Physical(ContactMode::Auto));
    let (elastic, rigid) = (Case::PaperElastic, Case::PaperRigid);
    // (loops, threads (0: all), case, window start in steps): the physical-mass windows run
    // from 1 to 6 ms, past the release of the folded stacks in the first steps (one solve of
    // ~18 000 contact rows, once per run); the paper-regime ones from 0, 3 s (stacks opening),
    // 20 s (quiet) and 48 s (sustained late contacts), for 1 s (20 s with rigid bars).
    let cases = [
        (1, 0, off, 200),
        (3, 0, off, 200),
        (8, 0, off, 200),
        (8, 1, off, 200),
        (4, 0, auto, 200),
        (8, 0, auto, 200),
        (16, 0, auto, 200),
        (3, 0, elastic, 0),
        (3, 0, rigid, 0),
        (8, 0, elastic, 0),
        (8, 0, elastic, 3_000),
        (8, 0, Case::PaperContact, 3_000),
        (8, 0, elastic, 20_000),
        (8, 0, Case::PaperContact, 20_000),
        (8, 0, elastic, 48_000),
        (8, 0, Case::PaperContact, 48_000),
        (8, 0, rigid, 0),
    ];
    for (loops, threads, case, from) in cases {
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
        let at = match (from, case) {
            (0, _) => String::new(),
            (_, Case::Physical(_)) => format!("@{}ms", from / 200),
            _ => format!("@{}s", from / 1000),
        };
        let label = format!("{loops}-loop/{}-threads/{with}{at}", pool.current_num_threads());
        group.throughput(Throughput::Elements((model.bars() + model.creases()) as u64));
        // Steps run inside the pool, as in `origami_fpm::run`: a parallel loop started from a
        // thread outside the pool would pay a cross-thread wake-up per loop.
        let snapshot = pool.install(|| {
            let mut ws = Workspace::new(&model);
            let mut state = State::new(&model);
            for _ in 0..from {
                step(&model, &mut state, &mut ws);
            }
            (state, ws)
        });
        let (mut state, mut ws) = snapshot.clone();
        let mut done = 0u64;
        group.bench_function(BenchmarkId::from_parameter(label), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let mut elapsed = std::time::Duration::ZERO;
                    let mut left = iters;
                    while left > 0 {
                        if done == WINDOW {
                            (state, ws) = snapshot.clone();
                            done = 0;
                        }
                        let n = left.min(WINDOW - done);
                        let started = Instant::now();
                        for _ in 0..n {
                            step(&model, &mut state, &mut ws);
                        }
                        elapsed += started.elapsed();
                        (left, done) = (left - n, done + n);
                    }
                    elapsed
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
