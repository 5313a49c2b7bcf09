#!/usr/bin/env bash
# The main job on the embedded default case: set-up, build, run.
# Writes rubsim-out/black-case-a-sweep.h5 and its figures.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p rubsim-out
cargo run --release --locked -p rubsim -- sweep -o rubsim-out/black-case-a-sweep.h5 --force "$@"
