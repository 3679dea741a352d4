//! Contact between panels (paper §3.3): panels never pass through each other.
//!
//! Two detection layers run on the predicted positions of every step:
//! * **hinge** (panels that share a crease): the sign indicator η of the dihedral (app. B)
//!   flips when a wing tip passes through the neighbouring panel, i.e. θ crosses 0 or 2π. Every
//!   crease within a quarter turn of closing is checked every step, O(creases): a comparison
//!   or two, its travel bound only if a node reached its hinge trigger, and its gap only if the
//!   bound has no budget left.
//! * **vertex–panel and edge–edge** (pairs that share no crease, no particle): a parry BVH over
//!   panel and edge boxes builds Verlet-style candidate lists (pairs closer than `margin`),
//!   rebuilt only when some particle has moved `(margin − h)/2` since (checked at the start
//!   of a step and after each pass's corrections). Each pair's distance
//!   bound and each particle's triggers (`broad_phase::CandidateList::trigger`, one for its
//!   near pairs and one for its far ones) let the first pass of a step visit only the pairs
//!   of particles that travelled far enough to matter, and the triggers' slack lets later
//!   passes skip the pairs the first left out; those visited get the exact swept narrow phase
//!   of [`narrow_phase`]. A pair that a separating plane keeps clear while it is within a
//!   near-tier share of h *rests* on that plane (`CandidateList::resting`): every first pass
//!   tests it against the plane, and it does not lower the triggers, so pairs resting h apart
//!   and sliding along each other do not fire their particles, and all their pairs, every step.
//!
//! Every such pair is kept at least the contact thickness h apart (`ContactModel::thickness`,
//! 1e-6 of the shortest bar): a pair is an event when it comes closer than h during the step
//! (conservative advancement, `first_close`), when its features pass through each other at a
//! moment they are coplanar (`crossing`), or when it ends closer than h — provided it ends the
//! step more than `ContactModel::slack` (1e-3·h) inside h along the event's normal; it is then
//! pushed back to h. Since every pair
//! starts a step (nearly) h apart, the direction from one feature to the other at the start of
//! the step is well defined, and it is the contact normal: no side has to be remembered or
//! decided, and the degenerate configurations of the folded Resch state (coincident corners,
//! coplanar panels) need no special case. Taking events below h and pushing back to h makes the
//! response continuous in the positions: a pair on the threshold gets a vanishing push, so
//! rounding differences between symmetric copies stay rounding-sized.
//!
//! The response ([`response`]) is eqs. (6)–(9): a virtual particle l″ on the panel (or edge)
//! at the contact point, and the force pair that moves the features h apart in this step; a
//! closing hinge is one row on its dihedral (`hinge_row`). All
//! events of a pass are corrected together ([`solve`]: conjugate gradients on the coupled rows
//! with an active set, order-independent), and detection and correction repeat until no event
//! is left. So a vertex touching several panels, a panel touched by several vertices, and a
//! vertex wedged between closing panels are handled by the same solve. A step whose passes run
//! out falls back on rigid impact zones ([`impact_zones`]), which leave no penetration.

pub mod broad_phase;
pub mod impact_zones;
pub mod narrow_phase;
pub mod response;
pub mod solve;

use crate::model::Model;
use broad_phase::CandidateList;
use nalgebra::Vector3;
use narrow_phase::{EdgeSweep, Sweep, Swept};
use solve::Mobility;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Re-linearisations of a pass's events before the next detection pass.
const REFINE: usize = 4;

/// Most detection–correction passes of a round solved with a mobility (rigid bars) before
/// the impact zones.
const CONSTRAINED_PASSES: usize = 20;

/// Most rounds of impact-zone merging after the passes ran out (each round that finds events
/// merges zones, so the particles bound it; this only bounds a pathological step).
const MAX_ZONE_ROUNDS: usize = 200;

/// What the scene asked for. The default, `Auto`, keeps panels from passing through each
/// other wherever the scene can make them; `Off` trades that for speed (contact costs several
/// times the step on large folded patterns while they open: docs/contact-cost.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactMode {
    /// Run each layer only when the scene can need it (rules in `model/build.rs`).
    #[default]
    Auto,
    /// Run both layers (unless a per-layer switch turns one off).
    On,
    /// No contact: panels may pass through each other.
    Off,
}

/// Contact settings and topology, fixed when the model is built.
#[derive(Clone, Debug)]
pub struct ContactModel {
    /// Layer (a): panels sharing a crease.
    pub hinge: bool,
    /// Layer (b): vertex–panel pairs sharing no crease.
    pub vertex_panel: bool,
    /// Candidate-list margin, m.
    pub margin: f64,
    /// Penetration tolerated after a step, m (1e-12 of the longest bar).
    pub tolerance: f64,
    /// Most detection–correction passes per step before the impact zones.
    pub max_passes: usize,
    /// Contact thickness h, m: layer (b) pushes a pair that came closer than h back to h.
    pub thickness: f64,
    /// How far a pair of layer (b) may end a step inside h before it is an event, m (1e-3·h):
    /// a corrected pair is re-detected at slightly different closest points, a rounding-sized
    /// depth that the corrections chase for dozens of passes if every such depth is an event.
    pub slack: f64,
    /// (creases) panel holding (i, j, k) and panel holding (l, k, j).
    pub crease_panels: Vec<[u32; 2]>,
    /// (particles + 1) CSR offsets into `creases_of`.
    pub creases_start: Vec<u32>,
    /// The creases each particle is a node of, in increasing order: a later pass of a step
    /// re-checks only the hinges of the particles the pass before moved.
    pub creases_of: Vec<u32>,
    /// (particles + 1) CSR offsets into `excluded`.
    pub excluded_start: Vec<u32>,
    /// Panels never paired with each particle in layer (b): its own panels and the panels it
    /// faces across a crease (those are layer (a)'s), and those of the particles tied to it,
    /// sorted per particle.
    pub excluded: Vec<u32>,
    /// (particles) the particle each one pairs as in layer (b): the smallest of its tie group
    /// (tied particles sit at one point while the tie holds, and meet there like the corners
    /// of one vertex), else itself.
    pub tie_rep: Vec<u32>,
}

/// Per-step contact figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepContact {
    /// Events found in the first pass (pairs closer than the thickness, closing hinges); those
    /// a restarted round finds after an in-step list rebuild are not counted.
    pub events: u32,
    /// Deepest penetration left after the correction, m (0 unless the impact zones could not
    /// remove it either).
    pub residual: f64,
    /// Detection passes run (impact-zone rounds included).
    pub passes: u32,
    /// Impact-zone rounds run (0 unless the passes ran out).
    pub zone_rounds: u32,
}

