//! Nothing: the benchmarks are `step.rs` and `mcap.rs` (`cargo bench --bench step`).
