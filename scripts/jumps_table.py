"""Predicted against simulated jumps, per case, as the markdown table of docs/jumps.md
(stdlib only). Reads the `--json` outputs scripts/jumps_table.sh wrote into OUT:

* `<case>-stepped.json`: `rubsim sweep` (stepped) of the case; its simulated jump-up and
  jump-down, and `predicted_convergence` (the steady branches' verdicts at the configured
  `v_eps`, at `v_eps/10` and in the exact friction limit);
* `<case>-runup.json`, `<case>-coastdown.json`: `rubsim sweep` transients (run-up,
  coast-down) of the same model, with their jump and its uncertainty (window x |dOmega/dt|).

A simulated jump agrees with a prediction when it lies within one stepped-sweep speed step
of it (stepped sweep) or within the transient's stated uncertainty plus that step (the
prediction itself is located to one step by the convergence matching). Predictions of kind
"branch-end" (a range or branch end, not a physical jump) are never matched.

Per-speed unstable-branch flags and departure-based transient jumps are read when the sweep
outputs carry them (any per-speed key whose name starts with "unstable", any transient key
whose name starts with "departure"); without them those columns say "not reported".

Usage: python3 scripts/jumps_table.py OUT case [case ...]
"""
import json
import sys

NOT_A_JUMP = ("branch-end", "none")


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError:
        return None


def level_jumps(grid, level_name):
    """(what, spin, kind) of the jump verdicts of one convergence level."""
    out = []
    for level in grid["predicted_convergence"]["levels"]:
        if level["level"] != level_name:
            continue
        for v in level["verdicts"]:
            if v["what"] not in ("jump-up", "jump-down"):
                continue
            text = v["text"]
            # "<spin> rad/s (<kind>)", the kind possibly with its own parenthesis.
            kind = text[text.index("rad/s (") + len("rad/s ("):-1] if "rad/s (" in text else "?"
            out.append((v["what"], v["spin_min_rad_per_s"], kind))
    return out


def fmt(x, digits=5):
    return "—" if x is None else f"{x:.{digits}g}"


def predicted_cell(jumps, what):
    rows = [f"{s:.5g} ({k})" for w, s, k in jumps if w == what]
    return "<br>".join(rows) or "none"


def nearest(jumps, what, spin):
    cands = [(abs(s - spin), s, k) for w, s, k in jumps if w == what and k not in NOT_A_JUMP]
    return min(cands) if cands else None


def verdict(jumps, what, spin, allowed):
    """Agreement of one simulated jump with the predictions of one level."""
    if spin is None:
        real = [s for w, s, k in jumps if w == what and k not in NOT_A_JUMP]
        return "none simulated, none predicted" if not real else "none simulated; predicted " + \
            ", ".join(f"{s:.5g}" for s in real)
    best = nearest(jumps, what, spin)
    if best is None:
        return f"no {what} predicted"
    d, s, k = best
    word = "agrees" if d <= allowed else "differs"
    return f"{word}: Δ = {spin - s:+.3g} vs {k} {s:.5g} (allowed {allowed:.2g})"


# A speed whose every contact rolls in at least this share of its in-contact samples is read
# as rolling whirl by this page (the stick-slip integrator's records carry a few non-rolling
# samples at its switching events; see docs/jumps.md).
ROLLING_SHARE = 0.99


def rolling_jumps(grid):
    """(jump-up, jump-down) of a stepped sweep read from the rolling share: jump-up is the
    midpoint of the last rolling and the first non-rolling speed going up, jump-down the
    midpoint of the last non-rolling and the first rolling speed going down."""
    def rolls(sp):
        return min(sp["rolling_fraction"]) >= ROLLING_SHARE

    out = {}
    for direction, key, enter in (("up", "up", False), ("down", "down", True)):
        speeds = [sp for sp in grid["speeds"] if sp["direction"] == direction]
        out[key] = None
        for a, b in zip(speeds, speeds[1:]):
            if rolls(a) != enter and rolls(b) == enter and (direction == "down" or rolls(a)):
                out[key] = 0.5 * (a["spin_rad_per_s"] + b["spin_rad_per_s"])
                break
    return out["up"], out["down"]


def unstable_flags(grid):
    """Speeds flagged as settled on an unstable branch, if the sweep reports it."""
    speeds = grid.get("speeds", [])
    keys = sorted({k for sp in speeds for k in sp if k.startswith("unstable")})
    if not keys:
        return "not reported"
    flagged = [sp for sp in speeds
               if any(sp.get(k) not in (None, False, 0, "", []) for k in keys)]
    if not flagged:
        return "none"
    return f"{len(flagged)} speeds: " + ", ".join(
        f"{sp['direction']} {sp['spin_rad_per_s']:.4g}" for sp in flagged[:8]) + \
        (" …" if len(flagged) > 8 else "")


