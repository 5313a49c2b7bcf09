#!/usr/bin/env bash
# Map speed-up of `start = "steady"`: black-case-a at μ = 0.3, 46 speeds up
# and down (configs/black-case-a.toml with one grid value), run with the default
# continuation start and with the steady start, on 1 and 2 threads. Prints wall and CPU
# time of each run and checks that the steady-start maps of 1 and 2 threads hold the same
# numbers (the summary JSON without file names). Wall time on a shared machine is noisy,
# so it also prints the work bound of each start from the files' per-speed RHS counts:
# with P threads a map takes at least max(total/P, critical path) RHS calls, the critical
# path being the longest job (continuation: a whole sweep) or the longest speed (steady).
# Usage: bash scripts/steady-start-speedup.sh [path/to/rubsim]   (default target/release/rubsim)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/rubsim}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
base="$dir/continuation.toml"
sed -e 's/^"contacts\[\*\].friction_coefficient" = .*/"contacts[*].friction_coefficient" = [0.3]/' \
    configs/black-case-a.toml > "$base"
sed -e 's/^start = "rolling"/start = "steady"/' "$base" > "$dir/steady.toml"
for start in continuation steady; do
  for threads in 1 2; do
    /usr/bin/time -f "$start threads=$threads: wall %e s, CPU %U+%S s" \
      "$bin" sweep "$dir/$start.toml" -o "$dir/$start-$threads.h5" --force --quiet \
      --no-figure --json --threads "$threads" 2> "$dir/time" \
      | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("output"); print(json.dumps(d, sort_keys=True))' \
      > "$dir/$start-$threads.json"
    tail -1 "$dir/time"
  done
done
if cmp -s "$dir/steady-1.json" "$dir/steady-2.json"; then
  echo "steady start: 1 and 2 threads give the same summary"
else
  echo "steady start: 1 and 2 threads DIFFER" && exit 1
fi
python3 - "$dir" <<'PY'
import json, sys
d = sys.argv[1]
for start in ("continuation", "steady"):
    g = json.load(open(f"{d}/{start}-2.json"))["grid"][0]
    print(f"{start}: jump-up {g['jump_up_rad_per_s']}, jump-down {g['jump_down_rad_per_s']}, "
          f"predicted up {[j['spin_rad_per_s'] for j in g['predicted_jump_up']]}, "
          f"fallback speeds {len(g['steady_start_fallback_rad_per_s'])}")
PY
python3 - "$dir" <<'PY'
import sys, h5py
d = sys.argv[1]
for start in ("continuation", "steady"):
    with h5py.File(f"{d}/{start}-2.h5") as f:
        jobs = [f["sweep/jobs"][name]["rhs_calls"][()] for name in f["sweep/jobs"]]
    total = sum(float(j.sum()) for j in jobs)
    path = max(float(j.sum()) for j in jobs) if start == "continuation" else \
        max(float(j.max()) for j in jobs)
    bounds = ", ".join(f"P={p}: speed-up <= {total / max(total / p, path):.1f}" for p in (2, 64))
    print(f"{start}: {total:.3e} RHS calls, critical path {path:.3e}; {bounds}")
PY
