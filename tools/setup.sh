#!/usr/bin/env bash
# Install what the project needs on a fresh Debian machine, skipping what is already there:
# gmsh (Debian's package, with OpenCASCADE) and bc for the pipeline, SuiteSparse's UMFPACK with
# OpenBLAS for the solver's sparse LU (Debian's reference BLAS would make it ~9x slower), just
# to run it, meshio and
# pyarrow for the interoperability tests, Chromium for the report's test (headless, it loads
# the page and checks that every figure decoded). With --mpi, also MPI (Open MPI) and PETSc
# (with MUMPS and hypre) for the distributed solve (`just test-mpi`, `just ranks=2 solve`).
# With --lint, also cargo-modules for `just lint`'s module-cycle check. Safe to run again.
set -euo pipefail
export PATH="$HOME/.cargo/bin:$PATH"

mpi=false
lint=false
for arg in "$@"; do
    case "$arg" in
        --mpi) mpi=true ;;
        --lint) lint=true ;;
        *) echo "setup: unknown option $arg (expected --mpi or --lint)" >&2; exit 2 ;;
    esac
done

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

missing=()
command -v gmsh >/dev/null 2>&1 || missing+=(gmsh)
command -v bc >/dev/null 2>&1 || missing+=(bc)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
[ -e /usr/include/suitesparse/umfpack.h ] || missing+=(libsuitesparse-dev)
ls /usr/lib/*/libopenblas.so >/dev/null 2>&1 || missing+=(libopenblas-dev)
if $mpi; then
    command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
    command -v mpirun >/dev/null 2>&1 || missing+=(openmpi-bin)
    command -v mpicc >/dev/null 2>&1 || missing+=(libopenmpi-dev)
    pkg-config --exists PETSc 2>/dev/null || missing+=(libpetsc-real-dev)
fi
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]} (Debian)"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if ! command -v just >/dev/null 2>&1; then
    echo "setup: installing just (cargo)"
    cargo install just --locked --quiet
fi

# cargo-modules 0.28 needs rustc 1.98; 0.27.0 builds with 1.95 (and its graph is what
# tools/check_module_cycles.py reads).
if $lint && ! cargo modules --version >/dev/null 2>&1; then
    echo "setup: installing cargo-modules 0.27.0 (cargo; several minutes)"
    cargo install cargo-modules --version 0.27.0 --locked --quiet
fi

if ! python3 -c "import meshio, pyarrow" >/dev/null 2>&1; then
    echo "setup: installing meshio and pyarrow (pip)"
    python3 -m pip install --quiet --disable-pip-version-check meshio pyarrow
fi

blas=$(readlink -f /usr/lib/*/libblas.so.3 2>/dev/null | head -n1)
case "$blas" in
    *openblas*) ;;
    *) echo "setup: warning: libblas.so.3 is $blas, not OpenBLAS: UMFPACK will be slow (update-alternatives --config libblas.so.3-$(uname -m)-linux-gnu)" >&2 ;;
esac

echo "setup: gmsh $(gmsh --version 2>&1 | head -n1), $(just --version), meshio $(python3 -c 'import meshio; print(meshio.__version__)'), $(chromium --version 2>/dev/null | head -n1), BLAS ${blas##*/lib/}"
if $mpi; then
    echo "setup: $(mpirun --version 2>&1 | head -n1), PETSc $(pkg-config --modversion PETSc)"
fi
if $lint; then
    echo "setup: $(cargo modules --version)"
fi
