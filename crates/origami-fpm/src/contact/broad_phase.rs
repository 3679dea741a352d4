//! Broad phase of the vertex–panel layer: parry BVHs over the panels' and the edges' swept
//! boxes, loosened by the margin (the panels' by all of it, the edges' by half each), yield
//! Verlet-style candidate lists (vertex–panel and edge–edge pairs) sorted by distance. Vertex–panel pairs come from a query per vertex;
//! edge–edge pairs from one traversal of the edge tree against itself (each pair once).
//!
//! The list is rebuilt only when some particle has moved more than `(margin − thickness)/2` since the last
//! build (a pair farther apart than `margin` cannot meet before that; checked at the start of
//! each step and, by the contact solver, after each pass's corrections), so for most steps the
//! broad phase costs one pass over the particles. The trees are only used at those moments,
//! so they are not refitted every step: a list build refits the last build's trees to the new
//! boxes, and every `TREE_BUILDS_PER_FRESH`-th builds them afresh (a refitted tree finds
//! the same overlapping boxes, so the list is the same either way; only the time differs).

use super::narrow_phase::{closest_point, segment_closest};
use super::pairs::separation;
use crate::model::{ContactModel, Model};
use crate::parallel::ITEMS_PER_TASK;
use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use rayon::prelude::*;

/// A vertex–panel pair that may come into contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The vertex (particle).
    pub(crate) vertex: u32,
    /// The panel.
    pub(crate) panel: u32,
    /// Its particles: the vertex, then the panel's corners (kept with the pair: every check
    /// reads them).
    pub(crate) nodes: [u32; 4],
    /// Distance from the vertex to the panel when the list was built, m.
    pub(crate) distance: f64,
    /// Distance bounds carried between steps ([`Bound`]).
    pub(crate) bound: Bound,
}

impl Candidate {
    /// Its particles: the vertex, then the panel's corners.
    pub fn particles(&self) -> [u32; 4] {
        self.nodes
    }
}

/// A lower bound on a pair's distance, and the summed travel of its four particles when it held:
/// the distance changes by at most the sum of the particles' travels since, so a pair far
/// enough apart is skipped without computing its distance, step after step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Bound {
    /// Lower bound on the distance, m.
    pub(crate) distance: f64,
    /// Sum of the pair's particles' `CandidateList::travel` when it held, m.
    pub(crate) travel: f64,
}

impl Bound {
    /// The lower bound it gives now, when the pair's particles' travels sum to `travel`, m.
    pub(crate) fn now(&self, travel: f64) -> f64 {
        self.distance - (travel - self.travel)
    }
}

/// An edge–edge pair (no shared particle) that may come into contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeCandidate {
    /// The two edges (bar ids).
    pub(crate) edges: [u32; 2],
    /// Its particles: the first edge's ends, then the second's (kept with the pair: every
    /// check reads them).
    pub(crate) nodes: [u32; 4],
    /// Distance between the segments when the list was built, m.
    pub(crate) distance: f64,
    /// Distance bounds carried between steps ([`Bound`]).
    pub(crate) bound: Bound,
}

impl EdgeCandidate {
    /// Its particles: the first edge's ends, then the second's.
    pub fn particles(&self) -> [u32; 4] {
        self.nodes
    }
}

