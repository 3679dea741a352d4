//! Sparse factorisations of the rigid-bar projection's bar–bar matrices. Small patterns keep
//! the envelope LU (`envelope.rs`); large ones use `faer`, whose fill-reducing orderings make
//! the factor grow more slowly (as n^1.4 on 3–12 loops, the envelope as n^1.5; see
//! [`ENVELOPE_LIMIT`]). SHAKE's
//! B = ∇C(x)·M⁻¹·∇C(x⁰)ᵀ is not symmetric (its two gradients are taken at different
//! configurations), so faer factors it by LU with partial pivoting on a COLAMD column order;
//! the contact mobility's ∇C·M⁻¹·∇Cᵀ + ridge is symmetric positive definite, so it gets a
//! Cholesky factor on an AMD order. Orderings and symbolic analyses are done once per
//! pattern. Every loop runs in a fixed order: results do not depend on threads.

use super::envelope::Envelope;
use super::sparse_cholesky::{csc_view, SparseCholesky};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::simplicial::{
    factorize_simplicial_numeric_lu, factorize_simplicial_numeric_lu_scratch, SimplicialLu,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};
use std::sync::Arc;

/// A bar–bar matrix in a fixed CSC pattern: bar i couples with bar j where they share a
/// particle.
#[derive(Clone, Debug)]
struct Pattern {
    /// (bars + 1) column starts.
    col_ptr: Vec<u32>,
    /// (entries) row of each stored entry, ascending within a column.
    row_idx: Vec<u32>,
    /// (entries) the matrix, 1/kg.
    values: Vec<f64>,
    /// (bars) index of each diagonal entry in `values`.
    diagonal: Vec<u32>,
}

impl Pattern {
    /// The pattern of the graph `adj` (CSR: `adj_start`, `adj`, symmetric, no self loops)
    /// plus the diagonal; only rows ≤ the column if `upper`.
    fn new(adj_start: &[u32], adj: &[u32], upper: bool) -> Pattern {
        let n = adj_start.len() - 1;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut diagonal = Vec::with_capacity(n);
        col_ptr.push(0);
        for j in 0..n {
            let mut rows: Vec<u32> = adj[adj_start[j] as usize..adj_start[j + 1] as usize]
                .iter()
                .copied()
                .filter(|&i| !upper || (i as usize) < j)
                .chain([j as u32])
                .collect();
            rows.sort_unstable();
            diagonal.push((row_idx.len() + rows.binary_search(&(j as u32)).expect("diagonal")) as u32);
            row_idx.extend_from_slice(&rows);
            col_ptr.push(row_idx.len() as u32);
        }
        let values = vec![0.0; row_idx.len()];
        Pattern {
            col_ptr,
            row_idx,
            values,
            diagonal,
        }
    }

    /// Rows (bars).
    fn len(&self) -> usize {
        self.diagonal.len()
    }

    /// Adds `v` to entry (i, j), which must lie in the pattern.
    fn add(&mut self, i: u32, j: u32, v: f64) {
        let (a, b) = (self.col_ptr[j as usize] as usize, self.col_ptr[j as usize + 1] as usize);
        let k = self.row_idx[a..b].binary_search(&i).expect("entry in the bar pattern");
        self.values[a + k] += v;
    }

    /// Gives an all-zero row and column (a bar whose ends are both held) a unit diagonal: its
    /// unknown stays 0 instead of the factor breaking down.
    fn unit_empty_rows(&mut self) {
        for &d in &self.diagonal {
            if self.values[d as usize] == 0.0 {
                self.values[d as usize] = 1.0;
            }
        }
    }

    /// The pattern's CSC view (checked by faer).
    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, u32> {
        csc_view(&self.col_ptr, &self.row_idx)
    }
}

/// LU factor with partial pivoting of a bar–bar matrix (both triangles stored); values are
/// refilled in place and refactored on the fixed column order.
#[derive(Clone, Debug)]
pub(crate) struct BarLu {
    /// The matrix.
    matrix: Pattern,
    /// COLAMD column order and the symbolic structure (none if memory ran out: nothing
    /// factors, solves return NaN).
    symbolic: Option<Arc<SymbolicLu<u32>>>,
    /// The last numeric factor.
    numeric: NumericLu<u32, f64>,
    /// Whether `numeric` holds the factor of the last assembled matrix.
    factored: bool,
    /// Nonzeros of the first factor ([`BarLu::factor_size`]).
    size: usize,
}

