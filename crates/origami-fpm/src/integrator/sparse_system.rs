//! The implicit solver's linear system: the Newton matrix of the incremental potential on the
//! free degrees of freedom, in a sparsity pattern fixed by the elements, and its sparse
//! Cholesky factor ([`super::sparse_cholesky`]: analysed once per pattern, reused by every
//! factorisation).

// Per-particle loops index several per-particle arrays by the particle id.
#![allow(clippy::needless_range_loop)]

use super::sparse_cholesky::SparseCholesky;
use crate::forces::hessian::{bar_stiffness, bar_stiffness_at_tension, dihedral_hessian, Matrix12};
use crate::model::{Groups, Model};
use nalgebra::Vector3;
use std::collections::HashMap;

/// No degree of freedom: a held particle, or a skipped matrix entry.
pub(crate) const NONE: u32 = u32::MAX;

/// The free degrees of freedom at one time: a node per tie group held then (its first
/// particle stands for it) and per other particle, none for held particles (supports).
#[derive(Clone, Debug)]
pub(crate) struct Dofs {
    /// (particles) the node each particle moves with, or [`NONE`] if it is held.
    pub(crate) node: Vec<u32>,
    /// (nodes) the particle standing for each node (the first of its tie group).
    pub(crate) particle: Vec<u32>,
    /// (nodes) mass of each node: its tie group's summed mass, kg.
    pub(crate) mass: Vec<f64>,
}

impl Dofs {
    /// The nodes of `model` while the ties held at time `t` (s) hold.
    pub(crate) fn of(model: &Model, t: f64) -> Dofs {
        let groups = Groups::of(model, t);
        let np = model.particles();
        let mut node_of_first = vec![NONE; np];
        let (mut particle, mut mass) = (Vec::new(), Vec::new());
        for p in 0..np {
            let first = groups.first[p] as usize;
            if first == p && groups.inv_mass[p] > 0.0 {
                node_of_first[p] = particle.len() as u32;
                particle.push(p as u32);
                mass.push(1.0 / groups.inv_mass[p]);
            }
        }
        let node = (0..np).map(|p| node_of_first[groups.first[p] as usize]).collect();
        Dofs { node, particle, mass }
    }

    /// Number of nodes (three unknowns each).
    pub(crate) fn nodes(&self) -> usize {
        self.particle.len()
    }

    /// Node `n`'s three entries of `u` (3·nodes).
    pub(crate) fn node_vector(u: &[f64], n: usize) -> Vector3<f64> {
        Vector3::new(u[3 * n], u[3 * n + 1], u[3 * n + 2])
    }

    /// Adds particle `p`'s vector `v` to its node's entries of `out` (3·nodes): a tie group's
    /// vectors sum; a held particle's is dropped.
    pub(crate) fn add_to_node(&self, p: usize, v: &Vector3<f64>, out: &mut [f64]) {
        let n = self.node[p];
        if n != NONE {
            for k in 0..3 {
                out[3 * n as usize + k] += v[k];
            }
        }
    }

    /// The node values `u` (3·nodes) on the particles: a tie group's to each member, 0 for
    /// held particles.
    pub(crate) fn on_particles(&self, u: &[f64]) -> Vec<Vector3<f64>> {
        (self.node.iter())
            .map(|&n| match n {
                NONE => Vector3::zeros(),
                n => Dofs::node_vector(u, n as usize),
            })
            .collect()
    }
}

/// The matrix, its pattern and its factor.
#[derive(Clone, Debug)]
pub(crate) struct SparseSystem {
    /// The free degrees of freedom the matrix is over.
    pub(crate) dofs: Dofs,
    /// (3·nodes + 1) CSC column starts of the upper triangle.
    col_ptr: Vec<u32>,
    /// (entries) row of each stored entry, ascending within a column.
    row_idx: Vec<u32>,
    /// (entries) the matrix, N/m (kg/s² on the mass term).
    values: Vec<f64>,
    /// (3·nodes) index of each diagonal entry in `values`.
    diagonal: Vec<u32>,
    /// Where the stored entries of each bar's 6×6 block (p then q, three rows each) go: none
    /// for a held particle's or for the lower copy of a symmetric pair.
    bar_entry: Blocks,
    /// The same for each crease's 12×12 block over (i, j, k, l).
    crease_entry: Blocks,
    /// Contact pairs in the pattern besides the elements: each one's four particles.
    pairs: Vec<[u32; 4]>,
    /// Where each of `pairs` is in it.
    pair_slot: HashMap<[u32; 4], u32>,
    /// The same for each pair's 12×12 block.
    pair_entry: Blocks,
    /// The pattern's Cholesky analysis and the last factor.
    cholesky: SparseCholesky,
}