/// The candidate pairs and the positions they were found at.
#[derive(Clone, Debug, Default)]
pub struct CandidateList {
    /// Vertex–panel pairs closer than the margin at the last build, sorted by distance.
    pub candidates: Vec<Candidate>,
    /// Edge–edge pairs closer than the margin at the last build, sorted by distance.
    pub edge_candidates: Vec<EdgeCandidate>,
    /// (particles) positions at the last build, m.
    pub(crate) anchor: Vec<Vector3<f64>>,
    /// (particles) farthest a particle has been from its build position over this step (start,
    /// prediction, corrections), m: a pair farther apart at the build than the sum of its
    /// particles' reaches plus the thickness cannot come within it.
    pub(crate) reach: Vec<f64>,
    /// Number of builds so far.
    pub(crate) builds: u64,
    /// (particles) path length travelled, summed over the steps (start to end of each), m:
    /// it bounds how far a particle can have come toward any feature since a pair's bound.
    pub(crate) travel: Vec<f64>,
    /// (`TIERS` tiers × particles) travel at which one of a particle's pairs of that tier
    /// (`CandidateList::tier`) may come within the thickness: at most `travel` (when the pair's
    /// bound was taken) + (bound − thickness)/2 over its pairs that are not resting
    /// (`resting`). A pair's features move relative to each other by at most the largest travel
    /// on one side plus the largest on the other, so a step whose travel (start, plus the
    /// predicted motion) stays below the trigger for all four particles of a pair cannot bring
    /// that pair within the thickness: the first pass of a step visits only the pairs of the
    /// tiers whose trigger a particle reached. The tiers keep a particle resting on one feature
    /// (its nearest trigger reached every step) from revisiting all its other, farther pairs
    /// every step.
    pub(crate) trigger: [Vec<f64>; TIERS],
    /// (particles) `travel` plus the step's predicted motion, m, as the triggers were checked
    /// against it at the start of the step's first pass.
    pub(crate) now: Vec<f64>,
    /// (2 layers × candidates) a byte per candidate, vertex–panel then edge–edge: its trigger
    /// tier ([`tier_of`]: it lowers its particles' triggers of that tier, and is visited only
    /// when one of them reaches its trigger of that tier), or [`RESTING`] for a resting pair,
    /// which no trigger visits. A byte array stays in cache for `ContactWorkspace::fire`, where
    /// the candidates do not.
    pub(crate) tier: [Vec<u8>; 2],
    /// (2 layers) the pairs *resting* on a separating plane, with its unit normal (from the
    /// panel to the vertex, from the first edge to the second, as in `separation`): pairs found
    /// clear by that plane when they were within a near-tier share of h. Every first pass tests
    /// each against its plane over the step (a few dot products) instead of through the
    /// triggers, to which they do not contribute: a pair resting h apart and sliding would
    /// otherwise fire its particles, and with them all their pairs, every step. One that fails
    /// its plane is checked in full and leaves the set.
    pub resting: [Vec<(u32, Vector3<f64>)>; 2],
    /// Trigger share (m) from which a pair is in the far tier: `FAR_SHARE` of the margin.
    /// The near tiers below it split the shares by factors of [`TIER_RATIO`].
    pub(crate) far_share: f64,
    /// (particles + 1) CSR offsets into `vf_of`: the vertex–panel candidates of each particle.
    pub(crate) vf_start: Vec<u32>,
    /// Vertex–panel candidate ids by particle (vertex and panel corners).
    pub(crate) vf_of: Vec<u32>,
    /// (particles + 1) CSR offsets into `ee_of`.
    pub(crate) ee_start: Vec<u32>,
    /// Edge–edge candidate ids by particle (the four ends).
    pub(crate) ee_of: Vec<u32>,
    /// The panels' and the edges' trees of the last build (leaf i: panel or bar i), refitted
    /// to the next build's boxes instead of built again ([`TREE_BUILDS_PER_FRESH`]).
    pub(super) trees: [Bvh; 2],
    /// (particles, or empty while no tie is released) whether each particle's tie group is
    /// released: it then pairs as itself, with its own exclusions (`ContactModel::tie_rep`).
    pub(crate) untied: Vec<bool>,
    /// Whether its per-particle passes run on the rayon pool (more than one thread, a large
    /// model): a serial pass between the force loops costs its own time and, on two threads,
    /// about as much again in the idle worker's wake-up.
    pub(crate) parallel: bool,
}

