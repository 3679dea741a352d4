//! Contact response, eqs. (6)–(9): a point-to-point collision between the vertex l and the
//! virtual particle l″ of the panel, with the force pair that removes the gap in this step.
//!
//! With the central difference, a force F on particle q moves its new position by c1·F/m_q
//! (c1 = 2Δt²/(2 + μΔt), eq. 2). The panel's virtual particle l″ = Σ w_a x_a receives −F,
//! shared as −w_a·F among its corners. Requiring the gap g between l and l″ to vanish gives
//! F = −g / (c1·(1/m_l + Σ w_a²/m_a)): eq. (9) with the virtual particle's mass taken as the
//! effective mass 1/Σ(w_a²/m_a), the value for which the interpolated corners really do close
//! the gap (the paper's linear interpolation of the mass equals it when l″ sits on a corner).
//! The pair conserves linear momentum (Σ w_a = 1). Only positions are corrected here; the
//! force itself is recovered from the correction for the energy bookkeeping.
//!
//! We remove the normal part of eq. (8)'s g_n (the penetration depth), not all of it: the
//! paper's full vector sticks the vertex to l″ (infinite friction), and with several coincident
//! vertices pressing on each other's panels those sticking corrections fail to converge,
//! while the frictionless normal ones converge in a few passes. The same response, with two
//! weights per side, separates two crossing edges.

use super::ContactWorkspace;
use nalgebra::Vector3;

/// Adds the row that removes `gap` from A − B, where A = Σ α·x and B = Σ β·x are points of
/// two features given as (particle, weight) lists: a vertex (weight 1) against a panel point
/// (barycentric weights), or two edge points. Alone, A moves by −g·(Σα²/m)/M⁻¹ and B by
/// +g·(Σβ²/m)/M⁻¹ with M⁻¹ = Σα²/m + Σβ²/m, shared over the particles in proportion to w/m;
/// the rows of a pass are solved together ([`super::solve`]).
/// A particle of a held tie group enters the row as the group's first particle, which carries
/// the group's mass and moves the group.
pub(crate) fn push(cw: &mut ContactWorkspace, a: &[(u32, f64)], b: &[(u32, f64)], gap: Vector3<f64>) {
    let (fa, fb) = (group_firsts(cw, a), group_firsts(cw, b));
    cw.rows.add(&fa[..a.len()], &fb[..b.len()], gap);
}

/// A side's (particle, weight) list with each particle replaced by its tie group's first.
fn group_firsts(cw: &ContactWorkspace, side: &[(u32, f64)]) -> [(u32, f64); 3] {
    let mut out = [(0u32, 0.0); 3];
    for (o, &(p, w)) in out.iter_mut().zip(side) {
        *o = (cw.group_first(p), w);
    }
    out
}

/// The row of a contact an earlier pass of the round solved, as an inequality
/// ([`super::solve::Rows::add_kept`]): A − B may move by at most −δ along `direction` (δ ≤ 0
/// where the contact holds now).
pub(crate) fn push_kept(
    cw: &mut ContactWorkspace,
    a: &[(u32, f64)],
    b: &[(u32, f64)],
    direction: Vector3<f64>,
    delta: f64,
) {
    let (fa, fb) = (group_firsts(cw, a), group_firsts(cw, b));
    cw.rows.add_kept(&fa[..a.len()], &fb[..b.len()], direction, delta);
}

/// Adds the row "raise g by δ (m)" for a constraint on a crease's four particles given by its
/// gradient per particle ([`super::solve::Rows::add_gradient`]), with tie groups entering as
/// their first particle.
/// With `kept`, the inequality of a hinge an earlier pass of the round solved (any δ).
pub(crate) fn push_gradient(cw: &mut ContactWorkspace, gradient: [(u32, Vector3<f64>); 4], delta: f64, kept: bool) {
    let mapped = gradient.map(|(p, g)| (cw.group_first(p), g));
    cw.rows.add_gradient(&mapped, delta, kept);
}
