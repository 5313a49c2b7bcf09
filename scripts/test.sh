#!/usr/bin/env bash
# The whole test suite: set-up, formatting, lints, then every test of the workspace (unit,
# physics, config corpus, CLI end to end with h5py), the slow ones (`#[ignore]`, also
# runnable alone by scripts/test-slow.sh) included. This is the README's test command, and
# .ci/run calls exactly this. Each phase's wall time is printed on stderr as it ends
# (docs/validation.md, "Duration of the test command").
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/build-env.sh
source scripts/build-env.sh
require_clippy

phase_start=$SECONDS
phase() {
    printf 'test.sh: %-22s %4d s\n' "$1" $((SECONDS - phase_start)) >&2
    phase_start=$SECONDS
}

bash scripts/setup.sh
for candidate in "${RUBSIM_PYTHON:-}" python3 /usr/bin/python3; do
    [ -n "$candidate" ] || continue
    if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import h5py' >/dev/null 2>&1; then
        RUBSIM_PYTHON="$(command -v "$candidate")"; export RUBSIM_PYTHON; break
    fi
done

# The Python package's virtualenv (network-bound) is made while the workspace compiles.
venv_log="${CARGO_TARGET_DIR:-target}/python-venv.log"
mkdir -p "$(dirname "$venv_log")"
bash scripts/python-venv.sh >"$venv_log" 2>&1 &
venv_pid=$!
trap 'kill "$venv_pid" 2>/dev/null || true' EXIT

phase setup
# A changed work-count snapshot fails its test and nothing is written (docs/validation.md,
# "Work counts as snapshots"); re-mint deliberately with INSTA_UPDATE=always.
export INSTA_UPDATE="${INSTA_UPDATE:-no}"
cargo fmt --all --check
phase fmt
# Clippy (`-D warnings`) and the test build in one compilation (scripts/build-env.sh): every
# target `cargo clippy --workspace --all-targets` lints. The library, binaries and tests
# (unit and integration) of each crate, the benches and the examples compiled as tests;
# the Python extension is linted as maturin builds it (scripts/python-test.sh). A lint
# fails the build here, before any test runs.
cargo test --workspace --tests --bench '*' --example '*' --no-run --locked
phase "clippy and test build"
# Includes tests/tests/rubsim_tests/architecture.rs, which also refuses unused dependencies
# (every declared dependency must be named in the code its kind compiles): no tool to
# install. A crate's integration tests are one executable (tests/<crate>/main.rs, a module
# per file), not one per file: each executable links the whole dependency tree. Compiles
# only the two examples as programs (linted too); the rest is the build above.
cargo test --workspace --locked
phase "cargo test (run)"
bash scripts/test-slow.sh
phase "slow tests"

# The Python package (docs/python.md): built with maturin into a virtualenv
# under target/pyenv (made once), its pytest suite run against target/debug/rubsim.
if ! wait "$venv_pid"; then
    cat "$venv_log" >&2
    exit 1
fi
cat "$venv_log" >&2
bash scripts/python-test.sh
phase "python (build, pytest)"

# A real Slurm run of scripts/slurm-sweep.sh: a one-node cluster on this
# machine, a 3-shard job array and its merge, checked against the unsharded map
# (about 15 s, plus installing slurm-wlm and munge the first time). Needs root.
if [ "$(id -u)" -eq 0 ]; then
    RUBSIM="${CARGO_TARGET_DIR:-target}/debug/rubsim" bash scripts/slurm-test.sh 3
    phase slurm
else
    echo "test.sh: SKIPPED the Slurm run (needs root): run 'sudo bash scripts/slurm-test.sh'" >&2
fi
