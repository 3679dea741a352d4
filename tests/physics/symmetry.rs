//! D3 symmetry of the 3-loop unfolding in the paper's regime, and a diagnostic that follows the
//! larger ones on and off the symmetric states.

use crate::common::{resch_paper, simple_fold};
use nalgebra::{Matrix3, Vector3};
use origami_fpm::analysis::{
    crease_angles, energy::EnergySample, symmetry::symmetry_deviation, symmetry::symmetry_deviations,
};
use origami_fpm::contact::ContactMode;
use origami_fpm::forces::Workspace;
use origami_fpm::integrator::step;
use origami_fpm::io::summary::{summary, symmetry_summary};
use origami_fpm::{run, Model, NoObserver, Scene, State};
use std::path::Path;

#[test]
fn three_loop_unfolding_stays_d3_symmetric() {
    let mut scene = resch_paper(3);
    scene.solver.t_end = 40.0;
    let model = Model::build(&scene).unwrap();
    assert_eq!(model.crease_symmetries.len(), 2, "rotation and mirror");
    let start = symmetry_deviation(&model, &model.crease_initial);
    assert!(start < 1e-9, "start state deviates by {start:e} rad");
    let mut state = State::new(&model);
    let report = run(&model, &mut state, &mut NoObserver).unwrap();
    let theta = crease_angles(&model, &state);
    let dev = symmetry_deviation(&model, &theta);
    eprintln!("3 loops, paper's regime: D3 deviation {dev:.3e} rad at the end");
    assert!(dev < 1e-6, "final dihedrals deviate from D3 by {dev:e} rad");
    // The summary reports the same figures per generator.
    let [rotation, mirror] = symmetry_deviations(&model, &theta)[..] else {
        panic!("two generators")
    };
    let s = &summary(&model, &state, &report)["symmetry"];
    assert_eq!(s["rotation_rad"].as_f64(), Some(rotation));
    assert_eq!(s["mirror_rad"].as_f64(), Some(mirror));
    assert_eq!(dev, rotation.max(mirror));
    // It did unfold: every Y crease opened well past 30°.
    let min_y = (0..model.creases())
        .filter(|&c| model.crease_kind[c] == origami_fpm::pattern::CreaseKind::Y)
        .map(|c| theta[c].to_degrees())
        .fold(f64::MAX, f64::min);
    assert!(min_y > 30.0, "a Y crease stayed at {min_y}°");
}

/// A pattern with no symmetries reports none.
#[test]
fn a_pattern_without_symmetries_reports_none() {
    let model = Model::build(&simple_fold(1.0, 104.05)).unwrap();
    assert!(model.crease_symmetries.is_empty());
    assert!(symmetry_summary(&model, &model.crease_initial).is_null());
}

/// The D3 group as particle permutations: the identity, the two rotations, and the mirror
/// composed with each (`group[g][p]` is the image of particle p).
fn d3_group(model: &Model) -> Vec<Vec<u32>> {
    let [r, m] = [&model.particle_symmetries[0], &model.particle_symmetries[1]];
    let id: Vec<u32> = (0..r.len() as u32).collect();
    let r2: Vec<u32> = id.iter().map(|&p| r[r[p as usize] as usize]).collect();
    let rotations = [id, r.clone(), r2];
    let mirrored: Vec<Vec<u32>> = rotations
        .iter()
        .map(|k| k.iter().map(|&p| m[p as usize]).collect())
        .collect();
    rotations.into_iter().chain(mirrored).collect()
}

