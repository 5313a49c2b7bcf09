#!/usr/bin/env bash
# Runs the dynamics criterion bench and the Python peers (scipy solve_ivp on black-case-a,
# ROSS time integration of the beam-element rotor) in ONE invocation, one after the other
# on the same machine, and prints the side-by-side ratios (peer time / rubsim time, so
# "12x" means rubsim takes 1/12 of the peer's time per simulated time unit or second).
#
# Usage (from anywhere; runs in the repository root):
#   scripts/peers/run_dynamics_peers.sh [OUT_DIR]            (default /tmp/rubsim-dynamics-peers)
# Environment:
#   CARGO_TARGET_DIR  cargo's target dir (criterion writes its estimates under it)
#   SCIPY_PYTHON      Python with scipy + numpy          (default: python3)
#   ROSS_PYTHON       Python with ross-rotordynamics 2.3.0 (default: /tmp/rossenv/bin/python)
#   SKIP_BENCH=1      reuse the criterion estimates and PEER lines of the last run in OUT_DIR
# Outputs in OUT_DIR: bench.log (criterion + PEER lines), peer_lines.txt, scipy.json,
# ross.json, summary.md (the tables printed at the end).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-/tmp/rubsim-dynamics-peers}
SCIPY_PYTHON=${SCIPY_PYTHON:-python3}
ROSS_PYTHON=${ROSS_PYTHON:-/tmp/rossenv/bin/python}
TARGET=${CARGO_TARGET_DIR:-target}
mkdir -p "$OUT"

echo "== machine: $(nproc) cores, $(uname -srm), $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD)$(git diff --quiet || echo '+dirty')"
echo "== $(rustc --version); $("$SCIPY_PYTHON" --version 2>&1) for scipy; ROSS python $("$ROSS_PYTHON" --version 2>&1)"

if [[ "${SKIP_BENCH:-0}" != 1 ]]; then
  echo "== 1/3 criterion: cargo bench -p rubsim-benches --bench dynamics"
  cargo bench -p rubsim-benches --bench dynamics 2>&1 | tee "$OUT/bench.log" | grep -E 'time:|^PEER|^[a-z]' || true
  grep '^PEER' "$OUT/bench.log" > "$OUT/peer_lines.txt"
fi

echo "== 2/3 scipy: $SCIPY_PYTHON scripts/peers/scipy_black_case_a.py"
"$SCIPY_PYTHON" scripts/peers/scipy_black_case_a.py --reference "$OUT/peer_lines.txt" --json "$OUT/scipy.json"

echo "== 3/3 ROSS: $ROSS_PYTHON scripts/peers/ross_transient.py"
"$ROSS_PYTHON" scripts/peers/ross_transient.py --reference "$OUT/peer_lines.txt" --json "$OUT/ross.json" 2>/dev/null

echo "== ratios"
"$SCIPY_PYTHON" - "$TARGET/criterion" "$OUT" <<'PY' | tee "$OUT/summary.md"
import json, sys
from pathlib import Path

criterion, out = Path(sys.argv[1]), Path(sys.argv[2])
bench = {}
for path in criterion.glob("**/new/benchmark.json"):
    full_id = json.loads(path.read_text())["full_id"]
    estimates = json.loads((path.parent / "estimates.json").read_text())
    bench[full_id] = (estimates["median"]["point_estimate"] * 1e-9,
                      estimates["mean"]["point_estimate"] * 1e-9)
scipy_results = json.loads((out / "scipy.json").read_text())
ross = json.loads((out / "ross.json").read_text())

def median(name):
    return bench[name][0]

print("\n### black-case-a: rubsim against scipy solve_ivp (rtol 1e-8, atol 1e-10 unless noted)\n")
print("| regime | code and integrator | ms per time unit (1-unit span) | ms per time unit (20-unit span) "
      "| error after 20 units | scipy RK45 / this (1-unit / 20-unit) | scipy LSODA / this (1-unit / 20-unit) |")
print("|:--|:--|--:|--:|--:|--:|--:|")

def per_unit(name, units):
    return median(name) * 1e3 / units if name in bench else float("nan")

best = {}
for regime in ("whirl", "whip"):
    case = scipy_results["cases"][regime]
    rk45, lsoda = case["RK45"], case["LSODA"]
    # (label, 1-unit bench, 20-unit bench, error key)
    rows = (("dopri5", f"black_case_a one time unit {regime}",
             f"black_case_a twenty time units/{regime}", "rubsim_error_d_after_20"),
            ("bdf", f"black_case_a one time unit {regime} bdf",
             f"black_case_a twenty time units/{regime} bdf", "rubsim_bdf_error_d_after_20"),
            ("rodas4", f"black_case_a one time unit {regime} rodas4", None,
             "rubsim_rodas4_error_d_after_20"),
            ("automatic", f"black_case_a one time unit {regime} automatic", None, None))
    for label, one_name, long_name, error_key in rows:
        one = per_unit(one_name, 1.0)
        long = per_unit(long_name, 20.0) if long_name else float("nan")
        error = case.get(error_key, float("nan")) if error_key else float("nan")
        print(f"| {regime} | rubsim {label} (criterion median) | {one:.4f} | {long:.4f} | {error:.1e} | "
              f"{rk45['ms_per_unit_1'] / one:.0f}x / {rk45['ms_per_unit_long'] / long:.0f}x | "
              f"{lsoda['ms_per_unit_1'] / one:.1f}x / {lsoda['ms_per_unit_long'] / long:.1f}x |")
        for span, value in (("1", one), ("20", long)):
            if value == value and (span not in best.get(regime, {}) or value < best[regime][span][1]):
                best.setdefault(regime, {})[span] = (label, value)
    for label in ("RK45", "LSODA", "LSODA-tight", "BDF"):
        if label not in case:
            continue
        e = case[label]
        tol = "" if label != "LSODA-tight" else f" (rtol {e['rtol']:.0e}, atol {e['atol']:.0e})"
        print(f"| {regime} | scipy {e['method']}{tol} | {e['ms_per_unit_1']:.3f} | "
              f"{e['ms_per_unit_long']:.3f} | {e['error_d_long']:.1e} | — | — |")
