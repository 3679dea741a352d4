//! The tangent stiffness of a state: the Hessian H = ∇²U of the total potential (bars and crease
//! springs, with the ties and supports of that time), factored, to solve with (a rest shape's
//! sensitivity to its parameters is one solve) and to tell whether a rest state is a minimum
//! (the sign of H's smallest eigenvalue once the rigid-body modes are removed).
//!
//! Without supports H is singular along the six rigid-body motions. Six coordinates of three
//! particles are pinned (a large diagonal penalty), which makes the matrix definite exactly when
//! H is positive semi-definite with no other null direction; eigenvalues are those of H on the
//! motions orthogonal to the rigid-body ones: Lanczos on (H_pinned + σ·I)⁻¹ projected onto that
//! complement (the projected pinned inverse is H's pseudo-inverse when σ = 0).

use crate::error::{Error, Result};
use crate::geometry::{dihedral, unwrap_near};
use crate::integrator::sparse_lu::SparseLu;
use crate::integrator::sparse_system::{Definite, Dofs, SparseSystem};
use crate::model::Model;
use crate::state::State;
use nalgebra::{DMatrix, Vector3};

/// Lanczos iterations for the lowest eigenvalue (each one solve with the factor).
const LANCZOS_STEPS: usize = 40;
/// Lanczos runs with the shift moved next to the estimate, where H is not definite.
const REFINEMENTS: usize = 3;
/// The pinned coordinates' penalty, relative to the largest diagonal entry of H.
const PIN: f64 = 1e12;
/// A rest state is stable when H's smallest eigenvalue is above −this × its largest diagonal
/// entry (rounding of the eigenvalue is about 1e-16 of it).
const STABLE_BELOW: f64 = 1e-12;

/// H at one state, factored: by Cholesky where it is definite (shifted by σ > 0 once
/// [`TangentStiffness::stability`] has looked for the lowest eigenvalue of one that is not).
#[derive(Clone, Debug)]
pub struct TangentStiffness {
    system: SparseSystem,
    /// (entries) H's assembled values, N/m.
    values: Vec<f64>,
    /// Unknowns (3·node + axis) pinned against the rigid-body modes; empty with supports.
    pinned: Vec<u32>,
    /// (6, unknowns) orthonormal basis of the rigid-body motions of the free nodes; empty with
    /// supports.
    rigid: Vec<Vec<f64>>,
    /// The diagonal shift of the factor, N/m: 0 when the pinned H is positive definite, NaN
    /// while no factor exists.
    shift: f64,
    /// H's largest diagonal entry, N/m.
    scale: f64,
    /// The LU factor of the pinned H where it is not definite (the pattern analysed once).
    saddle: Option<SparseLu>,
}

/// The lowest eigenvalue of a state's tangent stiffness and its mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// H's smallest eigenvalue on the motions orthogonal to the rigid-body ones, N/m.
    pub min_eigenvalue: f64,
    /// Whether the state is a minimum: `min_eigenvalue` ≥ −1e-12 × H's largest diagonal entry.
    pub stable: bool,
    /// (particles) the eigenvector of `min_eigenvalue`, unit length over the free nodes, m/m.
    pub mode: Vec<Vector3<f64>>,
}

impl TangentStiffness {
    /// H of `model` at `state`'s positions, with the neutral angles, ties and supports in force
    /// at its time, factored by Cholesky if it is definite.
    pub fn at(model: &Model, state: &State) -> Result<TangentStiffness> {
        if !model.elastic_bars() {
            return Err(Error::Stiffness(
                "rigid bars have no stiffness: use solver.bars = \"elastic\"".into(),
            ));
        }
        let dofs = Dofs::of(model, state.time);
        let system = SparseSystem::new(model, dofs).map_err(Error::Stiffness)?;
        let mut k = TangentStiffness {
            system,
            values: Vec::new(),
            pinned: Vec::new(),
            rigid: Vec::new(),
            shift: 0.0,
            scale: 0.0,
            saddle: None,
        };
        k.update(model, state)?;
        Ok(k)
    }

