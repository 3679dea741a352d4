//! Design targets and the rigid alignment: exact distances of the analytic surfaces, gradients
//! against finite differences, the height field's interpolation error, a mesh against the
//! sphere it triangulates, OBJ reading and writing, and the alignment's optimum (a moved copy
//! aligns back; the envelope theorem gives the derivative of the aligned RMS).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use origami_fpm::design::align::{align, best_alignment, start_poses};
use origami_fpm::design::target::{Target, TargetSpec};
use origami_fpm::io::mesh::{read_obj, write_target_obj};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::Path;

fn sphere(radius: f64) -> Target {
    Target::new(&TargetSpec::Sphere { radius }).unwrap()
}

fn cylinder(radius: f64, axis_deg: f64) -> Target {
    Target::new(&TargetSpec::Cylinder { radius, axis_deg }).unwrap()
}

fn saddle(k1: f64, k2: f64) -> Target {
    Target::new(&TargetSpec::Saddle { k1, k2 }).unwrap()
}

/// A Gaussian bump z = A·exp(−(x² + y²)/(2s²)), with its gradient.
#[derive(Clone, Copy)]
struct Bump {
    /// Height, m.
    a: f64,
    /// Width, m.
    s: f64,
}

impl Bump {
    fn z(&self, x: f64, y: f64) -> f64 {
        self.a * (-(x * x + y * y) / (2.0 * self.s * self.s)).exp()
    }
    /// Unit normal (+z side) at (x, y).
    fn normal(&self, x: f64, y: f64) -> Vector3<f64> {
        let z = self.z(x, y);
        let s2 = self.s * self.s;
        Vector3::new(x * z / s2, y * z / s2, 1.0).normalize()
    }
}

/// The grid of `bump` on [−half, half]² with `n` nodes per axis, as a height-field spec.
fn bump_grid(bump: Bump, half: f64, n: usize) -> TargetSpec {
    grid_of(|x, y| bump.z(x, y), half, n)
}

/// The grid of z = f(x, y) on [−half, half]² with `n` nodes per axis, as a height-field spec.
fn grid_of(f: impl Fn(f64, f64) -> f64, half: f64, n: usize) -> TargetSpec {
    let axis: Vec<f64> = (0..n).map(|i| -half + 2.0 * half * i as f64 / (n - 1) as f64).collect();
    let z = axis.iter().map(|&y| axis.iter().map(|&x| f(x, y)).collect()).collect();
    TargetSpec::HeightField {
        file: None,
        x: Some(axis.clone()),
        y: Some(axis),
        z: Some(z),
    }
}

fn unit(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// An icosphere of radius `r` about `centre`: the icosahedron subdivided `levels` times, the
/// vertices pushed onto the sphere, faces counter-clockwise seen from outside.
fn icosphere(centre: Vector3<f64>, r: f64, levels: u32) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vector3<f64>> = [
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vector3::from(*p).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::BTreeMap::new();
        let mut half = |a: u32, b: u32, v: &mut Vec<Vector3<f64>>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) / 2.0).normalize());
                v.len() as u32 - 1
            })
        };
        let mut next = Vec::new();
        for [a, b, c] in f {
            let (ab, bc, ca) = (half(a, b, &mut v), half(b, c, &mut v), half(c, a, &mut v));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    for t in &mut f {
        let [a, b, c] = t.map(|i| v[i as usize]);
        if (b - a).cross(&(c - a)).dot(&a) < 0.0 {
            t.swap(1, 2);
        }
    }
    (v.iter().map(|p| centre + p * r).collect(), f)
}

/// A triangulated patch of `z(x, y)` over [−half, half]², `n` nodes per axis, faces
/// counter-clockwise seen from +z.
fn graph_mesh(half: f64, n: usize, z: impl Fn(f64, f64) -> f64) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let c = |i: usize| -half + 2.0 * half * i as f64 / (n - 1) as f64;
    let mut v = Vec::new();
    for j in 0..n {
        for i in 0..n {
            v.push(Vector3::new(c(i), c(j), z(c(i), c(j))));
        }
    }
    let mut f = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let k = (j * n + i) as u32;
            let n = n as u32;
            f.push([k, k + 1, k + n + 1]);
            f.push([k, k + n + 1, k + n]);
        }
    }
    (v, f)
}

