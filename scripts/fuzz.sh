#!/usr/bin/env bash
# The fuzz harness on demand: N mutants of each kind (config mutants across every
# command, ROSS-file mutants, and 4 N bit flips of a map), release build. CI runs the
# fixed corpus of 6 (crates/rubsim/tests/rubsim/fuzz.rs). Each line of the report names the
# seed, the command and the mutated line; a failure (panic, signal death, exit 1 on the
# one mutated value, any other exit but 0 or 2) fails the run. Usage: scripts/fuzz.sh [N] (default 200).
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-200}"
RUBSIM_FUZZ_N="$n" cargo test --release -p rubsim --test rubsim fuzz:: -- --nocapture --test-threads 1
