#!/usr/bin/env bash
# The anemometer slowdown study of docs/study.md §8 (physics.md §6).
#
#   bash scripts/slowdown.sh slowdown-out          # results into slowdown-out/
#
# For each wind speed V: the centred two-bushing rotor of configs/study/tb-anemometer.toml
# with a free spin driven by the cup-anemometer torque, started on the rolling orbit at the
# free-running speed Ω₀(V), run until the spin is steady; the steady speed with rub (mean
# over the last window) against Ω₀(V) without rub, the loss in per cent, the regime, and the
# small-torque estimate ΔΩ ≈ T_rub/|∂T/∂Ω|. Writes slowdown-out/summary.md and
# slowdown-out/slowdown.png (copied to docs/figures/study/ unless COPY_FIGURES=0).
# Environment: WINDS (m/s list), INERTIA_SCALE (default 0.1, see below), JOBS (default 2),
# CARGO_TARGET_DIR, RUBSIM (a built binary: skips the build).
#
# INERTIA_SCALE: the spin state's I_p is the model's 2e-4 kg m² times this factor (the
# gyroscopic matrix keeps the model's). The steady speed does not depend on I_p (at a steady
# state Ω̇ = 0); a smaller I_p only shortens the approach, τ = I_p/|∂T/∂Ω| (8.4 s at
# V = 0.9 m/s with the model's I_p). Each run lasts 8τ.
set -euo pipefail

OUT="${1:-slowdown-out}"
WINDS="${WINDS:-0.9 1.1 1.3 1.5 1.6 1.7 1.9 2.2 2.6 3.0 4.0 6.0}"
INERTIA_SCALE="${INERTIA_SCALE:-0.1}"
JOBS="${JOBS:-2}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
cd "$ROOT"

if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "slowdown.sh: $OUT exists and is not empty; give a new folder" >&2
    exit 2
fi
mkdir -p "$OUT"
python3 -c 'import matplotlib, numpy' 2>/dev/null || {
    echo "slowdown.sh: needs python3 with numpy and matplotlib" >&2
    exit 2
}
start=$(date +%s)
if [ -z "${RUBSIM:-}" ]; then
    CARGO_TARGET_DIR="$TARGET" cargo build --release -p rubsim
    RUBSIM="$TARGET/release/rubsim"
fi

# One config per wind speed.
python3 - "$OUT" "$INERTIA_SCALE" $WINDS <<'PY'
import math, re, sys
out, scale, names = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
base = open("configs/study/tb-anemometer.toml").read()
cc, cv, r, area, rho, cups = 1.42, 0.38, 0.07, 2.0e-3, 1.225, 3
k = math.sqrt(cv / cc)
inertia = 2.0e-4 * scale
for name in names:
    v = float(name)
    omega0 = v / r * (1 - k) / (1 + k)
    K = 0.25 * cups * rho * area * r
    slope = 2 * K * r * (cc * abs(v - omega0 * r) + cv * (v + omega0 * r))
    tau = inertia / slope
    duration = 8 * tau
    text = re.sub(r'name = "[^"]*"', f'name = "slowdown-v{v:g}"', base, count=1)
    text = re.sub(r"spin_rad_per_s = [0-9.e+-]+", f"spin_rad_per_s = {omega0!r}", text)
    text = re.sub(r"duration_s = [0-9.e+-]+", f"duration_s = {duration!r}", text)
    text = re.sub(r"analysis_window_s = [0-9.e+-]+", f"analysis_window_s = {tau!r}", text)
    text = re.sub(r"wind_speed_m_per_s = [0-9.e+-]+", f"wind_speed_m_per_s = {v!r}", text)
    text = text.replace('drive = "anemometer"',
                        f'drive = "anemometer"\npolar_inertia_kg_m2 = {inertia!r}')
    text = text.replace("relative_tolerance = 1.0e-7", 'relative_tolerance = 1.0e-7\nmethod = "bdf"')
    open(f"{out}/v{name}.toml", "w").write(text)
PY

for v in $WINDS; do echo "$v"; done | xargs -P "$JOBS" -I{} sh -c \
    "'$RUBSIM' simulate '$OUT/v{}.toml' -o '$OUT/v{}.h5' --json --no-figure > '$OUT/v{}.json' 2> '$OUT/v{}.err' || echo 'v{} failed' >> '$OUT/failed.txt'"

