//! A safe binding to UMFPACK (T. A. Davis, SuiteSparse), the multifrontal sparse LU with
//! partial pivoting, from Debian's `libsuitesparse-dev` with OpenBLAS underneath.
//!
//! Why UMFPACK and not faer's sparse LU: faer orders the columns by COLAMD and bounds the fill
//! by the Cholesky factor of AᵀA, which for a finite-element matrix (structurally symmetric)
//! is far more than the factor needs. UMFPACK sees the symmetric pattern, orders A + Aᵀ by
//! AMD or METIS and pivots on the diagonal where it can. On the coarse flexible carotid's
//! monolithic matrix (93,657 unknowns, 7.9 million nonzeros) it factors in 6.1 s to 0.72 GB
//! and solves in 0.21 s, where faer took about 35 s, 4 GB and 0.7 s (docs/fsi.md).
//!
//! Why a binding of our own: the crates that wrap UMFPACK either build SuiteSparse from its
//! sources or come with a matrix library of their own; the six C functions below are all we
//! call.

use std::ffi::c_void;
use std::ptr;

/// UMFPACK's `SuiteSparse_long` interface (`umfpack_dl_*`): 64-bit indices, so the factor of
/// any matrix that fits in memory is addressable.
type Long = i64;

const CONTROL: usize = 20;
const INFO: usize = 90;
/// Control: the number of iterative refinement steps of a solve.
const IRSTEP: usize = 7;
/// Control: the fill-reducing ordering, and its choice "AMD and METIS, the one with less
/// fill" (through CHOLMOD).
const ORDERING: usize = 10;
const ORDERING_CHOLMOD: f64 = 0.0;
/// Solve A' x = b (real: the transpose).
const SYS_TRANSPOSE: Long = 1;
/// Info: entries of L and U (diagonals included).
const INFO_LNZ: usize = 43;
const INFO_UNZ: usize = 44;
const OK: Long = 0;
const WARNING_SINGULAR: Long = 1;
const ERROR_OUT_OF_MEMORY: Long = -1;
const ERROR_INVALID_MATRIX: Long = -8;

