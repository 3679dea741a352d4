//! The best rigid alignment (rotation and translation) of points onto a target surface.
//!
//! The objective of a design is the RMS distance of the tuck axis points to the target after
//! the best rigid placement, so its gradient with respect to the points follows from the
//! envelope theorem, d rms/dp_i = d_i·∂d_i/∂p_i / (N·rms), provided the placement is a true
//! local minimum: [`align`] converges the pose's gradient to 1e-13 of its scale (or to the
//! round-off of the distances, where the points lie on the target to about 1e-14 of its size).

use super::target::Target;
use nalgebra::{Isometry3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6};

/// A rigid placement of points on a target and what it leaves.
#[derive(Clone, Debug)]
pub struct Alignment {
    /// Points → target frame: q = R·p + t.
    pub rotation: Rotation3<f64>,
    /// t, m.
    pub translation: Vector3<f64>,
    /// (points) signed distance d_i of q_i to the target, m.
    pub residuals: Vec<f64>,
    /// (points) ∂d_i/∂p_i = Rᵀ·∇d(q_i), unit vectors in the points' frame.
    pub point_gradients: Vec<Vector3<f64>>,
    /// sqrt(mean d_i²), m.
    pub rms: f64,
}

impl Alignment {
    /// The pose as an isometry (to warm-start the next alignment).
    pub fn pose(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&self.rotation),
        )
    }
}

/// The alignment stops when |Jᵀr| ≤ this × |J|·|r| (the residuals orthogonal to every rigid
/// motion to this cosine), or when no damped step lowers Σ d² or, within its round-off, the
/// gradient any more.
const GRADIENT_TOLERANCE: f64 = 1e-13;
/// At most this many Levenberg–Marquardt iterations (the alignment converges linearly at a
/// rate of about rms × curvature, so far fewer are needed).
const MAX_ITERATIONS: usize = 1000;

/// The rigid placement minimising Σ d(R p_i + t)² (no scaling), by Levenberg–Marquardt on the
/// six pose parameters from `start`. A step is a twist of the placed points (an angular
/// velocity ω, scaled by their RMS spread so all six parameters are lengths, and the velocity
/// v of their centroid) applied by the exponential of SE(3): a screw motion, so a rotation
/// about any axis line (a near-symmetry of a bump, say) is a straight line in the parameters,
/// which the linearised steps can follow. The damping
/// makes the step well defined along the target's exact symmetries (any rotation about a
/// sphere's centre, along and about a cylinder's axis), where the residuals do not change, so
/// those gauge directions are left where `start` put them.
pub fn align(points: &[Vector3<f64>], target: &Target, start: &Isometry3<f64>) -> Alignment {
    let mut pose = Pose::at(points, target, start.rotation, start.translation.vector);
    let mut lambda: Option<f64> = None;
    if !points.is_empty() {
        'outer: for _ in 0..MAX_ITERATIONS {
            if pose.gradient.norm() <= GRADIENT_TOLERANCE * (pose.jacobian_norm2 * pose.cost).sqrt() {
                break;
            }
            let top = pose.normal.diagonal().max();
            let mut damping = lambda.unwrap_or(1e-4 * top);
            loop {
                let step = match (pose.normal + Matrix6::identity() * damping).cholesky() {
                    Some(c) => -c.solve(&pose.gradient),
                    None => Vector6::zeros(),
                };
                let omega = Vector3::new(step[0], step[1], step[2]) / pose.spread;
                let turn = UnitQuaternion::from_scaled_axis(omega);
                let shift = screw(&omega) * Vector3::new(step[3], step[4], step[5]);
                let trial = Pose::at(
                    points,
                    target,
                    turn * pose.rotation,
                    turn * (pose.translation - pose.centre) + pose.centre + shift,
                );
                // A step is taken if it lowers Σ d², or, where that sum's round-off (each d is
                // good to about ε·|q|) hides the change near the optimum, if it lowers the
                // gradient without raising the sum beyond its round-off.
                let noise = 8.0 * f64::EPSILON * pose.cost.sqrt() * pose.size;
                if trial.cost < pose.cost
                    || (trial.cost <= pose.cost + noise && trial.gradient.norm() < pose.gradient.norm())
                {
                    pose = trial;
                    lambda = Some((damping / 3.0).max(1e-12 * top));
                    break;
                }
                damping *= 4.0;
                if damping > 1e16 * top.max(f64::MIN_POSITIVE) {
                    break 'outer;
                }
            }
        }
    }
    let rotation = pose.rotation.to_rotation_matrix();
    let point_gradients = pose.normals.iter().map(|n| rotation.inverse() * n).collect();
    let rms = if points.is_empty() {
        0.0
    } else {
        (pose.cost / points.len() as f64).sqrt()
    };
    Alignment {
        rotation,
        translation: pose.translation,
        residuals: pose.residuals,
        point_gradients,
        rms,
    }
}

/// One placement of the points and the Gauss–Newton model of Σ d² about it.
struct Pose {
    rotation: UnitQuaternion<f64>,
    /// m.
    translation: Vector3<f64>,
    /// (points) d_i, m; ∇d(q_i), unit.
    residuals: Vec<f64>,
    normals: Vec<Vector3<f64>>,
    /// Σ d_i², m².
    cost: f64,
    /// Centroid c of the placed points, m; their RMS spread L about it, m; sqrt(Σ|q_i|²), m.
    centre: Vector3<f64>,
    spread: f64,
    size: f64,
    /// JᵀJ and Jᵀr of the residuals' Jacobian J (points × 6, rows [(q − c) × ∇d / L, ∇d]),
    /// and |J|² (Frobenius).
    normal: Matrix6<f64>,
    gradient: Vector6<f64>,
    jacobian_norm2: f64,
}

