//! A narrow safe binding to PETSc over MPI (Debian's `libpetsc-real-dev`: 32-bit indices,
//! real scalars, with MUMPS, hypre and PT-Scotch inside), for the distributed solve: one
//! process-wide [`init`] and its [`World`], parallel AIJ matrices with exact preallocation, vectors, the
//! gather of a distributed vector to every rank, matrix-free shells and Krylov solvers whose
//! defaults PETSc's options database (`PETSC_OPTIONS`, `-ksp_*`, `-pc_*`) overrides. The C
//! side is `shim.c`: PETSc's macros and MPI's handles stay there.

use std::ffi::{c_char, c_int, c_void, CString};

type Handle = *mut c_void;
type Mult = extern "C" fn(ctx: *mut c_void, x: Handle, y: Handle) -> c_int;

extern "C" {
    fn fsi_init() -> c_int;
    fn fsi_finalize() -> c_int;
    fn fsi_rank(rank: *mut c_int, size: *mut c_int) -> c_int;
    fn fsi_sum(x: *mut f64, n: c_int) -> c_int;
    fn fsi_max(x: *mut f64, n: c_int) -> c_int;
    fn fsi_barrier() -> c_int;
    fn fsi_abort(code: c_int) -> c_int;
    fn fsi_partition(
        m: c_int,
        n: c_int,
        ptr: *const c_int,
        adj: *const c_int,
        n_parts: c_int,
        part: *mut c_int,
    ) -> c_int;
    fn fsi_option_string(
        name: *const c_char,
        value: *mut c_char,
        size: c_int,
        found: *mut c_int,
    ) -> c_int;
    fn fsi_option_default(name: *const c_char, value: *const c_char) -> c_int;
    fn fsi_mat_create(
        m: c_int,
        n: c_int,
        d_nnz: *const c_int,
        o_nnz: *const c_int,
        a: *mut Handle,
    ) -> c_int;
    fn fsi_mat_set_rows(
        a: Handle,
        nrows: c_int,
        rows: *const c_int,
        row_ptr: *const c_int,
        cols: *const c_int,
        vals: *const f64,
    ) -> c_int;
    fn fsi_mat_destroy(a: *mut Handle) -> c_int;
    fn fsi_shell_create(m: c_int, n: c_int, ctx: *mut c_void, mult: Mult, s: *mut Handle) -> c_int;
    fn fsi_shell_retarget(s: Handle, ctx: *mut c_void) -> c_int;
    fn fsi_vec_create(m: c_int, n: c_int, v: *mut Handle) -> c_int;
    fn fsi_vec_write(v: Handle, local: *const f64, m: c_int) -> c_int;
    fn fsi_vec_read(v: Handle, local: *mut f64, m: c_int) -> c_int;
    fn fsi_vec_destroy(v: *mut Handle) -> c_int;
    fn fsi_vec_local_size(v: Handle) -> c_int;
    fn fsi_gather_create(v: Handle, s: *mut Handle, all: *mut Handle) -> c_int;
    fn fsi_gather(s: Handle, v: Handle, all: Handle, out: *mut f64, n: c_int) -> c_int;
    fn fsi_gather_destroy(s: *mut Handle, all: *mut Handle) -> c_int;
    fn fsi_ksp_create(
        ksp_type: *const c_char,
        pc_type: *const c_char,
        package: *const c_char,
        rtol: f64,
        max_it: c_int,
        ksp: *mut Handle,
    ) -> c_int;
    fn fsi_ksp_fields(
        ksp: Handle,
        a: *const c_char,
        n_a: c_int,
        ia: *const c_int,
        b: *const c_char,
        n_b: c_int,
        ib: *const c_int,
    ) -> c_int;
    fn fsi_ksp_split(
        ksp: Handle,
        n_f: c_int,
        f: *const c_int,
        n_w: c_int,
        w: *const c_int,
        n_u: c_int,
        u: *const c_int,
        n_p: c_int,
        p: *const c_int,
        unit: *const f64,
        m: c_int,
        pinned: c_int,
    ) -> c_int;
    fn fsi_ksp_split_pin(ksp: Handle, pin: c_int) -> c_int;
    fn fsi_ksp_tolerance(ksp: Handle, rtol: f64) -> c_int;
    fn fsi_ksp_operators(ksp: Handle, a: Handle, p: Handle, reuse: c_int) -> c_int;
    fn fsi_ksp_solve(
        ksp: Handle,
        b: Handle,
        x: Handle,
        its: *mut c_int,
        reason: *mut c_int,
        rnorm: *mut f64,
    ) -> c_int;
    fn fsi_ksp_destroy(ksp: *mut Handle) -> c_int;
}

