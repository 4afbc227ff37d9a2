# The pipeline, stage by stage. `just all` runs the default study; `just STAGE CASE` reruns one
# stage of one case. Outputs: out/<case>/ (geometry) and out/<case>/<profile>/ (mesh onwards).
# Choose the mesh profile with `just profile=paper all` (default: coarse).

set shell := ["bash", "-euo", "pipefail", "-c"]

profile := env_var_or_default("PROFILE", "coarse")
out := "out"
bin := "target/release"
# The cases of the default study (files in cases/).
cases := "tube carotid"

# Every case of the default study through every stage that exists, with each stage's time.
all: build
    #!/usr/bin/env bash
    set -euo pipefail
    for c in {{cases}}; do
        for stage in geometry mesh solve; do
            start=$(date +%s.%N)
            case $stage in
                geometry) {{bin}}/geometry cases/$c.toml --out {{out}}/$c ;;
                mesh) {{bin}}/mesh cases/$c.toml --out {{out}}/$c --profile {{profile}} ;;
                solve) if grep -q '^\[simulation\.' cases/$c.toml; then
                           {{bin}}/solve cases/$c.toml --out {{out}}/$c --profile {{profile}}
                       fi ;;
            esac
            printf '== %s %s: %.1f s\n' "$stage" "$c" "$(echo "$(date +%s.%N) - $start" | bc)"
        done
    done

# Build the stage binaries (optimised).
build:
    cargo build --release -p tools --bins

# The artery geometry of CASE: out/CASE/geometry.{geo,brep,json}.
geometry CASE: build
    {{bin}}/geometry cases/{{CASE}}.toml --out {{out}}/{{CASE}}

# The tagged mesh of CASE: out/CASE/<profile>/{mesh,boundary}.vtu and the mesh report.
mesh CASE: build
    {{bin}}/mesh cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}}

# The flow simulations of CASE (all, or those named): out/CASE/<profile>/<simulation>/.
# `just solve carotid steady`; add `--restart` to resume from the latest checkpoint.
solve CASE *SIMULATIONS: build
    {{bin}}/solve cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} {{SIMULATIONS}}

# Post-processing of CASE's solved simulations (all, or those named): out/CASE/<profile>/<simulation>/extract/.
extract CASE *SIMULATIONS: build
    {{bin}}/extract cases/{{CASE}}.toml --out {{out}}/{{CASE}} --profile {{profile}} {{SIMULATIONS}}

# Every test, optimised (numeric code is too slow to test unoptimised).
test:
    cargo test --release --workspace

# Formatting and lints, as CI runs them.
lint:
    cargo fmt --all -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings

# Mesh times and counts for both geometries and profiles (MESH_BENCH_REPEAT=n for medians).
bench-mesh:
    cargo bench -p meshing --bench mesh

# One Oseen iteration on the ~49k-unknown tube: assembly, preconditioner, FGMRES (prints).
bench-solver:
    cargo bench -p solver --bench oseen_tube

# Remove the study's outputs.
clean:
    rm -rf {{out}}