/// List builds per tree built afresh: the others refit the last trees to the new boxes
/// (O(n), where a build sorts), which finds the same overlapping boxes, and so the same list,
/// from a tree whose boxes overlap more as the pattern moves away from where it was built.
const TREE_BUILDS_PER_FRESH: u64 = 8;

/// `tree` fitted to `boxes` (leaf i: box i): built afresh if `fresh` or if its leaves differ,
/// else refitted.
fn fitted<'t>(tree: &'t mut Bvh, boxes: &[Aabb], fresh: bool) -> &'t Bvh {
    if fresh || tree.leaf_count() as usize != boxes.len() {
        *tree = Bvh::from_leaves(BvhBuildStrategy::Binned, boxes);
    } else {
        for (i, b) in boxes.iter().enumerate() {
            tree.insert_or_update_partially(*b, i as u32, 0.0);
        }
        tree.refit_without_opt();
    }
    tree
}

/// Sets bit k of a packed bit array (a bit per candidate, `visit::collect_in_order`) to `on`.
pub(super) fn set_bit(words: &mut [u64], k: usize, on: bool) {
    let mask = 1 << (k % 64);
    words[k / 64] = if on {
        words[k / 64] | mask
    } else {
        words[k / 64] & !mask
    };
}

/// Fraction of the margin from which a pair's trigger share puts it in the far tier.
const FAR_SHARE: f64 = 1.0 / 128.0;

/// Trigger tiers: tier 0 holds the near pairs (shares below `far_share`); tiers 1 and up the
/// far ones, from `far_share` up, each `TIER_RATIO` times the shares of the last, the top
/// tier unbounded. A particle that reaches the trigger of one tier visits only that tier's
/// pairs, so the travel that fires a particle's pairs a few µm away no longer fires those a
/// millimetre away with them. Four: a fifth tier visits as many pairs. More near tiers (below
/// `far_share`) visit hardly fewer pairs, as the near pairs of a fired particle are nearly all
/// within a share of h (docs/design/decisions.md, "Trigger tiers"). At most 7 (a flag bit
/// each, and one for the hinge trigger).
pub const TIERS: usize = 4;

/// Ratio of the shares (m) that bound consecutive far tiers.
const TIER_RATIO: f64 = 4.0;

/// The tier byte of a resting pair (`CandidateList::tier`): above every tier's flag bit.
pub(crate) const RESTING: u8 = 7;

/// The trigger tier of a pair whose trigger share is `share` (m): 0 below `far_share` (also
/// for the −∞ share of a NaN distance), else 1 plus the number of factors of [`TIER_RATIO`]
/// the share is above `far_share`, at most `TIERS − 1`.
fn tier_of(share: f64, far_share: f64) -> u8 {
    if share.is_nan() || share < far_share {
        return 0;
    }
    let (mut tier, mut bound) = (1, far_share * TIER_RATIO);
    while tier < TIERS - 1 && share >= bound {
        tier += 1;
        bound *= TIER_RATIO;
    }
    tier as u8
}

/// The smallest box holding `points`: (lower, upper) corners, m.
fn span(points: impl Iterator<Item = Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for q in points {
        lo = lo.inf(&q);
        hi = hi.sup(&q);
    }
    (lo, hi)
}

/// CSR index from particles to the items (candidates, creases) that involve them, as
/// (start, ids) with np + 1 starts (a counting sort: each particle's ids in increasing order).
pub(crate) fn by_particle(np: usize, items: impl Iterator<Item = [u32; 4]> + Clone) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; np + 1];
    for ps in items.clone() {
        for p in ps {
            start[p as usize + 1] += 1;
        }
    }
    for p in 0..np {
        start[p + 1] += start[p];
    }
    let mut next = start.clone();
    let mut flat = vec![0u32; start[np] as usize];
    for (k, ps) in items.enumerate() {
        for p in ps {
            flat[next[p as usize] as usize] = k as u32;
            next[p as usize] += 1;
        }
    }
    (start, flat)
}

