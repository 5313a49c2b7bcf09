"""The tables of docs/study.md from the outputs of one `bash scripts/study.sh OUT` run.

    python3 scripts/study_doc.py OUT [--update-doc 1]

Writes every table the page shows into OUT/doc/<name>.md. With --update-doc 1 (what
scripts/study.sh passes unless UPDATE_DOC=0) it also writes each block into docs/study.md
between its markers

    <!-- study.sh: NAME -->
    ...
    <!-- end study.sh: NAME -->

and into docs/figures/study/tables/<name>.md, which tests/tests/rubsim_tests/study_page.rs compares with
the page, and copies the figures the page shows into docs/figures/study/. Every block
starts with the same run line (commit and start time of the run), so a page whose blocks
come from two runs is visible. Reads only files in OUT; needs h5py and numpy.
"""
import glob
import json
import math
import os
import re
import shutil
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JUMP_CASES = ["tb-centred", "tb-three-quarter", "tb-overhung"]
SWEEP_CASES = ["tb-centred-unequal", "tb-three-quarter-unequal", "tb-overhung-unequal",
               "tb-centred-pitch-above-bounce", "tb-centred-mu-map", "flex"]
CASE_TEXT = {
    "tb-centred": "rigid rotor, CG centred (0.02 m), R/C 80 / 80",
    "tb-three-quarter": "rigid rotor, CG at 3/4 span (0.03 m), R/C 80 / 80",
    "tb-overhung": "rigid rotor, CG overhung (0.06 m), R/C 80 / 80",
    "tb-centred-unequal": "centred, bushing-2 C = 30 µm (R/C 80 / 66.7)",
    "tb-three-quarter-unequal": "3/4 span, bushing-2 C = 20 µm (R/C 80 / 100)",
    "tb-overhung-unequal": "overhung, bushing-2 C = 30 µm (R/C 80 / 66.7)",
    "tb-centred-pitch-above-bounce": "centred, rotor I_t 2.5e-5 kg m² (pitch above bounce)",
    "tb-centred-mu-map": "centred, μ = 0.05 … 0.5",
    "flex": "flexible rotor in a flexible casing, R/C 100 / 100",
}


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def sweep_paths(out, case):
    """(json, h5) of the exact-limit stepped sweep of `case`."""
    if case in JUMP_CASES:
        return f"{out}/jumps/{case}-coulomb.json", f"{out}/jumps/{case}-coulomb.h5"
    return f"{out}/{case}-sweep.json", f"{out}/{case}-sweep.h5"


def g(x, digits=4):
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}g}"


def phase_class(deg):
    if deg is None or not np.isfinite(deg):
        return ""
    d = abs((deg + 180.0) % 360.0 - 180.0)
    return "0°" if d < 30 else ("180°" if d > 150 else f"{d:.0f}°")


def phases(h5path):
    """Per job (grid_idx, direction) the contact phase of each speed (degrees), from HDF5."""
    out = {}
    try:
        with h5py.File(h5path) as f:
            jobs = f["sweep/jobs"]
            for k in jobs:
                job = jobs[k]
                d = job.attrs["direction"]
                d = d.decode() if isinstance(d, bytes) else str(d)
                grid = int(job["grid_idx"][0])
                ph = np.degrees(job["phase_second_to_first"][:]) \
                    if "phase_second_to_first" in job else None
                out[(grid, d)] = (job["spin"][:], ph)
    except OSError:
        pass
    return out


def aligned(ph, grid, direction, speeds):
    """The HDF5 phases of one job in the order of the JSON `speeds` (matched by spin)."""
    spins, p = ph.get((grid, direction), (None, None))
    if p is None:
        return None
    out = []
    for sp in speeds:
        k = np.flatnonzero(np.isclose(spins, sp["spin_rad_per_s"], rtol=1e-9, atol=1e-12))
        out.append(p[k[0]] if len(k) else np.nan)
    return out


# A speed whose every contact rolls in at least this share of its in-contact samples is
# rolling whirl (the rule of scripts/jumps_table.py): the stick-slip integrator's records
# carry a few non-rolling samples at its switching events, which the sweep's own labels
# (contact fraction < 0.999 of physics.md §4) name slipping or modulated whip.
ROLLING_SHARE = 0.99


