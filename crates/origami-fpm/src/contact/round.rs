//! A round of contact resolution: detection passes over the step's sweep, each followed by
//! the solve of its events and their re-linearisations, until no event is left; when the
//! passes run out, rounds of rigid impact zones. What a round and its passes keep between
//! passes is here too.

use super::broad_phase::CandidateList;
use super::events::{apply, depth, event_key, event_particles, Event};
use super::hinge::detect_hinges;
use super::pairs::{detect_pairs, Clearances};
use super::probe::{Clock, Phase};
use super::solve::Mobility;
use super::workspace::ContactWorkspace;
use crate::model::{ContactModel, Model};
use nalgebra::Vector3;

/// Re-linearisations of a pass's events before the next detection pass.
const REFINE: usize = 4;

/// Most detection–correction passes of a round solved with a mobility (rigid bars) before
/// the impact zones.
const CONSTRAINED_PASSES: usize = 20;

/// Most rounds of impact-zone merging after the passes ran out (each round that finds events
/// merges zones, so the particles bound it; this only bounds a pathological step).
const MAX_ZONE_ROUNDS: usize = 200;

/// Per-step contact figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct StepContact {
    /// Events found in the first pass (pairs closer than the thickness, closing hinges); those
    /// a restarted round finds after an in-step list rebuild are not counted.
    pub(crate) events: u32,
    /// Deepest penetration left after the correction, m (0 unless the impact zones could not
    /// remove it either).
    pub(crate) residual: f64,
    /// Detection passes run (impact-zone rounds included).
    pub(crate) passes: u32,
    /// Impact-zone rounds run (0 unless the passes ran out).
    pub(crate) zone_rounds: u32,
}

/// What the current detection pass re-checks.
#[derive(Clone, Debug, Default)]
pub(crate) struct Pass {
    /// Whether this pass checks every pair the triggers fired (the first pass of a round).
    pub(crate) all: bool,
    /// (particles) moved by the last pass's corrections: later passes re-check only pairs
    /// that involve one.
    pub(crate) dirty: Vec<bool>,
    /// Particles flagged in `dirty`.
    pub(crate) dirty_list: Vec<u32>,
    /// Particles moved by the corrections of the current pass.
    pub(crate) moved_now: Vec<u32>,
}

impl Pass {
    /// No particle dirty, for `model`.
    pub(crate) fn new(model: &Model) -> Pass {
        Pass {
            dirty: vec![false; model.particles()],
            ..Default::default()
        }
    }

    /// Starts a detection pass: the first of a step checks every pair, later ones only the
    /// pairs with a particle the previous pass moved.
    fn start(&mut self, first: bool) {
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

    /// Leaves no particle dirty (the end of a round).
    fn clear_dirty(&mut self) {
        self.start(true);
    }
}

/// What the current round keeps across its passes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Round {
    /// Rounds of detection begun (a step has one, more with rigid bars).
    pub(crate) number: u32,
    /// (particles) how far this round's corrections moved each particle, summed, m.
    pub(crate) corrected: Vec<f64>,
    /// Particles with a nonzero `corrected`.
    pub(crate) corrected_list: Vec<u32>,
    /// Vertex–panel and edge–edge pairs found clear in this round's first pass.
    pub(crate) clear: [Clearances; 2],
    /// With a mobility (rigid bars): the events the last pass of this round solved, which the
    /// next pass's solves keep as inequalities. The bars couple every particle, so a pass that
    /// corrected only its own events would break the last pass's again, and the passes would
    /// alternate between the two sets until they ran out. Only the last pass's events are kept:
    /// keeping every earlier pass's makes each solve several times larger (docs/design/decisions.md,
    /// "Rigid bars with contact").
    pub(crate) kept: Vec<Event>,
    /// The keys (`event_key`) of this pass's events, sorted.
    pub(crate) current: Vec<(u8, u32)>,
}

impl Round {
    /// No particle corrected, for `model`.
    pub(crate) fn new(model: &Model) -> Round {
        Round {
            corrected: vec![0.0; model.particles()],
            ..Default::default()
        }
    }

    /// Starts a round of detection: no pair is known clear, no particle corrected.
    fn start(&mut self) {
        self.number = self.number.wrapping_add(1);
        self.kept.clear();
        for &p in &self.corrected_list {
            self.corrected[p as usize] = 0.0;
        }
        self.corrected_list.clear();
    }
}

/// Removes every penetration from the predicted positions `x1` (step n+1) of a step that
/// starts at `x0` (step n), where `theta0` are the crease angles at `x0`: one round of
/// detection and correction on the sweep x0 → `x1`, between [`ContactWorkspace::begin`] and
/// [`ContactWorkspace::finish`] of the step. A step may run
/// several rounds when something else moves `x1` between them (the rigid-bar projection): each
/// round sees the step's whole sweep, and the contact forces add up in `impulse`.
pub(crate) fn resolve_round(
    model: &Model,
    cm: &ContactModel,
    x0: &[Vector3<f64>],
    x1: &mut [Vector3<f64>],
    theta0: &[f64],
    cw: &mut ContactWorkspace,
    mut mobility: Option<&mut dyn Mobility>,
) -> StepContact {
    let mut clock = Clock::start();
    let mut built = false;
    if cm.vertex_panel {
        built = cw.list.maintain(model, cm, x0, x1);
        clock.lap(Phase::Build);
        cw.fire();
        clock.lap(Phase::Select);
    }
    cw.round.start();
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
        cw.pass.start(pass == 0 || restart);
        let mut events = std::mem::take(&mut cw.events);
        events.clear();
        if cm.hinge {
            detect_hinges(model, cm, x1, theta0, cw, &mut events);
            clock.lap(Phase::Hinges);
        }
        if cm.vertex_panel {
            detect_pairs(model, cm, (x0, x1), cw, &mut events, false);
            detect_pairs(model, cm, (x0, x1), cw, &mut events, true);
            clock.lap(Phase::Pairs);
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
                clock.lap(Phase::Events);
                break;
            }
            restart = cm.vertex_panel && cw.rebuild_if_overreached(model, cm, x0, x1, &mut built);
            clock.lap(Phase::Events);
            continue;
        }
        let constrained = mobility.is_some();
        if constrained {
            cw.round.current.clear();
            cw.round.current.extend(cw.events.iter().map(event_key));
            cw.round.current.sort_unstable();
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
            cw.round.kept.clear();
            let ContactWorkspace { round, events, .. } = &mut *cw;
            round.kept.extend_from_slice(events);
        }
        clock.lap(Phase::Events);
        restart = cm.vertex_panel && cw.rebuild_if_overreached(model, cm, x0, x1, &mut built);
        clock.lap(Phase::Build);
    }
    cw.zones.clear();
    cw.pass.clear_dirty();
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
                self.round.corrected[p] > limit
            } else {
                self.list.reach[p] > limit
            }
        };
        if !self.round.corrected_list.iter().any(over) {
            return false;
        }
        self.list.rebuild(model, cm, x0, x1);
        self.fire();
        self.round.start();
        *built = true;
        true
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