impl BarLu {
    /// The pattern of `adj` (CSR: `adj_start`, `adj`) and its column order.
    pub(crate) fn new(adj_start: &[u32], adj: &[u32]) -> BarLu {
        let matrix = Pattern::new(adj_start, adj, false);
        let symbolic = factorize_symbolic_lu(matrix.symbolic(), Default::default());
        BarLu {
            matrix,
            symbolic: symbolic.ok().map(Arc::new),
            numeric: NumericLu::new(),
            factored: false,
            size: 0,
        }
    }

    /// Nonzeros of L below the diagonal and of U, counted on the first factor (0 before).
    pub(crate) fn factor_size(&self) -> usize {
        self.size
    }

    /// The nonzeros of the simplicial LU of the current matrix on the same column order
    /// (faer's supernodal factor does not report its size).
    fn count(&self, symbolic: &SymbolicLu<u32>) -> usize {
        let n = self.matrix.len();
        let a = SparseColMatRef::new(self.matrix.symbolic(), &self.matrix.values);
        let (mut row_fwd, mut row_inv) = (vec![0u32; n], vec![0u32; n]);
        let mut lu = SimplicialLu::new();
        let scratch = factorize_simplicial_numeric_lu_scratch::<u32, f64>(n, n);
        let stack = &mut MemBuffer::new(scratch);
        match factorize_simplicial_numeric_lu(
            &mut row_fwd,
            &mut row_inv,
            &mut lu,
            a,
            symbolic.col_perm(),
            MemStack::new(stack),
        ) {
            Ok(()) => lu.l_factor_unsorted().compute_nnz() - n + lu.u_factor_unsorted().compute_nnz(),
            Err(_) => 0,
        }
    }

    /// Zeroes the matrix before [`BarLu::add`] calls.
    pub(crate) fn clear(&mut self) {
        self.matrix.values.fill(0.0);
    }

    /// Adds `v` to entry (i, j) of A (bars sharing a particle, or i = j).
    pub(crate) fn add(&mut self, i: u32, j: u32, v: f64) {
        self.matrix.add(i, j, v);
    }

    /// Factorises A = Pᵀ·L·U·Qᵀ (supernodal). Fails only when memory runs out; a later
    /// solve then returns NaN, which stops the run as unstable.
    pub(crate) fn factor(&mut self) {
        self.matrix.unit_empty_rows();
        // Bars that coincide (two tied particles joined to the same one) give equal rows: the
        // ridge keeps the factor regular, as the envelope's pivot floor does.
        for &d in &self.matrix.diagonal {
            let v = &mut self.matrix.values[d as usize];
            *v += PIVOT_FLOOR * v.abs();
        }
        let Some(symbolic) = self.symbolic.clone() else {
            return;
        };
        if self.size == 0 {
            self.size = self.count(&symbolic);
        }
        let a = SparseColMatRef::new(self.matrix.symbolic(), &self.matrix.values);
        let scratch = symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        self.factored = symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                a,
                Par::Seq,
                MemStack::new(&mut MemBuffer::new(scratch)),
                Default::default(),
            )
            .is_ok();
    }

    /// Solves A·x = b with the last factor, in place.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let Some(symbolic) = self.symbolic.as_deref().filter(|_| self.factored) else {
            b.fill(f64::NAN);
            return;
        };
        let n = b.len();
        let lu = LuRef::new_unchecked(symbolic, &self.numeric);
        let mut buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        lu.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut buffer));
    }
}

/// Cholesky factor of a symmetric positive definite bar–bar matrix (upper triangle stored).
#[derive(Clone, Debug)]
pub(crate) struct BarLlt {
    /// The matrix's upper triangle.
    matrix: Pattern,
    /// The pattern's Cholesky analysis and last factor; `None` if the analysis ran out of
    /// memory (solves then return NaN).
    cholesky: Option<SparseCholesky>,
}

impl BarLlt {
    /// The upper triangle of the pattern of `adj` (CSR: `adj_start`, `adj`) and its symbolic
    /// factorisation.
    pub(crate) fn new(adj_start: &[u32], adj: &[u32]) -> BarLlt {
        let matrix = Pattern::new(adj_start, adj, true);
        let cholesky = SparseCholesky::analyse(&matrix.col_ptr, &matrix.row_idx).ok();
        BarLlt { matrix, cholesky }
    }

    /// Zeroes the matrix before [`BarLlt::add`] calls.
    pub(crate) fn clear(&mut self) {
        self.matrix.values.fill(0.0);
    }

