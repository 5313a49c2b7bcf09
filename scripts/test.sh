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
cargo clippy --workspace --all-targets --locked -- -D warnings
# Includes tests/tests/architecture.rs, which also refuses unused dependencies (every
# declared dependency must be named in the code its kind compiles): no tool to install.
cargo test --workspace --locked
