//! When loops run on the rayon pool, and how work is split: fixed chunks, so the split never
//! depends on the thread count and every result is bitwise the same on any number of threads.

/// Elements (or particles) per work item of the force and particle loops.
pub(crate) const CHUNK: usize = 128;

/// Fewest items (particles, creases, pairs) a task of contact's parallel per-item passes takes.
pub(crate) const ITEMS_PER_TASK: usize = 256;

/// Whether the loops over a model of `elements` bars and creases run on the rayon pool: more
/// than one thread, and enough elements that a parallel loop pays for its start.
pub(crate) fn worth_it(elements: usize) -> bool {
    rayon::current_num_threads() > 1 && elements >= 4 * CHUNK
}
