#!/usr/bin/env bash
# Builds the portable rubsim wheel: HDF5 compiled from hdf5-metno's bundled source and
# linked statically into the extension module (python/Cargo.toml's `static-hdf5` feature).
#
# Needs a C compiler, Python >= 3.9 with the venv module, the Rust toolchain, and network
# access to PyPI (CMake >= 3.26, maturin, auditwheel) and crates.io (hdf5-metno-src).
# It does not need libhdf5-dev. The CMake comes from PyPI's `cmake` package inside the
# venv, because HDF5's CMake build requires 3.26 or later (Debian 12 ships 3.25).
#
# Usage: bash scripts/build-wheel.sh [OUT_DIR]    (default OUT_DIR: target/wheels-static)
# Then:  pip install OUT_DIR/rubsim-*.whl
# Environment: BUILD_WHEEL_VENV (default target/build-wheel-venv), CARGO_TARGET_DIR
# (default target/wheel-static: a target folder of its own, since the HDF5 crates are
# compiled with other features than the workspace's).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/target/wheels-static}
venv=${BUILD_WHEEL_VENV:-$root/target/build-wheel-venv}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target/wheel-static}

say() { printf 'build-wheel: %s\n' "$*" >&2; }

command -v cc >/dev/null 2>&1 || { say "no C compiler (cc) on PATH: install gcc or clang"; exit 1; }
command -v cargo >/dev/null 2>&1 || { say "no cargo on PATH: install Rust with rustup"; exit 1; }

if [ ! -x "$venv/bin/python" ]; then
    say "creating the build venv $venv"
    python3 -m venv "$venv"
fi
say "installing CMake, maturin, auditwheel and patchelf into the venv"
"$venv/bin/pip" install -q "cmake>=3.26,<4" "maturin>=1.5,<2" auditwheel patchelf
export PATH="$venv/bin:$PATH"
say "$(cmake --version | head -n 1)"

mkdir -p "$out"
say "maturin build --release --features static-hdf5 (compiles HDF5, then the engines)"
start=$(date +%s)
(cd "$root/python" && maturin build --release --features static-hdf5 --out "$out")
say "built in $(( $(date +%s) - start )) s"

wheel=$(ls -t "$out"/rubsim-*.whl | head -n 1)
say "wheel: $wheel"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -m zipfile -e "$wheel" "$tmp"
so=$(find "$tmp" -name '_rubsim*.so' | head -n 1)
say "shared libraries the extension module needs (ldd):"
ldd "$so" >&2
if ldd "$so" | grep -Eq 'libhdf5|libcurl'; then
    say "the module still links libhdf5 or libcurl dynamically: not portable"
    exit 1
fi
say "auditwheel show:"
auditwheel show "$wheel" >&2
