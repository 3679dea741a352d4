//! Scene → pattern → model: bars on every panel edge, a rotational spring on every edge two
//! panels share, lumped masses, and the per-particle gather index.

use super::{selection, Constraints, Model, Options};
use crate::contact::broad_phase::by_particle;
use crate::contact::{ContactMode, ContactModel};
use crate::error::{Error, Result};
use crate::forces::dihedral::dihedral;
use crate::integrator::critical_dt;
use crate::io::scene::{BarMode, OrAuto, PatternKind, Scene, Solver};
use crate::pattern::{self, edge_key, Assignment, CreaseKind, Pattern};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::f64::consts::TAU;

/// Facet creases (edges meant to stay flat) are this many times stiffer than folds.
pub const FACET_STIFFNESS: f64 = 100.0;

impl Model {
    /// Builds the pattern a scene names and its model.
    pub fn build(scene: &Scene) -> Result<Model> {
        scene.validate()?;
        let p = &scene.pattern;
        let pattern = match p.kind {
            PatternKind::Resch => {
                let (loops, opening) = (p.loops.unwrap_or(1), scene.opening_deg().to_radians());
                let pattern = pattern::resch::build(loops, p.side, opening, &[])?;
                // Locked tucks stay exactly folded: build again without their opening.
                let mut closed = Vec::new();
                for (g, group) in scene.crease_group.iter().enumerate().filter(|(_, g)| g.lock) {
                    for t in selection::select(&pattern, &group.select, &format!("crease_group[{g}].select"))? {
                        closed.push(pattern.tucks[t as usize].lattice);
                    }
                }
                if closed.is_empty() {
                    pattern
                } else {
                    pattern::resch::build(loops, p.side, opening, &closed)?
                }
            }
            PatternKind::SimpleFold => {
                pattern::simple_fold::build(p.side, p.initial_dihedral_deg.unwrap_or(180.0).to_radians())
            }
            PatternKind::Fold => {
                let path = p.path.as_deref().unwrap_or_default();
                let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
                    path: path.into(),
                    source,
                })?;
                pattern::fold::import(&text, path, p.side, p.start.as_deref() != Some("flat"))?
            }
        };
        Model::from_pattern(&pattern, scene)
    }

    /// Turns a pattern into a model with the scene's material, crease and solver settings.
    ///
    /// Masses: each panel's mass (areal density × flat area) is lumped in thirds on its
    /// particles, then multiplied by `solver.mass_scaling`. Bars: E·A with A = h·w, where the
    /// tributary width w = Σ (adjacent panel area)/(3ℓ0) gives every bar a third of the volume of
    /// each panel it borders, so the bars together hold the sheet's volume.
    pub fn from_pattern(pattern: &Pattern, scene: &Scene) -> Result<Model> {
        let np = pattern.flat.len();
        let mat = &scene.material;
        let flat = &pattern.flat;

        // Edges with the panels on either side (panel, opposite particle).
        let mut edges: BTreeMap<(u32, u32), Vec<(usize, u32)>> = BTreeMap::new();
        let mut panel_area = Vec::with_capacity(pattern.panels.len());
        let mut particle_mass = vec![0.0; np];
        // "auto" mass scaling starts from physical masses and is applied in `pick_time_step`.
        let mass_scaling = scene.solver.mass_scaling.value().unwrap_or(1.0);
        for (pi, tri) in pattern.panels.iter().enumerate() {
            if tri.iter().any(|&v| v as usize >= np) {
                return Err(Error::InvalidPattern(format!(
                    "panel {pi} names a particle beyond the {np} particles"
                )));
            }
            let [a, b, c] = tri.map(|v| flat[v as usize]);
            let area = 0.5 * (b - a).cross(&(c - a)).norm();
            if !(area > 0.0 && area.is_finite()) {
                return Err(Error::InvalidPattern(format!(
                    "panel {pi} is degenerate (area {area:e} m^2)"
                )));
            }
            panel_area.push(area);
            for k in 0..3 {
                particle_mass[tri[k] as usize] += mat.areal_density * area / 3.0 * mass_scaling;
                let (u, v, w) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                edges.entry(edge_key(u, v)).or_default().push((pi, w));
            }
        }
        if let Some(p) = particle_mass.iter().position(|&m| m <= 0.0) {
            return Err(Error::InvalidPattern(format!("particle {p} belongs to no panel")));
        }

        let mut bar_nodes = Vec::with_capacity(edges.len());
        let mut bar_rest_length = Vec::with_capacity(edges.len());
        let mut bar_ea = Vec::with_capacity(edges.len());
        let mut crease_nodes = Vec::new();
        let mut crease_info = Vec::new();
        let mut crease_panels: Vec<[u32; 2]> = Vec::new();
        let elastic = scene.solver.bars == BarMode::Elastic;
        for (&(a, b), sides) in &edges {
            let len = (flat[a as usize] - flat[b as usize]).norm();
            // Rigid bars keep the start lengths: the start state must satisfy the constraints,
            // and the Y-crease opening of the folded Resch state is not an isometry (it
            // strains bars by ~1e-7; `Model::start_strain` reports it).
            let len = if elastic {
                len
            } else {
                (pattern.initial[a as usize] - pattern.initial[b as usize]).norm()
            };
            let tributary: f64 = sides.iter().map(|&(pi, _)| panel_area[pi] / (3.0 * len)).sum();
            bar_nodes.push([a, b]);
            bar_rest_length.push(len);
            bar_ea.push(mat.youngs_modulus * mat.thickness * tributary * scene.solver.bar_stiffness_scale);
            match sides.len() {
                1 => {}
                2 => {
                    let info = *pattern.creases.get(&(a, b)).ok_or_else(|| {
                        Error::InvalidPattern(format!("edge {a}-{b} is shared by two panels but has no crease data"))
                    })?;
                    let (mut i, mut l) = (sides[0].1, sides[1].1);
                    let (mut pa, mut pb) = (sides[0].0 as u32, sides[1].0 as u32);
                    let (j, k) = (a, b);
                    let turn = (flat[k as usize] - flat[j as usize])
                        .cross(&(flat[i as usize] - flat[j as usize]))
                        .z;
                    let wants_positive = info.assignment == Assignment::Valley;
                    if (turn > 0.0) != wants_positive {
                        std::mem::swap(&mut i, &mut l);
                        std::mem::swap(&mut pa, &mut pb);
                    }
                    crease_nodes.push([i, j, k, l]);
                    crease_panels.push([pa, pb]);
                    crease_info.push(info);
                }
                n => {
                    return Err(Error::InvalidPattern(format!(
                        "edge {a}-{b} is shared by {n} panels (non-manifold)"
                    )))
                }
            }
        }

        let theta_of = |x: &[Vector3<f64>], n: &[u32; 4]| {
            dihedral(
                &x[n[0] as usize],
                &x[n[1] as usize],
                &x[n[2] as usize],
                &x[n[3] as usize],
            )
        };
        let c = &scene.creases;
        let nc = crease_nodes.len();
        let mut crease_length = Vec::with_capacity(nc);
        let mut crease_stiffness = Vec::with_capacity(nc);
        let mut crease_neutral = Vec::with_capacity(nc);
        let mut crease_initial = Vec::with_capacity(nc);
        for (n, info) in crease_nodes.iter().zip(&crease_info) {
            crease_length.push((flat[n[1] as usize] - flat[n[2] as usize]).norm());
            let folded = theta_of(&pattern.folded, n);
            let (neutral, k) = match info.kind {
                CreaseKind::Y | CreaseKind::Fold => (
                    info.neutral.unwrap_or(c.neutral_angle_deg.to_radians()),
                    mat.crease_stiffness,
                ),
                CreaseKind::Facet => (std::f64::consts::PI, FACET_STIFFNESS * mat.crease_stiffness),
                CreaseKind::Axis => (
                    c.axis_neutral_angle_deg.map_or(folded, f64::to_radians),
                    c.axis_stiffness.unwrap_or(mat.crease_stiffness),
                ),
                CreaseKind::TuckEdge => (
                    c.tuck_edge_neutral_angle_deg.map_or(folded, f64::to_radians),
                    c.tuck_edge_stiffness.unwrap_or(mat.crease_stiffness),
                ),
            };
            crease_neutral.push(neutral);
            crease_stiffness.push(k);
            crease_initial.push(theta_of(&pattern.initial, n));
        }

        // Crease groups: the Y creases of the selected tucks, in order.
        let mut locked_crease = vec![false; nc];
        let mut release = vec![f64::INFINITY; nc];
        let mut ramps: BTreeMap<u32, super::Ramp> = BTreeMap::new();
        let mut locked_tucks = Vec::new();
        for (g, group) in scene.crease_group.iter().enumerate() {
            let tucks = selection::select(pattern, &group.select, &format!("crease_group[{g}].select"))?;
            if group.lock {
                locked_tucks.extend_from_slice(&tucks);
            }
            for c in 0..nc {
                let info = &crease_info[c];
                if info.kind != CreaseKind::Y || !info.tuck.is_some_and(|t| tucks.contains(&t)) {
                    continue;
                }
                if let Some(deg) = group.neutral_angle_deg {
                    crease_neutral[c] = deg.to_radians();
                    ramps.remove(&(c as u32));
                }
                if let (Some(from), Some([t0, t1]), Some(to)) =
                    (group.ramp_from_deg, group.ramp, group.neutral_angle_deg)
                {
                    let (from, to) = (from.to_radians(), to.to_radians());
                    crease_neutral[c] = from;
                    ramps.insert(
                        c as u32,
                        super::Ramp {
                            crease: c as u32,
                            t0,
                            t1,
                            from,
                            to,
                        },
                    );
                }
                if let Some(k) = group.stiffness {
                    crease_stiffness[c] = k;
                }
                if group.lock {
                    locked_crease[c] = true;
                    release[c] = group.release_at.unwrap_or(f64::INFINITY);
                }
            }
        }
        let mut warnings = Vec::new();
        // A locked crease keeps its spring: it stores its energy until the lock is released
        // (the tied wing tips hold its moment).
        let locks = Locks {
            crease: &locked_crease,
            release: &release,
            tucks: &locked_tucks,
        };
        let constraints = constraints(pattern, scene, &crease_nodes, &locks, &mut warnings)?;

        // Creases are keyed by their hinge; symmetries map hinges to hinges.
        let hinge_index: BTreeMap<(u32, u32), u32> = crease_nodes
            .iter()
            .enumerate()
            .map(|(ci, n)| (edge_key(n[1], n[2]), ci as u32))
            .collect();
        let crease_symmetries = pattern
            .symmetries
            .iter()
            .map(|perm| {
                crease_nodes
                    .iter()
                    .map(|n| {
                        hinge_index
                            .get(&edge_key(perm[n[1] as usize], perm[n[2] as usize]))
                            .copied()
                            .ok_or_else(|| {
                                Error::InvalidPattern("a pattern symmetry does not map creases to creases".into())
                            })
                    })
                    .collect::<Result<Vec<u32>>>()
            })
            .collect::<Result<Vec<_>>>()?;

        // Gather index: every particle's force slots, in slot order (rigid bars have none).
        let nb = bar_nodes.len();
        let mut per_particle: Vec<Vec<u32>> = vec![Vec::new(); np];
        for (b, n) in bar_nodes.iter().enumerate().filter(|_| elastic) {
            per_particle[n[0] as usize].push(2 * b as u32);
            per_particle[n[1] as usize].push(2 * b as u32 + 1);
        }
        for (ci, n) in crease_nodes.iter().enumerate() {
            for (s, &p) in n.iter().enumerate() {
                per_particle[p as usize].push((2 * nb + 4 * ci + s) as u32);
            }
        }
        let mut particle_slot_start = Vec::with_capacity(np + 1);
        let mut particle_slots = Vec::with_capacity(2 * nb + 4 * nc);
        particle_slot_start.push(0);
        for slots in &per_particle {
            particle_slots.extend_from_slice(slots);
            particle_slot_start.push(particle_slots.len() as u32);
        }

        let s = &scene.solver;
        let opt = Options {
            dt: s.dt.value().unwrap_or(f64::NAN),
            damping: s.damping,
            mass_scaling,
            bar_stiffness_scale: s.bar_stiffness_scale,
            bars: s.bars,
            rigid_tolerance: s.rigid_tolerance,
            rigid_max_iterations: s.rigid_max_iterations,
            max_step_rotation: s.max_step_rotation_deg.to_radians(),
            max_substeps: s.max_substeps,
            dt_safety: s.dt_safety,
            t_end: s.t_end,
            rest_tolerance: s.rest_tolerance,
            rest_window: s.rest_window,
            sample_steps: 1,
            threads: s.threads,
            max_bar_strain: s.max_bar_strain,
            max_energy_growth: s.max_energy_growth,
        };
        let mut model = Model {
            particle_mass,
            particle_flat: pattern.flat.clone(),
            particle_initial: pattern.initial.clone(),
            bar_nodes,
            bar_rest_length,
            bar_ea,
            crease_group: crease_info
                .iter()
                .map(|i| if i.kind == CreaseKind::Y { i.tuck } else { None })
                .collect(),
            crease_tuck: crease_info.iter().map(|i| i.tuck).collect(),
            crease_kind: crease_info.iter().map(|i| i.kind).collect(),
            crease_assignment: crease_info.iter().map(|i| i.assignment).collect(),
            crease_nodes,
            crease_length,
            crease_stiffness,
            crease_neutral,
            crease_initial,
            panel_nodes: pattern.panels.clone(),
            tuck_ring: pattern.tucks.iter().map(|t| t.ring).collect(),
            tuck_centre: pattern.tucks.iter().map(|t| t.centre).collect(),
            particle_symmetries: pattern.symmetries.clone(),
            crease_symmetries,
            particle_slot_start,
            particle_slots,
            contact_mode: scene.contact.mode,
            contact: None,
            constraints,
            crease_ramps: ramps.into_values().collect(),
            warnings,
            opt,
        };
        model.contact = contact_model(&model, scene, pattern, crease_panels)?;
        pick_time_step(&mut model, &scene.solver)?;
        Ok(model)
    }
}

