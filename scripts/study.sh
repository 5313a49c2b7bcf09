#!/usr/bin/env bash
# Re-runs the Childs & Kumar two-bushing study of docs/study.md from scratch.
#
#   bash scripts/study.sh study-out        # results into study-out/
#
# For every config in configs/study/: `rubsim regions` (rigid-contact theory)
# and `rubsim sweep` (speed-up and speed-down, continuation), then a summary
# (study-out/summary.md: analytic prediction against simulation, per case) and
# a copy of the figures shown by docs/study.md into docs/figures/study/; then
# scripts/jumps_table.sh (study-out/jumps/jumps.md, docs/jumps.md) and scripts/slowdown.sh
# (study-out/slowdown/, the slowdown figure), and the total wall and CPU time.
# Environment: THREADS (default 2), CARGO_TARGET_DIR (default target/),
# COPY_FIGURES=0 to leave docs/figures/study/ alone.
set -euo pipefail

OUT="${1:-study-out}"
THREADS="${THREADS:-2}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
cd "$ROOT"

if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "study.sh: $OUT exists and is not empty; give a new folder" >&2
    exit 2
fi
mkdir -p "$OUT"
python3 -c 'import h5py, numpy' 2>/dev/null || {
    echo "study.sh: needs python3 with h5py and numpy (apt-get install python3-h5py)" >&2
    exit 2
}

start=$(date +%s)
echo "== build"
CARGO_TARGET_DIR="$TARGET" cargo build --release -p rubsim
RUBSIM="$TARGET/release/rubsim"

# Case list: config stem (configs/study/<stem>.toml).
CASES="tb-centred tb-three-quarter tb-overhung tb-centred-unequal tb-three-quarter-unequal tb-overhung-unequal flex tb-centred-mu-map"

for c in $CASES; do
    cfg="configs/study/$c.toml"
    echo "== $c: regions"
    "$RUBSIM" regions "$cfg" -o "$OUT/$c-regions.h5" > "$OUT/$c-regions.txt"
    echo "== $c: sweep"
    t0=$(date +%s)
    "$RUBSIM" sweep "$cfg" -o "$OUT/$c-sweep.h5" --threads "$THREADS" --quiet \
        > "$OUT/$c-sweep.txt"
    t1=$(date +%s)
    echo "$c $((t1 - t0))" >> "$OUT/timings.txt"
    cat "$OUT/$c-sweep.txt"
done

echo "== summary"
python3 - "$OUT" $CASES > "$OUT/summary.md" <<'PY'
import sys, h5py, numpy as np

out, cases = sys.argv[1], sys.argv[2:]
REG = {0: "no contact", 1: "rub", 2: "whirl", 3: "whip", 4: "single-contact whirl", 5: "mixed",
       6: "modulated whip"}
CREG = {0: "open", 1: "intermittent", 2: "rolling", 3: "slip fwd", 4: "slip back"}


def s(x):
    return x.decode() if isinstance(x, bytes) else str(x)


def phase_class(deg):
    if not np.isfinite(deg):
        return ""
    d = abs((deg + 180.0) % 360.0 - 180.0)
    return "cyl" if d < 30 else ("con" if d > 150 else f"{d:.0f}°")


def segments(job, n_c):
    """Runs of speeds with the same regime, contact states and contact-phase class."""
    sp = job["spin"][:]
    reg = job["regime"][:].astype(int)
    ph = np.degrees(job["phase_second_to_first"][:])
    w = np.array([job[f"contact_{c}/precession"][:] for c in range(n_c)])
    creg = np.array([job[f"contact_{c}/regime"][:].astype(int) for c in range(n_c)])
    lock = job["precession_locked"][:] if "precession_locked" in job else np.full(len(sp), np.nan)
    torque = job["spin_torque"][:] if "spin_torque" in job else np.full(len(sp), np.nan)
    ct = [job[f"contact_{c}/spin_torque"][:] if f"contact_{c}/spin_torque" in job
          else np.full(len(sp), np.nan) for c in range(n_c)]
    rows, i = [], 0
    while i < len(sp):
        def key_at(m):
            return (reg[m], phase_class(ph[m]), tuple(creg[:, m]), lock[m] == 0)
        key = key_at(i)
        k = i
        while k + 1 < len(sp) and key_at(k + 1) == key:
            k += 1
        ws = "/".join(f"{np.nanmean(np.abs(w[c, i:k + 1])):.0f}" for c in range(n_c))
        if key[0] == 2:
            ws = "−ΩR/C"
        elif key[0] in (3, 5, 6):
            ws = f"|ω| = {ws}"
        else:
            ws = ""
        states = "/".join(CREG[x] for x in key[2]) if n_c > 1 else ""
        states = f"[{states}]" if states else ""
        unlocked = " TWO FREQUENCIES" if key[3] else ""
        ph_txt = f"{np.nanmean(np.abs(ph[i:k + 1])):.0f}°" if key[1] and not key[3] else ""
        drives = [c for c in range(n_c) if np.nanmax(ct[c][i:k + 1]) > 0]
        drv = (" friction drives the spin at " + ",".join(f"contact {c + 1}" for c in drives)
               + f" (total torque {np.nanmean(torque[i:k + 1]):.2e} N m)") if drives else ""
        rows.append(f"{sp[i]:.2f}–{sp[k]:.2f} {REG[key[0]]} {states} {key[1] if not key[3] else ''}"
                    f" {ph_txt} {ws}{unlocked}{drv}".replace("  ", " ").strip())
        i = k + 1
    return rows