    /// H at another state of the same model with the same ties and supports (a Newton
    /// iteration's next iterate): the pattern, its ordering and analyses are reused.
    pub fn update(&mut self, model: &Model, state: &State) -> Result<()> {
        let x = &state.position;
        let theta: Vec<f64> = (model.crease_nodes.iter().zip(&state.crease_theta))
            .map(|(n, &was)| {
                let p = n.map(|i| x[i as usize]);
                unwrap_near(dihedral(&p[0], &p[1], &p[2], &p[3]), was)
            })
            .collect();
        let system = &mut self.system;
        system.assemble(model, (x, &theta, state.neutral(model)), 0.0, Definite::Exact);
        self.values = system.values().to_vec();
        self.scale = system.diagonal_max();
        (self.pinned, self.rigid) = if model.constraints.as_ref().is_some_and(|c| !c.fixed.is_empty()) {
            (Vec::new(), Vec::new())
        } else {
            (pin_rigid_modes(&system.dofs, x)?, rigid_basis(&system.dofs, x))
        };
        self.shift = 0.0;
        self.system
            .set_shifted(&self.values, 0.0, (&self.pinned, PIN * self.scale));
        if self.system.factor() {
            return Ok(());
        }
        // Not a minimum: solves use an LU factor of the pinned H, stability() looks for a shift.
        self.shift = f64::NAN;
        let (col_ptr, row_idx) = self.system.pattern();
        if self.saddle.is_none() {
            self.saddle = Some(SparseLu::analyse(col_ptr, row_idx).map_err(Error::Stiffness)?);
        }
        let mut pinned_values = self.values.clone();
        for &u in &self.pinned {
            // The diagonal is the last stored entry of its column (rows ascend).
            pinned_values[col_ptr[u as usize + 1] as usize - 1] += PIN * self.scale;
        }
        if let Some(lu) = self.saddle.as_mut() {
            // A singular H leaves no factor; solve() then says so.
            let _ = lu.factor(&pinned_values);
        }
        Ok(())
    }

    /// Factors H + σ·I with the smallest σ, in decades from 1e-12 of the scale, that makes the
    /// factor exist (nothing to do if H itself factored).
    fn shift_to_definite(&mut self) -> Result<()> {
        if !self.shift.is_nan() {
            return Ok(());
        }
        let mut shift = 1e-12 * self.scale;
        for _ in 0..30 {
            self.system
                .set_shifted(&self.values, shift, (&self.pinned, PIN * self.scale));
            if self.system.factor() {
                self.shift = shift;
                return Ok(());
            }
            shift *= 10.0;
        }
        Err(Error::Stiffness(
            "no shift up to 1e18 of the largest stiffness makes it definite".into(),
        ))
    }

    /// Whether H (pinned against the rigid-body modes) is positive definite: the state is a
    /// strict minimum.
    pub fn definite(&self) -> bool {
        self.shift == 0.0
    }