def transient(summary, name):
    """(jump, uncertainty, departure note) of one transient summary."""
    if summary is None:
        return None, None, "not run", []
    jump = summary.get(f"jump_{name}_rad_per_s")
    unc = summary.get(f"jump_{name}_uncertainty_rad_per_s")
    dep = sorted(k for k in summary if k.startswith("departure"))
    note = "; ".join(f"{k} = {summary[k]}" for k in dep) if dep else ""
    # Every transition of the same kind (the summary's jump is the first one).
    spins = [tr["spin_rad_per_s"] for run in summary.get("runs", [])
             for tr in run.get("transitions", []) if tr.get("kind") == f"jump-{name}"]
    return jump, unc, note, spins[1:]


def later(spins):
    return f" (later: {', '.join(f'{s:.4g}' for s in spins)})" if spins else ""


def main():
    out, cases = sys.argv[1], sys.argv[2:]
    rows = []
    details = []
    for case in cases:
        stepped = load(f"{out}/{case}-stepped.json")
        grid = stepped["grid"][0] if "grid" in stepped else stepped["grid_points"][0]
        spins = sorted({sp["spin_rad_per_s"] for sp in grid["speeds"]})
        step = min(b - a for a, b in zip(spins, spins[1:]))
        exact = level_jumps(grid, "exact")
        configured = level_jumps(grid, "configured")
        up = grid["jump_up_rad_per_s"]
        down = grid["jump_down_rad_per_s"]
        ru, ru_u, ru_note, ru_more = transient(load(f"{out}/{case}-runup.json"), "up")
        cd, cd_u, cd_note, cd_more = transient(load(f"{out}/{case}-coastdown.json"), "down")
        v_eps = grid.get("slip_scale_m_per_s")
        coulomb = load(f"{out}/{case}-coulomb.json")
        cgrid = coulomb["grid"][0] if coulomb else None
        cu, cdn = rolling_jumps(cgrid) if cgrid else (None, None)
        lab_u = cgrid["jump_up_rad_per_s"] if cgrid else None
        lab_d = cgrid["jump_down_rad_per_s"] if cgrid else None
        rows.append(
            f"| {case} | {fmt(v_eps, 3)} m/s, step {step:.3g} | {predicted_cell(exact, 'jump-up')} | "
            f"{predicted_cell(exact, 'jump-down')} | {predicted_cell(configured, 'jump-up')} | "
            f"{predicted_cell(configured, 'jump-down')} | {fmt(up)} / {fmt(down)} | "
            f"{fmt(ru)} ± {fmt(ru_u, 2)}{later(ru_more)} | {fmt(cd)} ± {fmt(cd_u, 2)}{later(cd_more)} | "
            f"{fmt(cu)} / {fmt(cdn)} | {fmt(lab_u)} / {fmt(lab_d)} |")
        details.append((case, [
            ("stepped jump-up", verdict(exact, "jump-up", up, step), verdict(configured, "jump-up", up, step)),
            ("stepped jump-down", verdict(exact, "jump-down", down, step),
             verdict(configured, "jump-down", down, step)),
            ("run-up jump-up", verdict(exact, "jump-up", ru, step + (ru_u or 0.0)),
             verdict(configured, "jump-up", ru, step + (ru_u or 0.0))),
            ("coast-down jump-down", verdict(exact, "jump-down", cd, step + (cd_u or 0.0)),
             verdict(configured, "jump-down", cd, step + (cd_u or 0.0))),
            ("exact-limit stepped jump-up (rolling share)", verdict(exact, "jump-up", cu, step), "—"),
            ("exact-limit stepped jump-down (rolling share)", verdict(exact, "jump-down", cdn, step), "—"),
        ], unstable_flags(grid), "; ".join(n for n in (ru_note, cd_note) if n)))
    print("| case | v_ε, speed step (rad/s) | predicted jump-up, exact limit (kind) | "
          "predicted jump-down, exact limit | predicted jump-up at v_ε | "
          "predicted jump-down at v_ε | stepped sweep up / down | run-up jump-up ± T|Ω̇| | "
          "coast-down jump-down ± T|Ω̇| | exact-limit stepped sweep up / down (rolling share) | "
          "exact-limit stepped sweep up / down (its labels) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(r)
    print()
    print("| case | simulated jump | against the exact limit | against the configured v_ε |")
    print("|---|---|---|---|")
    for case, checks, _, _ in details:
        for name, a, b in checks:
            print(f"| {case} | {name} | {a} | {b} |")
    print()
    print("Stepped-sweep speeds settled on a branch the linearisation calls unstable: " + "; ".join(
        f"{case}: {flags}" for case, _, flags, _ in details) + ".")
    notes = [f"{case}: {note}" for case, _, _, note in details if note]
    print("Departure-based transient jumps: " + ("; ".join(notes) if notes else "not reported") + ".")


if __name__ == "__main__":
    main()
