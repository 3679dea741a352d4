//! Shared pieces of the diagnostic programs in `src/bin/` (run with
//! `cargo run --release -p origami-fpm-diagnostics --bin NAME -- ARGS`): a bit-pattern hash
//! (`state-hash`), the physics tests' scene builders and independent penetration check
//! (`contact-matrix`, `penetration-count`, `implicit-matrix`), and the CLI's header line of a
//! results page (`implicit-matrix`).
//!
//! The programs: `state-hash` (bitwise comparisons of builds), `contact-matrix` (penetrations
//! and contact costs of Resch runs), `symmetric-projection` (a run on and off the D3-symmetric
//! states), `memory-check` (the memory estimate against the measured peak),
//! `penetration-count` (the independent check on a run's frames) and `implicit-matrix` (the
//! implicit method against the explicit one, each to rest: docs/results/implicit.md).

// The physics tests' own files, compiled here too: the reports run the tests' scenes and
// measure penetrations with the tests' independent check and its observer.
#[path = "../../../tests/physics/support/observers.rs"]
pub mod observers;
#[path = "../../../tests/physics/support/penetration.rs"]
pub mod penetration;
#[path = "../../../tests/physics/support/scenes.rs"]
pub mod scenes;

// The CLI's own file: a results page names its command, date, commit and machine the same way
// as the CLI's studies do.
#[path = "../../origami-fpm-cli/src/provenance.rs"]
pub mod provenance;

/// FNV-1a, 64 bits: a hash of exact bit patterns, for "bitwise the same" checks.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Hashes the 8 bytes of `bits`.
    pub fn add(&mut self, bits: u64) {
        for b in bits.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Hashes the bit patterns of `values`.
    pub fn floats<'a>(&mut self, values: impl IntoIterator<Item = &'a f64>) {
        for v in values {
            self.add(v.to_bits());
        }
    }
}