    /// Solves H·u = f for a load `f` (particles, N; held particles' entries are ignored, a tie
    /// group's summed), with the pinned coordinates held: `u` (particles, m) is the response up
    /// to a rigid-body motion, which shape comparisons remove by alignment. At a strict minimum
    /// by the Cholesky factor; at a saddle (H regular but not definite: a symmetric rest state
    /// that is not a minimum) by a sparse LU factor of H, which gives the stationary point's
    /// response; an error says when H is singular (a zero-stiffness mechanism).
    pub fn solve(&self, f: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>> {
        let dofs = &self.system.dofs;
        let mut rhs = vec![0.0; 3 * dofs.nodes()];
        for (p, fp) in f.iter().enumerate() {
            dofs.add_to_node(p, fp, &mut rhs);
        }
        for &u in &self.pinned {
            rhs[u as usize] = 0.0;
        }
        if self.definite() {
            self.system.solve(&mut rhs);
        } else if !self.saddle.as_ref().is_some_and(|lu| lu.solve(&mut rhs)) {
            return Err(singular());
        }
        Ok(dofs.on_particles(&rhs))
    }

    /// The sensitivity of an objective J of the rest shape to every crease's neutral angle,
    /// dJ/dθN (creases; units of J per rad), by one adjoint solve: at rest ∇U = 0, so
    /// H·dx*/dθN_c = k_c·ℓ_c·∇θ_c and dJ/dθN_c = k_c·ℓ_c·∇θ_c·λ with H·λ = ∂J/∂x.
    /// `dj_dx` (particles) is ∂J/∂x at `state`; J must not change under rigid motions (measure
    /// shapes after alignment, or by distances), which makes the pinned coordinates irrelevant:
    /// ∇θ is orthogonal to the rigid-body modes. At a minimum or a regular saddle
    /// ([`TangentStiffness::solve`]).
    pub fn neutral_angle_sensitivity(&self, model: &Model, state: &State, dj_dx: &[Vector3<f64>]) -> Result<Vec<f64>> {
        let lambda = self.solve(dj_dx)?;
        let x = &state.position;
        Ok((model.crease_nodes.iter().enumerate())
            .map(|(c, n)| {
                let p = n.map(|i| x[i as usize]);
                let (_, grad) = crate::geometry::dihedral_and_gradient(&p[0], &p[1], &p[2], &p[3]);
                let kl = model.crease_stiffness[c] * model.crease_length[c];
                kl * (0..4).map(|a| grad[a].dot(&lambda[n[a] as usize])).sum::<f64>()
            })
            .collect())
    }

    /// The smallest eigenvalue of H orthogonal to the rigid-body modes and its mode: Lanczos
    /// with full reorthogonalisation on the inverse of the factored matrix, restricted to the
    /// motions orthogonal to the rigid ones; the eigenvalue is the Rayleigh quotient vᵀHv/vᵀv of
    /// the Ritz vector v (an upper bound on H's lowest eigenvalue there, so a negative one
    /// proves a saddle). Where the factor had to be shifted, the shift is moved next to that
    /// estimate and the iteration repeated, which converges on the eigenvalue.
    pub fn stability(&mut self) -> Result<Stability> {
        self.shift_to_definite()?;
        let (mut mode, mut rho) = self.lanczos();
        for _ in 0..REFINEMENTS {
            if self.definite() {
                break;
            }
            // A shift just beyond the estimate: the wanted eigenvalue of the inverse dominates.
            let mut shift = 1.25 * rho.abs().max(1e-12 * self.scale);
            let factored = loop {
                self.system
                    .set_shifted(&self.values, shift, (&self.pinned, PIN * self.scale));
                if self.system.factor() {
                    break true;
                }
                if shift > 1e6 * self.scale {
                    break false;
                }
                shift *= 2.0;
            };
            if !factored {
                break;
            }
            self.shift = shift;
            let (m, r) = self.lanczos();
            if r < rho {
                (mode, rho) = (m, r);
            }
        }
        Ok(Stability {
            min_eigenvalue: rho,
            stable: self.definite() && rho >= -STABLE_BELOW * self.scale,
            mode: self.system.dofs.on_particles(&mode),
        })
    }

    /// One Lanczos run on the current factor: the Ritz vector of the largest eigenvalue of its
    /// inverse (3·nodes, unit) and its Rayleigh quotient with H, N/m.
    fn lanczos(&self) -> (Vec<f64>, f64) {
        let n = 3 * self.system.dofs.nodes();
        let free = |v: &mut Vec<f64>| {
            for r in &self.rigid {
                let d: f64 = r.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(r).for_each(|(v, r)| *v -= d * r);
            }
        };
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        // A fixed, irregular start vector: the same result on every run.
        let mut q: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.618_034 + 0.1).sin()).collect();
        free(&mut q);
        let norm = dot(&q, &q).sqrt();
        q.iter_mut().for_each(|v| *v /= norm);
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let (mut alpha, mut beta) = (Vec::new(), Vec::new());
        for _ in 0..LANCZOS_STEPS.min(n) {
            let mut w = q.clone();
            self.system.solve(&mut w);
            free(&mut w);
            let a = dot(&q, &w);
            basis.push(q.clone());
            // Full reorthogonalisation, twice: the Ritz values stay clean.
            for _ in 0..2 {
                for b in &basis {
                    let d = dot(b, &w);
                    w.iter_mut().zip(b).for_each(|(w, b)| *w -= d * b);
                }
            }
            alpha.push(a);
            let b = dot(&w, &w).sqrt();
            if b <= 1e-13 * a.abs() {
                break;
            }
            beta.push(b);
            q = w.iter().map(|v| v / b).collect();
        }
        let m = alpha.len();
        let t = DMatrix::from_fn(m, m, |i, j| match i.abs_diff(j) {
            0 => alpha[i],
            1 => beta[i.min(j)],
            _ => 0.0,
        });
        let eig = t.symmetric_eigen();
        let top = (0..m).fold(0, |best, i| {
            if eig.eigenvalues[i] > eig.eigenvalues[best] {
                i
            } else {
                best
            }
        });
        let mut mode = vec![0.0; n];
        for (j, b) in basis.iter().enumerate() {
            let c = eig.eigenvectors[(j, top)];
            mode.iter_mut().zip(b).for_each(|(m, b)| *m += c * b);
        }
        let norm = dot(&mode, &mode).sqrt();
        mode.iter_mut().for_each(|v| *v /= norm);
        let rho = dot(&mode, &self.system.multiply(&self.values, &mode));
        (mode, rho)
    }
}

