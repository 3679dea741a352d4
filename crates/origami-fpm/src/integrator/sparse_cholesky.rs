//! faer's sparse Cholesky factor of one symmetric pattern, for the implicit method's Newton
//! matrix and the rigid bars' contact mobility: the symbolic analysis (AMD ordering,
//! elimination tree; faer picks supernodal or simplicial by the flop ratio) is done once per
//! pattern, every numeric factorisation reuses it. For the supernodal factor the matrix is
//! handed to faer already in the AMD order, as the lower triangle that factor reads, through an
//! entry map made at the analysis: a gather instead of faer's own permutation and transpose at
//! every factorisation, with the same bits. (The simplicial factor's sums follow the order of
//! the rows faer's permutation leaves, so it gets the matrix as given.) Serial: the same bits
//! on any pool.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// A symmetric matrix's Cholesky factor L·Lᵀ, its upper triangle given in CSC.
#[derive(Clone, Debug)]
pub(crate) struct SparseCholesky {
    /// The symbolic factorisation of the permuted pattern (shared by clones of a workspace).
    symbolic: Arc<SymbolicCholesky<u32>>,
    /// The pattern faer factors, triangle `side` in CSC: (unknowns + 1) column starts,
    /// (entries) rows.
    pattern: Arc<(Vec<u32>, Vec<u32>)>,
    /// The triangle `pattern` holds: the lower one in the AMD order for the supernodal factor,
    /// the given upper one for the simplicial factor.
    side: Side,
    /// (entries) where each stored entry of the given upper triangle goes in `pattern`, and
    /// (unknowns) the unknown at each position of the AMD order: none when faer gets the matrix
    /// as given.
    map: Option<Arc<Vec<u32>>>,
    order: Option<Arc<Vec<u32>>>,
    /// (entries) the matrix in `permuted`'s layout: a working buffer.
    permuted_values: Vec<f64>,
    /// (factor entries) the last numeric factor L.
    factor: Vec<f64>,
    /// Whether `factor` holds the factor of the last matrix given to [`SparseCholesky::factor`].
    factored: bool,
}

