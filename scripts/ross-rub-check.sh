#!/usr/bin/env bash
# The study-sized check of the periodic-orbit predictions on an imported ROSS rotor
# (docs/analytic.md, "Unbalance-driven partial rub of a ROSS rotor"): the stepped sweep of
# configs/ross-unbalance-rub.toml up and down against the jumps its synchronous periodic
# orbits predict, each simulated jump within one speed step of a predicted one
# (crates/rubsim/tests/rubsim/ross_rub.rs). About 160 s on 2 cores after the build, so
# scripts/test-slow.sh leaves it out of the README's test command; run it before a change
# to the shooting, the periodic branches or the sweep's prediction.
#
#   bash scripts/ross-rub-check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/build-env.sh
source scripts/build-env.sh
cargo test -p rubsim --locked --test rubsim ross_rub:: -- --ignored --nocapture
