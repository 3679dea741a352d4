//! The immutable model: particles, bars, rotational springs and panels as flat arrays, plus the
//! solver options, the constraints, the contact topology and the particle → force-slot index.
//! Compiled once from a scene ([`crate::compile()`]); never changed by a run (the changing part
//! is [`crate::state::State`]).

mod constraints;
mod contact;
mod options;

pub use constraints::Constraints;
pub(crate) use constraints::Groups;
pub use contact::ContactModel;
pub use options::{BarMode, ContactMode, Method, Options, Settle};

use crate::pattern::{Assignment, CreaseKind};
use nalgebra::Vector3;

/// A crease whose neutral angle ramps linearly from `from` to `to` (rad) over [t0, t1] (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// The crease.
    pub crease: u32,
    /// Start of the ramp, s.
    pub t0: f64,
    /// End of the ramp, s.
    pub t1: f64,
    /// Neutral angle before t0, rad (internal convention).
    pub from: f64,
    /// Neutral angle after t1, rad.
    pub to: f64,
}

impl Ramp {
    /// The neutral angle at time t, rad.
    pub fn at(&self, t: f64) -> f64 {
        let s = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        self.from + (self.to - self.from) * s
    }
}

/// The bar-and-particle model (paper §3.1). Array fields are indexed by element id.
#[derive(Clone, Debug)]
pub struct Model {
    /// (particles) lumped mass including `opt.mass_scaling`, kg.
    pub particle_mass: Vec<f64>,
    /// (particles) flat reference position, m.
    pub particle_flat: Vec<Vector3<f64>>,
    /// (particles) start position, m.
    pub particle_initial: Vec<Vector3<f64>>,

    /// (bars × 2) end particles.
    pub bar_nodes: Vec<[u32; 2]>,
    /// (bars) rest length ℓ0, m.
    pub bar_rest_length: Vec<f64>,
    /// (bars) axial rigidity E·A, N.
    pub bar_ea: Vec<f64>,

    /// (creases × 4) particles (i, j, k, l) of app. B: hinge j–k, wing tips i and l; oriented
    /// so that folding the crease in its assigned direction lowers θ below π.
    pub crease_nodes: Vec<[u32; 4]>,
    /// (creases) hinge rest length ℓ, m.
    pub crease_length: Vec<f64>,
    /// (creases) rotational stiffness per unit length k, N·m/m/rad.
    pub crease_stiffness: Vec<f64>,
    /// (creases) neutral angle θN at t = 0, internal convention (rad, π = flat); ramps
    /// ([`Model::crease_ramps`]) change it during a run ([`crate::State::crease_neutral`]).
    pub crease_neutral: Vec<f64>,
    /// (creases) dihedral in the start state, internal convention, rad.
    pub crease_initial: Vec<f64>,
    /// (creases) kind.
    pub crease_kind: Vec<CreaseKind>,
    /// (creases) mountain/valley assignment seen from +z in the flat state.
    pub crease_assignment: Vec<Assignment>,
    /// (creases) tuck the crease belongs to.
    pub crease_tuck: Vec<Option<u32>>,
    /// (creases) crease group (a tuck's three Y creases share the tuck id as group).
    pub crease_group: Vec<Option<u32>>,

    /// (panels × 3) particles, counter-clockwise from +z in the flat state.
    pub panel_nodes: Vec<[u32; 3]>,
    /// (tucks) ring of each tuck.
    pub tuck_ring: Vec<u32>,
    /// (tucks) particle at each tuck centre.
    pub tuck_centre: Vec<u32>,
    /// Particle permutations generating the pattern's symmetry group.
    pub particle_symmetries: Vec<Vec<u32>>,
    /// The same symmetries acting on creases: `crease_symmetries[s][c]` is the image of c.
    pub crease_symmetries: Vec<Vec<u32>>,

    /// (particles + 1) start of each particle's run in `particle_slots` (CSR offsets).
    pub particle_slot_start: Vec<u32>,
    /// Force slots gathered by each particle, in a fixed order: bar b writes slots 2b (node 0)
    /// and 2b+1 (node 1); crease c writes slots 2·bars + 4c + s for s = i, j, k, l.
    pub particle_slots: Vec<u32>,

