//! The check of a design: the scene it writes (the base scene plus one crease group per
//! variable), unfolded in full from the folded state by the base scene's own solver, and
//! compared with the rest shape the optimisation reached by continuation.

use super::objective::{Fit, Objective};
use super::variables::Variables;
use crate::analysis::{crease_angles, stiffness};
use crate::error::Result;
use crate::pattern::selection::TuckSelection;
use crate::pattern::CreaseKind;
use crate::scene::{CreaseGroup, Scene};
use crate::session::{simulate, Request, Simulation};
use crate::state::State;

/// Two rest shapes are the same equilibrium when no Y dihedral differs by more than this, °.
pub const SAME_EQUILIBRIUM_DEG: f64 = 0.5;

/// The runnable scene of a program: `base` with one `[[crease_group]]` per variable (its
/// tucks by id and its neutral angle, degrees, rounded to 1e-9°), after the base's own groups.
pub fn designed_scene(base: &Scene, vars: &Variables, angles: &[f64]) -> Scene {
    let mut scene = base.clone();
    for (tucks, &a) in vars.tucks.iter().zip(angles) {
        scene.crease_group.push(CreaseGroup {
            select: TuckSelection {
                tucks: Some(tucks.clone()),
                ..Default::default()
            },
            neutral_angle_deg: Some((a.to_degrees() * 1e9).round() / 1e9),
            ..Default::default()
        });
    }
    scene
}

/// The verified unfolding of a design.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Verification {
    /// RMS distance of its axis points to the target after alignment, m.
    pub rms_m: f64,
    /// `rms_m` over the pattern radius.
    pub rms_relative: f64,
    /// The top surface's corrugation about the aligned target, m ([`super::objective::Fit`]).
    pub corrugation_m: f64,
    /// Largest difference of a Y dihedral from the continuation's rest shape, degrees.
    pub max_y_diff_deg: f64,
    /// Whether the unfolding reached the continuation's equilibrium (every Y dihedral within
    /// [`SAME_EQUILIBRIUM_DEG`]); false means the result depends on the path.
    pub same_equilibrium: bool,
    /// How the unfolding ended: `"rest"` or `"t_end"` (not at rest: raise `solver.t_end`).
    pub stop: String,
    /// Whether its end state is a minimum of the energy (the tangent stiffness's lowest
    /// eigenvalue, rigid-body modes removed, is not negative).
    pub stable: Option<bool>,
    /// That eigenvalue, N/m.
    pub min_eigenvalue: Option<f64>,
    /// Wall time of the unfolding, s.
    pub wall_time_s: f64,
}

/// Unfolds `scene` (a [`designed_scene`]) in full, with what `request` asks of the run, and
/// compares it with `continuation` (the rest state the optimisation reached, on the same
/// pattern) through `objective`.
pub fn verify(
    scene: &Scene,
    objective: &mut Objective,
    continuation: &State,
    request: Request,
) -> Result<(Verification, Simulation, Fit)> {
    let model = crate::compile(scene)?;
    let sim = simulate(scene, &model, request)?.check()?;
    let fit = objective.fit(&sim.state.position, true);
    let end = crease_angles(&model, &sim.state);
    let max_y_diff_deg = (0..model.creases())
        .filter(|&c| model.crease_kind[c] == CreaseKind::Y)
        .map(|c| (end[c] - continuation.crease_theta[c]).abs().to_degrees())
        .fold(0.0, f64::max);
    let (stable, min_eigenvalue) = match &sim.report.rest {
        Some(r) => (Some(r.stable), Some(r.min_eigenvalue)),
        None if model.elastic_bars() => match stiffness::stability(&model, &sim.state) {
            Ok(s) => (Some(s.stable), Some(s.min_eigenvalue)),
            Err(_) => (None, None),
        },
        None => (None, None),
    };
    let verification = Verification {
        rms_m: fit.rms_m,
        rms_relative: fit.rms_relative,
        corrugation_m: fit.corrugation_m,
        max_y_diff_deg,
        same_equilibrium: max_y_diff_deg <= SAME_EQUILIBRIUM_DEG,
        stop: sim.report.stop_reason.name().to_string(),
        stable,
        min_eigenvalue,
        wall_time_s: sim.report.wall_time_s,
    };
    Ok((verification, sim, fit))
}