def contact_rolls(sp, c):
    """Contact c rolls: labelled rolling, or slipping with a rolling share of at least
    ROLLING_SHARE (the stick-slip records' switching samples)."""
    st = sp["contact_states"][c]
    rf = (sp.get("rolling_fraction") or [0.0] * (c + 1))[c]
    return st == "rolling" or (st.startswith("slipping") and rf is not None and rf >= ROLLING_SHARE)


def rolls(sp):
    return all(contact_rolls(sp, c) for c in range(len(sp["contact_states"])))


def states(sp):
    return ["rolling" if contact_rolls(sp, c) else st for c, st in enumerate(sp["contact_states"])]


def regime(sp):
    """The sweep's regime with the contacts read by the rolling share (physics.md §4 names)."""
    st = states(sp)
    if all(x == "rolling" for x in st):
        return "whirl"
    if any(x == "rolling" for x in st) and sp["regime"] in ("whip", "modulated whip", "mixed",
                                                          "single-contact whirl"):
        return "single-contact whirl" if all(x in ("rolling", "open") for x in st) else "mixed"
    return sp["regime"]


def share_jumps(speeds):
    """(jump-up, jump-down, hysteresis) by the rolling share: the midpoint of the last rolling
    and the first non-rolling speed going up, of the last non-rolling and the first rolling
    speed going down."""
    out = {}
    for d, enter in (("up", False), ("down", True)):
        sel = [sp for sp in speeds if sp["direction"] == d]
        out[d] = None
        for a, b in zip(sel, sel[1:]):
            if rolls(a) != enter and rolls(b) == enter and (d == "down" or rolls(a)):
                out[d] = 0.5 * (a["spin_rad_per_s"] + b["spin_rad_per_s"])
                break
    hyst = None if out["up"] is None or out["down"] is None else out["up"] - out["down"]
    return out["up"], out["down"], hyst


STATE_SHORT = {"rolling": "roll", "slipping forward": "slip+", "slipping backward": "slip−",
               "open": "open", "intermittent": "int"}


def runs(speeds, ph):
    """Runs of speeds with one regime, contact states and phase class, as text."""
    rows = []
    i = 0
    while i < len(speeds):
        def key(m):
            sp = speeds[m]
            p = phase_class(ph[m]) if ph is not None and m < len(ph) else ""
            if regime(sp) not in ("whirl", "whip", "mixed", "modulated whip"):
                p = ""
            st = "/".join(STATE_SHORT.get(x, x) for x in states(sp))
            return (regime(sp), st, p, sp.get("precession_locked") is False and not rolls(sp),
                    bool(sp.get("on_unstable_branch")))
        k0 = key(i)
        k = i
        while k + 1 < len(speeds) and key(k + 1) == k0:
            k += 1
        a, b = speeds[i]["spin_rad_per_s"], speeds[k]["spin_rad_per_s"]
        w = [np.mean([abs(speeds[m]["precession_rad_per_s"][c]) for m in range(i, k + 1)])
             for c in range(len(speeds[i]["precession_rad_per_s"]))]
        text = f"{a:g}–{b:g} {k0[0]} [{k0[1]}]" if a != b else f"{a:g} {k0[0]} [{k0[1]}]"
        if k0[2]:
            text += f" {k0[2]}"
        if k0[0] in ("whip", "mixed", "modulated whip") and w:
            text += " \\|ω\\| " + "/".join(f"{x:.0f}" for x in w)
        if k0[3]:
            text += " **two precessions**"
        if k0[4]:
            text += " *unstable branch*"
        rows.append(text)
        i = k + 1
    return "; ".join(rows)


def stable_segments(grid):
    """The steady prediction's stable branches (exact limit) of one sweep grid point."""
    conv = grid.get("predicted_convergence") or {}
    if conv.get("message"):
        return conv["message"]
    out = []
    for level in conv.get("levels", []):
        if level["level"] != "exact":
            continue
        for v in level["verdicts"]:
            if v["what"] == "stable":
                out.append(v["text"])
    return "<br>".join(out) or "none"


