//! Rigid bars: after each step the predicted positions are projected back onto every bar's
//! rest length (SHAKE, Ryckaert, Ciccotti & Berendsen 1977), so the bars' axial stiffness no
//! longer limits Δt; only the creases and the damping do.
//!
//! With C_b(x) = (|x_p − x_q|² − ℓ0²)/(2ℓ0) and G = ∇C at the start of the step x⁰, the
//! corrected positions are x = x̃ + M⁻¹·Gᵀ·λ, the constraint forces of massless rigid links
//! (momentum is kept; directions from x⁰ make the scheme symplectic, so energy does not
//! drift), with λ (bars) solving C(x) = 0. The multipliers are found by Newton iterations
//! λ ← λ − B⁻¹·C(x) with the bar–bar coupling matrix B = ∇C(x)·M⁻¹·Gᵀ, factorised
//! (`bar_factor.rs`: an LU, as B is not symmetric; the envelope LU on small patterns, faer's
//! sparse LU on large ones) and kept over iterations and steps as long as it still contracts
//! the error fast (quasi-Newton), refreshed when it does not. Gauss–Seidel sweeps, the usual
//! alternative, need hundreds of sweeps per step here: the folded Resch state has coincident
//! vertices (nearly dependent bars) and the sheet's long-wavelength errors decay slowly.
//!
//! The iteration starts from the previous step's λ (kept in the state): in the mass-scaled
//! regime the constraint forces change little per step and one or two solves suffice.

use super::bar_factor::BarFactor;
use crate::model::{Groups, Model};
use nalgebra::Vector3;

/// Iterations with one factorisation before it is refreshed at the current configuration
/// (earlier if the last step needed more than half as many).
const REFRESH_AFTER: u32 = 20;

/// Most halvings of a Newton step that does not reduce the error.
const MAX_HALVINGS: u32 = 8;

/// The cost of the rigid-bar projection over a run (fields in alphabetical order: the
/// summary's JSON keys come out sorted).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RigidStats {
    /// Projections after contact corrections (contact with rigid bars).
    pub contact_projections: u64,
    /// Largest relative bar length error the contact-strained steps left.
    pub contact_strain: f64,
    /// Steps that ended on contact with bars strained (rigid bars and contact could not both
    /// hold within the rounds of a step).
    pub contact_strained_steps: u64,
    /// Stored entries of the projection's LU factor: L below the diagonal, and U (faer's: the
    /// nonzeros of its first factor).
    pub factor_size: usize,
    /// Factorisations of the bar coupling matrix.
    pub factorisations: u64,
    /// Projections SHAKE could not solve, done by the nearest-point fallback.
    pub fallbacks: u64,
    /// Linear solves (Newton iterations).
    pub solves: u64,
    /// Steps split into sub-steps (`solver.max_step_rotation_deg`).
    pub split_steps: u64,
    /// Sub-steps of those steps.
    pub substeps: u64,
}

/// How the projection of one step ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Projection {
    /// Quasi-Newton iterations (linear solves) this step.
    pub(crate) iterations: u32,
    /// Whether every bar ended within `opt.rigid_tolerance`.
    pub(crate) converged: bool,
    /// The bar with the largest relative length error at the last check.
    pub(crate) worst_bar: u32,
    /// Its relative length error |C_b|/ℓ0.
    pub(crate) worst_strain: f64,
    /// Whether SHAKE failed and the nearest-point projection took over.
    pub(crate) fallback: bool,
}