    /// Adds `v` to entry (i, j) of A if it is in the upper triangle (i ≤ j); the lower copy
    /// of a symmetric pair is skipped.
    pub(crate) fn add(&mut self, i: u32, j: u32, v: f64) {
        if i <= j {
            self.matrix.add(i, j, v);
        }
    }

    /// Factorises A = L·Lᵀ; a pivot at most 1e-12 × the largest diagonal entry (rounding on
    /// a nearly singular matrix) is replaced by that value, so the factor stays usable.
    pub(crate) fn factor(&mut self) {
        self.matrix.unit_empty_rows();
        let Some(cholesky) = self.cholesky.as_mut() else { return };
        let m = &self.matrix;
        let largest = m.diagonal.iter().map(|&d| m.values[d as usize]).fold(0.0, f64::max);
        cholesky.factor(&m.values, 1e-12 * largest);
    }

    /// Solves A·x = b with the last factor, in place.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        match &self.cholesky {
            Some(c) if c.factored() => c.solve(b),
            _ => b.fill(f64::NAN),
        }
    }
}

/// Relative pivot floor of the envelope LU and relative ridge of faer's LU: nearly dependent
/// bars (coincident vertices, bars made equal by tied particles) make the matrix singular.
const PIVOT_FLOOR: f64 = 1e-12;

/// Lower-envelope entries (of the RCM-ordered envelope) above which a bar–bar matrix is
/// factored by faer: below, the envelope LU's contiguous rows solve faster than faer's
/// supernodal factor; above, faer's smaller fill wins (docs/design/rigid-bars.md,
/// "Factorisation": even at 8 loops, 118 k entries, ahead at 10 loops, 234 k).
pub(crate) const ENVELOPE_LIMIT: usize = 150_000;

/// The factor of one bar–bar matrix, chosen by the envelope's size.
#[derive(Clone, Debug)]
pub(crate) enum BarFactor {
    /// RCM envelope LU without pivoting (small patterns).
    Envelope(Envelope),
    /// faer's LU with partial pivoting (large patterns, any matrix).
    Lu(Box<BarLu>),
    /// faer's Cholesky (large patterns, symmetric positive definite matrices).
    Llt(Box<BarLlt>),
}

impl BarFactor {
    /// The factor for the pattern of `adj` (CSR: `adj_start`, `adj`); `definite` if every
    /// matrix it will factor is symmetric positive definite.
    pub(crate) fn new(adj_start: &[u32], adj: &[u32], definite: bool) -> BarFactor {
        let envelope = Envelope::new(adj_start, adj);
        if envelope.envelope_size() <= ENVELOPE_LIMIT {
            BarFactor::Envelope(envelope)
        } else if definite {
            BarFactor::Llt(Box::new(BarLlt::new(adj_start, adj)))
        } else {
            BarFactor::Lu(Box::new(BarLu::new(adj_start, adj)))
        }
    }

    /// Stored entries of the last factor (L below the diagonal, and U; a Cholesky factor
    /// counts L twice); 0 before the first.
    pub(crate) fn factor_size(&self) -> usize {
        match self {
            BarFactor::Envelope(e) => 2 * e.envelope_size() + e.len(),
            BarFactor::Lu(f) => f.factor_size(),
            BarFactor::Llt(f) => 2 * f.cholesky.as_ref().map_or(0, SparseCholesky::entries),
        }
    }

    /// Zeroes the matrix before [`BarFactor::add`] calls.
    pub(crate) fn clear(&mut self) {
        match self {
            BarFactor::Envelope(e) => e.clear(),
            BarFactor::Lu(f) => f.clear(),
            BarFactor::Llt(f) => f.clear(),
        }
    }

    /// Adds `v` to entry (i, j) of A (bars sharing a particle, or i = j).
    pub(crate) fn add(&mut self, i: u32, j: u32, v: f64) {
        match self {
            BarFactor::Envelope(e) => e.add(i, j, v),
            BarFactor::Lu(f) => f.add(i, j, v),
            BarFactor::Llt(f) => f.add(i, j, v),
        }
    }

    /// Factorises A; the envelope raises a pivot below [`PIVOT_FLOOR`] × its diagonal entry
    /// to it ([`Envelope::factor`]), faer's LU adds that much to every diagonal entry.
    pub(crate) fn factor(&mut self) {
        match self {
            BarFactor::Envelope(e) => e.factor(PIVOT_FLOOR),
            BarFactor::Lu(f) => f.factor(),
            BarFactor::Llt(f) => f.factor(),
        }
    }

