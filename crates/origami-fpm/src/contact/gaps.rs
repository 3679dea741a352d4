//! The gaps of the candidate pairs that start a step close, each linearised at the step's
//! start: g(x) = n·(A(x) − B(x)) with the closest features' weights and the unit normal n from
//! B to A taken at the start, so that g is exact there and linear in the positions. The
//! implicit method puts a one-sided penalty on them inside its Newton solve (the contacts of
//! a pressed stack then hold within a step, and the exact correction that follows only has
//! the remainder to remove).

use super::broad_phase::CandidateList;
use super::hinge::{closing_side, lever_and_margin};
use super::narrow_phase::{closest_point, segment_closest};
use crate::model::{ContactModel, Model};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// One pair's linearised gap: g(x) = Σᵢ cᵢ·n·x[nodes[i]], m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Gap {
    /// The pair's particles: a vertex and a panel's corners, or two edges' ends.
    pub(crate) nodes: [u32; 4],
    /// The weight of each particle: +1 and the panel's barycentric weights negated, or the
    /// two edges' closest-point weights, the second edge's negated.
    pub(crate) c: [f64; 4],
    /// Unit normal from the second feature to the first at the start.
    pub(crate) n: Vector3<f64>,
    /// Whether the pair is two edges (else a vertex and a panel).
    pub(crate) edges: bool,
}

impl Gap {
    /// The gap at `x` (particles, m), m.
    pub(crate) fn at(&self, x: &[Vector3<f64>]) -> f64 {
        (self.nodes.iter().zip(&self.c))
            .map(|(&p, &c)| c * self.n.dot(&x[p as usize]))
            .sum()
    }
}

/// The gaps of the candidates of `list` closer than `reach` (m) at the step's start `x0` or at
/// its predicted end `x1` (particles, m), into `out`, vertex–panel pairs first. A pair close at
/// the start is linearised at its closest points there; one that only comes close, at its
/// closest points at the predicted end, with the normal their separation has at the start
/// (the side it starts on). A pair with no normal (features touching) is left to the exact
/// correction.
pub(crate) fn gaps(list: &CandidateList, (x0, x1): (&[Vector3<f64>], &[Vector3<f64>]), reach: f64, out: &mut Vec<Gap>) {
    out.clear();
    let pairs =
        (list.candidates.iter().map(|c| (false, c.nodes))).chain(list.edge_candidates.iter().map(|c| (true, c.nodes)));
    for (edges, nodes) in pairs {
        let (d0, c0) = closest(edges, nodes, x0);
        let (d, c) = if d0 < reach {
            (d0, c0)
        } else {
            closest(edges, nodes, x1)
        };
        if d < reach {
            out.extend(gap(edges, nodes, c, x0, reach));
        }
    }
}

/// The gap of a pair (two edges with `edges`, else a vertex and a panel) over `nodes`
/// linearised at its closest points at `x0` (particles, m), if it is closer than `reach` (m)
/// there and its features do not touch.
pub(crate) fn gap_at(edges: bool, nodes: [u32; 4], x0: &[Vector3<f64>], reach: f64) -> Option<Gap> {
    let (d, c) = closest(edges, nodes, x0);
    (d < reach).then(|| gap(edges, nodes, c, x0, reach)).flatten()
}

/// The distance of a pair at `x` (m) and the weights of its closest points (as in [`Gap`]).
fn closest(edges: bool, nodes: [u32; 4], x: &[Vector3<f64>]) -> (f64, [f64; 4]) {
    let [a, b, c, d] = nodes.map(|p| x[p as usize]);
    if edges {
        let (s, u, distance) = segment_closest(&a, &b, &c, &d);
        (distance, [1.0 - s, s, u - 1.0, -u])
    } else {
        let (w, q) = closest_point(&a, &b, &c, &d);
        ((a - q).norm(), [1.0, -w[0], -w[1], -w[2]])
    }
}

/// The gap of weights `c` over `nodes`, with the normal of their separation at `x0`; none
/// when the features touch there (no normal).
fn gap(edges: bool, nodes: [u32; 4], c: [f64; 4], x0: &[Vector3<f64>], reach: f64) -> Option<Gap> {
    let d: Vector3<f64> = (nodes.iter().zip(&c)).map(|(&p, &c)| x0[p as usize] * c).sum();
    let distance = d.norm();
    (distance > 1e-9 * reach).then(|| Gap {
        nodes,
        c,
        n: d / distance,
        edges,
    })
}

/// A crease within a quarter turn of closing at the step's start, whose wing tip must stay
/// on its side of the other panel: its gap is L·θ (near 0) or L·(2π − θ) (near 2π), with L
/// the wings' mean lever arm, and it must stay above L·`margin`, the hinge layer's threshold
/// (`hinge::hinge_row`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hinge {
    pub(crate) crease: u32,
    /// +1 closing towards 0, −1 towards 2π.
    pub(crate) sign: f64,
    /// Mean lever arm of the two wing tips about the crease, m.
    pub(crate) length: f64,
    /// Smallest angle from the closed side, rad.
    pub(crate) margin: f64,
    /// How far outside L·margin the penalty starts, m: none for a crease a lock holds closed
    /// (released, it starts inside any offset, which would push its flap open).
    pub(crate) offset: f64,
}

impl Hinge {
    /// How far the tracked dihedral `theta` (rad) is inside the margin widened by the offset,
    /// as a gap, m (0 clear).
    pub(crate) fn depth(&self, theta: f64) -> f64 {
        let from_closed = if self.sign > 0.0 { theta } else { TAU - theta };
        (self.length * (self.margin - from_closed) + self.offset).max(0.0)
    }
}

/// The creases of `model` within a quarter turn of closing at the tracked dihedrals `theta0`
/// (creases, rad) and positions `x0` (particles, m), into `out`, their penalty `offset` (m)
/// outside the margin (none for locked creases).
pub(crate) fn hinges(
    model: &Model,
    cm: &ContactModel,
    (x0, theta0): (&[Vector3<f64>], &[f64]),
    offset: f64,
    out: &mut Vec<Hinge>,
) {
    let locked = model.constraints.as_ref().map(|c| &c.locked_crease[..]);
    out.clear();
    for (c, &theta) in theta0.iter().enumerate() {
        let Some(near_zero) = closing_side(theta) else { continue };
        let (length, margin) = lever_and_margin(cm, model.crease_nodes[c].map(|p| x0[p as usize]));
        out.push(Hinge {
            crease: c as u32,
            sign: if near_zero { 1.0 } else { -1.0 },
            length,
            margin,
            offset: if locked.is_some_and(|l| l[c]) { 0.0 } else { offset },
        });
    }
}
