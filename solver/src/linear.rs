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
        let mut fgmres = crate::krylov::Fgmres {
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

impl crate::krylov::Preconditioner for LuFactor {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.solve_into(r, z);
    }
}
