//! The scenes the physics tests build on (the diagnostics compile this same file, so a report
//! runs exactly the scenes the tests assert on).

use origami_fpm::model::ContactMode;
use origami_fpm::pattern::selection::{OneOrMany, TuckSelection};
use origami_fpm::scene::{CreaseGroup, PatternKind, PatternSpec, Scene};

/// Mass scaling of the paper's regime: makes Δt = 1e-3 s stable for the Ice-paper Resch
/// pattern (about 0.6 of the critical step), see `examples/resch-3-paper.toml`.
pub const PAPER_MASS_SCALING: f64 = 4.0e4;

/// The n-loop Resch pattern with the paper's Ice paper, physical masses, Δt = 5 µs, contact
/// off: the tests built on it check the model without contact (its symmetry, energy, curvature,
/// the paper's figures) in a fraction of the time; the `contact_*` tests turn it on.
pub fn resch(loops: u32) -> Scene {
    let mut s = Scene {
        pattern: PatternSpec {
            kind: PatternKind::Resch,
            loops: Some(loops),
            ..PatternSpec::default()
        },
        ..Scene::default()
    };
    s.solver.threads = 1;
    s.solver.dt = 5e-6.into();
    s.contact.mode = ContactMode::Off;
    s
}

/// The same in the paper's regime: Δt = 1e-3 s with masses scaled to make it stable.
pub fn resch_paper(loops: u32) -> Scene {
    let mut s = resch(loops);
    s.solver.dt = 1e-3.into();
    s.solver.mass_scaling = PAPER_MASS_SCALING.into();
    s.solver.sample_interval = 0.01;
    s
}

/// The simple fold of side 30 mm opened to `initial_deg`.
pub fn simple_fold(initial_deg: f64, neutral_deg: f64) -> Scene {
    let mut s = Scene {
        pattern: PatternSpec {
            kind: PatternKind::SimpleFold,
            loops: None,
            side: 0.03,
            initial_dihedral_deg: Some(initial_deg),
            opening_deg: None,
            path: None,
            start: None,
        },
        ..Scene::default()
    };
    s.creases.neutral_angle_deg = neutral_deg;
    s.solver.threads = 1;
    s.solver.dt = 5e-6.into();
    s
}

/// A crease group that locks the creases of the tucks on the axis AD (released at
/// `release_at`, s, if given).
pub fn axis_ad_lock(release_at: Option<f64>) -> CreaseGroup {
    CreaseGroup {
        select: TuckSelection {
            axis: Some(OneOrMany::One("AD".into())),
            ..TuckSelection::default()
        },
        lock: true,
        release_at,
        ..CreaseGroup::default()
    }
}
