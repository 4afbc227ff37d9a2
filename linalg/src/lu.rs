//! Sparse LU (UMFPACK): factors kept for repeated solves, and the direct solver, the reference
//! the iterative ones are tested against.

use crate::fgmres::{Fgmres, Preconditioner};
use crate::linear::{LinearError, LinearSolver, Operator};
use fem::sparsity::SparsityPattern;

/// Sparse LU with partial pivoting (UMFPACK): a fresh factorisation per solve, for small
/// problems and as the reference the iterative solvers are tested against.
#[derive(Debug, Default)]
pub struct DirectLu {
    tol: Option<f64>,
    iterations: usize,
}

/// The relative residual a direct strategy's coupled solves (FGMRES on a fresh LU) stop at
/// unless told otherwise.
const DIRECT_COUPLED_TOLERANCE: f64 = 1e-12;

impl LinearSolver for DirectLu {
    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        self.iterations = 1;
        Ok(LuFactor::new(pattern, values)?.solve(rhs))
    }

    /// FGMRES on a fresh LU of the matrix, for an operator that is not the matrix itself.
    fn solve_with(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        operator: &Operator,
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let mut fgmres = Fgmres {
            preconditioner: LuFactor::new(pattern, values)?,
            restart: 200,
            tol: self.tol.unwrap_or(DIRECT_COUPLED_TOLERANCE),
            max_iterations: 2000,
            iterations: 0,
        };
        let x = fgmres.solve_operator(operator, rhs)?;
        self.iterations = fgmres.iterations;
        Ok(x)
    }

    fn iterations(&self) -> usize {
        self.iterations
    }

    fn set_tolerance(&mut self, tolerance: f64) {
        self.tol = Some(tolerance);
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

impl Preconditioner for LuFactor {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.solve_into(r, z);
    }
}