/// Scratch and history of the contact solver, owned by the stepper.
#[derive(Clone, Debug, Default)]
pub struct ContactWorkspace {
    /// Visit every pair in the first pass of each step, ignoring the triggers and the resting
    /// planes, and in later passes every pair of a moved particle that the first did not find
    /// clear, ignoring the triggers' slack (slower; the result must be bitwise the same, which a
    /// test checks).
    pub exhaustive: bool,
    /// Layer (b) candidates.
    pub list: CandidateList,
    /// (particles) the contact forces on each particle this step times c1 (kg·m; eq. 2's
    /// c1 = 2Δt²/(2 + μΔt)), from which the integrator books their work: m·Δx for a free
    /// particle; for a tie group, all on its first particle; with rigid bars, only the rows'
    /// own forces (the bars' response to them is not contact).
    pub impulse: Vec<Vector3<f64>>,
    /// Particles corrected this step, in first-touch order.
    pub touched: Vec<u32>,
    /// (particles) whether a particle is in `touched`.
    pub is_touched: Vec<bool>,
    /// The corrections of this pass, solved together ([`solve`]).
    pub rows: solve::Rows,
    /// (particles) inverse mass a correction meets, 1/kg: 1/m, the group's 1/Σm for the first
    /// particle of a held tie group (its row entries stand for the whole group), 0 for a
    /// held particle (a support puts it back, so contact must move the other side).
    inv_mass: Vec<f64>,
    /// (particles) the particle whose row entry stands for each one: the first of its held
    /// tie group, else itself.
    group_first: Vec<u32>,
    /// (particles + 1) CSR offsets into `followers`.
    followers_start: Vec<u32>,
    /// The other members of each held tie group, under its first particle: a correction of
    /// the group moves them with it.
    followers: Vec<u32>,
    /// Tie groups released when `inv_mass` and the groups were set (`usize::MAX`: not yet).
    released: usize,
    /// (particles) moved by the last pass's corrections: later passes re-check only pairs
    /// that involve one.
    dirty: Vec<bool>,
    /// Particles flagged in `dirty`.
    dirty_list: Vec<u32>,
    /// Whether this pass checks every pair the triggers fired (the first pass of a round).
    all: bool,
    /// Particles moved by the corrections of the current pass.
    moved_now: Vec<u32>,
    /// Rounds of detection begun (a step has one, more with rigid bars).
    round: u32,
    /// (particles) how far this round's corrections moved each particle, summed, m.
    corrected: Vec<f64>,
    /// Particles with a nonzero `corrected`.
    corrected_list: Vec<u32>,
    /// Vertex–panel and edge–edge pairs found clear in this round's first pass.
    clear: [Clearances; 2],
    /// Candidate ids to check in this pass: in the first pass of a round the vertex–panel ones
    /// of the particles that reached their trigger (sorted; the edge–edge ones are in
    /// `edge_ids`), in later ones those of the particles the last pass moved.
    ids: Vec<u32>,
    /// Creases to check in a later pass (those of the particles the last pass moved), sorted.
    crease_ids: Vec<u32>,
    /// (creases) the side a crease's last gap evaluation in a first pass armed its trigger for
    /// ([`HingeTrigger`]): 0 none (never evaluated, its last evaluation left no budget, or its
    /// budget ran out when a node fired), 1 near 0, 2 near 2π.
    hinge_armed: Vec<u8>,
    /// (creases) what each crease's last gap evaluation in a first pass bounds.
    hinge_triggers: Vec<HingeTrigger>,
    /// (particles) the `CandidateList::now` at which a particle has used up its share of the
    /// budget of one of its armed creases, m ([`HingeTrigger`]); ∞ once it fired, until its
    /// creases set it again.
    hinge_trigger: Vec<f64>,
    /// Particles that reached their hinge trigger at the last `fire` (of this round, or of
    /// its restart), each with tier bit 0 set (for [`collect_in_order`]).
    hinge_fired: Vec<(u32, u8)>,
    /// The creases of the particles in `hinge_fired`, each once, sorted.
    fired_creases: Vec<u32>,
    /// Scratch: the creases a first pass evaluates.
    hinge_todo: Vec<u32>,
    /// Scratch (per `hinge_todo` entry): its closing event and its new trigger.
    hinge_found: Vec<(Option<Event>, Option<HingeTrigger>)>,
    /// Hinge gaps evaluated in first passes, summed over the steps (the rest were skipped by
    /// their triggers).
    pub hinge_checks: u64,
    /// Edge–edge candidate ids of the particles that reached their trigger, sorted.
    edge_ids: Vec<u32>,
    /// Scratch (per candidate a first pass checks on the pool): what its check found.
    checked: Vec<Checked>,
    /// Scratch: the resting pairs a first pass found no longer held by their planes.
    woken: Vec<u32>,
    /// Resting pairs that first passes found no longer held by their planes, summed over the
    /// steps (each was then checked in full).
    pub rest_wakes: u64,
    /// Scratch: the pairs a first pass checks, with those merged in.
    merged: Vec<u32>,
    /// Particles that reached a trigger this step, with the tiers they reached (bit 0 near,
    /// bit 1 far).
    fired: Vec<(u32, u8)>,
    /// Generation stamps per candidate id, to collect each once.
    stamp: (u32, Vec<u32>),
    /// Scratch for [`collect_in_order`]: a bit per candidate id (or crease), to collect the
    /// first pass's candidates (and the fired particles' creases) in order.
    bits: Vec<u64>,
    /// Scratch: a flag byte per particle (what `fire` found) or crease (whether a first pass
    /// evaluates it).
    flags: Vec<u8>,
    events: Vec<Event>,
    /// With a mobility (rigid bars): the events the last pass of this round solved, which the
    /// next pass's solves keep as inequalities. The bars couple every particle, so a pass that
    /// corrects only its own events breaks the last pass's again (scratch log, 8 loops, 20 ms:
    /// 1 428, 714, 1 428, 714, … events until the passes ran out and the impact zones took
    /// over). Keeping every earlier pass's events instead converged in fewer passes but made
    /// each solve several times larger, and slower in all.
    kept: Vec<Event>,
    /// The keys ([`event_key`]) of this pass's events, sorted.
    current: Vec<(u8, u32)>,
    /// The fail-safe's rigid zones ([`impact_zones`]).
    zones: impact_zones::Zones,
    /// Scratch: the corrections of a solve (particle, Δx, Jᵀ·μ), applied after it.
    moves: Vec<(u32, Vector3<f64>, Vector3<f64>)>,
    /// The positions the last step's contact resolution ended at, m: the motion from them to
    /// the next step's start is added to the particles' travel.
    last_x1: Vec<Vector3<f64>>,
}

/// What a round's first pass learnt about each pair it visited and found clear: how far the
/// corrections of its four particles may move them (summed, m) before the pair can become an
/// event. Later passes of the round skip such a pair without computing anything.
///
/// Each bound of the first pass (distance at the build less the reaches, distance bound less
/// the relative motion, the separating plane's separation, the distances at the ends of the
/// step) is 1-Lipschitz in the particles' end positions (the only ones corrections move), so
/// a correction of |δ| at a particle shrinks it by at most |δ|.
#[derive(Clone, Debug, Default)]
struct Clearances {
    /// (candidates) the round each value was taken in.
    round: Vec<u32>,
    /// (candidates) the clearance, m.
    value: Vec<f64>,
}

impl Clearances {
    /// Records clearance c (m) of pair k in round r.
    fn set(&mut self, k: usize, r: u32, c: f64) {
        if self.round.len() <= k {
            self.round.resize(k + 1, u32::MAX);
            self.value.resize(k + 1, 0.0);
        }
        self.round[k] = r;
        self.value[k] = c;
    }

    /// Whether pair k, found clear in round r, stays clear after corrections that moved its
    /// particles by `moved` in all (m).
    fn holds(&self, k: usize, r: u32, moved: f64) -> bool {
        self.round.get(k) == Some(&r) && moved < self.value[k]
    }

    /// Whether a later pass of round r may skip pair k, of particles `ps` in trigger tier
    /// `far`, after corrections that moved each particle by `corrected` (m): its clearance
    /// from the round's first pass holds, or (unless `exact`: visiting exhaustively, or a
    /// resting pair, which is not part of the triggers) the triggers' slack does.
    fn later_pass_skips(
        &self,
        (k, r): (usize, u32),
        (ps, far): ([usize; 4], bool),
        list: &CandidateList,
        corrected: &[f64],
        exact: bool,
    ) -> bool {
        let moved = ps.iter().map(|&p| corrected[p]).sum();
        self.holds(k, r, moved) || (!exact && list.slack(ps, far) > moved)
    }
}

/// How far the four particles of a crease may travel, summed, before its hinge can close,
/// from a gap g evaluated at positions X (the tip's signed distance from the other panel's
/// plane, [`hinge_gap`]). Moving the particles by δ_p (D = Σδ_p) changes g by at most
/// D + (ℓ + D)·(2·e·D + D²)/A, where ℓ = |x_k − x_l|, e is the longest side and A the area of
/// the panel (i, j, k) at X (the unit normal turns by at most 2|Δm|/|m| for m = r_ij × r_kj,
/// |m| = 2A); for D ≤ e/10 that is at most L·D with L = 1 + 2.1·e·(ℓ + 0.1·e)/A. A particle's
/// path from X (the prediction of a step whose `CandidateList::now` was n and whose travel
/// at its start was t) to a later prediction with `now` n′ is at most n′ + n − 2t, so the
/// crease is skipped while Σ n′ − `reference` stays below `budget`.
///
/// That sum reads four particles per crease. So each node also gets a trigger: the crease
/// holds while no node has travelled a quarter of what is left of the budget since it was
/// set, so a first pass sums only the creases of the particles that reached theirs (a scan of
/// the particles), and sets their nodes' triggers again from what is left.
#[derive(Clone, Copy, Debug, Default)]
struct HingeTrigger {
    /// Σ over the crease's particles of 2t − n at the evaluation, m.
    reference: f64,
    /// Half the summed travel the bound allows (the other half is a margin for rounding), m;
    /// 0 if the gap was at its threshold.
    budget: f64,
}

impl HingeTrigger {
    /// The trigger of crease c after its gap `gap` (m) was evaluated at `x` against
    /// threshold `tolerance` (m) on side `near_zero`, with particles' travel and `now` (m).
    fn new(
        model: &Model,
        c: usize,
        x: &[Vector3<f64>],
        (gap, tolerance, near_zero): (f64, f64, bool),
        (travel, now): (&[f64], &[f64]),
    ) -> HingeTrigger {
        let nodes = model.crease_nodes[c].map(|p| p as usize);
        let (lipschitz, side) = gap_lipschitz(nodes.map(|p| x[p]));
        let slack = if near_zero { gap + tolerance } else { tolerance - gap };
        let budget = 0.5 * (slack / lipschitz).min(0.1 * side);
        let reference = nodes.iter().map(|&p| 2.0 * travel[p] - now[p]).sum();
        HingeTrigger {
            reference,
            // (NaN from a degenerate panel, or a gap past its threshold: always evaluate.)
            budget: if budget > 0.0 { budget } else { 0.0 },
        }
    }

    /// What is left of crease c's budget at the positions whose `CandidateList::now` is
    /// `now`, m: if it is positive, the crease cannot have closed on the side it was evaluated
    /// for.
    fn left(&self, model: &Model, c: usize, now: &[f64]) -> f64 {
        let n: f64 = model.crease_nodes[c].iter().map(|&p| now[p as usize]).sum();
        self.budget - (n - self.reference)
    }

    /// The `ContactWorkspace::hinge_armed` code of a crease armed on side `near_zero`.
    fn armed_code(near_zero: bool) -> u8 {
        if near_zero {
            1
        } else {
            2
        }
    }

    /// Whether `code` arms a crease on side `side` (beyond a quarter turn of closing, `None`:
    /// either side).
    fn armed_for(code: u8, side: Option<bool>) -> bool {
        side.map_or(code != 0, |near_zero| code == Self::armed_code(near_zero))
    }

