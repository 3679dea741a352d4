//! Physics and spec tests of the origami-fpm core; each asserts a number from physics or from
//! the spec. Run optimized: `cargo test --release`.

mod common;
mod contact;
mod crease_groups;
mod curvature;
mod determinism;
mod dihedral_gradient;
mod energy_balance;
mod extremes;
mod fig5_study;
mod fold;
mod intersection;
mod knobs;
mod resch_geometry;
mod scene_validation;
mod simple_fold;
mod symmetry;