/// The worst sagitta of the icosphere's triangles: r minus the distance from the centre to a
/// face's plane (the mesh lies inside the sphere, within this of it).
fn chord_error(v: &[Vector3<f64>], f: &[[u32; 3]], centre: Vector3<f64>, r: f64) -> f64 {
    f.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize] - centre);
            let n = (b - a).cross(&(c - a)).normalize();
            r - a.dot(&n).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn sphere_and_cylinder_distances_are_exact() {
    let mut rng = StdRng::seed_from_u64(36);
    // Dome r = 0.1 m (centre (0, 0, −0.1)) and bowl r = −0.1 m (centre (0, 0, 0.1)): 5 cm
    // above the origin is 5 cm on the positive side of both, normal +z.
    for r in [0.1, -0.1] {
        let (d, n) = sphere(r).distance(&Vector3::new(0.0, 0.0, 0.05));
        assert!((d - 0.05).abs() < 1e-16, "r = {r}: d = {d}");
        assert_eq!(n, Vector3::z(), "r = {r}");
    }
    let t = sphere(0.1);
    let c = Vector3::new(0.0, 0.0, -0.1);
    for _ in 0..20 {
        let u = unit(&mut rng);
        let (d, n) = t.distance(&(c + u * 0.13));
        assert!((d - 0.03).abs() < 1e-15 && (n - u).norm() < 1e-15, "d = {d}");
        assert!((t.closest_point(&(c + u * 0.13)) - (c + u * 0.1)).norm() < 1e-15);
        // The bowl's positive side is its inside.
        let bowl = sphere(-0.1);
        let (d, n) = bowl.distance(&(-c + u * 0.07));
        assert!((d - 0.03).abs() < 1e-15 && (n + u).norm() < 1e-15, "bowl d = {d}");
    }
    // Cylinder r = 0.2 m, axis 30° from +x: the centre line through (0, 0, −0.2).
    let a = 30f64.to_radians();
    let axis = Vector3::new(a.cos(), a.sin(), 0.0);
    let c = Vector3::new(0.0, 0.0, -0.2);
    for s in [1.0, -1.0] {
        let target = cylinder(0.2 * s, 30.0);
        let c = c * s;
        for _ in 0..20 {
            let w = unit(&mut rng);
            let w = (w - axis * w.dot(&axis)).normalize();
            let along = rng.gen_range(-0.3..0.3);
            let q = c + axis * along + w * 0.25;
            let (d, n) = target.distance(&q);
            assert!((d - 0.05 * s).abs() < 1e-15, "d = {d}");
            assert!((n - w * s).norm() < 1e-15);
            assert!((target.closest_point(&q) - (c + axis * along + w * 0.2)).norm() < 1e-15);
        }
    }
    assert_eq!(sphere(0.1).principal_curvatures(), Some((10.0, 10.0)));
    assert_eq!(sphere(-0.1).principal_curvatures(), Some((-10.0, -10.0)));
    assert_eq!(cylinder(0.2, 30.0).principal_curvatures(), Some((5.0, 0.0)));
    assert_eq!(cylinder(-0.2, 30.0).principal_curvatures(), Some((0.0, -5.0)));
    assert_eq!(saddle(-3.0, 5.0).principal_curvatures(), Some((5.0, -3.0)));
    assert_eq!(sphere(0.1).describe(), "sphere r = 0.1 m");
    assert_eq!(cylinder(0.2, 30.0).describe(), "cylinder r = 0.2 m, axis 30° from +x");
    assert_eq!(saddle(-3.0, 5.0).describe(), "saddle k1 = -3 1/m, k2 = 5 1/m");
    assert!(!sphere(0.1).absolute() && !saddle(1.0, 1.0).absolute());
}

/// Points a known distance δ along the saddle's normal from a point of it (within its reach,
/// |δ| < 1/max|k|) are δ from it, with that normal and that foot point.
#[test]
fn saddle_distance_is_the_exact_closest_point() {
    let (k1, k2) = (4.0, -6.0);
    let t = saddle(k1, k2);
    let mut rng = StdRng::seed_from_u64(1);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (x, y) = (rng.gen_range(-0.15..0.15), rng.gen_range(-0.15..0.15));
        let p = Vector3::new(x, y, -0.5 * (k1 * x * x + k2 * y * y));
        let n = Vector3::new(k1 * x, k2 * y, 1.0).normalize();
        let delta = rng.gen_range(-0.05..0.05);
        let q = p + n * delta;
        let (d, g) = t.distance(&q);
        worst = worst.max((d - delta).abs());
        assert!((g - n).norm() < 1e-12, "normal off by {:e}", (g - n).norm());
        assert!((t.closest_point(&q) - p).norm() < 1e-12);
    }
    assert!(worst < 1e-14, "distance off by {worst:e} m");
}

