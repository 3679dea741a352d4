//! Target surfaces of an inverse design and the signed distance of a point to them.
//!
//! A design file's `[target]` table ([`TargetSpec`]) names one of five kinds; [`TargetSpec::load`]
//! checks its values, reads its file and compiles it into a [`Target`], which measures the
//! signed distance of a point to the surface, its gradient and the closest point.
//!
//! Frames: the analytic targets (sphere, cylinder, saddle) are given in their own canonical
//! frame, a surface through the origin with normal +z there, and the alignment places the
//! points in it; height fields and meshes are given in the simulation's frame.
//!
//! Signs: the distance is positive on the +z side of the surface at the origin for the
//! analytic targets (outside a dome, inside a bowl), above the surface for a height field, and
//! on the side a mesh triangle's counter-clockwise winding faces.

use crate::error::{Error, Result};
use crate::io::mesh::{degenerate, read_obj};
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::TriMesh;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `[target]` table of a design file: the kind of surface and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TargetSpec {
    /// A sphere through the origin with normal +z there: centre (0, 0, −radius).
    Sphere {
        /// m; > 0 a dome bulging towards +z, < 0 a bowl.
        radius: f64,
    },
    /// A circular cylinder through the origin with normal +z there: centre line through
    /// (0, 0, −radius) along (cos a, sin a, 0).
    Cylinder {
        /// m; > 0 bulging towards +z, < 0 a trough.
        radius: f64,
        /// Direction a of the axis in the xy plane, degrees from +x (the pattern's frame).
        axis_deg: f64,
    },
    /// The saddle (or elliptic paraboloid) z = −½(k1·x² + k2·y²): principal curvatures k1
    /// along x and k2 along y at the origin, signed as the curvature analysis signs them (both
    /// positive: a cap bulging towards +z; opposite signs: a saddle).
    Saddle {
        /// Curvature along x at the origin, 1/m.
        k1: f64,
        /// Curvature along y at the origin, 1/m.
        k2: f64,
    },
    /// z = f(x, y) from values on a rectilinear grid, in the simulation's frame: either `file`,
    /// or `x`, `y` and `z` inline.
    HeightField {
        /// A CSV grid, relative to the design file: the first row is an empty cell then the x
        /// values (m, ascending); each further row is a y value (m, ascending) then the heights
        /// z (m) at the x values. Blank lines and lines starting with `#` are skipped.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<PathBuf>,
        /// (nx ≥ 2) grid x values, m, strictly ascending.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        x: Option<Vec<f64>>,
        /// (ny ≥ 2) grid y values, m, strictly ascending.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        y: Option<Vec<f64>>,
        /// (ny × nx) heights, m: `z[j][i]` at `(x[i], y[j])`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<Vec<Vec<f64>>>,
    },
    /// A triangle mesh in the simulation's frame: a Wavefront OBJ file (`v` and `f` lines,
    /// polygons fan-triangulated), relative to the design file.
    Mesh {
        /// The OBJ file.
        file: PathBuf,
    },
}

