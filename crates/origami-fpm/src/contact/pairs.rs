//! Vertex–panel and edge–edge pairs: which candidates a pass checks, and each check, cheapest
//! bounds first (the reaches, the distance bound less the relative motion, the separating
//! plane, the distances at the ends of the step) before the swept event search
//! (`sweep_event`). What a round's first pass finds clear is remembered as a clearance, which
//! lets later passes of the round skip the pair.

use super::broad_phase::CandidateList;
use super::events::{edge_depth, pair_depth, Event};
use super::narrow_phase::{relative_motion, EdgeSweep, Sweep, Swept};
use super::probe::{count, Count};
use super::round::{Pass, Round};
use super::sweep_event::pair_event;
use super::visit::{check_all, collect, on_pool, Selection};
use super::workspace::ContactWorkspace;
use crate::model::{ContactModel, Model};
use nalgebra::Vector3;

/// What the check of one vertex–panel or edge–edge pair in a pass found.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Checked {
    /// A lower bound on the pair's distance at the start of the step (m) to take as its new
    /// `broad_phase::Bound` (which lowers its particles' triggers), if the pass re-takes it.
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

/// What a round's first pass learnt about each pair it visited and found clear: how far the
/// corrections of its four particles may move them (summed, m) before the pair can become an
/// event. Later passes of the round skip such a pair without computing anything.
///
/// Each bound of the first pass (distance at the build less the reaches, distance bound less
/// the relative motion, the separating plane's separation, the distances at the ends of the
/// step) is 1-Lipschitz in the particles' end positions (the only ones corrections move), so
/// a correction of |δ| at a particle shrinks it by at most |δ|.
#[derive(Clone, Debug, Default)]
pub(crate) struct Clearances {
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
    /// `tier`, after corrections that moved each particle by `corrected` (m): its clearance
    /// from the round's first pass holds, or (unless `exact`: visiting exhaustively, or a
    /// resting pair, which is not part of the triggers) the triggers' slack does.
    fn later_pass_skips(
        &self,
        (k, r): (usize, u32),
        (ps, tier): ([usize; 4], u8),
        list: &CandidateList,
        corrected: &[f64],
        exact: bool,
    ) -> bool {
        let moved = ps.iter().map(|&p| corrected[p]).sum();
        self.holds(k, r, moved) || (!exact && list.slack(ps, tier) > moved)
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
pub(crate) fn detect_pairs(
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
        pass,
        round,
        selection,
        rest_wakes,
        ..
    } = cw;
    let Pass { all, dirty_list, .. } = pass;
    let Round {
        number: round,
        corrected,
        clear,
        ..
    } = round;
    let Selection {
        ids,
        edge_ids,
        stamp,
        checked,
        woken,
        merged,
        ..
    } = selection;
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
        list.wake(edges, (x0, x1), holds, woken, |k, c| clear.set(k, round, c));
        *rest_wakes += woken.len() as u64;
        if !woken.is_empty() {
            merge_sorted(ids, woken, merged);
            std::mem::swap(ids, merged);
        }
    }
    if all {
        let layer = if edges {
            Count::FirstPassEdgeEdge
        } else {
            Count::FirstPassVertexPanel
        };
        count(layer, ids.len());
    }
    let rest = (all && !exhaustive).then_some(cm.thickness + 2.0 * list.far_share);
    let check = |list: &CandidateList, k: usize| check_candidate(model, cm, (x0, x1), list, k, (all, edges, rest));
    let mut record = |list: &mut CandidateList, clear: &mut Clearances, k: usize, found: Checked| {
        if let Some(d) = found.refer {
            let ps = list.pair(edges, k).2;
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
            let (ps, tier) = (list.pair(edges, k).2, list.tier(edges, k as u32));
            // (A resting pair adds nothing to the triggers: only its clearance can skip it.)
            let exact = exhaustive || list.is_resting(edges, k as u32);
            if clear.later_pass_skips((k, round), (ps, tier), list, corrected, exact) {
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
    count(Count::Checks, 1);
    let near = cm.thickness;
    let (distance, bound, ps) = list.pair(edges, k);
    let [p0, p1, p2, p3] = ps;
    let lower = bound.now(list.travel_of(ps));
    let reach = &list.reach;
    let far = if edges {
        reach[p0].max(reach[p1]) + reach[p2].max(reach[p3])
    } else {
        reach[p0] + reach[p1].max(reach[p2]).max(reach[p3])
    };
    if distance > far + near {
        count(Count::ReachClear, 1);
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
        count(Count::TravelClear, 1);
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
        count(Count::PlaneClear, 1);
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
        count(Count::EndsClear, 1);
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
pub(crate) fn separation<const N: usize, const M: usize>(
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

/// The unit vector along `r`, the separation of two features at the start of a step (length
/// `d`, m); none for features that start in touch (the invariant h apart was broken).
fn start_direction(r: Vector3<f64>, d: f64) -> Option<Vector3<f64>> {
    (d > 0.0).then(|| r / d).filter(|n| n.iter().all(|c| c.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::separation;
    use crate::contact::narrow_phase::{EdgeSweep, Sweep, Swept};
    use crate::contact::testing::Lcg;
    use nalgebra::Vector3;

    /// The least distance of a sweep over 2001 sampled times.
    fn sampled_least(distance: impl Fn(f64) -> f64) -> f64 {
        (0..=2000)
            .map(|i| distance(i as f64 / 2000.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// The least separation along the start direction is at most the least distance over the
    /// step (sampled), and equals the start distance for features at rest.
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
