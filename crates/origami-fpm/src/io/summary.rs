//! The run summary: model sizes, solver figures, energies and every crease's final dihedral
//! (paper convention, degrees), as typed records that serialise to the `--summary` JSON.
//!
//! Fields are declared in alphabetical order, so the JSON's keys come out sorted.

use crate::analysis::{crease_angles, surface_curvature, symmetry::symmetry_deviations};
use crate::error::Instability;
use crate::integrator::critical_dt;
use crate::integrator::{ImplicitStats, RigidStats};
use crate::model::{ContactMode, Model};
use crate::run::{RestCheck, RunReport};
use crate::state::State;
use serde::Serialize;

/// The full summary of a finished run (for an unstable run: of its last good sample, plus
/// `solver.instability`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// What contact did.
    pub contact: ContactSummary,
    /// Every crease, by id.
    pub creases: Vec<CreaseSummary>,
    /// The top surface's curvature; `None` for patterns without one.
    pub curvature: Option<CurvatureSummary>,
    /// The energy terms of the last sample and the balance error.
    pub energy: EnergySummary,
    /// Model sizes.
    pub model: ModelSizes,
    /// At rest: whether the rest state is a minimum of the energy; `None` for any other end.
    pub rest: Option<RestCheck>,
    /// How the solver ran.
    pub solver: SolverSummary,
    /// The final crease angles' deviation from the pattern's symmetries; `None` where the
    /// pattern carries no symmetry maps (simple fold, FOLD files).
    pub symmetry: Option<SymmetrySummary>,
    /// What the model build noticed that the user should know.
    pub warnings: Vec<String>,
}

/// `model`: element counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ModelSizes {
    /// Bars.
    pub bars: usize,
    /// Creases (rotational springs).
    pub creases: usize,
    /// Triangular panels.
    pub panels: usize,
    /// Particles.
    pub particles: usize,
    /// Tucks (Resch patterns; 0 otherwise).
    pub tucks: usize,
}

/// `solver`: the time step, the run's length and cost, and why it ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverSummary {
    /// Factor on every bar's E·A.
    pub bar_stiffness_scale: f64,
    /// `"elastic"` or `"rigid"`.
    pub bars: &'static str,
    /// Damping factor μ, 1/s.
    pub damping: f64,
    /// Time step Δt, s.
    pub dt: f64,
    /// Critical step of the model, s.
    pub dt_critical: f64,
    /// The implicit method: what its Newton iterations and factorisations cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub implicit: Option<ImplicitStats>,
    /// Why the run was stopped as unstable, if it was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instability: Option<Instability>,
    /// Factor on every particle mass.
    pub mass_scaling: f64,
    /// `"explicit"` or `"implicit"`.
    pub method: &'static str,
    /// Largest bar strain |ℓ − ℓ0|/ℓ0 over the samples.
    pub peak_bar_strain: f64,
    /// Rigid bars: what the projection cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid: Option<RigidStats>,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Steps taken.
    pub steps: u64,
    /// `"rest"`, `"t_end"`, `"interrupted"` or `"unstable"`.
    pub stop_reason: &'static str,
    /// Threads of the pool the run used.
    pub threads: usize,
    /// Wall-clock time of the run loop, s.
    pub wall_time_s: f64,
}

/// `energy`: the terms of the last sample (J) and the balance error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnergySummary {
    /// Work put into the springs by neutral-angle ramps.
    pub actuation: f64,
    /// max |imbalance| / max released (see [`crate::analysis::energy::EnergyLedger`]).
    pub balance_error: f64,
    /// Energy taken out by contact forces.
    pub contact: f64,
    /// Accumulated damping work.
    pub damping: f64,
    /// Kinetic energy.
    pub kinetic: f64,
    /// Energy taken out by the implicit method's numerical dissipation (0 for explicit).
    pub numerical: f64,
    /// Released spring energy.
    pub released: f64,
    /// Spring energy left.
    pub remaining: f64,
    /// Spring energy at the start.
    pub stored: f64,
    /// Bar strain energy.
    pub strain: f64,
}

/// `contact`: the layers that ran and what they did. A step that runs out of passes falls
/// back on rigid impact zones (`zone_steps` counts them); a step that even they leave with a
/// penetration is counted in `unresolved_steps`, and `max_penetration` is the deepest left.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactSummary {
    /// Contact events (penetrations found and removed).
    pub events: u64,
    /// The layers `mode` turned on (none: no contact work at all).
    pub layers: Vec<&'static str>,
    /// Candidate-list margin, m (when contact runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Deepest penetration left after any step, m.
    pub max_penetration: f64,
    /// The scene's `contact.mode`.
    pub mode: ContactMode,
    /// Detection passes.
    pub passes: u64,
    /// Steps left with a penetration.
    pub unresolved_steps: u64,
    /// Steps that fell back on rigid impact zones.
    pub zone_steps: u64,
}