python3 - "$OUT" $WINDS <<'PY'
import json, math, sys
import h5py, numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
out, names = sys.argv[1], sys.argv[2:]
cc, cv, r, area, rho, cups = 1.42, 0.38, 0.07, 2.0e-3, 1.225, 3
K = 0.25 * cups * rho * area * r
rows = []
for name in names:
    v = float(name)
    try:
        s = json.load(open(f"{out}/v{name}.json"))
    except Exception as e:
        rows.append((v, None, str(e)))
        continue
    fs = s["free_spin"]
    omega0 = fs["drive_equilibrium_rad_per_s"]
    with h5py.File(f"{out}/v{name}.h5") as f:
        t = f["/simulate/history/time"][:]
        spin = f["/simulate/history/spin"][:]
    t0 = s["resolved"]["window_start"]
    window = t >= t0
    mean = float(np.mean(spin[window]))
    # Drift over the window: a steady spin has none.
    drift = float(spin[window][-1] - spin[window][0])
    slope = 2 * K * r * (cc * abs(v - mean * r) + cv * (v + mean * r))
    torque = s["spin_torque_n_m"]
    rows.append(dict(v=v, omega0=omega0, mean=mean, loss=100 * (mean - omega0) / omega0,
                     regime=s["regime"], drift=drift, torque=torque,
                     estimate=100 * torque / slope / omega0,
                     residual=fs["energy"]["relative_residual"], steps=s["steps"]))
with open(f"{out}/summary.md", "w") as md:
    md.write("| V (m/s) | Ω₀ (rad/s) | Ω with rub (rad/s) | loss (%) | T_rub/|∂T/∂Ω| (%) | regime | rub torque (N m) | drift over window (rad/s) | energy residual | steps |\n")
    md.write("|--:|--:|--:|--:|--:|:--|--:|--:|--:|--:|\n")
    for row in rows:
        if not isinstance(row, dict):
            md.write(f"| {row[0]} | failed: {row[2]} |\n")
            continue
        md.write(f"| {row['v']:g} | {row['omega0']:.4f} | {row['mean']:.4f} | {row['loss']:.2f} | {row['estimate']:.2f} | {row['regime']} | {row['torque']:.3e} | {row['drift']:.1e} | {row['residual']:.1e} | {row['steps']} |\n")
good = [row for row in rows if isinstance(row, dict)]
fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
vs = [row["v"] for row in good]
top.plot(vs, [row["omega0"] for row in good], "k-", label="no rub: Ω₀(V)")
markers = {"whirl": "o", "whip": "s", "no contact": "x", "intermittent rub": "^", "mixed": "D", "single-contact whirl": "v"}
for regime in sorted({row["regime"] for row in good}):
    sel = [row for row in good if row["regime"] == regime]
    top.plot([row["v"] for row in sel], [row["mean"] for row in sel], markers.get(regime, "*"), label=f"with rub: {regime}")
    bottom.plot([row["v"] for row in sel], [row["loss"] for row in sel], markers.get(regime, "*"), label=regime)
bottom.plot(vs, [row["estimate"] for row in good], "k:", label="T_rub/|∂T/∂Ω|")
bottom.axhspan(-3.0, -1.5, color="0.85", label="field −1.5 … −3 %")
bottom.axhline(-6.5, color="0.5", ls="--", lw=0.8, label="field worst −6.5 %")
top.set_ylabel("steady spin (rad/s)")
bottom.set_ylabel("speed change (%)")
bottom.set_xlabel("wind speed V (m/s)")
top.legend(fontsize=8)
bottom.legend(fontsize=8)
top.set_title("Two-bushing rotor, cup-anemometer drive: steady speed with rub")
fig.tight_layout()
fig.savefig(f"{out}/slowdown.png", dpi=110)
PY
end=$(date +%s)
echo "slowdown.sh: $((end - start)) s wall" | tee "$OUT/timing.txt"
cat "$OUT/summary.md"
if [ "${COPY_FIGURES:-1}" != 0 ]; then
    mkdir -p docs/figures/study
    cp "$OUT/slowdown.png" docs/figures/study/slowdown.png
fi
