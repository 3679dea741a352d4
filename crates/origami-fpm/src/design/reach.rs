//! What a pattern can reach: the rest shapes of uniform programs (every Y crease at one
//! neutral angle) and of programs graded linearly by ring (inner ring a, outer ring b), each
//! with the principal curvatures of its axis points and its stability, by continuation from
//! one to the next. A target whose curvature lies outside these ranges is not a matter for
//! the optimiser's start point.

use super::forward::Forward;
use super::variables::{Tying, Variables};
use crate::analysis::curvature::{curvature, TopMesh};
use crate::error::Result;
use crate::scene::Scene;
use serde::Serialize;

/// One program of the map and its shape.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReachPoint {
    /// Neutral angle of the centre ring, degrees.
    pub inner_deg: f64,
    /// Neutral angle of the outer ring, degrees (equal to `inner_deg` for a uniform program).
    pub outer_deg: f64,
    /// Principal curvatures of the axis points' quadric fit, 1/m.
    pub k1: f64,
    /// The smaller one, 1/m.
    pub k2: f64,
    /// `"dome"`, `"saddle"`, `"cylinder"` or `"flat"`.
    pub class: String,
    /// Whether the rest shape is a minimum of the energy.
    pub stable: bool,
}

/// The map over `angles_deg` (ascending): every uniform program, then every graded pair
/// (inner, outer) of distinct angles; programs whose rest could not be solved are skipped.
pub fn map(scene: &Scene, angles_deg: &[f64]) -> Result<Vec<ReachPoint>> {
    let mut forward = Forward::new(scene)?;
    forward.keep_symmetric();
    let lo = angles_deg.iter().copied().fold(f64::INFINITY, f64::min).to_radians();
    let hi = angles_deg
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
        .to_radians();
    let vars = Variables::new(forward.model(), Tying::Ring, (lo, hi))?;
    let mesh = TopMesh::of(forward.model());
    let rings = vars.len();
    let mut out = Vec::new();
    let mut pairs: Vec<(f64, f64)> = angles_deg.iter().map(|&a| (a, a)).collect();
    for &a in angles_deg {
        for &b in angles_deg {
            if a != b {
                pairs.push((a, b));
            }
        }
    }
    for (inner, outer) in pairs {
        let program: Vec<f64> = (0..rings)
            .map(|r| {
                let t = if rings > 1 { r as f64 / (rings - 1) as f64 } else { 0.0 };
                (inner + t * (outer - inner)).to_radians()
            })
            .collect();
        let Ok(mut rest) = forward.rest(&vars, &program) else {
            continue;
        };
        forward.continue_from_last();
        let c = curvature(&mesh.positions(&rest.state.position), &mesh.faces);
        out.push(ReachPoint {
            inner_deg: inner,
            outer_deg: outer,
            k1: c.k1,
            k2: c.k2,
            class: c.class.to_string(),
            stable: rest.stiffness.stability().is_ok_and(|s| s.stable),
        });
    }
    Ok(out)
}

/// The range of the mean of k1 and k2 over the map's domes, 1/m (None without domes).
pub fn dome_range(points: &[ReachPoint]) -> Option<(f64, f64)> {
    let k: Vec<f64> = (points.iter())
        .filter(|p| p.class == "dome")
        .map(|p| 0.5 * (p.k1 + p.k2))
        .collect();
    (!k.is_empty()).then(|| {
        (
            k.iter().copied().fold(f64::INFINITY, f64::min),
            k.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    })
}
