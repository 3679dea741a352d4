//! The range checks of a scene: every value against its physical range, in table order; an
//! error names the dotted field and what would be accepted.

use super::{BarMode, ContactMode, Method, OrAuto, PatternKind, Scene};

/// Bytes per GiB.
const GIB: f64 = (1u64 << 30) as f64;
use crate::error::{Error, Result};

impl Scene {
    /// Checks every value against its physical range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        self.validate_pattern()?;
        self.validate_material()?;
        self.validate_creases()?;
        self.validate_solver()?;
        self.validate_contact()?;
        self.validate_output()?;
        self.validate_crease_groups()?;
        self.validate_damping_step()
    }

    /// `[pattern]`: its size, and only the keys its kind uses.
    fn validate_pattern(&self) -> Result<()> {
        let p = &self.pattern;
        positive("pattern.side", p.side)?;
        // Below a nanometre the panel areas (side²) of a pattern run out of floating-point
        // range before the sheet could mean anything.
        if !(1e-9..=1e3).contains(&p.side) {
            return Err(Error::invalid("pattern.side", p.side, "must be in [1e-9, 1000] m"));
        }
        match p.kind {
            PatternKind::Resch => {
                let loops = p.loops.ok_or_else(|| {
                    Error::invalid("pattern.loops", "missing", "a Resch pattern needs `loops` (>= 1)")
                })?;
                if loops == 0 {
                    return Err(Error::invalid("pattern.loops", loops, "needs at least 1 loop"));
                }
                let contact = self.contact.mode != ContactMode::Off;
                let need = crate::pattern::resch::estimated_bytes(loops, contact);
                let have = available_memory();
                if need > have {
                    return Err(Error::invalid(
                        "pattern.loops",
                        loops,
                        format!(
                            "needs about {:.1} GiB but {:.1} GiB are available; use fewer loops{}",
                            need as f64 / GIB,
                            have as f64 / GIB,
                            if contact { " or contact.mode = \"off\"" } else { "" }
                        ),
                    ));
                }
                not_for("pattern.initial_dihedral_deg", p.initial_dihedral_deg, "resch")?;
                not_for("pattern.path", p.path.clone(), "resch")?;
                not_for("pattern.start", p.start.clone(), "resch")?;
                if let Some(o) = p.opening_deg {
                    range("pattern.opening_deg", o, 0.0, 10.0, "must be in (0, 10] degrees")?;
                }
            }
            PatternKind::Fold => {
                not_for("pattern.loops", p.loops, "fold")?;
                not_for("pattern.opening_deg", p.opening_deg, "fold")?;
                not_for("pattern.initial_dihedral_deg", p.initial_dihedral_deg, "fold")?;
                if p.path.is_none() {
                    return Err(Error::invalid(
                        "pattern.path",
                        "missing",
                        "a FOLD pattern needs the path of its .fold file",
                    ));
                }
                if let Some(start) = &p.start {
                    if start != "frame" && start != "flat" {
                        return Err(Error::invalid("pattern.start", start, "must be \"frame\" or \"flat\""));
                    }
                }
            }
            PatternKind::SimpleFold => {
                not_for("pattern.path", p.path.clone(), "simple_fold")?;
                not_for("pattern.start", p.start.clone(), "simple_fold")?;
                not_for("pattern.loops", p.loops, "simple_fold")?;
                not_for("pattern.opening_deg", p.opening_deg, "simple_fold")?;
                let d = p.initial_dihedral_deg.ok_or_else(|| {
                    Error::invalid(
                        "pattern.initial_dihedral_deg",
                        "missing",
                        "a simple fold needs its start dihedral in degrees",
                    )
                })?;
                range(
                    "pattern.initial_dihedral_deg",
                    d,
                    0.0,
                    360.0,
                    "must be in (0, 360) degrees",
                )?;
            }
        }
        Ok(())
    }

    /// `[material]`: every property positive.
    fn validate_material(&self) -> Result<()> {
        let m = &self.material;
        positive("material.youngs_modulus", m.youngs_modulus)?;
        positive("material.thickness", m.thickness)?;
        positive("material.areal_density", m.areal_density)?;
        positive("material.crease_stiffness", m.crease_stiffness)?;
        Ok(())
    }

    /// `[creases]`: angles and stiffness overrides.
    fn validate_creases(&self) -> Result<()> {
        let c = &self.creases;
        angle("creases.neutral_angle_deg", Some(c.neutral_angle_deg))?;
        angle("creases.axis_neutral_angle_deg", c.axis_neutral_angle_deg)?;
        angle("creases.tuck_edge_neutral_angle_deg", c.tuck_edge_neutral_angle_deg)?;
        if let Some(k) = c.axis_stiffness {
            positive("creases.axis_stiffness", k)?;
        }
        if let Some(k) = c.tuck_edge_stiffness {
            positive("creases.tuck_edge_stiffness", k)?;
        }
        Ok(())
    }

    /// `[solver]`: the time step, the speed–accuracy knobs, the stop rules and bounds.
    fn validate_solver(&self) -> Result<()> {
        let s = &self.solver;
        if s.threads > 1024 {
            return Err(Error::invalid(
                "solver.threads",
                s.threads,
                "must be at most 1024 (0 = all cores)",
            ));
        }
        if let Some(dt) = s.dt.value() {
            positive("solver.dt", dt)?;
        }
        match s.mass_scaling {
            OrAuto::Value(m) => positive("solver.mass_scaling", m)?,
            OrAuto::Auto if s.dt == OrAuto::Auto => {
                return Err(Error::invalid(
                    "solver.mass_scaling",
                    "\"auto\"",
                    "picks masses for a given time step; set solver.dt to a number",
                ))
            }
            OrAuto::Auto => {}
        }
        range("solver.dt_safety", s.dt_safety, 0.0, 1.0, "must be in (0, 1]")?;
        positive("solver.bar_stiffness_scale", s.bar_stiffness_scale)?;
        if s.bars == BarMode::Rigid && s.bar_stiffness_scale != 1.0 {
            return Err(Error::invalid(
                "solver.bar_stiffness_scale",
                s.bar_stiffness_scale,
                "does not apply to bars = \"rigid\"; remove it",
            ));
        }
        range(
            "solver.rigid_tolerance",
            s.rigid_tolerance,
            0.0,
            1e-3,
            "must be in (0, 1e-3] (relative bar-length error)",
        )?;
        if s.rigid_max_iterations == 0 {
            return Err(Error::invalid("solver.rigid_max_iterations", 0, "must be at least 1"));
        }
        if !(s.max_step_rotation_deg.is_finite() && (0.0..=90.0).contains(&s.max_step_rotation_deg)) {
            return Err(Error::invalid(
                "solver.max_step_rotation_deg",
                s.max_step_rotation_deg,
                "must be in [0, 90] degrees (0 never splits a step)",
            ));
        }
        if !(1..=4096).contains(&s.max_substeps) {
            return Err(Error::invalid(
                "solver.max_substeps",
                s.max_substeps,
                "must be in [1, 4096]",
            ));
        }
        if s.method == Method::Implicit {
            if s.bars == BarMode::Rigid {
                return Err(Error::invalid(
                    "solver.bars",
                    "\"rigid\"",
                    "is a constraint of the explicit method; use bars = \"elastic\" with method = \"implicit\"",
                ));
            }
            positive("solver.dt_max", s.dt_max)?;
            if let OrAuto::Value(dt) = s.dt {
                if s.dt_max < dt {
                    return Err(Error::invalid(
                        "solver.dt_max",
                        s.dt_max,
                        format!("must be at least solver.dt = {dt:e} s (the smallest implicit step)"),
                    ));
                }
            }
        }
        range(
            "solver.newton_tolerance",
            s.newton_tolerance,
            0.0,
            1e-2,
            "must be in (0, 1e-2] (a fraction of the shortest bar)",
        )?;
        if s.newton_max_iterations == 0 {
            return Err(Error::invalid("solver.newton_max_iterations", 0, "must be at least 1"));
        }
        positive("solver.t_end", s.t_end)?;
        positive("solver.rest_tolerance", s.rest_tolerance)?;
        positive("solver.rest_window", s.rest_window)?;
        positive("solver.sample_interval", s.sample_interval)?;
        positive("solver.max_bar_strain", s.max_bar_strain)?;
        positive("solver.max_energy_growth", s.max_energy_growth)?;
        if !(s.damping.is_finite() && s.damping >= 0.0) {
            return Err(Error::invalid(
                "solver.damping",
                s.damping,
                "must be finite and >= 0 (1/s)",
            ));
        }
        Ok(())
    }

    /// `[contact]`: margin, thickness and passes.
    fn validate_contact(&self) -> Result<()> {
        if let Some(m) = self.contact.margin {
            positive("contact.margin", m)?;
        }
        if let Some(h) = self.contact.thickness {
            positive("contact.thickness", h)?;
        }
        if self.contact.max_passes == Some(0) {
            return Err(Error::invalid(
                "contact.max_passes",
                0,
                "needs at least 1 pass per step",
            ));
        }
        Ok(())
    }

    /// `[output]`: the frame interval and the colouring.
    fn validate_output(&self) -> Result<()> {
        positive("output.frame_interval", self.output.frame_interval)?;
        if self.output.color_by != "kind" && self.output.color_by != "tuck" {
            return Err(Error::invalid(
                "output.color_by",
                &self.output.color_by,
                "must be \"kind\" or \"tuck\"",
            ));
        }
        Ok(())
    }

    /// `[[crease_group]]`: Resch patterns only, a selection, and a change that is complete.
    fn validate_crease_groups(&self) -> Result<()> {
        let p = &self.pattern;
        for (g, group) in self.crease_group.iter().enumerate() {
            if p.kind != PatternKind::Resch {
                return Err(Error::invalid(
                    &format!("crease_group[{g}]"),
                    "…",
                    "crease groups select tucks: they need pattern.kind = \"resch\"",
                ));
            }
            crate::pattern::selection::check(&group.select, &format!("crease_group[{g}].select"))?;
            angle(&format!("crease_group[{g}].neutral_angle_deg"), group.neutral_angle_deg)?;
            if let Some(k) = group.stiffness {
                positive(&format!("crease_group[{g}].stiffness"), k)?;
            }
            let f = |k: &str| format!("crease_group[{g}].{k}");
            if let Some(t) = group.release_at {
                if !group.lock {
                    return Err(Error::invalid(&f("release_at"), t, "needs lock = true"));
                }
                if !(t.is_finite() && t >= 0.0) {
                    return Err(Error::invalid(&f("release_at"), t, "must be a time >= 0 (s)"));
                }
            }
            match (group.ramp_from_deg, group.ramp) {
                (None, None) => {}
                (Some(from), Some([t0, t1])) => {
                    angle(&f("ramp_from_deg"), Some(from))?;
                    if group.neutral_angle_deg.is_none() {
                        return Err(Error::invalid(
                            &f("ramp"),
                            format!("[{t0}, {t1}]"),
                            "needs neutral_angle_deg (the angle the ramp ends at)",
                        ));
                    }
                    if !(t0.is_finite() && t1.is_finite() && 0.0 <= t0 && t0 < t1) {
                        return Err(Error::invalid(
                            &f("ramp"),
                            format!("[{t0}, {t1}]"),
                            "must be [t0, t1] with 0 <= t0 < t1 (s)",
                        ));
                    }
                }
                (Some(from), None) => {
                    return Err(Error::invalid(&f("ramp_from_deg"), from, "needs ramp = [t0, t1]"));
                }
                (None, Some([t0, t1])) => {
                    return Err(Error::invalid(
                        &f("ramp"),
                        format!("[{t0}, {t1}]"),
                        "needs ramp_from_deg",
                    ));
                }
            }
            if group.neutral_angle_deg.is_none() && group.stiffness.is_none() && !group.lock {
                return Err(Error::invalid(
                    &format!("crease_group[{g}]"),
                    "…",
                    "changes nothing: give neutral_angle_deg, stiffness or lock = true",
                ));
            }
        }
        Ok(())
    }

    /// μ·Δt < 2, the central difference's damping bound (checked last: it needs both values).
    fn validate_damping_step(&self) -> Result<()> {
        let s = &self.solver;
        if let Some(dt) = s.dt.value() {
            if s.damping * dt >= 2.0 {
                return Err(Error::invalid(
                    "solver.damping",
                    s.damping,
                    format!(
                        "mu*dt = {:.3} must stay below 2 for the central difference; lower damping or dt",
                        s.damping * dt
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A finite number > 0.
fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be a finite number > 0"))
    }
}

/// A finite number in (lo, hi] (in (lo, hi) when hi is 360°).
fn range(field: &str, v: f64, lo: f64, hi: f64, reason: &str) -> Result<()> {
    if v.is_finite() && v > lo && v <= hi && !(hi == 360.0 && v == hi) {
        Ok(())
    } else {
        Err(Error::invalid(field, v, reason))
    }
}

/// A dihedral in degrees in (−180, 360), if given.
fn angle(field: &str, v: Option<f64>) -> Result<()> {
    match v {
        Some(v) if !(v.is_finite() && v > -180.0 && v < 360.0) => Err(Error::invalid(
            field,
            v,
            "must be a dihedral in degrees in (-180, 360); 180 = flat",
        )),
        _ => Ok(()),
    }
}

/// A key that the pattern kind `kind` does not use must be absent.
fn not_for<T: std::fmt::Debug>(field: &str, v: Option<T>, kind: &str) -> Result<()> {
    match v {
        Some(v) => Err(Error::invalid(
            field,
            format!("{v:?}"),
            format!("does not apply to pattern.kind = \"{kind}\"; remove it"),
        )),
        None => Ok(()),
    }
}

/// Memory available to a run, bytes (Linux `MemAvailable`; 8 GiB where it cannot be read).
fn available_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(8 << 30)
}