def predicted(grid, key):
    rows = [f"{j['spin_rad_per_s']:.4g} ({j['kind']})" for j in grid.get(key, [])]
    return "<br>".join(rows) or "none"


def analytic(out, case):
    """Rigid-contact whirl windows and whip roots of `rubsim regions` (HDF5)."""
    try:
        f = h5py.File(f"{out}/{case}-regions.h5")
    except OSError:
        return "—", "—"
    r = f["regions"]
    bands = []
    for name, label in (("in_phase", "0°"), ("out_of_phase", "180°")):
        grp = r.get(f"whirl/{name}")
        if grp is None or "bands" not in grp:
            continue
        b = grp["bands"][:]
        if len(b):
            bands.append(f"{label}: " + ", ".join(f"{x[2]:.4g}–{x[3]:.4g}" for x in b))
    for j in range(4):
        grp = r.get(f"mixed/rolling_{j}/bands")
        if grp is not None and grp.shape[0] > 0:
            bands.append(f"mixed, contact {j + 1} rolling: "
                         + ", ".join(f"{x[2]:.4g}–{x[3]:.4g}" for x in grp[:]))
    roots = []
    wp = r["whip/backward_precession"][:]
    ms = r["whip/minimum_spin"][:]
    phs = np.degrees(r["whip/phases"][:])
    for k in range(len(wp)):
        if wp[k] < 2000:
            wrapped = abs((phs[k, -1] + 180.0) % 360.0 - 180.0)
            roots.append(f"{wp[k]:.1f} ({wrapped:.0f}°, from {ms[k]:.4g})")
    return "<br>".join(bands) or "none", "<br>".join(roots) or "none"


def flagged(speeds):
    fl = [sp for sp in speeds if sp.get("on_unstable_branch")]
    if not fl:
        return "none"
    grow = [sp["growth_rate_per_s"] for sp in fl if sp.get("growth_rate_per_s") is not None]
    where = []
    for d in ("up", "down"):
        sp_d = [sp["spin_rad_per_s"] for sp in fl if sp["direction"] == d]
        if sp_d:
            where.append(f"{d} {min(sp_d):g}" + (f"–{max(sp_d):g}" if max(sp_d) > min(sp_d) else ""))
    txt = f"{len(fl)} ({', '.join(where)}"
    if not grow:
        return txt + ")"
    span = f"{min(grow):.2g}" + (f"–{max(grow):.2g}" if max(grow) > min(grow) else "")
    return txt + f"; growth {span} 1/s)"


def at_v_eps(out, case):
    """Unstable-branch flags of the stepped sweep at the configured v_eps (jumps table)."""
    if case not in JUMP_CASES:
        return "—"
    s = load(f"{out}/jumps/{case}-stepped.json")
    if s is None:
        return "sweep failed"
    return flagged(s["grid"][0]["speeds"])


