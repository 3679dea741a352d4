//! faer's sparse Cholesky factor of one symmetric pattern, for the implicit method's Newton
//! matrix and the rigid bars' contact mobility: the symbolic analysis (AMD ordering,
//! elimination tree; faer picks supernodal or simplicial by the flop ratio) is done once per
//! pattern, every numeric factorisation reuses it. Serial: the same bits on any pool.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// A symmetric matrix's Cholesky factor L·Lᵀ, its upper triangle given in CSC.
#[derive(Clone, Debug)]
pub(crate) struct SparseCholesky {
    /// The symbolic factorisation of the pattern (shared by clones of a workspace).
    symbolic: Arc<SymbolicCholesky<u32>>,
    /// (factor entries) the last numeric factor L.
    factor: Vec<f64>,
    /// Whether `factor` holds the factor of the last matrix given to [`SparseCholesky::factor`].
    factored: bool,
}

impl SparseCholesky {
    /// The analysis of the upper-triangle pattern (`col_ptr`, `row_idx`, ascending rows); it
    /// fails only when memory runs out (the message says so).
    pub(crate) fn analyse(col_ptr: &[u32], row_idx: &[u32]) -> Result<SparseCholesky, String> {
        let pattern = csc_view(col_ptr, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Upper,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| {
            format!(
                "the sparse analysis of a {}-unknown matrix failed: {e:?}",
                col_ptr.len() - 1
            )
        })?;
        Ok(SparseCholesky {
            factor: vec![0.0; symbolic.len_val()],
            symbolic: Arc::new(symbolic),
            factored: false,
        })
    }

    /// Factors the matrix with this pattern and the values `values` (one per stored entry),
    /// each pivot at most `floor` raised to `floor` (0: none); false if it is not positive
    /// definite.
    pub(crate) fn factor(&mut self, (col_ptr, row_idx): (&[u32], &[u32]), values: &[f64], floor: f64) -> bool {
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
                Side::Upper,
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
        let rhs = MatMut::from_column_major_slice_mut(rhs, n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut buffer));
    }
}

/// The square CSC pattern (`col_ptr`, `row_idx`) as faer views it (checked).
pub(crate) fn csc_view<'a>(col_ptr: &'a [u32], row_idx: &'a [u32]) -> SymbolicSparseColMatRef<'a, u32> {
    let n = col_ptr.len() - 1;
    SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx)
}
