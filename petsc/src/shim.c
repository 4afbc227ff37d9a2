/* The few PETSc and MPI calls the distributed solve makes, behind plain C signatures: the
 * Rust side never sees PETSc's macros, enums or MPI's handles. Every function returns 0 or
 * PETSc's (or MPI's) error code. */
#include <petscksp.h>

int fsi_init(void) {
    PetscErrorCode ierr = PetscInitializeNoArguments();
    if (ierr) return ierr;
    /* Errors come back as codes (the Rust side reports them), not as aborts. */
    return PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
}

int fsi_finalize(void) { return PetscFinalize(); }

int fsi_rank(int *rank, int *size) {
    int ierr = MPI_Comm_rank(PETSC_COMM_WORLD, rank);
    if (ierr) return ierr;
    return MPI_Comm_size(PETSC_COMM_WORLD, size);
}

int fsi_sum(double *x, int n) {
    return MPI_Allreduce(MPI_IN_PLACE, x, n, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
}

int fsi_max(double *x, int n) {
    return MPI_Allreduce(MPI_IN_PLACE, x, n, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
}

int fsi_barrier(void) { return MPI_Barrier(PETSC_COMM_WORLD); }

int fsi_abort(int code) { return MPI_Abort(PETSC_COMM_WORLD, code); }

/* Set option `name` to `value` unless the options database (PETSC_OPTIONS, the command
 * line) already has it: the solve's defaults, which a user overrides. */
int fsi_option_default(const char *name, const char *value) {
    PetscBool set;
    PetscErrorCode ierr = PetscOptionsHasName(NULL, NULL, name, &set);
    if (ierr) return ierr;
    return set ? 0 : PetscOptionsSetValue(NULL, name, value);
}

int fsi_mat_create(int m, int n_global, const int *d_nnz, const int *o_nnz, Mat *A) {
    PetscErrorCode ierr = MatCreateAIJ(PETSC_COMM_WORLD, m, m, n_global, n_global, 0, d_nnz, 0,
                                       o_nnz, A);
    if (ierr) return ierr;
    /* The preallocation is exact: a missing entry is a bug, not a reason to reallocate. */
    return MatSetOption(*A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE);
}

/* Rows rows[i] (global), columns cols[row_ptr[i] .. row_ptr[i + 1]] (global), inserted. */
int fsi_mat_set_rows(Mat A, int nrows, const int *rows, const int *row_ptr, const int *cols,
                     const double *vals) {
    for (int i = 0; i < nrows; i++) {
        PetscErrorCode ierr = MatSetValues(A, 1, &rows[i], row_ptr[i + 1] - row_ptr[i],
                                           &cols[row_ptr[i]], &vals[row_ptr[i]], INSERT_VALUES);
        if (ierr) return ierr;
    }
    PetscErrorCode ierr = MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY);
    if (ierr) return ierr;
    return MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY);
}

int fsi_mat_destroy(Mat *A) { return MatDestroy(A); }

typedef int (*fsi_mult)(void *ctx, Vec x, Vec y);
typedef struct {
    void *ctx;
    fsi_mult mult;
} Shell;

static PetscErrorCode shell_mult(Mat S, Vec x, Vec y) {
    Shell *shell;
    PetscErrorCode ierr = MatShellGetContext(S, &shell);
    if (ierr) return ierr;
    return shell->mult(shell->ctx, x, y) ? PETSC_ERR_LIB : 0;
}

static PetscErrorCode shell_destroy(Mat S) {
    Shell *shell;
    PetscErrorCode ierr = MatShellGetContext(S, &shell);
    if (ierr) return ierr;
    return PetscFree(shell);
}

/* A matrix-free operator y = mult(ctx, x); ctx must outlive every solve that uses it. */
int fsi_shell_create(int m, int n_global, void *ctx, fsi_mult mult, Mat *S) {
    Shell *shell;
    PetscErrorCode ierr = PetscNew(&shell);
    if (ierr) return ierr;
    shell->ctx = ctx;
    shell->mult = mult;
    ierr = MatCreateShell(PETSC_COMM_WORLD, m, m, n_global, n_global, shell, S);
    if (ierr) return ierr;
    ierr = MatShellSetOperation(*S, MATOP_MULT, (void (*)(void))shell_mult);
    if (ierr) return ierr;
    return MatShellSetOperation(*S, MATOP_DESTROY, (void (*)(void))shell_destroy);
}