impl CandidateList {
    /// Rebuilds the list if needed for the step x0 → x1 (when a particle may have moved by
    /// `limit` = (margin − thickness)/2 since the build) and updates the reaches. True if it
    /// rebuilt.
    pub(crate) fn maintain(
        &mut self,
        model: &Model,
        cm: &ContactModel,
        x0: &[Vector3<f64>],
        x1: &[Vector3<f64>],
    ) -> bool {
        let moved = if self.anchor.is_empty() {
            f64::INFINITY
        } else {
            self.update_reach(x0, x1)
        };
        let rebuild = moved > Self::limit(cm);
        if rebuild {
            self.rebuild(model, cm, x0, x1);
        }
        rebuild
    }

    /// Rebuilds the list for the step x0 → x1 and updates the reaches.
    pub(crate) fn rebuild(&mut self, model: &Model, cm: &ContactModel, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) {
        self.build(model, cm, x0, x1);
        self.update_reach(x0, x1);
    }

    /// How far a particle may move from its build position (or, in the step of a build, from
    /// the end of the step it was built for) before pairs left out of the list could meet, m:
    /// (margin − thickness)/2.
    pub(crate) fn limit(cm: &ContactModel) -> f64 {
        0.5 * (cm.margin - cm.thickness)
    }

    /// Candidate k of a layer (vertex–panel, or edge–edge with `edges`): its distance at the
    /// build (m), its bound, and its particles (the vertex then the panel's corners, or the two
    /// edges' ends).
    pub(crate) fn pair(&self, edges: bool, k: usize) -> (f64, Bound, [usize; 4]) {
        let (distance, bound, ps) = if edges {
            let cand = &self.edge_candidates[k];
            (cand.distance, cand.bound, cand.particles())
        } else {
            let cand = &self.candidates[k];
            (cand.distance, cand.bound, cand.particles())
        };
        (distance, bound, ps.map(|p| p as usize))
    }

    /// List builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The trigger tier of candidate k of a layer (as in `CandidateList::pair`): 0 for a near
    /// pair, 1 to `TIERS − 1` for the far ones (`tier_of`), none for a resting pair.
    pub fn trigger_tier(&self, edges: bool, k: u32) -> Option<usize> {
        let tier = self.tier[edges as usize][k as usize];
        (tier != RESTING).then_some(tier as usize)
    }

    /// The trigger tier of candidate k of a layer (`tier`; [`RESTING`] for a resting pair).
    pub(crate) fn tier(&self, edges: bool, k: u32) -> u8 {
        self.tier[edges as usize][k as usize]
    }

    /// Whether candidate k of a layer (as in [`CandidateList::pair`]) is resting on its plane
    /// (`resting`).
    pub(crate) fn is_resting(&self, edges: bool, k: u32) -> bool {
        self.tier[edges as usize][k as usize] == RESTING
    }

    /// Puts candidate k of a layer to rest on the plane of unit normal `n` (`resting`).
    pub(crate) fn rest(&mut self, edges: bool, k: u32, n: Vector3<f64>) {
        self.resting[edges as usize].push((k, n));
        self.tier[edges as usize][k as usize] = RESTING;
    }

    /// The resting pairs of a layer that the plane no longer holds over the step x0 → x1 (the
    /// least separation along it below `near`), taken out of `resting` into `woken` (sorted);
    /// `clear(k, c)` gets each one it holds with its clearance c = separation − near (m).
    pub(crate) fn wake(
        &mut self,
        edges: bool,
        (x0, x1): (&[Vector3<f64>], &[Vector3<f64>]),
        near: f64,
        woken: &mut Vec<u32>,
        mut clear: impl FnMut(usize, f64),
    ) {
        woken.clear();
        let layer = edges as usize;
        let (resting, tier) = (&mut self.resting[layer], &mut self.tier[layer]);
        let (candidates, edge_candidates) = (&self.candidates, &self.edge_candidates);
        let at = |p: u32| [x0[p as usize], x1[p as usize]];
        resting.retain(|&(k, n)| {
            let sep = if edges {
                let [a, b, c, d] = edge_candidates[k as usize].particles();
                separation(n, &[at(a), at(b)], &[at(c), at(d)])
            } else {
                let [v, a, b, c] = candidates[k as usize].particles();
                separation(n, &[at(a), at(b), at(c)], &[at(v)])
            };
            if sep >= near {
                clear(k as usize, sep - near);
                return true;
            }
            // (Checked in full in this pass, which gives it its tier again.)
            tier[k as usize] = 0;
            woken.push(k);
            false
        });
        woken.sort_unstable();
    }

