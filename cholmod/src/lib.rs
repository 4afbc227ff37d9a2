//! A safe binding to CHOLMOD (T. A. Davis, SuiteSparse), the supernodal sparse Cholesky
//! factorisation, from Debian's `libsuitesparse-dev` with OpenBLAS underneath.
//!
//! Why CHOLMOD beside UMFPACK: the flexible wall's block is symmetric positive definite, and
//! its Cholesky factor is half the LU's entries, with dense supernodes that OpenBLAS works on
//! with both cores, where UMFPACK's solves are memory-bound on the LU's fronts (docs/fsi.md).
//!
//! Why a binding of our own: as for UMFPACK (`umfpack/`), the crates that wrap CHOLMOD build
//! SuiteSparse from its sources or bring a matrix library; the seven C functions below are all
//! we call. CHOLMOD comes in the same Debian package as UMFPACK, whose build script says what
//! to install when it is missing.

use std::ffi::c_void;
use std::ptr;
use std::sync::Mutex;

/// CHOLMOD's `SuiteSparse_long` interface (`cholmod_l_*`).
type Long = i64;

/// `cholmod_common` is 2,664 bytes in CHOLMOD 3.0 (Debian 12); CHOLMOD owns its fields.
const COMMON_WORDS: usize = 1024;
#[repr(C, align(16))]
struct Common([u64; COMMON_WORDS]);

/// `cholmod_sparse`.
#[repr(C)]
struct Sparse {
    nrow: usize,
    ncol: usize,
    nzmax: usize,
    p: *mut c_void,
    i: *mut c_void,
    nz: *mut c_void,
    x: *mut c_void,
    z: *mut c_void,
    stype: i32,
    itype: i32,
    xtype: i32,
    dtype: i32,
    sorted: i32,
    packed: i32,
}

/// `cholmod_dense`.
#[repr(C)]
struct Dense {
    nrow: usize,
    ncol: usize,
    nzmax: usize,
    d: usize,
    x: *mut c_void,
    z: *mut c_void,
    xtype: i32,
    dtype: i32,
}

/// The leading fields of `cholmod_factor`: its size, and the column where a factorisation
/// found the matrix not positive definite (n when it did not).
#[repr(C)]
struct FactorHead {
    n: usize,
    minor: usize,
}

/// The lower triangle is given (a CSR upper triangle read as CSC).
const STYPE_LOWER: i32 = -1;
const ITYPE_LONG: i32 = 2;
const XTYPE_REAL: i32 = 1;
const DTYPE_DOUBLE: i32 = 0;
/// Solve A x = b.
const SYS_A: i32 = 0;

