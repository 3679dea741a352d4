//! Tells the benchmarks which API the core they are built against has, so that the same
//! benches/ folder builds against an older commit for `make bench BASELINE=<commit>`: a core
//! without the top-level `compile()` builds its model with `Model::build` and keeps the contact
//! mode, the workspace and the bar mode in other modules (`cfg(model_build)`, see `api.rs`).

use std::path::Path;

fn main() {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/origami-fpm/src/lib.rs");
    println!("cargo::rerun-if-changed={}", lib.display());
    println!("cargo::rustc-check-cfg=cfg(model_build)");
    let source = std::fs::read_to_string(&lib).unwrap_or_default();
    if !source.contains("pub use compile::compile") {
        println!("cargo::rustc-cfg=model_build");
    }
}
