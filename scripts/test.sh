#!/usr/bin/env bash
# The whole test suite: set-up, formatting, lints, then every test of the workspace (unit,
# physics, config corpus, CLI end to end with h5py), the slow ones (`#[ignore]`, also
# runnable alone by scripts/test-slow.sh) included. This is the README's test command, and
# .ci/run calls exactly this. Each phase's wall time is printed on stderr as it ends
# (docs/validation.md, "Duration of the test command").
set -euo pipefail
cd "$(dirname "$0")/.."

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

phase setup
# A changed work-count snapshot fails its test and nothing is written (docs/validation.md,
# "Work counts as snapshots"); re-mint deliberately with INSTA_UPDATE=always.
export INSTA_UPDATE="${INSTA_UPDATE:-no}"
cargo fmt --all --check
phase fmt
cargo clippy --workspace --all-targets --locked -- -D warnings
phase clippy
# Includes tests/tests/rubsim_tests/architecture.rs, which also refuses unused dependencies
# (every declared dependency must be named in the code its kind compiles): no tool to
# install. A crate's integration tests are one executable (tests/<crate>/main.rs, a module
# per file), not one per file: each executable links the whole dependency tree.
cargo test --workspace --locked
phase "cargo test"
bash scripts/test-slow.sh
phase "slow tests"

# The Python package (docs/python.md): built with maturin into a virtualenv
# under target/pyenv (made once), its pytest suite run against target/debug/rubsim.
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