/// One crease at the end of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CreaseSummary {
    /// Final dihedral, the paper's convention, degrees.
    pub dihedral_deg: f64,
    /// Crease id.
    pub id: usize,
    /// `"y"`, `"axis"`, `"tuck_edge"`, `"fold"` or `"facet"`.
    pub kind: &'static str,
    /// Ring of its tuck.
    pub ring: Option<u32>,
    /// Its tuck.
    pub tuck: Option<u32>,
}

/// `curvature`: the top surface's curvature (1/m², 1/m, m); non-finite figures (too few
/// vertices) are `None`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvatureSummary {
    /// `"dome"`, `"saddle"`, `"cylinder"` or `"flat"`.
    pub class: &'static str,
    /// Mean Gaussian curvature of the interior vertices, 1/m².
    pub gaussian_mean: Option<f64>,
    /// Larger principal curvature of the quadric fit, 1/m.
    pub k1: Option<f64>,
    /// Smaller principal curvature, 1/m.
    pub k2: Option<f64>,
    /// Mean of the interior vertices' mean curvature, 1/m.
    pub mean_mean: Option<f64>,
    /// Radius of the mesh about its centroid, m.
    pub radius: f64,
}

/// `symmetry`: the largest deviation of the final crease angles from the Resch pattern's 120°
/// rotation and from its mirror, rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SymmetrySummary {
    /// From the mirror.
    pub mirror_rad: f64,
    /// From the rotation.
    pub rotation_rad: f64,
}

/// What `origami-fpm check --json` prints: model sizes, the time step and the critical steps,
/// the bar mode, the mass scaling and the stored energy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Check {
    /// `"elastic"` or `"rigid"`.
    pub bars: &'static str,
    /// Time step, s.
    pub dt: f64,
    /// Critical step, s.
    pub dt_critical: f64,
    /// The bars' bound, s.
    pub dt_critical_bars: f64,
    /// The creases' bound, s.
    pub dt_critical_creases: f64,
    /// The damping's bound, s.
    pub dt_critical_damping: f64,
    /// Factor on every particle mass.
    pub mass_scaling: f64,
    /// Model sizes.
    pub model: ModelSizes,
    /// Spring energy at the start, J.
    pub stored_energy: f64,
}

/// Element counts of `model`.
pub fn model_sizes(model: &Model) -> ModelSizes {
    ModelSizes {
        bars: model.bars(),
        creases: model.creases(),
        panels: model.panels(),
        particles: model.particles(),
        tucks: model.tucks(),
    }
}

/// The figures of `origami-fpm check`.
pub fn check(model: &Model) -> Check {
    let c = critical_dt(model);
    Check {
        bars: model.opt.bars.name(),
        dt: model.opt.dt,
        dt_critical: c.value,
        dt_critical_bars: c.bars,
        dt_critical_creases: c.creases,
        dt_critical_damping: c.damping,
        mass_scaling: model.opt.mass_scaling,
        model: model_sizes(model),
        stored_energy: model.stored_energy(),
    }
}

/// The summary of a finished run.
pub fn summary(model: &Model, state: &State, report: &RunReport) -> Summary {
    let e = report.final_energy();
    let theta = crease_angles(model, state);
    let creases = (0..model.creases())
        .map(|c| {
            let tuck = model.crease_tuck[c];
            CreaseSummary {
                dihedral_deg: theta[c].to_degrees(),
                id: c,
                kind: model.crease_kind[c].name(),
                ring: tuck.map(|t| model.tuck_ring[t as usize]),
                tuck,
            }
        })
        .collect();
    Summary {
        contact: contact_summary(model, state),
        creases,
        curvature: curvature_summary(model, state),
        energy: EnergySummary {
            actuation: e.actuation,
            balance_error: report.energy.balance_error(),
            contact: e.contact,
            damping: e.damping,
            kinetic: e.kinetic,
            numerical: e.numerical,
            released: e.released,
            remaining: e.remaining,
            stored: e.stored,
            strain: e.strain,
        },
        model: model_sizes(model),
        rest: report.rest,
        solver: SolverSummary {
            bar_stiffness_scale: model.opt.bar_stiffness_scale,
            bars: model.opt.bars.name(),
            damping: model.opt.damping,
            dt: model.opt.dt,
            dt_critical: critical_dt(model).value,
            implicit: report.implicit,
            instability: report.instability.clone(),
            mass_scaling: model.opt.mass_scaling,
            method: model.opt.method.name(),
            peak_bar_strain: report.peak_bar_strain,
            rigid: report.rigid,
            sim_time: report.sim_time,
            steps: report.steps,
            stop_reason: report.stop_reason.name(),
            threads: report.threads,
            wall_time_s: report.wall_time_s,
        },
        symmetry: symmetry_summary(model, &theta),
        warnings: model.warnings.clone(),
    }
}

