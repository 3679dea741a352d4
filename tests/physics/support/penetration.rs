//! An independent penetration check for panel meshes (shares no code with the contact
//! solver): all pairs of panels, edge-through-triangle tests, and for panels hinged on a crease
//! the tracked dihedral leaving [0, 2π]. The contact tests measure penetrations with it, never
//! with the contact code's own figures. (`origami-fpm-diagnostics` compiles this same file for
//! its `contact-matrix` report.)

use nalgebra::Vector3;
use origami_fpm::{Model, State};

/// One penetration: the two panels (or the crease) and its depth, m.
#[derive(Debug, Clone, Copy)]
pub struct Penetration {
    pub a: usize,
    pub b: usize,
    pub depth: f64,
}

/// Every penetration deeper than `tol` (m) in the state.
pub fn penetrations(model: &Model, state: &State, tol: f64) -> Vec<Penetration> {
    let x = &state.position;
    let panels = &model.panel_nodes;
    let boxes: Vec<(Vector3<f64>, Vector3<f64>)> = panels
        .iter()
        .map(|t| {
            let p = t.map(|v| x[v as usize]);
            (p[0].inf(&p[1]).inf(&p[2]), p[0].sup(&p[1]).sup(&p[2]))
        })
        .collect();
    let mut found = Vec::new();
    for a in 0..panels.len() {
        for b in a + 1..panels.len() {
            let (lo_a, hi_a) = boxes[a];
            let (lo_b, hi_b) = boxes[b];
            if (0..3).any(|d| lo_a[d] > hi_b[d] + tol || lo_b[d] > hi_a[d] + tol) {
                continue;
            }
            let shared: Vec<u32> = panels[a].iter().filter(|v| panels[b].contains(v)).copied().collect();
            if shared.len() >= 2 {
                continue; // hinged: checked through the crease angle below
            }
            let mut depth: f64 = 0.0;
            for (p, q) in [(a, b), (b, a)] {
                let tri = panels[q].map(|v| x[v as usize]);
                for k in 0..3 {
                    let (u, v) = (panels[p][k], panels[p][(k + 1) % 3]);
                    if shared.contains(&u) || shared.contains(&v) {
                        continue; // an edge from a shared vertex meets the other panel only there
                    }
                    depth = depth.max(segment_through_triangle(&x[u as usize], &x[v as usize], &tri, tol));
                }
            }
            if depth > tol {
                found.push(Penetration { a, b, depth });
            }
        }
    }
    for (c, &theta) in state.crease_theta.iter().enumerate() {
        let over = (-theta).max(theta - std::f64::consts::TAU);
        let depth = over * model.crease_length[c];
        if depth > tol {
            found.push(Penetration { a: c, b: c, depth });
        }
    }
    found
}

/// How deep the segment p–q passes through the interior of the triangle: the smaller distance
/// of its ends from the triangle's plane when it crosses inside the triangle, else 0.
pub fn segment_through_triangle(p: &Vector3<f64>, q: &Vector3<f64>, tri: &[Vector3<f64>; 3], tol: f64) -> f64 {
    let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
    let area2 = n.norm();
    let n = n / area2;
    let (dp, dq) = (n.dot(&(p - tri[0])), n.dot(&(q - tri[0])));
    if dp * dq >= 0.0 || dp.abs() <= tol || dq.abs() <= tol {
        return 0.0;
    }
    let hit = p + (q - p) * (dp / (dp - dq));
    // Signed distances of the hit point from each edge, inside the triangle's plane.
    for k in 0..3 {
        let (e0, e1) = (tri[k], tri[(k + 1) % 3]);
        let inward = n.cross(&(e1 - e0)).normalize();
        if inward.dot(&(hit - e0)) <= tol {
            return 0.0;
        }
    }
    dp.abs().min(dq.abs())
}

/// The deepest penetration the independent check finds in a state, m (0 if none).
pub fn deepest_now(model: &Model, state: &State, tol: f64) -> f64 {
    penetrations(model, state, tol)
        .iter()
        .map(|p| p.depth)
        .fold(0.0, f64::max)
}

/// Prints which edges of panels a and b pass through the other, and where their particles are
/// (for the failure message of a test, or the report, that finds a penetration).
pub fn explain(model: &Model, state: &State, a: usize, b: usize, tol: f64) {
    let x = &state.position;
    for (p, q) in [(a, b), (b, a)] {
        let tri = model.panel_nodes[q].map(|v| x[v as usize]);
        for k in 0..3 {
            let (u, v) = (model.panel_nodes[p][k], model.panel_nodes[p][(k + 1) % 3]);
            let d = segment_through_triangle(&x[u as usize], &x[v as usize], &tri, tol);
            if d > 0.0 {
                println!(
                    "    edge {u}-{v} of panel {p} through panel {q} {:?}: depth {d:.3e}",
                    model.panel_nodes[q]
                );
            }
        }
    }
    for v in model.panel_nodes[a].iter().chain(&model.panel_nodes[b]) {
        let y = x[*v as usize] * 1e3;
        println!("    particle {v}: now ({:.4}, {:.4}, {:.4}) mm", y.x, y.y, y.z);
    }
}