impl TargetSpec {
    /// Checks the values and loads the files (paths relative to `base`, the design file's
    /// folder). Errors name the field, e.g. `target.radius`, or the file and its line.
    pub fn load(&self, base: &Path) -> Result<Target> {
        let surface = match self {
            TargetSpec::Sphere { radius } => Surface::Sphere {
                radius: radius_of(*radius, "target.radius")?,
            },
            TargetSpec::Cylinder { radius, axis_deg } => {
                let radius = radius_of(*radius, "target.radius")?;
                if !axis_deg.is_finite() {
                    return Err(Error::invalid_design(
                        "target.axis_deg",
                        axis_deg,
                        "must be a finite angle (degrees from +x in the xy plane)",
                    ));
                }
                let a = axis_deg.to_radians();
                Surface::Cylinder {
                    radius,
                    axis_deg: *axis_deg,
                    axis: Vector3::new(a.cos(), a.sin(), 0.0),
                }
            }
            TargetSpec::Saddle { k1, k2 } => {
                for (name, k) in [("target.k1", k1), ("target.k2", k2)] {
                    if !k.is_finite() {
                        return Err(Error::invalid_design(name, k, "must be a finite curvature (1/m)"));
                    }
                }
                Surface::Saddle { k1: *k1, k2: *k2 }
            }
            TargetSpec::HeightField { file, x, y, z } => {
                let field = match (file, x, y, z) {
                    (Some(file), None, None, None) => {
                        let path = base.join(file);
                        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
                            path: path.clone(),
                            source,
                        })?;
                        let (x, y, z) = read_grid_csv(&text, &path)?;
                        // The grid's checks name the file and the value within it.
                        HeightField::new(x, y, z, Some(file.clone())).map_err(|e| match e {
                            Error::InvalidDesign { field, value, reason } => Error::SceneSyntax {
                                path: path.clone(),
                                field: Some("target.file".into()),
                                message: format!("{} = {value}: {reason}", field.trim_start_matches("target.")),
                            },
                            e => e,
                        })?
                    }
                    (None, Some(x), Some(y), Some(z)) => HeightField::new(x.clone(), y.clone(), z.clone(), None)?,
                    _ => {
                        return Err(Error::invalid_design(
                            "target.file",
                            file.as_ref().map_or("none".into(), |f| format!("{:?}", f.display())),
                            "a height field takes either `file` (a CSV grid) or all three of `x`, `y` and `z`",
                        ))
                    }
                };
                Surface::HeightField(Box::new(field))
            }
            TargetSpec::Mesh { file } => {
                let path = base.join(file);
                let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
                    path: path.clone(),
                    source,
                })?;
                let (vertices, faces) = read_obj(&text, &path.to_string_lossy()).map_err(|e| match e {
                    Error::SceneSyntax { path, message, .. } => Error::SceneSyntax {
                        path,
                        field: Some("target.file".into()),
                        message,
                    },
                    e => e,
                })?;
                Surface::Mesh(Box::new(MeshSurface::new(vertices, faces, file.clone())?))
            }
        };
        Ok(Target { surface })
    }
}

/// A sphere's or cylinder's radius: non-zero and finite.
fn radius_of(radius: f64, field: &str) -> Result<f64> {
    if radius.is_finite() && radius != 0.0 {
        Ok(radius)
    } else {
        Err(Error::invalid_design(
            field,
            radius,
            "must be non-zero and finite (m; > 0 bulges towards +z, < 0 away from it)",
        ))
    }
}

/// A compiled target surface (see the module's doc for its frame and its sign).
#[derive(Clone, Debug)]
pub struct Target {
    surface: Surface,
}

#[derive(Clone, Debug)]
enum Surface {
    Sphere {
        radius: f64,
    },
    Cylinder {
        radius: f64,
        axis_deg: f64,
        /// Unit axis direction, (cos a, sin a, 0).
        axis: Vector3<f64>,
    },
    Saddle {
        k1: f64,
        k2: f64,
    },
    HeightField(Box<HeightField>),
    Mesh(Box<MeshSurface>),
}

impl Target {
    /// A target of `spec` without files to read (sphere, cylinder, saddle, inline height
    /// field); the same checks as [`TargetSpec::load`].
    pub fn new(spec: &TargetSpec) -> Result<Target> {
        spec.load(Path::new(""))
    }

    /// A mesh target from `vertices` (m) and `faces` (0-based vertex indices, each triangle
    /// counter-clockwise seen from its positive side), in the simulation's frame; `name`
    /// labels messages and [`Target::describe`].
    pub fn mesh(vertices: Vec<Vector3<f64>>, faces: Vec<[u32; 3]>, name: &str) -> Result<Target> {
        Ok(Target {
            surface: Surface::Mesh(Box::new(MeshSurface::new(vertices, faces, name.into())?)),
        })
    }

    /// Signed distance of `q` (target frame, m) to the surface, m, and its gradient ∂d/∂q (a
    /// unit vector: the surface normal at the closest point, pointing to the positive side).
    ///
    /// Sphere and cylinder: exact, positive outside a dome (r > 0) and inside a bowl (r < 0),
    /// i.e. on the +z side at the origin; at the centre (line), where the gradient is
    /// undefined, it is +z. Saddle and height field: the exact closest point on the graph,
    /// found by Newton's method on the foot point from the vertical projection, positive above
    /// the graph; d is C¹ within the surface's reach (|d| below the smallest radius of
    /// curvature), beyond which on the concave side the closest point can jump. Mesh: the
    /// distance to the nearest triangle (parry's BVH projection), signed by that triangle's
    /// normal; d² is C¹ away from the medial axis whatever the sign, and d·∂d/∂q = q − p (p the
    /// closest point), so a least-squares objective in d is C¹ (d itself changes sign across a
    /// triangle's plane beyond the mesh's boundary).
    pub fn distance(&self, q: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (d, n, _) = self.project(q);
        (d, n)
    }