/// Replaces positions, previous positions and velocities by their average over `group`, each
/// image brought back by its best rigid fit (orthogonal, reflection allowed; Kabsch). Returns
/// the largest position change, m.
fn project_onto_symmetric(group: &[Vec<u32>], state: &mut State) -> f64 {
    let x = &state.position;
    let centre: Vector3<f64> = x.iter().sum::<Vector3<f64>>() / x.len() as f64;
    let fits: Vec<Matrix3<f64>> = group
        .iter()
        .map(|g| {
            let h: Matrix3<f64> = (0..x.len())
                .map(|p| (x[g[p] as usize] - centre) * (x[p] - centre).transpose())
                .sum();
            let svd = h.svd(true, true);
            svd.v_t.unwrap().transpose() * svd.u.unwrap().transpose()
        })
        .collect();
    let average = |v: &[Vector3<f64>], about: Vector3<f64>| -> Vec<Vector3<f64>> {
        (0..v.len())
            .map(|p| {
                let sum: Vector3<f64> = group
                    .iter()
                    .zip(&fits)
                    .map(|(g, q)| q * (v[g[p] as usize] - about))
                    .sum();
                sum / group.len() as f64 + about
            })
            .collect()
    };
    let position = average(&state.position, centre);
    let moved = position
        .iter()
        .zip(&state.position)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    state.prev_position = average(&state.prev_position, centre);
    state.velocity = average(&state.velocity, Vector3::zeros());
    state.position = position;
    moved
}

/// Diagnostic (ignored; docs/contact.md, "Why the mirrors break"): `examples/resch-3-paper.toml` with
/// `SYMMETRY_CASE="loops:θN:t_end"` (default 6:120:300, θN in degrees, t_end in s), contact
/// auto, run twice in lockstep: free, and projected onto the D3-symmetric states every 10
/// steps. Every `PRINT_EVERY` s (default 25) it prints, for each, the deviations from the
/// rotation and the mirror, the spring energy left and the contact counts, and the largest
/// projection move since the last line: the projected run's moves stay rounding-sized until it
/// meets a contact that no symmetric correction resolves.
#[test]
#[ignore]
fn symmetric_projection_report() {
    let case = std::env::var("SYMMETRY_CASE").unwrap_or_else(|_| "6:120:300".into());
    let f: Vec<f64> = case
        .split(':')
        .map(|v| v.parse().expect("SYMMETRY_CASE=loops:θN:t_end"))
        .collect();
    let every: f64 = std::env::var("PRINT_EVERY").map_or(25.0, |v| v.parse().unwrap());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/resch-3-paper.toml");
    let mut scene = Scene::load(&path).unwrap();
    scene.pattern.loops = Some(f[0] as u32);
    scene.creases.neutral_angle_deg = f[1];
    scene.contact.mode = ContactMode::Auto;
    scene.solver.threads = 1;
    let model = Model::build(&scene).unwrap();
    let group = d3_group(&model);
    let stored = model.stored_energy();
    // A step evaluates the forces at its start itself: no evaluation before the first is needed
    // (bitwise the same as `run`, which evaluates once for its start sample).
    let mut runs: Vec<(State, Workspace)> = (0..2).map(|_| (State::new(&model), Workspace::new(&model))).collect();
    let (mut moved, mut next) = (0.0f64, every);
    let end = (f[2] / model.opt.dt).round() as u64;
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| {
        for n in 1..=end {
            for (k, (state, ws)) in runs.iter_mut().enumerate() {
                step(&model, state, ws);
                if k == 1 && n % 10 == 0 {
                    moved = moved.max(project_onto_symmetric(&group, state));
                }
            }
            if runs[0].0.time + 1e-9 < next && n < end {
                continue;
            }
            for (name, (state, ws)) in ["free", "projected"].iter().zip(&runs) {
                let d = symmetry_deviations(&model, &crease_angles(&model, state));
                let e = EnergySample::take(&model, state, ws, stored);
                println!(
                    "t {:.1} s {name}: rotation {:.2e}, mirror {:.2e} rad; spring energy left {:.7e} J; {} events, {} passes, {} zone steps",
                    state.time, d[0], d[1], e.remaining, state.contact_events, state.contact_passes, state.contact_zone_steps
                );
            }
            println!("  projection moved particles up to {moved:.2e} m");
            moved = 0.0;
            next += every;
        }
    });
}