/// Whether the element Hessians are made positive semi-definite before assembly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Definite {
    /// The exact Hessian (the bars' compressive transverse term and the creases' curvature
    /// term kept): Newton's quadratic convergence, while the sum stays definite.
    Exact,
    /// The bars' compressive transverse term clamped at 0, the creases exact: definite
    /// wherever the bars' compression is what made the exact matrix indefinite, at no cost.
    BarsClamped,
    /// Each element's Hessian projected to its positive semi-definite part (negative
    /// eigenvalues set to 0; projected Newton): always definite with the mass term.
    Projected,
}

impl SparseSystem {
    /// The pattern of `model`'s elements on `dofs`, and its symbolic factorisation (which
    /// fails only when memory runs out: the message says so).
    pub(crate) fn new(model: &Model, dofs: Dofs) -> Result<SparseSystem, String> {
        SparseSystem::with_pairs(model, dofs, Vec::new())
    }

    /// The same pattern with the blocks of the contact pairs `pairs` (each one's four
    /// particles) added.
    pub(crate) fn with_pairs(model: &Model, dofs: Dofs, pairs: Vec<[u32; 4]>) -> Result<SparseSystem, String> {
        let n = 3 * dofs.nodes();
        let mut rows: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (c, column) in rows.iter_mut().enumerate() {
            column.push(c as u32);
        }
        let elements = (model.bar_nodes.iter().map(|b| &b[..]))
            .chain(model.crease_nodes.iter().map(|c| &c[..]))
            .chain(pairs.iter().map(|c| &c[..]));
        for nodes in elements {
            for_entries(&dofs, nodes, |_, row, col| rows[col as usize].push(row));
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0u32);
        for column in &mut rows {
            column.sort_unstable();
            column.dedup();
            row_idx.extend_from_slice(column);
            col_ptr.push(row_idx.len() as u32);
        }
        let find = |row: u32, col: u32| {
            let (a, b) = (col_ptr[col as usize] as usize, col_ptr[col as usize + 1] as usize);
            a as u32 + row_idx[a..b].binary_search(&row).expect("entry in the pattern") as u32
        };
        let diagonal = (0..n as u32).map(|c| find(c, c)).collect();
        let blocks = |elements: &mut dyn Iterator<Item = &[u32]>| {
            let mut b = Blocks {
                start: vec![0],
                ..Blocks::default()
            };
            let mut one = Vec::new();
            for nodes in elements {
                let w = 3 * nodes.len();
                one.clear();
                for_entries(&dofs, nodes, |local, row, col| {
                    one.push(((local.0 * w + local.1) as u8, find(row, col)))
                });
                // In the block's row-major order: an entry two of its particles share (a tie
                // group) takes their terms in that order.
                one.sort_unstable_by_key(|&(l, _)| l);
                b.local.extend(one.iter().map(|&(l, _)| l));
                b.entry.extend(one.iter().map(|&(_, e)| e));
                b.start.push(b.entry.len() as u32);
            }
            b
        };
        let bar_entry = blocks(&mut model.bar_nodes.iter().map(|b| &b[..]));
        let crease_entry = blocks(&mut model.crease_nodes.iter().map(|c| &c[..]));
        let pair_entry = blocks(&mut pairs.iter().map(|c| &c[..]));
        let values = vec![0.0; row_idx.len()];
        // faer's supernodal factor on these patterns (an 8-loop run to rest takes a third of
        // the time the simplicial one needs).
        let cholesky = SparseCholesky::analyse(&col_ptr, &row_idx)?;
        Ok(SparseSystem {
            dofs,
            col_ptr,
            row_idx,
            values,
            diagonal,
            bar_entry,
            crease_entry,
            pair_slot: (pairs.iter().enumerate()).map(|(k, &p)| (p, k as u32)).collect(),
            pairs,
            pair_entry,
            cholesky,
        })
    }

    /// The largest diagonal entry of the assembled matrix, N/m.
    pub(crate) fn diagonal_max(&self) -> f64 {
        self.diagonal
            .iter()
            .map(|&d| self.values[d as usize])
            .fold(0.0, f64::max)
    }

    /// The contact pairs the pattern holds besides the elements.
    pub(crate) fn pairs(&self) -> &[[u32; 4]] {
        &self.pairs
    }

    /// Where the pair over `nodes` is among [`SparseSystem::pairs`], if the pattern holds it.
    pub(crate) fn pair_slot(&self, nodes: &[u32; 4]) -> Option<usize> {
        self.pair_slot.get(nodes).map(|&k| k as usize)
    }