    /// The closest point on the surface to `q` (target frame, m).
    pub fn closest_point(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.project(q).2
    }

    /// Analytic principal curvatures k1 ≥ k2, 1/m, with the sign of
    /// [`analysis::curvature`](crate::analysis::curvature) (normal +z: a dome bulging up has
    /// k > 0): the sphere's and cylinder's everywhere, the saddle's at its origin; `None` for
    /// height fields and meshes.
    pub fn principal_curvatures(&self) -> Option<(f64, f64)> {
        match &self.surface {
            Surface::Sphere { radius } => Some((1.0 / radius, 1.0 / radius)),
            Surface::Cylinder { radius, .. } => {
                let k = 1.0 / radius;
                Some((k.max(0.0), k.min(0.0)))
            }
            Surface::Saddle { k1, k2 } => Some((k1.max(*k2), k1.min(*k2))),
            Surface::HeightField(_) | Surface::Mesh(_) => None,
        }
    }

    /// Canonical short description for reports, e.g. `sphere r = 0.1 m`.
    pub fn describe(&self) -> String {
        match &self.surface {
            Surface::Sphere { radius } => format!("sphere r = {radius} m"),
            Surface::Cylinder { radius, axis_deg, .. } => format!("cylinder r = {radius} m, axis {axis_deg}° from +x"),
            Surface::Saddle { k1, k2 } => format!("saddle k1 = {k1} 1/m, k2 = {k2} 1/m"),
            Surface::HeightField(h) => {
                let (nx, ny) = (h.x.len(), h.y.len());
                let grid = format!(
                    "{nx} × {ny} on x ∈ [{}, {}] m, y ∈ [{}, {}] m",
                    h.x[0],
                    h.x[nx - 1],
                    h.y[0],
                    h.y[ny - 1]
                );
                match &h.file {
                    Some(f) => format!("height field {} ({grid})", f.display()),
                    None => format!("height field {grid}"),
                }
            }
            Surface::Mesh(m) => format!("mesh {} ({} triangles)", m.name.display(), m.mesh.indices().len()),
        }
    }

    /// Whether the target is given in the simulation's frame (height field, mesh) rather than
    /// in its own canonical frame (sphere, cylinder, saddle: through the origin, normal +z).
    pub fn absolute(&self) -> bool {
        matches!(self.surface, Surface::HeightField(_) | Surface::Mesh(_))
    }

    /// Signed distance (m), its gradient and the closest point of `q`.
    fn project(&self, q: &Vector3<f64>) -> (f64, Vector3<f64>, Vector3<f64>) {
        match &self.surface {
            Surface::Sphere { radius } => {
                let c = Vector3::new(0.0, 0.0, -radius);
                round(&c, q - c, *radius)
            }
            Surface::Cylinder { radius, axis, .. } => {
                let c = Vector3::new(0.0, 0.0, -radius);
                let w = q - c;
                let foot = c + axis * w.dot(axis);
                round(&foot, q - foot, *radius)
            }
            Surface::Saddle { k1, k2 } => {
                let (k1, k2) = (*k1, *k2);
                graph_project(q, |u, v| Jet {
                    f: -0.5 * (k1 * u * u + k2 * v * v),
                    fu: -k1 * u,
                    fv: -k2 * v,
                    fuu: -k1,
                    fuv: 0.0,
                    fvv: -k2,
                })
            }
            Surface::HeightField(h) => graph_project(q, |u, v| h.jet(u, v)),
            Surface::Mesh(m) => m.project(q),
        }
    }
}

/// Signed distance, gradient and closest point for a sphere or cylinder, from w = q − c (c the
/// centre, or the foot of q on the centre line); `radius` signed (> 0: positive outside).
fn round(centre: &Vector3<f64>, w: Vector3<f64>, radius: f64) -> (f64, Vector3<f64>, Vector3<f64>) {
    let s = radius.signum();
    let r = w.norm();
    let u = if r > 0.0 { w / r } else { Vector3::z() * s };
    let p = centre + u * radius.abs();
    let d = s * (r - radius.abs());
    (d, u * s, p)
}