/* Point a shell at a new context (one shell serves a run; the operator changes per solve). */
int fsi_shell_retarget(Mat S, void *ctx) {
    Shell *shell;
    PetscErrorCode ierr = MatShellGetContext(S, &shell);
    if (ierr) return ierr;
    shell->ctx = ctx;
    return 0;
}

int fsi_vec_create(int m, int n_global, Vec *v) {
    PetscErrorCode ierr = VecCreate(PETSC_COMM_WORLD, v);
    if (ierr) return ierr;
    ierr = VecSetSizes(*v, m, n_global);
    if (ierr) return ierr;
    return VecSetFromOptions(*v);
}

int fsi_vec_write(Vec v, const double *local, int m) {
    PetscScalar *a;
    PetscErrorCode ierr = VecGetArray(v, &a);
    if (ierr) return ierr;
    for (int i = 0; i < m; i++) a[i] = local[i];
    return VecRestoreArray(v, &a);
}

int fsi_vec_read(Vec v, double *local, int m) {
    const PetscScalar *a;
    PetscErrorCode ierr = VecGetArrayRead(v, &a);
    if (ierr) return ierr;
    for (int i = 0; i < m; i++) local[i] = a[i];
    return VecRestoreArrayRead(v, &a);
}

int fsi_vec_destroy(Vec *v) { return VecDestroy(v); }

/* The entries of `v` on this rank (-1 on error). */
int fsi_vec_local_size(Vec v) {
    PetscInt m;
    return VecGetLocalSize(v, &m) ? -1 : m;
}

/* Every rank gets the whole of a distributed vector (in PETSc's order). */
int fsi_gather_create(Vec v, VecScatter *s, Vec *all) { return VecScatterCreateToAll(v, s, all); }

int fsi_gather(VecScatter s, Vec v, Vec all, double *out, int n) {
    PetscErrorCode ierr = VecScatterBegin(s, v, all, INSERT_VALUES, SCATTER_FORWARD);
    if (ierr) return ierr;
    ierr = VecScatterEnd(s, v, all, INSERT_VALUES, SCATTER_FORWARD);
    if (ierr) return ierr;
    return fsi_vec_read(all, out, n);
}

int fsi_gather_destroy(VecScatter *s, Vec *all) {
    PetscErrorCode ierr = VecScatterDestroy(s);
    if (ierr) return ierr;
    return VecDestroy(all);
}

/* A Krylov solver with defaults the options database (PETSC_OPTIONS, -ksp_*, -pc_*) can
 * override: `ksp_type`, `pc_type`, the factorisation package for LU (or NULL), the relative
 * tolerance and the iteration cap. */
int fsi_ksp_create(const char *ksp_type, const char *pc_type, const char *package, double rtol,
                   int max_it, KSP *ksp) {
    PC pc;
    PetscErrorCode ierr = KSPCreate(PETSC_COMM_WORLD, ksp);
    if (ierr) return ierr;
    if ((ierr = KSPSetType(*ksp, ksp_type))) return ierr;
    if ((ierr = KSPGetPC(*ksp, &pc))) return ierr;
    if ((ierr = PCSetType(pc, pc_type))) return ierr;
    if (package && (ierr = PCFactorSetMatSolverType(pc, package))) return ierr;
    if ((ierr = KSPSetTolerances(*ksp, rtol, 1e-300, PETSC_DEFAULT, max_it))) return ierr;
    return KSPSetFromOptions(*ksp);
}

/* The two splits `a` and `b` of the fieldsplit `pc`, each by its unknowns owned here (global
 * indices in the numbering of the matrix the fieldsplit sees). With `split` >= 0, of the
 * fieldsplit nested in split number `split` of `pc`, made one here: called before the first
 * setup, so that the nested one has its splits when it is set up. */