/// Working buffers and the factorisation of the rigid-bar projection, owned by the stepper.
#[derive(Clone, Debug)]
pub(crate) struct RigidBars {
    /// (particles + 1) CSR offsets into `particle_bars`.
    particle_start: Vec<u32>,
    /// Bars at each particle with the sign of ∂C_b/∂x_p (+1 for node 0, −1 for node 1).
    particle_bars: Vec<(u32, f64)>,
    /// Pattern, ordering and factor of B.
    factor: BarFactor,
    /// Factor of the symmetric B = ∇C·M⁻¹·∇Cᵀ (+ a small ridge) at the last projection's
    /// result, for the contact mobility ([`BarMobility`]); built on first use after each
    /// projection.
    mobility: BarFactor,
    /// Whether `mobility` holds the factor for the current projection.
    mobility_fresh: bool,
    /// Whether `factor` holds a factor.
    factored: bool,
    /// Iterations the last step needed: many mean the factor is stale.
    last_iterations: u32,
    /// (bars) ∇_p C_b = (x⁰_p − x⁰_q)/ℓ0 at the start of the step: the force directions.
    grad0: Vec<Vector3<f64>>,
    /// (bars) ∇_p C_b = (x_p − x_q)/ℓ0 at the current iterate.
    grad: Vec<Vector3<f64>>,
    /// (bars) residual C_b, then the solve's result.
    rhs: Vec<f64>,
    /// (bars) the Newton step δ being applied.
    delta: Vec<f64>,
    /// (bars) working buffer of the envelope's solve, overwritten by each solve.
    work: Vec<f64>,
    /// (bars × 2) bar ends, each tied particle replaced by its group's first particle.
    node: Vec<[u32; 2]>,
    /// (particles) the prediction before any correction, m (kept for the fallback).
    predicted: Vec<Vector3<f64>>,
    /// (particles) inverse mass of each particle's group (0 for fixed particles), 1/kg.
    inv_mass: Vec<f64>,
    /// (member, first) of every tied particle that is not its group's first.
    followers: Vec<(u32, u32)>,
    /// Tie groups already released when this solver was built.
    released: usize,
    /// What the projection cost so far (all steps since this solver was built).
    pub(crate) stats: RigidStats,
    /// Such steps in a row up to the last one (0 if it ended with the bars within tolerance),
    /// and the relative length error and bar of the last: the run stops once they persist
    /// (`crate::run`, `CONTACT_STRAINED_STEPS`).
    pub(crate) contact_strained_run: (u32, f64, u32),
}