/// The height of a graph and its first and second derivatives at a point.
#[derive(Clone, Copy, Debug)]
struct Jet {
    /// z, m.
    f: f64,
    /// ∂z/∂x, ∂z/∂y.
    fu: f64,
    fv: f64,
    /// Second derivatives, 1/m.
    fuu: f64,
    fuv: f64,
    fvv: f64,
}

/// Newton iterations of the foot-point search (each converges quadratically; 50 is ample).
const FOOT_ITERATIONS: usize = 50;

/// Signed distance, unit normal and closest point of `q` to the graph z = f(u, v) given by
/// `jet`: Newton's method on F(u, v) = ½|q − (u, v, f(u, v))|² from the vertical projection
/// (u, v) = (qx, qy), with Gauss–Newton steps where F's Hessian is not positive definite and a
/// backtracking line search. At the foot point q − p is along the normal n, so d = (q − p)·n
/// and ∂d/∂q = n (the gradient of the distance to a C¹ surface at its closest point).
fn graph_project(q: &Vector3<f64>, jet: impl Fn(f64, f64) -> Jet) -> (f64, Vector3<f64>, Vector3<f64>) {
    // F and its gradient at (u, v).
    let objective = |j: &Jet, u: f64, v: f64| {
        let e = j.f - q.z;
        let value = 0.5 * ((u - q.x).powi(2) + (v - q.y).powi(2) + e * e);
        (value, [u - q.x + e * j.fu, v - q.y + e * j.fv])
    };
    let norm = |g: &[f64; 2]| g[0].hypot(g[1]);
    let (mut u, mut v) = (q.x, q.y);
    let mut j = jet(u, v);
    let (mut value, mut g) = objective(&j, u, v);
    for _ in 0..FOOT_ITERATIONS {
        let e = j.f - q.z;
        let gn = [1.0 + j.fu * j.fu, j.fu * j.fv, 1.0 + j.fv * j.fv];
        let newton = [gn[0] + e * j.fuu, gn[1] + e * j.fuv, gn[2] + e * j.fvv];
        let det = |h: &[f64; 3]| h[0] * h[2] - h[1] * h[1];
        let h = if newton[0] > 0.0 && det(&newton) > 0.0 {
            newton
        } else {
            gn
        };
        let dh = det(&h);
        let step = [-(h[2] * g[0] - h[1] * g[1]) / dh, -(h[0] * g[1] - h[1] * g[0]) / dh];
        let size = u.abs().max(v.abs()).max(q.norm());
        if norm(&step).is_nan() || norm(&step) <= 1e-16 * size {
            break;
        }
        // Backtracking: a trial is taken if it lowers F or, near the foot point where F's
        // round-off (from z − q_z, about 1e-14 of F) hides the change, if it halves the
        // gradient without raising F beyond that round-off.
        let mut alpha = 1.0;
        let mut moved = false;
        for _ in 0..30 {
            let (un, vn) = (u + alpha * step[0], v + alpha * step[1]);
            let jn = jet(un, vn);
            let (vnew, gnew) = objective(&jn, un, vn);
            if vnew < value || (vnew <= value * (1.0 + 1e-8) && norm(&gnew) < 0.5 * norm(&g)) {
                (u, v, j, value, g) = (un, vn, jn, vnew, gnew);
                moved = true;
                break;
            }
            alpha *= 0.5;
        }
        if !moved {
            break;
        }
    }
    let n = Vector3::new(-j.fu, -j.fv, 1.0).normalize();
    let p = Vector3::new(u, v, j.f);
    ((q - p).dot(&n), n, p)
}

