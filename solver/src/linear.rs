//! Linear solvers behind one interface. The direct LU (faer) is the reference on small
//! problems; the Krylov solver with a block preconditioner ([`crate::krylov`]) is tested
//! against it.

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
        Ok(LuFactor::new(pattern, values)?.solve(rhs))
    }
}

/// A sparse LU factorisation kept for repeated solves (small operators inside preconditioners,
/// such as the pressure Laplacian).
pub struct LuFactor {
    n: usize,
    lu: faer::sparse::linalg::solvers::Lu<u32, f64>,
}

impl LuFactor {
    pub fn new(pattern: &SparsityPattern, values: &[f64]) -> Result<LuFactor, LinearError> {
        let n = pattern.n;
        let row_ptr: Vec<u32> = pattern.row_ptr.iter().map(|&r| r as u32).collect();
        let symbolic = SymbolicSparseRowMatRef::new_checked(n, n, &row_ptr, None, &pattern.cols);
        let a = SparseRowMatRef::new(symbolic, values);
        let lu = a
            .sp_lu()
            .map_err(|e| LinearError::Failed(format!("{e:?}")))?;
        Ok(LuFactor { n, lu })
    }

    pub fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        let mut x = faer::Mat::from_fn(self.n, 1, |i, _| rhs[i]);
        self.lu.solve_in_place(x.as_mut());
        (0..self.n).map(|i| x[(i, 0)]).collect()
    }
}