    /// Adds κ·(c⊗n)(c⊗n)ᵀ, the Hessian of ½κ·g² for the gap g = Σᵢ cᵢ·n·xᵢ over pair k's
    /// particles (N/m), to the assembled matrix.
    pub(crate) fn add_pair(&mut self, k: usize, c: &[f64; 4], n: &Vector3<f64>, kappa: f64) {
        let nn = n * n.transpose() * kappa;
        let entry = self.pair_entry.of(k);
        add_block(&mut self.values, entry, 12, |r, col| {
            c[r / 3] * c[col / 3] * nn[(r % 3, col % 3)]
        });
    }

    /// Adds k·g·gᵀ for the gradient g (over crease c's particles i, j, k, l) of a quantity
    /// of that crease (N/m) to the assembled matrix.
    pub(crate) fn add_crease_outer(&mut self, c: usize, g: &[Vector3<f64>; 4], k: f64) {
        let entry = self.crease_entry.of(c);
        add_block(&mut self.values, entry, 12, |r, col| {
            k * g[r / 3][r % 3] * g[col / 3][col % 3]
        });
    }

    /// Stored entries of the upper triangle.
    pub(crate) fn entries(&self) -> usize {
        self.values.len()
    }

    /// Assembles `mass_factor`·M + ∇²U at `x` (m) with the neutral angles `neutral` and the
    /// crease angles `theta` (rad) of that configuration, without factoring it
    /// ([`SparseSystem::factor`]).
    pub(crate) fn assemble(
        &mut self,
        model: &Model,
        at: (&[Vector3<f64>], &[f64], &[f64]),
        mass_factor: f64,
        definite: Definite,
    ) {
        self.assemble_at_tension(model, at, mass_factor, definite, None);
    }

    /// [`SparseSystem::assemble`] with each bar's transverse stiffness taken from its tension
    /// in `tension` (bars, N) where given, from its length otherwise.
    pub(crate) fn assemble_at_tension(
        &mut self,
        model: &Model,
        (x, theta, neutral): (&[Vector3<f64>], &[f64], &[f64]),
        mass_factor: f64,
        definite: Definite,
        tension: Option<&[f64]>,
    ) {
        self.values.fill(0.0);
        for (node, &m) in self.dofs.mass.iter().enumerate() {
            for a in 0..3 {
                self.values[self.diagonal[3 * node + a] as usize] += mass_factor * m;
            }
        }
        if model.elastic_bars() {
            for (b, &[p, q]) in model.bar_nodes.iter().enumerate() {
                let (xp, xq) = (&x[p as usize], &x[q as usize]);
                let (ea, rest) = (model.bar_ea[b], model.bar_rest_length[b]);
                let clamp = definite != Definite::Exact;
                let k = match tension {
                    Some(t) => bar_stiffness_at_tension(xp, xq, ea, rest, t[b], clamp),
                    None => bar_stiffness(xp, xq, ea, rest, clamp),
                };
                let entry = self.bar_entry.of(b);
                add_block(&mut self.values, entry, 6, |r, c| {
                    let sign = if (r < 3) == (c < 3) { 1.0 } else { -1.0 };
                    sign * k[(r % 3, c % 3)]
                });
            }
        }
        for (c, nodes) in model.crease_nodes.iter().enumerate() {
            let entry = self.crease_entry.of(c);
            let offset = theta[c] - neutral[c];
            let kl = model.crease_stiffness[c] * model.crease_length[c];
            let p = nodes.map(|n| x[n as usize]);
            let (g, h) = dihedral_hessian(&p[0], &p[1], &p[2], &p[3]);
            let spring = |r: usize, col: usize| crease_hessian_entry((&g, &h), offset, kl, (r, col));
            if definite == Definite::Projected {
                let mut eig = Matrix12::from_fn(spring).symmetric_eigen();
                eig.eigenvalues.iter_mut().for_each(|v| *v = v.max(0.0));
                let h = eig.recompose();
                add_block(&mut self.values, entry, 12, |r, col| h[(r, col)]);
            } else {
                // Only the stored entries are formed.
                add_block(&mut self.values, entry, 12, spring);
            }
        }
    }

