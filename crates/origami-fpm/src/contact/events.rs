//! Events, what a pass found to correct (a closing hinge, a pair closer than h), and the rows
//! that correct them: each event's depth at given positions, its row for the pass's solve, and
//! the kept rows of the last pass (with a mobility).

use super::broad_phase::{self, CandidateList};
use super::hinge::{hinge_gap, hinge_row};
use super::response;
use super::workspace::ContactWorkspace;
use crate::model::{ContactModel, Model};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// Something a detection pass found that the pass must correct.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Event {
    /// Crease c closed through 0 (or 2π).
    Hinge(u32),
    /// Candidate k's vertex came within h of its panel's point with weights w; n is the unit
    /// direction from the panel to the vertex at the start of the step.
    Pair(u32, [f64; 3], Vector3<f64>),
    /// Edge candidate k's edges came within h at parameters (s, u); n is the unit direction
    /// from the first edge to the second at the start of the step.
    Edge(u32, f64, f64, Vector3<f64>),
}

/// The particles an event involves.
pub(crate) fn event_particles(model: &Model, list: &CandidateList, e: &Event) -> [u32; 4] {
    match *e {
        Event::Hinge(c) => model.crease_nodes[c as usize],
        Event::Pair(k, _, _) => list.candidates[k as usize].particles(),
        Event::Edge(k, _, _, _) => list.edge_candidates[k as usize].particles(),
    }
}

/// What identifies an event across the passes of a round: its kind and its crease or
/// candidate id.
pub(crate) fn event_key(e: &Event) -> (u8, u32) {
    match *e {
        Event::Hinge(c) => (0, c),
        Event::Pair(k, ..) => (1, k),
        Event::Edge(k, ..) => (2, k),
    }
}

/// How far an event is from holding, m: the penetration of a hinge; for a pair, how much
/// closer than h its features are along the event's normal.
pub(crate) fn depth(
    model: &Model,
    cm: &ContactModel,
    x: &[Vector3<f64>],
    theta0: &[f64],
    list: &CandidateList,
    e: &Event,
) -> f64 {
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

/// For a vertex–panel event: how far the vertex is inside the half-space h beyond the panel
/// point along the start normal, m (≤ 0: none).
pub(crate) fn pair_depth(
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
pub(crate) fn edge_depth(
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

/// Applies the correction of event k (eqs. 6–9).
pub(crate) fn apply(
    model: &Model,
    cm: &ContactModel,
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    k: usize,
) {
    add_row(model, cm, x1, theta0, cw, cw.events[k], false);
}

/// Adds the row of event `e` at the positions `x1`: the correction that removes its depth, or
/// with `kept` the inequality that keeps it from closing past h + 2·tolerance along its
/// normal (an event an earlier pass of the round solved, [`super::solve::Rows::add_kept`]).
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

impl ContactWorkspace {
    /// Adds the kept events of the last pass (those not found again in this one) as
    /// inequalities, and with `refine` this pass's events that hold now (depth ≤ tolerance): a
    /// re-linearisation corrects only the events deeper than that, and must not undo the others.
    pub(crate) fn add_kept_rows(
        &mut self,
        model: &Model,
        cm: &ContactModel,
        x1: &[Vector3<f64>],
        theta0: &[f64],
        refine: bool,
    ) {
        let kept = std::mem::take(&mut self.round.kept);
        for e in &kept {
            if self.round.current.binary_search(&event_key(e)).is_err() {
                add_row(model, cm, x1, theta0, self, *e, true);
            }
        }
        self.round.kept = kept;
        if refine {
            for k in 0..self.events.len() {
                let e = self.events[k];
                if depth(model, cm, x1, theta0, &self.list, &e) <= cm.tolerance {
                    add_row(model, cm, x1, theta0, self, e, true);
                }
            }
        }
    }
}