for c in cases:
    r = h5py.File(f"{out}/{c}-regions.h5")["regions"]
    f = h5py.File(f"{out}/{c}-sweep.h5")
    sw = f["sweep"]
    names = [s(x) for x in sw["contact_names"][:]]
    n_c = len(names)
    print(f"## {c}\n")
    print("Analytic (rubsim regions, rigid contact):\n")
    for case in ("single_contact", "in_phase", "out_of_phase"):
        g = r.get(f"whirl/{case}")
        if g is None:
            continue
        if "bands" in g:
            b = g["bands"][:]
            txt = "; ".join(f"spin {x[2]:.3f}–{x[3]:.3f} (W {x[0]:.1f}–{x[1]:.1f})" for x in b) or "none"
        else:
            txt = "not solved (unequal R/C)"
        print(f"* whirl {case}: {txt}")
    for j in range(n_c):
        g = r.get(f"mixed/rolling_{j}/bands")
        if g is not None and g.shape[0] > 0:
            txt = "; ".join(f"spin {x[2]:.3f}–{x[3]:.3f} (W {x[0]:.1f}–{x[1]:.1f})" for x in g[:])
            print(f"* mixed, {names[j]} rolling: {txt}")
    wp = r["whip/backward_precession"][:]
    ms = r["whip/minimum_spin"][:]
    phs = np.degrees(r["whip/phases"][:])
    for k in range(len(wp)):
        if wp[k] < 2000:
            print(f"* whip root W = {wp[k]:.1f} rad/s, phase {phs[k, -1]:.1f}°, above spin {ms[k]:.3f}")
    print()
    jm = sw["jumps"]
    axes = [s(x) for x in sw["axis_names"][:]]
    for g in range(int(sw["n_grid_points"][0])):
        jobs = [sw["jobs"][k] for k in sw["jobs"] if int(sw["jobs"][k]["grid_idx"][0]) == g]
        label = ", ".join(f"{a} = {v:g}" for a, v in zip(axes, jobs[0]["axis_values"][:])) or "single point"
        print(f"Simulation ({label}):\n")
        print(f"* jump-up {jm['jump_up'][g]:.3f}, jump-down {jm['jump_down'][g]:.3f}, "
              f"hysteresis {jm['hysteresis'][g]:.3f}, up entry {jm['up_entry'][g]:.3f}, "
              f"lower exit {jm['lower_exit'][g]:.3f} rad/s; sweep's analytic windows "
              f"{np.round(jobs[0]['analytic_whirl_windows'][:], 3).tolist()}")
        for job in jobs:
            fail = s(job.attrs["failure"])
            st = job["stationary"][:]
            print(f"* {s(job.attrs['direction'])}: " + "; ".join(segments(job, n_c))
                  + f" (non-stationary at {int((st == 0).sum())}/{len(st)} speeds)"
                  + (f" FAILED: {fail}" if fail else ""))
        print()
    try:
        for line in open(f"{out}/timings.txt"):
            if line.split()[0] == c:
                print(f"Sweep wall time: {line.split()[1]} s\n")
    except OSError:
        pass
PY
cat "$OUT/summary.md"

echo "== jumps: predicted against simulated (docs/jumps.md)"
THREADS="$THREADS" bash scripts/jumps_table.sh "$OUT/jumps" "$RUBSIM" > /dev/null
cat "$OUT/jumps/jumps.md"
echo "== slowdown: the anemometer with and without rub and side load (docs/study.md)"
COPY_FIGURES="${COPY_FIGURES:-1}" JOBS="$THREADS" RUBSIM="$RUBSIM" bash scripts/slowdown.sh "$OUT/slowdown"

end=$(date +%s)
# CPU time of this shell's finished children (the build, every rubsim run, the scripts).
cpu=$(awk -v hz="$(getconf CLK_TCK)" '{printf "%.0f", ($16 + $17) / hz}' /proc/$$/stat)
echo "study.sh: total wall time $((end - start)) s, CPU time ${cpu} s (including the build)" \
    | tee -a "$OUT/timings.txt"

if [ "${COPY_FIGURES:-1}" = "1" ]; then
    FIG=docs/figures/study
    mkdir -p "$FIG"
    for c in tb-centred tb-three-quarter tb-overhung tb-centred-unequal tb-three-quarter-unequal flex; do
        cp "$OUT/$c-sweep-precession-g0.png" "$FIG/$c-precession.png"
    done
    for c in tb-centred tb-overhung flex; do
        cp "$OUT/$c-sweep-amplitude-g0.png" "$FIG/$c-amplitude.png"
    done
    cp "$OUT/tb-centred-sweep-cascade-g0-up.png" "$FIG/tb-centred-cascade-up.png"
    cp "$OUT/tb-centred-regions-spin-map.png" "$FIG/tb-centred-spin-map.png"
    cp "$OUT/tb-overhung-regions-spin-map.png" "$FIG/tb-overhung-spin-map.png"
    cp "$OUT/tb-centred-mu-map-sweep-regimes.png" "$FIG/tb-centred-mu-map-regimes.png"
    echo "study.sh: figures copied to $FIG"
fi
