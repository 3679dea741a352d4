//! `state-hash SCENE.toml LOOPS T_END THREADS`: runs the scene (with `pattern.loops`,
//! `solver.t_end` and `solver.threads` replaced; `-` keeps the scene's value) and prints a hash of the final state's bits
//! (positions, previous positions, velocities, crease angles and directions, work terms,
//! counters) and of every energy sample, with the step, contact event and pass counts.
//! Two builds that print the same hashes ran bitwise the same trajectory.

use origami_fpm::{compile, run, NoObserver, Scene, State};
use origami_fpm_diagnostics::Fnv;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, loops, t_end, threads] = &args[..] else {
        eprintln!("usage: state-hash SCENE.toml LOOPS T_END THREADS");
        return ExitCode::from(2);
    };
    match hash(scene, loops, t_end, threads) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn hash(scene: &str, loops: &str, t_end: &str, threads: &str) -> Result<String, String> {
    let mut scene = Scene::load(Path::new(scene)).map_err(|e| e.to_string())?;
    if loops != "-" {
        scene.pattern.loops = Some(loops.parse().map_err(|e| format!("LOOPS: {e}"))?);
    }
    if t_end != "-" {
        scene.solver.t_end = t_end.parse().map_err(|e| format!("T_END: {e}"))?;
    }
    if threads != "-" {
        scene.solver.threads = threads.parse().map_err(|e| format!("THREADS: {e}"))?;
    }
    let model = compile(&scene).map_err(|e| e.to_string())?;
    let mut state = State::new(&model);
    let started = std::time::Instant::now();
    let report = run(&model, &mut state, &mut NoObserver).map_err(|e| e.to_string())?;
    let s = &state;
    let mut h = Fnv::default();
    for v in s.position.iter().chain(&s.prev_position).chain(&s.velocity) {
        h.floats(v.iter());
    }
    h.floats(&s.crease_theta);
    h.floats(s.crease_dir.iter().flatten());
    h.floats(&[
        s.time,
        s.damping_work,
        s.contact_work,
        s.damping_power,
        s.contact_power,
        s.actuation_work,
        s.contact_max_penetration,
    ]);
    for n in [
        s.step,
        s.contact_events,
        s.contact_passes,
        s.contact_zone_steps,
        s.contact_unresolved_steps,
    ] {
        h.add(n);
    }
    let mut e = Fnv::default();
    for x in &report.energy.history {
        let terms = [
            x.time,
            x.stored,
            x.released,
            x.remaining,
            x.strain,
            x.kinetic,
            x.damping,
            x.contact,
        ];
        e.floats(terms.iter().chain([&x.actuation]));
    }
    Ok(format!(
        "state {:016x} energy {:016x} steps {} events {} passes {} stop {:?} wall {:.1}s",
        h.0,
        e.0,
        s.step,
        s.contact_events,
        s.contact_passes,
        report.stop_reason,
        started.elapsed().as_secs_f64()
    ))
}