def case_table(out):
    lines = ["| case | theory, rigid contact: whirl bands (spin, rad/s) | theory: whip roots W (phase, onset) "
             "| stable steady branches, exact limit (spin; ends) | predicted jump-up / jump-down, exact limit "
             "| stepped sweep, exact limit: jump-up / jump-down / hysteresis (rolling share) | speeds on an unstable branch, exact limit | the same at the configured v_ε (docs/jumps.md's stepped sweep) |",
             "|---|---|---|---|---|---|---|---|"]
    detail = []
    for case in JUMP_CASES + SWEEP_CASES:
        js, h5 = sweep_paths(out, case)
        sweep = load(js)
        bands, roots = analytic(out, case)
        if sweep is None:
            lines.append(f"| {case} | {bands} | {roots} | — | — | sweep failed or timed out | — | — |")
            continue
        ph = phases(h5)
        axes = sweep.get("axes", [])
        for grid in sweep["grid"]:
            label = case
            if axes:
                label += " (" + ", ".join(f"{a.split('.')[-1]} = {v:g}"
                                          for a, v in zip(axes, grid["axis_values"])) + ")"
            speeds = grid["speeds"]
            ju, jd, hy = share_jumps(speeds)
            jumps = (f"{g(ju)} / {g(jd)} / {g(hy, 3)} (its labels: "
                     f"{g(grid.get('jump_up_rad_per_s'))} / {g(grid.get('jump_down_rad_per_s'))})")
            first = not axes or grid["grid_idx"] == 0
            lines.append(f"| {label} | {bands if first else '〃'} | {roots if first else '〃'} | "
                         f"{stable_segments(grid)} | "
                         f"{predicted(grid, 'predicted_jump_up')} / {predicted(grid, 'predicted_jump_down')} | "
                         f"{jumps} | {flagged(speeds)} | {at_v_eps(out, case)} |")
            for d in ("up", "down"):
                sel = [sp for sp in speeds if sp["direction"] == d]
                detail.append(f"| {label} | {d} | {runs(sel, aligned(ph, grid['grid_idx'], d, sel))} |")
    states = ["| case | direction | states by speed (rad/s): regime [per contact], contact phase, "
              "mean \\|ω\\| per contact (rad/s) |", "|---|---|---|"] + detail
    return "\n".join(lines) + "\n", "\n".join(states) + "\n"


def modes_pinned(out, case):
    m = load(f"{out}/{case}-modes.json")
    if m is None:
        return None
    for model in m["models"]:
        if "pinned" in model["model"]:
            return sorted({round(x["frequency_rad_per_s"], 1) for x in model["modes"]
                           if x["frequency_rad_per_s"] > 1.0})[:2]
    return None


def grid0(out, case):
    s = load(sweep_paths(out, case)[0])
    return None if s is None else s["grid"][0]


def after_jump_whip(grid):
    """Mean |ω| at contact 1 over the whip speeds of the up sweep after its jump-up."""
    if grid is None:
        return None
    ju = share_jumps(grid["speeds"])[0]
    if ju is None:
        return None
    w = [abs(sp["precession_rad_per_s"][0]) for sp in grid["speeds"]
         if sp["direction"] == "up" and sp["spin_rad_per_s"] > ju and regime(sp) in ("whip", "modulated whip")]
    return (min(w), max(w)) if w else None


