//! The run summary as JSON: model sizes, solver figures, energies and every crease's final
//! dihedral (paper convention, degrees).

use crate::analysis::crease_angles;
use crate::integrator::critical_dt;
use crate::model::Model;
use crate::run::RunReport;
use crate::state::State;
use serde_json::{json, Value};

/// `model.{particles,bars,creases,panels,tucks}`.
pub fn model_sizes(model: &Model) -> Value {
    json!({
        "particles": model.particles(),
        "bars": model.bars(),
        "creases": model.creases(),
        "panels": model.panels(),
        "tucks": model.tucks(),
    })
}

/// The full summary of a finished run.
pub fn summary(model: &Model, state: &State, report: &RunReport) -> Value {
    let e = report.final_energy();
    let theta = crease_angles(model, state);
    let creases: Vec<Value> = (0..model.creases())
        .map(|c| {
            let tuck = model.crease_tuck[c];
            json!({
                "id": c,
                "kind": model.crease_kind[c].name(),
                "tuck": tuck,
                "ring": tuck.map(|t| model.tuck_ring[t as usize]),
                "dihedral_deg": theta[c].to_degrees(),
            })
        })
        .collect();
    json!({
        "model": model_sizes(model),
        "solver": {
            "dt": model.opt.dt,
            "dt_critical": critical_dt(model).value,
            "steps": report.steps,
            "sim_time": report.sim_time,
            "wall_time_s": report.wall_time_s,
            "threads": report.threads,
            "stop_reason": report.stop_reason.name(),
            "mass_scaling": model.opt.mass_scaling,
            "damping": model.opt.damping,
        },
        "energy": {
            "stored": e.stored,
            "released": e.released,
            "remaining": e.remaining,
            "strain": e.strain,
            "kinetic": e.kinetic,
            "damping": e.damping,
            "balance_error": report.energy.balance_error(),
        },
        "creases": creases,
    })
}