/// The error of a solve with a singular H.
fn singular() -> Error {
    Error::Stiffness(
        "the stiffness is singular at this state: it has a zero-stiffness motion besides the rigid-body \
         ones, so its response to a load is not defined"
            .into(),
    )
}

/// The tangent stiffness of `state` and its lowest mode.
pub fn stability(model: &Model, state: &State) -> Result<Stability> {
    TangentStiffness::at(model, state)?.stability()
}

/// Six unknowns that fix the rigid-body modes: all of a node a, two of a node b far from it,
/// one of a node c off their line (the coordinates in which the rigid motions are independent).
fn pin_rigid_modes(dofs: &Dofs, x: &[Vector3<f64>]) -> Result<Vec<u32>> {
    let pos = |n: usize| x[dofs.particle[n] as usize];
    if dofs.nodes() < 3 {
        return Err(Error::Stiffness(format!(
            "{} free particles: too few to remove the rigid-body modes",
            dofs.nodes()
        )));
    }
    let a = 0;
    let b = (0..dofs.nodes())
        .max_by(|&i, &j| (pos(i) - pos(a)).norm().total_cmp(&(pos(j) - pos(a)).norm()))
        .unwrap_or(1);
    let ab = pos(b) - pos(a);
    let c = (0..dofs.nodes())
        .max_by(|&i, &j| {
            ab.cross(&(pos(i) - pos(a)))
                .norm()
                .total_cmp(&ab.cross(&(pos(j) - pos(a))).norm())
        })
        .unwrap_or(2);
    // b's two coordinates across the line ab, c's one out of the plane abc.
    let axis = |v: Vector3<f64>| (0..3).max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs())).unwrap_or(0);
    let along = axis(ab);
    let normal = ab.cross(&(pos(c) - pos(a)));
    let out = axis(normal);
    let (a, b, c) = (a as u32, b as u32, c as u32);
    let mut pinned = vec![3 * a, 3 * a + 1, 3 * a + 2];
    pinned.extend((0..3u32).filter(|&i| i as usize != along).map(|i| 3 * b + i));
    pinned.push(3 * c + out as u32);
    Ok(pinned)
}

/// An orthonormal basis (Gram–Schmidt) of the rigid motions of the free nodes at `x`: three
/// translations and three rotations about their centroid.
fn rigid_basis(dofs: &Dofs, x: &[Vector3<f64>]) -> Vec<Vec<f64>> {
    let nodes = dofs.nodes();
    let pos = |n: usize| x[dofs.particle[n] as usize];
    let centroid = (0..nodes).map(pos).sum::<Vector3<f64>>() / nodes as f64;
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for k in 0..6 {
        let mut v = vec![0.0; 3 * nodes];
        for n in 0..nodes {
            let motion = if k < 3 {
                Vector3::ith(k, 1.0)
            } else {
                Vector3::ith(k - 3, 1.0).cross(&(pos(n) - centroid))
            };
            v[3 * n..3 * n + 3].copy_from_slice(motion.as_slice());
        }
        for b in &basis {
            let d: f64 = b.iter().zip(&v).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(b).for_each(|(v, b)| *v -= d * b);
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-12 {
            v.iter_mut().for_each(|a| *a /= norm);
            basis.push(v);
        }
    }
    basis
}
