//! Physics and spec tests of the origami-fpm core; each asserts a number from physics or from
//! the spec. Run optimized: `cargo test --release -p origami-fpm --test physics`. The files are
//! named by the behaviour they protect; their shared scene builders, observers and the
//! independent penetration check are in `support/`.

mod support;

// The pattern and its geometry.
mod dihedral_gradient;
mod element_hessians;
mod element_kernels;
mod pattern_geometry;

// Dynamics without contact.
mod energy_balance;
mod implicit;
mod rest_stability;
mod simple_fold_analytic;
mod thread_parity;

// Contact.
mod contact_events;
mod contact_pairs;
mod contact_release;
mod contact_rigid;
mod contact_unfolding;

// Scene features: crease groups, locks and supports; the FOLD format; the speed–accuracy knobs
// and their extremes; scene validation and its memory estimate.
mod extremes;
mod fold_format;
mod knobs;
mod locks_and_groups;
mod memory_estimate;
mod scene_validation;

// Inverse design: adjoint gradients and planted targets.
mod design;

// The paper's results: shapes, symmetry, curvature, Fig. 5.
mod curvature;
mod d3_symmetry;
mod paper_fig5;

// Inverse design: target surfaces and the rigid alignment.
mod design_targets;
