#!/usr/bin/env bash
# The tb-centred verdicts (stable whirl per spin range, jump speeds with kinds,
# coexistence) at v_eps = 8e-6, 8e-7, 8e-8 m/s and in the exact friction limit, as the
# markdown table of docs/analytic.md ("The exact friction limit").
#
# Two `rubsim branches --json` runs: the config as it is (slip_scale_m_per_s = 8e-6,
# = 1e-3 Omega_min R, giving 8e-6, 8e-7 and exact) and with slip_scale_m_per_s = 8e-7 (giving 8e-7,
# 8e-8 and exact); scripts/exact_limit_table.py merges them. Needs only python3's stdlib.
# Usage: scripts/exact_limit_table.sh [rubsim binary]   (default: target/release/rubsim)
set -euo pipefail
cd "$(dirname "$0")/.."
rubsim="${1:-target/release/rubsim}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
config=configs/study/tb-centred.toml
sed 's/^slip_scale_m_per_s = 8.0e-6$/slip_scale_m_per_s = 8.0e-7/' "$config" > "$work/tenth.toml"
grep -q '^slip_scale_m_per_s = 8.0e-7$' "$work/tenth.toml"
"$rubsim" branches "$config" --json --no-figure --force -o "$work/a.h5" > "$work/a.json"
"$rubsim" branches "$work/tenth.toml" --json --no-figure --force -o "$work/b.h5" > "$work/b.json"
python3 scripts/exact_limit_table.py "$work/a.json" "$work/b.json"