    /// Sums the travel of `particles`, m.
    pub(crate) fn travel_of(&self, particles: [usize; 4]) -> f64 {
        particles.iter().map(|&p| self.travel[p]).sum()
    }

    /// Records `distance` (m) as the lower bound at the start of this step of candidate k of a
    /// layer (as in [`CandidateList::pair`]), of particles `particles`, puts it in its tier,
    /// and lowers its particles' triggers of that tier to match.
    pub(crate) fn refer(&mut self, (edges, k): (bool, usize), particles: [usize; 4], distance: f64, thickness: f64) {
        // (A NaN distance, of a degenerate feature, fires its particles every step.)
        let share = if distance.is_nan() {
            f64::NEG_INFINITY
        } else {
            0.5 * (distance - thickness)
        };
        let tier = tier_of(share, self.far_share);
        let trigger = &mut self.trigger[tier as usize];
        for &p in &particles {
            trigger[p] = trigger[p].min(self.travel[p] + share);
        }
        let bound = Bound {
            distance,
            travel: self.travel_of(particles),
        };
        if edges {
            self.edge_candidates[k].bound = bound;
        } else {
            self.candidates[k].bound = bound;
        }
        // (A resting pair that a later pass re-takes stays resting: only its plane wakes it.)
        let byte = &mut self.tier[edges as usize][k];
        if *byte != RESTING {
            *byte = tier;
        }
    }

    /// How far corrections may move a pair of this tier with these particles (summed, m)
    /// before it can come within the thickness this step: twice the least margin by which a
    /// particle's `now` stays below its trigger. (Each particle's motion since the pair's bound
    /// is then below its share by that margin, so the features stay that much farther apart
    /// than the thickness; negative if a particle reached its trigger.)
    pub(crate) fn slack(&self, particles: [usize; 4], tier: u8) -> f64 {
        let trigger = &self.trigger[tier as usize];
        let least = particles
            .iter()
            .map(|&p| trigger[p] - self.now[p])
            .fold(f64::INFINITY, f64::min);
        2.0 * least
    }

    /// Adds the travel of the particles moved from x0 to x1 since (supports, ties, the rigid-bar
    /// projection, a caller), m: a plain scan, as most did not move.
    pub(crate) fn add_moved_travel(&mut self, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) {
        for ((t, a), b) in self.travel.iter_mut().zip(x0).zip(x1) {
            if a != b {
                *t += (b - a).norm();
            }
        }
    }

    /// Adds each particle's travel from x0 to x1, m.
    pub(crate) fn add_travel(&mut self, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) {
        let add = |(p, t): (usize, &mut f64)| *t += (x1[p] - x0[p]).norm();
        if self.parallel {
            let travel = self.travel.par_iter_mut().with_min_len(ITEMS_PER_TASK);
            travel.enumerate().for_each(add);
        } else {
            self.travel.iter_mut().enumerate().for_each(add);
        }
    }

