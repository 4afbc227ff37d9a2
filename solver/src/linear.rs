//! Linear solvers behind one interface. The direct LU (UMFPACK) is the reference on small
//! problems; the Krylov solver with a block preconditioner ([`crate::krylov`]) is tested
//! against it.

use fem::sparsity::SparsityPattern;

/// Why a linear solve failed.
#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    /// The sparse LU (UMFPACK) could not factor the matrix.
    #[error("linear solve: {0}")]
    Factorisation(#[from] umfpack::Error),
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

/// Solves A x = b for A with the sparsity `pattern` and `values`. An iterative solver stops at
/// a relative residual and may keep what it built (factors, a preconditioner) between solves.
pub trait LinearSolver {
    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError>;

    /// The iterations of the last solve (a direct solve counts one).
    fn iterations(&self) -> usize {
        1
    }

    /// The relative residual ‖b − A x‖/‖b‖ the next solves stop at (a direct solve is exact).
    fn set_tolerance(&mut self, _tolerance: f64) {}

    /// The matrix changes kind (a steady solve's before the steps'), its mass term now
    /// weighted by ρ c_m = `mass_weight`: renew what is kept from earlier matrices.
    fn renew(&mut self, _mass_weight: f64) {}
}

/// Sparse LU with partial pivoting (UMFPACK): a fresh factorisation per solve, for small
/// problems and as the reference the iterative solvers are tested against.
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

/// A sparse LU factorisation kept for repeated solves: small operators inside preconditioners
/// (the pressure Laplacian), and the monolithic FSI matrix of an earlier iterate.
pub struct LuFactor(umfpack::Lu);

impl LuFactor {
    pub fn new(pattern: &SparsityPattern, values: &[f64]) -> Result<LuFactor, LinearError> {
        umfpack::Lu::new(pattern.n, &pattern.row_ptr, &pattern.cols, values)
            .map(LuFactor)
            .map_err(LinearError::from)
    }

    /// Factors new values on the same pattern, reusing the ordering.
    pub fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        Ok(self.0.refactor(values)?)
    }

    pub fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; rhs.len()];
        self.solve_into(rhs, &mut x);
        x
    }

    pub fn solve_into(&self, rhs: &[f64], x: &mut [f64]) {
        // A solve fails only on lengths that do not match the factored matrix.
        self.0
            .solve_into(rhs, x)
            .unwrap_or_else(|e| panic!("LU solve of {} unknowns: {e}", self.0.n()));
    }
}