/// A height field: cubic Hermite interpolation on a rectilinear grid, the nodal slopes from
/// three-point differences (one-sided at the ends, two-point on a two-node axis), the cross
/// slope ∂²z/∂x∂y from the same differences of ∂z/∂y. The surface is C¹ (its second
/// derivatives are bounded and jump across grid lines). Interpolation error: with spacings hx,
/// hy, |z − f| ≤ (hx³/12)·max|∂³f/∂x³| + (hy³/12)·max|∂³f/∂y³| + O(h⁴) (the slopes' error,
/// h²/6 inside and h²/3 at the ends, times the Hermite slope basis's h/4, plus the h⁴/384
/// error of exact-slope Hermite interpolation), and the distance to the interpolated surface
/// differs from that to f by at most max|z − f| (two graphs a vertical gap g apart are at most
/// g apart). Outside the grid the surface continues along its boundary tangent plane: in each
/// axis beyond its range the Hermite basis is extended linearly from the end node (value plus
/// slope × overshoot), which keeps the surface C¹ and adds no error of its own to the data.
#[derive(Clone, Debug)]
struct HeightField {
    /// (nx) grid x, m, ascending.
    x: Vec<f64>,
    /// (ny) grid y, m, ascending.
    y: Vec<f64>,
    /// (ny × nx, row-major: index j·nx + i) nodal z, m; ∂z/∂x; ∂z/∂y; ∂²z/∂x∂y, 1/m.
    z: Vec<f64>,
    zx: Vec<f64>,
    zy: Vec<f64>,
    zxy: Vec<f64>,
    /// The CSV file it came from, for [`Target::describe`].
    file: Option<PathBuf>,
}

impl HeightField {
    fn new(x: Vec<f64>, y: Vec<f64>, rows: Vec<Vec<f64>>, file: Option<PathBuf>) -> Result<HeightField> {
        for (name, axis) in [("target.x", &x), ("target.y", &y)] {
            if axis.len() < 2 {
                return Err(Error::invalid_design(
                    name,
                    format!("{} values", axis.len()),
                    "a height field needs at least two grid values along each axis",
                ));
            }
            if let Some(k) = axis.iter().position(|v| !v.is_finite()) {
                return Err(Error::invalid_design(
                    &format!("{name}[{k}]"),
                    axis[k],
                    "grid values must be finite (m)",
                ));
            }
            if let Some(k) = (1..axis.len()).find(|&k| axis[k] <= axis[k - 1]) {
                return Err(Error::invalid_design(
                    &format!("{name}[{k}]"),
                    axis[k],
                    format!(
                        "grid values must be strictly ascending (the one before is {})",
                        axis[k - 1]
                    ),
                ));
            }
        }
        let (nx, ny) = (x.len(), y.len());
        if rows.len() != ny {
            return Err(Error::invalid_design(
                "target.z",
                format!("{} rows", rows.len()),
                format!("needs one row per y value ({ny})"),
            ));
        }
        for (j, row) in rows.iter().enumerate() {
            if row.len() != nx {
                return Err(Error::invalid_design(
                    &format!("target.z[{j}]"),
                    format!("{} values", row.len()),
                    format!("needs one height per x value ({nx})"),
                ));
            }
            if let Some(i) = row.iter().position(|v| !v.is_finite()) {
                return Err(Error::invalid_design(
                    &format!("target.z[{j}][{i}]"),
                    row[i],
                    "heights must be finite (m)",
                ));
            }
        }
        let z: Vec<f64> = rows.concat();
        let along_x = |values: &[f64]| {
            let mut out = vec![0.0; nx * ny];
            for j in 0..ny {
                for i in 0..nx {
                    out[j * nx + i] = slope_weights(&x, i).iter().map(|&(k, w)| w * values[j * nx + k]).sum();
                }
            }
            out
        };
        let along_y = |values: &[f64]| {
            let mut out = vec![0.0; nx * ny];
            for j in 0..ny {
                for i in 0..nx {
                    out[j * nx + i] = slope_weights(&y, j).iter().map(|&(k, w)| w * values[k * nx + i]).sum();
                }
            }
            out
        };
        let zx = along_x(&z);
        let zy = along_y(&z);
        let zxy = along_x(&zy);
        Ok(HeightField {
            x,
            y,
            z,
            zx,
            zy,
            zxy,
            file,
        })
    }

    /// Height and derivatives at (u, v).
    fn jet(&self, u: f64, v: f64) -> Jet {
        let bx = Basis::at(&self.x, u);
        let by = Basis::at(&self.y, v);
        let nx = self.x.len();
        // Sums of the nodal data of the cell's four corners against the basis products; `dx`
        // and `dy` pick the basis's value (0), first (1) or second (2) derivative.
        let sum = |dx: usize, dy: usize| {
            let mut s = 0.0;
            for a in 0..2 {
                for b in 0..2 {
                    let node = (by.cell + b) * nx + bx.cell + a;
                    let (vx, sx) = (bx.w[dx][2 * a], bx.w[dx][2 * a + 1]);
                    let (vy, sy) = (by.w[dy][2 * b], by.w[dy][2 * b + 1]);
                    s += vx * vy * self.z[node]
                        + sx * vy * self.zx[node]
                        + vx * sy * self.zy[node]
                        + sx * sy * self.zxy[node];
                }
            }
            s
        };
        Jet {
            f: sum(0, 0),
            fu: sum(1, 0),
            fv: sum(0, 1),
            fuu: sum(2, 0),
            fuv: sum(1, 1),
            fvv: sum(0, 2),
        }
    }
}

