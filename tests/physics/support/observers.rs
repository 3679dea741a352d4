//! Observers shared by the tests: each watches a run sample by sample and keeps one figure
//! (the deepest penetration, the lowest crease angle, the drift of locked creases, a crease's
//! angle over time). `origami-fpm-diagnostics` compiles this file too.

use super::penetration::{explain, penetrations};
use nalgebra::Vector3;
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::geometry::dihedral;
use origami_fpm::{Flow, Model, Observer, State};

/// Runs the independent penetration check every `every` samples; keeps the deepest. The first
/// penetration found is explained on stdout (which edges pass through which panel).
pub struct PenetrationWatch {
    /// First penetration seen: (time, panels).
    pub first: Option<(f64, (usize, usize))>,
    every: u64,
    seen: u64,
    /// Samples checked.
    pub frames: u64,
    /// Deepest penetration seen, m.
    pub deepest: f64,
    /// Panels (or crease twice) of the deepest penetration.
    pub worst: (usize, usize),
    tol: f64,
}

impl PenetrationWatch {
    /// Checks every `every`-th sample for penetrations deeper than `tol` (m).
    pub fn new(every: u64, tol: f64) -> PenetrationWatch {
        PenetrationWatch {
            first: None,
            every,
            seen: 0,
            frames: 0,
            deepest: 0.0,
            worst: (0, 0),
            tol,
        }
    }
}

impl Observer for PenetrationWatch {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        self.seen += 1;
        if self.seen % self.every == 0 {
            self.frames += 1;
            for p in penetrations(model, state, self.tol) {
                if self.first.is_none() {
                    explain(model, state, p.a, p.b, self.tol);
                }
                self.first.get_or_insert((state.time, (p.a, p.b)));
                if p.depth > self.deepest {
                    self.deepest = p.depth;
                    self.worst = (p.a, p.b);
                }
            }
        }
        Flow::Continue
    }
}

/// Smallest tracked crease angle seen over a run, rad.
pub struct LowestAngle(pub f64);

impl Observer for LowestAngle {
    fn observe(&mut self, _: &Model, state: &State, _: &EnergySample) -> Flow {
        self.0 = state.crease_theta.iter().cloned().fold(self.0, f64::min);
        Flow::Continue
    }
}

/// The largest |θ − θ0| of the locked creases over every sample, rad.
pub struct LockDrift(pub f64);

impl Observer for LockDrift {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        let locked = &model.constraints.as_ref().unwrap().locked_crease;
        let theta = origami_fpm::analysis::crease_angles(model, state);
        for (c, &l) in locked.iter().enumerate() {
            if l {
                let d = (theta[c] - model.crease_initial[c]).abs();
                self.0 = self.0.max(d.min(std::f64::consts::TAU - d));
            }
        }
        Flow::Continue
    }
}

/// Records (t, θ) of crease 0 at every sample, θ measured on the previous positions (those of
/// the sample's time).
pub struct CreaseTrace(pub Vec<(f64, f64)>);

impl Observer for CreaseTrace {
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow {
        let n = model.crease_nodes[0].map(|p| p as usize);
        let x: Vec<Vector3<f64>> = n.iter().map(|&p| state.prev_position[p]).collect();
        self.0.push((sample.time, dihedral(&x[0], &x[1], &x[2], &x[3])));
        Flow::Continue
    }
}
