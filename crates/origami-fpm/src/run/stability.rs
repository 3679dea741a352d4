//! The checks that stop a run before it produces non-finite or unphysical numbers: every
//! step (positions, rigid bars) and every sample (energies, bar strains).

use crate::analysis::energy::EnergySample;
use crate::error::{count, Instability};
use crate::integrator::{critical_dt, Workspace};
use crate::model::Model;
use crate::state::State;

/// An [`Instability`] at the current step of `state`.
pub(super) fn unstable(model: &Model, state: &State, element: String, what: String) -> Instability {
    let dt = model.opt.dt;
    Instability {
        step: state.step,
        time: state.time,
        element,
        what,
        suggested_dt: (model.opt.dt_safety * critical_dt(model).value).min(0.5 * dt),
    }
}

/// Steps in a row that contact with rigid bars may end with the bars strained before the run
/// stops: an isolated one is removed by the next projection, but where the bars cannot make
/// room for a contact (flat-folded stacks) every step ends so, each costing its full rounds
/// while the energy balance drifts; the error says to use elastic bars there.
const CONTACT_STRAINED_STEPS: u32 = 10;

/// Checked every step: the implicit step converged, positions finite, rigid bars converged,
/// and contact with rigid bars not leaving them strained step after step.
pub(super) fn step_failure(model: &Model, state: &State, ws: &Workspace) -> Option<Instability> {
    if let Some(why) = ws.implicit_failure() {
        return Some(Instability {
            step: state.step,
            time: state.time,
            element: "the implicit step".into(),
            what: format!(
                "{why} at the smallest step solver.dt = {:.3e} s: lower solver.dt, raise solver.newton_max_iterations, \
                 or use solver.method = \"explicit\"",
                model.opt.dt
            ),
            suggested_dt: 0.5 * model.opt.dt,
        });
    }
    if let Some(p) = state.position.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
        return Some(unstable(
            model,
            state,
            format!("particle {p}"),
            "position is not finite".into(),
        ));
    }
    if let Some((n, strain, bar)) = ws.rigid.as_ref().map(|r| r.contact_strained_run) {
        if n >= CONTACT_STRAINED_STEPS {
            return Some(unstable(
                model,
                state,
                format!("bar {bar}"),
                format!(
                    "contact with rigid bars left the bars strained in {n} steps in a row (relative length error {strain:.2e} > \
                     solver.rigid_tolerance {:.1e}): the bars cannot make room for the contact, as near flat-folded stacks; \
                     use solver.bars = \"elastic\" there (or contact.mode = \"off\", if panels may pass through each other)",
                    model.opt.rigid_tolerance
                ),
            ));
        }
    }
    match ws.projection {
        Some(pr) if !pr.converged => Some(unstable(
            model,
            state,
            format!("bar {}", pr.worst_bar),
            format!(
                "rigid bars did not converge in {} (relative length error {:.2e} > solver.rigid_tolerance {:.1e}; \
                 raise solver.rigid_max_iterations or lower dt)",
                count(pr.iterations.into(), "iteration", "iterations"),
                pr.worst_strain,
                model.opt.rigid_tolerance
            ),
        )),
        _ => None,
    }
}

/// Checked at every sample: energies finite, energy not growing beyond what was put in (`input`,
/// J; growth below `rounding`, J, is ignored), bar strains within bound.
pub(super) fn sample_failure(
    model: &Model,
    state: &State,
    sample: &EnergySample,
    (input, rounding): (f64, f64),
    (bar, strain): (usize, f64),
) -> Option<Instability> {
    let fastest = || {
        let p = (0..model.particles())
            .max_by(|&a, &b| {
                let e = |p: usize| model.particle_mass[p] * state.velocity[p].norm_squared();
                e(a).total_cmp(&e(b))
            })
            .unwrap_or(0);
        format!("particle {p}")
    };
    let energies = [
        sample.remaining,
        sample.strain,
        sample.kinetic,
        sample.damping,
        sample.contact,
        sample.numerical,
    ];
    if !energies.iter().all(|e| e.is_finite()) {
        return Some(unstable(model, state, fastest(), "an energy term is not finite".into()));
    }
    let accounted =
        sample.remaining + sample.strain + sample.kinetic + sample.damping + sample.contact + sample.numerical;
    let growth = accounted - input - sample.actuation;
    if growth > (model.opt.max_energy_growth * (input + sample.actuation.max(0.0))).max(rounding) {
        return Some(unstable(
            model,
            state,
            fastest(),
            format!(
                "energy grew by {:.2e} J beyond the {:.3e} J put in (bound solver.max_energy_growth = {})",
                growth,
                input + sample.actuation,
                model.opt.max_energy_growth
            ),
        ));
    }
    if model.elastic_bars() && strain > model.opt.max_bar_strain {
        return Some(unstable(
            model,
            state,
            format!("bar {bar}"),
            format!(
                "strain {strain:.3e} exceeds solver.max_bar_strain = {}",
                model.opt.max_bar_strain
            ),
        ));
    }
    None
}