/// The top surface's curvature at the state's positions, or `None` for patterns without one.
pub fn curvature_summary(model: &Model, state: &State) -> Option<CurvatureSummary> {
    let finite = |v: f64| v.is_finite().then_some(v);
    surface_curvature(model, state).map(|c| CurvatureSummary {
        class: c.class,
        gaussian_mean: finite(c.gaussian_mean()),
        k1: finite(c.k1),
        k2: finite(c.k2),
        mean_mean: finite(c.mean_mean()),
        radius: c.radius,
    })
}

/// The deviations of the crease angles `theta` (internal convention, rad) from the pattern's
/// symmetries: `None` without symmetry maps, else D3's rotation and mirror
/// ([`crate::pattern::Pattern::symmetries`]).
pub fn symmetry_summary(model: &Model, theta: &[f64]) -> Option<SymmetrySummary> {
    match symmetry_deviations(model, theta)[..] {
        [] => None,
        [rotation, mirror] => Some(SymmetrySummary {
            mirror_rad: mirror,
            rotation_rad: rotation,
        }),
        _ => unreachable!("Pattern::symmetries is empty or D3's [rotation, mirror]"),
    }
}

/// What contact did over the run (`margin` only when contact runs; without it every count
/// is 0).
pub fn contact_summary(model: &Model, state: &State) -> ContactSummary {
    let (layers, margin) = match &model.contact {
        None => (Vec::new(), None),
        Some(c) => {
            let layers = [(c.hinge, "hinge"), (c.vertex_panel, "vertex_panel")];
            let on = layers.iter().filter(|(on, _)| *on).map(|(_, name)| *name).collect();
            (on, Some(c.margin))
        }
    };
    ContactSummary {
        events: state.contact_events,
        layers,
        margin,
        max_penetration: state.contact_max_penetration,
        mode: model.contact_mode,
        passes: state.contact_passes,
        unresolved_steps: state.contact_unresolved_steps,
        zone_steps: state.contact_zone_steps,
    }
}

/// The final state for anyone's own tools: positions (m, particle order as in the model) and
/// the panels' particle triples.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateFile<'a> {
    /// (panels × 3) particles of each panel.
    pub panels: &'a [[u32; 3]],
    /// (particles × 3) positions, m.
    pub positions: Vec<[f64; 3]>,
}

/// The `--state` file of `state`.
pub fn state_file<'a>(model: &'a Model, state: &State) -> StateFile<'a> {
    StateFile {
        panels: &model.panel_nodes,
        positions: state.position.iter().map(|p| [p.x, p.y, p.z]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{run, NoObserver};
    use crate::scene::{BarMode, Scene};

    /// The records' fields are declared in alphabetical order, so serialising them directly
    /// gives the same JSON as through `serde_json::Value` (whose maps sort their keys): a
    /// field out of order fails here. The scene has rigid bars (`solver.rigid`) and contact
    /// (`contact.margin`); the instability record is set by hand.
    #[test]
    fn every_summary_record_serialises_with_sorted_keys() {
        let mut scene = Scene::default();
        scene.pattern.loops = Some(2);
        scene.solver.bars = BarMode::Rigid;
        scene.solver.mass_scaling = 4e4.into();
        scene.solver.dt = 2e-2.into();
        scene.solver.t_end = 0.2;
        scene.contact.mode = ContactMode::On;
        let model = crate::compile(&scene).unwrap();
        let mut state = State::new(&model);
        let report = run(&model, &mut state, &mut NoObserver).unwrap();
        let mut s = summary(&model, &state, &report);
        assert!(s.solver.rigid.is_some() && s.contact.margin.is_some());
        s.solver.instability = Some(Instability {
            element: "bar 1".into(),
            step: 2,
            suggested_dt: 1e-3,
            time: 0.04,
            what: "strain".into(),
        });
        let direct = serde_json::to_string(&s).unwrap();
        let sorted = serde_json::to_value(&s).unwrap().to_string();
        assert_eq!(direct, sorted);
        let check = check(&model);
        assert_eq!(
            serde_json::to_string(&check).unwrap(),
            serde_json::to_value(check).unwrap().to_string()
        );
    }
}