/// A PETSc or MPI call that returned an error code (PETSc has printed its trace on stderr).
#[derive(Debug, thiserror::Error)]
#[error("PETSc: {call} returned error code {code}")]
pub struct Error {
    pub call: &'static str,
    pub code: i32,
}

pub type Result<T> = std::result::Result<T, Error>;

fn check(call: &'static str, code: c_int) -> Result<()> {
    match code {
        0 => Ok(()),
        code => Err(Error { call, code }),
    }
}

/// A size or index as PETSc's 32-bit `PetscInt`.
fn int(n: usize) -> c_int {
    c_int::try_from(n).expect("sizes below 2³¹ (PETSc's 32-bit indices)")
}

/// The ranks of the run: set once by [`init`].
static WORLD: std::sync::OnceLock<World> = std::sync::OnceLock::new();

/// This process's rank among `size` (PETSC_COMM_WORLD).
#[derive(Debug, Clone, Copy)]
pub struct World {
    pub rank: usize,
    pub size: usize,
}

/// PETSc (and MPI) for the life of the process: [`init`] starts them, the guard's drop
/// finalises them.
pub struct Guard(());

/// Initialise MPI and PETSc, once per process; the options come from `PETSC_OPTIONS` (and
/// `.petscrc`).
pub fn init() -> Result<Guard> {
    if WORLD.get().is_some() {
        return Err(Error {
            call: "PetscInitialize (a second time)",
            code: -1,
        });
    }
    // SAFETY: called once per process (checked above; the guard finalises).
    check("PetscInitialize", unsafe { fsi_init() })?;
    let (mut rank, mut size) = (0, 0);
    check("MPI_Comm_rank", unsafe { fsi_rank(&mut rank, &mut size) })?;
    WORLD
        .set(World {
            rank: rank as usize,
            size: size as usize,
        })
        .expect("initialised once");
    Ok(Guard(()))
}

/// The ranks, once PETSc is initialised.
pub fn world() -> Option<World> {
    WORLD.get().copied()
}

impl World {
    /// x ← Σ over the ranks of x (MPI_Allreduce in place).
    pub fn sum(&self, x: &mut [f64]) -> Result<()> {
        check("MPI_Allreduce", unsafe {
            fsi_sum(x.as_mut_ptr(), int(x.len()))
        })
    }

    /// The largest over the ranks, entry by entry, in place.
    pub fn max(&self, x: &mut [f64]) -> Result<()> {
        check("MPI_Allreduce", unsafe {
            fsi_max(x.as_mut_ptr(), int(x.len()))
        })
    }

    pub fn barrier(&self) -> Result<()> {
        check("MPI_Barrier", unsafe { fsi_barrier() })
    }

    /// Stop every rank (one rank's error would otherwise leave the others waiting).
    pub fn abort(&self, code: i32) -> ! {
        unsafe { fsi_abort(code) };
        std::process::exit(code)
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        unsafe { fsi_finalize() };
    }
}

/// Set PETSc option `name` (`-pc_fieldsplit_type`) to `value` unless the options database
/// (`PETSC_OPTIONS`) already has it.
pub fn option_default(name: &str, value: &str) -> Result<()> {
    let (n, v) = (c_string(name), c_string(value));
    check("PetscOptionsSetValue", unsafe {
        fsi_option_default(n.as_ptr(), v.as_ptr())
    })
}

/// The part (of `n_parts`) of each of this rank's rows of a graph, by PT-Scotch: the rank gives
/// rows `first..first + m` of a graph of `n` vertices as row starts `ptr` (from 0) and global
/// neighbour indices `adj`, without self-edges. On one rank, the whole graph.
pub fn partition(n: usize, ptr: &[i32], adj: &[i32], n_parts: usize) -> Result<Vec<usize>> {
    let m = ptr.len() - 1;
    assert_eq!(ptr[m] as usize, adj.len());
    let mut part = vec![0 as c_int; m];
    check("MatPartitioningApply", unsafe {
        fsi_partition(
            int(m),
            int(n),
            ptr.as_ptr(),
            adj.as_ptr(),
            int(n_parts),
            part.as_mut_ptr(),
        )
    })?;
    Ok(part.into_iter().map(|p| p as usize).collect())
}

