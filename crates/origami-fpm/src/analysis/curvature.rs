//! Curvature of the unfolded surface (paper §5.3, Fig. 6(g)).
//!
//! The top-surface mesh has one vertex per tuck, at its axis (the centroid of the tuck's
//! three edge midpoints, which meet when folded and open apart as it unfolds), and one face
//! per top triangle whose three sides belong to three tucks of the pattern. On it:
//! * Gaussian curvature per interior vertex: angle defect (2π − Σ corner angles) over the
//!   mixed area (Meyer, Desbrun, Schröder & Barr 2003);
//! * mean curvature per interior vertex: half the cotangent Laplacian of the position over the
//!   same area;
//! * principal curvatures k1 ≥ k2 of one least-squares quadric z = a·x² + b·x·y + c·y² + d·x
//!   + e·y + f fitted in the frame of the vertices' best plane, normal up (+z of the sheet).
//!
//! Signs are those of a sphere with outward normals (normals up, the top side of the sheet):
//! a dome bulging up has H > 0 and k1, k2 > 0; a bowl the opposite;
//! * a class: `flat` if |k|·R < 0.05 for both (R the mesh radius), `dome` if both are
//!   significant with one sign, `saddle` with opposite signs, `cylinder` if one is
//!   significant and the other below 0.2 of it.

use crate::model::Model;
use crate::pattern::CreaseKind;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::BTreeMap;
use std::f64::consts::TAU;

/// Below this |k|·R a principal curvature counts as zero.
pub const FLAT: f64 = 0.05;
/// A cylinder's smaller principal curvature is below this fraction of the larger.
pub const CYLINDER: f64 = 0.2;

/// The top-surface mesh of a Resch model: which particles make each vertex, and the faces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TopMesh {
    /// (vertices) the particles averaged into each vertex (a tuck's three edge midpoints).
    pub vertex_particles: Vec<Vec<u32>>,
    /// (vertices) the tuck of each vertex.
    pub vertex_tuck: Vec<u32>,
    /// (faces × 3) vertices of each face, counter-clockwise seen from +z in the flat state.
    pub faces: Vec<[u32; 3]>,
}

impl TopMesh {
    /// The mesh of `model`; empty if it has no tucks.
    pub fn of(model: &Model) -> TopMesh {
        let mut mids: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (c, n) in model.crease_nodes.iter().enumerate() {
            if let (CreaseKind::Y, Some(t)) = (model.crease_kind[c], model.crease_tuck[c]) {
                let list = mids.entry(t).or_default();
                for p in [n[0], n[3]] {
                    if !list.contains(&p) {
                        list.push(p);
                    }
                }
            }
        }
        let mut mesh = TopMesh::default();
        let mut vertex_of: BTreeMap<u32, u32> = BTreeMap::new();
        for (t, mut list) in mids {
            list.sort_unstable();
            vertex_of.insert(t, mesh.vertex_particles.len() as u32);
            mesh.vertex_particles.push(list);
            mesh.vertex_tuck.push(t);
        }
        // Tuck of every edge that is a tuck edge.
        let mut edge_tuck: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for (c, n) in model.crease_nodes.iter().enumerate() {
            if let (CreaseKind::TuckEdge, Some(t)) = (model.crease_kind[c], model.crease_tuck[c]) {
                edge_tuck.insert(crate::pattern::edge_key(n[1], n[2]), t);
            }
        }
        for tri in &model.panel_nodes {
            let tucks: Option<Vec<u32>> = (0..3)
                .map(|k| {
                    edge_tuck
                        .get(&crate::pattern::edge_key(tri[k], tri[(k + 1) % 3]))
                        .copied()
                })
                .collect();
            let Some(tucks) = tucks else { continue };
            let Some(v) = tucks
                .iter()
                .map(|t| vertex_of.get(t).copied())
                .collect::<Option<Vec<u32>>>()
            else {
                continue;
            };
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
                continue;
            }
            let mut face = [v[0], v[1], v[2]];
            let flat = |f: &[u32; 3]| f.map(|i| centroid(&model.particle_flat, &mesh.vertex_particles[i as usize]));
            let x = flat(&face);
            if (x[1] - x[0]).cross(&(x[2] - x[0])).z < 0.0 {
                face.swap(1, 2);
            }
            mesh.faces.push(face);
        }
        mesh
    }

    /// Vertex positions for particle positions `x`, m.
    pub fn positions(&self, x: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        self.vertex_particles.iter().map(|ps| centroid(x, ps)).collect()
    }
}

