//! The hinge layer: panels that share a crease. A crease within a quarter turn of closing
//! closes when the tip of one wing passes through the other panel (the dihedral's sign
//! indicator η flips, app. B); the tip's signed distance from that panel's plane is the gap.
//! Per-crease triggers bound how far its particles may travel before the gap can close, so a
//! first pass evaluates only the creases whose particles travelled that far.

use super::events::Event;
use super::visit::{check_all, collect, collect_in_order, for_flagged, Selection};
use super::workspace::ContactWorkspace;
use crate::geometry::{dihedral_and_gradient, unwrap_near};
use crate::model::{ContactModel, Model};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, TAU};

/// The hinge layer's triggers ([`HingeTrigger`]) and the buffers of its first passes.
#[derive(Clone, Debug, Default)]
pub(crate) struct HingeTriggers {
    /// (creases) the side a crease's last gap evaluation in a first pass armed its trigger for:
    /// 0 none (never evaluated, its last evaluation left no budget, or its budget ran out when
    /// a node fired), 1 near 0, 2 near 2π.
    armed: Vec<u8>,
    /// (creases) what each crease's last gap evaluation in a first pass bounds.
    triggers: Vec<HingeTrigger>,
    /// (particles) the `CandidateList::now` at which a particle has used up its share of the
    /// budget of one of its armed creases, m; ∞ once it fired, until its creases set it again.
    pub(crate) node_trigger: Vec<f64>,
    /// Particles that reached their hinge trigger at the last `fire` (of this round, or of
    /// its restart), each with tier bit 0 set (for [`collect_in_order`]).
    pub(crate) fired: Vec<(u32, u8)>,
    /// The creases of the particles in `fired`, each once, sorted.
    fired_creases: Vec<u32>,
    /// The creases a first pass evaluates.
    todo: Vec<u32>,
    /// (per `todo` entry) its closing event and its new trigger.
    found: Vec<(Option<Event>, Option<HingeTrigger>)>,
}

impl HingeTriggers {
    /// No crease armed, no particle's trigger set, for `model`.
    pub(crate) fn new(model: &Model) -> HingeTriggers {
        HingeTriggers {
            armed: vec![0; model.creases()],
            triggers: vec![HingeTrigger::default(); model.creases()],
            node_trigger: vec![f64::INFINITY; model.particles()],
            ..Default::default()
        }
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

    /// The `HingeTriggers::armed` code of a crease armed on side `near_zero`.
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

/// Signed distance of the tip l of crease c from the plane of its panel (i, j, k), positive on
/// the side the tip starts on for θ ∈ (0, π); and whether the panels face each other
/// (cos θ > 0).
pub(crate) fn hinge_gap(model: &Model, c: usize, x: &[Vector3<f64>]) -> (f64, bool) {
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
pub(crate) fn detect_hinges(
    model: &Model,
    cm: &ContactModel,
    x1: &[Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    events: &mut Vec<Event>,
) {
    let side = |c: usize| closing_side(theta0[c]);
    let gap_of = |c: usize, near_zero: bool| {
        let (gap, facing) = hinge_gap(model, c, x1);
        let crossed = if near_zero {
            gap < -cm.tolerance
        } else {
            gap > cm.tolerance
        };
        (gap, (crossed && facing).then_some(Event::Hinge(c as u32)))
    };
    if !cw.pass.all {
        let mut creases = std::mem::take(&mut cw.selection.crease_ids);
        collect(
            &cw.pass.dirty_list,
            &cm.creases_start,
            &cm.creases_of,
            &mut cw.selection.stamp,
            &mut creases,
        );
        creases.sort_unstable();
        let closed = |&c: &u32| side(c as usize).and_then(|near_zero| gap_of(c as usize, near_zero).1);
        events.extend(creases.iter().filter_map(closed));
        cw.selection.crease_ids = creases;
        return;
    }
    // Triggers need the travel the vertex–panel layer keeps.
    let triggered = cm.vertex_panel && !cw.exhaustive;
    let ContactWorkspace {
        hinges,
        selection,
        list,
        ..
    } = &mut *cw;
    let HingeTriggers {
        armed,
        triggers,
        node_trigger,
        fired: hinge_fired,
        fired_creases,
        todo,
        found,
    } = hinges;
    let Selection { bits, flags, .. } = selection;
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

/// The row of a closing hinge: the crease's dihedral θ (tracked from `theta0`), times the mean
/// distance L of the wing tips from the axis so the row is a length, must move back past 0 (or
/// 2π) by the angle that puts the nearer tip 2·tolerance on its side of the other panel. Its
/// gradient is app. B's ∂θ/∂x on all four particles: one row for the one constraint, where a
/// row per wing tip gives two nearly dependent rows that each remove only part of it.
/// Returns (particle, ∂g/∂x) and δ (m).
pub(crate) fn hinge_row(
    model: &Model,
    cm: &ContactModel,
    x: &[Vector3<f64>],
    theta0: &[f64],
    c: usize,
) -> ([(u32, Vector3<f64>); 4], f64) {
    let nodes = model.crease_nodes[c];
    let [xi, xj, xk, xl] = nodes.map(|p| x[p as usize]);
    let (raw, grad) = dihedral_and_gradient(&xi, &xj, &xk, &xl);
    let theta = unwrap_near(raw, theta0[c]);
    let (length, margin) = lever_and_margin(cm, [xi, xj, xk, xl]);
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

/// Which side a crease at the dihedral `theta` (rad) is within a quarter turn of closing on:
/// `Some(true)` near 0, `Some(false)` near 2π, `None` for neither.
pub(crate) fn closing_side(theta: f64) -> Option<bool> {
    let near_zero = theta < FRAC_PI_2;
    (near_zero || theta > TAU - FRAC_PI_2).then_some(near_zero)
}

/// A crease's hinge-layer lengths at its nodes [x_i, x_j, x_k, x_l]: the wing tips' mean lever
/// arm L about the hinge (m), and the angle from the closed side (rad) at which the nearer tip
/// is 2·tolerance from the other panel.
pub(crate) fn lever_and_margin(cm: &ContactModel, [xi, xj, xk, xl]: [Vector3<f64>; 4]) -> (f64, f64) {
    let axis = (xk - xj).normalize();
    let lever = |p: Vector3<f64>| (p - xj).cross(&axis).norm();
    let (li, ll) = (lever(xi), lever(xl));
    (0.5 * (li + ll), 2.0 * cm.tolerance / li.min(ll))
}

#[cfg(test)]
mod tests {
    use super::{gap_lipschitz, gap_of};
    use crate::contact::testing::Lcg;
    use nalgebra::Vector3;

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
}