/// The value of PETSc option `name` (`-fsi_partition`), if the options database has it.
pub fn option(name: &str) -> Result<Option<String>> {
    let n = c_string(name);
    let mut value = vec![0 as c_char; 256];
    let mut found = 0;
    check("PetscOptionsGetString", unsafe {
        fsi_option_string(
            n.as_ptr(),
            value.as_mut_ptr(),
            value.len() as c_int,
            &mut found,
        )
    })?;
    let value = unsafe { std::ffi::CStr::from_ptr(value.as_ptr()) };
    Ok((found != 0).then(|| value.to_string_lossy().into_owned()))
}

/// A parallel AIJ matrix: this rank's `m` rows of an `n` × `n` matrix.
pub struct Matrix(Handle);

impl Matrix {
    /// `diagonal[i]`, `off_diagonal[i]`: the entries of local row i in the columns this rank
    /// owns and in the others (exact: a missing entry is an error).
    pub fn new(m: usize, n: usize, diagonal: &[i32], off_diagonal: &[i32]) -> Result<Matrix> {
        assert_eq!(diagonal.len(), m);
        assert_eq!(off_diagonal.len(), m);
        let mut a = std::ptr::null_mut();
        check("MatCreateAIJ", unsafe {
            fsi_mat_create(
                int(m),
                int(n),
                diagonal.as_ptr(),
                off_diagonal.as_ptr(),
                &mut a,
            )
        })?;
        Ok(Matrix(a))
    }

    /// Insert rows `rows` (global) with columns `cols[row_ptr[i]..row_ptr[i + 1]]` (global)
    /// and values `vals` alike, then assemble.
    pub fn set_rows(
        &mut self,
        rows: &[i32],
        row_ptr: &[i32],
        cols: &[i32],
        vals: &[f64],
    ) -> Result<()> {
        assert_eq!(row_ptr.len(), rows.len() + 1);
        assert_eq!(cols.len(), vals.len());
        check("MatSetValues", unsafe {
            fsi_mat_set_rows(
                self.0,
                int(rows.len()),
                rows.as_ptr(),
                row_ptr.as_ptr(),
                cols.as_ptr(),
                vals.as_ptr(),
            )
        })
    }
}

impl Drop for Matrix {
    fn drop(&mut self) {
        unsafe { fsi_mat_destroy(&mut self.0) };
    }
}

/// A distributed vector: this rank's `m` entries of `n`.
pub struct Vector {
    handle: Handle,
    m: usize,
}

impl Vector {
    pub fn new(m: usize, n: usize) -> Result<Vector> {
        let mut v = std::ptr::null_mut();
        check("VecCreate", unsafe {
            fsi_vec_create(int(m), int(n), &mut v)
        })?;
        Ok(Vector { handle: v, m })
    }

    pub fn write(&mut self, local: &[f64]) -> Result<()> {
        write(self.handle, local, self.m)
    }

    pub fn read(&self, local: &mut [f64]) -> Result<()> {
        read(self.handle, local, self.m)
    }
}

fn write(v: Handle, local: &[f64], m: usize) -> Result<()> {
    assert_eq!(local.len(), m, "the rank's entries");
    check("VecGetArray", unsafe {
        fsi_vec_write(v, local.as_ptr(), int(m))
    })
}

fn read(v: Handle, local: &mut [f64], m: usize) -> Result<()> {
    assert_eq!(local.len(), m, "the rank's entries");
    check("VecGetArrayRead", unsafe {
        fsi_vec_read(v, local.as_mut_ptr(), int(m))
    })
}

impl Drop for Vector {
    fn drop(&mut self) {
        unsafe { fsi_vec_destroy(&mut self.handle) };
    }
}

/// A vector of a matrix-free product, seen through its rank's entries.
pub struct Local {
    handle: Handle,
    m: usize,
}

impl Local {
    pub fn read(&self, local: &mut [f64]) -> Result<()> {
        read(self.handle, local, self.m)
    }

    pub fn write(&mut self, local: &[f64]) -> Result<()> {
        write(self.handle, local, self.m)
    }
}

/// Bytes this rank has received in [`Gather`]s: the other ranks' entries of each vector
/// gathered whole (PETSc's `-log_view` does not count every collective's bytes).
static RECEIVED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The bytes this rank has received gathering whole vectors so far.
pub fn gathered_bytes() -> u64 {
    RECEIVED.load(std::sync::atomic::Ordering::Relaxed)
}