fn centroid(x: &[Vector3<f64>], ps: &[u32]) -> Vector3<f64> {
    ps.iter().map(|&p| x[p as usize]).sum::<Vector3<f64>>() / ps.len() as f64
}

/// Curvatures of a triangle mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Curvature {
    /// (vertices) Gaussian curvature, 1/m²; NaN on the boundary.
    pub gaussian: Vec<f64>,
    /// (vertices) mean curvature, 1/m (a sphere with outward normals has H = +1/R); NaN on
    /// the boundary.
    pub mean: Vec<f64>,
    /// Principal curvatures of the quadric fit, k1 ≥ k2, 1/m (normal: the fit plane's, +z).
    pub k1: f64,
    /// The smaller principal curvature, 1/m.
    pub k2: f64,
    /// Radius of the mesh about its centroid, m (the scale of the class thresholds).
    pub radius: f64,
    /// `"dome"`, `"saddle"`, `"cylinder"` or `"flat"`.
    pub class: &'static str,
}

impl Curvature {
    /// Mean of the interior vertices' Gaussian curvature, 1/m².
    pub fn gaussian_mean(&self) -> f64 {
        mean_finite(&self.gaussian)
    }
    /// Mean of the interior vertices' mean curvature, 1/m.
    pub fn mean_mean(&self) -> f64 {
        mean_finite(&self.mean)
    }
}

