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
# Environment: WINDS (m/s list), VARIANTS (default "rub side both", below), INERTIA_SCALE
# (default 0.1, see below), JOBS (default 2), CARGO_TARGET_DIR, RUBSIM (a built binary:
# skips the build).
#
# VARIANTS: "rub", the rotor started on the rolling orbit with the default start
# imperfection (physics.md §4.1), so that a whirl whose instability grows within the run
# is left (one that grows more slowly is not); "side", the wind's side load: the cups' net drag
# F = (n/2)·ρ·A·C_c·(V − Ω₀r)² (∝ V², 0.087 N at 6 m/s), a constant lateral force along +x
# on the rotor, expressed with the gravity keys as g_x = F/m_rotor (it also acts on the
# housing mass, whose springs carry it: a static housing offset that does not load the
# contacts), the rotor started at rest touching both bushings on the +x side; "both", the
# side load with the rolling start. The side load alone, without whirl (the loaded shaft
# sliding in the bushings, total normal force F), has the small-torque estimate
# μ·R·F/|∂T/∂Ω|; whether a run keeps that state or whirls is its printed regime.
#
# INERTIA_SCALE: the spin state's I_p is the model's 2e-4 kg m² times this factor (the
# gyroscopic matrix keeps the model's). The steady speed does not depend on I_p (at a steady
# state Ω̇ = 0); a smaller I_p only shortens the approach, τ = I_p/|∂T/∂Ω| (8.4 s at
# V = 0.9 m/s with the model's I_p). Each run lasts 8τ.
set -euo pipefail

OUT="${1:-slowdown-out}"
WINDS="${WINDS:-0.9 1.1 1.3 1.5 1.6 1.7 1.9 2.2 2.6 3.0 4.0 6.0}"
VARIANTS="${VARIANTS:-rub side both}"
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
python3 - "$OUT" "$INERTIA_SCALE" "$VARIANTS" $WINDS <<'PY'
import math, re, sys
out, scale, variants, names = sys.argv[1], float(sys.argv[2]), sys.argv[3].split(), sys.argv[4:]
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
    side = 0.5 * cups * rho * area * cc * (v - omega0 * r) ** 2
    for variant in variants:
        body = text
        if variant in ("side", "both"):
            body = body.replace("relative_tolerance = 1.0e-7",
                                f"relative_tolerance = 1.0e-7\ngravity_x_m_per_s2 = {side / 0.1!r}")
        if variant == "side":
            body = body.replace('initial_state = "rolling"',
                                'initial_state = "rest"\ninitial_offset_fraction = 1.0')
        open(f"{out}/v{name}-{variant}.toml", "w").write(body)
PY

for v in $WINDS; do for k in $VARIANTS; do echo "v$v-$k"; done; done | xargs -P "$JOBS" -I{} sh -c \
    "'$RUBSIM' simulate '$OUT/{}.toml' -o '$OUT/{}.h5' --json --no-figure > '$OUT/{}.json' 2> '$OUT/{}.err' || echo '{} failed' >> '$OUT/failed.txt'"

python3 - "$OUT" "$VARIANTS" $WINDS <<'PY'
import json, math, sys
import h5py, numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
out, variants, names = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
cc, cv, r, area, rho, cups = 1.42, 0.38, 0.07, 2.0e-3, 1.225, 3
mu, shaft_radius = 0.2, 2.0e-3
K = 0.25 * cups * rho * area * r
LABEL = {"rub": "rub whirl, rolling start (no side load)", "side": "side load, start at rest pressed on the bushings",
         "both": "side load, rolling start"}
rows = []
for name in names:
    v = float(name)
    for variant in variants:
        stem = f"v{name}-{variant}"
        try:
            s = json.load(open(f"{out}/{stem}.json"))
        except Exception as e:
            rows.append(dict(v=v, variant=variant, failed=str(e)))
            continue
        fs = s["free_spin"]
        omega0 = fs["drive_equilibrium_rad_per_s"]
        with h5py.File(f"{out}/{stem}.h5") as f:
            t = f["/simulate/history/time"][:]
            spin = f["/simulate/history/spin"][:]
        window = t >= s["resolved"]["window_start"]
        mean = float(np.mean(spin[window]))
        drift = float(spin[window][-1] - spin[window][0])
        slope = 2 * K * r * (cc * abs(v - mean * r) + cv * (v + mean * r))
        side = 0.5 * cups * rho * area * cc * (v - omega0 * r) ** 2
        rows.append(dict(v=v, variant=variant, omega0=omega0, mean=mean,
                         loss=100 * (mean - omega0) / omega0, regime=s["regime"], drift=drift,
                         phase=s.get("phase_second_to_first_deg"),
                         torque=s["spin_torque_n_m"], estimate=100 * s["spin_torque_n_m"] / slope / omega0,
                         side=side, side_estimate=-100 * mu * shaft_radius * side / slope / omega0,
                         residual=fs["energy"]["relative_residual"], steps=s["steps"]))
with open(f"{out}/summary.md", "w") as md:
    md.write("| V (m/s) | run | Ω₀ (rad/s) | Ω (rad/s) | loss (%) | T/|∂T/∂Ω| (%) | side load F (N) | μRF/|∂T/∂Ω| (%) | regime | contact phase (°) | rub torque (N m) | drift over window (rad/s) | energy residual | steps |\n")
    md.write("|--:|:--|--:|--:|--:|--:|--:|--:|:--|--:|--:|--:|--:|--:|\n")
    for row in rows:
        if "failed" in row:
            md.write(f"| {row['v']:g} | {row['variant']} | failed: {row['failed']} |\n")
            continue
        has_side = row["variant"] != "rub"
        md.write(f"| {row['v']:g} | {row['variant']} | {row['omega0']:.4f} | {row['mean']:.4f} | {row['loss']:.2f} | "
                 f"{row['estimate']:.2f} | {row['side'] if has_side else 0:.3g} | "
                 f"{row['side_estimate'] if has_side else 0:.2f} | {row['regime']} | "
                 f"{'—' if row['phase'] is None else format(row['phase'], '.0f')} | {row['torque']:.3e} | "
                 f"{row['drift']:.1e} | {row['residual']:.1e} | {row['steps']} |\n")
good = [row for row in rows if "failed" not in row]
fig, ax = plt.subplots(figsize=(7, 4.5))
styles = {"rub": ("o-", "C0"), "side": ("s-", "C1"), "both": ("^-", "C2")}
for variant in variants:
    sel = [row for row in good if row["variant"] == variant]
    if sel:
        style, colour = styles.get(variant, ("*-", "C3"))
        ax.plot([row["v"] for row in sel], [row["loss"] for row in sel], style, color=colour,
                label=LABEL.get(variant, variant))
est = sorted({(row["v"], row["side_estimate"]) for row in good if row["variant"] == "side"})
if est:
    ax.plot([e[0] for e in est], [e[1] for e in est], "k:", label="side load alone, no whirl: μRF/|∂T/∂Ω|")
ax.axhspan(-3.0, -1.5, color="0.85", label="field reports −1.5 … −3 %")
ax.axhline(-6.5, color="0.5", ls="--", lw=0.8, label="field worst −6.5 %")
ax.axhline(0.0, color="k", lw=0.5)
ax.set_xlabel("wind speed V (m/s)")
ax.set_ylabel("steady speed change against Ω₀(V) (%)")
ax.set_title("Cup-anemometer slowdown, centred two-bushing rotor (μ = 0.2)")
ax.legend(fontsize=8)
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