static PetscErrorCode split_fields(PC pc, int split, const char *a, int n_a, const int *ia,
                                   const char *b, int n_b, const int *ib) {
    IS is_a, is_b;
    PetscErrorCode ierr;
    if (split >= 0) {
        KSP *sub;
        PetscInt n;
        if ((ierr = PCFieldSplitGetSubKSP(pc, &n, &sub))) return ierr;
        if (split >= n) {
            PetscFree(sub);
            return PETSC_ERR_ARG_OUTOFRANGE;
        }
        ierr = KSPGetPC(sub[split], &pc);
        PetscFree(sub);
        if (ierr) return ierr;
        if ((ierr = PCSetType(pc, PCFIELDSPLIT))) return ierr;
    }
    if ((ierr = ISCreateGeneral(PETSC_COMM_WORLD, n_a, ia, PETSC_COPY_VALUES, &is_a))) return ierr;
    if ((ierr = ISCreateGeneral(PETSC_COMM_WORLD, n_b, ib, PETSC_COPY_VALUES, &is_b))) return ierr;
    if ((ierr = PCFieldSplitSetIS(pc, a, is_a))) return ierr;
    if ((ierr = PCFieldSplitSetIS(pc, b, is_b))) return ierr;
    if ((ierr = ISDestroy(&is_a))) return ierr;
    return ISDestroy(&is_b);
}

/* The two fields `a` and `b` of the KSP's fieldsplit. */
int fsi_ksp_fields(KSP ksp, const char *a, int n_a, const int *ia, const char *b, int n_b,
                   const int *ib) {
    PC pc;
    PetscErrorCode ierr = KSPGetPC(ksp, &pc);
    if (ierr) return ierr;
    return split_fields(pc, -1, a, n_a, ia, b, n_b, ib);
}

/* The fluid–wall split's volume mode (method.md eq. 28): z a unit pressure with the wall's
 * response to it, z_W = -A_WW^-1 A_WF z_F, by the split's own wall solver; its correction
 * x = z (z^T r) / (z^T A z). */
typedef struct {
    PC split;      /* the fluid–wall fieldsplit after it in the composite */
    Vec unit;      /* 1 on every pressure unknown, 0 elsewhere */
    Vec z, az;     /* the mode and A z, of the current matrix once `fresh` */
    double energy; /* z^T A z */
    int fresh;
    /* The fluid block's row (its numbering, this rank's, or -1) of the pressure held when the
     * fluid block leaves the pressure free by a constant (`pin`), as the serial split's. */
    PetscInt pinned;
    int pin;
} Volume;

static PetscErrorCode volume_setup(PC pc) {
    Volume *v;
    PetscErrorCode ierr = PCShellGetContext(pc, &v);
    if (ierr) return ierr;
    v->fresh = 0;
    return 0;
}

static PetscErrorCode volume_mode(PC pc, Volume *v) {
    Mat A, P;
    KSP *sub;
    PetscInt n;
    IS wall;
    Vec r_w, z_w, y_w;
    PetscErrorCode ierr;
    if ((ierr = PCGetOperators(pc, &A, &P))) return ierr;
    /* The wall's solver is the fieldsplit's, set up for this matrix first. */
    if ((ierr = PCSetUp(v->split))) return ierr;
    if ((ierr = PCFieldSplitGetSubKSP(v->split, &n, &sub))) return ierr;
    if (v->pin) {
        /* One pressure held in the fluid block (its row reduced to a unit diagonal), so that
         * its Schur approximation is not singular; the volume mode carries the level. */
        Mat Af, Pf;
        ierr = KSPGetOperators(sub[0], &Af, &Pf);
        if (!ierr) ierr = MatSetOption(Pf, MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE);
        if (!ierr) ierr = MatZeroRows(Pf, v->pinned >= 0, &v->pinned, 1.0, NULL, NULL);
        if (ierr) {
            PetscFree(sub);
            return ierr;
        }
    }
    PetscFree(sub);
    if (!v->z) {
        if ((ierr = VecDuplicate(v->unit, &v->z))) return ierr;
        if ((ierr = VecDuplicate(v->unit, &v->az))) return ierr;
    }
    if ((ierr = MatMult(P, v->unit, v->az))) return ierr;
    if ((ierr = PCFieldSplitGetSubKSP(v->split, &n, &sub))) return ierr;
    if ((ierr = PCFieldSplitGetIS(v->split, "w", &wall))) return ierr;
    if ((ierr = VecGetSubVector(v->az, wall, &r_w))) return ierr;
    if ((ierr = VecDuplicate(r_w, &z_w))) return ierr;
    ierr = KSPSolve(sub[n - 1], r_w, z_w);
    PetscFree(sub);
    if (ierr) return ierr;
    if ((ierr = VecRestoreSubVector(v->az, wall, &r_w))) return ierr;
    if ((ierr = VecCopy(v->unit, v->z))) return ierr;
    if ((ierr = VecGetSubVector(v->z, wall, &y_w))) return ierr;
    if ((ierr = VecAXPY(y_w, -1.0, z_w))) return ierr;
    if ((ierr = VecRestoreSubVector(v->z, wall, &y_w))) return ierr;
    if ((ierr = VecDestroy(&z_w))) return ierr;
    if ((ierr = MatMult(P, v->z, v->az))) return ierr;
    if ((ierr = VecDot(v->z, v->az, &v->energy))) return ierr;
    v->fresh = 1;
    return 0;
}

