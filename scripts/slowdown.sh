#!/usr/bin/env bash
# The anemometer slowdown study of docs/study.md (physics.md §6), in the exact friction limit.
#
#   bash scripts/slowdown.sh slowdown-out          # results into slowdown-out/
#
# For each wind speed V: the centred two-bushing rotor of configs/study/tb-anemometer.toml
# with friction_law = "coulomb" (the exact limit; no v_eps) and a free spin driven by the
# cup-anemometer torque, started at the free-running speed Ω₀(V), run until the spin is
# steady; the steady speed (mean over the last window) against Ω₀(V) without rub, the loss in
# per cent, the regime, the contact phase, and the small-torque estimate ΔΩ ≈ T_rub/|∂T/∂Ω|.
# `rubsim branches` of the same model (prescribed spin, exact limit, 2–40 rad/s) says
# whether the orbit each run settles on is a stable steady branch at its settled speed
# (column "steady branch"). Writes slowdown-out/summary.md and slowdown-out/slowdown.png
# (copied to docs/figures/study/ unless COPY_FIGURES=0).
# SUMMARY_ONLY=1 rewrites summary.md and the figure from the outputs already in OUT.
# Environment: WINDS (m/s list), VARIANTS (default "rub conical side both", below),
# INERTIA_SCALE (default 0.1, see below), JOBS (default 2), CARGO_TARGET_DIR, RUBSIM (a
# built binary: skips the build).
#
# VARIANTS: "rub", the rotor started on the in-phase (cylindrical) rolling orbit with the
# default start imperfection ε = 1e-6 rad (physics.md §4.1), no side load; "conical", started
# on the out-of-phase (conical) rolling orbit, bushing 2 at phase π + ε
# (start_imperfection_rad = π + 1e-6), no side load; "side", the wind's side load: the
# cups' net drag F = (n/2)·ρ·A·C_c·(V − Ω₀r)² (∝ V², 0.087 N at 6 m/s), a constant lateral
# force along +x on the rotor, expressed with the gravity keys as g_x = F/m_rotor (it also
# acts on the housing mass, whose springs carry it: a static housing offset that does not
# load the contacts), the rotor started at rest touching both bushings on the +x side;
# "both", the side load with the cylindrical rolling start (the orbit the exact-limit
# branches call stable at these speeds, docs/study.md). The side load alone, without whirl
# (the loaded shaft sliding in the bushings, total normal force F), has the small-torque
# estimate μ·R·F/|∂T/∂Ω|; whether a run keeps that state or whirls is its printed regime.
#
# INERTIA_SCALE: the spin state's I_p is the model's 2e-4 kg m² times this factor (the
# gyroscopic matrix keeps the model's). The steady speed does not depend on I_p (at a steady
# state Ω̇ = 0); a smaller I_p only shortens the approach, τ = I_p/|∂T/∂Ω| (8.4 s at
# V = 0.9 m/s with the model's I_p). Each run lasts max(8τ, MIN_DURATION_S) (default 2 s:
# time for a departure from an unstable orbit to grow, see the "steady branch" column).
set -euo pipefail

OUT="${1:-slowdown-out}"
WINDS="${WINDS:-1.1 1.5 2.2 3.0 4.0 6.0 8.0}"
VARIANTS="${VARIANTS:-rub conical side both}"
MIN_DURATION_S="${MIN_DURATION_S:-2.0}"
INERTIA_SCALE="${INERTIA_SCALE:-0.1}"
JOBS="${JOBS:-2}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
cd "$ROOT"

