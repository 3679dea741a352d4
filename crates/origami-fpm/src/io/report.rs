//! The short text reports the CLI prints and `python -m origami_fpm` prints the same: what
//! `check` says of a scene's model, what `run` says of a finished run.

use crate::error::count;
use crate::integrator::critical_dt;
use crate::io::summary::Summary;
use crate::model::Model;
use crate::run::RunReport;
use crate::scene::{PatternKind, Scene};
use std::collections::BTreeMap;

/// The lines of `check`: the pattern, the model's sizes, the time step against the critical
/// one, and the spring energy stored at the start.
pub fn check_lines(scene: &Scene, model: &Model) -> Vec<String> {
    let dt = critical_dt(model);
    let kind = match scene.pattern.kind {
        PatternKind::Resch => format!(
            "resch, {}",
            count(scene.pattern.loops.unwrap_or(1).into(), "loop", "loops")
        ),
        PatternKind::SimpleFold => "simple fold".to_string(),
        PatternKind::Fold => format!("FOLD file {}", scene.pattern.path.as_deref().unwrap_or("?")),
    };
    let above = if model.opt.dt > dt.value {
        "  WARNING: dt is above the critical step (allow_unstable_dt)"
    } else {
        ""
    };
    vec![
        format!("scene ok: {kind}"),
        format!(
            "model: {}, {}, {}, {}, {}",
            count(model.particles() as u64, "particle", "particles"),
            count(model.bars() as u64, "bar", "bars"),
            count(model.creases() as u64, "crease", "creases"),
            count(model.panels() as u64, "panel", "panels"),
            count(model.tucks() as u64, "tuck", "tucks")
        ),
        format!(
            "dt = {:.3e} s; critical dt = {:.3e} s (bars {:.3e}, creases {:.3e}, damping {:.3e}){above}",
            model.opt.dt, dt.value, dt.bars, dt.creases, dt.damping
        ),
        format!(
            "bars: {}; mass scaling: {:.4e}; steps to t_end: {:.3e}",
            model.opt.bars.name(),
            model.opt.mass_scaling,
            model.opt.t_end / model.opt.dt
        ),
        format!("stored spring energy = {:.6e} J", model.stored_energy()),
    ]
}

/// The lines of a finished run: why and when it stopped, the energy balance, what contact
/// did, the symmetry, and the range of the final dihedrals by crease kind.
pub fn run_lines(s: &Summary, report: &RunReport) -> Vec<String> {
    let (v, c) = (&s.solver, &s.contact);
    let mut lines = vec![
        format!(
            "stopped: {} after {}, t = {:.4} s simulated, {:.2} s wall, {}",
            v.stop_reason,
            count(v.steps, "step", "steps"),
            v.sim_time,
            v.wall_time_s,
            count(v.threads as u64, "thread", "threads")
        ),
        energy_line(report),
        format!(
            "contact: mode {}, layers {}, {}, {}, {} in impact zones, {} unresolved, max penetration {:.3e} m",
            c.mode.name(),
            serde_json::to_string(&c.layers).unwrap_or_default(),
            count(c.events, "event", "events"),
            count(c.passes, "pass", "passes"),
            count(c.zone_steps, "step", "steps"),
            c.unresolved_steps,
            c.max_penetration
        ),
    ];
    if let Some(r) = &s.rest {
        let pushes = match r.perturbations {
            0 => String::new(),
            n => format!(", after {} along an unstable mode", count(n.into(), "push", "pushes")),
        };
        lines.push(if r.stable {
            format!(
                "rest: a minimum of the energy (lowest stiffness eigenvalue {:.3e} N/m){pushes}",
                r.min_eigenvalue
            )
        } else {
            format!(
                "rest: not a minimum (lowest stiffness eigenvalue {:.3e} N/m: a saddle the run stopped on{pushes}; \
                 solver.settle = \"stable\" runs on past it)",
                r.min_eigenvalue
            )
        });
    }
    if let Some(sym) = &s.symmetry {
        lines.push(format!(
            "symmetry: final crease angles within {:.2e} rad of the 120° rotation, {:.2e} rad of the mirror",
            sym.rotation_rad, sym.mirror_rad
        ));
    }
    let mut by_kind: BTreeMap<&str, (f64, f64)> = BTreeMap::new();
    for c in &s.creases {
        let entry = by_kind.entry(c.kind).or_insert((f64::MAX, f64::MIN));
        *entry = (entry.0.min(c.dihedral_deg), entry.1.max(c.dihedral_deg));
    }
    for (kind, (lo, hi)) in by_kind {
        lines.push(format!("final dihedral of {kind} creases: {lo:.3}° .. {hi:.3}°"));
    }
    lines
}

/// The energy balance of the run's last sample (eq. 10 with the work of the ramps and of
/// contact), J, each term to 6 significant digits: `stored + actuation = remaining + strain
/// gained + kinetic + damping + contact [+ numerical, implicit method] + residual`, then the balance error (largest residual
/// over the run / largest released energy). Locks and supports have no term: they do no work
/// (tied particles share one velocity, held ones have none).
fn energy_line(report: &RunReport) -> String {
    let ledger = &report.energy;
    let e = report.final_energy();
    let numerical = match report.implicit {
        Some(_) => format!(" + numerical {:.5e}", e.numerical),
        None => String::new(),
    };
    format!(
        "energy [J]: stored {:.5e} + actuation {:.5e} = remaining {:.5e} + strain gained {:.5e} + kinetic {:.5e} + damping {:.5e} + contact {:.5e}{numerical} + residual {:.5e}; balance error {:.3e}",
        e.stored,
        e.actuation,
        e.remaining,
        e.strain - ledger.strain0,
        e.kinetic,
        e.damping,
        e.contact,
        ledger.imbalance(&e),
        ledger.balance_error()
    )
}