    /// Recomputes every particle's reach for the step x0 → x1 (the farther of its two ends from
    /// the build position: the straight path between them stays within it), and its `now`;
    /// returns the largest reach.
    fn update_reach(&mut self, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) -> f64 {
        self.reach.resize(x1.len(), 0.0);
        self.now.resize(x1.len(), 0.0);
        let (anchor, travel) = (&self.anchor[..], &self.travel[..]);
        // (Chunks of plain loops; the largest of the same values in any grouping, so the same
        // on any number of threads.)
        let chunk = |(i, (reach, now)): (usize, (&mut [f64], &mut [f64]))| {
            let span = i * ITEMS_PER_TASK..i * ITEMS_PER_TASK + reach.len();
            let ends = x0[span.clone()].iter().zip(&x1[span.clone()]);
            let from = anchor[span.clone()].iter().zip(&travel[span]);
            let mut largest = 0.0f64;
            for (((r, n), (a, b)), (o, t)) in reach.iter_mut().zip(now.iter_mut()).zip(ends).zip(from) {
                *n = t + (b - a).norm();
                // (sqrt is monotone and correctly rounded: the root of the larger square is the
                // larger of the two distances, bit for bit.)
                *r = (b - o).norm_squared().max((a - o).norm_squared()).sqrt();
                largest = largest.max(*r);
            }
            largest
        };
        if self.parallel {
            let r = self.reach.par_chunks_mut(ITEMS_PER_TASK);
            r.zip(self.now.par_chunks_mut(ITEMS_PER_TASK))
                .enumerate()
                .map(chunk)
                .reduce(|| 0.0, f64::max)
        } else {
            let r = self.reach.chunks_mut(ITEMS_PER_TASK);
            r.zip(self.now.chunks_mut(ITEMS_PER_TASK))
                .enumerate()
                .map(chunk)
                .fold(0.0, f64::max)
        }
    }

    /// Updates the reach of particle p after a contact correction moved it to `x`. The reach
    /// never shrinks within a step, so a pair the reach test let through once in a step is let
    /// through in every later pass (and its distance bound stays current).
    pub(crate) fn moved(&mut self, p: usize, x: &Vector3<f64>) {
        self.reach[p] = self.reach[p].max((x - self.anchor[p]).norm());
    }

    /// Marks the particles of the tie groups released by time `t` (s) as pairing as
    /// themselves, and drops the list so that the next step builds it anew. Features that met
    /// at the tie start at one point, where a pair has no direction (and pushing it h apart
    /// along a rounding-sized one costs every pass of every step): such a pair joins the list
    /// at the first build that finds it a margin apart (`met_at_tie`).
    pub(crate) fn release_ties(&mut self, model: &Model, t: f64) {
        let Some(c) = &model.constraints else { return };
        self.untied = vec![false; model.particles()];
        for (g, _) in c.tie_start.windows(2).zip(&c.tie_release).filter(|(_, &r)| r <= t) {
            for &p in &c.tied[g[0] as usize..g[1] as usize] {
                self.untied[p as usize] = true;
            }
        }
        self.anchor.clear();
    }

    /// Whether particle v and one of the particles `other` (another feature's) were tied in a
    /// group now released: their features met at the tie.
    fn met_at_tie(&self, cm: &ContactModel, v: u32, other: &[u32]) -> bool {
        let rep = |p: u32| cm.tie_rep[p as usize];
        self.untied.get(v as usize).copied().unwrap_or(false) && other.iter().any(|&p| p != v && rep(p) == rep(v))
    }

