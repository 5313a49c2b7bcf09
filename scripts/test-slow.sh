#!/usr/bin/env bash
# The slow tests, marked `#[ignore]` so that the README's test command (scripts/test.sh)
# stays short: the golden sweep of the main job (crates/rubsim/tests/rubsim/golden.rs) and
# rub-sweep's black-case-a map (crates/rub-sweep/tests/rub_sweep/black_case_a.rs), the
# periodic and relative orbits of rub-steady and the anisotropic sweeps of rub-sweep.
# .ci/run runs this after scripts/test.sh, so CI runs every test but one study-sized
# check: the ROSS rotor's sweep against its predicted jumps
# (crates/rubsim/tests/rubsim/ross_rub.rs, about 160 s on 2 cores), which
# scripts/ross-rub-check.sh runs. Run both by hand before a change that moves numbers. `--workspace` resolves features as scripts/test.sh does, so
# after it this reuses its build.
set -euo pipefail
cd "$(dirname "$0")/.."
# The compiler settings of scripts/test.sh's build, so that this reuses it.
# shellcheck source=scripts/build-env.sh
source scripts/build-env.sh

# Every `#[ignore]` test of the workspace is a slow test, and `--ignored` runs exactly
# those (scripts/test.sh lists them as "ignored") but the ROSS study check; `--tests`
# leaves the doc-tests out.
cargo test --workspace --locked --tests -- --ignored --skip ross_rub::
