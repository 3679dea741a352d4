//! The run summary as JSON: model sizes, solver figures, energies and every crease's final
//! dihedral (paper convention, degrees).

use crate::analysis::{crease_angles, symmetry::symmetry_deviations};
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

/// What `origami-fpm check --json` prints: model sizes, the time step and the critical steps,
/// the bar mode, the mass scaling and the stored energy.
pub fn check_json(model: &Model) -> Value {
    let c = critical_dt(model);
    json!({
        "model": model_sizes(model),
        "dt": model.opt.dt,
        "dt_critical": c.value,
        "dt_critical_bars": c.bars,
        "dt_critical_creases": c.creases,
        "dt_critical_damping": c.damping,
        "mass_scaling": model.opt.mass_scaling,
        "bars": model.opt.bars.name(),
        "stored_energy": model.stored_energy(),
    })
}

/// The full summary of a finished run (for an unstable run: of its last good sample, plus
/// `solver.instability`).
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
    let mut solver = json!({
        "dt": model.opt.dt,
        "dt_critical": critical_dt(model).value,
        "steps": report.steps,
        "sim_time": report.sim_time,
        "wall_time_s": report.wall_time_s,
        "threads": report.threads,
        "stop_reason": report.stop_reason.name(),
        "mass_scaling": model.opt.mass_scaling,
        "bars": model.opt.bars.name(),
        "bar_stiffness_scale": model.opt.bar_stiffness_scale,
        "damping": model.opt.damping,
        "peak_bar_strain": report.peak_bar_strain,
    });
    if let Some(r) = &report.rigid {
        solver["rigid"] = json!(r);
    }
    if let Some(i) = &report.instability {
        solver["instability"] = json!(i);
    }
    json!({
        "model": model_sizes(model),
        "solver": solver,
        "energy": {
            "stored": e.stored,
            "released": e.released,
            "remaining": e.remaining,
            "strain": e.strain,
            "kinetic": e.kinetic,
            "damping": e.damping,
            "contact": e.contact,
            "actuation": e.actuation,
            "balance_error": report.energy.balance_error(),
        },
        "contact": contact_summary(model, state),
        "warnings": model.warnings,
        "curvature": curvature_summary(model, state),
        "symmetry": symmetry_summary(model, &theta),
        "creases": creases,
    })
}

/// `curvature.{gaussian_mean, mean_mean, k1, k2, class, radius}` of the top surface (1/m², 1/m,
/// m), or null for patterns without one. Non-finite figures (too few vertices) are null.
pub fn curvature_summary(model: &Model, state: &State) -> Value {
    let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    match crate::analysis::surface_curvature(model, state) {
        None => Value::Null,
        Some(c) => json!({
            "gaussian_mean": finite(c.gaussian_mean()),
            "mean_mean": finite(c.mean_mean()),
            "k1": finite(c.k1),
            "k2": finite(c.k2),
            "radius": c.radius,
            "class": c.class,
        }),
    }
}

/// `symmetry.{rotation_rad, mirror_rad}`: the largest deviation of the crease angles `theta`
/// (internal convention, rad) from the Resch pattern's 120° rotation and from its mirror, rad;
/// null where the pattern carries no symmetry maps (simple fold, FOLD files).
pub fn symmetry_summary(model: &Model, theta: &[f64]) -> Value {
    match symmetry_deviations(model, theta)[..] {
        [] => Value::Null,
        [rotation, mirror] => json!({"rotation_rad": rotation, "mirror_rad": mirror}),
        _ => unreachable!("Pattern::symmetries is empty or D3's [rotation, mirror]"),
    }
}

/// `contact.{mode,layers,events,max_penetration,passes,zone_steps,unresolved_steps}` (`margin`
/// too when contact runs): `mode` is the scene's, `layers` the ones it turned on (none: no
/// contact work at all). A step that runs out of passes falls back on rigid impact zones
/// (`zone_steps` counts them); a step that even they leave with a penetration is counted in
/// `unresolved_steps`, and `max_penetration` is the deepest left.
pub fn contact_summary(model: &Model, state: &State) -> Value {
    match &model.contact {
        None => json!({
            "mode": model.contact_mode,
            "layers": [],
            "events": 0,
            "max_penetration": 0.0,
            "passes": 0,
            "zone_steps": 0,
            "unresolved_steps": 0,
        }),
        Some(c) => {
            let mut layers = Vec::new();
            if c.hinge {
                layers.push("hinge");
            }
            if c.vertex_panel {
                layers.push("vertex_panel");
            }
            json!({
                "mode": model.contact_mode,
                "layers": layers,
                "events": state.contact_events,
                "max_penetration": state.contact_max_penetration,
                "passes": state.contact_passes,
                "zone_steps": state.contact_zone_steps,
                "unresolved_steps": state.contact_unresolved_steps,
                "margin": c.margin,
            })
        }
    }
}

/// The final state for anyone's own tools: `{"positions": [[x, y, z], ...], "panels": [[i, j, k], ...]}`
/// (m; particle order as in the model).
pub fn state_json(model: &Model, state: &State) -> Value {
    let positions: Vec<[f64; 3]> = state.position.iter().map(|p| [p.x, p.y, p.z]).collect();
    json!({"positions": positions, "panels": model.panel_nodes})
}
