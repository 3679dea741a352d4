//! Empty: Cargo needs a lib or bin target in every package; the benchmarks are `step.rs` and
//! `mcap.rs` (`cargo bench --bench step`).