    /// The product A·v of the symmetric matrix whose upper triangle `values` holds (in this
    /// pattern) with `v` (3·nodes).
    pub(crate) fn multiply(&self, values: &[f64], v: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; v.len()];
        for col in 0..v.len() {
            let (a, b) = (self.col_ptr[col] as usize, self.col_ptr[col + 1] as usize);
            for e in a..b {
                let row = self.row_idx[e] as usize;
                y[row] += values[e] * v[col];
                if row != col {
                    y[col] += values[e] * v[row];
                }
            }
        }
        y
    }

    /// (stored entries) the assembled matrix's values, N/m.
    pub(crate) fn values(&self) -> &[f64] {
        &self.values
    }

    /// The upper triangle's CSC pattern: (3·nodes + 1) column starts and (entries) rows.
    pub(crate) fn pattern(&self) -> (&[u32], &[u32]) {
        (&self.col_ptr, &self.row_idx)
    }

    /// Sets the matrix to `values` (a copy of [`SparseSystem::values`]) plus `shift` on every
    /// diagonal entry and `pin` on the diagonal entries of the unknowns `pinned`.
    pub(crate) fn set_shifted(&mut self, values: &[f64], shift: f64, (pinned, pin): (&[u32], f64)) {
        self.values.copy_from_slice(values);
        for &d in &self.diagonal {
            self.values[d as usize] += shift;
        }
        for &u in pinned {
            self.values[self.diagonal[u as usize] as usize] += pin;
        }
    }

    /// Factors the assembled matrix; false if it is not positive definite.
    pub(crate) fn factor(&mut self) -> bool {
        self.cholesky.factor(&self.values, 0.0)
    }

    /// Whether a factor is at hand (the last assembly was positive definite).
    pub(crate) fn factored(&self) -> bool {
        self.cholesky.factored()
    }

    /// Solves the last factored matrix against `rhs` (3·nodes), in place.
    pub(crate) fn solve(&self, rhs: &mut [f64]) {
        self.cholesky.solve(rhs);
    }
}

/// Where the stored entries of a family of element blocks go in the matrix's values: element
/// k's are `local[start[k]..start[k + 1]]` (row·w + column in its w×w block, ascending) and the
/// same range of `entry` (their indices in the values).
#[derive(Clone, Debug, Default)]
struct Blocks {
    /// (elements + 1) where each element's entries start.
    start: Vec<u32>,
    /// (stored entries) place in the element's block.
    local: Vec<u8>,
    /// (stored entries) index in the matrix's values.
    entry: Vec<u32>,
}

impl Blocks {
    /// Element k's stored entries: their places in its block and in the values.
    fn of(&self, k: usize) -> (&[u8], &[u32]) {
        let (a, b) = (self.start[k] as usize, self.start[k + 1] as usize);
        (&self.local[a..b], &self.entry[a..b])
    }
}

/// Adds the stored entries `value(local row, local column)` of a `w`×`w` element block to the
/// matrix's `values` at their indices (`entry`, from [`Blocks::of`]).
fn add_block(values: &mut [f64], (local, entry): (&[u8], &[u32]), w: usize, value: impl Fn(usize, usize) -> f64) {
    for (&l, &e) in local.iter().zip(entry) {
        let l = l as usize;
        values[e as usize] += value(l / w, l % w);
    }
}

/// Calls `f((local row, local column), row, column)` for every entry of an element's block
/// over the particles `nodes` that lands in the upper triangle of the free degrees of freedom.
/// Every symmetric pair of the global matrix is met once (a tied group's entries sum), so
/// adding the element's entries where `f` is called assembles Pᵀ·H·P.
fn for_entries(dofs: &Dofs, nodes: &[u32], mut f: impl FnMut((usize, usize), u32, u32)) {
    for (a, &pa) in nodes.iter().enumerate() {
        let na = dofs.node[pa as usize];
        for (b, &pb) in nodes.iter().enumerate() {
            let nb = dofs.node[pb as usize];
            if na == NONE || nb == NONE {
                continue;
            }
            for r in 0..3 {
                for c in 0..3 {
                    let (row, col) = (3 * na + r as u32, 3 * nb + c as u32);
                    if row <= col {
                        f((3 * a + r, 3 * b + c), row, col);
                    }
                }
            }
        }
    }
}

/// Entry (r, c) of a crease spring's Hessian k·ℓ·(∇θ·∇θᵀ + (θ − θN)·∇²θ) over (i, j, k, l),
/// N/m, from the dihedral's gradient and Hessian, `offset` θ − θN (rad) and `kl` = k·ℓ
/// (N·m/rad).
fn crease_hessian_entry((g, h): (&[Vector3<f64>; 4], &Matrix12), offset: f64, kl: f64, (r, c): (usize, usize)) -> f64 {
    kl * (g[r / 3][r % 3] * g[c / 3][c % 3] + offset * h[(r, c)])
}
