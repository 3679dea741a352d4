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
//! The response (`response`) is eqs. (6)–(9): a virtual particle l″ on the panel (or edge)
//! at the contact point, and the force pair that moves the features h apart in this step; a
//! closing hinge is one row on its dihedral (`hinge_row`). All
//! events of a pass are corrected together (`solve`: conjugate gradients on the coupled rows
//! with an active set, order-independent), and detection and correction repeat until no event
//! is left. So a vertex touching several panels, a panel touched by several vertices, and a
//! vertex wedged between closing panels are handled by the same solve. A step whose passes run
//! out falls back on rigid impact zones (`impact_zones`), which leave no penetration.
//!
//! The files, each one job:
//! * `workspace`: the solver's state between steps and the buffers its passes reuse
//!   ([`ContactWorkspace`]), the step's `begin` and `finish`, and the moves of a solve;
//! * `round`: the round loop (`resolve_round`) and what a round and its passes keep;
//! * `visit`: which candidates and creases a pass visits (`fire`, `collect`), and their
//!   checks on the pool;
//! * `hinge`: the hinge layer (gaps, triggers, rows);
//! * `pairs`: the vertex–panel and edge–edge checks, cheapest bounds first, and their
//!   clearances; `sweep_event`: the swept event search of a pair those bounds left;
//! * `events`: the events, their depths and their rows;
//! * [`broad_phase`], [`narrow_phase`], `response`, `solve`, `impact_zones`: the candidate
//!   lists, the swept geometry, eqs. (6)–(9), the coupled solve, the fail-safe;
//! * `gaps`: the pairs' and closing hinges' gaps linearised at a step's start, on which the
//!   implicit method puts its penalty (docs/design/implicit.md, "Contact");
//! * [`probe`]: counters and phase timers of the passes, compiled in only for the
//!   contact-cost study (the `contact-probe` feature).

pub mod broad_phase;
pub(crate) mod impact_zones;
pub mod narrow_phase;
pub mod probe;
pub(crate) mod response;
pub(crate) mod solve;

mod events;
pub(crate) mod gaps;
mod hinge;
mod pairs;
mod round;
mod sweep_event;
#[cfg(test)]
mod testing;
mod visit;
mod workspace;

pub(crate) use round::{resolve_round, StepContact};
pub use workspace::ContactWorkspace;
