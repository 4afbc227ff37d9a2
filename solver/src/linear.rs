//! Linear solvers behind one interface. The direct LU (faer) is the reference on small
//! problems; the scalable Krylov solver with a block preconditioner comes with the solver-core
//! issue and is tested against it.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseRowMatRef, SymbolicSparseRowMatRef};
use fem::sparsity::SparsityPattern;

#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    #[error("linear solve: {0}")]
    Failed(String),
}

/// Solves A x = b for A with the sparsity `pattern` and `values`.
pub trait LinearSolver {
    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError>;
}

/// Sparse LU with partial pivoting (faer). Measured at ~70 s and 12.6 GB for 125,000 unknowns
/// in 3D (docs/linear-solvers.md): for small problems and as the reference only.
#[derive(Debug, Default)]
pub struct DirectLu;

impl LinearSolver for DirectLu {
    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let n = pattern.n;
        let row_ptr: Vec<u32> = pattern.row_ptr.iter().map(|&r| r as u32).collect();
        let symbolic = SymbolicSparseRowMatRef::new_checked(n, n, &row_ptr, None, &pattern.cols);
        let a = SparseRowMatRef::new(symbolic, values);
        let lu = a
            .sp_lu()
            .map_err(|e| LinearError::Failed(format!("{e:?}")))?;
        let mut x = faer::Mat::from_fn(n, 1, |i, _| rhs[i]);
        lu.solve_in_place(x.as_mut());
        Ok((0..n).map(|i| x[(i, 0)]).collect())
    }
}
