//! Contact between panels (paper §3.3): panels never pass through each other.
//!
//! Two detection layers run on the predicted positions of every step:
//! * **hinge** (panels that share a crease): the sign indicator η of the dihedral (app. B)
//!   flips when a wing tip passes through the neighbouring panel, i.e. θ crosses 0 or 2π. Every
//!   crease within a quarter turn of closing is checked every step, O(creases).
//! * **vertex–panel** (pairs that share no crease): a parry BVH over panel boxes builds a
//!   Verlet-style candidate list (pairs closer than `margin`), rebuilt only when some particle
//!   has moved `margin/2` since; each step checks only the candidates closer than twice the
//!   largest displacement since the rebuild, with the exact swept narrow phase of
//!   [`narrow_phase`].
//!
//! The response ([`response`]) is eqs. (6)–(9): a virtual particle l″ on the panel where the
//! vertex's path crosses it, and the force pair that removes the penetration in this step.
//! All events of a pass are corrected together ([`solve`]: conjugate gradients on the coupled
//! rows with an active set, order-independent), and detection and correction repeat until no
//! penetration is left. So a vertex touching several panels, a panel touched by several
//! vertices, and a vertex wedged between closing panels are handled by the same solve.
//! Vertices that start in the plane of a panel (the top triangles of the folded state) are kept
//! from entering it within the plane until they leave the plane beside it.

pub mod broad_phase;
pub mod narrow_phase;
pub mod response;
pub mod solve;

use crate::model::Model;
use broad_phase::CandidateList;
use nalgebra::Vector3;
use narrow_phase::{barycentric, closest_point, inside, segment_params, EdgeSweep, Sweep};
use std::f64::consts::{FRAC_PI_2, TAU};

/// A crossing within this barycentric distance of a panel's corner is a vertex–vertex touch,
/// not a vertex–panel penetration: the folded Resch state has many coincident vertices, and
/// whether one of them "crosses" the corner of the other's panel is otherwise decided by
/// rounding (which breaks the pattern's symmetry).
pub const CORNER_SLACK: f64 = 1e-9;

/// Re-linearisations of a pass's events before the next detection pass.
const REFINE: usize = 4;

/// What the scene asked for.
///
/// The default is `Off` while contact is incomplete: coplanar panels that start with
/// coincident edges (around the tucks just outside a Resch pattern) can still slide through
/// each other, and the iterative correction converges slowly in the ballistic regime
/// (README, "Contact").
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactMode {
    /// Run each layer only when the scene can need it (rules in `model/build.rs`).
    Auto,
    /// Run both layers (unless a per-layer switch turns one off).
    On,
    /// No contact: panels may pass through each other.
    #[default]
    Off,
}

/// Contact settings and topology, fixed when the model is built.
#[derive(Clone, Debug)]
pub struct ContactModel {
    /// The mode the scene asked for.
    pub mode: ContactMode,
    /// Layer (a): panels sharing a crease.
    pub hinge: bool,
    /// Layer (b): vertex–panel pairs sharing no crease.
    pub vertex_panel: bool,
    /// Candidate-list margin, m.
    pub margin: f64,
    /// Penetration tolerated after a step, m (1e-12 of the longest bar).
    pub tolerance: f64,
    /// Most detection–correction passes per step.
    pub max_passes: usize,
    /// Vertex–vertex layer (runs with layer b): particle pairs sharing no panel that start
    /// closer than 1% of the shortest bar (near-coincident), sorted.
    pub vertex_pairs: Vec<[u32; 2]>,
    /// (vertex pairs) least distance each pair keeps: half its initial distance, m.
    pub vertex_gap: Vec<f64>,
    /// (creases) panel holding (i, j, k) and panel holding (l, k, j).
    pub crease_panels: Vec<[u32; 2]>,
    /// (particles + 1) CSR offsets into `excluded`.
    pub excluded_start: Vec<u32>,
    /// Panels never paired with each particle in layer (b): its own panels and the panels it
    /// faces across a crease (those are layer (a)'s), sorted per particle.
    pub excluded: Vec<u32>,
}

/// Per-step contact figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepContact {
    /// Penetrations found in the first pass.
    pub events: u32,
    /// Deepest penetration left after the correction, m (0 unless the passes ran out).
    pub residual: f64,
    /// Detection passes run.
    pub passes: u32,
}

