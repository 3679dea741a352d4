//! The time step: the `"auto"` mass scaling and Δt, and the check of a given Δt against the
//! model's critical step.

use crate::error::{Error, Result};
use crate::integrator::critical_dt;
use crate::model::Method;
use crate::model::Model;
use crate::scene::{OrAuto, Solver};

/// Resolves `mass_scaling = "auto"` and `dt = "auto"`, and refuses a Δt above the critical
/// step unless the scene allows it. Sets `sample_steps` from `sample_interval`.
pub(super) fn pick_time_step(model: &mut Model, s: &Solver) -> Result<()> {
    if s.mass_scaling == OrAuto::Auto {
        auto_mass_scaling(model, s)?;
    }
    let c = critical_dt(model);
    let dt = match s.dt {
        OrAuto::Auto if c.value.is_finite() => s.dt_safety * c.value,
        OrAuto::Auto => {
            return Err(Error::invalid(
                "solver.dt",
                "\"auto\"",
                "nothing in this model limits the time step; give solver.dt in seconds",
            ))
        }
        OrAuto::Value(dt) => {
            // The implicit method is stable beyond the critical step.
            if dt > c.value && !s.allow_unstable_dt && s.method == Method::Explicit {
                return Err(Error::invalid(
                    "solver.dt",
                    dt,
                    format!(
                        "is above the critical step {:.3e} s of this model (bars {:.3e}, creases {:.3e}, damping {:.3e}); \
                         use dt = \"auto\", a smaller dt, mass_scaling, bars = \"rigid\", or allow_unstable_dt = true",
                        c.value, c.bars, c.creases, c.damping
                    ),
                ));
            }
            dt
        }
    };
    model.opt.dt = dt;
    model.opt.dt_max = model.opt.dt_max.max(dt);
    model.opt.sample_steps = ((s.sample_interval / dt).round() as u64).max(1);
    Ok(())
}

/// Scales every mass for `mass_scaling = "auto"`. Both bars and creases have ω ∝ 1/√m, so
/// scaling every mass by s raises their critical step by √s; this takes the smallest s ≥ 1
/// that puts the given Δt at `dt_safety` of the undamped critical step.
fn auto_mass_scaling(model: &mut Model, s: &Solver) -> Result<()> {
    let dt = model.opt.dt;
    let c = critical_dt(model);
    let undamped = c.bars.min(c.creases);
    let factor = if undamped.is_finite() {
        (dt / (s.dt_safety * undamped)).powi(2).max(1.0)
    } else {
        1.0
    };
    // A dt far above the critical step asks for masses beyond the floating-point range.
    let heaviest = model.particle_mass.iter().cloned().fold(0.0, f64::max);
    if !(heaviest * factor).is_finite() {
        return Err(Error::invalid(
            "solver.dt",
            dt,
            format!(
                "needs masses scaled by {factor:e} for mass_scaling = \"auto\" (critical step {undamped:.3e} s): \
                 out of floating-point range; use a smaller dt"
            ),
        ));
    }
    for m in &mut model.particle_mass {
        *m *= factor;
    }
    model.opt.mass_scaling = factor;
    Ok(())
}