/// Random points near a target's surface, m.
type Sampler = Box<dyn Fn(&mut StdRng) -> Vector3<f64>>;

/// The gradient of `distance` against central differences, at random points near the surface
/// of every kind: 1e-6 of its unit length.
#[test]
fn distance_gradients_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(2);
    let bump = Bump { a: 0.02, s: 0.04 };
    let field = Target::new(&bump_grid(bump, 0.15, 31)).unwrap();
    let (v, f) = icosphere(Vector3::new(0.0, 0.0, -0.1), 0.1, 3);
    let mesh = Target::mesh(v, f, "icosphere").unwrap();
    let cases: Vec<(&str, Target, Sampler)> = vec![
        (
            "sphere",
            sphere(0.1),
            Box::new(|rng| Vector3::new(0.0, 0.0, -0.1) + unit(rng) * rng.gen_range(0.08..0.12)),
        ),
        (
            "bowl",
            sphere(-0.1),
            Box::new(|rng| Vector3::new(0.0, 0.0, 0.1) + unit(rng) * rng.gen_range(0.08..0.12)),
        ),
        ("cylinder", cylinder(0.2, 30.0), Box::new(|rng| unit(rng) * 0.05)),
        ("saddle", saddle(4.0, -6.0), Box::new(|rng| unit(rng) * 0.1)),
        (
            "height field",
            field,
            Box::new(|rng| {
                Vector3::new(
                    rng.gen_range(-0.2..0.2),
                    rng.gen_range(-0.2..0.2),
                    rng.gen_range(-0.01..0.03),
                )
            }),
        ),
        (
            "mesh",
            mesh,
            Box::new(|rng| Vector3::new(0.0, 0.0, -0.1) + unit(rng) * rng.gen_range(0.08..0.12)),
        ),
    ];
    for (name, target, sample) in &cases {
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let q = sample(&mut rng);
            let (_, g) = target.distance(&q);
            assert!((g.norm() - 1.0).abs() < 1e-12, "{name}: |∇d| = {}", g.norm());
            let e = unit(&mut rng);
            let h = 1e-7;
            let fd = (target.distance(&(q + e * h)).0 - target.distance(&(q - e * h)).0) / (2.0 * h);
            worst = worst.max((fd - g.dot(&e)).abs());
        }
        assert!(worst < 1e-6, "{name}: gradient off its finite difference by {worst:e}");
    }
}

/// A rigidly moved copy (0.3 rad about a skew axis, and shifted) of points sampled on each
/// target aligns back onto it: rms below 1e-9 of the target's size.
#[test]
fn moved_copies_align_back() {
    let mut rng = StdRng::seed_from_u64(3);
    // The bump's axis would be a near-symmetry (rotations about it change the fit only by the
    // interpolation's anisotropy), so the height field and the mesh add a cylindrical term.
    let bump = Bump { a: 0.02, s: 0.04 };
    let lifted = |x: f64, y: f64| bump.z(x, y) + 0.5 * x * x;
    let field = Target::new(&grid_of(lifted, 0.15, 31)).unwrap();
    let (mv, mf) = graph_mesh(0.1, 9, lifted);
    let mesh = Target::mesh(mv, mf, "bump mesh").unwrap();
    let targets = [
        ("sphere", sphere(0.1), 0.1),
        ("bowl", sphere(-0.1), 0.1),
        ("cylinder", cylinder(0.2, 30.0), 0.2),
        ("saddle", saddle(4.0, -6.0), 0.1),
        ("height field", field, 0.1),
        ("mesh", mesh, 0.1),
    ];
    let motion = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.015),
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.3),
    );
    for (name, target, size) in &targets {
        // Points on the surface over a disc of radius 0.08 m about the origin: the vertical
        // projection of a grid point onto it; the centre first (the anchor).
        let mut points = vec![target.closest_point(&Vector3::zeros())];
        for _ in 0..60 {
            let (x, y) = (rng.gen_range(-0.08..0.08), rng.gen_range(-0.08..0.08));
            let mut q = Vector3::new(x, y, 0.0);
            for _ in 0..5 {
                q = target.closest_point(&Vector3::new(x, y, q.z));
            }
            points.push(q);
        }
        let rms_on = (points.iter().map(|p| target.distance(p).0.powi(2)).sum::<f64>() / points.len() as f64).sqrt();
        assert!(rms_on < 1e-14 * size, "{name}: samples off the surface by {rms_on:e}");
        let moved: Vec<Vector3<f64>> = points
            .iter()
            .map(|p| motion * nalgebra::Point3::from(*p))
            .map(|p| p.coords)
            .collect();
        let a = best_alignment(&moved, 0, target);
        assert!(a.rms < 1e-9 * size, "{name}: rms after alignment {:e} m", a.rms);
        // Two starts each: as given and anchored on the surface (absolute targets), upright
        // and flipped (canonical ones).
        assert_eq!(start_poses(&moved, 0, target).len(), 2);
    }
}

