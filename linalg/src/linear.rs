//! Linear solvers behind one interface: what a solve is given (a matrix, an operator, a coupling
//! added to the matrix) and why it may fail.

use fem::sparsity::SparsityPattern;

/// Why a linear solve failed.
#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    /// The sparse LU (UMFPACK) could not factor the matrix.
    #[error("linear solve: {0}")]
    Factorisation(#[from] umfpack::Error),
    /// The Cholesky factorisation (CHOLMOD) of the wall's block failed.
    #[error("linear solve: {0}")]
    Cholesky(#[from] cholmod::Error),
    /// A PETSc call of the distributed solve failed.
    #[cfg(feature = "mpi")]
    #[error("linear solve: {0}")]
    Petsc(#[from] petsc::Error),
    /// ILU(0) met a missing or singular diagonal (`row` counts rows, or nodes for the 3 × 3
    /// blocks).
    #[error("linear solve: ILU(0): {what} {row}")]
    Ilu { what: &'static str, row: usize },
    /// FGMRES stopped at its iteration cap above its tolerance.
    #[error(
        "linear solve: FGMRES: relative residual {residual:.3e} after {iterations} iterations"
    )]
    NotConverged { residual: f64, iterations: usize },
}

/// y = Op x, the operator a solve inverts.
pub type Operator<'a> = dyn Fn(&[f64], &mut [f64]) + Sync + 'a;

/// Solves A x = b for A with the sparsity `pattern` and `values`. An iterative solver stops at
/// a relative residual and may keep what it built (factors, a preconditioner) between solves.
pub trait LinearSolver {
    /// Solves `operator` x = b, preconditioned from the matrix (`pattern`, `values`): the
    /// matrix itself, or Newton's matrix on a moving mesh, the matrix plus a coupling (eq. 27).
    fn solve_with(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        operator: &Operator,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError>;

    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        self.solve_with(pattern, values, &|x, y| pattern.mul(values, x, y), rhs)
    }

    /// Solves (A + C) x = b, A given by `pattern` and `values` and C by `coupling`, which
    /// only an iterative solve applies: A alone preconditions it (a direct strategy's fresh
    /// LU of A, an iterative one's preconditioner).
    fn solve_coupled(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        coupling: &dyn Coupling,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let operator = |x: &[f64], y: &mut [f64]| coupled_product(pattern, values, coupling, x, y);
        self.solve_with(pattern, values, &operator, rhs)
    }

    /// The iterations of the last solve (a direct solve counts one).
    fn iterations(&self) -> usize {
        1
    }

    /// The relative residual ‖b − A x‖/‖b‖ the next solves stop at (a direct solve is exact).
    fn set_tolerance(&mut self, _tolerance: f64) {}

    /// The matrix changes kind (a steady solve's before the steps'), its mass term now
    /// weighted by ρ c_m = `mass_weight`: renew what is kept from earlier matrices.
    fn renew(&mut self, _mass_weight: f64) {}

    /// Drop what is kept from earlier matrices (factors, a preconditioner), so that the solves
    /// that follow depend on the state alone: done at every checkpoint, a run resumed there
    /// solves exactly as the uninterrupted one.
    fn forget(&mut self) {}
}

/// A linear operator added to a sparse matrix that is not itself stored as one: the mesh
/// motion's part of Newton's matrix (eq. 27), dense through the mesh extension.
pub trait Coupling: Sync {
    /// y += C x.
    fn add_product(&self, x: &[f64], y: &mut [f64]);
}

/// y = A x + C x.
pub fn coupled_product(
    pattern: &SparsityPattern,
    values: &[f64],
    coupling: &dyn Coupling,
    x: &[f64],
    y: &mut [f64],
) {
    pattern.mul(values, x, y);
    coupling.add_product(x, y);
}