static PetscErrorCode volume_apply(PC pc, Vec r, Vec y) {
    Volume *v;
    PetscScalar zr;
    PetscErrorCode ierr = PCShellGetContext(pc, &v);
    if (ierr) return ierr;
    if (!v->fresh && (ierr = volume_mode(pc, v))) return ierr;
    if ((ierr = VecDot(v->z, r, &zr))) return ierr;
    if ((ierr = VecCopy(v->z, y))) return ierr;
    return VecScale(y, v->energy != 0.0 ? zr / v->energy : 0.0);
}

static PetscErrorCode volume_destroy(PC pc) {
    Volume *v;
    PetscErrorCode ierr = PCShellGetContext(pc, &v);
    if (ierr) return ierr;
    VecDestroy(&v->unit);
    VecDestroy(&v->z);
    VecDestroy(&v->az);
    return PetscFree(v);
}

/* The KSP's preconditioner as the fluid–wall split (eq. 28): a multiplicative composite of the
 * volume mode's correction and a multiplicative fieldsplit of the fluid `f` (its velocity and
 * every pressure; inside it a fieldsplit of `u` and `p`, numbered in the fluid block) and the
 * wall `w`. `unit` is this rank's `m` entries of the pressure indicator. Its options have the
 * prefix sub_1_ (the fieldsplit's: -sub_1_fieldsplit_w_pc_type, ...). */
int fsi_ksp_split(KSP ksp, int n_f, const int *f, int n_w, const int *w, int n_u, const int *u,
                  int n_p, const int *p, const double *unit, int m, int pinned) {
    PC pc, volume, split;
    Volume *v;
    PetscScalar *a;
    PetscErrorCode ierr = KSPGetPC(ksp, &pc);
    if (ierr) return ierr;
    if ((ierr = PCSetType(pc, PCCOMPOSITE))) return ierr;
    if ((ierr = PCCompositeSetType(pc, PC_COMPOSITE_MULTIPLICATIVE))) return ierr;
    if ((ierr = PCCompositeAddPCType(pc, PCSHELL))) return ierr;
    if ((ierr = PCCompositeAddPCType(pc, PCFIELDSPLIT))) return ierr;
    if ((ierr = PCCompositeGetPC(pc, 0, &volume))) return ierr;
    if ((ierr = PCCompositeGetPC(pc, 1, &split))) return ierr;
    if ((ierr = split_fields(split, -1, "f", n_f, f, "w", n_w, w))) return ierr;
    if ((ierr = split_fields(split, 0, "u", n_u, u, "p", n_p, p))) return ierr;
    if ((ierr = PCSetFromOptions(split))) return ierr;
    if ((ierr = PetscNew(&v))) return ierr;
    v->split = split;
    v->pinned = pinned;
    if ((ierr = VecCreateMPI(PETSC_COMM_WORLD, m, PETSC_DETERMINE, &v->unit))) return ierr;
    if ((ierr = VecGetArray(v->unit, &a))) return ierr;
    for (int i = 0; i < m; i++) a[i] = unit[i];
    if ((ierr = VecRestoreArray(v->unit, &a))) return ierr;
    if ((ierr = PCShellSetContext(volume, v))) return ierr;
    if ((ierr = PCShellSetSetUp(volume, volume_setup))) return ierr;
    if ((ierr = PCShellSetApply(volume, volume_apply))) return ierr;
    if ((ierr = PCShellSetDestroy(volume, volume_destroy))) return ierr;
    return PCShellSetName(volume, "volume mode (eq. 28)");
}

