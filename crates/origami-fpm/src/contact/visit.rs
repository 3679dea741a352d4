//! What a pass visits: the candidates and creases of the particles that reached a trigger (a
//! round's first pass) or that the last pass moved (later passes), each once and in a fixed
//! order, and the checks of those items, on the rayon pool when they are many.

use super::broad_phase::{self, TIERS};
use super::pairs::Checked;
use super::workspace::ContactWorkspace;
use crate::parallel::ITEMS_PER_TASK;

/// The candidates and creases a pass visits, and the buffers that select them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Selection {
    /// Particles that reached a trigger this step, with the tiers they reached (bit t: tier t,
    /// `broad_phase::TIERS`).
    pub(crate) fired: Vec<(u32, u8)>,
    /// Candidate ids to check in this pass: in the first pass of a round the vertex–panel ones
    /// of the particles that reached their trigger (sorted; the edge–edge ones are in
    /// `edge_ids`), in later ones those of the particles the last pass moved.
    pub(crate) ids: Vec<u32>,
    /// Edge–edge candidate ids of the particles that reached their trigger, sorted.
    pub(crate) edge_ids: Vec<u32>,
    /// Creases to check in a later pass (those of the particles the last pass moved), sorted.
    pub(crate) crease_ids: Vec<u32>,
    /// Generation stamps per candidate id, to collect each once (`collect`).
    pub(crate) stamp: (u32, Vec<u32>),
    /// (⌈candidates/64⌉ or ⌈creases/64⌉) a bit per candidate id (or crease), to collect the
    /// first pass's candidates (and the fired particles' creases) in order
    /// (`collect_in_order`).
    pub(crate) bits: Vec<u64>,
    /// (particles or creases) a flag byte per particle (what `fire` found) or crease (whether
    /// a first pass evaluates it).
    pub(crate) flags: Vec<u8>,
    /// The resting pairs a first pass found no longer held by their planes.
    pub(crate) woken: Vec<u32>,
    /// The pairs a first pass checks, with the woken ones merged in.
    pub(crate) merged: Vec<u32>,
    /// (per candidate a first pass checks on the pool) what its check found.
    pub(crate) checked: Vec<Checked>,
}

impl ContactWorkspace {
    /// The particles whose travel over the step to the prediction (`CandidateList::now`, set
    /// with the reaches) reaches a trigger, and their candidates of the tiers reached, in id
    /// order (the order of the full list, so the events of a pass come in the same order
    /// whichever pairs the triggers leave out; resting pairs are not among them). Those
    /// triggers are reset; the first pass lowers them again from every pair it visits and does
    /// not put to rest.
    pub(crate) fn fire(&mut self) {
        let list = &mut self.list;
        self.selection.fired.clear();
        self.hinges.fired.clear();
        let all = self.exhaustive;
        // (Plain scans, a flag byte per particle that the compiler vectorises, read back eight
        // at a time: a comparison per particle and tier costs less than a parallel loop's
        // start.) Bit t: trigger tier t reached; bit `HINGE`: the hinge trigger.
        const HINGE: u8 = 1 << 7;
        const TIER_BITS: u8 = (1 << TIERS) - 1;
        let flags = &mut self.selection.flags;
        flags.clear();
        let hinge = |(&now, &hinge): (&f64, &f64)| ((now >= hinge) as u8) << 7;
        flags.extend(list.now.iter().zip(&self.hinges.node_trigger).map(hinge));
        debug_assert!(flags.len() == list.now.len());
        for (tier, trigger) in list.trigger.iter().enumerate() {
            for ((f, &now), &trigger) in flags.iter_mut().zip(&list.now).zip(trigger) {
                *f |= ((all || now >= trigger) as u8) << tier;
            }
        }
        let (fired, hinge_fired) = (&mut self.selection.fired, &mut self.hinges.fired);
        for_flagged(&self.selection.flags, |p, flag| {
            if flag & TIER_BITS != 0 {
                fired.push((p, flag & TIER_BITS));
            }
            if flag & HINGE != 0 {
                hinge_fired.push((p, 1));
            }
        });
        for &(p, tiers) in &self.selection.fired {
            for (tier, trigger) in list.trigger.iter_mut().enumerate() {
                if tiers >> tier & 1 == 1 {
                    trigger[p as usize] = f64::INFINITY;
                }
            }
        }
        let list = &self.list;
        // (Resting pairs are tested against their planes instead: their tier byte, `RESTING`,
        // is no tier's bit.)
        let [vf_tier, ee_tier] = &list.tier;
        let vf_csr = (&list.vf_start[..], &list.vf_of[..], vf_tier.len(), |k| {
            vf_tier[k as usize]
        });
        let selection = &mut self.selection;
        collect_in_order(&selection.fired, vf_csr, &mut selection.bits, &mut selection.ids);
        let ee_csr = (&list.ee_start[..], &list.ee_of[..], ee_tier.len(), |k| {
            ee_tier[k as usize]
        });
        collect_in_order(&selection.fired, ee_csr, &mut selection.bits, &mut selection.edge_ids);
    }
}