impl RigidBars {
    /// The coupling pattern of `model`'s bars (bars sharing a particle) and its ordering.
    /// Tied particles (locks not yet released at time `t`) act as one particle of their
    /// summed mass, fixed ones as infinitely heavy.
    pub(crate) fn new(model: &Model, t: f64) -> RigidBars {
        let np = model.particles();
        let Groups {
            first,
            inv_mass,
            followers,
        } = Groups::of(model, t);
        let released = model.constraints.as_ref().map_or(0, |c| c.released_by(t));
        let node: Vec<[u32; 2]> = model.bar_nodes.iter().map(|n| n.map(|p| first[p as usize])).collect();
        let mut per: Vec<Vec<(u32, f64)>> = vec![Vec::new(); np];
        for (b, &[p, q]) in node.iter().enumerate() {
            per[p as usize].push((b as u32, 1.0));
            per[q as usize].push((b as u32, -1.0));
        }
        let mut particle_start = vec![0u32];
        let mut particle_bars = Vec::new();
        for list in &per {
            particle_bars.extend_from_slice(list);
            particle_start.push(particle_bars.len() as u32);
        }
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); model.bars()];
        for list in &per {
            for &(b, _) in list {
                adj[b as usize].extend(list.iter().map(|&(c, _)| c).filter(|&c| c != b));
            }
        }
        let mut adj_start = vec![0u32];
        let mut flat = Vec::new();
        for mut list in adj {
            list.sort_unstable();
            list.dedup();
            flat.extend_from_slice(&list);
            adj_start.push(flat.len() as u32);
        }
        RigidBars {
            particle_start,
            particle_bars,
            factor: BarFactor::new(&adj_start, &flat, false),
            mobility: BarFactor::new(&adj_start, &flat, true),
            mobility_fresh: false,
            factored: false,
            last_iterations: 0,
            grad0: vec![Vector3::zeros(); model.bars()],
            grad: vec![Vector3::zeros(); model.bars()],
            rhs: vec![0.0; model.bars()],
            delta: vec![0.0; model.bars()],
            work: Vec::with_capacity(model.bars()),
            predicted: Vec::with_capacity(np),
            node,
            inv_mass,
            followers,
            released,
            stats: RigidStats::default(),
            contact_strained_run: (0, 0.0, 0),
        }
    }

    /// Tie groups already released when this solver was built (a release rebuilds it).
    pub(crate) fn released(&self) -> usize {
        self.released
    }

    /// Assembles B = ∇C(x)·M⁻¹·Gᵀ from `grad` and `grad0` and factorises it.
    fn refactor(&mut self) {
        let env = &mut self.factor;
        env.clear();
        assemble(
            |i, j, v| env.add(i, j, v),
            (&self.particle_start, &self.particle_bars),
            &self.inv_mass,
            &self.grad,
            &self.grad0,
        );
        env.factor();
        self.factored = true;
        self.stats.factorisations += 1;
        self.stats.factor_size = env.factor_size();
    }

    /// Projects `x1` (the prediction at step n+1) onto the bar lengths: SHAKE, and where SHAKE
    /// has no solution, the nearest configuration with those lengths.
    ///
    /// SHAKE moves particles along the bar directions at the start of the step. When a step
    /// turns bars far out of the plane they span at the start (a near-flat vertex of a sheet
    /// that snaps open: the bars at a flat vertex cannot correct an out-of-plane length error
    /// to first order), no multipliers reach the lengths. The fallback then projects the
    /// prediction onto the lengths along the bar directions of each iterate (Gauss–Newton on
    /// the mass-weighted distance): it always has a nearby solution, keeps linear momentum,
    /// and can only take energy out (the removed velocity component is booked by the energy
    /// ledger as part of the balance); its multipliers are not forces, so the next step starts
    /// from λ = 0.
    pub(crate) fn project(
        &mut self,
        model: &Model,
        x0: &[Vector3<f64>],
        x1: &mut [Vector3<f64>],
        lambda: &mut [f64],
    ) -> Projection {
        self.project_from(model, x0, x1, lambda, true)
    }

    /// Projects `x1` back onto the bar lengths after something else moved it in the same step
    /// (contact): SHAKE from a zero increment of the multipliers `lambda`, which already hold
    /// this step's constraint forces (applying them again would move the particles twice), and
    /// which it updates. Counted in `contact_projections`.
    pub(crate) fn project_again(
        &mut self,
        model: &Model,
        x0: &[Vector3<f64>],
        x1: &mut [Vector3<f64>],
        lambda: &mut [f64],
    ) -> Projection {
        self.stats.contact_projections += 1;
        self.project_from(model, x0, x1, lambda, false)
    }

    /// The relative length error of the worst bar at `x1` and the bar.
    pub(crate) fn worst_strain(&mut self, model: &Model, x1: &[Vector3<f64>]) -> (f64, u32) {
        self.residual(model, x1)
    }

    /// [`Self::project`], applying `lambda` first as a warm start if `warm`.
    fn project_from(
        &mut self,
        model: &Model,
        x0: &[Vector3<f64>],
        x1: &mut [Vector3<f64>],
        lambda: &mut [f64],
        warm: bool,
    ) -> Projection {
        self.mobility_fresh = false;
        self.predicted.clear();
        self.predicted.extend_from_slice(x1);
        let out = self.shake(model, x0, x1, lambda, warm);
        if out.converged || !out.worst_strain.is_finite() {
            return out;
        }
        x1.copy_from_slice(&self.predicted);
        lambda.fill(0.0);
        self.stats.fallbacks += 1;
        let mut near = self.nearest(model, x1);
        near.iterations += out.iterations;
        near
    }

    /// The nearest-point projection: Newton with the directions of the current iterate.
    fn nearest(&mut self, model: &Model, x1: &mut [Vector3<f64>]) -> Projection {
        let tol = model.opt.rigid_tolerance;
        let mut out = Projection {
            iterations: 0,
            converged: false,
            worst_bar: 0,
            worst_strain: 0.0,
            fallback: true,
        };
        (out.worst_strain, out.worst_bar) = self.residual(model, x1);
        loop {
            let done = out.worst_strain <= tol;
            if done || out.iterations >= model.opt.rigid_max_iterations || !out.worst_strain.is_finite() {
                out.converged = done;
                // The factor is of the fallback's matrix: the next SHAKE builds its own.
                self.factored = false;
                self.place_followers(x1);
                return out;
            }
            self.grad0.copy_from_slice(&self.grad);
            self.refactor();
            self.newton_step(model, x1, &mut out);
            out.iterations += 1;
            self.stats.solves += 1;
        }
    }

    /// SHAKE: along the directions at `x0` (step n), starting from the multipliers `lambda`
    /// (bars, kg·m) of the last step (applied first if `warm`), which it updates.
    fn shake(
        &mut self,
        model: &Model,
        x0: &[Vector3<f64>],
        x1: &mut [Vector3<f64>],
        lambda: &mut [f64],
        warm: bool,
    ) -> Projection {
        let tol = model.opt.rigid_tolerance;
        let inv_mass = std::mem::take(&mut self.inv_mass);
        let w = |p: u32| inv_mass[p as usize];
        // Warm start: last step's constraint forces, x = x̃ + M⁻¹·Gᵀ·λ.
        for (b, &[p, q]) in self.node.iter().enumerate() {
            self.grad0[b] = (x0[p as usize] - x0[q as usize]) / model.bar_rest_length[b];
            if warm {
                let f = self.grad0[b] * lambda[b];
                x1[p as usize] += f * w(p);
                x1[q as usize] -= f * w(q);
            }
        }
        let mut out = Projection {
            iterations: 0,
            converged: false,
            worst_bar: 0,
            worst_strain: 0.0,
            fallback: false,
        };
        // A factor that needed many iterations last step is refreshed before this one.
        let mut stale = self.last_iterations > REFRESH_AFTER / 2;
        let mut since_refresh = 0;
        let mut previous = f64::INFINITY;
        self.inv_mass = inv_mass;
        (out.worst_strain, out.worst_bar) = self.residual(model, x1);
        loop {
            let done = out.worst_strain <= tol;
            if done || out.iterations >= model.opt.rigid_max_iterations || !out.worst_strain.is_finite() {
                out.converged = done;
                self.last_iterations = out.iterations;
                self.place_followers(x1);
                return out;
            }
            // Refresh a factor that no longer contracts the error fast (quasi-Newton → Newton).
            stale |= !self.factored || since_refresh >= REFRESH_AFTER || out.worst_strain > 0.7 * previous;
            if stale {
                self.refactor();
                since_refresh = 0;
                stale = false;
            }
            previous = out.worst_strain;
            let scale = self.newton_step(model, x1, &mut out);
            stale |= scale < 1.0;
            for (l, d) in lambda.iter_mut().zip(&self.delta) {
                *l -= scale * d;
            }
            out.iterations += 1;
            since_refresh += 1;
            self.stats.solves += 1;
        }
    }

    /// One damped Newton step with the current factor: x ← x − s·M⁻¹·Gᵀ·δ, δ = B⁻¹·C(x),
    /// halving s until the error drops (far from the solution a full step can overshoot).
    /// Updates `out`'s worst bar and returns s.
    fn newton_step(&mut self, model: &Model, x1: &mut [Vector3<f64>], out: &mut Projection) -> f64 {
        self.factor.solve(&mut self.rhs, &mut self.work);
        std::mem::swap(&mut self.rhs, &mut self.delta);
        let mut scale = 1.0;
        for attempt in 0..=MAX_HALVINGS {
            self.displace(x1, scale);
            let (worst, bar) = self.residual(model, x1);
            if worst < out.worst_strain || attempt == MAX_HALVINGS {
                (out.worst_strain, out.worst_bar) = (worst, bar);
                break;
            }
            self.displace(x1, -scale);
            scale *= 0.5;
        }
        scale
    }

    /// Puts every tied particle on its group's first particle.
    fn place_followers(&self, x1: &mut [Vector3<f64>]) {
        for &(p, first) in &self.followers {
            x1[p as usize] = x1[first as usize];
        }
    }

    /// x ← x − s·M⁻¹·Gᵀ·δ with δ = `self.delta`.
    fn displace(&self, x1: &mut [Vector3<f64>], scale: f64) {
        for (b, &[p, q]) in self.node.iter().enumerate() {
            let f = self.grad0[b] * (scale * self.delta[b]);
            x1[p as usize] -= f * self.inv_mass[p as usize];
            x1[q as usize] += f * self.inv_mass[q as usize];
        }
    }

    /// Fills `rhs` with C(x) and `grad` with ∇C(x); returns the largest relative length error
    /// (infinite if any is not finite) and its bar.
    fn residual(&mut self, model: &Model, x1: &[Vector3<f64>]) -> (f64, u32) {
        let mut worst = (0.0, 0);
        for (b, &[p, q]) in self.node.iter().enumerate() {
            let rest = model.bar_rest_length[b];
            let d = x1[p as usize] - x1[q as usize];
            let c = (d.norm_squared() - rest * rest) / (2.0 * rest);
            self.grad[b] = d / rest;
            self.rhs[b] = c;
            let strain = c.abs() / rest;
            if strain > worst.0 || strain.is_nan() {
                worst = (if strain.is_finite() { strain } else { f64::INFINITY }, b as u32);
            }
        }
        worst
    }
}

