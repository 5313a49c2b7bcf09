"""Predicted against simulated jumps, per case, as the markdown table of docs/jumps.md
(stdlib only). Reads the `--json` outputs scripts/jumps_table.sh wrote into OUT:

* `<case>-stepped.json`: `rubsim sweep` (stepped) of the case; its simulated jump-up and
  jump-down, and `predicted_convergence` (the steady branches' verdicts at the configured
  `v_eps`, at `v_eps/10` and in the exact friction limit);
* `<case>-runup.json`, `<case>-coastdown.json`: `rubsim sweep` transients (run-up,
  coast-down) of the same model: the jump by departure from the steady branch
  (`departure_jump_up_rad_per_s`, its uncertainty window x |dOmega/dt| and the branch's
  `departure_jump_up_growth_rate_per_s` and `departure_jump_up_kind`; the same for down)
  and the jump by label change (`jump_up_rad_per_s`, ..., its kind `jump_up_kind`);
* `<case>-coulomb.json`, `<case>-runup-coulomb.json`, `<case>-coastdown-coulomb.json`: the
  same stepped sweep and transients in the exact friction limit (`friction_law = "coulomb"`).

A simulated jump agrees with a prediction when it lies within one stepped-sweep speed step
of it (stepped sweep) or within the transient's stated uncertainty plus that step (the
prediction itself is located to one step by the convergence matching). Predictions of kind
"branch-end" (a range or branch end, not a physical jump) are never matched.

Per-speed unstable-branch flags are the stepped sweeps' `on_unstable_branch` with
`growth_rate_per_s` and `time_to_leave_s` beside each flagged speed.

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


# A speed whose every contact rolls in at least this share of its in-contact samples is
# rolling whirl: the sweep's own rule for set-valued Coulomb friction (physics.md §4), read
# here from the rolling fractions as a check on the labels.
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
    """Speeds flagged as settled on an unstable branch (`on_unstable_branch`), each with
    its `growth_rate_per_s` and `time_to_leave_s`."""
    if grid is None:
        return "not run"
    speeds = grid.get("speeds", [])
    if not any("on_unstable_branch" in sp for sp in speeds):
        return "not reported"
    flagged = [sp for sp in speeds if sp.get("on_unstable_branch") is True]
    on_any = sum(1 for sp in speeds if sp.get("on_branch") is not None)
    if not flagged:
        return f"none ({on_any} of {len(speeds)} speeds on a branch)"

    def leave(sp):
        t = sp.get("time_to_leave_s")
        return "∞" if t is None else f"{t:.3g} s"
    return f"{len(flagged)} of {len(speeds)} speeds: " + ", ".join(
        f"{sp['direction']} {sp['spin_rad_per_s']:.4g} ({sp['branch_regime']}, "
        f"growth {sp['growth_rate_per_s']:+.3g}/s, leaves in {leave(sp)})"
        for sp in flagged)


def transient(summary, name):
    """The jumps of one transient summary: by departure (spin, uncertainty, growth rate)
    and by label change (spin, uncertainty, later label changes of the same kind)."""
    if summary is None:
        return None
    # Every label change of the same kind (the summary's jump is the first one).
    spins = [tr["spin_rad_per_s"] for run in summary.get("runs", [])
             for tr in run.get("transitions", []) if tr.get("kind") == f"jump-{name}"]
    return {
        "departure": summary.get(f"departure_jump_{name}_rad_per_s"),
        "departure_u": summary.get(f"departure_jump_{name}_uncertainty_rad_per_s"),
        "growth": summary.get(f"departure_jump_{name}_growth_rate_per_s"),
        "kind": summary.get(f"departure_jump_{name}_kind"),
        "label_kind": summary.get(f"jump_{name}_kind"),
        "failure": summary.get("departure_failure"),
        "label": summary.get(f"jump_{name}_rad_per_s"),
        "label_u": summary.get(f"jump_{name}_uncertainty_rad_per_s"),
        "later": spins[1:],
    }


def later(spins):
    return f" (later: {', '.join(f'{s:.4g}' for s in spins)})" if spins else ""


def departure_cell(t):
    if t is None:
        return "not run"
    if t["failure"]:
        return "no branches"
    if t["departure"] is None:
        return "none"
    kind = f"{t['kind']}, " if t.get("kind") else ""
    growth = "" if t["growth"] is None else f" ({kind}growth {t['growth']:+.3g}/s)"
    return f"{fmt(t['departure'])} ± {fmt(t['departure_u'], 2)}{growth}"


def label_cell(t):
    if t is None:
        return "not run"
    if t["label"] is None:
        return "none"
    kind = f" ({t['label_kind']})" if t.get("label_kind") else ""
    return f"{fmt(t['label'])} ± {fmt(t['label_u'], 2)}{kind}{later(t['later'])}"


def spin(t, key):
    return None if t is None else t[key]


def allowance(step, t, key):
    return step + ((t or {}).get(key) or 0.0)


def main():
    out, cases = sys.argv[1], sys.argv[2:]
    rows = []
    exact_rows = []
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
        ru = transient(load(f"{out}/{case}-runup.json"), "up")
        cd = transient(load(f"{out}/{case}-coastdown.json"), "down")
        v_eps = grid.get("slip_scale_m_per_s")
        coulomb = load(f"{out}/{case}-coulomb.json")
        cgrid = coulomb["grid"][0] if coulomb else None
        cu, cdn = rolling_jumps(cgrid) if cgrid else (None, None)
        lab_u = cgrid["jump_up_rad_per_s"] if cgrid else None
        lab_d = cgrid["jump_down_rad_per_s"] if cgrid else None
        xru = transient(load(f"{out}/{case}-runup-coulomb.json"), "up")
        xcd = transient(load(f"{out}/{case}-coastdown-coulomb.json"), "down")
        rows.append(
            f"| {case} | {fmt(v_eps, 3)} m/s, step {step:.3g} | {predicted_cell(exact, 'jump-up')} | "
            f"{predicted_cell(exact, 'jump-down')} | {predicted_cell(configured, 'jump-up')} | "
            f"{predicted_cell(configured, 'jump-down')} | {fmt(up)} / {fmt(down)} | "
            f"{departure_cell(ru)} | {label_cell(ru)} | {departure_cell(cd)} | {label_cell(cd)} |")
        exact_rows.append(
            f"| {case} | {fmt(lab_u)} / {fmt(lab_d)} | {fmt(cu)} / {fmt(cdn)} | "
            f"{departure_cell(xru)} | {label_cell(xru)} | {departure_cell(xcd)} | {label_cell(xcd)} |")
        checks = [
            ("stepped jump-up", verdict(exact, "jump-up", up, step), verdict(configured, "jump-up", up, step)),
            ("stepped jump-down", verdict(exact, "jump-down", down, step),
             verdict(configured, "jump-down", down, step)),
        ]
        for label, t, what in (("run-up", ru, "jump-up"), ("coast-down", cd, "jump-down")):
            for key, how in (("departure", "by departure"), ("label", "by label change")):
                a = allowance(step, t, key + "_u")
                checks.append((f"{label} {what} {how}", verdict(exact, what, spin(t, key), a),
                               verdict(configured, what, spin(t, key), a)))
        checks.append(("exact-limit stepped jump-up", verdict(exact, "jump-up", lab_u, step), "—"))
        checks.append(("exact-limit stepped jump-down", verdict(exact, "jump-down", lab_d, step), "—"))
        for label, t, what in (("exact-limit run-up", xru, "jump-up"),
                               ("exact-limit coast-down", xcd, "jump-down")):
            for key, how in (("departure", "by departure"), ("label", "by label change")):
                a = allowance(step, t, key + "_u")
                checks.append((f"{label} {what} {how}", verdict(exact, what, spin(t, key), a), "—"))
        details.append((case, checks, unstable_flags(grid), unstable_flags(cgrid)))
    print("| case | v_ε, speed step (rad/s) | predicted jump-up, exact limit (kind) | "
          "predicted jump-down, exact limit | predicted jump-up at v_ε | "
          "predicted jump-down at v_ε | stepped sweep up / down | "
          "run-up jump-up by departure ± T|Ω̇| (kind, growth rate) | run-up jump-up by label change ± T|Ω̇| (kind) | "
          "coast-down jump-down by departure ± T|Ω̇| (kind, growth rate) | "
          "coast-down jump-down by label change ± T|Ω̇| (kind) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(r)
    print()
    print("The same simulations in the exact friction limit (`friction_law = \"coulomb\"`):")
    print()
    print("| case | stepped sweep up / down (its labels) | stepped sweep up / down (rolling share) | "
          "run-up jump-up by departure ± T|Ω̇| (kind, growth rate) | run-up jump-up by label change ± T|Ω̇| (kind) | "
          "coast-down jump-down by departure ± T|Ω̇| (kind, growth rate) | "
          "coast-down jump-down by label change ± T|Ω̇| (kind) |")
    print("|---|---|---|---|---|---|---|")
    for r in exact_rows:
        print(r)
    print()
    print("| case | simulated jump | against the exact limit | against the configured v_ε |")
    print("|---|---|---|---|")
    for case, checks, _, _ in details:
        for name, a, b in checks:
            print(f"| {case} | {name} | {a} | {b} |")
    print()
    print("Stepped-sweep speeds settled on a branch the linearisation calls unstable "
          "(`on_unstable_branch`):")
    print()
    for case, _, flags, xflags in details:
        print(f"* {case}: at the configured v_ε {flags}; in the exact limit {xflags}.")


if __name__ == "__main__":
    main()
