# The pipeline, stage by stage. `just all` runs the default study; `just STAGE CASE` reruns one
# stage of one case. Outputs: out/<case>/ (geometry) and out/<case>/<profile>/ (mesh onwards).
# Choose the mesh profile with `just profile=paper all` (default: coarse).

set shell := ["bash", "-euo", "pipefail", "-c"]

profile := env_var_or_default("PROFILE", "coarse")
out := "out"
bin := "target/release"
# The cases of the default study (files in cases/).
cases := "tube tube-flow carotid"
# `just force=--force all` reruns stages whose inputs are unchanged.
force := ""
# MPI ranks of `just solve` (`just ranks=2 solve carotid steady`): above 1, the solve stage
# built with the `mpi` feature runs under mpirun, one thread per rank (docs/distributed.md;
# `bash tools/setup.sh --mpi` installs MPI and PETSc).
ranks := "1"

# A stage whose inputs (case tables, input files, its own binary) are unchanged since it last
# ran says "up to date" and is skipped; `just force=--force all` reruns everything.
# Every case of the default study through every stage, then the report, with each stage's time.
all: build
    #!/usr/bin/env bash
    set -euo pipefail
    timed() {  # timed STAGE CASE COMMAND...: run and print the stage's wall time
        local stage=$1 c=$2; shift 2
        local start=$(date +%s.%N) rc=0
        "$@" || rc=$?
        printf '== %s %s: %.1f s%s\n' "$stage" "$c" "$(echo "$(date +%s.%N) - $start" | bc)" "$([ $rc -eq 0 ] || echo ", FAILED (exit $rc)")"
        return $rc
    }
    failed=()
    for c in {{cases}}; do
        timed geometry $c {{bin}}/geometry cases/$c.toml --out {{out}}/$c {{force}}
        timed mesh $c {{bin}}/mesh cases/$c.toml --out {{out}}/$c --profile {{profile}} {{force}}
        # Each simulation on its own, so that one that fails (its error says why and where its
        # last good state is) does not stop the others, their extraction or the report.
        for s in $(sed -n 's/^\[simulation\.\([A-Za-z0-9_-]*\)\].*/\1/p' cases/$c.toml); do
            if timed "solve $s" $c {{bin}}/solve cases/$c.toml $s --out {{out}}/$c --profile {{profile}} {{force}}; then
                timed "extract $s" $c {{bin}}/extract cases/$c.toml $s --out {{out}}/$c --profile {{profile}} {{force}} || failed+=("extract $c $s")
            else
                failed+=("solve $c $s")
            fi
        done
    done
    timed report "{{cases}}" {{bin}}/report --out {{out}} --profile {{profile}} --cases {{cases}} {{force}}
    if [ ${#failed[@]} -gt 0 ]; then
        echo "== failed: ${failed[*]}" >&2
        exit 1
    fi

# Build the stage binaries (optimised).
build:
    cargo build --release -p tools --bins

# One stage of one case, rerun even if up to date (`just all` skips it then).
# The artery geometry of CASE: out/CASE/geometry.{geo,brep,json}.
geometry CASE: build
    {{bin}}/geometry cases/{{CASE}}.toml --out {{out}}/{{CASE}} --force

# The tagged mesh of CASE: out/CASE/<profile>/{mesh,boundary}.vtu and the mesh report.
mesh CASE: build
    {{bin}}/mesh cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force

# The flow simulations of CASE (all, or those named): out/CASE/<profile>/<simulation>/.
# `just solve carotid steady`; add `--restart` to resume from the latest checkpoint.
solve CASE *SIMULATIONS: build
    #!/usr/bin/env bash
    set -euo pipefail
    if [ "{{ranks}}" -gt 1 ]; then
        just build-mpi
        RAYON_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -n {{ranks}} {{bin}}/solve-mpi cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force {{SIMULATIONS}}
    else
        {{bin}}/solve cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force {{SIMULATIONS}}
    fi

# Both builds share the target folder, so the serial `solve` is linked again after it.
# The solve stage with the `mpi` feature, as target/release/solve-mpi.
build-mpi:
    cargo build --release -p tools --features mpi --bin solve
    cp {{bin}}/solve {{bin}}/solve-mpi
    cargo build --release -p tools --bins

# The study's report from whatever the stages have written: out/report/<profile>/index.html.
report *CASES: build
    {{bin}}/report --out {{out}} --profile {{profile}} --cases {{ if CASES == "" { cases } else { CASES } }} --force

# Post-processing of CASE's solved simulations (all, or those named): out/CASE/<profile>/<simulation>/extract/.
extract CASE *SIMULATIONS: build
    {{bin}}/extract cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force {{SIMULATIONS}}

# A mesh and time-step convergence study of CASE's periodic runs (all, or those named, with the
# runs they start from): three meshes refined by 1.3 at the case's Δt and three Δt (÷ 1, 2, 4)
# on its mesh, each variant through the stages under out/convergence/CASE/runs/, then the table
# (out/convergence/CASE/<profile>/convergence.parquet) and the report, which prints it with the
# observed orders and GCIs (docs/convergence.md). `just convergence carotid pulsatile-rigid` is
# the rigid half.
convergence CASE *SIMULATIONS: build
    #!/usr/bin/env bash
    set -euo pipefail
    root={{out}}/convergence/{{CASE}}
    runs=$({{bin}}/convergence plan cases/{{CASE}}.toml {{SIMULATIONS}} --out {{out}})
    prev=""
    while read -r file sim; do
        dir=$root/runs/$(basename "$file" .toml)
        if [ "$file" != "$prev" ]; then
            {{bin}}/geometry "$file" --out "$dir" {{force}}
            {{bin}}/mesh "$file" --out "$dir" --profile {{profile}} {{force}}
            prev=$file
        fi
        {{bin}}/solve "$file" "$sim" --out "$dir" --profile {{profile}} {{force}}
        {{bin}}/extract "$file" "$sim" --out "$dir" --profile {{profile}} {{force}}
    done <<< "$runs"
    {{bin}}/convergence table "$root" --profile {{profile}}
    {{bin}}/report --out {{out}} --profile {{profile}} --cases {{cases}} {{force}}

# Every test, optimised (numeric code is too slow to test unoptimised).
test:
    cargo test --release --workspace

# The coarse steady carotid (direct, fieldsplit), ten steps of the tube wave with a restart on
# one rank, a held outlet profile (needs `tools/setup.sh --mpi`).
# The distributed solve on 2 MPI ranks against the serial solve.
# `--workspace` keeps the dependencies' features those of `just test`, so only the crates above
# the feature build again (with `-p`, polars builds a second time).
test-mpi:
    cargo test --release --workspace --features solver/mpi --lib distributed
    cargo test --release --workspace --features tools/mpi --test distributed
    cargo build --release -p tools --bins

# The fast tier (no gmsh, structured meshes): every crate's unit tests but the solver's on the
# gmsh tube (its `tube_tests` modules), the Poisson and Navier–Stokes convergence orders, FGMRES
# against LU, frozen factors and a held mode.
test-fast:
    cargo test --release --workspace --lib -- --skip tube_tests
    cargo test --release -p fem --test poisson_mms
    cargo test --release -p solver --test navier_stokes_mms

# tools/check_docs.py: every file, test, recipe and equation number the docs name exists.
# tools/check_module_cycles.py: no module of a workspace crate imports one that imports it back
# (cargo-modules' graph; `bash tools/setup.sh --lint` installs it).
# The docs' names, module cycles, formatting, lints and the API docs, as CI runs them.
lint:
    python3 tools/check_docs.py
    python3 tools/check_module_cycles.py
    cargo fmt --all -- --check
    cargo fmt --manifest-path petsc/Cargo.toml -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings
    RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --lib
    # The `mpi` feature where MPI and PETSc are installed (tools/setup.sh --mpi).
    if pkg-config --exists PETSc 2>/dev/null; then \
        cargo clippy --release -p petsc -p solver -p tools --features tools/mpi --all-targets -- -D warnings && \
        RUSTDOCFLAGS="-D warnings" cargo doc --release -p petsc -p solver --features solver/mpi --no-deps --lib; \
    else echo "lint: no PETSc (tools/setup.sh --mpi): the mpi feature is not checked"; fi

# Mesh times and counts for both geometries and profiles (MESH_BENCH_REPEAT=n for medians).
bench-mesh:
    cargo bench -p meshing --bench mesh

# One Oseen iteration on the ~49k-unknown tube: assembly, preconditioner, FGMRES (prints).
bench-solver:
    cargo bench -p solver --bench oseen_tube

# Time steps of the flexible-wall solve beside the rigid one, frozen LU factors beside the
# split preconditioner (eq. 28): the tube at four sizes with the growth in N, and the coarse
# carotid (prints; about 20 minutes, docs/fsi.md).
bench-fsi:
    cargo bench -p solver --bench fsi_step

# Assembly, solve and step times, memory and MPI traffic per rank (strong scaling on the same
# mesh, weak on twice the unknowns), and the ghost unknowns per rank on 2–64 ranks.
# The distributed solve on 1 and 2 MPI ranks (prints; about 5 minutes; docs/distributed.md).
bench-mpi:
    cargo bench -p tools --features mpi --bench distributed
    cargo build --release -p tools --bins

# fuzz/ is libFuzzer through libfuzzer-sys on stable Rust (docs/reliability.md). TARGET is
# case_toml, waveform, sidecar, vtu, tagged_mesh, msh, checkpoint or all; each runs RUNS
# executions from the committed seeds in fuzz/corpus/TARGET/, with a 2 GB RSS limit and 10 s
# an input, and prints its executions, exec/s, peak RSS and findings, whose inputs are left in
# fuzz/artifacts/TARGET/. The grown corpus stays in fuzz/target/ (or $CARGO_TARGET_DIR).
# Coverage-guided fuzzing of the file readers: `just fuzz` or `just fuzz vtu 5000000`.
fuzz target="all" runs="1000000":
    #!/usr/bin/env bash
    set -euo pipefail
    # libFuzzer itself is C++, built by libfuzzer-sys: a C++ compiler is all it needs.
    command -v c++ >/dev/null || { echo "fuzz: installing g++ (Debian)"; ${SUDO:-$([ "$(id -u)" -eq 0 ] || echo sudo)} apt-get install -y -qq g++ >/dev/null; }
    targets="{{ if target == "all" { "case_toml waveform sidecar vtu tagged_mesh msh checkpoint" } else { target } }}"
    host=$(rustc -vV | sed -n 's/^host: //p')
    out=${CARGO_TARGET_DIR:-$PWD/fuzz/target}
    # sancov instrumentation as cargo-fuzz applies it, with stable -C flags only; --target keeps
    # it off build scripts and proc macros.
    export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
    CARGO_TARGET_DIR=$out cargo build --release --manifest-path fuzz/Cargo.toml --target "$host" --bins
    status=0
    rows=()
    for t in $targets; do
        work=$out/fuzz-corpus/$t
        mkdir -p "$work" fuzz/artifacts/$t
        log=$out/fuzz-$t.log
        start=$(date +%s)
        rc=0
        "$out/$host/release/$t" "$work" fuzz/corpus/$t -runs={{runs}} -rss_limit_mb=2048 -timeout=10 \
            -artifact_prefix=fuzz/artifacts/$t/ -print_final_stats=1 > "$log" 2>&1 || rc=$?
        stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n1; }
        rows+=("$(printf '%-12s %12s %8s %8s %6s %8s  %s' "$t" "$(stat number_of_executed_units)" "$(stat average_exec_per_sec)" "$(stat peak_rss_mb)" "$(($(date +%s) - start))" "$(ls "$work" | wc -l)" "$([ $rc -eq 0 ] && echo none || echo "FOUND: $(ls -t fuzz/artifacts/$t | head -n1) (exit $rc, $log)")")")
        [ $rc -eq 0 ] || status=1
    done
    printf '%-12s %12s %8s %8s %6s %8s  %s\n' target executions exec/s rss_mb secs corpus findings
    printf '%s\n' "${rows[@]}"
    exit $status

# After `just fuzz` has built the targets (the seeds binary is built with them):
# rewrite the generated seeds of the fuzz corpus, the VTU files and the checkpoints.
fuzz-seeds:
    HEMO_FUZZ_CORPUS=fuzz/corpus "${CARGO_TARGET_DIR:-fuzz/target}/$(rustc -vV | sed -n 's/^host: //p')/release/seeds"

# Remove the study's outputs.
clean:
    rm -rf {{out}}