impl Pose {
    fn at(points: &[Vector3<f64>], target: &Target, rotation: UnitQuaternion<f64>, translation: Vector3<f64>) -> Pose {
        let placed: Vec<Vector3<f64>> = points.iter().map(|p| rotation * p + translation).collect();
        let (residuals, normals): (Vec<f64>, Vec<Vector3<f64>>) = placed.iter().map(|q| target.distance(q)).unzip();
        let n = points.len().max(1) as f64;
        let centre = placed.iter().sum::<Vector3<f64>>() / n;
        let spread = (placed.iter().map(|q| (q - centre).norm_squared()).sum::<f64>() / n)
            .sqrt()
            .max(f64::MIN_POSITIVE);
        let (mut normal, mut gradient) = (Matrix6::<f64>::zeros(), Vector6::<f64>::zeros());
        let mut jacobian_norm2 = 0.0;
        for ((q, m), d) in placed.iter().zip(&normals).zip(&residuals) {
            let turn = (q - centre).cross(m) / spread;
            let row = Vector6::new(turn.x, turn.y, turn.z, m.x, m.y, m.z);
            normal += row * row.transpose();
            gradient += row * *d;
            jacobian_norm2 += row.norm_squared();
        }
        Pose {
            rotation,
            translation,
            cost: residuals.iter().map(|d| d * d).sum(),
            residuals,
            normals,
            centre,
            spread,
            size: placed.iter().map(|q| q.norm_squared()).sum::<f64>().sqrt(),
            normal,
            gradient,
            jacobian_norm2,
        }
    }
}

/// V(ω) = I + (1 − cos θ)/θ²·[ω]× + (θ − sin θ)/θ³·[ω]×² (θ = |ω|): the exponential of the
/// twist (ω, v) moves the pivot by V(ω)·v.
fn screw(omega: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    let theta2 = omega.norm_squared();
    let theta = theta2.sqrt();
    // Taylor series below θ = 1e-4, where the closed forms lose digits.
    let (a, b) = if theta < 1e-4 {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        ((1.0 - theta.cos()) / theta2, (theta - theta.sin()) / (theta2 * theta))
    };
    let w = omega.cross_matrix();
    nalgebra::Matrix3::identity() + w * a + w * w * b
}

/// Start poses for a first alignment (the caller keeps the best and warm-starts later
/// alignments from the previous pose). Absolute targets (height field, mesh): the identity,
/// and the translation that puts `points[anchor]` on its closest point of the surface.
/// Canonical targets (sphere, cylinder, saddle): `points[anchor]` (the centre tuck's axis
/// point; the centroid if `anchor` is out of range) moved to the origin with the points'
/// best-fit plane normal (its +z side) turned to +z by the smallest rotation, and that pose
/// flipped upside down (a further rotation by π about x). The smallest rotation keeps the
/// in-plane orientation as it is, so a cylinder's `axis_deg` is measured in the pattern's own
/// frame (mirrored to −axis_deg by the flip).
pub fn start_poses(points: &[Vector3<f64>], anchor: usize, target: &Target) -> Vec<Isometry3<f64>> {
    if points.is_empty() {
        return vec![Isometry3::identity()];
    }
    let n = points.len() as f64;
    let centre = points.iter().sum::<Vector3<f64>>() / n;
    let anchor = points.get(anchor).copied().unwrap_or(centre);
    if target.absolute() {
        // As given, and moved so the anchor sits on the surface (a shape found elsewhere in
        // the simulation's frame than the target expects).
        let onto = target.closest_point(&anchor) - anchor;
        return vec![
            Isometry3::identity(),
            Isometry3::from_parts(Translation3::from(onto), UnitQuaternion::identity()),
        ];
    }
    let normal = plane_normal(points, &centre);
    let upright = UnitQuaternion::rotation_between(&normal, &Vector3::z()).unwrap_or_else(UnitQuaternion::identity);
    let flip = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    [upright, flip * upright]
        .into_iter()
        .map(|r| Isometry3::from_parts(Translation3::from(-(r * anchor)), r))
        .collect()
}

/// The unit normal of the least-squares plane through `points` about `centre`, with z ≥ 0;
/// +z if no direction is distinctly the thinnest (fewer than three points, a line, a ball).
fn plane_normal(points: &[Vector3<f64>], centre: &Vector3<f64>) -> Vector3<f64> {
    let covariance = points
        .iter()
        .map(|p| (p - centre) * (p - centre).transpose())
        .sum::<nalgebra::Matrix3<f64>>();
    let eigen = covariance.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let (small, middle) = (eigen.eigenvalues[order[0]], eigen.eigenvalues[order[1]]);
    if points.len() < 3 || middle <= 0.0 || small > 0.999 * middle || !middle.is_finite() {
        return Vector3::z();
    }
    let normal: Vector3<f64> = eigen.eigenvectors.column(order[0]).into_owned();
    if normal.z < 0.0 {
        -normal
    } else {
        normal
    }
}

/// The best of [`align`] from each of [`start_poses`], by rms (the first on a tie).
pub fn best_alignment(points: &[Vector3<f64>], anchor: usize, target: &Target) -> Alignment {
    let mut best: Option<Alignment> = None;
    for start in start_poses(points, anchor, target) {
        let a = align(points, target, &start);
        if best.as_ref().is_none_or(|b| a.rms < b.rms) {
            best = Some(a);
        }
    }
    best.unwrap_or_else(|| align(points, target, &Isometry3::identity()))
}