    /// Solves A·x = b with the last factor, in place; `work` is a working buffer.
    pub(crate) fn solve(&self, b: &mut [f64], work: &mut Vec<f64>) {
        match self {
            BarFactor::Envelope(e) => e.solve(b, work),
            BarFactor::Lu(f) => f.solve(b),
            BarFactor::Llt(f) => f.solve(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A band graph of `n` nodes: i and j adjacent where 0 < |i − j| ≤ 3 (CSR).
    fn band(n: u32) -> (Vec<u32>, Vec<u32>) {
        let (mut start, mut adj) = (vec![0], Vec::new());
        for i in 0..n {
            adj.extend((i.saturating_sub(3)..(i + 4).min(n)).filter(|&j| j != i));
            start.push(adj.len() as u32);
        }
        (start, adj)
    }

    /// Entry (i, j) of a diagonally dominant test matrix on [`band`]'s pattern, not
    /// symmetric unless `symmetric`; row and column `empty` are zero.
    fn entry(i: u32, j: u32, symmetric: bool, empty: u32) -> f64 {
        if i == empty || j == empty || i.abs_diff(j) > 3 {
            0.0
        } else if i == j {
            4.0 + 0.01 * i as f64
        } else {
            let skew = if symmetric {
                0.0
            } else {
                0.1 * (i as f64 + 2.0 * j as f64).sin()
            };
            1.0 / (1.0 + i.abs_diff(j) as f64) + skew
        }
    }

    /// Fills `f` with the test matrix and solves it for b_i = sin(i) (0 on the empty row);
    /// returns the solution and the largest residual |A·x − b|.
    fn solve(mut f: BarFactor, n: u32, symmetric: bool) -> (Vec<f64>, f64) {
        let (start, adj) = band(n);
        let empty = 7;
        f.clear();
        for i in 0..n {
            for &j in adj[start[i as usize] as usize..start[i as usize + 1] as usize]
                .iter()
                .chain([&i])
            {
                f.add(i, j, entry(i, j, symmetric, empty));
            }
        }
        f.factor();
        let b: Vec<f64> = (0..n)
            .map(|i| if i == empty { 0.0 } else { (i as f64).sin() })
            .collect();
        let mut x = b.clone();
        f.solve(&mut x, &mut Vec::new());
        let residual = (0..n)
            .map(|i| {
                let ax: f64 = (0..n).map(|j| entry(i, j, symmetric, empty) * x[j as usize]).sum();
                (ax - b[i as usize]).abs()
            })
            .fold(0.0, f64::max);
        (x, residual)
    }

    /// faer's LU (a non-symmetric matrix) and Cholesky (a symmetric positive definite one)
    /// solve to rounding (the LU to within its ridge of 1e-12 × each diagonal entry),
    /// agree with the envelope LU, and leave an all-zero row's unknown 0.
    #[test]
    fn faer_factors_solve_like_the_envelope() {
        let n = 60;
        let (start, adj) = band(n);
        for (symmetric, faer, tolerance) in [
            (false, BarFactor::Lu(Box::new(BarLu::new(&start, &adj))), 2e-12),
            (true, BarFactor::Llt(Box::new(BarLlt::new(&start, &adj))), 1e-14),
        ] {
            let (x, residual) = solve(faer, n, symmetric);
            let (y, envelope_residual) = solve(BarFactor::Envelope(Envelope::new(&start, &adj)), n, symmetric);
            assert!(
                residual < tolerance && envelope_residual < 1e-14,
                "{residual} {envelope_residual}"
            );
            let gap = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(gap < tolerance, "symmetric {symmetric}: solutions differ by {gap}");
            assert_eq!(x[7], 0.0);
        }
    }

    /// Patterns up to the limit keep the envelope; larger ones get faer's LU, or its
    /// Cholesky for symmetric positive definite matrices.
    #[test]
    fn the_envelope_size_picks_the_factor() {
        let (start, adj) = band(100);
        assert!(matches!(BarFactor::new(&start, &adj, false), BarFactor::Envelope(_)));
        // A path of 2·LIMIT nodes whose ends are adjacent: its RCM envelope is ~2·LIMIT.
        let n = 2 * ENVELOPE_LIMIT as u32;
        let (mut start, mut adj) = (vec![0], Vec::new());
        for i in 0..n {
            adj.extend([(i + n - 1) % n, (i + 1) % n]);
            start.push(adj.len() as u32);
        }
        assert!(Envelope::new(&start, &adj).envelope_size() > ENVELOPE_LIMIT);
        assert!(matches!(BarFactor::new(&start, &adj, false), BarFactor::Lu(_)));
        assert!(matches!(BarFactor::new(&start, &adj, true), BarFactor::Llt(_)));
    }
}
