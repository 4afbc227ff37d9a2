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
    {{bin}}/solve cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force {{SIMULATIONS}}

# The study's report from whatever the stages have written: out/report/<profile>/index.html.
report *CASES: build
    {{bin}}/report --out {{out}} --profile {{profile}} --cases {{ if CASES == "" { cases } else { CASES } }} --force

# Post-processing of CASE's solved simulations (all, or those named): out/CASE/<profile>/<simulation>/extract/.
extract CASE *SIMULATIONS: build
    {{bin}}/extract cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} --force {{SIMULATIONS}}

# Every test, optimised (numeric code is too slow to test unoptimised).
test:
    cargo test --release --workspace

# The fast tier (no gmsh, structured meshes): every crate's unit tests, the Poisson and
# Navier–Stokes convergence orders, FGMRES against LU, frozen factors and a held mode.
test-fast:
    cargo test --release --workspace --lib
    cargo test --release -p fem --test poisson_mms
    cargo test --release -p solver --test navier_stokes_mms

# Formatting, lints and the API docs, as CI runs them.
lint:
    cargo fmt --all -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings
    RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --lib

# Mesh times and counts for both geometries and profiles (MESH_BENCH_REPEAT=n for medians).
bench-mesh:
    cargo bench -p meshing --bench mesh

# One Oseen iteration on the ~49k-unknown tube: assembly, preconditioner, FGMRES (prints).
bench-solver:
    cargo bench -p solver --bench oseen_tube

# Time steps of the flexible-wall solve beside the rigid one, frozen LU factors beside the
# split preconditioner (eq. 28): the tube at four sizes with the growth in N, and the coarse
# carotid (prints; about 40 minutes).
bench-fsi:
    cargo bench -p solver --bench fsi_step

# Remove the study's outputs.
clean:
    rm -rf {{out}}
