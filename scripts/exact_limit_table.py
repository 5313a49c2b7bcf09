"""Merges two `rubsim branches --json` summaries (v_eps and v_eps/10 levels each, plus the
exact limit) into one markdown table of verdicts per friction level (stdlib only).

Usage: python3 scripts/exact_limit_table.py A.json B.json
"""
import json
import sys


def levels(path):
    summary = json.load(open(path))
    out = {}
    for level in summary["convergence"]["levels"]:
        scales = [s for s in level["slip_scale_m_per_s"] if s is not None]
        key = "exact" if level["level"] == "exact" else f"{scales[0]:.0e} m/s"
        out[key] = level["verdicts"]
    return out, summary["convergence"]["spin_tolerance_rad_per_s"]


# More verdicts of one kind than this in one cell are summarised by their count and span
# (a regularised branch at a tiny v_eps whose stability flickers point to point).
MAX_LISTED = 6


def cell(verdicts, what):
    rows = [v for v in verdicts if v["what"] == what]
    if len(rows) > MAX_LISTED:
        lo = min(v["spin_min_rad_per_s"] for v in rows)
        hi = max(v["spin_max_rad_per_s"] for v in rows)
        return f"{len(rows)} {what} verdicts between {lo:.7g} and {hi:.7g} rad/s (stability flickers point to point)"
    texts = [v["text"] for v in rows]
    return "<br>".join(t[len("stable "):] if what == "stable" else t.split(" ", 1)[1]
                       for t in texts) or "none"


def main():
    merged = {}
    tolerance = None
    for path in sys.argv[1:]:
        found, tolerance = levels(path)
        for key, verdicts in found.items():
            merged.setdefault(key, verdicts)
    order = sorted((k for k in merged if k != "exact"), key=lambda k: -float(k.split()[0]))
    order.append("exact")
    print("| v_eps | stable (spin range, regimes, branch seed) | jump-up (kind) | jump-down (kind) | coexistence |")
    print("|---|---|---|---|---|")
    for key in order:
        v = merged[key]
        print(f"| {key} | {cell(v, 'stable')} | {cell(v, 'jump-up')} | {cell(v, 'jump-down')} | {cell(v, 'coexistence')} |")
    print()
    print(f"Two verdicts of different levels count as the same when of one kind and within {tolerance}.")


if __name__ == "__main__":
    main()