if [ "${SUMMARY_ONLY:-0}" != 1 ] && [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
    echo "slowdown.sh: $OUT exists and is not empty; give a new folder" >&2
    exit 2
fi
mkdir -p "$OUT"
python3 -c 'import matplotlib, numpy' 2>/dev/null || {
    echo "slowdown.sh: needs python3 with numpy and matplotlib" >&2
    exit 2
}
start=$(date +%s)
if [ "${SUMMARY_ONLY:-0}" != 1 ]; then
if [ -z "${RUBSIM:-}" ]; then
    CARGO_TARGET_DIR="$TARGET" cargo build --release -p rubsim
    RUBSIM="$TARGET/release/rubsim"
fi

# The steady branches of the same model at a prescribed spin (exact limit), for the
# "steady branch" column.
sed -e 's/^friction_law = "tanh"$/friction_law = "coulomb"/' -e '/^slip_scale_m_per_s = /d' \
    -e '/^slip_scale_relative = /d' -e '/^\[spin\]$/,$d' configs/study/tb-anemometer.toml \
    > "$OUT/branches.toml"
timeout "${RUN_TIMEOUT:-900}" "$RUBSIM" branches "$OUT/branches.toml" --spin-min-rad-per-s 2 --spin-max-rad-per-s 40 --json \
    -o "$OUT/branches.h5" > "$OUT/branches.json" 2> "$OUT/branches.err" \
    || echo "branches failed" >> "$OUT/failed.txt"

# One config per wind speed and variant.
python3 - "$OUT" "$INERTIA_SCALE" "$MIN_DURATION_S" "$VARIANTS" $WINDS <<'PY'
import math, re, sys
out, scale, min_duration = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
variants, names = sys.argv[4].split(), sys.argv[5:]
base = open("configs/study/tb-anemometer.toml").read()
# The exact friction limit: set-valued Coulomb friction, no v_eps.
base = base.replace('friction_law = "tanh"', 'friction_law = "coulomb"')
base = re.sub(r"\nslip_scale_m_per_s = [0-9.e+-]+", "", base)
assert 'friction_law = "coulomb"' in base and "slip_scale" not in base.split("[contact_law]")[1].split("[")[0]
cc, cv, r, area, rho, cups = 1.42, 0.38, 0.07, 2.0e-3, 1.225, 3
k = math.sqrt(cv / cc)
inertia = 2.0e-4 * scale
for name in names:
    v = float(name)
    omega0 = v / r * (1 - k) / (1 + k)
    K = 0.25 * cups * rho * area * r
    slope = 2 * K * r * (cc * abs(v - omega0 * r) + cv * (v + omega0 * r))
    tau = inertia / slope
    duration = max(8 * tau, min_duration)
    text = re.sub(r'name = "[^"]*"', f'name = "slowdown-v{v:g}"', base, count=1)
    text = re.sub(r"spin_rad_per_s = [0-9.e+-]+", f"spin_rad_per_s = {omega0!r}", text)
    text = re.sub(r"duration_s = [0-9.e+-]+", f"duration_s = {duration!r}", text)
    text = re.sub(r"analysis_window_s = [0-9.e+-]+", f"analysis_window_s = {tau!r}", text)
    text = re.sub(r"wind_speed_m_per_s = [0-9.e+-]+", f"wind_speed_m_per_s = {v!r}", text)
    text = text.replace('drive = "anemometer"',
                        f'drive = "anemometer"\npolar_inertia_kg_m2 = {inertia!r}')
    side = 0.5 * cups * rho * area * cc * (v - omega0 * r) ** 2
    for variant in variants:
        body = text
        if variant in ("side", "both"):
            body = body.replace("relative_tolerance = 1.0e-7",
                                f"relative_tolerance = 1.0e-7\ngravity_x_m_per_s2 = {side / 0.1!r}")
        if variant == "side":
            body = body.replace('initial_state = "rolling"',
                                'initial_state = "rest"\ninitial_offset_fraction = 1.0')
        if variant == "conical":
            # Bushing 2 at phase π + ε: the out-of-phase rolling orbit with the default ε.
            body = body.replace("relative_tolerance = 1.0e-7",
                                f"relative_tolerance = 1.0e-7\nstart_imperfection_rad = {math.pi + 1e-6!r}")
        open(f"{out}/v{name}-{variant}.toml", "w").write(body)
PY

for v in $WINDS; do for k in $VARIANTS; do echo "v$v-$k"; done; done | xargs -P "$JOBS" -I{} sh -c \
    "'$RUBSIM' simulate '$OUT/{}.toml' -o '$OUT/{}.h5' --json --no-figure > '$OUT/{}.json' 2> '$OUT/{}.err' || echo '{} failed' >> '$OUT/failed.txt'"
fi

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
LABEL = {"rub": "rub, cylindrical rolling start", "conical": "rub, conical rolling start",
         "side": "side load, start at rest pressed on the bushings",
         "both": "side load and rub, cylindrical rolling start"}

try:
    branches = json.load(open(f"{out}/branches.json"))
except Exception:
    branches = None


def phase_class(deg):
    if deg is None or not math.isfinite(deg):
        return None
    d = abs((deg + 180.0) % 360.0 - 180.0)
    return "cyl" if d < 30 else ("con" if d > 150 else None)


def branch_class(b):
    """"cyl" or "con" from a branch's range of relative contact phase (degrees, (−180, 180]:
    a conical branch's range reaches ±180)."""
    ranges = b.get("phase_range_deg") or []
    if not ranges:
        return None
    reach = max(abs(ranges[0][0]), abs(ranges[0][1]))
    return "cyl" if reach < 30 else ("con" if reach > 150 else None)


def steady_branch(spin, phase):
    """Whether the run's settled speed lies on a stable steady whirl branch of its phase
    class (prescribed-spin branches of the same model in the exact limit): "stable",
    "unstable", or "not traced" when no branch of that class was traced at that speed."""
    if branches is None:
        return "not traced"
    want = phase_class(phase)
    if want is None:
        return "no circular branch"
    covering = {i for i, b in enumerate(branches["branches"])
                if branch_class(b) == want and b["spin_min_rad_per_s"] <= spin <= b["spin_max_rad_per_s"]}
    if not covering:
        return "not traced"
    for seg in branches["stable_segments"]:
        if seg["branch"] in covering and seg["spin_min_rad_per_s"] <= spin <= seg["spin_max_rad_per_s"] \
                and any("whirl" in x or "rolling" in x for x in seg["regimes"]):
            return "stable"
    return "unstable"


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
        window = t >= s["resolved"]["window_start_s"]
        mean = float(np.mean(spin[window]))
        drift = float(spin[window][-1] - spin[window][0])
        slope = 2 * K * r * (cc * abs(v - mean * r) + cv * (v + mean * r))
        side = 0.5 * cups * rho * area * cc * (v - omega0 * r) ** 2
        phase = s.get("phase_second_to_first_deg")
        rows.append(dict(v=v, variant=variant, omega0=omega0, mean=mean,
                         loss=100 * (mean - omega0) / omega0, regime=s["regime"], drift=drift,
                         phase=phase, branch=steady_branch(mean, phase) if s["regime"] == "whirl"
                         else "—",
                         torque=s["spin_torque_n_m"], estimate=100 * s["spin_torque_n_m"] / slope / omega0,
                         side=side, side_estimate=-100 * mu * shaft_radius * side / slope / omega0,
                         residual=fs["energy"]["relative_residual"], steps=s["steps"]))
with open(f"{out}/summary.md", "w") as md:
    md.write("| V (m/s) | run | Ω₀ (rad/s) | Ω (rad/s) | loss (%) | T/\\|∂T/∂Ω\\| (%) | side load F (N) | μRF/\\|∂T/∂Ω\\| (%) | regime | contact phase (°) | steady branch | rub torque (N m) | drift over window (rad/s) | energy residual | steps |\n")
    md.write("|--:|:--|--:|--:|--:|--:|--:|--:|:--|--:|:--|--:|--:|--:|--:|\n")
    for row in rows:
        if "failed" in row:
            md.write(f"| {row['v']:g} | {row['variant']} | failed: {row['failed']} |\n")
            continue
        has_side = row["variant"] in ("side", "both")
        md.write(f"| {row['v']:g} | {row['variant']} | {row['omega0']:.4f} | {row['mean']:.4f} | {row['loss']:.2f} | "
                 f"{row['estimate']:.2f} | {row['side'] if has_side else 0:.3g} | "
                 f"{row['side_estimate'] if has_side else 0:.2f} | {row['regime']} | "
                 f"{'—' if row['phase'] is None else format(row['phase'], '.0f')} | {row['branch']} | {row['torque']:.3e} | "
                 f"{row['drift']:.1e} | {row['residual']:.1e} | {row['steps']} |\n")
json.dump(rows, open(f"{out}/rows.json", "w"), indent=1)
good = [row for row in rows if "failed" not in row]
fig, ax = plt.subplots(figsize=(7.5, 4.8))
styles = {"rub": ("o-", "C0"), "conical": ("D-", "C3"), "side": ("s-", "C1"), "both": ("^-", "C2")}
for variant in variants:
    sel = [row for row in good if row["variant"] == variant]
    if sel:
        style, colour = styles.get(variant, ("*-", "C4"))
        ax.plot([row["v"] for row in sel], [row["loss"] for row in sel], style, color=colour,
                label=LABEL.get(variant, variant), alpha=0.85)
        # Rows settled on an orbit the steady branches call unstable: open markers.
        bad = [row for row in sel if row["branch"] == "unstable"]
        if bad:
            ax.plot([row["v"] for row in bad], [row["loss"] for row in bad], "o", ms=11,
                    mfc="none", mec="k")
        untraced = [row for row in sel if row["branch"] == "not traced"]
        if untraced:
            ax.plot([row["v"] for row in untraced], [row["loss"] for row in untraced], "x",
                    ms=9, color="k")
est = sorted({(row["v"], row["side_estimate"]) for row in good if row["variant"] == "side"})
if est:
    ax.plot([e[0] for e in est], [e[1] for e in est], "k:", label="side load alone, sliding, no whirl: μRF/|∂T/∂Ω|")
ax.plot([], [], "o", ms=11, mfc="none", mec="k", label="settled on a branch the linearisation calls unstable")
ax.plot([], [], "x", ms=9, color="k", label="no steady branch of its phase traced there")
ax.axhspan(-3.0, -1.5, color="0.85", label="field reports −1.5 … −3 %")
ax.axhline(-6.5, color="0.5", ls="--", lw=0.8, label="field worst −6.5 %")
ax.axhline(0.0, color="k", lw=0.5)
ax.set_xlabel("wind speed V (m/s)")
ax.set_ylabel("steady speed change against Ω₀(V) (%)")
ax.set_title("Cup-anemometer slowdown, centred two-bushing rotor, exact friction limit (μ = 0.2)", fontsize=9)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{out}/slowdown.png", dpi=110)
PY
end=$(date +%s)
if [ "${SUMMARY_ONLY:-0}" != 1 ]; then
    echo "slowdown.sh: $((end - start)) s wall" | tee "$OUT/timing.txt"
fi
cat "$OUT/summary.md"
if [ "${COPY_FIGURES:-1}" != 0 ]; then
    mkdir -p docs/figures/study
    cp "$OUT/slowdown.png" docs/figures/study/slowdown.png
fi
