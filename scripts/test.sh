#!/usr/bin/env bash
# The whole test suite: set-up, formatting, lints, then every test of the
# workspace (unit, physics, config corpus, CLI end to end with h5py).
# This is the README's test command, and .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
for candidate in "${RUBSIM_PYTHON:-}" python3 /usr/bin/python3; do
    [ -n "$candidate" ] || continue
    if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import h5py' >/dev/null 2>&1; then
        RUBSIM_PYTHON="$(command -v "$candidate")"; export RUBSIM_PYTHON; break
    fi
done

cargo fmt --all --check
cargo fmt --manifest-path python/Cargo.toml --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# Includes tests/tests/architecture.rs, which also refuses unused dependencies (every
# declared dependency must be named in the code its kind compiles): no tool to install.
cargo test --workspace --locked

# The Python package (docs/python.md): built with maturin into a virtualenv
# under target/pyenv (made once), its pytest suite run against target/debug/rubsim.
bash scripts/python-test.sh

# A real Slurm run of scripts/slurm-sweep.sh: a one-node cluster on this
# machine, a 3-shard job array and its merge, checked against the unsharded map
# (about 15 s, plus installing slurm-wlm and munge the first time). Needs root.
if [ "$(id -u)" -eq 0 ]; then
    RUBSIM="${CARGO_TARGET_DIR:-target}/debug/rubsim" bash scripts/slurm-test.sh 3
else
    echo "test.sh: SKIPPED the Slurm run (needs root): run 'sudo bash scripts/slurm-test.sh'" >&2
fi
