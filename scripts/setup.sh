#!/usr/bin/env bash
# Installs what building and testing rubsim needs, if missing:
#   * libhdf5-dev and pkg-config (the hdf5-metno crate links libhdf5),
#   * Python with h5py and numpy (the end-to-end test reads our files with h5py).
# Idempotent; safe to run often. On systems without apt-get it prints exactly
# what to install and stops.
set -euo pipefail

say() { printf 'setup: %s\n' "$*" >&2; }

need_hdf5=0
if ! pkg-config --exists hdf5 2>/dev/null && [ ! -e /usr/include/hdf5/serial/hdf5.h ] && [ ! -e /usr/include/hdf5.h ]; then
    need_hdf5=1
fi
command -v pkg-config >/dev/null 2>&1 || need_hdf5=1

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null 2>&1; then sudo "$@"; else
        say "need root to run: $*"; return 1; fi
}

if [ "$need_hdf5" -eq 1 ]; then
    if command -v apt-get >/dev/null 2>&1; then
        say "installing libhdf5-dev and pkg-config with apt-get"
        as_root apt-get update -qq
        DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq libhdf5-dev pkg-config >/dev/null
    else
        say "cannot install the HDF5 C library here (no apt-get). Install, then re-run:"
        say "  Fedora/RHEL: dnf install hdf5-devel pkgconf-pkg-config"
        say "  Arch:        pacman -S hdf5 pkgconf"
        say "  macOS:       brew install hdf5 pkg-config   (then export HDF5_DIR=\$(brew --prefix hdf5))"
        say "  any:         HDF5 >= 1.10 with headers, and set HDF5_DIR to its prefix"
        exit 1
    fi
fi

# Python with h5py, for the end-to-end test. Prefer the python3 on PATH with pip;
# fall back to Debian's python3-h5py (PEP 668 forbids pip on Debian's own python).
python_with_h5py() {
    for candidate in "${RUBSIM_PYTHON:-}" python3 /usr/bin/python3; do
        [ -n "$candidate" ] || continue
        if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import h5py, numpy' >/dev/null 2>&1; then
            command -v "$candidate"; return 0
        fi
    done
    return 1
}

if ! python_with_h5py >/dev/null; then
    if command -v python3 >/dev/null 2>&1 && python3 -m pip --version >/dev/null 2>&1 \
        && python3 -m pip install -q h5py numpy >/dev/null 2>&1; then
        say "installed h5py and numpy with pip"
    elif command -v apt-get >/dev/null 2>&1; then
        say "installing python3-h5py with apt-get"
        as_root apt-get update -qq
        DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq python3 python3-h5py python3-numpy >/dev/null
    else
        say "cannot install h5py: install Python 3 with h5py and numpy (pip install h5py numpy), then re-run"
        exit 1
    fi
fi
python_with_h5py >/dev/null || { say "h5py still not importable; install it and set RUBSIM_PYTHON"; exit 1; }

# matplotlib, for the figures of scripts/slowdown.sh and scripts/study.sh (docs/study.md);
# optional: the tests do not need it.
if ! "$(python_with_h5py)" -c 'import matplotlib' >/dev/null 2>&1; then
    if "$(python_with_h5py)" -m pip --version >/dev/null 2>&1 \
        && "$(python_with_h5py)" -m pip install -q matplotlib >/dev/null 2>&1; then
        say "installed matplotlib with pip"
    elif command -v apt-get >/dev/null 2>&1; then
        say "installing python3-matplotlib with apt-get"
        DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq python3-matplotlib >/dev/null \
            || say "could not install matplotlib: the study scripts' figures need it"
    else
        say "matplotlib not installed: the study scripts' figures need it (pip install matplotlib)"
    fi
fi
