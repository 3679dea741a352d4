//! Locks and supports on every step's prediction: tied particles (the wing tips of a locked
//! crease) move as one, at their mass-weighted mean, which keeps momentum (the tie's forces
//! are internal); fixed particles stay at their start position.

use crate::model::{Constraints, Model};
use nalgebra::Vector3;

/// Applies `c` to the predicted positions `x1` of time `t` (released ties no longer hold).
pub(crate) fn apply(model: &Model, c: &Constraints, x1: &mut [Vector3<f64>], t: f64) {
    for (g, &release) in c.tie_start.windows(2).zip(&c.tie_release) {
        if release <= t {
            continue;
        }
        let group = &c.tied[g[0] as usize..g[1] as usize];
        let mut mass = 0.0;
        let mut sum = Vector3::zeros();
        for &p in group {
            let m = model.particle_mass[p as usize];
            mass += m;
            sum += x1[p as usize] * m;
        }
        let mean = sum / mass;
        for &p in group {
            x1[p as usize] = mean;
        }
    }
    for &p in &c.fixed {
        x1[p as usize] = model.particle_initial[p as usize];
    }
}