    /// The scene's `contact.mode`; with `Auto`, `contact` holds the layers it turned on.
    pub contact_mode: ContactMode,
    /// Contact layers and their topology; `None` when the scene needs no contact.
    pub contact: Option<ContactModel>,

    /// Locks and supports; `None` when the scene has neither.
    pub constraints: Option<Constraints>,
    /// Neutral-angle ramps (empty: every neutral angle is constant, `crease_neutral`).
    pub crease_ramps: Vec<Ramp>,
    /// What the build noticed that the user should know (e.g. locks that constrain the whole
    /// pattern).
    pub warnings: Vec<String>,

    /// Solver options.
    pub opt: Options,
}

impl Model {
    /// Number of particles.
    pub fn particles(&self) -> usize {
        self.particle_mass.len()
    }
    /// Number of bars.
    pub fn bars(&self) -> usize {
        self.bar_nodes.len()
    }
    /// Number of creases (rotational springs).
    pub fn creases(&self) -> usize {
        self.crease_nodes.len()
    }
    /// Number of panels.
    pub fn panels(&self) -> usize {
        self.panel_nodes.len()
    }
    /// Number of tucks.
    pub fn tucks(&self) -> usize {
        self.tuck_ring.len()
    }
    /// The times of the scheduled changes (lock releases, ends of ramps), sorted, s. A run
    /// does not stop at rest before the last.
    pub fn scheduled_events(&self) -> Vec<f64> {
        let mut events: Vec<f64> = self
            .constraints
            .iter()
            .flat_map(|c| c.tie_release.iter().copied())
            .chain(self.crease_ramps.iter().map(|r| r.t1))
            .filter(|t| t.is_finite())
            .collect();
        events.sort_by(f64::total_cmp);
        events
    }

    /// Whether steps are taken by the implicit solver.
    pub fn implicit(&self) -> bool {
        self.opt.method == Method::Implicit
    }
    /// Whether bar forces are computed (elastic bars); rigid bars are constraints instead.
    pub fn elastic_bars(&self) -> bool {
        self.opt.bars == BarMode::Elastic
    }
    /// Number of per-element force slots (2 per bar + 4 per crease).
    pub fn slots(&self) -> usize {
        2 * self.bars() + 4 * self.creases()
    }
    /// The shortest bar's rest length, m: the length scale of tolerances and contact.
    pub fn shortest_bar(&self) -> f64 {
        self.bar_rest_length.iter().copied().fold(f64::INFINITY, f64::min)
    }
    /// Bar strain energy at the start positions, Σ ½·(EA/ℓ0)·(ℓ − ℓ0)², J.
    pub fn initial_strain_energy(&self) -> f64 {
        self.bar_nodes
            .iter()
            .enumerate()
            .map(|(b, n)| {
                let len = (self.particle_initial[n[0] as usize] - self.particle_initial[n[1] as usize]).norm();
                let d = len - self.bar_rest_length[b];
                0.5 * self.bar_ea[b] / self.bar_rest_length[b] * d * d
            })
            .sum()
    }

    /// Crease ids by their hinge, the particle pair (j, k) ordered as `pattern::edge_key`.
    pub fn crease_by_hinge(&self) -> std::collections::BTreeMap<(u32, u32), usize> {
        (self.crease_nodes.iter().enumerate())
            .map(|(c, n)| (crate::pattern::edge_key(n[1], n[2]), c))
            .collect()
    }

    /// The energy of every crease spring a half-turn from its neutral angle, Σ ½·k·ℓ·π², J: the
    /// model's energy scale, against which rounding-level energies are judged.
    pub fn energy_scale(&self) -> f64 {
        (0..self.creases())
            .map(|c| 0.5 * self.crease_stiffness[c] * self.crease_length[c] * std::f64::consts::PI.powi(2))
            .sum()
    }

    /// Total spring energy at the start, Σ ½·k·ℓ·(θ0 − θN)², J (app. C with its ½ restored).
    pub fn stored_energy(&self) -> f64 {
        (0..self.creases())
            .map(|c| {
                let d = self.crease_initial[c] - self.crease_neutral[c];
                0.5 * self.crease_stiffness[c] * self.crease_length[c] * d * d
            })
            .sum()
    }
}
