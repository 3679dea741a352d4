//! Curvature of analytic surfaces sampled on the top-surface mesh type (a triangular lattice,
//! six triangles per vertex), and of the paper's unfolded shapes.

use crate::support::resch_paper;
use nalgebra::Vector3;
use origami_fpm::analysis::curvature::{curvature, TopMesh};
use origami_fpm::analysis::surface_curvature;
use origami_fpm::scene::BarMode;
use origami_fpm::{run, NoObserver, State};

/// A hexagonal patch of the triangular lattice of spacing h with `rings` rings, lifted by
/// `z(x, y)`; vertex 0 is the centre.
fn lattice(rings: i32, h: f64, z: impl Fn(f64, f64) -> f64) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let mut index = std::collections::BTreeMap::new();
    let mut x = Vec::new();
    let hex = |i: i32, j: i32| i.abs().max(j.abs()).max((i + j).abs());
    let mut coords: Vec<(i32, i32)> = Vec::new();
    for i in -rings..=rings {
        for j in -rings..=rings {
            if hex(i, j) <= rings {
                coords.push((i, j));
            }
        }
    }
    coords.sort_by_key(|&(i, j)| (hex(i, j), i, j));
    for &(i, j) in &coords {
        let (px, py) = (h * (i as f64 + 0.5 * j as f64), h * (3f64.sqrt() / 2.0 * j as f64));
        index.insert((i, j), x.len() as u32);
        x.push(Vector3::new(px, py, z(px, py)));
    }
    let mut faces = Vec::new();
    for &(i, j) in &coords {
        for tri in [
            [(i, j), (i + 1, j), (i, j + 1)],
            [(i + 1, j), (i + 1, j + 1), (i, j + 1)],
        ] {
            if let (Some(&a), Some(&b), Some(&c)) = (index.get(&tri[0]), index.get(&tri[1]), index.get(&tri[2])) {
                faces.push([a, b, c]);
            }
        }
    }
    (x, faces)
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    println!("{what}: {got:.6e} (analytic {want:.6e})");
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-300),
        "{what}: {got:e} vs {want:e}"
    );
}

#[test]
fn sphere_cylinder_and_saddle_match_their_analytic_curvatures() {
    let r = 40.0;
    let (x, f) = lattice(6, 1.0, |a, b| (r * r - a * a - b * b).sqrt() - r);
    let c = curvature(&x, &f);
    close(c.gaussian[0], 1.0 / (r * r), 0.02, "sphere K");
    close(c.mean[0], 1.0 / r, 0.02, "sphere H");
    close(c.k1, 1.0 / r, 0.02, "sphere k1");
    close(c.k2, 1.0 / r, 0.02, "sphere k2");
    assert_eq!(c.class, "dome");

    let (x, f) = lattice(6, 1.0, |a, _| (r * r - a * a).sqrt() - r);
    let c = curvature(&x, &f);
    assert!(c.gaussian[0].abs() < 0.02 / (r * r), "cylinder K {:e}", c.gaussian[0]);
    close(c.mean[0], 0.5 / r, 0.02, "cylinder H");
    close(c.k1, 1.0 / r, 0.02, "cylinder k1");
    assert!(c.k2.abs() < 0.02 / r, "cylinder k2 {:e}", c.k2);

    let (x, f) = lattice(6, 1.0, |a, b| (a * a - b * b) / (2.0 * r));
    let c = curvature(&x, &f);
    close(c.gaussian[0], -1.0 / (r * r), 0.02, "saddle K");
    assert!(c.mean[0].abs() < 0.02 / r, "saddle H {:e}", c.mean[0]);
    close(c.k1, 1.0 / r, 0.02, "saddle k1");
    close(c.k2, -1.0 / r, 0.02, "saddle k2");
}

#[test]
fn classes_of_strongly_curved_surfaces() {
    let r = 8.0; // mesh radius 6: k·R well above the flat threshold
    let class = |z: &dyn Fn(f64, f64) -> f64| {
        let (x, f) = lattice(6, 1.0, z);
        curvature(&x, &f).class
    };
    assert_eq!(class(&|a, b| (r * r - a * a - b * b).sqrt() - r), "dome");
    assert_eq!(class(&|a, b| r - (r * r - a * a - b * b).sqrt()), "dome"); // a bowl, same class
    assert_eq!(class(&|a, _| (r * r - a * a).sqrt() - r), "cylinder");
    assert_eq!(class(&|a, b| (a * a - b * b) / (2.0 * r)), "saddle");
    assert_eq!(class(&|_, _| 0.0), "flat");
}

#[test]
fn the_top_mesh_has_one_vertex_per_tuck_and_a_face_per_inner_top_triangle() {
    for (loops, tucks) in [(2u32, 7usize), (3, 19), (4, 37)] {
        let model = origami_fpm::compile(&resch_paper(loops)).unwrap();
        let mesh = TopMesh::of(&model);
        assert_eq!(mesh.vertex_particles.len(), tucks);
        assert!(mesh.vertex_particles.iter().all(|p| p.len() == 3));
        // Faces: the lattice triangles between included tucks, 6·(n−1)² for n loops.
        assert_eq!(mesh.faces.len(), 6 * (loops as usize - 1).pow(2), "{loops} loops");
    }
}

fn final_curvature(loops: u32, neutral: f64) -> origami_fpm::analysis::curvature::Curvature {
    let mut s = resch_paper(loops);
    s.creases.neutral_angle_deg = neutral;
    s.solver.bars = BarMode::Rigid;
    s.solver.dt = 2e-2.into();
    s.solver.threads = 0;
    s.solver.rest_tolerance = 1e-6;
    s.solver.t_end = 600.0;
    let model = origami_fpm::compile(&s).unwrap();
    let mut state = State::new(&model);
    run(&model, &mut state, &mut NoObserver).unwrap();
    surface_curvature(&model, &state).unwrap()
}

#[test]
fn four_loops_at_120_degrees_unfold_into_a_dome() {
    let c = final_curvature(4, 120.0);
    println!(
        "4 loops, 120°: {} (k1 {:.3} 1/m, k2 {:.3} 1/m, mean K {:.3} 1/m², R {:.3} m)",
        c.class,
        c.k1,
        c.k2,
        c.gaussian_mean(),
        c.radius
    );
    assert_eq!(c.class, "dome");
    assert!(
        c.gaussian_mean() > 0.0 && c.k1 > 0.0 && c.k2 > 0.0,
        "bulging up, normals up"
    );
}

#[test]
fn eight_loops_at_120_degrees_have_gaussian_curvature_of_both_signs() {
    let c = final_curvature(8, 120.0);
    let inner: Vec<f64> = c.gaussian.iter().copied().filter(|k| k.is_finite()).collect();
    let (pos, neg) = (
        inner.iter().filter(|&&k| k > 0.0).count(),
        inner.iter().filter(|&&k| k < 0.0).count(),
    );
    println!(
        "8 loops, 120°: {} ({pos} vertices K > 0, {neg} K < 0; k1 {:.3}, k2 {:.3})",
        c.class, c.k1, c.k2
    );
    assert!(pos > 0 && neg > 0);
}