/// Points on a full sphere of radius 1.1 r (antipodal pairs, so the concentric placement is
/// the optimum) align on the sphere target of radius r, leaving rms = 0.1 r exactly.
#[test]
fn a_larger_sphere_leaves_the_radius_difference() {
    let mut rng = StdRng::seed_from_u64(4);
    let r = 0.1;
    let centre = Vector3::new(0.3, -0.2, 0.5);
    let mut points = Vec::new();
    for _ in 0..50 {
        let u = unit(&mut rng);
        points.push(centre + u * (1.1 * r));
        points.push(centre - u * (1.1 * r));
    }
    for s in [1.0, -1.0] {
        let target = sphere(s * r);
        let a = best_alignment(&points, 0, &target);
        assert!(
            (a.rms - 0.1 * r).abs() < 1e-12 * r,
            "rms {} m, expected {} m",
            a.rms,
            0.1 * r
        );
        // Every point 0.01 m outside the sphere: positive for the dome, negative for the bowl.
        for d in &a.residuals {
            assert!((d - 0.01 * s).abs() < 1e-12, "residual {d}");
        }
    }
}

/// The height field of a Gaussian bump (A = 2 cm, s = 4 cm) on a 1 cm grid against the
/// analytic bump, at points a known distance along its normal: within the stated interpolation
/// bound (hx³/12)·max|∂³f/∂x³| + (hy³/12)·max|∂³f/∂y³|, with max|g'''| = 1.3801 for
/// g(t) = exp(−t²/2) (at t = 0.7420).
#[test]
fn height_field_matches_the_analytic_bump_within_its_error_bound() {
    let bump = Bump { a: 0.02, s: 0.04 };
    let (half, n) = (0.15, 31);
    let h = 2.0 * half / (n - 1) as f64;
    let t = Target::new(&bump_grid(bump, half, n)).unwrap();
    let third = 1.3801 * bump.a / bump.s.powi(3);
    let bound = 2.0 * h.powi(3) / 12.0 * third;
    let mut rng = StdRng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let (x, y) = (rng.gen_range(-half..half), rng.gen_range(-half..half));
        let delta = rng.gen_range(-0.01..0.01);
        let q = Vector3::new(x, y, bump.z(x, y)) + bump.normal(x, y) * delta;
        worst = worst.max((t.distance(&q).0 - delta).abs());
    }
    assert!(worst < bound, "worst {worst:e} m, bound {bound:e} m");
    // Third order: the grid twice as fine divides the error by about 8 (at least 5).
    let fine = Target::new(&bump_grid(bump, half, 2 * n - 1)).unwrap();
    let mut worst_fine: f64 = 0.0;
    for _ in 0..2000 {
        let (x, y) = (rng.gen_range(-half..half), rng.gen_range(-half..half));
        let delta = rng.gen_range(-0.01..0.01);
        let q = Vector3::new(x, y, bump.z(x, y)) + bump.normal(x, y) * delta;
        worst_fine = worst_fine.max((fine.distance(&q).0 - delta).abs());
    }
    assert!(
        worst / worst_fine > 5.0,
        "error {worst:e} m, on the finer grid {worst_fine:e} m"
    );
}