/// The nodes and weights of the slope at node `i` of the ascending axis `t`: the derivative of
/// the parabola through three neighbouring nodes (centred inside, one-sided at the ends), or the
/// secant on a two-node axis.
fn slope_weights(t: &[f64], i: usize) -> Vec<(usize, f64)> {
    let n = t.len();
    if n == 2 {
        let w = 1.0 / (t[1] - t[0]);
        return vec![(0, -w), (1, w)];
    }
    if i == 0 {
        let (h0, h1) = (t[1] - t[0], t[2] - t[1]);
        vec![
            (0, -(2.0 * h0 + h1) / (h0 * (h0 + h1))),
            (1, (h0 + h1) / (h0 * h1)),
            (2, -h0 / (h1 * (h0 + h1))),
        ]
    } else if i == n - 1 {
        let (h0, h1) = (t[n - 2] - t[n - 3], t[n - 1] - t[n - 2]);
        vec![
            (n - 3, h1 / (h0 * (h0 + h1))),
            (n - 2, -(h0 + h1) / (h0 * h1)),
            (n - 1, (2.0 * h1 + h0) / (h1 * (h0 + h1))),
        ]
    } else {
        let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        vec![
            (i - 1, -h1 / (h0 * (h0 + h1))),
            (i, (h1 - h0) / (h0 * h1)),
            (i + 1, h0 / (h1 * (h0 + h1))),
        ]
    }
}

/// The 1-D cubic Hermite basis of one axis at one coordinate: the cell (left node) and the
/// weights of (value at left, slope at left, value at right, slope at right) for the value,
/// the first and the second derivative. Beyond the axis's ends the basis is extended linearly
/// from the end node.
struct Basis {
    cell: usize,
    /// [derivative order][value-left, slope-left, value-right, slope-right].
    w: [[f64; 4]; 3],
}

impl Basis {
    fn at(t: &[f64], s: f64) -> Basis {
        let n = t.len();
        let cell = match t.partition_point(|&node| node <= s) {
            0 => 0,
            k => (k - 1).min(n - 2),
        };
        let h = t[cell + 1] - t[cell];
        let hermite = |r: f64| {
            [
                [
                    2.0 * r.powi(3) - 3.0 * r * r + 1.0,
                    (r.powi(3) - 2.0 * r * r + r) * h,
                    -2.0 * r.powi(3) + 3.0 * r * r,
                    (r.powi(3) - r * r) * h,
                ],
                [
                    (6.0 * r * r - 6.0 * r) / h,
                    3.0 * r * r - 4.0 * r + 1.0,
                    (-6.0 * r * r + 6.0 * r) / h,
                    3.0 * r * r - 2.0 * r,
                ],
                [
                    (12.0 * r - 6.0) / (h * h),
                    (6.0 * r - 4.0) / h,
                    (-12.0 * r + 6.0) / (h * h),
                    (6.0 * r - 2.0) / h,
                ],
            ]
        };
        let r = (s - t[cell]) / h;
        let w = if (0.0..=1.0).contains(&r) {
            hermite(r)
        } else {
            // Linear continuation from the end node: value + slope × overshoot.
            let (end, over) = if r < 0.0 { (0.0, s - t[0]) } else { (1.0, s - t[n - 1]) };
            let b = hermite(end);
            let mut w = [[0.0; 4]; 3];
            for k in 0..4 {
                w[0][k] = b[0][k] + b[1][k] * over;
                w[1][k] = b[1][k];
            }
            w
        };
        Basis { cell, w }
    }
}