#[link(name = "umfpack")]
extern "C" {
    fn umfpack_dl_defaults(control: *mut f64);
    fn umfpack_dl_symbolic(
        n_row: Long,
        n_col: Long,
        ap: *const Long,
        ai: *const Long,
        ax: *const f64,
        symbolic: *mut *mut c_void,
        control: *const f64,
        info: *mut f64,
    ) -> Long;
    fn umfpack_dl_numeric(
        ap: *const Long,
        ai: *const Long,
        ax: *const f64,
        symbolic: *mut c_void,
        numeric: *mut *mut c_void,
        control: *const f64,
        info: *mut f64,
    ) -> Long;
    fn umfpack_dl_solve(
        sys: Long,
        ap: *const Long,
        ai: *const Long,
        ax: *const f64,
        x: *mut f64,
        b: *const f64,
        numeric: *mut c_void,
        control: *const f64,
        info: *mut f64,
    ) -> Long;
    fn umfpack_dl_free_symbolic(symbolic: *mut *mut c_void);
    fn umfpack_dl_free_numeric(numeric: *mut *mut c_void);
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum Error {
    #[error("UMFPACK: the matrix is singular")]
    Singular,
    #[error("UMFPACK: out of memory")]
    OutOfMemory,
    #[error("UMFPACK: the matrix is malformed: {0}")]
    Malformed(String),
    #[error("UMFPACK {stage} failed with status {status}")]
    Status { stage: &'static str, status: i64 },
}

fn check(stage: &'static str, status: Long) -> Result<(), Error> {
    match status {
        OK => Ok(()),
        WARNING_SINGULAR => Err(Error::Singular),
        ERROR_OUT_OF_MEMORY => Err(Error::OutOfMemory),
        ERROR_INVALID_MATRIX => Err(Error::Malformed(
            "column indices must ascend within each row, without duplicates".into(),
        )),
        status => Err(Error::Status { stage, status }),
    }
}

/// The LU factors of a square sparse matrix given by rows (CSR), P A Q = L U, kept for
/// repeated solves. The symbolic analysis (ordering, frontal structure) is kept too, so a
/// matrix with the same pattern refactors without it ([`Lu::refactor`]).
pub struct Lu {
    n: usize,
    /// The rows of A as UMFPACK's columns: the factors are those of Aᵀ, and a solve asks for
    /// the transpose's system, which is A's.
    ptr: Vec<Long>,
    idx: Vec<Long>,
    symbolic: *mut c_void,
    numeric: *mut c_void,
    control: [f64; CONTROL],
    entries: usize,
}

// UMFPACK's objects are plain heap memory owned by `Lu`. A solve reads the numeric object
// and allocates its own workspace, so solves from several threads at once are safe; factoring
// needs `&mut self`.
unsafe impl Send for Lu {}
unsafe impl Sync for Lu {}

impl Lu {
    /// Factors the n×n matrix with rows `row_ptr`/`cols` (column indices ascending within a
    /// row, no duplicates) and `values`.
    pub fn new(n: usize, row_ptr: &[usize], cols: &[u32], values: &[f64]) -> Result<Lu, Error> {
        if row_ptr.len() != n + 1 || row_ptr[n] != cols.len() || values.len() != cols.len() {
            return Err(Error::Malformed(format!(
                "{n} rows need {} row pointers ending at {} = {} values; got {} pointers ending at {}",
                n + 1,
                cols.len(),
                values.len(),
                row_ptr.len(),
                row_ptr.last().copied().unwrap_or(0)
            )));
        }
        if let Some(&c) = cols.iter().find(|&&c| c as usize >= n) {
            return Err(Error::Malformed(format!(
                "column {c} in a matrix of {n} columns"
            )));
        }
        let mut control = [0.0; CONTROL];
        // SAFETY: writes CONTROL doubles.
        unsafe { umfpack_dl_defaults(control.as_mut_ptr()) };
        // Solves are preconditioner applications or reference solves: the caller iterates.
        control[IRSTEP] = 0.0;
        // On the carotid's FSI matrix METIS wins: 8% less fill than AMD, numeric 5.4 s
        // against 6.1 s, solve 0.19 s against 0.21 s, for 1 s more of symbolic analysis once.
        control[ORDERING] = ORDERING_CHOLMOD;
        let mut lu = Lu {
            n,
            ptr: row_ptr.iter().map(|&p| p as Long).collect(),
            idx: cols.iter().map(|&c| Long::from(c)).collect(),
            symbolic: ptr::null_mut(),
            numeric: ptr::null_mut(),
            control,
            entries: 0,
        };
        let mut info = [0.0; INFO];
        // SAFETY: the arrays describe an n×n compressed matrix (checked above); UMFPACK
        // allocates the symbolic object and `Drop` frees it.
        let status = unsafe {
            umfpack_dl_symbolic(
                n as Long,
                n as Long,
                lu.ptr.as_ptr(),
                lu.idx.as_ptr(),
                values.as_ptr(),
                &mut lu.symbolic,
                lu.control.as_ptr(),
                info.as_mut_ptr(),
            )
        };
        check("symbolic", status)?;
        lu.refactor(values)?;
        Ok(lu)
    }

    /// Factors new values on the pattern of [`Lu::new`], reusing its symbolic analysis.
    pub fn refactor(&mut self, values: &[f64]) -> Result<(), Error> {
        if values.len() != self.idx.len() {
            return Err(Error::Malformed(format!(
                "{} values for a pattern of {}",
                values.len(),
                self.idx.len()
            )));
        }
        if !self.numeric.is_null() {
            // SAFETY: allocated by umfpack_dl_numeric; set to null by the call.
            unsafe { umfpack_dl_free_numeric(&mut self.numeric) };
        }
        let mut info = [0.0; INFO];
        // SAFETY: same pattern as the symbolic analysis; the numeric object is ours to free.
        let status = unsafe {
            umfpack_dl_numeric(
                self.ptr.as_ptr(),
                self.idx.as_ptr(),
                values.as_ptr(),
                self.symbolic,
                &mut self.numeric,
                self.control.as_ptr(),
                info.as_mut_ptr(),
            )
        };
        check("numeric", status)?;
        self.entries = (info[INFO_LNZ] + info[INFO_UNZ]) as usize - self.n;
        Ok(())
    }

    /// x = A⁻¹ b.
    pub fn solve_into(&self, b: &[f64], x: &mut [f64]) -> Result<(), Error> {
        if b.len() != self.n || x.len() != self.n {
            return Err(Error::Malformed(format!(
                "a solve of {} unknowns with b of {} and x of {}",
                self.n,
                b.len(),
                x.len()
            )));
        }
        let mut info = [0.0; INFO];
        // SAFETY: x and b hold n values; without iterative refinement UMFPACK does not read
        // the matrix, so its arrays may be null; the numeric object is only read.
        let status = unsafe {
            umfpack_dl_solve(
                SYS_TRANSPOSE,
                ptr::null(),
                ptr::null(),
                ptr::null(),
                x.as_mut_ptr(),
                b.as_ptr(),
                self.numeric,
                self.control.as_ptr(),
                info.as_mut_ptr(),
            )
        };
        check("solve", status)
    }

    /// A⁻¹ b.
    pub fn solve(&self, b: &[f64]) -> Result<Vec<f64>, Error> {
        let mut x = vec![0.0; self.n];
        self.solve_into(b, &mut x)?;
        Ok(x)
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Entries of L and U (the unit diagonal of L not counted).
    pub fn factor_entries(&self) -> usize {
        self.entries
    }
}

impl Drop for Lu {
    fn drop(&mut self) {
        // SAFETY: each pointer is null or UMFPACK's own allocation, freed once.
        unsafe {
            if !self.numeric.is_null() {
                umfpack_dl_free_numeric(&mut self.numeric);
            }
            if !self.symbolic.is_null() {
                umfpack_dl_free_symbolic(&mut self.symbolic);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nonsymmetric 5×5 matrix (UMFPACK's own demo) by rows: the solve returns the known x.
    #[test]
    fn solves_a_nonsymmetric_system() {
        // Rows of [2 3 0 0 0; 3 0 4 0 6; 0 -1 -3 2 0; 0 0 1 0 0; 0 4 2 0 1].
        let row_ptr = [0, 2, 5, 8, 9, 12];
        let cols = [0, 1, 0, 2, 4, 1, 2, 3, 2, 1, 2, 4];
        let values = [2.0, 3.0, 3.0, 4.0, 6.0, -1.0, -3.0, 2.0, 1.0, 4.0, 2.0, 1.0];
        let x_true = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b: Vec<f64> = (0..5)
            .map(|i| {
                (row_ptr[i]..row_ptr[i + 1])
                    .map(|k| values[k] * x_true[cols[k] as usize])
                    .sum()
            })
            .collect();
        let mut lu = Lu::new(5, &row_ptr, &cols, &values).unwrap();
        let x = lu.solve(&b).unwrap();
        for (a, e) in x.iter().zip(x_true) {
            assert!((a - e).abs() < 1e-13, "{x:?}");
        }
        // Refactoring with doubled values halves the solution.
        let doubled: Vec<f64> = values.iter().map(|v| 2.0 * v).collect();
        lu.refactor(&doubled).unwrap();
        let x = lu.solve(&b).unwrap();
        for (a, e) in x.iter().zip(x_true) {
            assert!((a - 0.5 * e).abs() < 1e-13, "{x:?}");
        }
        assert!(lu.factor_entries() >= 12 - 5);
    }

    #[test]
    fn refuses_singular_and_malformed_matrices() {
        // [1 1; 1 1].
        let singular = Lu::new(2, &[0, 2, 4], &[0, 1, 0, 1], &[1.0; 4]);
        assert_eq!(singular.err(), Some(Error::Singular));
        let out_of_range = Lu::new(2, &[0, 1, 2], &[0, 2], &[1.0; 2]);
        assert!(matches!(out_of_range.err(), Some(Error::Malformed(_))));
        let unsorted = Lu::new(2, &[0, 2, 3], &[1, 0, 1], &[1.0, 2.0, 3.0]);
        assert!(matches!(unsorted.err(), Some(Error::Malformed(_))));
        let short = Lu::new(2, &[0, 1], &[0], &[1.0]);
        assert!(matches!(short.err(), Some(Error::Malformed(_))));
    }
}
