#!/usr/bin/env bash
# The virtualenv of the Python package's tests (scripts/python-test.sh): target/pyenv, made
# once, with maturin, numpy, h5py, pytest, mypy and xarray installed once. Idempotent.
# scripts/test.sh runs it in the background while the workspace compiles: the download
# waits on the network, not on the cores.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf 'python-venv: %s\n' "$*" >&2; }
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$target/pyenv"
base="${RUBSIM_PYTHON_BASE:-python3}"
mkdir -p "$target"

if [ ! -x "$venv/bin/python" ]; then
    if ! "$base" -m venv "$venv" 2>/dev/null; then
        rm -rf "$venv"
        # Debian's python3 has no ensurepip without python3-venv.
        if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ]; then
            say "installing python3-venv with apt-get"
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
            "$base" -m venv "$venv"
        else
            say "cannot create a virtualenv with $base (install python3-venv), then re-run"
            exit 1
        fi
    fi
fi
# mypy checks the package's types from a user's side (test_mypy_sees_the_types); xarray
# is the optional dependency of Result.to_xarray.
if ! "$venv/bin/python" -c 'import maturin, numpy, h5py, pytest, mypy, xarray' >/dev/null 2>&1; then
    say "installing maturin, numpy, h5py, pytest, mypy and xarray into $venv"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check "maturin>=1.5,<2" numpy h5py pytest \
        mypy xarray
fi