    /// Arms crease c with `code` if `left` (m) is positive, lowering its nodes' triggers to
    /// `now` plus a quarter of it: while no node's `now` reaches its trigger, the crease's
    /// travel stays within its budget. Else disarms it.
    fn arm(
        model: &Model,
        c: usize,
        (left, code): (f64, u8),
        now: &[f64],
        (armed, node_trigger): (&mut [u8], &mut [f64]),
    ) {
        if left > 0.0 {
            armed[c] = code;
            for p in model.crease_nodes[c].map(|p| p as usize) {
                // (The least over its creases: the same in any order.)
                node_trigger[p] = node_trigger[p].min(now[p] + 0.25 * left);
            }
        } else {
            armed[c] = 0;
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Event {
    /// Crease c closed through 0 (or 2π).
    Hinge(u32),
    /// Candidate k's vertex came within h of its panel's point with weights w; n is the unit
    /// direction from the panel to the vertex at the start of the step.
    Pair(u32, [f64; 3], Vector3<f64>),
    /// Edge candidate k's edges came within h at parameters (s, u); n is the unit direction
    /// from the first edge to the second at the start of the step.
    Edge(u32, f64, f64, Vector3<f64>),
}

impl ContactWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> ContactWorkspace {
        ContactWorkspace {
            impulse: vec![Vector3::zeros(); model.particles()],
            is_touched: vec![false; model.particles()],
            dirty: vec![false; model.particles()],
            corrected: vec![0.0; model.particles()],
            hinge_armed: vec![0; model.creases()],
            hinge_triggers: vec![HingeTrigger::default(); model.creases()],
            hinge_trigger: vec![f64::INFINITY; model.particles()],
            released: usize::MAX,
            zones: impact_zones::Zones::new(model.particles()),
            list: CandidateList {
                parallel: crate::forces::runs_parallel(model),
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// The masses corrections meet and the tie groups they move as one, for the ties held at
    /// time `t` (s); rebuilt only when a tie was released since.
    fn set_groups(&mut self, model: &Model, t: f64) {
        let c = model.constraints.as_ref();
        let released = c.map_or(0, |c| c.released_by(t));
        if released == self.released {
            return;
        }
        self.released = released;
        let groups = crate::integrator::constraints::groups(model, t);
        let mut followers: Vec<Vec<u32>> = vec![Vec::new(); model.particles()];
        for &(p, first) in &groups.followers {
            followers[first as usize].push(p);
        }
        (self.group_first, self.inv_mass) = (groups.first, groups.inv_mass);
        self.followers_start = vec![0];
        self.followers.clear();
        for list in followers {
            self.followers.extend(list);
            self.followers_start.push(self.followers.len() as u32);
        }
    }

    /// The particle whose row entry stands for particle p (the first of its held tie group).
    pub(super) fn group_first(&self, p: u32) -> u32 {
        self.group_first[p as usize]
    }

    /// Moves particle p's prediction by dx and records it (touched, moved), and
    /// with it the followers of its tie group.
    fn displace_group(&mut self, p: u32, dx: Vector3<f64>, x1: &mut [Vector3<f64>], track_reach: bool) {
        self.displace(p, dx, x1, track_reach);
        let (a, b) = (
            self.followers_start[p as usize] as usize,
            self.followers_start[p as usize + 1] as usize,
        );
        for i in a..b {
            self.displace(self.followers[i], dx, x1, track_reach);
        }
    }

    /// Moves particle p's prediction by dx and records it (touched, moved).
    fn displace(&mut self, p: u32, dx: Vector3<f64>, x1: &mut [Vector3<f64>], track_reach: bool) {
        let q = p as usize;
        x1[q] += dx;
        if track_reach {
            self.list.moved(q, &x1[q]);
        }
        self.moved_now.push(p);
        if self.corrected[q] == 0.0 {
            self.corrected_list.push(p);
        }
        self.corrected[q] += dx.norm();
        if !self.is_touched[q] {
            self.is_touched[q] = true;
            self.touched.push(p);
        }
    }

    /// Solves the pass's rows together and moves the particles (an order-independent
    /// result: a symmetric unfolding stays symmetric).
    fn commit(&mut self, x1: &mut [Vector3<f64>], track_reach: bool, mobility: Option<&mut dyn Mobility>) {
        let mut moves = std::mem::take(&mut self.moves);
        moves.clear();
        self.rows
            .solve(&self.inv_mass, mobility, |p, dx, f| moves.push((p, dx, f)));
        for &(p, dx, f) in &moves {
            self.displace_group(p, dx, x1, track_reach);
            self.impulse[p as usize] += f;
        }
        self.moves = moves;
    }

    /// Adds the kept events of the last pass (those not found again in this one) as
    /// inequalities, and with `refine` this pass's events that hold now (depth ≤ tolerance): a
    /// re-linearisation corrects only the events deeper than that, and must not undo the others.
    fn add_kept_rows(&mut self, model: &Model, cm: &ContactModel, x1: &[Vector3<f64>], theta0: &[f64], refine: bool) {
        let kept = std::mem::take(&mut self.kept);
        for e in &kept {
            if self.current.binary_search(&event_key(e)).is_err() {
                add_row(model, cm, x1, theta0, self, *e, true);
            }
        }
        self.kept = kept;
        if refine {
            for k in 0..self.events.len() {
                let e = self.events[k];
                if depth(model, cm, x1, theta0, &self.list, &e) <= cm.tolerance {
                    add_row(model, cm, x1, theta0, self, e, true);
                }
            }
        }
    }

    /// One impact-zone round: merges the particles of every event left into zones and moves
    /// the zones that changed rigidly. Events inside one zone are dropped first: a rigid zone
    /// keeps its features as far apart as they started, so they are artefacts of the straight
    /// paths the narrow phase assumes for its turning particles. False if no zone moved.
    fn zone_round(&mut self, model: &Model, x0: &[Vector3<f64>], x1: &mut [Vector3<f64>], track_reach: bool) -> bool {
        let mut events = std::mem::take(&mut self.events);
        events.retain(|e| !self.zones.together(&event_particles(model, &self.list, e)));
        for e in &events {
            self.zones.merge(&event_particles(model, &self.list, e));
        }
        self.events = events;
        let mut moves = std::mem::take(&mut self.moves);
        moves.clear();
        let moved = self.zones.move_rigidly(&model.particle_mass, x0, x1, |p, x| {
            moves.push((p, x - x1[p as usize], Vector3::zeros()))
        });
        for &(p, dx, _) in &moves {
            if dx != Vector3::zeros() {
                self.displace(p, dx, x1, track_reach);
                self.impulse[p as usize] += dx * model.particle_mass[p as usize];
            }
        }
        self.moves = moves;
        moved > 0
    }
}

/// The particles an event involves.
fn event_particles(model: &Model, list: &CandidateList, e: &Event) -> [u32; 4] {
    match *e {
        Event::Hinge(c) => model.crease_nodes[c as usize],
        Event::Pair(k, _, _) => list.candidates[k as usize].particles(model),
        Event::Edge(k, _, _, _) => list.edge_candidates[k as usize].particles(model),
    }
}

/// Removes every penetration from the predicted positions `x1` (step n+1) of a step that
/// starts at `x0` (step n), where `theta0` are the crease angles at `x0`: one round of
/// detection and correction on the sweep x0 → `x1`, between [`ContactWorkspace::begin`] and
/// [`ContactWorkspace::finish`] of the step. A step may run
/// several rounds when something else moves `x1` between them (the rigid-bar projection): each
/// round sees the step's whole sweep, and the contact forces add up in `impulse`.
pub fn resolve_round(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &mut [Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    mut mobility: Option<&mut dyn Mobility>,
) -> StepContact {
    let mut built = false;
    if cm.vertex_panel {
        built = cw.list.maintain(model, cm, x0, x1);
        cw.fire();
    }
    cw.start_round();
    let mut restart = false;
    let mut out = StepContact::default();
    // A pass with a mobility costs a bar solve per iteration, and a contact the bars can
    // hardly make room for converges slowly: the impact zones (rigid, like the bars) take over
    // sooner.
    let max_passes = if mobility.is_some() {
        cm.max_passes.min(CONSTRAINED_PASSES)
    } else {
        cm.max_passes
    };
    let last = max_passes + MAX_ZONE_ROUNDS;
    for pass in 0..=last {
        out.passes += 1;
        cw.start_pass(pass == 0 || restart);
        let mut events = std::mem::take(&mut cw.events);
        events.clear();
        if cm.hinge {
            detect_hinges(model, cm, x1, theta0, cw, &mut events);
        }
        if cm.vertex_panel {
            detect_pairs(model, cm, (x0, x1), cw, &mut events, false);
            detect_pairs(model, cm, (x0, x1), cw, &mut events, true);
        }
        cw.events = events;
        if cw.events.is_empty() {
            break;
        }
        if pass == 0 {
            out.events = cw.events.len() as u32;
        }
        if pass >= max_passes {
            // The passes ran out: rigid impact zones, until no event is left.
            out.zone_rounds += 1;
            if pass == last || !cw.zone_round(model, x0, x1, cm.vertex_panel) {
                out.residual = cw
                    .events
                    .iter()
                    .map(|e| depth(model, cm, x1, theta0, &cw.list, e))
                    .fold(0.0, f64::max);
                break;
            }
            restart = cm.vertex_panel && cw.rebuild_if_overreached(model, cm, x0, x1, &mut built);
            continue;
        }
        let constrained = mobility.is_some();
        if constrained {
            cw.current.clear();
            cw.current.extend(cw.events.iter().map(event_key));
            cw.current.sort_unstable();
        }
        for k in 0..cw.events.len() {
            apply(model, cm, x1, theta0, cw, k);
        }
        if constrained {
            cw.add_kept_rows(model, cm, x1, theta0, false);
        }
        cw.commit(x1, cm.vertex_panel, reborrow(&mut mobility));
        // The same events, linearised again where they still penetrate (the solve is linear,
        // the geometry is not; the regularisation leaves a few per cent): cheaper than
        // detecting afresh.
        for _ in 0..REFINE {
            let mut again = false;
            for k in 0..cw.events.len() {
                if depth(model, cm, x1, theta0, &cw.list, &cw.events[k]) > cm.tolerance {
                    apply(model, cm, x1, theta0, cw, k);
                    again = true;
                }
            }
            if !again {
                break;
            }
            if constrained {
                cw.add_kept_rows(model, cm, x1, theta0, true);
            }
            cw.commit(x1, cm.vertex_panel, reborrow(&mut mobility));
        }
        if constrained {
            cw.kept.clear();
            let ContactWorkspace { kept, events, .. } = &mut *cw;
            kept.extend_from_slice(events);
        }
        restart = cm.vertex_panel && cw.rebuild_if_overreached(model, cm, x0, x1, &mut built);
    }
    cw.zones.clear();
    cw.clear_dirty();
    out
}

/// The mobility for one more solve of the round.
fn reborrow<'b>(m: &'b mut Option<&mut dyn Mobility>) -> Option<&'b mut dyn Mobility> {
    match m {
        Some(m) => Some(&mut **m),
        None => None,
    }
}

impl ContactWorkspace {
    /// Starts a step at `x0`: clears the last step's corrections, and adds the motion since
    /// the last step's contact ended (supports, ties and the rigid-bar projection move
    /// particles after contact; a caller may move them between runs) to the particles' travel,
    /// so the distance bounds stay valid.
    pub fn begin(&mut self, model: &Model, cm: &ContactModel, x0: &[Vector3<f64>], t: f64) {
        self.set_groups(model, t);
        for &p in &self.touched {
            self.impulse[p as usize] = Vector3::zeros();
            self.is_touched[p as usize] = false;
        }
        self.touched.clear();
        if cm.vertex_panel && self.last_x1.len() == x0.len() {
            self.list.add_moved_travel(&self.last_x1, x0);
        }
    }

    /// Ends a step whose contact left `x1`: its motion from `x0` joins the particles' travel.
    pub fn finish(&mut self, cm: &ContactModel, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) {
        if cm.vertex_panel {
            self.list.add_travel(x0, x1);
        }
        self.last_x1.clear();
        self.last_x1.extend_from_slice(x1);
    }
}

impl ContactWorkspace {
    /// Rebuilds the candidate list inside a round when this round's corrections moved a particle
    /// so far that pairs left out of the list could meet: beyond `CandidateList::limit` from its
    /// build position, or, if the list was built for this step (`built`), that far from where
    /// the build took it to end the step. The round then starts afresh with the new list (its
    /// next pass visits every pair of the particles that fire). True if it rebuilt.
    fn rebuild_if_overreached(
        &mut self,
        model: &Model,
        cm: &ContactModel,
        x0: &[Vector3<f64>],
        x1: &[Vector3<f64>],
        built: &mut bool,
    ) -> bool {
        let limit = CandidateList::limit(cm);
        let over = |p: &u32| {
            let p = *p as usize;
            if *built {
                self.corrected[p] > limit
            } else {
                self.list.reach[p] > limit
            }
        };
        if !self.corrected_list.iter().any(over) {
            return false;
        }
        self.list.rebuild(model, cm, x0, x1);
        self.fire();
        self.start_round();
        *built = true;
        true
    }

    /// Starts a round of detection: no pair is known clear, no particle corrected.
    fn start_round(&mut self) {
        self.round = self.round.wrapping_add(1);
        self.kept.clear();
        for &p in &self.corrected_list {
            self.corrected[p as usize] = 0.0;
        }
        self.corrected_list.clear();
    }

    /// Starts a detection pass: the first of a step checks every pair, later ones only the
    /// pairs with a particle the previous pass moved.
    fn start_pass(&mut self, first: bool) {
        for &p in &self.dirty_list {
            self.dirty[p as usize] = false;
        }
        self.dirty_list.clear();
        self.all = first;
        if !first {
            for &p in &self.moved_now {
                if !self.dirty[p as usize] {
                    self.dirty[p as usize] = true;
                    self.dirty_list.push(p);
                }
            }
        }
        self.moved_now.clear();
    }

    fn clear_dirty(&mut self) {
        self.start_pass(true);
    }
}

impl ContactWorkspace {
    /// The particles whose travel over the step to the prediction (`CandidateList::now`, set
    /// with the reaches) reaches a trigger, and their candidates of the tiers reached, in id
    /// order (the order of the full list, so the events of a pass come in the same order
    /// whichever pairs the triggers leave out; resting pairs are not among them). Those
    /// triggers are reset; the first pass lowers them again from every pair it visits and does
    /// not put to rest.
    fn fire(&mut self) {
        let list = &mut self.list;
        self.fired.clear();
        self.hinge_fired.clear();
        let ([near, far], all) = (&list.trigger, self.exhaustive);
        // (A plain scan, a flag byte per particle that the compiler vectorises, read back eight
        // at a time: a comparison per particle costs less than a parallel loop's start.)
        let triggers = near.iter().zip(far).zip(&self.hinge_trigger);
        let flag = |(&now, ((&near, &far), &hinge)): (&f64, ((&f64, &f64), &f64))| {
            (all || now >= near) as u8 | ((all || now >= far) as u8) << 1 | ((now >= hinge) as u8) << 2
        };
        self.flags.clear();
        self.flags.extend(list.now.iter().zip(triggers).map(flag));
        debug_assert!(self.flags.len() == list.now.len());
        let (fired, hinge_fired) = (&mut self.fired, &mut self.hinge_fired);
        for_flagged(&self.flags, |p, flag| {
            if flag & 3 != 0 {
                fired.push((p, flag & 3));
            }
            if flag & 4 != 0 {
                hinge_fired.push((p, 1));
            }
        });
        for &(p, tiers) in &self.fired {
            for (tier, trigger) in list.trigger.iter_mut().enumerate() {
                if tiers >> tier & 1 == 1 {
                    trigger[p as usize] = f64::INFINITY;
                }
            }
        }
        let list = &self.list;
        // (Resting pairs are tested against their planes instead: tier 2, which no particle
        // reaches.)
        let tier = |edges: bool, k: u32| {
            if list.is_resting(edges, k) {
                2
            } else {
                list.is_far(edges, k) as u8
            }
        };
        let vf_csr = (&list.vf_start[..], &list.vf_of[..], list.candidates.len(), |k| {
            tier(false, k)
        });
        collect_in_order(&self.fired, vf_csr, &mut self.bits, &mut self.ids);
        collect_in_order(
            &self.fired,
            (&list.ee_start, &list.ee_of, list.edge_candidates.len(), |k| {
                tier(true, k)
            }),
            &mut self.bits,
            &mut self.edge_ids,
        );
    }
}

/// The candidates (CSR `start`, `of`, `count` of them; `tier` gives a candidate's tier: 0 near,
/// 1 far, 2 none) of the tiers each of the `particles` reached, each once, in id order (a bit
/// per candidate, read back word by word).
fn collect_in_order(
    particles: &[(u32, u8)],
    (start, of, count, tier): (&[u32], &[u32], usize, impl Fn(u32) -> u8),
    bits: &mut Vec<u64>,
    ids: &mut Vec<u32>,
) {
    bits.clear();
    bits.resize(count.div_ceil(64), 0);
    for &(p, tiers) in particles {
        for &k in &of[start[p as usize] as usize..start[p as usize + 1] as usize] {
            if tiers >> tier(k) & 1 == 1 {
                broad_phase::set_bit(bits, k as usize, true);
            }
        }
    }
    ids.clear();
    for (w, &word) in bits.iter().enumerate() {
        let mut word = word;
        while word != 0 {
            ids.push((w * 64) as u32 + word.trailing_zeros());
            word &= word - 1;
        }
    }
}

/// Calls `f(i, flag)` for every nonzero `flags[i]`, in increasing i, skipping eight zero
/// flags at a time.
fn for_flagged(flags: &[u8], mut f: impl FnMut(u32, u8)) {
    let mut chunks = flags.chunks_exact(8);
    for (w, chunk) in chunks.by_ref().enumerate() {
        if u64::from_ne_bytes(chunk.try_into().expect("a chunk of eight")) != 0 {
            for (i, &flag) in chunk.iter().enumerate() {
                if flag != 0 {
                    f((8 * w + i) as u32, flag);
                }
            }
        }
    }
    let rest = flags.len() / 8 * 8;
    for (i, &flag) in chunks.remainder().iter().enumerate() {
        if flag != 0 {
            f((rest + i) as u32, flag);
        }
    }
}

/// The candidates of the dirty particles, each once, in the order of the dirty list (first
/// touch, which is deterministic); a later pass re-checks only them.
fn collect(dirty: &[u32], start: &[u32], of: &[u32], stamp: &mut (u32, Vec<u32>), ids: &mut Vec<u32>) {
    ids.clear();
    stamp.0 = stamp.0.wrapping_add(1);
    if stamp.0 == 0 {
        // (After 2³² collections: unused entries hold 0, so start the generations afresh.)
        stamp.1.fill(0);
        stamp.0 = 1;
    }
    if stamp.1.len() < of.len() {
        stamp.1.resize(of.len(), 0);
    }
    for &p in dirty {
        for &k in &of[start[p as usize] as usize..start[p as usize + 1] as usize] {
            if stamp.1[k as usize] != stamp.0 {
                stamp.1[k as usize] = stamp.0;
                ids.push(k);
            }
        }
    }
}

/// Signed distance of the tip l of crease c from the plane of its panel (i, j, k), positive on
/// the side the tip starts on for θ ∈ (0, π); and whether the panels face each other
/// (cos θ > 0).
fn hinge_gap(model: &Model, c: usize, x: &[Vector3<f64>]) -> (f64, bool) {
    gap_of(model.crease_nodes[c].map(|p| x[p as usize]))
}

/// [`hinge_gap`] of the crease nodes at [x_i, x_j, x_k, x_l].
fn gap_of([xi, xj, xk, xl]: [Vector3<f64>; 4]) -> (f64, bool) {
    let (r_ij, r_kj, r_kl) = (xi - xj, xk - xj, xk - xl);
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    (m.dot(&r_kl) / m.norm(), m.dot(&n) > 0.0)
}

/// The constant L of [`HingeTrigger`] for the crease nodes at [x_i, x_j, x_k, x_l], and the
/// longest side e of the panel (i, j, k), m: moving the nodes by D in all, D ≤ e/10, changes
/// the gap by at most L·D.
fn gap_lipschitz([xi, xj, xk, xl]: [Vector3<f64>; 4]) -> (f64, f64) {
    let (r_ij, r_kj, r_ik) = (xi - xj, xk - xj, xi - xk);
    let area = 0.5 * r_ij.cross(&r_kj).norm();
    let side = r_ij
        .norm_squared()
        .max(r_kj.norm_squared())
        .max(r_ik.norm_squared())
        .sqrt();
    let ell = (xk - xl).norm();
    (1.0 + 2.1 * side * (ell + 0.1 * side) / area, side)
}

/// The closing hinges at `x1`: in the first pass of a round, every crease within a quarter turn
/// of closing whose particles travelled far enough since its last evaluation to close it
/// ([`HingeTrigger`]; all of them with `exhaustive`, or without the vertex–panel layer, which
/// keeps the travel), evaluated in parallel on large models when there are many; in later
/// ones, only those of the particles the last pass moved, in crease order like the first.
fn detect_hinges(
    model: &Model,
    cm: &ContactModel,
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    events: &mut Vec<Event>,
) {
    let side = |c: usize| {
        let t = theta0[c];
        let near_zero = t < FRAC_PI_2;
        (near_zero || t > TAU - FRAC_PI_2).then_some(near_zero)
    };
    let gap_of = |c: usize, near_zero: bool| {
        let (gap, facing) = hinge_gap(model, c, x1);
        let crossed = if near_zero {
            gap < -cm.tolerance
        } else {
            gap > cm.tolerance
        };
        (gap, (crossed && facing).then_some(Event::Hinge(c as u32)))
    };
    if !cw.all {
        let mut creases = std::mem::take(&mut cw.crease_ids);
        collect(
            &cw.dirty_list,
            &cm.creases_start,
            &cm.creases_of,
            &mut cw.stamp,
            &mut creases,
        );
        creases.sort_unstable();
        let closed = |&c: &u32| side(c as usize).and_then(|near_zero| gap_of(c as usize, near_zero).1);
        events.extend(creases.iter().filter_map(closed));
        cw.crease_ids = creases;
        return;
    }
    // Triggers need the travel the vertex–panel layer keeps.
    let triggered = cm.vertex_panel && !cw.exhaustive;
    let ContactWorkspace {
        hinge_armed: armed,
        hinge_triggers: triggers,
        hinge_trigger: node_trigger,
        hinge_fired,
        fired_creases,
        bits,
        flags,
        hinge_todo: todo,
        hinge_found: found,
        list,
        ..
    } = &mut *cw;
    let (travel, now) = (&list.travel[..], &list.now[..]);
    // The creases of the particles that reached their trigger: those with budget left give
    // their nodes triggers again, the others are disarmed.
    let csr = (&cm.creases_start[..], &cm.creases_of[..], theta0.len(), |_| 0);
    collect_in_order(hinge_fired, csr, bits, fired_creases);
    for &(p, _) in hinge_fired.iter() {
        // (Reset here, not in `fire`: only the pass that re-arms its creases may clear it.)
        node_trigger[p as usize] = f64::INFINITY;
    }
    for &c in fired_creases.iter() {
        let c = c as usize;
        let code = armed[c];
        let left = if HingeTrigger::armed_for(code, side(c)) {
            triggers[c].left(model, c, now)
        } else {
            0.0
        };
        HingeTrigger::arm(model, c, (left, code), now, (armed, node_trigger));
    }
    // Every crease within a quarter turn of closing not armed for its side (all of them
    // without triggers): a flag per crease as in `fire`'s scan, the code its side would arm (1
    // near 0, 2 near 2π) unless it is armed for that side already.
    let wanted = |(&code, &t): (&u8, &f64)| {
        let want = (t < FRAC_PI_2) as u8 | ((t > TAU - FRAC_PI_2) as u8) << 1;
        want * (!triggered || code != want) as u8
    };
    flags.clear();
    flags.extend(armed.iter().zip(theta0).map(wanted));
    todo.clear();
    for_flagged(flags, |c, _| todo.push(c));
    // (crease) → (its closing event, its new trigger).
    let check = |&c: &u32| {
        let (c, near_zero) = (c as usize, side(c as usize) == Some(true));
        let (gap, event) = gap_of(c, near_zero);
        let trigger = cm
            .vertex_panel
            .then(|| HingeTrigger::new(model, c, x1, (gap, cm.tolerance, near_zero), (travel, now)));
        (event, trigger)
    };
    // (In crease order on any number of threads: the events come as in a serial loop.)
    check_all(todo, list.parallel, found, check);
    for (&c, &(event, trigger)) in todo.iter().zip(found.iter()) {
        events.extend(event);
        if let Some(trigger) = trigger {
            let (c, near_zero) = (c as usize, side(c as usize) == Some(true));
            let left = trigger.left(model, c, now);
            triggers[c] = trigger;
            let code = HingeTrigger::armed_code(near_zero);
            HingeTrigger::arm(model, c, (left, code), now, (armed, node_trigger));
        }
    }
    cw.hinge_checks += found.len() as u64;
}

/// What the check of one vertex–panel or edge–edge pair in a pass found.
#[derive(Clone, Copy, Debug)]
struct Checked {
    /// A lower bound on the pair's distance at the start of the step (m) to take as its new
    /// [`broad_phase::Bound`] (which lowers its particles' triggers), if the pass re-takes it.
    refer: Option<f64>,
    /// How far corrections may move its particles (summed, m) before it can become an event,
    /// if the first pass of a round found it clear ([`Clearances`]).
    clear: Option<f64>,
    /// Its event, if it is one.
    event: Option<Event>,
    /// The normal of the separating plane it now rests on, if the first pass puts it to rest
    /// (`CandidateList::resting`; it then re-takes no bound).
    rest: Option<Vector3<f64>>,
}

impl Checked {
    /// A pair clear by `clear` (m, recorded in a first pass only), re-taking `refer` as its
    /// bound (in a first pass only, unless `always`).
    fn clear(all: bool, refer: f64, always: bool, clear: f64) -> Checked {
        Checked {
            refer: (all || always).then_some(refer),
            clear: all.then_some(clear),
            event: None,
            rest: None,
        }
    }
}

/// Whether `items` checks of a model that runs in parallel (`parallel`) are worth the pool.
fn on_pool(parallel: bool, items: usize) -> bool {
    parallel && items >= 2 * broad_phase::ITEMS_PER_TASK
}

/// `check` of every item of `ids`, in their order, into `out`: on the rayon pool when
/// [`on_pool`] (each item's check reads only shared data, so the results are the same on any
/// number of threads), else in a plain loop.
fn check_all<T: Send>(ids: &[u32], parallel: bool, out: &mut Vec<T>, check: impl Fn(&u32) -> T + Sync + Send) {
    out.clear();
    if on_pool(parallel, ids.len()) {
        use rayon::prelude::*;
        let items = ids.par_iter().with_min_len(broad_phase::ITEMS_PER_TASK);
        items.map(check).collect_into_vec(out);
    } else {
        out.extend(ids.iter().map(check));
    }
}

/// The vertex–panel events at `x1` (or, with `edges`, the edge–edge ones): in the first pass
/// of a round, those of the candidates the triggers fired (`ContactWorkspace::fire`) and of the
/// resting pairs their planes no longer hold (`CandidateList::wake`; the others are clear),
/// checked in parallel on large models when there are many (a first-pass check reads nothing
/// an earlier record changes: records lower triggers, set their own pair's bound and
/// clearance, and put it to rest, so the results are the same); in later ones, those of the
/// particles the last pass moved that neither their clearances nor the triggers' slack skip
/// (a resting pair only its clearance), in a plain loop (a later pass's bounds lower the
/// triggers its skip tests read). With `exhaustive`, every resting pair is woken and none is
/// put to rest.
fn detect_pairs(
    model: &Model,
    cm: &ContactModel,
    (x0, x1): (&[Vector3<f64>], &[Vector3<f64>]),
    cw: &mut ContactWorkspace,
    events: &mut Vec<Event>,
    edges: bool,
) {
    let ContactWorkspace {
        exhaustive,
        list,
        all,
        dirty_list,
        ids,
        edge_ids,
        stamp,
        round,
        corrected,
        clear,
        checked,
        woken,
        merged,
        rest_wakes,
        ..
    } = cw;
    let (all, round, clear, exhaustive) = (*all, *round, &mut clear[edges as usize], *exhaustive);
    let ids = match (all, edges) {
        (true, false) => ids,
        (true, true) => edge_ids,
        (false, false) => {
            collect(dirty_list, &list.vf_start, &list.vf_of, stamp, ids);
            ids
        }
        (false, true) => {
            collect(dirty_list, &list.ee_start, &list.ee_of, stamp, ids);
            ids
        }
    };
    // A first pass tests the resting pairs against their planes; those no longer held join
    // the pairs to check, in id order.
    if all {
        // (Exhaustively, every resting pair is woken: none is left to its plane.)
        let holds = if exhaustive { f64::INFINITY } else { cm.thickness };
        list.wake(model, edges, (x0, x1), holds, woken, |k, c| clear.set(k, round, c));
        *rest_wakes += woken.len() as u64;
        if !woken.is_empty() {
            merge_sorted(ids, woken, merged);
            std::mem::swap(ids, merged);
        }
    }
    let rest = (all && !exhaustive).then_some(cm.thickness + 2.0 * list.far_share);
    let check = |list: &CandidateList, k: usize| check_candidate(model, cm, (x0, x1), list, k, (all, edges, rest));
    let mut record = |list: &mut CandidateList, clear: &mut Clearances, k: usize, found: Checked| {
        if let Some(d) = found.refer {
            let ps = list.pair(model, edges, k).2;
            list.refer((edges, k), ps, d, cm.thickness);
        }
        if let Some(n) = found.rest {
            list.rest(edges, k as u32, n);
        }
        if let Some(c) = found.clear {
            clear.set(k, round, c);
        }
        events.extend(found.event);
    };
    if all && on_pool(list.parallel, ids.len()) {
        let shared = &*list;
        check_all(ids, true, checked, |&k| check(shared, k as usize));
        for (&k, &found) in ids.iter().zip(checked.iter()) {
            record(list, clear, k as usize, found);
        }
        return;
    }
    for &k in ids.iter() {
        let k = k as usize;
        if !all {
            let (ps, far) = (list.pair(model, edges, k).2, list.is_far(edges, k as u32));
            // (A resting pair adds nothing to the triggers: only its clearance can skip it.)
            let exact = exhaustive || list.is_resting(edges, k as u32);
            if clear.later_pass_skips((k, round), (ps, far), list, corrected, exact) {
                continue;
            }
        }
        let found = check(list, k);
        record(list, clear, k, found);
    }
}

/// The sorted union of the sorted, disjoint `a` and `b`, into `out`.
fn merge_sorted(a: &[u32], b: &[u32], out: &mut Vec<u32>) {
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i] < b[j] {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
}

/// The check of candidate k (vertex–panel, or edge–edge with `edges`) over the step x0 → x1,
/// in the first pass of a round (`all`) or a later one, cheapest bounds first: the reaches, the
/// distance bound less the relative motion, the separating plane along the start direction,
/// the distances at the ends of the step ([`swept_check`]), and only then the swept narrow
/// phase ([`pair_event`]).
fn check_candidate(
    model: &Model,
    cm: &ContactModel,
    (x0, x1): (&[Vector3<f64>], &[Vector3<f64>]),
    list: &CandidateList,
    k: usize,
    (all, edges, rest): (bool, bool, Option<f64>),
) -> Checked {
    let near = cm.thickness;
    let (distance, bound, ps) = list.pair(model, edges, k);
    let [p0, p1, p2, p3] = ps;
    let lower = bound.now(list.travel_of(ps));
    let reach = &list.reach;
    let far = if edges {
        reach[p0].max(reach[p1]) + reach[p2].max(reach[p3])
    } else {
        reach[p0] + reach[p1].max(reach[p2]).max(reach[p3])
    };
    if distance > far + near {
        // (The first pass re-takes every bound it passes: the triggers it reset need them.)
        return Checked::clear(all, lower.max(distance - far), false, distance - far - near);
    }
    let d = |v: usize| x1[v] - x0[v];
    let motion = if edges {
        relative_motion([d(p0), d(p1)], [d(p2), d(p3)])
    } else {
        relative_motion([d(p0)], [d(p1), d(p2), d(p3)])
    };
    if lower - motion >= near {
        return Checked::clear(all, lower, false, lower - motion - near);
    }
    let at = |v: usize| [x0[v], x1[v]];
    if edges {
        let sweep = EdgeSweep {
            p: [at(p0), at(p1)],
            q: [at(p2), at(p3)],
        };
        let (s0, u0, d0) = sweep.closest_at(0.0);
        let r0 = (x0[p2] + (x0[p3] - x0[p2]) * u0) - (x0[p0] + (x0[p1] - x0[p0]) * s0);
        let normal = start_direction(r0, d0);
        let sep = normal.map(|n| separation(n, &sweep.p, &sweep.q));
        let deep = |(s, u): (f64, f64), n: Vector3<f64>| {
            let e = Event::Edge(k as u32, s, u, n);
            (edge_depth(model, cm, x1, &list.edge_candidates, &e) > cm.slack).then_some(e)
        };
        swept_check(&sweep, (normal, sep, d0), motion, (near, all, rest), deep)
    } else {
        let sweep = Sweep {
            p: at(p0),
            tri: [at(p1), at(p2), at(p3)],
        };
        let (w0, d0) = sweep.closest_at(0.0);
        let normal = start_direction(x0[p0] - (x0[p1] * w0[0] + x0[p2] * w0[1] + x0[p3] * w0[2]), d0);
        let sep = normal.map(|n| separation(n, &sweep.tri, &[sweep.p]));
        let deep = |w: [f64; 3], n: Vector3<f64>| {
            let e = Event::Pair(k as u32, w, n);
            (pair_depth(model, cm, x1, &list.candidates, &e) > cm.slack).then_some(e)
        };
        swept_check(&sweep, (normal, sep, d0), motion, (near, all, rest), deep)
    }
}

/// The rest of a pair's check once its features are swept, from their start distance `d0`
/// (m), the unit direction between their closest points then (`normal`; none if they touch)
/// and the separation along it over the step (`sep`, [`separation`]): clear if the separating
/// plane or the distances at both ends of the step keep them h apart, else the narrow phase's
/// event, made by `deep` ([`pair_event`]). Every outcome re-takes d0 as the pair's bound,
/// except a pair the plane keeps clear that starts closer than `rest` (m, given in first passes
/// only, and not when visiting exhaustively): it is put to rest on that plane instead.
fn swept_check<S: Swept>(
    sweep: &S,
    (normal, sep, d0): (Option<Vector3<f64>>, Option<f64>, f64),
    motion: f64,
    (near, all, rest): (f64, bool, Option<f64>),
    deep: impl Fn(S::At, Vector3<f64>) -> Option<Event>,
) -> Checked {
    if let Some(sep) = sep.filter(|&sep| sep >= near) {
        if rest.is_some_and(|below| d0 < below) && normal.is_some() {
            return Checked {
                refer: None,
                clear: Some(sep - near),
                event: None,
                rest: normal,
            };
        }
        return Checked::clear(all, d0, true, sep - near);
    }
    let end = sweep.closest(1.0);
    if end.1 >= near && d0 + end.1 - motion >= 2.0 * near {
        return Checked::clear(all, d0, true, (end.1 - near).min(0.5 * (d0 + end.1 - motion) - near));
    }
    let event = normal.and_then(|normal| pair_event(sweep, (normal, d0), end, motion, near, deep));
    Checked {
        refer: Some(d0),
        clear: None,
        event,
        rest: None,
    }
}

/// A bound on the relative displacement over the step of two features whose particles move by
/// `a` and by `b` (m): the largest |a_i − b_j|, as a distance changes at most by it. (One square
/// root, of the largest square: the same number as the largest of the norms.)
fn relative_motion<const N: usize, const M: usize>(a: [Vector3<f64>; N], b: [Vector3<f64>; M]) -> f64 {
    let mut largest: f64 = 0.0;
    for da in &a {
        for db in &b {
            largest = largest.max((da - db).norm_squared());
        }
    }
    largest.sqrt()
}

/// The least separation along the unit vector `n` of two features over the step, m: the
/// smallest n·(q − p) over the corners p of the first (`from`, each as [start, end] positions)
/// and q of the second (`to`), at the start and at the end of the step. The features, moving
/// linearly, stay at least that far apart throughout: for every pair of their points n·(q − p)
/// is affine in each of the corners' weights and in time, so it is least at corners, at t = 0
/// or 1 (the separating plane of the two convex features, held over the step). With n along
/// the features' closest points at the start it is their distance there, or the gap between
/// their extents along n at the end if that is smaller (an approach along n, or a tilt that
/// raises a corner toward the other feature): for features resting on each other and sliding
/// far tighter than the relative motion's bound. A correction of |δ| at one corner's end
/// lowers it by at most |δ|.
fn separation<const N: usize, const M: usize>(
    n: Vector3<f64>,
    from: &[[Vector3<f64>; 2]; N],
    to: &[[Vector3<f64>; 2]; M],
) -> f64 {
    let mut least = f64::INFINITY;
    for t in 0..2 {
        let highest = from.iter().map(|p| n.dot(&p[t])).fold(f64::NEG_INFINITY, f64::max);
        let lowest = to.iter().map(|q| n.dot(&q[t])).fold(f64::INFINITY, f64::min);
        least = least.min(lowest - highest);
    }
    least
}

/// The event of a vertex–panel or edge–edge pair that may come within `near` (= h, m) in the
/// step: `start` is the unit normal and the distance at its start, `end` the closest points and
/// distance at its end, `motion` the bound on the features' relative displacement (m), and
/// `deep` makes the event at given closest points and normal if its half-space is violated at
/// the end of the step. In order: the first moment they come closer than h, against the
/// half-space along their separation at the start; where that holds at the end of the step but
/// the features passed through each other later in it (sliding past each other), the crossing;
/// and where they end closer than h elsewhere, that contact. None of these can happen to a pair
/// one of whose features stays h beyond the other's plane or line
/// (`narrow_phase::Cubic::stays_beyond`), which is tested first; one that stays h/2 beyond can
/// neither cross nor hold a moment below h/2 for the advance, whose guarantee that is, so only
/// its end is checked (8 loops, 3 s into the paper's regime: a third of the pairs that reach
/// here, and 90% of the advances, spent by pairs resting h apart and sliding by many h).
fn pair_event<S: Swept>(
    sweep: &S,
    (normal, d0): (Vector3<f64>, f64),
    (at_end, d1): (S::At, f64),
    motion: f64,
    near: f64,
    deep: impl Fn(S::At, Vector3<f64>) -> Option<Event>,
) -> Option<Event> {
    let cubic = sweep.cubic();
    if cubic.stays_beyond(near) {
        return None;
    }
    let ends_close = || if d1 < near { deep(at_end, normal) } else { None };
    // Beyond h/2 throughout: no crossing, and no moment below h/2 for the advance to find (a
    // pair resting h apart and sliding by many h would use up its advances for nothing).
    if cubic.stays_beyond(0.5 * near) {
        return ends_close();
    }
    first_close(|t| sweep.closest(t).1, d0, motion, near)
        .and_then(|t| deep(sweep.closest(t).0, normal))
        .or_else(|| {
            if coplanar(&cubic, near) {
                return None;
            }
            crossing(&cubic, |t| sweep.closest(t).1, near).and_then(|(t, n)| deep(sweep.closest(t).0, n))
        })
        .or_else(ends_close)
}

/// Whether two features stay within `near` (m) of coplanar over the whole step: their
/// coplanarity function f (whose sign says which side) over the length of its normal stays
/// below it at t = 0, ⅓, ⅔ and 1. Their roots then say nothing (rounding decides them), and
/// the features can only meet by moving within their common plane.
fn coplanar(cubic: &narrow_phase::Cubic, near: f64) -> bool {
    [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().all(|&t| {
        let n = cubic.normal(t).norm();
        n.is_nan() || n <= 0.0 || cubic.f(t).abs() < near * n
    })
}

/// For two features that do not stay coplanar: the first moment of the step at which they are
/// coplanar (a root of f) and closer than `near` (m) — where they pass through each other —,
/// and the unit normal there, turned to the side the features were on just before.
fn crossing(cubic: &narrow_phase::Cubic, distance: impl Fn(f64) -> f64, near: f64) -> Option<(f64, Vector3<f64>)> {
    let (times, count) = narrow_phase::cubic_roots(|t| cubic.f(t));
    let mut before = 0.0;
    for &t in &times[..count] {
        if distance(t) < near {
            let n = cubic.normal(t);
            let nn = n.norm();
            let side = cubic.f(0.5 * (before + t));
            if nn > 0.0 && side != 0.0 {
                return Some((t, n * (side.signum() / nn)));
            }
        }
        before = t;
    }
    None
}

/// Most conservative-advancement iterations per pair; a pair that needs more is taken as an
/// event where the advance stopped (erring on the side of contact).
const MAX_ADVANCE: usize = 64;

/// The first time in the step at which two features come closer than `near` (m), by
/// conservative advancement: their distance `distance(t)` (m, `d0` at t = 0) changes at most
/// by `motion` (m, a bound on their relative displacement over the step) per unit time, so
/// from a time where it is d the step can advance by (d − near/2)/motion and the features stay
/// at least near/2 apart meanwhile. It never misses a moment below near/2 (a dip into
/// [near/2, near) between two advances may go unseen), for any motion, coplanar or not, which is
/// what the coplanar layers of the folded state need; none if they stay at least `near` apart.
fn first_close(distance: impl Fn(f64) -> f64, d0: f64, motion: f64, near: f64) -> Option<f64> {
    let (mut t, mut d) = (0.0, d0);
    for _ in 0..MAX_ADVANCE {
        if d < near {
            return Some(t);
        }
        if t >= 1.0 || d - motion * (1.0 - t) >= near {
            return None;
        }
        t = (t + (d - 0.5 * near) / motion).min(1.0);
        d = distance(t);
    }
    Some(t)
}

/// The unit vector along `r`, the separation of two features at the start of a step (length
/// `d`, m); none for features that start in touch (the invariant h apart was broken).
fn start_direction(r: Vector3<f64>, d: f64) -> Option<Vector3<f64>> {
    (d > 0.0).then(|| r / d).filter(|n| n.iter().all(|c| c.is_finite()))
}

/// For a vertex–panel event: how far the vertex is inside the half-space h beyond the panel
/// point along the start normal, m (≤ 0: none).
fn pair_depth(
    model: &Model,
    cm: &ContactModel,
    x: &[Vector3<f64>],
    candidates: &[broad_phase::Candidate],
    e: &Event,
) -> f64 {
    let Event::Pair(k, w, n) = *e else { return 0.0 };
    let cand = &candidates[k as usize];
    let [a, b, c] = model.panel_nodes[cand.panel as usize].map(|p| x[p as usize]);
    cm.thickness - n.dot(&(x[cand.vertex as usize] - (a * w[0] + b * w[1] + c * w[2])))
}

/// For an edge–edge event: the same along the start normal between the two edge points, m.
fn edge_depth(
    model: &Model,
    cm: &ContactModel,
    x: &[Vector3<f64>],
    candidates: &[broad_phase::EdgeCandidate],
    e: &Event,
) -> f64 {
    let Event::Edge(k, s, u, n) = *e else { return 0.0 };
    let [p, q] = candidates[k as usize].edges.map(|e| model.bar_nodes[e as usize]);
    let [p0, p1, q0, q1] = [p[0], p[1], q[0], q[1]].map(|v| x[v as usize]);
    cm.thickness - n.dot(&((q0 + (q1 - q0) * u) - (p0 + (p1 - p0) * s)))
}

/// How far an event is from holding, m: the penetration of a hinge; for a pair, how much
/// closer than h its features are along the event's normal.
fn depth(model: &Model, cm: &ContactModel, x: &[Vector3<f64>], theta0: &[f64], list: &CandidateList, e: &Event) -> f64 {
    match *e {
        Event::Hinge(c) => {
            let gap = hinge_gap(model, c as usize, x).0;
            if theta0[c as usize] < FRAC_PI_2 {
                (-gap).max(0.0)
            } else {
                gap.max(0.0)
            }
        }
        Event::Pair(..) => pair_depth(model, cm, x, &list.candidates, e).max(0.0),
        Event::Edge(..) => edge_depth(model, cm, x, &list.edge_candidates, e).max(0.0),
    }
}

/// Applies the correction of event k (eqs. 6–9).
fn apply(model: &Model, cm: &ContactModel, x1: &[Vector3<f64>], theta0: &[f64], cw: &mut ContactWorkspace, k: usize) {
    add_row(model, cm, x1, theta0, cw, cw.events[k], false);
}

/// Adds the row of event `e` at the positions `x1`: the correction that removes its depth, or
/// with `kept` the inequality that keeps it from closing past h + 2·tolerance along its
/// normal (an event an earlier pass of the round solved, [`solve::Rows::add_kept`]).
fn add_row(
    model: &Model,
    cm: &ContactModel,
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    e: Event,
    kept: bool,
) {
    match e {
        Event::Pair(cand, w, n) => {
            let cand = cw.list.candidates[cand as usize];
            let tri = model.panel_nodes[cand.panel as usize];
            let delta = pair_depth(model, cm, x1, &cw.list.candidates, &e) + 2.0 * cm.tolerance;
            let panel = [(tri[0], w[0]), (tri[1], w[1]), (tri[2], w[2])];
            if kept {
                response::push_kept(cw, &[(cand.vertex, 1.0)], &panel, -n, delta);
            } else {
                response::push(cw, &[(cand.vertex, 1.0)], &panel, -n * delta);
            }
        }
        Event::Hinge(c) => {
            let (gradient, delta) = hinge_row(model, cm, x1, theta0, c as usize);
            response::push_gradient(cw, gradient, delta, kept);
        }
        Event::Edge(k, s, u, n) => {
            let cand = cw.list.edge_candidates[k as usize];
            let [p, q] = cand.edges.map(|e| model.bar_nodes[e as usize]);
            let delta = edge_depth(model, cm, x1, &cw.list.edge_candidates, &e) + 2.0 * cm.tolerance;
            // A = the point of edge q, B = the point of edge p.
            let (a, b) = ([(q[0], 1.0 - u), (q[1], u)], [(p[0], 1.0 - s), (p[1], s)]);
            if kept {
                response::push_kept(cw, &a, &b, -n, delta);
            } else {
                response::push(cw, &a, &b, -n * delta);
            }
        }
    }
}

/// What identifies an event across the passes of a round: its kind and its crease or
/// candidate id.
fn event_key(e: &Event) -> (u8, u32) {
    match *e {
        Event::Hinge(c) => (0, c),
        Event::Pair(k, ..) => (1, k),
        Event::Edge(k, ..) => (2, k),
    }
}

/// The row of a closing hinge: the crease's dihedral θ (tracked from `theta0`), times the mean
/// distance L of the wing tips from the axis so the row is a length, must move back past 0 (or
/// 2π) by the angle that puts the nearer tip 2·tolerance on its side of the other panel. Its
/// gradient is app. B's ∂θ/∂x on all four particles: one row for the one constraint, where a
/// row per wing tip gives two nearly dependent rows that each remove only part of it.
/// Returns (particle, ∂g/∂x) and δ (m).
fn hinge_row(
    model: &Model,
    cm: &ContactModel,
    x: &[Vector3<f64>],
    theta0: &[f64],
    c: usize,
) -> ([(u32, Vector3<f64>); 4], f64) {
    let nodes = model.crease_nodes[c];
    let [xi, xj, xk, xl] = nodes.map(|p| x[p as usize]);
    let (raw, grad) = crate::forces::dihedral::dihedral_and_gradient(&xi, &xj, &xk, &xl);
    let theta = crate::forces::dihedral::unwrap_near(raw, theta0[c]);
    let axis = (xk - xj).normalize();
    let lever = |p: Vector3<f64>| (p - xj).cross(&axis).norm();
    let (li, ll) = (lever(xi), lever(xl));
    let length = 0.5 * (li + ll);
    let margin = 2.0 * cm.tolerance / li.min(ll);
    // g = ±L·θ, increasing away from the closed side.
    let (sign, excess) = if theta0[c] < FRAC_PI_2 {
        (1.0, margin - theta)
    } else {
        (-1.0, theta - (TAU - margin))
    };
    let mut out = [(0u32, Vector3::zeros()); 4];
    for (o, (&p, g)) in out.iter_mut().zip(nodes.iter().zip(grad)) {
        *o = (p, g * (sign * length));
    }
    (out, length * excess)
}

#[cfg(test)]
mod tests {
    use super::narrow_phase::{EdgeSweep, Sweep, Swept};
    use super::{gap_lipschitz, gap_of, pair_event, separation, Event};
    use nalgebra::Vector3;
    use std::cell::Cell;

    /// The hinge triggers' bound: over random creases (two panels of random shape on a hinge
    /// of random length, at dihedrals from nearly closed to past a quarter turn) moved by
    /// random displacements summing to D ≤ e/10, the gap never changes by more than L·D, and
    /// the worst case found uses a fair share of it (13%: the bound is not loose by orders of
    /// magnitude).
    #[test]
    fn the_hinge_gap_changes_by_at_most_its_lipschitz_bound_times_the_summed_travel() {
        let mut rng = Lcg(7);
        let mut worst: f64 = 0.0;
        let mut unit = || 0.5 * (rng.next() + 1.0);
        let mut samples = Vec::new();
        for _ in 0..20_000 {
            samples.push(std::array::from_fn::<f64, 20, _>(|_| unit()));
        }
        for u in samples {
            // Hinge j–k along x; i on one side in the xy plane, l turned by θ about the hinge.
            let hinge = 0.5 + 0.5 * u[0];
            let (xj, xk) = (Vector3::zeros(), Vector3::new(hinge, 0.0, 0.0));
            let (hi, hl) = (0.2 + 0.4 * u[1], 0.2 + 0.4 * u[2]);
            let xi = Vector3::new(hinge * u[3], hi, 0.0);
            let theta: f64 = 0.01 + 1.6 * u[4];
            let xl = Vector3::new(hinge * u[5], hl * theta.cos(), hl * theta.sin());
            let x = [xi, xj, xk, xl];
            let (lipschitz, side) = gap_lipschitz(x);
            let d = side / 10.0 * u[6];
            // Random directions, random shares of D.
            let total: f64 = u[7..11].iter().sum();
            let moved: [Vector3<f64>; 4] = std::array::from_fn(|p| {
                let dir = Vector3::new(u[11 + 2 * p] - 0.5, u[12 + 2 * p] - 0.5, u[19] - 0.5 + 0.1 * p as f64);
                x[p] + dir.normalize() * (d * u[7 + p] / total)
            });
            let change = (gap_of(moved).0 - gap_of(x).0).abs();
            assert!(change <= lipschitz * d, "{change} > {lipschitz} · {d} at {x:?}");
            worst = worst.max(change / (lipschitz * d));
        }
        assert!(worst > 0.05, "the bound uses at most {worst} of itself");
    }

    /// A deterministic stream of numbers in [−1, 1) (a 64-bit LCG).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn point(&mut self, scale: f64) -> Vector3<f64> {
            Vector3::new(self.next(), self.next(), self.next()) * scale
        }
        /// A [start, end] pair moving by up to `motion` per axis.
        fn path(&mut self, motion: f64) -> [Vector3<f64>; 2] {
            let x0 = self.point(1.0);
            [x0, x0 + self.point(motion)]
        }
    }

    /// The least distance of a sweep over 2001 sampled times.
    fn sampled_least(distance: impl Fn(f64) -> f64) -> f64 {
        (0..=2000)
            .map(|i| distance(i as f64 / 2000.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// A sweep that counts its distance evaluations.
    struct Counted<'a>(&'a Sweep, Cell<usize>);

    impl Swept for Counted<'_> {
        type At = [f64; 3];
        fn closest(&self, t: f64) -> ([f64; 3], f64) {
            self.1.set(self.1.get() + 1);
            self.0.closest(t)
        }
        fn frame(&self) -> [[Vector3<f64>; 2]; 3] {
            self.0.frame()
        }
    }

    /// A vertex sliding by 300·h past a panel's edge, 1.01·h from it and 0.71·h above the
    /// panel's plane, never comes within h: no event, and no distance evaluated for it. (The
    /// advance alone would have stepped by about 0.0017 of the step 64 times and taken it as an
    /// event where it stopped.) Lowered to end 0.9·h from the edge it is an event.
    #[test]
    fn a_vertex_sliding_past_an_edge_beyond_half_the_thickness_is_checked_at_its_end_only() {
        let (side, h) = (0.01, 1e-5);
        let tri = [[0.0, 0.0], [side, 0.0], [0.0, side]].map(|[x, y]| [Vector3::new(x, y, 0.0); 2]);
        let beside = |r: f64| {
            Vector3::new(
                0.2 * side,
                -r * h * std::f64::consts::FRAC_1_SQRT_2,
                r * h * std::f64::consts::FRAC_1_SQRT_2,
            )
        };
        for (r_end, event) in [(1.01, false), (0.9, true)] {
            let (p0, slide) = (beside(1.01), Vector3::new(300.0 * h, 0.0, 0.0));
            let sweep = Sweep {
                p: [p0, beside(r_end) + slide],
                tri,
            };
            let (w0, d0) = sweep.closest_at(0.0);
            let normal = (p0 - tri[0][0] * w0[0] - tri[1][0] * w0[1] - tri[2][0] * w0[2]) / d0;
            let end = sweep.closest_at(1.0);
            let counted = Counted(&sweep, Cell::new(0));
            let deep = |w: [f64; 3], n: Vector3<f64>| Some(Event::Pair(0, w, n));
            let motion = (sweep.p[1] - sweep.p[0]).norm();
            let found = pair_event(&counted, (normal, d0), end, motion, h, deep);
            assert_eq!(found.is_some(), event, "ending {r_end}·h from the edge");
            assert_eq!(counted.1.get(), 0, "distance evaluations");
        }
    }

    #[test]
    fn the_separating_plane_bounds_the_distance_over_the_step_and_is_the_distance_at_rest() {
        let mut rng = Lcg(7);
        for motion in [0.0, 0.05, 0.5] {
            for _ in 0..300 {
                let vf = Sweep {
                    p: rng.path(motion),
                    tri: [rng.path(motion), rng.path(motion), rng.path(motion)],
                };
                let [a, b, c] = vf.tri.map(|x| x[0]);
                let (w, d0) = vf.closest_at(0.0);
                let n = (vf.p[0] - (a * w[0] + b * w[1] + c * w[2])) / d0;
                let (sep, least) = (separation(n, &vf.tri, &[vf.p]), sampled_least(|t| vf.closest(t).1));
                assert!(
                    sep <= least + 1e-12,
                    "vertex–panel: {sep} above the least distance {least}"
                );
                if motion == 0.0 {
                    assert!((sep - d0).abs() < 1e-12, "vertex–panel at rest: {sep} vs {d0}");
                }
                let ee = EdgeSweep {
                    p: [rng.path(motion), rng.path(motion)],
                    q: [rng.path(motion), rng.path(motion)],
                };
                let (s0, u0, d0) = ee.closest_at(0.0);
                let at = |e: &[[Vector3<f64>; 2]; 2], s: f64| e[0][0] + (e[1][0] - e[0][0]) * s;
                let n = (at(&ee.q, u0) - at(&ee.p, s0)) / d0;
                let (sep, least) = (separation(n, &ee.p, &ee.q), sampled_least(|t| ee.closest(t).1));
                assert!(
                    sep <= least + 1e-12,
                    "edge–edge: {sep} above the least distance {least}"
                );
                if motion == 0.0 {
                    assert!((sep - d0).abs() < 1e-12, "edge–edge at rest: {sep} vs {d0}");
                }
            }
        }
    }
}