print("\nerror = |d − d_ref|/|d_ref| of the contact displacement d = z_r − z_s after 20 time units,"
      " d_ref from scipy DOP853 at rtol 1e-13.\n")
targets = {"whirl": 300.0, "whip": 100.0}
print("| regime | target | fastest rubsim, 1-unit span | vs RK45 | vs LSODA "
      "| fastest rubsim, 20-unit span | vs RK45 | vs LSODA |")
print("|:--|--:|:--|--:|--:|:--|--:|--:|")
for regime in ("whirl", "whip"):
    case = scipy_results["cases"][regime]
    (l1, t1), (l20, t20) = best[regime]["1"], best[regime]["20"]
    print(f"| {regime} | {targets[regime]:.0f}x | {l1} {t1:.4f} ms | "
          f"{case['RK45']['ms_per_unit_1'] / t1:.0f}x | {case['LSODA']['ms_per_unit_1'] / t1:.1f}x | "
          f"{l20} {t20:.4f} ms | {case['RK45']['ms_per_unit_long'] / t20:.0f}x | "
          f"{case['LSODA']['ms_per_unit_long'] / t20:.1f}x |")

print("\n### beam-element rotor on bearings, unbalance from rest, no contact: rubsim against ROSS "
      f"{ross['ross']} (span {ross['span']} s for ROSS, 10 ms for rubsim)\n")
print("| code | integrator | step | s per simulated second | disk error at 10 ms | ROSS / rubsim-full | ROSS / rubsim-modal |")
print("|:--|:--|--:|--:|--:|--:|--:|")
rust_full = median("rotor on bearings 10 ms unbalance full") * 100.0
rust_modal = median("rotor on bearings 10 ms unbalance modal 3000 Hz") * 100.0
print(f"| rubsim | dopri5 full (54 coordinates), rtol 1e-6 | adaptive | {rust_full:.3f} | "
      f"{ross.get('rubsim_full_error_disk_10ms', float('nan')):.1e} | 1 | — |")
print(f"| rubsim | dopri5 modal ≤ 3000 Hz (14 coordinates), rtol 1e-6 | adaptive | {rust_modal:.3f} | "
      f"{ross.get('rubsim_modal3000Hz_error_disk_10ms', float('nan')):.1e} | — | 1 |")
for suffix, key in ((" rodas4", "full_rodas4"), (" bdf", "full_bdf")):
    name = f"rotor on bearings 10 ms unbalance full{suffix}"
    if name in bench:
        other = median(name) * 100.0
        print(f"| rubsim |{suffix} full (54 coordinates), rtol 1e-6 | adaptive | {other:.3f} | "
              f"{ross.get(f'rubsim_{key}_error_disk_10ms', float('nan')):.1e} | "
              f"{rust_full / other:.2f} (dopri5 / this) | — |")
for run in ross["runs"]:
    name = {"lsim": "run_time_response default (scipy lsim, full)",
            "newmark": "run_time_response newmark (full)",
            "newmark-pseudomodal": f"run_time_response newmark pseudomodal ({ross['pseudomodal_modes']} modes)"}[run["variant"]]
    print(f"| ROSS | {name} | {run['dt']:.0e} s | {run['s_per_simulated_s']:.3f} | "
          f"{run.get('error_disk_10ms', float('nan')):.1e} | {run['s_per_simulated_s'] / rust_full:.1f}x | "
          f"{run['s_per_simulated_s'] / rust_modal:.1f}x |")
print("\ndisk error = |z − z_ref|/|z_ref| of the disk displacement at 10 ms, z_ref from rubsim dopri5 full at rtol 1e-10.")

print("\n### other rubsim benches (criterion median)\n")
print("| bench | median | per simulated second |")
print("|:--|--:|--:|")
for name, per in (("black_case_a rhs", None), ("flexible rotor-casing rhs", None),
                  ("flexible rotor-casing one ms rubbing full", 1e3),
                  ("flexible rotor-casing one ms rubbing modal 3000 Hz", 1e3),
                  ("flexible rotor-casing one ms no contact full", 1e3),
                  ("rotor on bearings 10 ms unbalance full", 1e2),
                  ("rotor on bearings 10 ms unbalance modal 3000 Hz", 1e2),
                  ("rotor on bearings 10 ms unbalance full rodas4", 1e2),
                  ("rotor on bearings 10 ms unbalance full bdf", 1e2)):
    if name not in bench:
        continue
    t = median(name)
    shown = f"{t * 1e9:.0f} ns" if t < 1e-5 else f"{t * 1e3:.3f} ms"
    print(f"| {name} | {shown} | {'' if per is None else f'{t * per:.3f} s'} |")
PY