/// Assembles A = L·M⁻¹·Rᵀ by calls `add(i, j, value)` (1/kg), where bar b's rows of L and R hold
/// ±`left[b]` and ±`right[b]` at its two ends (CSR `bars` of each particle's bars with the
/// sign of ∂C_b/∂x_p, inverse masses `inv_mass`); returns the largest diagonal entry.
fn assemble(
    mut add: impl FnMut(u32, u32, f64),
    (start, bars_of): (&[u32], &[(u32, f64)]),
    inv_mass: &[f64],
    left: &[Vector3<f64>],
    right: &[Vector3<f64>],
) -> f64 {
    let mut largest: f64 = 0.0;
    for (p, &w) in inv_mass.iter().enumerate() {
        let bars = &bars_of[start[p] as usize..start[p + 1] as usize];
        for (a, &(b, sb)) in bars.iter().enumerate() {
            let (lb, rb) = (left[b as usize], right[b as usize]);
            let d = w * lb.dot(&rb);
            add(b, b, d);
            largest = largest.max(d);
            for &(c, sc) in &bars[a + 1..] {
                let s = w * sb * sc;
                add(b, c, s * lb.dot(&right[c as usize]));
                add(c, b, s * left[c as usize].dot(&rb));
            }
        }
    }
    largest
}