def ck_table(out):
    rows = ["| finding (Childs & Kumar) | what the runs show (exact friction limit) | runs |", "|---|---|---|"]
    # 180° solutions.
    cells = []
    for case in JUMP_CASES:
        grid = grid0(out, case)
        if grid is None:
            continue
        ph = phases(sweep_paths(out, case)[1])
        for d in ("up", "down"):
            sel = [sp for sp in grid["speeds"] if sp["direction"] == d]
            p = aligned(ph, 0, d, sel)
            if p is None:
                continue
            con = [sp["spin_rad_per_s"] for sp, x in zip(sel, p)
                   if regime(sp) == "whirl" and phase_class(x) == "180°"]
            cells.append(f"{case} {d}: {len(con)} of {len(sel)} speeds in 180° whirl"
                         + (f" ({min(con):g}–{max(con):g})" if con else ""))
    rows.append("| 180° (conical) solutions | " + "<br>".join(cells) + " | stepped sweeps and branches of tb-centred, tb-three-quarter, tb-overhung |")
    # Whip at two frequencies, overhung.
    grid = grid0(out, "tb-overhung")
    if grid is not None:
        whip = [sp for sp in grid["speeds"] if regime(sp) in ("whip", "modulated whip", "mixed")]
        two = [sp for sp in whip if sp.get("precession_locked") is False]
        txt = f"{len(two)} of {len(whip)} whip or mixed speeds with the two bushings at different precessions"
        if two:
            gaps = [abs(abs(sp["precession_rad_per_s"][0]) - abs(sp["precession_rad_per_s"][1]))
                    / max(abs(sp["precession_rad_per_s"][0]), 1e-30) for sp in two]
            txt += (f" (" + ", ".join(f"{sp['direction']} {sp['spin_rad_per_s']:g}: "
                                      f"{abs(sp['precession_rad_per_s'][0]):.0f}/{abs(sp['precession_rad_per_s'][1]):.0f}"
                                      for sp in two[:6]) + f"; at most {100 * max(gaps):.1f} % apart)")
        rows.append(f"| whip at two frequencies, overhung rotor | {txt} | stepped sweep of tb-overhung |")
    # Overhung unequal R/C.
    grid = grid0(out, "tb-overhung-unequal")
    if grid is not None:
        rc = [80.0, 2.0e-3 / 30e-6]
        cells = []
        both = 0
        for c in (0, 1):
            sel = [sp for sp in grid["speeds"] if contact_rolls(sp, c)]
            if sel:
                ratio = [abs(sp["precession_rad_per_s"][c]) / (sp["spin_rad_per_s"] * rc[c]) for sp in sel]
                where = []
                for d in ("up", "down"):
                    sd = [sp["spin_rad_per_s"] for sp in sel if sp["direction"] == d]
                    if sd:
                        where.append(f"{d} {min(sd):g}–{max(sd):g}")
                cells.append(f"bushing {c + 1} rolls at {len(sel)} speeds "
                             f"({', '.join(where)}), "
                             f"\\|ω\\|/(ΩR/C{c + 1}) = {min(ratio):.4f}–{max(ratio):.4f}")
            else:
                cells.append(f"bushing {c + 1} rolls at no speed")
        both = sum(1 for sp in grid["speeds"] if rolls(sp))
        cells.append(f"both roll at {both} speeds")
        rows.append("| overhung, unequal R/C: each contact whirls at its own R/C | " + "; ".join(cells)
                    + " | stepped sweep of tb-overhung-unequal |")
    # Whirl to whip near bounce.
    cells = []
    for case in ("tb-centred", "tb-centred-pitch-above-bounce"):
        pins = modes_pinned(out, case)
        grid = grid0(out, case)
        if grid is None or pins is None:
            continue
        ju = share_jumps(grid["speeds"])[0]
        w = after_jump_whip(grid)
        cells.append(f"{case}: pinned {pins[0]:.0f}, {pins[1]:.0f} rad/s; jump-up {g(ju)} "
                     f"(ΩR/C = {g(None if ju is None else 80 * ju, 4)} rad/s); whip after it "
                     + (f"\\|ω\\| {w[0]:.0f}–{w[1]:.0f}" if w else "none"))
    rows.append("| whirl to whip near the pinned bounce frequency | " + "<br>".join(cells)
                + " | `rubsim modes` and stepped sweeps of tb-centred, tb-centred-pitch-above-bounce |")
    # Jump-up against jump-down.
    cells = []
    for case in JUMP_CASES + ["tb-centred-pitch-above-bounce"]:
        grid = grid0(out, case)
        if grid is None:
            continue
        ju, jd, hy = share_jumps(grid["speeds"])
        cells.append(f"{case}: jump-up {g(ju)}, jump-down {g(jd)}, hysteresis {g(hy, 3)}")
    rows.append("| jump-up ≠ jump-down | " + "<br>".join(cells) + " | stepped sweeps, exact limit |")
    return "\n".join(rows) + "\n"


def mu_table(out):
    s = load(sweep_paths(out, "tb-centred-mu-map")[0])
    if s is None:
        return "μ map sweep failed.\n"
    lines = ["| μ | theory in-phase / out-of-phase edge, compliant (rad/s) | jump-up | jump-down | hysteresis | whip \\|ω\\| after the jump-up | speeds on an unstable branch |",
             "|---|---|---|---|---|---|---|"]
    for grid in s["grid"]:
        # The upper edge of each case's lowest window (the window the sweep starts in).
        win = {}
        for k, v in grid.get("analytic_compliant_whirl_windows_rad_per_s", []):
            if k not in win or v[0] < win[k][0]:
                win[k] = v
        edges = " / ".join(f"{win[k][1]:.4g}" for k in ("in phase", "out of phase") if k in win) or "—"
        w = after_jump_whip(grid)
        ju, jd, hy = share_jumps(grid["speeds"])
        lines.append(f"| {grid['axis_values'][0]:g} | {edges} | {g(ju)} | "
                     f"{g(jd)} | {g(hy, 3)} | "
                     f"{(f'{w[0]:.0f}–{w[1]:.0f}') if w else '—'} | {flagged(grid['speeds'])} |")
    return "\n".join(lines) + "\n"