/* Whether the split of `ksp` (fsi_ksp_split) holds its pinned pressure for the next matrix. */
int fsi_ksp_split_pin(KSP ksp, int pin) {
    PC pc, volume;
    Volume *v;
    PetscErrorCode ierr = KSPGetPC(ksp, &pc);
    if (ierr) return ierr;
    if ((ierr = PCCompositeGetPC(pc, 0, &volume))) return ierr;
    if ((ierr = PCShellGetContext(volume, &v))) return ierr;
    v->pin = pin;
    return 0;
}

int fsi_ksp_tolerance(KSP ksp, double rtol) {
    PetscInt max_it;
    PetscReal r, a, d;
    PetscErrorCode ierr = KSPGetTolerances(ksp, &r, &a, &d, &max_it);
    if (ierr) return ierr;
    return KSPSetTolerances(ksp, rtol, a, d, max_it);
}

/* Operators A (applied) and P (preconditioned from); with `reuse` the preconditioner (the
 * factors) of the last P is kept. */
int fsi_ksp_operators(KSP ksp, Mat A, Mat P, int reuse) {
    PetscErrorCode ierr = KSPSetOperators(ksp, A, P);
    if (ierr) return ierr;
    return KSPSetReusePreconditioner(ksp, reuse ? PETSC_TRUE : PETSC_FALSE);
}

int fsi_ksp_solve(KSP ksp, Vec b, Vec x, int *iterations, int *reason, double *rnorm) {
    PetscErrorCode ierr = KSPSolve(ksp, b, x);
    if (ierr) return ierr;
    PetscInt its;
    KSPConvergedReason r;
    PetscReal norm;
    if ((ierr = KSPGetIterationNumber(ksp, &its))) return ierr;
    if ((ierr = KSPGetConvergedReason(ksp, &r))) return ierr;
    if ((ierr = KSPGetResidualNorm(ksp, &norm))) return ierr;
    *iterations = its;
    *reason = r;
    *rnorm = norm;
    return 0;
}

int fsi_ksp_destroy(KSP *ksp) { return KSPDestroy(ksp); }

/* Partition a graph into `n_parts` with PT-Scotch (through MatPartitioning): this rank gives
 * rows `first .. first + m` of the graph of `n` vertices (row starts `ptr`, global neighbour
 * indices `adj`, no self-edges) and gets each row's part in `part`. */
int fsi_partition(int m, int n, const int *ptr, const int *adj, int n_parts, int *part) {
    PetscInt *ia, *ja;
    Mat graph;
    MatPartitioning partitioning;
    IS is;
    const PetscInt *parts;
    PetscErrorCode ierr;
    /* MatCreateMPIAdj takes the arrays over and frees them with PetscFree. */
    if ((ierr = PetscMalloc1(m + 1, &ia))) return ierr;
    if ((ierr = PetscMalloc1(ptr[m] > 0 ? ptr[m] : 1, &ja))) return ierr;
    for (int i = 0; i <= m; i++) ia[i] = ptr[i];
    for (int k = 0; k < ptr[m]; k++) ja[k] = adj[k];
    if ((ierr = MatCreateMPIAdj(PETSC_COMM_WORLD, m, n, ia, ja, NULL, &graph))) return ierr;
    if ((ierr = MatPartitioningCreate(PETSC_COMM_WORLD, &partitioning))) return ierr;
    if ((ierr = MatPartitioningSetAdjacency(partitioning, graph))) return ierr;
    if ((ierr = MatPartitioningSetNParts(partitioning, n_parts))) return ierr;
    if ((ierr = MatPartitioningSetType(partitioning, MATPARTITIONINGPTSCOTCH))) return ierr;
    if ((ierr = MatPartitioningSetFromOptions(partitioning))) return ierr;
    if ((ierr = MatPartitioningApply(partitioning, &is))) return ierr;
    if ((ierr = ISGetIndices(is, &parts))) return ierr;
    for (int i = 0; i < m; i++) part[i] = parts[i];
    if ((ierr = ISRestoreIndices(is, &parts))) return ierr;
    if ((ierr = ISDestroy(&is))) return ierr;
    if ((ierr = MatPartitioningDestroy(&partitioning))) return ierr;
    return MatDestroy(&graph);
}

/* The value of option `name` into `value` (of `size` bytes); *found says whether it is set. */
int fsi_option_string(const char *name, char *value, int size, int *found) {
    PetscBool set;
    PetscErrorCode ierr = PetscOptionsGetString(NULL, NULL, name, value, size, &set);
    *found = set;
    return ierr;
}