    /// The panels particle v is not paired with: those of its tie group while it holds, else
    /// its own (sorted).
    fn excluded<'c>(&self, cm: &'c ContactModel, v: usize) -> &'c [u32] {
        let (start, list) = if self.untied.get(v).copied().unwrap_or(false) {
            (&cm.untied_excluded_start, &cm.untied_excluded)
        } else {
            (&cm.excluded_start, &cm.excluded)
        };
        &list[start[v] as usize..start[v + 1] as usize]
    }

    fn build(&mut self, model: &Model, cm: &ContactModel, x0: &[Vector3<f64>], x1: &[Vector3<f64>]) {
        let np = model.particles();
        self.travel.resize(np, 0.0);
        // (particles) how far each moves over the step of the build, m.
        let step: Vec<f64> = x0.iter().zip(x1).map(|(a, b)| (b - a).norm()).collect();
        let boxes: Vec<Aabb> = model
            .panel_nodes
            .iter()
            .map(|tri| {
                let (lo, hi) = span(tri.iter().flat_map(|&p| [x0[p as usize], x1[p as usize]]));
                let m = Vector3::repeat(cm.margin);
                Aabb::new(Point3::from(lo - m), Point3::from(hi + m))
            })
            .collect();
        let fresh = self.builds % TREE_BUILDS_PER_FRESH == 0;
        let mut trees = std::mem::take(&mut self.trees);
        let bvh = fitted(&mut trees[0], &boxes, fresh);
        self.candidates.clear();
        for v in 0..model.particles() {
            let (a, b) = (x0[v], x1[v]);
            let query = Aabb::new(Point3::from(a.inf(&b)), Point3::from(a.sup(&b)));
            let excluded = self.excluded(cm, v);
            for panel in bvh.intersect_aabb(&query) {
                if excluded.binary_search(&panel).is_ok() {
                    continue;
                }
                let corners = model.panel_nodes[panel as usize];
                let [pa, pb, pc] = corners.map(|p| x0[p as usize]);
                let (_, closest) = closest_point(&a, &pa, &pb, &pc);
                let distance = (a - closest).norm();
                // The boxes let through pairs up to √3 margins apart. A pair farther than a
                // margin plus its relative motion over this step cannot come within h before
                // the next build (the step's motion counts: a step may move a particle by more
                // than the rebuild threshold, and the next build is only at the next step).
                let motion = step[v] + corners.iter().map(|&p| step[p as usize]).fold(0.0, f64::max);
                if distance > cm.margin + motion {
                    continue;
                }
                if distance < cm.margin && self.met_at_tie(cm, v as u32, &corners) {
                    continue;
                }
                // (Its bound is set with the triggers, once the list is complete.)
                let [a, b, c] = corners;
                self.candidates.push(Candidate {
                    vertex: v as u32,
                    panel,
                    nodes: [v as u32, a, b, c],
                    distance,
                    bound: Bound::default(),
                });
            }
        }
        // (Each key is one pair's, so an unstable sort gives the same order.)
        self.candidates.sort_unstable_by(|p, q| {
            p.distance
                .total_cmp(&q.distance)
                .then(p.vertex.cmp(&q.vertex))
                .then(p.panel.cmp(&q.panel))
        });
        self.build_edges(model, cm, (x0, x1, &step), (&mut trees[1], fresh));
        self.trees = trees;
        (self.vf_start, self.vf_of) = by_particle(np, self.candidates.iter().map(|c| c.particles()));
        (self.ee_start, self.ee_of) = by_particle(np, self.edge_candidates.iter().map(|c| c.particles()));
        self.anchor = x0.to_vec();
        self.builds += 1;
        // Every pair's bound is its distance at the build, and the triggers follow from them,
        // so the next pass visits only the pairs of particles that travel far enough to matter.
        self.far_share = FAR_SHARE * cm.margin;
        for trigger in &mut self.trigger {
            trigger.clear();
            trigger.resize(np, f64::INFINITY);
        }
        let near = cm.thickness;
        for (tier, count) in self
            .tier
            .iter_mut()
            .zip([self.candidates.len(), self.edge_candidates.len()])
        {
            tier.clear();
            tier.resize(count, 0);
        }
        self.resting.iter_mut().for_each(Vec::clear);
        for i in 0..self.candidates.len() {
            let c = self.candidates[i];
            self.refer((false, i), c.particles().map(|p| p as usize), c.distance, near);
        }
        for i in 0..self.edge_candidates.len() {
            let c = self.edge_candidates[i];
            self.refer((true, i), c.particles().map(|p| p as usize), c.distance, near);
        }
    }

    /// The edge–edge list for the step x0 → x1, whose particles move by `step` (m) over it.
    /// `tree` is the edges' tree of the last build, and whether to build it afresh.
    fn build_edges(
        &mut self,
        model: &Model,
        cm: &ContactModel,
        (x0, x1, step): (&[Vector3<f64>], &[Vector3<f64>], &[f64]),
        (tree, fresh): (&mut Bvh, bool),
    ) {
        // Each edge's swept box grown by half the margin: two boxes overlap where the edges'
        // sweeps come within the margin along every axis. One traversal of the tree against
        // itself yields each such pair once.
        let half = Vector3::repeat(0.5 * cm.margin);
        let boxes: Vec<Aabb> = model
            .bar_nodes
            .iter()
            .map(|e| {
                let (lo, hi) = span(e.iter().flat_map(|&p| [x0[p as usize], x1[p as usize]]));
                Aabb::new(Point3::from(lo - half), Point3::from(hi + half))
            })
            .collect();
        // (bars) each edge's box at the start of the step, and the larger step of its ends, m.
        let start: Vec<(Vector3<f64>, Vector3<f64>)> = model
            .bar_nodes
            .iter()
            .map(|e| span(e.iter().map(|&p| x0[p as usize])))
            .collect();
        let edge_step: Vec<f64> = model
            .bar_nodes
            .iter()
            .map(|e| e.iter().map(|&p| step[p as usize]).fold(0.0, f64::max))
            .collect();
        let bvh = fitted(tree, &boxes, fresh);
        self.edge_candidates.clear();
        let list = &mut self.edge_candidates;
        let untied = &self.untied;
        let met_at_tie = |u: u32, q: &[u32; 2]| {
            untied.get(u as usize).copied().unwrap_or(false)
                && q.iter()
                    .any(|&v| v != u && cm.tie_rep[v as usize] == cm.tie_rep[u as usize])
        };
        let rep = |v: u32| {
            if untied.get(v as usize).copied().unwrap_or(false) {
                v
            } else {
                cm.tie_rep[v as usize]
            }
        };
        let mut visit = |a: u32, b: u32| {
            let (e, f) = (a.min(b), a.max(b));
            let (p, q) = (model.bar_nodes[e as usize], model.bar_nodes[f as usize]);
            if q.iter().any(|&v| p.iter().any(|&u| rep(u) == rep(v))) {
                return;
            }
            // A pair farther apart at the start than the margin plus its motion over this
            // step cannot come within h before the next build (see `build`); the distance
            // between the start boxes bounds the segments' distance from below.
            let reach = cm.margin + edge_step[e as usize] + edge_step[f as usize];
            let ((lo_p, hi_p), (lo_q, hi_q)) = (start[e as usize], start[f as usize]);
            let gap = (lo_q - hi_p).sup(&(lo_p - hi_q)).sup(&Vector3::zeros());
            if gap.norm() > reach {
                return;
            }
            let [p0, p1] = p.map(|v| x0[v as usize]);
            let [q0, q1] = q.map(|v| x0[v as usize]);
            let distance = segment_closest(&p0, &p1, &q0, &q1).2;
            if distance > reach {
                return;
            }
            if distance < cm.margin && p.iter().any(|&u| met_at_tie(u, &q)) {
                return;
            }
            // (Its bound is set with the triggers, in `build`.)
            list.push(EdgeCandidate {
                edges: [e, f],
                nodes: [p[0], p[1], q[0], q[1]],
                distance,
                bound: Bound::default(),
            });
        };
        bvh.traverse_bvtt_single_tree::<false>(&mut BvhWorkspace::default(), &mut visit);
        self.edge_candidates
            .sort_unstable_by(|p, q| p.distance.total_cmp(&q.distance).then(p.edges.cmp(&q.edges)));
    }
}