impl SparseCholesky {
    /// The analysis of the upper-triangle pattern (`col_ptr`, `row_idx`, ascending rows); it
    /// fails only when memory runs out (the message says so).
    pub(crate) fn analyse(col_ptr: &[u32], row_idx: &[u32]) -> Result<SparseCholesky, String> {
        let n = col_ptr.len() - 1;
        let failed = |e| format!("the sparse analysis of a {n}-unknown matrix failed: {e:?}");
        let ordering = factorize_symbolic_cholesky(
            csc_view(col_ptr, row_idx),
            Side::Upper,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(failed)?;
        if !matches!(ordering.raw(), SymbolicCholeskyRaw::Supernodal(_)) {
            return Ok(SparseCholesky {
                factor: vec![0.0; ordering.len_val()],
                symbolic: Arc::new(ordering),
                permuted_values: Vec::new(),
                pattern: Arc::new((col_ptr.to_vec(), row_idx.to_vec())),
                side: Side::Upper,
                map: None,
                order: None,
                factored: false,
            });
        }
        // The unknown at each position of the AMD order, and each unknown's position.
        let (order, position): (Vec<u32>, Vec<u32>) = match ordering.perm() {
            Some(perm) => {
                let (forward, inverse) = perm.arrays();
                (forward.to_vec(), inverse.to_vec())
            }
            None => ((0..n as u32).collect(), (0..n as u32).collect()),
        };
        // faer analyses the upper triangle; its supernodal factor reads the lower one.
        let (upper, _) = permuted_triangle((col_ptr, row_idx), &position, false);
        let symbolic = factorize_symbolic_cholesky(
            csc_view(&upper.0, &upper.1),
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(failed)?;
        let (pattern, map) = permuted_triangle((col_ptr, row_idx), &position, true);
        Ok(SparseCholesky {
            factor: vec![0.0; symbolic.len_val()],
            symbolic: Arc::new(symbolic),
            permuted_values: vec![0.0; row_idx.len()],
            pattern: Arc::new(pattern),
            side: Side::Lower,
            map: Some(Arc::new(map)),
            order: Some(Arc::new(order)),
            factored: false,
        })
    }

    /// Factors the matrix with this pattern and the values `values` (one per stored entry),
    /// each pivot at most `floor` raised to `floor` (0: none); false if it is not positive
    /// definite.
    pub(crate) fn factor(&mut self, values: &[f64], floor: f64) -> bool {
        let values = match &self.map {
            Some(map) => {
                for (&m, &v) in map.iter().zip(values) {
                    self.permuted_values[m as usize] = v;
                }
                &self.permuted_values[..]
            }
            None => values,
        };
        let (col_ptr, row_idx) = &*self.pattern;
        let matrix = SparseColMatRef::new(csc_view(col_ptr, row_idx), values);
        let regularization = LltRegularization {
            dynamic_regularization_delta: floor,
            dynamic_regularization_epsilon: floor,
        };
        let scratch = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        self.factored = self
            .symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                matrix,
                self.side,
                regularization,
                Par::Seq,
                MemStack::new(&mut MemBuffer::new(scratch)),
                Default::default(),
            )
            .is_ok();
        self.factored
    }

    /// Entries of the factor L.
    pub(crate) fn entries(&self) -> usize {
        self.factor.len()
    }

    /// Whether the last factorisation succeeded.
    pub(crate) fn factored(&self) -> bool {
        self.factored
    }

    /// Solves the last factored matrix against `rhs`, in place.
    pub(crate) fn solve(&self, rhs: &mut [f64]) {
        debug_assert!(self.factored);
        let llt = LltRef::new(&self.symbolic, &self.factor);
        let n = rhs.len();
        let mut buffer = MemBuffer::new(llt.solve_in_place_scratch::<f64>(1, Par::Seq));
        let mut solve = |rhs: &mut [f64]| {
            let view = MatMut::from_column_major_slice_mut(rhs, n, 1);
            llt.solve_in_place_with_conj(Conj::No, view, Par::Seq, MemStack::new(&mut buffer));
        };
        match &self.order {
            Some(order) => {
                let mut permuted: Vec<f64> = order.iter().map(|&u| rhs[u as usize]).collect();
                solve(&mut permuted);
                for (&p, &u) in permuted.iter().zip(order.iter()) {
                    rhs[u as usize] = p;
                }
            }
            None => solve(rhs),
        }
    }
}

/// The upper triangle's CSC pattern (`col_ptr`, `row_idx`) with unknown u moved to
/// `position[u]`, as the lower triangle if `lower` else the upper (rows ascending), and where
/// each given entry is in it.
fn permuted_triangle(
    (col_ptr, row_idx): (&[u32], &[u32]),
    position: &[u32],
    lower: bool,
) -> ((Vec<u32>, Vec<u32>), Vec<u32>) {
    let n = col_ptr.len() - 1;
    let mut columns: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for col in 0..n {
        for e in col_ptr[col] as usize..col_ptr[col + 1] as usize {
            let (r, c) = (position[row_idx[e] as usize], position[col]);
            let (row, column) = if lower {
                (r.max(c), r.min(c))
            } else {
                (r.min(c), r.max(c))
            };
            columns[column as usize].push((row, e as u32));
        }
    }
    let mut starts = Vec::with_capacity(n + 1);
    let mut rows = Vec::with_capacity(row_idx.len());
    let mut map = vec![0u32; row_idx.len()];
    starts.push(0);
    for column in &mut columns {
        column.sort_unstable();
        for &(r, e) in column.iter() {
            map[e as usize] = rows.len() as u32;
            rows.push(r);
        }
        starts.push(rows.len() as u32);
    }
    ((starts, rows), map)
}

/// The square CSC pattern (`col_ptr`, `row_idx`) as faer views it (checked).
pub(crate) fn csc_view<'a>(col_ptr: &'a [u32], row_idx: &'a [u32]) -> SymbolicSparseColMatRef<'a, u32> {
    let n = col_ptr.len() - 1;
    SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx)
}
