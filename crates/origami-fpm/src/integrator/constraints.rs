//! Locks and supports on every step's prediction: tied particles (the wing tips of a locked
//! crease) move as one, at their mass-weighted mean, which keeps momentum (the tie's forces
//! are internal); fixed particles stay at their start position.

use crate::model::{Constraints, Model};
use nalgebra::Vector3;

/// Applies `c` to the predicted positions `x1` of time `t` (released ties no longer hold).
pub fn apply(model: &Model, c: &Constraints, x1: &mut [Vector3<f64>], t: f64) {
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

/// The particles a correction moves while the ties of `c` held at time `t` (s) and its
/// supports apply: a tied particle is stood for by its group's first particle, which carries
/// the group's summed mass; held particles, and the first of a group with a held member, do
/// not move. Shared by the rigid-bar projection and the contact response.
#[derive(Clone, Debug)]
pub struct Groups {
    /// (particles) the first particle of each one's held tie group, else itself.
    pub first: Vec<u32>,
    /// (particles) inverse mass a correction of each first particle meets, 1/kg (0: held).
    pub inv_mass: Vec<f64>,
    /// (member, first) of every tied particle that is not its group's first, group by group.
    pub followers: Vec<(u32, u32)>,
}

/// The [`Groups`] of `model` at time `t` (s); without constraints every particle is its own.
pub fn groups(model: &Model, t: f64) -> Groups {
    let np = model.particles();
    let mut out = Groups {
        first: (0..np as u32).collect(),
        inv_mass: model.particle_mass.iter().map(|m| 1.0 / m).collect(),
        followers: Vec::new(),
    };
    if let Some(c) = &model.constraints {
        for (g, _) in c.tie_start.windows(2).zip(&c.tie_release).filter(|(_, &r)| r > t) {
            let group = &c.tied[g[0] as usize..g[1] as usize];
            let mass: f64 = group.iter().map(|&p| model.particle_mass[p as usize]).sum();
            out.inv_mass[group[0] as usize] = 1.0 / mass;
            for &p in &group[1..] {
                out.first[p as usize] = group[0];
                out.followers.push((p, group[0]));
            }
        }
        for &p in &c.fixed {
            out.inv_mass[out.first[p as usize] as usize] = 0.0;
        }
    }
    out
}