/// Scratch and history of the contact solver, owned by the stepper.
#[derive(Clone, Debug, Default)]
pub struct ContactWorkspace {
    /// Layer (b) candidates.
    pub list: CandidateList,
    /// (particles) correction applied to each particle's predicted position this step, m.
    pub correction: Vec<Vector3<f64>>,
    /// Particles corrected this step, in first-touch order.
    pub touched: Vec<u32>,
    /// (particles) whether a particle is in `touched`.
    pub is_touched: Vec<bool>,
    /// The corrections of this pass, solved together ([`solve`]).
    pub rows: solve::Rows,
    /// (particles) 1/m, 1/kg.
    inv_mass: Vec<f64>,
    /// (particles) moved by the last pass's corrections: later passes re-check only pairs
    /// that involve one.
    dirty: Vec<bool>,
    /// Particles flagged in `dirty`.
    dirty_list: Vec<u32>,
    /// Whether this pass checks every pair (the first pass of a step).
    all: bool,
    /// Particles moved by the corrections of the current pass.
    moved_now: Vec<u32>,
    /// Candidate ids to re-check in a later pass, sorted.
    ids: Vec<u32>,
    /// Generation stamps per candidate id, to collect each once.
    stamp: (u32, Vec<u32>),
    events: Vec<Event>,
}

#[derive(Clone, Copy, Debug)]
enum Event {
    /// Crease c closed through 0 (or 2π).
    Hinge(u32),
    /// Candidate k's vertex crossed its panel at weights w.
    Pair(u32, [f64; 3]),
    /// Edge candidate k's edges crossed at parameters (s, u).
    Edge(u32, f64, f64),
    /// Candidate k's vertex, not yet clear of its panel's plane, entered the panel in the
    /// plane through the edge opposite corner m.
    InPlane(u32, u8),
    /// Vertex pair k came closer than its least distance.
    Vertex(u32),
}

impl ContactWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> ContactWorkspace {
        ContactWorkspace {
            correction: vec![Vector3::zeros(); model.particles()],
            is_touched: vec![false; model.particles()],
            inv_mass: model.particle_mass.iter().map(|m| 1.0 / m).collect(),
            dirty: vec![false; model.particles()],
            ..Default::default()
        }
    }

    /// Solves the pass's rows together and moves the particles (an order-independent
    /// result: a symmetric unfolding stays symmetric).
    fn commit(&mut self, x1: &mut [Vector3<f64>], track_reach: bool) {
        let ContactWorkspace {
            rows,
            inv_mass,
            list,
            correction,
            moved_now,
            is_touched,
            touched,
            ..
        } = self;
        rows.solve(inv_mass, |p, dx| {
            x1[p as usize] += dx;
            correction[p as usize] += dx;
            if track_reach {
                list.moved(p as usize, &x1[p as usize]);
            }
            moved_now.push(p);
            if !is_touched[p as usize] {
                is_touched[p as usize] = true;
                touched.push(p);
            }
        });
    }
}

