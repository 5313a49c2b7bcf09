#!/usr/bin/env bash
# The Python package's tests: builds the extension from this checkout into a
# virtualenv under target/ (created once; maturin, numpy, h5py, pytest, mypy and xarray
# installed once), then runs python/tests with pytest against the CLI binary of this checkout.
#
# The virtualenv is scripts/python-venv.sh's (scripts/test.sh makes it while it compiles).
# The extension (package rubsim-python, a member of the root workspace) is built with
# maturin's default *dev* profile, which the workspace's test profile inherits unchanged,
# into the workspace's target/, with the features `cargo test --workspace` resolves
# (python/Cargo.toml) and the compiler settings of scripts/build-env.sh: after
# scripts/test.sh's test build it compiles only PyO3, numpy and the extension (which
# clippy's driver lints as it compiles it, `-D warnings`), and links the test build's
# libraries. The script prints how many crates that build compiled. Floating-point results do not depend on the optimisation level (no fast-math,
# no FMA contraction in Rust), and the tests check it: every array returned equals the
# CLI's file bit for bit.
#
# Usage: bash scripts/python-test.sh [pytest args]. Idempotent; a rerun rebuilds only
# what changed. Users install with `pip install ./python` (a release build).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/build-env.sh
source scripts/build-env.sh

say() { printf 'python-test: %s\n' "$*" >&2; }
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$target/pyenv"

bash scripts/python-venv.sh
# The CLI the tests compare against, built as `cargo test --workspace` builds it (the same
# features and compiler, so the extension below reuses its libraries); after scripts/test.sh
# a no-op.
[ -x "$target/debug/rubsim" ] || cargo test --workspace --no-run --locked
export CARGO_TARGET_DIR="$target"
log="$target/python-extension-build.log"
if ! VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
    "$venv/bin/maturin" develop --locked --manifest-path python/Cargo.toml >"$log" 2>&1; then
    cat "$log" >&2
    exit 1
fi
# The crates this build compiled: after scripts/test.sh's test build, PyO3's, numpy's and the
# extension's alone; one of ours here means the features or profiles drifted apart.
compiled="$(grep -c '^ *Compiling ' "$log" || true)"
say "the extension's build compiled $compiled crates: $(sed -n 's/^ *Compiling \([^ ]*\) .*/\1/p' "$log" | tr '\n' ' ')"
RUBSIM_CLI="$target/debug/rubsim" "$venv/bin/python" -m pytest -q python/tests "$@"