/// The locks of a scene: which creases, released when, and which tucks they hold.
struct Locks<'a> {
    crease: &'a [bool],
    release: &'a [f64],
    tucks: &'a [u32],
}

/// The locks (wing tips tied into groups that move as one) and supports of a scene, and the
/// warnings of the Magliozzi rule.
fn constraints(
    pattern: &Pattern,
    scene: &Scene,
    crease_nodes: &[[u32; 4]],
    locks: &Locks,
    warnings: &mut Vec<String>,
) -> Result<Option<Constraints>> {
    let (locked_crease, locked_tucks) = (locks.crease, locks.tucks);
    let np = pattern.flat.len();
    let mut fixed = Vec::new();
    for (s, support) in scene.support.iter().enumerate() {
        for &p in &support.particles {
            if p as usize >= np {
                return Err(Error::field(
                    &format!("support[{s}].particles"),
                    p,
                    format!("names no particle: this pattern has particles 0..{}", np - 1),
                ));
            }
            fixed.push(p);
        }
    }
    fixed.sort_unstable();
    fixed.dedup();
    // Union-find over the wing-tip pairs of locked creases.
    let mut parent: Vec<u32> = (0..np as u32).collect();
    fn root(parent: &mut [u32], mut p: u32) -> u32 {
        while parent[p as usize] != p {
            parent[p as usize] = parent[parent[p as usize] as usize];
            p = parent[p as usize];
        }
        p
    }
    let side = scene.pattern.side;
    for (c, n) in crease_nodes.iter().enumerate().filter(|(c, _)| locked_crease[*c]) {
        let (i, l) = (n[0], n[3]);
        let gap = (pattern.initial[i as usize] - pattern.initial[l as usize]).norm();
        if gap > 1e-9 * side {
            return Err(Error::InvalidPattern(format!(
                "crease {c} is locked but its wing tips are {gap:.3e} m apart: only fully folded Y creases can be locked"
            )));
        }
        let (a, b) = (root(&mut parent, i), root(&mut parent, l));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut groups: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for p in 0..np as u32 {
        let r = root(&mut parent, p);
        if r != p || groups.contains_key(&r) {
            groups.entry(r).or_insert_with(|| vec![r]).push(p);
        }
    }
    // A group is released when the last of its creases is.
    let mut group_release: BTreeMap<u32, f64> = BTreeMap::new();
    for (c, n) in crease_nodes.iter().enumerate().filter(|(c, _)| locked_crease[*c]) {
        let r = root(&mut parent, n[0]);
        let e = group_release.entry(r).or_insert(0.0);
        *e = e.max(locks.release[c]);
    }
    let mut tie_start = vec![0u32];
    let mut tied = Vec::new();
    let mut tie_release = Vec::new();
    for (r, mut g) in groups {
        g.sort_unstable();
        g.dedup();
        tied.extend_from_slice(&g);
        tie_start.push(tied.len() as u32);
        tie_release.push(group_release.get(&r).copied().unwrap_or(f64::INFINITY));
    }
    // A support on a tied particle holds its whole group (they share one position).
    let mut pinned = Vec::new();
    for g in tie_start.windows(2) {
        let group = &tied[g[0] as usize..g[1] as usize];
        if group.iter().any(|p| fixed.binary_search(p).is_ok()) {
            pinned.extend_from_slice(group);
        }
    }
    fixed.extend(pinned);
    fixed.sort_unstable();
    fixed.dedup();
    if !locked_tucks.is_empty() {
        let closure = selection::lock_closure(pattern, locked_tucks);
        let extra: Vec<usize> = (0..closure.len())
            .filter(|&t| closure[t] && !locked_tucks.contains(&(t as u32)))
            .collect();
        if closure.iter().all(|&x| x) {
            warnings.push(format!(
                "while locked, the locks constrain every tuck (rule of Magliozzi et al.: a tuck with three locked neighbours is locked): the pattern cannot unfold; tucks also constrained: {extra:?}"
            ));
        } else if !extra.is_empty() {
            warnings.push(format!(
                "by the rule of Magliozzi et al. the locks also constrain tucks {extra:?} (three locked neighbours each)"
            ));
        }
    }
    if tied.is_empty() && fixed.is_empty() {
        return Ok(None);
    }
    Ok(Some(Constraints {
        tie_start,
        tied,
        locked_crease: locked_crease.to_vec(),
        fixed,
        tie_release,
    }))
}

/// Resolves `mass_scaling = "auto"` and `dt = "auto"`, and refuses a Δt above the critical
/// step unless the scene allows it.
///
/// Both bars and creases have ω ∝ 1/√m, so scaling every mass by s raises their critical step
/// by √s; `"auto"` takes the smallest s ≥ 1 that puts the given Δt at `dt_safety` of it.
fn pick_time_step(model: &mut Model, s: &Solver) -> Result<()> {
    if s.mass_scaling == OrAuto::Auto {
        let dt = model.opt.dt;
        let c = critical_dt(model);
        let undamped = c.bars.min(c.creases);
        let factor = if undamped.is_finite() {
            (dt / (s.dt_safety * undamped)).powi(2).max(1.0)
        } else {
            1.0
        };
        for m in &mut model.particle_mass {
            *m *= factor;
        }
        model.opt.mass_scaling = factor;
    }
    let c = critical_dt(model);
    let dt = match s.dt {
        OrAuto::Auto if c.value.is_finite() => s.dt_safety * c.value,
        OrAuto::Auto => {
            return Err(Error::field(
                "solver.dt",
                "\"auto\"",
                "nothing in this model limits the time step; give solver.dt in seconds",
            ))
        }
        OrAuto::Value(dt) => {
            if dt > c.value && !s.allow_unstable_dt {
                return Err(Error::field(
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
    model.opt.sample_steps = ((s.sample_interval / dt).round() as u64).max(1);
    Ok(())
}

/// The contact layers the scene needs (see [`crate::contact::ContactModel`]).
///
/// Rules of `mode = "auto"`: the hinge layer runs if some crease could close through 0 or 2π
/// with the energy the system has: ½·k·ℓ·θN² (or ½·k·ℓ·(2π − θN)²) ≤ the start energy
/// (spring + strain) — no crease can reach an angle whose spring energy exceeds the total.
/// The vertex–panel layer runs if some vertex has a panel it shares no crease or panel with.
/// `"on"` runs both, `"off"` neither; `contact.hinge` / `contact.vertex_panel` override.
fn contact_model(
    model: &Model,
    scene: &Scene,
    pattern: &Pattern,
    crease_panels: Vec<[u32; 2]>,
) -> Result<Option<ContactModel>> {
    let np = model.particles();
    let mut excluded: Vec<Vec<u32>> = vec![Vec::new(); np];
    for (p, tri) in pattern.panels.iter().enumerate() {
        for &v in tri {
            excluded[v as usize].push(p as u32);
        }
    }
    for (n, panels) in model.crease_nodes.iter().zip(&crease_panels) {
        excluded[n[3] as usize].push(panels[0]);
        excluded[n[0] as usize].push(panels[1]);
    }
    // Tied particles sit at one point while their tie holds: they pair as one particle (the
    // smallest of the group), so no pair is made of features that meet at a tie.
    let mut tie_rep: Vec<u32> = (0..np as u32).collect();
    if let Some(c) = &model.constraints {
        for g in c.tie_start.windows(2) {
            let group = &c.tied[g[0] as usize..g[1] as usize];
            let Some(&rep) = group.iter().min() else { continue };
            let union: Vec<u32> = group.iter().flat_map(|&p| excluded[p as usize].clone()).collect();
            for &p in group {
                tie_rep[p as usize] = rep;
                excluded[p as usize].clone_from(&union);
            }
        }
    }
    let mut excluded_start = vec![0u32];
    let mut flat = Vec::new();
    let mut any_pair = false;
    for list in &mut excluded {
        list.sort_unstable();
        list.dedup();
        any_pair |= list.len() < model.panels();
        flat.extend_from_slice(list);
        excluded_start.push(flat.len() as u32);
    }
    let (creases_start, creases_of) = by_particle(np, model.crease_nodes.iter().copied());
    let energy = 1.01 * (model.stored_energy() + model.initial_strain_energy());
    let ramped_to = |c: usize| model.crease_ramps.iter().find(|r| r.crease as usize == c).map(|r| r.to);
    let can_close = (0..model.creases()).any(|c| {
        let kl = model.crease_stiffness[c] * model.crease_length[c];
        let close = |t: f64| 0.5 * kl * t * t <= energy || 0.5 * kl * (TAU - t) * (TAU - t) <= energy;
        // A ramp adds energy and moves the neutral angle: its target counts as reachable.
        close(model.crease_neutral[c]) || ramped_to(c).is_some()
    });
    let cfg = &scene.contact;
    let (hinge, vertex_panel) = match cfg.mode {
        ContactMode::Auto => (can_close, any_pair),
        ContactMode::On => (true, true),
        ContactMode::Off => (false, false),
    };
    let hinge = cfg.hinge.unwrap_or(hinge) && model.creases() > 0;
    let vertex_panel = cfg.vertex_panel.unwrap_or(vertex_panel) && any_pair;
    if !hinge && !vertex_panel {
        return Ok(None);
    }
    let shortest = model.bar_rest_length.iter().cloned().fold(f64::INFINITY, f64::min);
    let longest = model.bar_rest_length.iter().cloned().fold(0.0, f64::max);
    let margin = cfg.margin.unwrap_or(0.1 * shortest);
    let thickness = cfg.thickness.unwrap_or(1e-6 * shortest);
    if thickness >= 0.5 * margin {
        return Err(Error::field(
            "contact.thickness",
            thickness,
            format!("must be below half of contact.margin ({margin:e} m): pairs closer than the margin are the only ones checked"),
        ));
    }
    Ok(Some(ContactModel {
        hinge,
        vertex_panel,
        thickness,
        slack: (1e-3 * thickness).max(1e-12 * longest),
        margin,
        tolerance: 1e-12 * longest,
        max_passes: cfg.max_passes.unwrap_or(2000) as usize,
        crease_panels,
        creases_start,
        creases_of,
        excluded_start,
        excluded: flat,
        tie_rep,
    }))
}