/// Removes every penetration from the predicted positions `x1` (step n+1) of a step that
/// starts at `x0` (step n), where `theta0` are the crease angles at `x0`.
pub fn resolve(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &mut [Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
) -> StepContact {
    for &p in &cw.touched {
        cw.correction[p as usize] = Vector3::zeros();
        cw.is_touched[p as usize] = false;
    }
    cw.touched.clear();
    let scan = if cm.vertex_panel {
        cw.list.maintain(model, cm, x0, x1)
    } else {
        0.0
    };
    let mut out = StepContact::default();
    for pass in 0..=cm.max_passes {
        out.passes += 1;
        cw.start_pass(pass == 0);
        let mut events = std::mem::take(&mut cw.events);
        events.clear();
        if cm.hinge {
            detect_hinges(model, cm, x1, theta0, cw, &mut events);
        }
        if cm.vertex_panel {
            detect_pairs(model, cm, x0, x1, scan, cw, &mut events);
            detect_edges(model, cm, x0, x1, scan, cw, &mut events);
            detect_vertices(cm, x1, cw, &mut events);
        }
        cw.events = events;
        if cw.events.is_empty() {
            break;
        }
        if pass == cm.max_passes {
            // Passes exhausted: report what is left.
            out.residual = cw
                .events
                .iter()
                .map(|e| depth(model, cm, x1, theta0, &cw.list, e))
                .fold(0.0, f64::max);
            break;
        }
        if pass == 0 {
            out.events = cw.events.len() as u32;
        }
        for k in 0..cw.events.len() {
            apply(model, cm, x0, x1, theta0, cw, k);
        }
        cw.commit(x1, cm.vertex_panel);
        // The same events, linearised again where they still penetrate (the solve is linear,
        // the geometry is not; the regularisation leaves a few per cent): cheaper than
        // detecting afresh.
        for _ in 0..REFINE {
            let mut again = false;
            for k in 0..cw.events.len() {
                if depth(model, cm, x1, theta0, &cw.list, &cw.events[k]) > cm.tolerance {
                    apply(model, cm, x0, x1, theta0, cw, k);
                    again = true;
                }
            }
            if !again {
                break;
            }
            cw.commit(x1, cm.vertex_panel);
        }
    }
    cw.clear_dirty();
    out
}

impl ContactWorkspace {
    /// Whether a pair with these particles must be checked in this pass.
    fn check(&self, particles: &[usize]) -> bool {
        self.all || particles.iter().any(|&p| self.dirty[p])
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

/// Candidate ids a pass checks: the first `n` (those within reach) in the first pass of a
/// step, else the collected `ids` (all of which involve a particle the last pass moved).
fn to_check(all: bool, n: usize, ids: &[u32]) -> impl Iterator<Item = usize> + '_ {
    let later = if all { &ids[..0] } else { ids };
    (0..if all { n } else { 0 }).chain(later.iter().map(|&k| k as usize))
}

/// The candidates of the dirty particles, each once, in the order of the dirty list (first
/// touch, which is deterministic); a later pass re-checks only them.
fn collect(dirty: &[u32], start: &[u32], of: &[u32], stamp: &mut (u32, Vec<u32>), ids: &mut Vec<u32>) {
    ids.clear();
    stamp.0 = stamp.0.wrapping_add(1);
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
    let [i, j, k, l] = model.crease_nodes[c].map(|p| p as usize);
    let (r_ij, r_kj, r_kl) = (x[i] - x[j], x[k] - x[j], x[k] - x[l]);
    let m = r_ij.cross(&r_kj);
    let n = r_kj.cross(&r_kl);
    (m.dot(&r_kl) / m.norm(), m.dot(&n) > 0.0)
}

fn detect_hinges(
    model: &Model,
    cm: &ContactModel,
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &ContactWorkspace,
    events: &mut Vec<Event>,
) {
    for (c, &t) in theta0.iter().enumerate() {
        let near_zero = t < FRAC_PI_2;
        if !near_zero && t <= TAU - FRAC_PI_2 {
            continue;
        }
        if !cw.check(&model.crease_nodes[c].map(|p| p as usize)) {
            continue;
        }
        let (gap, facing) = hinge_gap(model, c, x1);
        let crossed = if near_zero {
            gap < -cm.tolerance
        } else {
            gap > cm.tolerance
        };
        if crossed && facing {
            events.push(Event::Hinge(c as u32));
        }
    }
}

fn detect_pairs(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &[Vector3<f64>],
    scan: f64,
    cw: &mut ContactWorkspace,
    events: &mut Vec<Event>,
) {
    let ContactWorkspace {
        list,
        all,
        dirty_list,
        ids,
        stamp,
        ..
    } = cw;
    let CandidateList {
        candidates,
        reach,
        vf_start,
        vf_of,
        ..
    } = list;
    let n = if *all {
        candidates.partition_point(|c| c.distance <= scan)
    } else {
        0
    };
    if !*all {
        collect(dirty_list, vf_start, vf_of, stamp, ids);
    }
    for k in to_check(*all, n, ids) {
        let cand = &mut candidates[k];
        if cand.distance > scan {
            continue;
        }
        let v = cand.vertex as usize;
        let tri = model.panel_nodes[cand.panel as usize];
        let [a, b, c] = tri.map(|p| p as usize);
        if cand.distance > reach[v] + reach[a].max(reach[b]).max(reach[c]) + cm.tolerance {
            continue;
        }
        let d = plane_distance(x1, v, tri).1;
        if cand.side == 0.0 {
            // Coplanar since the list was built (the top triangles of the folded state): no
            // side yet. Entering the panel within the plane is a penetration (pushed back out
            // in the plane); a clear move out of the plane beside the panel gives the side.
            let w = barycentric(&x1[v], &x1[a], &x1[b], &x1[c]);
            let m = (0..3).min_by(|&i, &j| w[i].total_cmp(&w[j])).unwrap_or(0);
            if w[m] > CORNER_SLACK {
                events.push(Event::InPlane(k as u32, m as u8));
            } else if d.abs() > cm.tolerance {
                cand.side = d.signum();
            }
            continue;
        }
        if d * cand.side >= -cm.tolerance {
            continue;
        }
        // The vertex–triangle distance changes by at most the motions of the vertex and of
        // the farthest-moving corner: if it is larger than that at the end of the step, the
        // vertex crossed the plane beside the panel, not through it.
        let motion = (x1[v] - x0[v]).norm() + [a, b, c].iter().map(|&q| (x1[q] - x0[q]).norm()).fold(0.0, f64::max);
        let (_, closest) = closest_point(&x1[v], &x1[a], &x1[b], &x1[c]);
        if (x1[v] - closest).norm() > motion + cm.tolerance {
            cand.side = -cand.side;
            continue;
        }
        let sweep = Sweep {
            p: [x0[v], x1[v]],
            tri: [[x0[a], x1[a]], [x0[b], x1[b]], [x0[c], x1[c]]],
        };
        let t = sweep.crossing_time();
        let w = sweep.weights_at(t);
        let at_corner = w.iter().filter(|&&x| x < CORNER_SLACK).count() >= 2;
        if inside(&w, 1e-12) && !at_corner {
            events.push(Event::Pair(k as u32, w));
        } else {
            // Passed beside the panel: it is now legitimately on the other side.
            cand.side = -cand.side;
        }
    }
}

fn detect_vertices(cm: &ContactModel, x1: &[Vector3<f64>], cw: &ContactWorkspace, events: &mut Vec<Event>) {
    for (k, (&[a, b], &gap)) in cm.vertex_pairs.iter().zip(&cm.vertex_gap).enumerate() {
        let (a, b) = (a as usize, b as usize);
        if cw.check(&[a, b]) && (x1[b] - x1[a]).norm() < gap - cm.tolerance {
            events.push(Event::Vertex(k as u32));
        }
    }
}

/// Unit normal of two edges' directions and the signed distance between their lines along
/// it, n·(q0 − p0); (0, 0) for parallel edges.
fn edge_separation(x: &[Vector3<f64>], p: [u32; 2], q: [u32; 2]) -> (Vector3<f64>, f64) {
    let [p0, p1] = p.map(|v| x[v as usize]);
    let [q0, q1] = q.map(|v| x[v as usize]);
    let n = (p1 - p0).cross(&(q1 - q0));
    let nn = n.norm();
    if nn <= 1e-12 * (p1 - p0).norm() * (q1 - q0).norm() {
        return (Vector3::zeros(), 0.0);
    }
    let n = n / nn;
    (n, n.dot(&(q0 - p0)))
}

fn detect_edges(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &[Vector3<f64>],
    scan: f64,
    cw: &mut ContactWorkspace,
    events: &mut Vec<Event>,
) {
    let ContactWorkspace {
        list,
        all,
        dirty_list,
        ids,
        stamp,
        ..
    } = cw;
    let CandidateList {
        edge_candidates,
        reach,
        ee_start,
        ee_of,
        ..
    } = list;
    let n = if *all {
        edge_candidates.partition_point(|c| c.distance <= scan)
    } else {
        0
    };
    if !*all {
        collect(dirty_list, ee_start, ee_of, stamp, ids);
    }
    for k in to_check(*all, n, ids) {
        let cand = &mut edge_candidates[k];
        if cand.distance > scan {
            continue;
        }
        let [p, q] = cand.edges.map(|e| model.bar_nodes[e as usize]);
        let [p0, p1, q0, q1] = [p[0], p[1], q[0], q[1]].map(|v| v as usize);
        if cand.distance > reach[p0].max(reach[p1]) + reach[q0].max(reach[q1]) + cm.tolerance {
            continue;
        }
        let (n, d) = edge_separation(x1, p, q);
        // Edges coplanar when the list was built (crossing lines, e.g. at coincident
        // vertices) have no side yet; the next build, made from a clear configuration, gives
        // them one. Deciding it from their first move would leave it to rounding (and, for the
        // coplanar top triangles of the folded state, lets an edge that slid over another in
        // the plane keep that side); the in-plane vertex–panel events keep them apart meanwhile.
        if n == Vector3::zeros() || cand.side == 0.0 {
            continue;
        }
        if d * cand.side >= -cm.tolerance {
            continue;
        }
        // Same bound for two segments: their distance changes by at most the largest motion
        // of an end of each.
        let motion = |e: [u32; 2]| {
            e.iter()
                .map(|&v| (x1[v as usize] - x0[v as usize]).norm())
                .fold(0.0, f64::max)
        };
        let (s1, u1) = segment_params(&x1[p0], &x1[p1], &x1[q0], &x1[q1]);
        let gap1 = ((x1[p0] + (x1[p1] - x1[p0]) * s1) - (x1[q0] + (x1[q1] - x1[q0]) * u1)).norm();
        if gap1 > motion(p) + motion(q) + cm.tolerance {
            cand.side = -cand.side;
            continue;
        }
        let at = |e: [u32; 2]| e.map(|v| [x0[v as usize], x1[v as usize]]);
        let sweep = EdgeSweep { p: at(p), q: at(q) };
        let (s, u) = sweep.params_at(sweep.crossing_time());
        let at_end = |t: f64| !(CORNER_SLACK..=1.0 - CORNER_SLACK).contains(&t);
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u) && !(at_end(s) || at_end(u)) {
            events.push(Event::Edge(k as u32, s, u));
        } else {
            // The edges passed each other's lines beside the segments.
            cand.side = -cand.side;
        }
    }
}

/// Penetration depth of an event at positions x, m.
fn depth(model: &Model, cm: &ContactModel, x: &[Vector3<f64>], theta0: &[f64], list: &CandidateList, e: &Event) -> f64 {
    match *e {
        Event::Vertex(k) => {
            let [a, b] = cm.vertex_pairs[k as usize].map(|p| p as usize);
            (cm.vertex_gap[k as usize] - (x[b] - x[a]).norm()).max(0.0)
        }
        Event::Hinge(c) => {
            let gap = hinge_gap(model, c as usize, x).0;
            if theta0[c as usize] < FRAC_PI_2 {
                (-gap).max(0.0)
            } else {
                gap.max(0.0)
            }
        }
        Event::Edge(k, _, _) => {
            let cand = &list.edge_candidates[k as usize];
            let [p, q] = cand.edges.map(|e| model.bar_nodes[e as usize]);
            (edge_separation(x, p, q).1 * cand.side).min(0.0).abs()
        }
        Event::Pair(k, _) => {
            let cand = &list.candidates[k as usize];
            let d = plane_distance(x, cand.vertex as usize, model.panel_nodes[cand.panel as usize]).1;
            (d * cand.side).min(0.0).abs()
        }
        Event::InPlane(k, m) => {
            let cand = &list.candidates[k as usize];
            in_plane_gap(x, cand.vertex, model.panel_nodes[cand.panel as usize], m, 0.0)
                .1
                .max(0.0)
        }
    }
}

/// Applies the correction of event k (eqs. 6–9).
fn apply(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    k: usize,
) {
    match cw.events[k] {
        Event::Pair(cand, w) => {
            let cand = cw.list.candidates[cand as usize];
            let tri = model.panel_nodes[cand.panel as usize];
            let gap = normal_gap(x1, cand.vertex, tri, cand.side, cm.tolerance);
            let panel = [(tri[0], w[0]), (tri[1], w[1]), (tri[2], w[2])];
            response::push(cw, &[(cand.vertex, 1.0)], &panel, gap);
        }
        Event::Hinge(c) => {
            // Both wing tips against the opposite panel, half the penetration each: the pair
            // of corrections is symmetric in (i, l), so a symmetric fold stays symmetric.
            let [i, j, k, l] = model.crease_nodes[c as usize];
            let side = if theta0[c as usize] < FRAC_PI_2 { 1.0 } else { -1.0 };
            let mut planned = [(0u32, [0u32; 3], [0.0; 3], Vector3::zeros()); 2];
            for (s, (tip, tri)) in [(l, [i, j, k]), (i, [l, k, j])].into_iter().enumerate() {
                let [a, b, cc] = tri.map(|p| p as usize);
                let t = tip as usize;
                let sweep = Sweep {
                    p: [x0[t], x1[t]],
                    tri: [[x0[a], x1[a]], [x0[b], x1[b]], [x0[cc], x1[cc]]],
                };
                let mut w = sweep.weights_at(sweep.crossing_time());
                if !inside(&w, 0.0) {
                    // The tip crossed the plane beside the panel: clamp l″ into the panel.
                    w = closest_point(&x1[t], &x1[a], &x1[b], &x1[cc]).0;
                }
                // Tip l lies on the +normal side of (i, j, k) for θ ∈ (0, π); the same holds
                // for tip i and (l, k, j).
                let gap = normal_gap(x1, tip, tri, side, cm.tolerance);
                planned[s] = (tip, tri, w, gap * 0.5);
            }
            for (tip, tri, w, gap) in planned {
                let panel = [(tri[0], w[0]), (tri[1], w[1]), (tri[2], w[2])];
                response::push(cw, &[(tip, 1.0)], &panel, gap);
            }
        }
        Event::InPlane(k, m) => {
            let cand = cw.list.candidates[k as usize];
            let tri = model.panel_nodes[cand.panel as usize];
            let (edge, depth, t) = in_plane_gap(x1, cand.vertex, tri, m, cm.tolerance);
            let (i, j) = (tri[(m as usize + 1) % 3], tri[(m as usize + 2) % 3]);
            response::push(cw, &[(cand.vertex, 1.0)], &[(i, 1.0 - t), (j, t)], edge * depth);
        }
        Event::Vertex(k) => {
            // The two apart along their line, to the least distance (plus 2·tolerance).
            let [a, b] = cm.vertex_pairs[k as usize];
            let r = x1[b as usize] - x1[a as usize];
            let d = r.norm();
            if d > 0.0 {
                let gap = r / d * (d - cm.vertex_gap[k as usize] - 2.0 * cm.tolerance);
                response::push(cw, &[(b, 1.0)], &[(a, 1.0)], gap);
            }
        }
        Event::Edge(k, s, u) => {
            let cand = cw.list.edge_candidates[k as usize];
            let [p, q] = cand.edges.map(|e| model.bar_nodes[e as usize]);
            let (n, d) = edge_separation(x1, p, q);
            let gap = n * (d - 2.0 * cm.tolerance * cand.side);
            // A = the point of edge q, B = the point of edge p: d = n·(A − B).
            response::push(cw, &[(q[0], 1.0 - u), (q[1], u)], &[(p[0], 1.0 - s), (p[1], s)], gap);
        }
    }
}

/// The penetration vector of `vertex` below the plane of `tri` on the wrong side of `side`
/// (normal part of eq. 8's g_n), plus a push of 2·tolerance so rounding cannot leave it
/// inside: removing it leaves the vertex just on its own side of the plane.
fn normal_gap(x: &[Vector3<f64>], vertex: u32, tri: [u32; 3], side: f64, tolerance: f64) -> Vector3<f64> {
    let (n, d) = plane_distance(x, vertex as usize, tri);
    n * (d - 2.0 * tolerance * side)
}

/// For a vertex inside panel `tri` within its plane: the inward unit normal of the edge
/// opposite corner m (in the plane), how far inside that edge the vertex is plus
/// 2·tolerance, m, and the parameter along the edge (from its first end) of the vertex's foot.
fn in_plane_gap(x: &[Vector3<f64>], vertex: u32, tri: [u32; 3], m: u8, tolerance: f64) -> (Vector3<f64>, f64, f64) {
    let m = m as usize;
    let (c, i, j) = (
        x[tri[m] as usize],
        x[tri[(m + 1) % 3] as usize],
        x[tri[(m + 2) % 3] as usize],
    );
    let e = j - i;
    let len2 = e.norm_squared();
    let inward = (c - i) - e * ((c - i).dot(&e) / len2);
    let inward = inward.normalize();
    let v = x[vertex as usize];
    let t = ((v - i).dot(&e) / len2).clamp(0.0, 1.0);
    (inward, inward.dot(&(v - i)) + 2.0 * tolerance, t)
}

/// Unit normal of panel `tri` and the signed distance of `vertex` from its plane, m.
fn plane_distance(x: &[Vector3<f64>], vertex: usize, tri: [u32; 3]) -> (Vector3<f64>, f64) {
    let [a, b, c] = tri.map(|p| x[p as usize]);
    let n = (b - a).cross(&(c - a)).normalize();
    (n, n.dot(&(x[vertex] - a)))
}
