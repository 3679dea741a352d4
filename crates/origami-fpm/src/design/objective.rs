//! The design objective: how far the tuck axis points of a rest shape lie from the target
//! surface after their best rigid alignment, as a fraction of the pattern's radius, and its
//! gradient with respect to the particle positions (for the adjoint).

use super::align::{align, best_alignment, Alignment};
use super::target::Target;
use crate::analysis::curvature::TopMesh;
use crate::model::Model;
use nalgebra::{Isometry3, Vector3};

/// The fit of one shape.
#[derive(Clone, Debug)]
pub struct Fit {
    /// RMS distance of the axis points to the target after alignment, m.
    pub rms_m: f64,
    /// `rms_m` over the pattern's radius.
    pub rms_relative: f64,
    /// The alignment (pose, per-point distances).
    pub alignment: Alignment,
    /// (tucks' axis points) the points, simulation frame, m.
    pub points: Vec<Vector3<f64>>,
    /// The top surface's corrugation: the RMS about their mean of the top-triangle vertices'
    /// distances to the aligned target, m (the ripple of the surface a user sees, which the
    /// axis points average out).
    pub corrugation_m: f64,
    /// That mean: how far the top surface lies above the axis points' fit, m.
    pub top_offset_m: f64,
}

/// The objective over one model's top mesh and one target.
#[derive(Clone, Debug)]
pub struct Objective {
    /// The top mesh: one vertex per tuck (its axis point), faces over neighbouring tucks.
    pub mesh: TopMesh,
    /// The target surface.
    pub target: Target,
    /// The pattern's radius: the flat top mesh's largest distance from its centroid, m.
    pub radius: f64,
    /// Index of the centre tuck's axis point (the anchor of canonical targets' start poses).
    anchor: usize,
    /// The particles of the top triangles (the panels outside the tucks), ascending.
    top: Vec<u32>,
    /// The pose of the last alignment, the start of the next.
    pose: Option<Isometry3<f64>>,
}

impl Objective {
    /// The objective of `model`'s tuck axis points against `target`.
    pub fn new(model: &Model, target: Target) -> Objective {
        let mesh = TopMesh::of(model);
        let flat = mesh.positions(&model.particle_flat);
        let centroid = flat.iter().sum::<Vector3<f64>>() / flat.len().max(1) as f64;
        let radius = flat.iter().map(|p| (p - centroid).norm()).fold(0.0, f64::max);
        let anchor = (mesh.vertex_tuck.iter()).position(|&t| t == 0).unwrap_or(0);
        let mut top: Vec<u32> = (crate::io::mesh::panel_tucks(model).iter().zip(&model.panel_nodes))
            .filter(|(t, _)| t.is_none())
            .flat_map(|(_, p)| *p)
            .collect();
        top.sort_unstable();
        top.dedup();
        Objective {
            mesh,
            target,
            radius,
            anchor,
            top,
            pose: None,
        }
    }

    /// The fit of positions `x` (particles, m): aligned from the last pose (or from every start
    /// pose the first time, and whenever `fresh`).
    pub fn fit(&mut self, x: &[Vector3<f64>], fresh: bool) -> Fit {
        let points = self.mesh.positions(x);
        let alignment = match (&self.pose, fresh) {
            (Some(pose), false) => {
                let warm = align(&points, &self.target, pose);
                let cold = best_alignment(&points, self.anchor, &self.target);
                // A warm start can be caught in a worse local minimum after a large change.
                if cold.rms < warm.rms * (1.0 - 1e-9) {
                    cold
                } else {
                    warm
                }
            }
            _ => best_alignment(&points, self.anchor, &self.target),
        };
        self.pose = Some(Isometry3::from_parts(
            alignment.translation.into(),
            alignment.rotation.into(),
        ));
        let d: Vec<f64> = (self.top.iter())
            .map(|&p| {
                self.target
                    .distance(&(alignment.rotation * x[p as usize] + alignment.translation))
                    .0
            })
            .collect();
        let n = d.len().max(1) as f64;
        let top_offset_m = d.iter().sum::<f64>() / n;
        let corrugation_m = (d.iter().map(|v| (v - top_offset_m).powi(2)).sum::<f64>() / n).sqrt();
        Fit {
            rms_m: alignment.rms,
            rms_relative: alignment.rms / self.radius,
            alignment,
            points,
            corrugation_m,
            top_offset_m,
        }
    }

    /// The objective F = mean(d²)/R² (the squared relative RMS) of a fit and ∂F/∂x
    /// (particles): by the envelope theorem the pose's own change drops out, so
    /// ∂F/∂p_i = 2·d_i·∂d_i/∂p_i/(N·R²), and each axis point is the mean of its particles.
    pub fn value_and_gradient(&self, fit: &Fit, particles: usize) -> (f64, Vec<Vector3<f64>>) {
        let n = fit.points.len() as f64;
        let r2 = self.radius * self.radius;
        let a = &fit.alignment;
        let value = a.residuals.iter().map(|d| d * d).sum::<f64>() / (n * r2);
        let mut grad = vec![Vector3::zeros(); particles];
        for (i, ps) in self.mesh.vertex_particles.iter().enumerate() {
            let g = a.point_gradients[i] * (2.0 * a.residuals[i] / (n * r2 * ps.len() as f64));
            for &p in ps {
                grad[p as usize] += g;
            }
        }
        (value, grad)
    }
}
