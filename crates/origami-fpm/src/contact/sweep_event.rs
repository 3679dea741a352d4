//! The event search of a swept pair that the cheaper bounds of its check did not clear: the
//! first moment it comes closer than h (conservative advancement), the moment its features
//! pass through each other while coplanar, or its end closer than h.

use super::events::Event;
use super::narrow_phase::{self, Swept};
use nalgebra::Vector3;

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
/// its end is checked: pairs resting h apart and sliding by many h, common in folded stacks,
/// would otherwise spend the advance's iterations for nothing.
pub(crate) fn pair_event<S: Swept>(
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

#[cfg(test)]
mod tests {
    use super::pair_event;
    use crate::contact::events::Event;
    use crate::contact::narrow_phase::{Sweep, Swept};
    use nalgebra::Vector3;
    use std::cell::Cell;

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
}