/// A quadratic is interpolated exactly (three-point slopes are exact for it), and beyond the
/// grid the surface continues along its boundary tangent plane.
#[test]
fn height_field_is_exact_for_a_quadratic_and_extends_by_its_tangent_plane() {
    let f = |x: f64, y: f64| 0.3 * x * x - 0.2 * x * y + 0.1 * y + 0.01;
    let xs = vec![-0.1, -0.06, -0.01, 0.03, 0.1];
    let ys = vec![-0.08, 0.0, 0.05, 0.09];
    let z = ys.iter().map(|&y| xs.iter().map(|&x| f(x, y)).collect()).collect();
    let t = Target::new(&TargetSpec::HeightField {
        file: None,
        x: Some(xs),
        y: Some(ys),
        z: Some(z),
    })
    .unwrap();
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..100 {
        let (x, y) = (rng.gen_range(-0.1..0.1), rng.gen_range(-0.08..0.09));
        let p = Vector3::new(x, y, f(x, y));
        let n = Vector3::new(-(0.6 * x - 0.2 * y), -(-0.2 * x + 0.1), 1.0).normalize();
        let (d, g) = t.distance(&(p + n * 0.004));
        assert!((d - 0.004).abs() < 1e-14 && (g - n).norm() < 1e-12, "d = {d}");
    }
    // Beyond x = 0.1 at y = 0.05: z = f(0.1, y) + ∂f/∂x(0.1, y)·(x − 0.1), a straight line
    // (the foot point of a point on it is the point itself).
    for x in [0.12, 0.2, 0.5] {
        let expected = f(0.1, 0.05) + (0.6 * 0.1 - 0.2 * 0.05) * (x - 0.1);
        let q = Vector3::new(x, 0.05, expected);
        let (d, _) = t.distance(&q);
        assert!(d.abs() < 1e-14, "x = {x}: d = {d}");
        assert!((t.closest_point(&q) - q).norm() < 1e-14);
    }
}