/// The candidates (CSR `start`, `of`, `count` of them; `tier` gives a candidate's tier, or
/// `RESTING`) of the tiers each of the `particles` reached (a bit per tier), each once, in id
/// order (a bit per candidate, read back word by word).
pub(crate) fn collect_in_order(
    particles: &[(u32, u8)],
    (start, of, count, tier): (&[u32], &[u32], usize, impl Fn(u32) -> u8),
    bits: &mut Vec<u64>,
    ids: &mut Vec<u32>,
) {
    bits.clear();
    bits.resize(count.div_ceil(64), 0);
    for &(p, tiers) in particles {
        for &k in &of[start[p as usize] as usize..start[p as usize + 1] as usize] {
            // (`u32` shifts: `RESTING` is above every tier's bit.)
            if (tiers as u32) >> tier(k) & 1 == 1 {
                broad_phase::set_bit(bits, k as usize, true);
            }
        }
    }
    ids.clear();
    for (w, &word) in bits.iter().enumerate() {
        let mut word = word;
        while word != 0 {
            ids.push((w * 64) as u32 + word.trailing_zeros());
            word &= word - 1;
        }
    }
}

/// Calls `f(i, flag)` for every nonzero `flags[i]`, in increasing i, skipping eight zero
/// flags at a time.
pub(crate) fn for_flagged(flags: &[u8], mut f: impl FnMut(u32, u8)) {
    let mut chunks = flags.chunks_exact(8);
    for (w, chunk) in chunks.by_ref().enumerate() {
        if u64::from_ne_bytes(chunk.try_into().expect("a chunk of eight")) != 0 {
            for (i, &flag) in chunk.iter().enumerate() {
                if flag != 0 {
                    f((8 * w + i) as u32, flag);
                }
            }
        }
    }
    let rest = flags.len() / 8 * 8;
    for (i, &flag) in chunks.remainder().iter().enumerate() {
        if flag != 0 {
            f((rest + i) as u32, flag);
        }
    }
}

/// The candidates of the dirty particles, each once, in the order of the dirty list (first
/// touch, which is deterministic); a later pass re-checks only them.
pub(crate) fn collect(dirty: &[u32], start: &[u32], of: &[u32], stamp: &mut (u32, Vec<u32>), ids: &mut Vec<u32>) {
    ids.clear();
    stamp.0 = stamp.0.wrapping_add(1);
    if stamp.0 == 0 {
        // (After 2³² collections: unused entries hold 0, so start the generations afresh.)
        stamp.1.fill(0);
        stamp.0 = 1;
    }
    if stamp.1.len() < of.len() {
        stamp.1.resize(of.len(), 0);
    }
    for &p in dirty {
        for &k in &of[start[p as usize] as usize..start[p as usize + 1] as usize] {
            if stamp.1[k as usize] != stamp.0 {
                stamp.1[k as usize] = stamp.0;
                ids.push(k);
            }
        }
    }
}

/// Whether `items` checks of a model that runs in parallel (`parallel`) are worth the pool.
pub(crate) fn on_pool(parallel: bool, items: usize) -> bool {
    parallel && items >= 2 * ITEMS_PER_TASK
}

/// `check` of every item of `ids`, in their order, into `out`: on the rayon pool when
/// [`on_pool`] (each item's check reads only shared data, so the results are the same on any
/// number of threads), else in a plain loop.
pub(crate) fn check_all<T: Send>(
    ids: &[u32],
    parallel: bool,
    out: &mut Vec<T>,
    check: impl Fn(&u32) -> T + Sync + Send,
) {
    out.clear();
    if on_pool(parallel, ids.len()) {
        use rayon::prelude::*;
        let items = ids.par_iter().with_min_len(ITEMS_PER_TASK);
        items.map(check).collect_into_vec(out);
    } else {
        out.extend(ids.iter().map(check));
    }
}
