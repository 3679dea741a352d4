//! One FPM time step (forces, gather, central difference, contact, rigid-bar projection) of
//! the Resch pattern, as the mean over a fixed window of steps: each case steps from a
//! snapshot taken at the window's start and goes back to it every `WINDOW` steps, so a sample
//! measures the same phase of the unfolding however many iterations criterion runs (the cost
//! of contact depends strongly on the phase, and a window this long holds a share of the
//! candidate-list rebuilds close to the run's). Windows:
//! * with physical masses at Δt = 5 µs, from 1 to 6 ms after the fully folded start (the
//!   ballistic, contact-heavy phase): without contact and with contact (`auto`) for 3, 8 and 16
//!   loops, on a pool of 1 thread and of 2; and without contact for 1 loop, with contact for 4;
//! * in the paper's regime (masses ×4e4), on 2 threads: rigid bars at Δt = 20 ms for 3 and 8
//!   loops from the start, elastic bars at 1 ms from the start; and for 8 loops, elastic bars
//!   with and without contact for 1 s from t = 3 s (stacks opening, about 100 contact events
//!   per step), from t = 20 s (the quiet middle of the unfolding, no contact event) and from
//!   t = 48 s (late, a few contacts sustained every step: 6 events per step in 2 passes).
//!
//! A case's snapshot (up to 48 000 steps from the folded start) is computed the first time
//! criterion runs the case, so a filter (`cargo bench --bench step -- 8-loop/1-threads`) sets up
//! only the cases it selects.
//!
//! Targets: 8 loops ≤ 100 µs on 2 cores; contact ≤ +30% on 8 loops.

mod api;

use api::{compile, BarMode, ContactMode, Workspace};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use origami_fpm::integrator::step;
use origami_fpm::{Model, Scene, State};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a case is set up.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Case {
    /// Physical masses, elastic bars, Δt = 5 µs, with contact (`auto`) or without.
    Physical { contact: bool },
    /// Paper's regime (masses ×4e4), elastic bars, Δt = 1 ms, with contact (`auto`) or without.
    PaperElastic { contact: bool },
    /// Paper's regime, rigid bars, Δt = 20 ms, no contact.
    PaperRigid,
}

impl Case {
    /// The label's part after the thread count, before the window's start.
    fn name(self) -> &'static str {
        match self {
            Case::Physical { contact: false } => "no-contact",
            Case::Physical { contact: true } => "contact",
            Case::PaperElastic { contact: false } => "paper-elastic-1ms",
            Case::PaperElastic { contact: true } => "paper-contact-1ms",
            Case::PaperRigid => "paper-rigid-20ms",
        }
    }

    /// The window's start in the label: `@1ms` (Δt = 5 µs), `@3s` (Δt = 1 ms), none at 0.
    fn at(self, from: u64) -> String {
        match (from, self) {
            (0, _) => String::new(),
            (_, Case::Physical { .. }) => format!("@{}ms", from / 200),
            _ => format!("@{}s", from / 1000),
        }
    }
}

fn resch(loops: u32, case: Case) -> Model {
    let mut scene = Scene::default(); // Resch, Ice paper
    scene.pattern.loops = Some(loops);
    let contact = match case {
        Case::Physical { contact } | Case::PaperElastic { contact } => contact,
        Case::PaperRigid => false,
    };
    scene.contact.mode = if contact { ContactMode::Auto } else { ContactMode::Off };
    match case {
        Case::Physical { .. } => scene.solver.dt = 5e-6.into(),
        Case::PaperElastic { .. } => {
            scene.solver.mass_scaling = 4e4.into();
            scene.solver.dt = 1e-3.into();
        }
        Case::PaperRigid => {
            scene.solver.mass_scaling = 4e4.into();
            scene.solver.bars = BarMode::Rigid;
            scene.solver.dt = 2e-2.into();
        }
    }
    compile(&scene).expect("bench scene builds")
}

/// Steps per window: the snapshot is restored after this many.
const WINDOW: u64 = 1000;

/// (loops, threads of the pool, case, window start in steps): the physical-mass windows run
/// from 1 to 6 ms, past the release of the folded stacks in the first steps (one solve of
/// ~18 000 contact rows at 8 loops, once per run); the paper-regime ones from 0, 3 s (stacks
/// opening), 20 s (quiet) and 48 s (sustained late contacts), for 1 s (20 s with rigid bars).
fn cases() -> Vec<(u32, usize, Case, u64)> {
    let (off, auto) = (Case::Physical { contact: false }, Case::Physical { contact: true });
    let mut cases = vec![(1, 2, off, 200), (4, 2, auto, 200)];
    for loops in [3, 8, 16] {
        for threads in [1, 2] {
            cases.push((loops, threads, off, 200));
            cases.push((loops, threads, auto, 200));
        }
    }
    cases.push((3, 2, Case::PaperElastic { contact: false }, 0));
    cases.push((3, 2, Case::PaperRigid, 0));
    cases.push((8, 2, Case::PaperElastic { contact: false }, 0));
    for from in [3_000, 20_000, 48_000] {
        for contact in [false, true] {
            cases.push((8, 2, Case::PaperElastic { contact }, from));
        }
    }
    cases.push((8, 2, Case::PaperRigid, 0));
    cases
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    // One model per scene, shared by its cases on 1 and on 2 threads.
    let mut models: HashMap<(u32, Case), Arc<Model>> = HashMap::new();
    for (loops, threads, case, from) in cases() {
        let model = Arc::clone(
            models
                .entry((loops, case))
                .or_insert_with(|| Arc::new(resch(loops, case))),
        );
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let label = format!("{loops}-loop/{threads}-threads/{}{}", case.name(), case.at(from));
        group.throughput(Throughput::Elements((model.bars() + model.creases()) as u64));
        // The state and workspace at the window's start, stepped there on the first call.
        let mut snapshot: Option<(State, Workspace)> = None;
        // The running state and how many steps of the window it has taken.
        let mut running: Option<(State, Workspace)> = None;
        let mut done = 0u64;
        group.bench_function(BenchmarkId::from_parameter(label), |b| {
            // Steps run inside the pool, as in `origami_fpm::run`: a parallel loop started from
            // a thread outside the pool would pay a cross-thread wake-up per loop.
            let start = snapshot.get_or_insert_with(|| {
                pool.install(|| {
                    let mut ws = Workspace::new(&model);
                    let mut state = State::new(&model);
                    for _ in 0..from {
                        step(&model, &mut state, &mut ws);
                    }
                    (state, ws)
                })
            });
            let (state, ws) = running.get_or_insert_with(|| start.clone());
            b.iter_custom(|iters| {
                pool.install(|| {
                    let mut elapsed = Duration::ZERO;
                    let mut left = iters;
                    while left > 0 {
                        if done == WINDOW {
                            (*state, *ws) = start.clone();
                            done = 0;
                        }
                        let n = left.min(WINDOW - done);
                        let started = Instant::now();
                        for _ in 0..n {
                            step(&model, state, ws);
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