/// The rigid bars as the contact solve's mobility: a contact push moves the particles only as
/// the bars let them, to first order (u ← u − M⁻¹·∇Cᵀ·B⁻¹·∇C·u with the symmetric
/// B = ∇C·M⁻¹·∇Cᵀ at the last projection's result), so contact and bar lengths are corrected
/// together. The
/// projection after contact ([`RigidBars::project_again`]) then removes the second-order rest.
pub(crate) struct BarMobility<'a> {
    /// The solver whose factor and bar directions are used.
    pub(crate) rigid: &'a mut RigidBars,
    /// The model the solver was built for.
    pub(crate) model: &'a Model,
}

/// Ridge added to the mobility's B, relative to its largest diagonal entry: coincident
/// vertices make bars dependent (B singular), and the ridge keeps the constrained response
/// bounded by the free one (the projector stays a contraction) where a floored pivot would
/// amplify rounding by its inverse.
const MOBILITY_RIDGE: f64 = 1e-9;

impl RigidBars {
    /// Assembles and factors the symmetric B = ∇C·M⁻¹·∇Cᵀ + ridge at the current `grad`.
    fn refactor_mobility(&mut self, model: &Model) {
        let env = &mut self.mobility;
        let bars = (&self.particle_start[..], &self.particle_bars[..]);
        env.clear();
        let largest = assemble(|i, j, v| env.add(i, j, v), bars, &self.inv_mass, &self.grad, &self.grad);
        for b in 0..model.bars() as u32 {
            env.add(b, b, MOBILITY_RIDGE * largest);
        }
        env.factor();
        self.mobility_fresh = true;
        self.stats.factorisations += 1;
    }
}

impl crate::contact::solve::Mobility for BarMobility<'_> {
    fn constrain(&mut self, u: &mut [Vector3<f64>]) {
        let r = &mut *self.rigid;
        if !r.mobility_fresh {
            r.refactor_mobility(self.model);
        }
        for (b, &[p, q]) in r.node.iter().enumerate() {
            r.rhs[b] = r.grad[b].dot(&(u[p as usize] - u[q as usize]));
        }
        r.mobility.solve(&mut r.rhs, &mut r.work);
        for (b, &[p, q]) in r.node.iter().enumerate() {
            let f = r.grad[b] * r.rhs[b];
            u[p as usize] -= f * r.inv_mass[p as usize];
            u[q as usize] += f * r.inv_mass[q as usize];
        }
    }
}