def timings(out):
    rows = {}
    try:
        for line in open(f"{out}/timings.txt"):
            p = line.split()
            if len(p) == 3:
                rows[p[0]] = (float(p[1]), float(p[2]))
    except OSError:
        pass
    total = rows.pop("total", None)
    lines = ["| step | wall (s) | CPU (s) |", "|---|--:|--:|"]
    for k, (w, c) in rows.items():
        lines.append(f"| {k} | {w:.0f} | {c:.0f} |")
    if total:
        lines.append(f"| **whole run** | **{total[0]:.0f}** | **{total[1]:.0f}** |")
    return "\n".join(lines) + "\n", total


def figure_list(out):
    """{source in OUT: name in docs/figures/study/} of every figure the page shows."""
    figures = {f"{out}/slowdown/slowdown.png": "slowdown.png",
               f"{out}/slowdown/slowdown-field.png": "slowdown-field.png"}
    for case in JUMP_CASES + SWEEP_CASES:
        stem = sweep_paths(out, case)[1][:-3]
        for kind, src in (("precession", f"{stem}-precession-g0.png"), ("regimes", f"{stem}-regimes.png")):
            if os.path.exists(src) and (kind == "precession" or case == "tb-centred-mu-map"):
                figures[src] = f"{case}-{kind}.png"
    for case in JUMP_CASES:
        for kind in ("runup", "coastdown"):
            found = sorted(glob.glob(f"{out}/jumps/{case}-{kind}-precession*.png"))
            if found:
                figures[found[0]] = f"{case}-{kind}-precession.png"
    return {src: dst for src, dst in figures.items() if os.path.exists(src)}


def slowdown_field_figure(out):
    """OUT/slowdown/slowdown-field.png: the losses on the field reports' scale, from the
    slowdown's rows: rub on the stable orbit, side load alone (the sliding estimate, since no
    run keeps the sliding state), both; the field range shaded."""
    rows = load(f"{out}/slowdown/rows.json")
    if not rows:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    good = [r for r in rows if "failed" not in r]
    fig, ax = plt.subplots(figsize=(7.5, 5.6))
    for variant, style, colour, label in (
            ("rub", "o-", "C0", "rub whirl, cylindrical start"),
            ("both", "^--", "C2", "rub whirl and side load, cylindrical start")):
        sel = [r for r in good if r["variant"] == variant]
        ax.plot([r["v"] for r in sel], [r["loss"] for r in sel], style, color=colour, label=label)
        bad = [r for r in sel if r["branch"] == "unstable"]
        if bad:
            ax.plot([r["v"] for r in bad], [r["loss"] for r in bad], "o", ms=12, mfc="none",
                    mec="k")
        untraced = [r for r in sel if r["branch"] == "not traced"]
        if untraced:
            ax.plot([r["v"] for r in untraced], [r["loss"] for r in untraced], "x", ms=10,
                    color="k")
    est = sorted({(r["v"], r["side_estimate"]) for r in good if r["variant"] == "side"})
    ax.plot([e[0] for e in est], [e[1] for e in est], "s:", color="C1",
            label="side load alone, shaft sliding: μRF/|∂T/∂Ω|")
    ax.plot([], [], "o", ms=12, mfc="none", mec="k",
            label="settled on a branch the linearisation calls unstable")
    ax.plot([], [], "x", ms=10, color="k", label="no steady branch of its phase traced there")
    ax.axhspan(-3.0, -1.5, color="0.85", label="field reports −1.5 … −3 %")
    ax.axhline(-6.5, color="0.5", ls="--", lw=0.8, label="field worst −6.5 %")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_ylim(-10, 0.5)
    ax.set_xlabel("wind speed V (m/s)")
    ax.set_ylabel("steady speed change against Ω₀(V) (%)")
    ax.set_title("Anemometer slowdown on the stable orbit against the field reports "
                 "(exact friction limit, μ = 0.2; below −10 % clipped)", fontsize=8)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    fig.tight_layout()
    fig.savefig(f"{out}/slowdown/slowdown-field.png", dpi=110)
    plt.close(fig)