fn mean_finite(v: &[f64]) -> f64 {
    let (s, n) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Curvatures of the mesh `faces` over `x` (at least one interior vertex for the vertex
/// fields; six vertices for the fit).
pub fn curvature(x: &[Vector3<f64>], faces: &[[u32; 3]]) -> Curvature {
    let nv = x.len();
    let mut angle_sum = vec![0.0; nv];
    let mut area = vec![0.0; nv];
    let mut laplace = vec![Vector3::zeros(); nv];
    let mut normal = vec![Vector3::zeros(); nv];
    let mut edge_count: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for f in faces {
        for k in 0..3 {
            *edge_count
                .entry(crate::pattern::edge_key(f[k], f[(k + 1) % 3]))
                .or_default() += 1;
        }
        let p = f.map(|i| x[i as usize]);
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let tri_area = 0.5 * n.norm();
        for k in 0..3 {
            let (i, j, l) = (k, (k + 1) % 3, (k + 2) % 3);
            let (a, b) = (p[j] - p[i], p[l] - p[i]);
            let angle = a.angle(&b);
            angle_sum[f[i] as usize] += angle;
            normal[f[i] as usize] += n;
            // Cotangent weights: the angle at i weighs the opposite edge j–l.
            let cot = a.dot(&b) / a.cross(&b).norm();
            let d = p[j] - p[l];
            laplace[f[j] as usize] += d * (0.5 * cot);
            laplace[f[l] as usize] -= d * (0.5 * cot);
            // Mixed area (Voronoi for non-obtuse triangles).
            let obtuse = (0..3).any(|m| {
                let (u, v) = (p[(m + 1) % 3] - p[m], p[(m + 2) % 3] - p[m]);
                u.dot(&v) < 0.0
            });
            area[f[i] as usize] += if !obtuse {
                let (cot_j, cot_l) = (cot_at(&p, j), cot_at(&p, l));
                ((p[l] - p[i]).norm_squared() * cot_j + (p[j] - p[i]).norm_squared() * cot_l) / 8.0
            } else if a.dot(&b) < 0.0 {
                tri_area / 2.0
            } else {
                tri_area / 4.0
            };
        }
    }
    let mut boundary = vec![false; nv];
    for (&(a, b), &n) in &edge_count {
        if n == 1 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    let used: Vec<bool> = {
        let mut u = vec![false; nv];
        for f in faces {
            for &i in f {
                u[i as usize] = true;
            }
        }
        u
    };
    let mut gaussian = vec![f64::NAN; nv];
    let mut mean = vec![f64::NAN; nv];
    for i in 0..nv {
        if boundary[i] || !used[i] || area[i] <= 0.0 {
            continue;
        }
        gaussian[i] = (TAU - angle_sum[i]) / area[i];
        // The cotangent Laplacian over the area is the mean-curvature normal 2H·n (Meyer et
        // al.); its normal part, so that tangential noise of irregular meshes drops out.
        let hn = laplace[i] / area[i];
        let n = normal[i].normalize();
        mean[i] = 0.5 * hn.dot(&n);
    }
    let (k1, k2, radius) = quadric_principal(x, &used);
    let class = classify(k1, k2, radius);
    Curvature {
        gaussian,
        mean,
        k1,
        k2,
        radius,
        class,
    }
}

fn cot_at(p: &[Vector3<f64>; 3], m: usize) -> f64 {
    let (u, v) = (p[(m + 1) % 3] - p[m], p[(m + 2) % 3] - p[m]);
    u.dot(&v) / u.cross(&v).norm()
}

/// Principal curvatures k1 ≥ k2 of the least-squares quadric through the used vertices, in
/// the frame of their best plane (normal oriented to +z), and the mesh radius.
fn quadric_principal(x: &[Vector3<f64>], used: &[bool]) -> (f64, f64, f64) {
    let pts: Vec<Vector3<f64>> = x.iter().zip(used).filter(|(_, &u)| u).map(|(p, _)| *p).collect();
    if pts.len() < 6 {
        return (f64::NAN, f64::NAN, 0.0);
    }
    let c = pts.iter().sum::<Vector3<f64>>() / pts.len() as f64;
    let cov = pts
        .iter()
        .fold(Matrix3::zeros(), |m, p| m + (p - c) * (p - c).transpose());
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let (e1, e2) = (
        eig.eigenvectors.column(order[0]).into_owned(),
        eig.eigenvectors.column(order[1]).into_owned(),
    );
    let mut n = eig.eigenvectors.column(order[2]).into_owned();
    let mut e2 = e2;
    if n.z < 0.0 {
        n = -n;
        e2 = -e2;
    }
    let radius = pts.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    // Normal equations of z = a x² + b xy + c y² + d x + e y + f.
    let mut ata = nalgebra::Matrix6::<f64>::zeros();
    let mut atb = nalgebra::Vector6::<f64>::zeros();
    for p in &pts {
        let r = p - c;
        let (u, v, w) = (r.dot(&e1) / radius, r.dot(&e2) / radius, r.dot(&n) / radius);
        let row = nalgebra::Vector6::new(u * u, u * v, v * v, u, v, 1.0);
        ata += row * row.transpose();
        atb += row * w;
    }
    let Some(q) = ata.lu().solve(&atb) else {
        return (f64::NAN, f64::NAN, radius);
    };
    // Curvatures at the fit's centre: Hessian over (1 + |∇|²)^(3/2) in the plane frame
    // (the tilt is small: the plane is the best fit), in units of 1/radius.
    let g2 = q[3] * q[3] + q[4] * q[4];
    // Negated: a cap bulging towards +n (z = −r²/2R) has positive curvatures.
    let h = -nalgebra::Matrix2::new(2.0 * q[0], q[1], q[1], 2.0 * q[2]) / (1.0 + g2).powf(1.5) / radius;
    let ev = SymmetricEigen::new(h).eigenvalues;
    (ev[0].max(ev[1]), ev[0].min(ev[1]), radius)
}

/// The class of principal curvatures (thresholds [`FLAT`], [`CYLINDER`]).
pub fn classify(k1: f64, k2: f64, radius: f64) -> &'static str {
    if !(k1.is_finite() && k2.is_finite()) {
        return "flat";
    }
    let (big, small) = if k1.abs() >= k2.abs() { (k1, k2) } else { (k2, k1) };
    if big.abs() * radius < FLAT {
        "flat"
    } else if small.abs() < CYLINDER * big.abs() || small.abs() * radius < FLAT {
        "cylinder"
    } else if big * small > 0.0 {
        "dome"
    } else {
        "saddle"
    }
}