/// A height-field grid: (nx) x values, m; (ny) y values, m; (ny × nx) rows of heights, m.
type Grid = (Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

/// The x values, y values and rows of heights of a CSV grid (see
/// [`TargetSpec::HeightField`]); `path` names the file in messages.
fn read_grid_csv(text: &str, path: &Path) -> Result<Grid> {
    let error = |line: usize, message: String| Error::SceneSyntax {
        path: path.to_path_buf(),
        field: Some("target.file".into()),
        message: format!("line {line}: {message}"),
    };
    let number = |line: usize, cell: &str, what: &str| -> Result<f64> {
        let value: f64 = cell
            .trim()
            .parse()
            .map_err(|_| error(line, format!("{what} `{}` is not a number", cell.trim())))?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(error(line, format!("{what} `{}` is not finite", cell.trim())))
        }
    };
    let mut x: Option<Vec<f64>> = None;
    let (mut y, mut z) = (Vec::new(), Vec::new());
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = content.split(',').collect();
        match &x {
            None => {
                if !cells[0].trim().is_empty() {
                    return Err(error(
                        line,
                        format!(
                            "the first row is an empty cell then the x values (`,x0,x1,...`), found `{}` in the first cell",
                            cells[0].trim()
                        ),
                    ));
                }
                let values = cells[1..]
                    .iter()
                    .map(|c| number(line, c, "x value"))
                    .collect::<Result<Vec<f64>>>()?;
                x = Some(values);
            }
            Some(xs) => {
                if cells.len() != xs.len() + 1 {
                    return Err(error(
                        line,
                        format!(
                            "a row is a y value then one height per x value ({} cells), found {} cells",
                            xs.len() + 1,
                            cells.len()
                        ),
                    ));
                }
                y.push(number(line, cells[0], "y value")?);
                z.push(
                    cells[1..]
                        .iter()
                        .map(|c| number(line, c, "height"))
                        .collect::<Result<Vec<f64>>>()?,
                );
            }
        }
    }
    let x = x.ok_or_else(|| Error::SceneSyntax {
        path: path.to_path_buf(),
        field: Some("target.file".into()),
        message: "empty: a CSV grid starts with a row `,x0,x1,...`".into(),
    })?;
    Ok((x, y, z))
}

/// A mesh target: parry's triangle mesh, whose BVH finds the nearest triangle.
#[derive(Clone, Debug)]
struct MeshSurface {
    mesh: TriMesh,
    /// The file (or name) it came from, for messages and [`Target::describe`].
    name: PathBuf,
}

impl MeshSurface {
    fn new(vertices: Vec<Vector3<f64>>, faces: Vec<[u32; 3]>, name: PathBuf) -> Result<MeshSurface> {
        let bad = |message: String| Error::SceneSyntax {
            path: name.clone(),
            field: Some("target.file".into()),
            message,
        };
        if let Some(k) = vertices.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
            return Err(bad(format!("vertex {} is not finite", k + 1)));
        }
        if faces.is_empty() {
            return Err(bad("no faces: a target mesh needs triangles".into()));
        }
        for (f, t) in faces.iter().enumerate() {
            if let Some(&i) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(bad(format!(
                    "face {} refers to vertex {} of {}",
                    f + 1,
                    i + 1,
                    vertices.len()
                )));
            }
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            if degenerate(&a, &b, &c) {
                return Err(bad(format!(
                    "face {} is a degenerate triangle (vertices {}, {}, {} are repeated or collinear)",
                    f + 1,
                    t[0] + 1,
                    t[1] + 1,
                    t[2] + 1
                )));
            }
        }
        let points = vertices.into_iter().map(Point3::from).collect();
        let mesh = TriMesh::new(points, faces).map_err(|e| bad(format!("not a triangle mesh: {e}")))?;
        Ok(MeshSurface { mesh, name })
    }

    fn project(&self, q: &Vector3<f64>) -> (f64, Vector3<f64>, Vector3<f64>) {
        let point = Point3::from(*q);
        let (projection, (face, _)) = self.mesh.project_local_point_and_get_location(&point, false);
        let tri = self.mesh.triangle(face);
        let normal = (tri.b - tri.a).cross(&(tri.c - tri.a)).normalize();
        let p = projection.point.coords;
        let w = q - p;
        let r = w.norm();
        let s = if w.dot(&normal) < 0.0 { -1.0 } else { 1.0 };
        let gradient = if r > 0.0 { w * (s / r) } else { normal };
        (s * r, gradient, p)
    }
}