/// The whole of a distributed vector on every rank (PETSc's order), reusing one scatter.
pub struct Gather {
    scatter: Handle,
    all: Handle,
    n: usize,
}

impl Gather {
    /// For vectors laid out as `like`, of `n` entries in all.
    pub fn new(like: &Vector, n: usize) -> Result<Gather> {
        let (mut scatter, mut all) = (std::ptr::null_mut(), std::ptr::null_mut());
        check("VecScatterCreateToAll", unsafe {
            fsi_gather_create(like.handle, &mut scatter, &mut all)
        })?;
        Ok(Gather { scatter, all, n })
    }

    pub fn gather(&self, v: &Vector, out: &mut [f64]) -> Result<()> {
        self.gather_handle(v.handle, out)
    }

    pub fn gather_local(&self, v: &Local, out: &mut [f64]) -> Result<()> {
        self.gather_handle(v.handle, out)
    }

    fn gather_handle(&self, v: Handle, out: &mut [f64]) -> Result<()> {
        assert_eq!(out.len(), self.n);
        check("VecScatter", unsafe {
            fsi_gather(self.scatter, v, self.all, out.as_mut_ptr(), int(self.n))
        })?;
        let m = unsafe { fsi_vec_local_size(v) } as usize;
        RECEIVED.fetch_add(
            8 * (self.n - m) as u64,
            std::sync::atomic::Ordering::Relaxed,
        );
        Ok(())
    }
}

impl Drop for Gather {
    fn drop(&mut self) {
        unsafe { fsi_gather_destroy(&mut self.scatter, &mut self.all) };
    }
}

/// What a matrix-free operator does: y = Op x on the rank's entries; false stops the solve.
pub type Product<'a> = dyn Fn(&Local, &mut Local) -> bool + 'a;

/// A matrix-free operator: the product is given per solve ([`Ksp::solve_shell`]).
pub struct Shell {
    handle: Handle,
    m: usize,
}

extern "C" fn trampoline(ctx: *mut c_void, x: Handle, y: Handle) -> c_int {
    // SAFETY: ctx is the `&Product` that `Ksp::solve_shell` points the shell at for the
    // length of the solve, and x, y are this shell's vectors.
    let (product, m) = unsafe { &*(ctx as *const (&Product, usize)) };
    let x = Local { handle: x, m: *m };
    let mut y = Local { handle: y, m: *m };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| product(&x, &mut y))) {
        Ok(true) => 0,
        _ => 1,
    }
}

impl Shell {
    pub fn new(m: usize, n: usize) -> Result<Shell> {
        let mut s = std::ptr::null_mut();
        check("MatCreateShell", unsafe {
            fsi_shell_create(int(m), int(n), std::ptr::null_mut(), trampoline, &mut s)
        })?;
        Ok(Shell { handle: s, m })
    }
}

impl Drop for Shell {
    fn drop(&mut self) {
        unsafe { fsi_mat_destroy(&mut self.handle) };
    }
}

/// What a solve did.
#[derive(Debug, Clone, Copy)]
pub struct Solved {
    pub iterations: usize,
    /// PETSc's KSPConvergedReason: > 0 converged, < 0 diverged.
    pub reason: i32,
    pub residual: f64,
}

/// A Krylov solver (KSP with its preconditioner).
pub struct Ksp(Handle);

fn c_string(s: &str) -> CString {
    CString::new(s).expect("no NUL in a PETSc name")
}