#[test]
fn target_files_load_and_a_bad_one_names_its_line() {
    let dir = std::env::temp_dir().join(format!("origami-fpm-targets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("grid.csv"),
        "# heights of a tilted plane, m\n,-0.1,0,0.1\n-0.1,0.01,0.02,0.03\n0.1,0.01,0.02,0.03\n",
    )
    .unwrap();
    let spec: TargetSpec = toml::from_str("kind = \"height_field\"\nfile = \"grid.csv\"").unwrap();
    let t = spec.load(&dir).unwrap();
    // z = 0.02 + 0.1 x: the point (0.05, 0, 0.025 + 0.003) is 0.003·cos(atan 0.1) above it.
    let (d, _) = t.distance(&Vector3::new(0.05, 0.0, 0.028));
    assert!((d - 0.003 / 1.01f64.sqrt()).abs() < 1e-15, "d = {d}");
    assert_eq!(
        t.describe(),
        "height field grid.csv (3 × 2 on x ∈ [-0.1, 0.1] m, y ∈ [-0.1, 0.1] m)"
    );
    assert!(t.absolute() && t.principal_curvatures().is_none());

    std::fs::write(dir.join("short.csv"), ",0,1\n0,1,2\n1,3\n").unwrap();
    let spec: TargetSpec = toml::from_str("kind = \"height_field\"\nfile = \"short.csv\"").unwrap();
    let e = spec.load(&dir).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: line 3: a row is a y value then one height per x value (3 cells), found 2 cells",
            dir.join("short.csv").display()
        )
    );
    assert_eq!(e.field(), Some("target.file"));
    std::fs::write(dir.join("order.csv"), ",0,1\n0,1,2\n0,3,4\n").unwrap();
    let spec: TargetSpec = toml::from_str("kind = \"height_field\"\nfile = \"order.csv\"").unwrap();
    let e = spec.load(&dir).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: y[1] = 0: grid values must be strictly ascending (the one before is 0)",
            dir.join("order.csv").display()
        )
    );
    // A malformed mesh file names the file and its line, and the key that gave it.
    std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let spec: TargetSpec = toml::from_str("kind = \"mesh\"\nfile = \"flat.obj\"").unwrap();
    let e = spec.load(&dir).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: line 4: degenerate triangle (vertices 1, 2, 3 are repeated or collinear)",
            dir.join("flat.obj").display()
        )
    );
    assert_eq!(e.field(), Some("target.file"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `[target]` table: a value out of range names its field; an unknown key is refused.
#[test]
fn target_tables_name_their_bad_fields() {
    let load = |text: &str| toml::from_str::<TargetSpec>(text).map(|s| s.load(Path::new("")));
    for (text, field, message) in [
        (
            "kind = \"sphere\"\nradius = 0.0",
            "target.radius",
            "design field `target.radius` = 0: must be non-zero and finite (m; > 0 bulges towards +z, < 0 away from it)",
        ),
        (
            "kind = \"cylinder\"\nradius = 0.1\naxis_deg = nan",
            "target.axis_deg",
            "design field `target.axis_deg` = NaN: must be a finite angle (degrees from +x in the xy plane)",
        ),
        (
            "kind = \"saddle\"\nk1 = inf\nk2 = 1.0",
            "target.k1",
            "design field `target.k1` = inf: must be a finite curvature (1/m)",
        ),
        (
            "kind = \"height_field\"\nx = [0.0, 1.0]\ny = [0.0, 1.0]",
            "target.file",
            "design field `target.file` = none: a height field takes either `file` (a CSV grid) or all three of `x`, `y` and `z`",
        ),
        (
            "kind = \"height_field\"\nx = [0.0, 1.0]\ny = [0.0, 0.0]\nz = [[0.0, 0.0], [0.0, 0.0]]",
            "target.y[1]",
            "design field `target.y[1]` = 0: grid values must be strictly ascending (the one before is 0)",
        ),
        (
            "kind = \"height_field\"\nx = [0.0, 1.0]\ny = [0.0, 1.0]\nz = [[0.0, 0.0], [0.0]]",
            "target.z[1]",
            "design field `target.z[1]` = 1 values: needs one height per x value (2)",
        ),
    ] {
        let e = load(text).unwrap().unwrap_err();
        assert_eq!(e.to_string(), message, "{text}");
        assert_eq!(e.field(), Some(field), "{text}");
    }
    let unknown = toml::from_str::<TargetSpec>("kind = \"sphere\"\nradius = 0.1\nradus = 0.2").unwrap_err();
    assert!(
        unknown.message().contains("unknown field `radus`"),
        "{}",
        unknown.message()
    );
    let kind = toml::from_str::<TargetSpec>("kind = \"torus\"").unwrap_err();
    assert!(kind.message().contains("unknown variant `torus`"), "{}", kind.message());
}

/// A fine icosphere mesh against the sphere it triangulates: signed distances agree to the
/// chord error (the mesh lies within its worst sagitta inside the sphere).
#[test]
fn a_sphere_mesh_agrees_with_the_sphere_to_its_chord_error() {
    let r = 0.1;
    let centre = Vector3::new(0.0, 0.0, -r);
    let (v, f) = icosphere(centre, r, 4);
    let chord = chord_error(&v, &f, centre, r);
    let mesh = Target::mesh(v, f, "icosphere").unwrap();
    let exact = sphere(r);
    let mut rng = StdRng::seed_from_u64(7);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let q = centre + unit(&mut rng) * (r + rng.gen_range(-0.02..0.02));
        worst = worst.max((mesh.distance(&q).0 - exact.distance(&q).0).abs());
    }
    assert!(
        worst <= chord * (1.0 + 1e-12),
        "worst {worst:e} m, chord error {chord:e} m"
    );
    // The chord error of 5120 triangles on r = 0.1 m is about 0.11 mm, and is nearly attained.
    assert!(
        chord < 1.2e-4 && worst > 0.9 * chord,
        "chord {chord:e} m, worst {worst:e} m"
    );
    assert_eq!(mesh.describe(), "mesh icosphere (5120 triangles)");
}

#[test]
fn obj_round_trips_and_a_malformed_file_names_its_line() {
    let (v, f) = icosphere(Vector3::new(0.01, 0.0, -0.1), 0.1, 2);
    let dir = std::env::temp_dir().join(format!("origami-fpm-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("target.obj");
    write_target_obj(&path, &v, &f).unwrap();
    let (v2, f2) = read_obj(&std::fs::read_to_string(&path).unwrap(), "target.obj").unwrap();
    assert_eq!((v2, f2), (v.clone(), f.clone()));
    let spec: TargetSpec = toml::from_str("kind = \"mesh\"\nfile = \"target.obj\"").unwrap();
    let t = spec.load(&dir).unwrap();
    assert_eq!(t.describe(), "mesh target.obj (320 triangles)");
    assert!(t.absolute());
    std::fs::remove_dir_all(&dir).unwrap();

    // v/vt/vn forms, negative indices and a quad (two triangles); other lines ignored.
    let text = "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nvt 0 0\nvn 0 0 1\ns off\nf 1/1/1 2//1 3/1 -1\n";
    let (v, f) = read_obj(text, "quad.obj").unwrap();
    assert_eq!(v.len(), 4);
    assert_eq!(f, vec![[0, 1, 2], [0, 2, 3]]);

    for (text, message) in [
        ("v 0 0\n", "bad.obj: line 1: a vertex is `v x y z`, found `v 0 0`"),
        (
            "v 0 0 0\nv 1 x 0\n",
            "bad.obj: line 2: vertex coordinate `x` is not a number",
        ),
        (
            "v 0 0 0\nv 1 0 inf\n",
            "bad.obj: line 2: vertex coordinate `inf` is not a finite number",
        ),
        (
            "v 0 0 0\nv 1 0 0\nf 1 2\n",
            "bad.obj: line 3: a face needs at least three vertices, found 2",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n",
            "bad.obj: line 4: face vertex `a` is not an index (`f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            "bad.obj: line 4: face index 0: OBJ indices start at 1 (or count back from -1)",
        ),
        (
            "v 0 0 0\nf -1 -2 -3\nv 1 0 0\n",
            "bad.obj: line 2: face index -2 reaches before the first vertex (1 defined so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n",
            "bad.obj: line 5: face index 4 is out of range: the file has 3 vertices",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            "bad.obj: line 4: degenerate triangle (vertices 1, 2, 3 are repeated or collinear)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n",
            "bad.obj: line 4: degenerate triangle (vertices 1, 2, 2 are repeated or collinear)",
        ),
        (
            "# only a comment\nv 0 0 0\n",
            "bad.obj: no faces (`f i j k` lines): a target mesh needs triangles",
        ),
    ] {
        let e = read_obj(text, "bad.obj").unwrap_err();
        assert_eq!(e.to_string(), message, "{text:?}");
    }
}

/// The envelope theorem: the derivative of the aligned rms along a perturbation δp of the
/// points is Σ (d_i/(N·rms)) ∂d_i/∂p_i·δp_i, against central differences that re-align (warm
/// started) at each side: 1e-6 relative, for a target with a gauge freedom (sphere), without
/// (saddle), a height field and a mesh.
#[test]
fn aligned_rms_has_the_envelope_derivative() {
    let mut rng = StdRng::seed_from_u64(8);
    let bump = Bump { a: 0.02, s: 0.04 };
    let field = Target::new(&bump_grid(bump, 0.15, 31)).unwrap();
    let (mv, mf) = graph_mesh(0.1, 21, |x, y| bump.z(x, y) + 0.5 * x * x);
    let mesh = Target::mesh(mv, mf, "bump mesh").unwrap();
    let targets = [
        ("sphere", sphere(0.1)),
        ("saddle", saddle(4.0, -6.0)),
        ("height field", field),
        ("mesh", mesh),
    ];
    for (name, target) in &targets {
        // Points near the surface: its points over a disc, moved off it by up to 5 mm.
        let mut points = Vec::new();
        for _ in 0..80 {
            let (x, y) = (rng.gen_range(-0.07..0.07), rng.gen_range(-0.07..0.07));
            let mut q = Vector3::new(x, y, 0.0);
            for _ in 0..5 {
                q = target.closest_point(&Vector3::new(x, y, q.z));
            }
            points.push(q + unit(&mut rng) * rng.gen_range(0.0..0.005));
        }
        let a = best_alignment(&points, 0, target);
        let n = points.len() as f64;
        let dp: Vec<Vector3<f64>> = points.iter().map(|_| unit(&mut rng)).collect();
        let envelope: f64 = (a.residuals.iter().zip(&a.point_gradients))
            .zip(&dp)
            .map(|((d, g), v)| d / (n * a.rms) * g.dot(v))
            .sum();
        let h = 1e-6;
        let rms_at = |s: f64| {
            let moved: Vec<Vector3<f64>> = points.iter().zip(&dp).map(|(p, v)| p + v * s).collect();
            align(&moved, target, &a.pose()).rms
        };
        let fd = (rms_at(h) - rms_at(-h)) / (2.0 * h);
        let relative = (fd - envelope).abs() / envelope.abs();
        assert!(
            relative < 1e-6,
            "{name}: finite difference {fd:e}, envelope {envelope:e}, relative {relative:e}"
        );
        assert!(a.rms > 1e-3, "{name}: rms {:e} m", a.rms);
    }
}
