//! faer's sparse LU factor of a symmetric matrix that need not be definite: the tangent
//! stiffness at a saddle of the energy (a symmetric rest state that is not a minimum), where a
//! Cholesky factor does not exist but the stationary point's responses do (the implicit
//! function theorem needs H regular, not definite). Partial pivoting on a COLAMD column order,
//! analysed once per pattern; serial, so the same bits on any pool.

use super::sparse_cholesky::csc_view;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Par};

/// P·A·Q = L·U of a symmetric matrix given by its upper triangle.
#[derive(Clone, Debug)]
pub(crate) struct SparseLu {
    /// (unknowns + 1) column starts of the full pattern.
    col_ptr: Vec<u32>,
    /// (full entries) rows, ascending within a column.
    row_idx: Vec<u32>,
    /// (full entries) the upper-triangle entry each full entry takes its value from.
    source: Vec<u32>,
    /// (full entries) the matrix.
    values: Vec<f64>,
    symbolic: SymbolicLu<u32>,
    numeric: NumericLu<u32, f64>,
    /// Whether `numeric` holds the factor of the last matrix.
    factored: bool,
}

impl SparseLu {
    /// The full pattern of the symmetric matrix whose upper triangle is (`col_ptr`,
    /// `row_idx`) in CSC with ascending rows, and its analysis (fails only when memory runs
    /// out: the message says so).
    pub(crate) fn analyse(col_ptr: &[u32], row_idx: &[u32]) -> Result<SparseLu, String> {
        let n = col_ptr.len() - 1;
        // Every upper entry (i, j) also as (j, i), with the index of the entry it copies.
        let mut columns: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        for j in 0..n {
            let (a, b) = (col_ptr[j] as usize, col_ptr[j + 1] as usize);
            for (k, &i) in (a..b).zip(&row_idx[a..b]) {
                columns[j].push((i, k as u32));
                if i as usize != j {
                    columns[i as usize].push((j as u32, k as u32));
                }
            }
        }
        let (mut full_ptr, mut full_rows, mut source) = (vec![0u32], Vec::new(), Vec::new());
        for mut column in columns {
            column.sort_unstable_by_key(|e| e.0);
            full_rows.extend(column.iter().map(|e| e.0));
            source.extend(column.iter().map(|e| e.1));
            full_ptr.push(full_rows.len() as u32);
        }
        let symbolic = factorize_symbolic_lu(csc_view(&full_ptr, &full_rows), Default::default())
            .map_err(|e| format!("the sparse LU analysis of a {n}-unknown matrix failed: {e:?}"))?;
        Ok(SparseLu {
            values: vec![0.0; full_rows.len()],
            col_ptr: full_ptr,
            row_idx: full_rows,
            source,
            symbolic,
            numeric: NumericLu::new(),
            factored: false,
        })
    }

    /// Factors the matrix with upper-triangle values `upper` (one per stored upper entry);
    /// the message says why it failed (a singular matrix).
    pub(crate) fn factor(&mut self, upper: &[f64]) -> Result<(), String> {
        for (v, &s) in self.values.iter_mut().zip(&self.source) {
            *v = upper[s as usize];
        }
        let matrix = SparseColMatRef::new(csc_view(&self.col_ptr, &self.row_idx), &self.values);
        let scratch = self
            .symbolic
            .factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        let outcome = self.symbolic.factorize_numeric_lu(
            &mut self.numeric,
            matrix,
            Par::Seq,
            MemStack::new(&mut MemBuffer::new(scratch)),
            Default::default(),
        );
        self.factored = outcome.is_ok();
        outcome
            .map(|_| ())
            .map_err(|e| format!("the matrix is singular ({e:?})"))
    }

    /// Solves A·x = b in place with the last factor; false if there is none or the result is
    /// not finite (a numerically singular matrix).
    pub(crate) fn solve(&self, b: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        let n = b.len();
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let mut buffer = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        lu.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut buffer));
        b.iter().all(|v| v.is_finite())
    }
}
