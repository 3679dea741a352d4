//! What MCAP logging costs a run: the 3-loop pattern in the paper's regime (Δt = 1 ms,
//! masses ×4e4) run for 20 s of simulated time, without a log and with 60 frames per simulated
//! second (a frame every 17 steps) written to a temporary file. Target: ≤ +10%.

mod api;

use api::{compile, ContactMode};
use criterion::{criterion_group, criterion_main, Criterion};
use origami_fpm::io::mcap_log::McapLog;
use origami_fpm::{run, NoObserver, Scene, State};
use std::time::Instant;

fn scene() -> Scene {
    let mut s = Scene::default();
    s.pattern.loops = Some(3);
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = 4e4.into();
    s.solver.t_end = 20.0;
    s.solver.threads = 1;
    // (What is measured is the logging; contact would only add the same time to both.)
    s.contact.mode = ContactMode::Off;
    s
}

fn bench_mcap(c: &mut Criterion) {
    let model = compile(&scene()).expect("bench scene builds");
    let path = std::env::temp_dir().join(format!("origami-fpm-bench-{}.mcap", std::process::id()));
    let mut group = c.benchmark_group("run-3-loop-paper-20s");
    group.sample_size(10);
    group.bench_function("no-log", |b| {
        b.iter_custom(|iters| {
            let started = Instant::now();
            for _ in 0..iters {
                let mut state = State::new(&model);
                run(&model, &mut state, &mut NoObserver).expect("run");
            }
            started.elapsed()
        })
    });
    group.bench_function("mcap-60-frames-per-s", |b| {
        b.iter_custom(|iters| {
            let started = Instant::now();
            for _ in 0..iters {
                let mut state = State::new(&model);
                let mut log = McapLog::create(&model, &path, 1.0 / 60.0, false).expect("log");
                log.start(&model, &state);
                let report = run(&model, &mut state, &mut log).expect("run");
                log.log(&model, &state, &report.final_energy());
                log.finish().expect("finish");
            }
            started.elapsed()
        })
    });
    group.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, bench_mcap);
criterion_main!(benches);