impl Ksp {
    /// `ksp_type` (e.g. "fgmres", "preonly") and `pc_type` ("lu", "fieldsplit", "hypre"),
    /// `package` the factorisation's ("mumps") for LU; then the options database.
    pub fn new(
        ksp_type: &str,
        pc_type: &str,
        package: Option<&str>,
        rtol: f64,
        max_it: usize,
    ) -> Result<Ksp> {
        let (k, p) = (c_string(ksp_type), c_string(pc_type));
        let package = package.map(c_string);
        let mut ksp = std::ptr::null_mut();
        check("KSPCreate", unsafe {
            fsi_ksp_create(
                k.as_ptr(),
                p.as_ptr(),
                package.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()),
                rtol,
                int(max_it),
                &mut ksp,
            )
        })?;
        Ok(Ksp(ksp))
    }

    /// The two fields of a fieldsplit, each by its name and its unknowns (global, this rank's).
    pub fn fields(&mut self, (a, ia): (&str, &[i32]), (b, ib): (&str, &[i32])) -> Result<()> {
        let (a, b) = (c_string(a), c_string(b));
        check("PCFieldSplitSetIS", unsafe {
            fsi_ksp_fields(
                self.0,
                a.as_ptr(),
                int(ia.len()),
                ia.as_ptr(),
                b.as_ptr(),
                int(ib.len()),
                ib.as_ptr(),
            )
        })
    }

    /// The preconditioner as the fluid–wall split (eq. 28), on a KSP made with the PC type
    /// "composite": the volume mode's correction, then a multiplicative fieldsplit of the
    /// fluid `f` and the wall `w` (global indices, this rank's), the fluid by a fieldsplit of
    /// `u` and `p` (indices in the fluid block's numbering). `unit` is this rank's entries of
    /// the pressure indicator; `pinned` the fluid block's row (its numbering) of the pressure
    /// [`Ksp::pin`] holds, on the one rank that gives it. The fieldsplit's options have the
    /// prefix `sub_1_`.
    pub fn split(
        &mut self,
        (f, w): (&[i32], &[i32]),
        (u, p): (&[i32], &[i32]),
        unit: &[f64],
        pinned: Option<i32>,
    ) -> Result<()> {
        check("PCComposite (the fluid–wall split)", unsafe {
            fsi_ksp_split(
                self.0,
                int(f.len()),
                f.as_ptr(),
                int(w.len()),
                w.as_ptr(),
                int(u.len()),
                u.as_ptr(),
                int(p.len()),
                p.as_ptr(),
                unit.as_ptr(),
                int(unit.len()),
                pinned.unwrap_or(-1),
            )
        })
    }

    /// Whether the split ([`Ksp::split`]) holds its pinned pressure for the next matrix: when
    /// the fluid block leaves the pressure free by a constant.
    pub fn pin(&mut self, pin: bool) -> Result<()> {
        check("PCShellGetContext", unsafe {
            fsi_ksp_split_pin(self.0, pin as c_int)
        })
    }

    pub fn set_tolerance(&mut self, rtol: f64) -> Result<()> {
        check("KSPSetTolerances", unsafe {
            fsi_ksp_tolerance(self.0, rtol)
        })
    }

    /// Solve `matrix` x = b, preconditioned from `matrix` (or, with `reuse`, from the matrix
    /// of an earlier solve).
    pub fn solve(
        &mut self,
        matrix: &Matrix,
        reuse: bool,
        b: &Vector,
        x: &mut Vector,
    ) -> Result<Solved> {
        check("KSPSetOperators", unsafe {
            fsi_ksp_operators(self.0, matrix.0, matrix.0, reuse as c_int)
        })?;
        self.run(b, x)
    }

    /// Solve Op x = b for the matrix-free `product` through `shell`, preconditioned from
    /// `preconditioner` (or, with `reuse`, from an earlier one).
    pub fn solve_shell(
        &mut self,
        shell: &Shell,
        product: &Product,
        preconditioner: &Matrix,
        reuse: bool,
        b: &Vector,
        x: &mut Vector,
    ) -> Result<Solved> {
        let context: (&Product, usize) = (product, shell.m);
        check("MatShellSetContext", unsafe {
            fsi_shell_retarget(shell.handle, &context as *const _ as *mut c_void)
        })?;
        check("KSPSetOperators", unsafe {
            fsi_ksp_operators(self.0, shell.handle, preconditioner.0, reuse as c_int)
        })?;
        let solved = self.run(b, x);
        unsafe { fsi_shell_retarget(shell.handle, std::ptr::null_mut()) };
        solved
    }

    fn run(&mut self, b: &Vector, x: &mut Vector) -> Result<Solved> {
        let (mut its, mut reason, mut rnorm) = (0, 0, 0.0);
        check("KSPSolve", unsafe {
            fsi_ksp_solve(
                self.0,
                b.handle,
                x.handle,
                &mut its,
                &mut reason,
                &mut rnorm,
            )
        })?;
        Ok(Solved {
            iterations: its as usize,
            reason,
            residual: rnorm,
        })
    }
}

impl Drop for Ksp {
    fn drop(&mut self) {
        unsafe { fsi_ksp_destroy(&mut self.0) };
    }
}
