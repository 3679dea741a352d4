//! Locks and supports: tie groups of particles that move as one, and particles held fixed.

use super::Model;

/// Kinematic constraints applied to every step's prediction.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Constraints {
    /// (groups + 1) CSR offsets into `tied`.
    pub tie_start: Vec<u32>,
    /// Particles that move as one (the wing tips of locked creases), group by group.
    pub tied: Vec<u32>,
    /// (creases) whether each crease is locked.
    pub locked_crease: Vec<bool>,
    /// Particles held at their start position.
    pub fixed: Vec<u32>,
    /// (tie groups) simulated time at which each group's lock is released, s (∞ = never).
    pub tie_release: Vec<f64>,
}

impl Constraints {
    /// Tie groups released by time `t`.
    pub fn released_by(&self, t: f64) -> usize {
        self.tie_release.iter().filter(|&&r| r <= t).count()
    }
}

/// The particles a correction moves while the ties of `c` held at time `t` (s) and its
/// supports apply: a tied particle is stood for by its group's first particle, which carries
/// the group's summed mass; held particles, and the first of a group with a held member, do
/// not move. Shared by the rigid-bar projection and the contact response.
#[derive(Clone, Debug)]
pub(crate) struct Groups {
    /// (particles) the first particle of each one's held tie group, else itself.
    pub(crate) first: Vec<u32>,
    /// (particles) inverse mass a correction of each first particle meets, 1/kg (0: held).
    pub(crate) inv_mass: Vec<f64>,
    /// (member, first) of every tied particle that is not its group's first, group by group.
    pub(crate) followers: Vec<(u32, u32)>,
}

impl Groups {
    /// The [`Groups`] of `model` at time `t` (s); without constraints every particle is its own.
    pub(crate) fn of(model: &Model, t: f64) -> Groups {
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
}