def figures_block(out):
    lines = []
    for src, dst in figure_list(out).items():
        if dst.startswith("slowdown"):
            continue
        case, kind = dst[:-4].rsplit("-", 1) if not dst.endswith("-precession.png") else (dst[:-len("-precession.png")], "precession")
        if case.endswith("-runup") or case.endswith("-coastdown"):
            base, what = case.rsplit("-", 1)
            title = f"{base}: {'run-up' if what == 'runup' else 'coast-down'} at the configured v_ε, precession against Ω(t)"
        elif kind == "regimes":
            title = f"{case}: regime over μ and speed, exact limit"
        else:
            title = f"{case}: precession against speed, stepped sweep in the exact limit"
        lines.append(f"![{title}](figures/study/{dst})\n")
    return "\n".join(lines) or "no figures\n"


def splice(doc, name, body):
    begin, end = f"<!-- study.sh: {name} -->", f"<!-- end study.sh: {name} -->"
    pattern = re.compile(re.escape(begin) + r"\n.*?" + re.escape(end), re.S)
    if not pattern.search(doc):
        raise SystemExit(f"study_doc.py: docs/study.md has no block {name!r}")
    return pattern.sub(lambda _: f"{begin}\n{body}{end}", doc)


def main():
    out = sys.argv[1]
    update = len(sys.argv) > 3 and sys.argv[2] == "--update-doc" and sys.argv[3] == "1"
    commit = open(f"{out}/commit.txt").read().split()
    started = open(f"{out}/started.txt").read().strip()
    changed = [c for c in commit[1:] if c != "modified"]
    local = (f" with local changes to {', '.join(changed)}" if changed
             else " with local changes" if len(commit) > 1 else "")
    stamp = (f"*Written by `scripts/study.sh` (run started {started}, code at commit "
             f"{commit[0][:12]}{local}).*\n\n")
    slowdown_field_figure(out)
    cases, states = case_table(out)
    timing, total = timings(out)
    blocks = {
        "run": timing,
        "cases": cases,
        "states": states,
        "jumps": open(f"{out}/jumps/jumps.md").read() if os.path.exists(f"{out}/jumps/jumps.md")
        else "jumps table failed\n",
        "childs-kumar": ck_table(out),
        "mu-map": mu_table(out),
        "figures": figures_block(out),
        "slowdown": open(f"{out}/slowdown/summary.md").read()
        if os.path.exists(f"{out}/slowdown/summary.md") else "slowdown failed\n",
    }
    os.makedirs(f"{out}/doc", exist_ok=True)
    for name, body in blocks.items():
        blocks[name] = stamp + body
        open(f"{out}/doc/{name}.md", "w").write(blocks[name])
    if total:
        print(f"study_doc.py: whole run {total[0]:.0f} s wall, {total[1]:.0f} s CPU")
    if not update:
        return
    fig = f"{ROOT}/docs/figures/study"
    os.makedirs(f"{fig}/tables", exist_ok=True)
    doc = open(f"{ROOT}/docs/study.md").read()
    for name, body in blocks.items():
        doc = splice(doc, name, body)
        open(f"{fig}/tables/{name}.md", "w").write(body)
    open(f"{ROOT}/docs/study.md", "w").write(doc)
    figures = figure_list(out)
    # The folder holds this run's figures only.
    keep = {dst for src, dst in figures.items() if os.path.exists(src)}
    for old in glob.glob(f"{fig}/*.png"):
        if os.path.basename(old) not in keep:
            os.remove(old)
    for src, dst in figures.items():
        if os.path.exists(src):
            shutil.copyfile(src, f"{fig}/{dst}")
    print(f"study_doc.py: docs/study.md blocks {', '.join(blocks)}; figures into {fig}")


if __name__ == "__main__":
    main()