#[link(name = "cholmod")]
extern "C" {
    fn cholmod_l_start(common: *mut Common) -> i32;
    fn cholmod_l_finish(common: *mut Common) -> i32;
    fn cholmod_l_analyze(a: *mut Sparse, common: *mut Common) -> *mut FactorHead;
    fn cholmod_l_factorize(a: *mut Sparse, l: *mut FactorHead, common: *mut Common) -> i32;
    fn cholmod_l_solve(
        sys: i32,
        l: *mut FactorHead,
        b: *mut Dense,
        common: *mut Common,
    ) -> *mut Dense;
    fn cholmod_l_free_factor(l: *mut *mut FactorHead, common: *mut Common) -> i32;
    fn cholmod_l_free_dense(x: *mut *mut Dense, common: *mut Common) -> i32;
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum Error {
    #[error("CHOLMOD: malformed matrix: {0}")]
    Malformed(String),
    #[error("CHOLMOD: the matrix is not positive definite (column {0})")]
    NotPositiveDefinite(usize),
    #[error("CHOLMOD: {0} failed (out of memory?)")]
    Failed(&'static str),
    #[error("CHOLMOD: a right-hand side of {got} entries for a matrix of {n}")]
    Length { got: usize, n: usize },
}

/// The Cholesky factor L Lᵀ = P A Pᵀ of a symmetric positive definite matrix (CHOLMOD's
/// choice of ordering: AMD or METIS, whichever fills less, and supernodal where it pays).
pub struct Cholesky {
    n: usize,
    /// CHOLMOD's workspace and the factor: a solve writes to both.
    inner: Mutex<Inner>,
}

struct Inner {
    common: Box<Common>,
    factor: *mut FactorHead,
}

// SAFETY: the factor and the workspace are only touched under the mutex.
unsafe impl Send for Inner {}

impl Cholesky {
    /// Factors the n × n matrix whose upper triangle (columns ≥ the row) is given by rows in
    /// CSR: `row_ptr` (n + 1 offsets), `cols` (sorted within each row), `values`.
    pub fn new(
        n: usize,
        row_ptr: &[usize],
        cols: &[u32],
        values: &[f64],
    ) -> Result<Cholesky, Error> {
        if row_ptr.len() != n + 1 || row_ptr[n] != cols.len() || cols.len() != values.len() {
            return Err(Error::Malformed(format!(
                "{} offsets, {} columns, {} values for {n} rows",
                row_ptr.len(),
                cols.len(),
                values.len()
            )));
        }
        for row in 0..n {
            if cols[row_ptr[row]..row_ptr[row + 1]]
                .iter()
                .any(|&c| (c as usize) < row || c as usize >= n)
            {
                return Err(Error::Malformed(format!(
                    "row {row} has a column outside row..{n}"
                )));
            }
        }
        let mut p: Vec<Long> = row_ptr.iter().map(|&k| k as Long).collect();
        let mut i: Vec<Long> = cols.iter().map(|&c| Long::from(c)).collect();
        let mut x = values.to_vec();
        let mut a = Sparse {
            nrow: n,
            ncol: n,
            nzmax: x.len(),
            p: p.as_mut_ptr().cast(),
            i: i.as_mut_ptr().cast(),
            nz: ptr::null_mut(),
            x: x.as_mut_ptr().cast(),
            z: ptr::null_mut(),
            stype: STYPE_LOWER,
            itype: ITYPE_LONG,
            xtype: XTYPE_REAL,
            dtype: DTYPE_DOUBLE,
            sorted: 1,
            packed: 1,
        };
        let mut common = Box::new(Common([0; COMMON_WORDS]));
        // SAFETY: `common` is larger than cholmod_common and CHOLMOD initialises it; `a`
        // describes the arrays above, alive until the factorisation returns.
        unsafe {
            if cholmod_l_start(&mut *common) == 0 {
                return Err(Error::Failed("start"));
            }
            let mut factor = cholmod_l_analyze(&mut a, &mut *common);
            if factor.is_null() {
                cholmod_l_finish(&mut *common);
                return Err(Error::Failed("analysis"));
            }
            let ok = cholmod_l_factorize(&mut a, factor, &mut *common) != 0;
            let minor = (*factor).minor;
            if !ok || minor < n {
                cholmod_l_free_factor(&mut factor, &mut *common);
                cholmod_l_finish(&mut *common);
                return Err(if ok {
                    Error::NotPositiveDefinite(minor)
                } else {
                    Error::Failed("factorisation")
                });
            }
            Ok(Cholesky {
                n,
                inner: Mutex::new(Inner { common, factor }),
            })
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// x = A⁻¹ b.
    pub fn solve_into(&self, b: &[f64], x: &mut [f64]) -> Result<(), Error> {
        for len in [b.len(), x.len()] {
            if len != self.n {
                return Err(Error::Length {
                    got: len,
                    n: self.n,
                });
            }
        }
        let mut rhs = b.to_vec();
        let mut dense = Dense {
            nrow: self.n,
            ncol: 1,
            nzmax: self.n,
            d: self.n,
            x: rhs.as_mut_ptr().cast(),
            z: ptr::null_mut(),
            xtype: XTYPE_REAL,
            dtype: DTYPE_DOUBLE,
        };
        let mut inner = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        let inner = &mut *inner;
        // SAFETY: `dense` describes `rhs`; the solution CHOLMOD allocates holds n doubles and
        // is freed here.
        unsafe {
            let mut solution = cholmod_l_solve(SYS_A, inner.factor, &mut dense, &mut *inner.common);
            if solution.is_null() {
                return Err(Error::Failed("solve"));
            }
            let values = std::slice::from_raw_parts((*solution).x.cast::<f64>(), self.n);
            x.copy_from_slice(values);
            cholmod_l_free_dense(&mut solution, &mut *inner.common);
        }
        Ok(())
    }
}

impl Drop for Cholesky {
    fn drop(&mut self) {
        let inner = self.inner.get_mut().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the factor and the workspace were made by CHOLMOD and are freed once.
        unsafe {
            cholmod_l_free_factor(&mut inner.factor, &mut *inner.common);
            cholmod_l_finish(&mut *inner.common);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1-D Laplacian with a shift, upper triangle in CSR.
    fn laplacian(n: usize) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
        let (mut row_ptr, mut cols, mut values) = (vec![0], Vec::new(), Vec::new());
        for r in 0..n {
            cols.push(r as u32);
            values.push(2.5);
            if r + 1 < n {
                cols.push(r as u32 + 1);
                values.push(-1.0);
            }
            row_ptr.push(cols.len());
        }
        (row_ptr, cols, values)
    }

    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        let n = 50;
        let (row_ptr, cols, values) = laplacian(n);
        let chol = Cholesky::new(n, &row_ptr, &cols, &values).unwrap();
        let exact: Vec<f64> = (0..n).map(|k| (k as f64 * 0.3).sin()).collect();
        let b: Vec<f64> = (0..n)
            .map(|k| {
                let left = if k > 0 { exact[k - 1] } else { 0.0 };
                let right = if k + 1 < n { exact[k + 1] } else { 0.0 };
                2.5 * exact[k] - left - right
            })
            .collect();
        let mut x = vec![0.0; n];
        chol.solve_into(&b, &mut x).unwrap();
        let error = x
            .iter()
            .zip(&exact)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(error < 1e-12, "error {error:e}");
    }

    #[test]
    fn refuses_a_singular_matrix() {
        // [[1, 1], [1, 1]]: the second pivot is zero.
        let err = Cholesky::new(2, &[0, 2, 3], &[0, 1, 1], &[1.0, 1.0, 1.0])
            .err()
            .unwrap();
        assert!(matches!(err, Error::NotPositiveDefinite(1)), "{err}");
    }

    #[test]
    fn refuses_a_lower_triangle_entry() {
        let err = Cholesky::new(2, &[0, 1, 3], &[0, 0, 1], &[1.0, 0.5, 1.0])
            .err()
            .unwrap();
        assert!(matches!(err, Error::Malformed(_)));
    }
}
