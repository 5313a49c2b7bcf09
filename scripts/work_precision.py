#!/usr/bin/env python3
"""Work-precision diagram of the integrators on the flexible rotor/casing and black-case-a.

Every method (dopri5 = "explicit", rodas4, bdf, radau5, generalized-alpha, automatic) at
every relative tolerance of a ladder, on

* configs/study/flex.toml, full model and its static-corrected reduction (the config's
  [simulate] reduction_cutoff_rad_per_s), at spin 5, 7 and 10 rad/s, from its rolling start
  (default 0.3 s, the last 0.1 s analysed: a settled orbit, as the config's own runs);
* configs/black-case-a.toml at Omega = 0.025 (whirl) and 0.035 (whip), from its rolling
  start (default 600 time units, the last 240 analysed, as the config),

against a reference of the same model from the same start: dopri5 at rtol 1e-10 (flex) or
1e-11 (black-case-a), absolute tolerance rtol/100 of the config's scale. The errors are
relative, the largest over the contacts: of the mean normal force N and of the mean
precession omega over the analysis window. The work is CPU seconds (the rubsim child's
user + system time, resource.getrusage) per simulated second (per time unit for
black-case-a, nondimensional); on a shared machine treat +-20 % as noise.

Writes the figure (PNG, one panel per case and error) and prints the table as Markdown
(docs/validation.md "Work-precision diagram"); also a JSON file of every run.

Usage (from the repository root, with a release build):
  cargo build --release -p rubsim
  python3 scripts/work_precision.py [--rubsim target/release/rubsim]
      [--figure docs/figures/work-precision.png] [--json /tmp/work-precision.json]
      [--flex-duration 0.3] [--flex-window 0.1] [--black-duration 600]
      [--black-window 240] [--spins 5,7,10] [--models full,reduced]
      [--methods explicit,rodas4,bdf,radau5,generalized-alpha,automatic]
      [--rtols 1e-4,1e-5,1e-6,1e-7] [--black-rtols 1e-5,1e-6,1e-7,1e-8]
      [--method-rtols "explicit:1e-5;generalized-alpha:1e-5,1e-6,1e-7"]
      [--skip-black] [--skip-flex] [--budget-min 20]
--method-rtols replaces the flex ladder of the methods it names. The table ends with the
cheapest run of each case that meets the accuracy bar (mean N within 0.5 %, precession
within 1e-3), overall and per method.
Needs numpy, h5py and matplotlib. Exit status 0, or 2 on a usage error; a run that fails
is listed as failed in the table and left out of the figure.
"""

import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SHORT = {"explicit": "dopri5", "rodas4": "rodas4", "bdf": "bdf", "radau5": "radau5",
         "generalized-alpha": "gen-α", "automatic": "auto"}
MARKERS = {"explicit": "o", "rodas4": "s", "bdf": "^", "radau5": "v", "generalized-alpha": "D",
           "automatic": "x"}
# One colour per method in every panel (a panel without a method keeps the others').
COLORS = {"explicit": "tab:blue", "rodas4": "tab:brown", "bdf": "tab:green",
          "radau5": "tab:orange", "generalized-alpha": "tab:purple", "automatic": "tab:red"}
# The accuracy bar of a study: mean N within 0.5 %, mean precession within 1e-3 (relative).
BAR_NORMAL, BAR_PRECESSION = 5e-3, 1e-3


def substitute(text, pattern, replacement, what):
    text, count = re.subn(pattern, replacement, text, count=1)
    if count != 1:
        raise SystemExit(f"work_precision.py: {what}: no {pattern!r}")
    return text


def simulate_section(text, what):
    head, sep, tail = text.partition("\n[simulate]\n")
    if not sep:
        raise SystemExit(f"work_precision.py: {what} has no [simulate] table")
    # the [simulate] table ends at the next table header
    match = re.search(r"\n\[", tail)
    body, rest = (tail[:match.start() + 1], tail[match.start() + 1:]) if match else (tail, "")
    return head + sep, body, rest


def flex_config(spin, duration, window, reduced, method, rtol):
    path = "configs/study/flex.toml"
    head, body, rest = simulate_section(open(os.path.join(REPO, path)).read(), path)
    body = substitute(body, r"(?m)^spin_rad_per_s = .*$", f"spin_rad_per_s = {spin}", path)
    body = substitute(body, r"(?m)^duration_s = .*$", f"duration_s = {duration}", path)
    body = substitute(body, r"(?m)^analysis_window_s = .*$",
                      f"analysis_window_s = {window}", path)
    body = substitute(body, r"(?m)^relative_tolerance = .*$", f"relative_tolerance = {rtol}", path)
    if not reduced:
        body = substitute(body, r"(?m)^reduction_cutoff_rad_per_s = .*\n", "", path)
    # atol = 1e-2 rtol C (the config's default rule), so the ladder moves both.
    body += f'method = "{method}"\nabsolute_tolerance_m = {1e-2 * rtol * 1e-4:.3e}\n'
    return head + body + rest


def black_config(spin, duration, window, method, rtol):
    path = "configs/black-case-a.toml"
    head, body, rest = simulate_section(open(os.path.join(REPO, path)).read(), path)
    body = substitute(body, r"(?m)^spin_rad_per_s = .*$", f"spin_rad_per_s = {spin}", path)
    body = substitute(body, r"(?m)^duration_s = .*$", f"duration_s = {duration}", path)
    body = substitute(body, r"(?m)^analysis_window_s = .*$",
                      f"analysis_window_s = {window}", path)
    body = substitute(body, r'(?m)^method = .*$', f'method = "{method}"', path)
    body += f"relative_tolerance = {rtol}\nabsolute_tolerance_m = {1e-2 * rtol:.3e}\n"
    return head + body + rest


def run(rubsim, workdir, name, text):
    path = os.path.join(workdir, name + ".toml")
    with open(path, "w") as handle:
        handle.write(text)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([rubsim, "simulate", path, "-o", name + ".h5", "--json",
                          "--no-figure", "--force"], cwd=workdir, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode != 0:
        lines = out.stderr.strip().splitlines() or ["(no message)"]
        return {"cpu": cpu, "error": lines[-1]}
    summary = json.loads(out.stdout)
    result = {"cpu": cpu, "solver": summary.get("solver", ""),
              "method_reason": summary.get("method_reason", "")}
    with h5py.File(os.path.join(workdir, name + ".h5"), "r") as handle:
        stats = handle["simulate/stats"]
        for key in ("steps", "rejections", "rhs_calls", "jacobian_calls", "factorisations",
                    "newton_iterations"):
            result[key] = int(stats[key][0]) if key in stats else 0
    result["normal"] = [c["mean_normal_force_n"] for c in summary["contacts"]]
    result["precession"] = [c["mean_precession_rad_per_s"] for c in summary["contacts"]]
    os.remove(os.path.join(workdir, name + ".h5"))
    return result


def relative(values, reference):
    values, reference = np.array(values, dtype=float), np.array(reference, dtype=float)
    scale = np.maximum(np.abs(reference), 1e-300)
    return float(np.max(np.abs(values - reference) / scale))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rubsim", default=os.path.join(REPO, "target/release/rubsim"))
    parser.add_argument("--figure", default=os.path.join(REPO, "docs/figures/work-precision.png"))
    parser.add_argument("--json", default=None)
    parser.add_argument("--flex-duration", type=float, default=0.3)
    parser.add_argument("--flex-window", type=float, default=0.1)
    parser.add_argument("--black-duration", type=float, default=600.0)
    parser.add_argument("--black-window", type=float, default=240.0)
    parser.add_argument("--spins", default="5,7,10")
    parser.add_argument("--models", default="full,reduced")
    parser.add_argument("--methods",
                        default="explicit,rodas4,bdf,radau5,generalized-alpha,automatic")
    parser.add_argument("--method-rtols", default="",
                        help="method:r1,r2;method:... (replaces the flex ladder of a method)")
    parser.add_argument("--rtols", default="1e-4,1e-5,1e-6,1e-7")
    parser.add_argument("--black-rtols", default="1e-5,1e-6,1e-7,1e-8")
    parser.add_argument("--skip-black", action="store_true")
    parser.add_argument("--skip-flex", action="store_true")
    parser.add_argument("--replot", default="",
                        help="a.json,b.json: draw and tabulate saved runs, run nothing")
    parser.add_argument("--flex-reference", default="explicit:1e-10",
                        help="method:rtol of the flex reference")
    parser.add_argument("--budget-min", type=float, default=20.0,
                        help="start no run after this many minutes (the rest: not run)")
    args = parser.parse_args()
    if args.replot:
        return replot(args)
    rubsim = os.path.abspath(args.rubsim)
    if not os.path.exists(rubsim):
        print(f"work_precision.py: no {rubsim}: cargo build --release -p rubsim",
              file=sys.stderr)
        return 2
    methods = args.methods.split(",")
    for method in methods:
        if method not in SHORT:
            print(f"work_precision.py: --methods: unknown {method!r}", file=sys.stderr)
            return 2
    rtols = [float(r) for r in args.rtols.split(",")]
    black_rtols = [float(r) for r in args.black_rtols.split(",")]
    method_rtols = {}
    for item in filter(None, args.method_rtols.split(";")):
        method, _, ladder = item.partition(":")
        if method not in SHORT or not ladder:
            print(f"work_precision.py: --method-rtols: bad {item!r}", file=sys.stderr)
            return 2
        method_rtols[method] = [float(r) for r in ladder.split(",")]
    method, _, rtol = args.flex_reference.partition(":")
    if method not in SHORT or not rtol:
        print(f"work_precision.py: --flex-reference: bad {args.flex_reference!r}",
              file=sys.stderr)
        return 2
    flex_reference = (method, float(rtol))
    workdir = tempfile.mkdtemp(prefix="rubsim-work-precision-")
    started = time.time()
    cases = []
    for spin in [] if args.skip_flex else [float(s) for s in args.spins.split(",")]:
        for model in args.models.split(","):
            if model not in ("full", "reduced"):
                print(f"work_precision.py: --models: unknown {model!r}", file=sys.stderr)
                return 2
            reduced = model == "reduced"
            cases.append({
                "name": f"flex {model}, Ω = {spin:g} rad/s",
                "span": args.flex_duration,
                "config": (lambda method, rtol, spin=spin, reduced=reduced:
                           flex_config(spin, args.flex_duration, args.flex_window, reduced,
                                       method, rtol)),
                "reference": flex_reference, "rtols": rtols, "method_rtols": method_rtols,
            })
    if not args.skip_black:
        for regime, spin in (("whirl", 0.025), ("whip", 0.035)):
            cases.append({
                "name": f"black-case-a {regime}, Ω = {spin:g}",
                "span": args.black_duration,
                "config": (lambda method, rtol, spin=spin:
                           black_config(spin, args.black_duration, args.black_window, method,
                                        rtol)),
                "reference": ("explicit", 1e-11), "rtols": black_rtols, "method_rtols": {},
            })
    for index, case in enumerate(cases):
        case["index"] = index
        reference = run(rubsim, workdir, f"c{index}-reference",
                        case["config"](*case.pop("reference")))
        if "error" in reference:
            print(f"work_precision.py: {case['name']}: reference failed: {reference['error']}",
                  file=sys.stderr)
            continue
        case["reference"] = reference
    # Loosest tolerances of every case first, so a spent --budget-min leaves the tight end
    # of the ladders out rather than whole cases.
    records = []
    longest = max([len(case["rtols"]) for case in cases]
                  + [len(ladder) for ladder in method_rtols.values()])
    for step in range(longest):
        for case in cases:
            if "reference" not in case:
                continue
            for method in methods:
                ladder = case["method_rtols"].get(method, case["rtols"])
                if step >= len(ladder):
                    continue
                rtol = ladder[step]
                if time.time() - started > 60.0 * args.budget_min:
                    records.append({"case": case["name"], "method": method, "rtol": rtol,
                                    "error": "not run (time budget spent)"})
                    continue
                result = run(rubsim, workdir, f"c{case['index']}-{method}-{rtol:g}",
                             case["config"](method, rtol))
                record = {"case": case["name"], "method": method, "rtol": rtol, **result}
                reference = case["reference"]
                if "error" not in result:
                    record["work"] = result["cpu"] / case["span"]
                    record["error_normal"] = relative(result["normal"], reference["normal"])
                    record["error_precession"] = relative(result["precession"],
                                                          reference["precession"])
                    record["lu_fraction"] = result["factorisations"] / max(result["steps"], 1)
                    record["mean_step"] = case["span"] / max(result["steps"], 1)
                records.append(record)
                print(f"{case['name']:<34} {SHORT[method]:<7} {rtol:7.0e} "
                      + (f"failed: {result['error']}" if "error" in result else
                         f"{record['work']:9.3g} CPU-s/s  ΔN {record['error_normal']:8.1e}"
                         f"  Δω {record['error_precession']:8.1e}  steps {result['steps']}"
                         f"  LU/step {record['lu_fraction']:.2f}  {result['solver']}"),
                      file=sys.stderr, flush=True)
    wall = time.time() - started
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"records": records, "wall_s": wall}, handle, indent=1)
    draw(cases, records, methods, args.figure)
    table(cases, records, methods, args, wall)
    return 0


def replot(args):
    """The figure and the tables of runs saved by --json, several files merged."""
    records, wall = [], 0.0
    for path in args.replot.split(","):
        with open(path) as handle:
            saved = json.load(handle)
        records += saved["records"]
        wall += saved["wall_s"]
    names = list(dict.fromkeys(record["case"] for record in records))
    cases = [{"name": name, "reference": True} for name in names]
    methods = [m for m in SHORT if any(r["method"] == m for r in records)]
    draw(cases, records, methods, args.figure)
    print(f"Runs of {args.replot} (total wall time {wall / 60:.1f} min).\n")
    rows(cases, records, methods)
    cheapest(cases, records, methods)
    return 0


def draw(cases, records, methods, figure):
    import matplotlib
    import matplotlib.lines
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = [case for case in cases if "reference" in case]
    columns = 4
    rows = math.ceil(2 * len(shown) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 3.2 * rows),
                             squeeze=False)
    panels = [(case, key) for case in shown for key in ("error_normal", "error_precession")]
    for axis, (case, key) in zip(axes.flat, panels):
        for method in methods:
            points = sorted((r["rtol"], r[key], r["work"]) for r in records
                            if r["case"] == case["name"] and r["method"] == method
                            and "work" in r)
            if not points:
                continue
            errors = [max(p[1], 1e-16) for p in points]
            axis.loglog(errors, [p[2] for p in points], marker=MARKERS[method],
                        color=COLORS[method], label=SHORT[method])
        axis.set_title(case["name"], fontsize=9)
        axis.axvline(BAR_NORMAL if key == "error_normal" else BAR_PRECESSION, color="grey",
                     linestyle="--", linewidth=0.8)
        if case["name"].startswith("flex"):
            axis.axhline(0.5 if "full" in case["name"] else 0.1, color="red",
                         linestyle=":", linewidth=0.8)
        axis.set_xlabel("relative error of mean N" if key == "error_normal"
                        else "relative error of mean precession", fontsize=8)
        unit = "CPU-s per time unit" if case["name"].startswith("black") else "CPU-s per simulated s"
        axis.set_ylabel(unit, fontsize=8)
        axis.grid(True, which="both", alpha=0.3)
        axis.tick_params(labelsize=7)
    for axis in list(axes.flat)[len(panels):]:
        axis.axis("off")
    handles = [matplotlib.lines.Line2D([], [], marker=MARKERS[m], color=COLORS[m],
                                       label=SHORT[m]) for m in methods]
    axes.flat[0].legend(handles=handles, fontsize=7)
    fig.tight_layout()
    fig.savefig(figure, dpi=110)


def meets(record):
    """Whether a run meets the accuracy bar of a study (BAR_NORMAL, BAR_PRECESSION)."""
    return ("work" in record and record["error_normal"] <= BAR_NORMAL
            and record["error_precession"] <= BAR_PRECESSION)


def table(cases, records, methods, args, wall):
    print(f"Command: `python3 scripts/work_precision.py --rubsim {args.rubsim} "
          f"--flex-duration {args.flex_duration} --flex-window {args.flex_window} "
          f"--black-duration {args.black_duration} --black-window {args.black_window} "
          f"--spins {args.spins} --models {args.models} --methods {args.methods} "
          f"--rtols {args.rtols} --black-rtols {args.black_rtols} "
          f"--method-rtols \"{args.method_rtols}\" --flex-reference {args.flex_reference} "
          f"--budget-min {args.budget_min}"
          f"{' --skip-black' if args.skip_black else ''}"
          f"{' --skip-flex' if args.skip_flex else ''}`; wall time {wall / 60:.1f} min.\n")
    rows(cases, records, methods)
    cheapest(cases, records, methods)


def rows(cases, records, methods):
    """One table row per run."""
    print("| case | method | rtol | CPU-s/s | steps | mean step | RHS/step | Newton/step "
          "| LU/step | ΔN/N | Δω/ω |")
    print("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    for case in cases:
        for method in methods:
            for record in records:
                if record["case"] != case["name"] or record["method"] != method:
                    continue
                name = SHORT[method]
                if method == "automatic" and record.get("solver"):
                    name = f"auto ({record['solver']})"
                if "error" in record:
                    print(f"| {case['name']} | {name} | {record['rtol']:.0e} | "
                          f"failed: {record['error']} | | | | | | | |")
                    continue
                steps = max(record["steps"], 1)
                print(f"| {case['name']} | {name} | {record['rtol']:.0e} | "
                      f"{record['work']:.3g} | {record['steps']} | "
                      f"{record['mean_step']:.3g} | "
                      f"{record['rhs_calls'] / steps:.1f} | "
                      f"{record['newton_iterations'] / steps:.1f} | "
                      f"{record['lu_fraction']:.2f} | "
                      f"{record['error_normal']:.1e} | {record['error_precession']:.1e} |")


def cheapest(cases, records, methods):
    """The cheapest run of each case meeting the bar, overall and per method."""
    print(f"\nCheapest run meeting ΔN/N ≤ {BAR_NORMAL:g} and Δω/ω ≤ {BAR_PRECESSION:g} "
          "(CPU-s/s, with its rtol):\n")
    print("| case | " + " | ".join(SHORT[m] for m in methods) + " | best | auto / best |")
    print("|---|" + "--:|" * (len(methods) + 2))
    for case in cases:
        row, best = [], None
        for method in methods:
            good = [r for r in records if r["case"] == case["name"]
                    and r["method"] == method and meets(r)]
            pick = min(good, key=lambda r: r["work"]) if good else None
            row.append(f"{pick['work']:.3g} ({pick['rtol']:.0e})" if pick else "—")
            if pick and method != "automatic" and (best is None or pick["work"] < best["work"]):
                best = pick
        auto = [r for r in records if r["case"] == case["name"] and r["method"] == "automatic"
                and meets(r)]
        ratio = (f"{min(r['work'] for r in auto) / best['work']:.2f}"
                 if auto and best else "—")
        label = f"{SHORT[best['method']]} {best['rtol']:.0e}" if best else "—"
        print(f"| {case['name']} | " + " | ".join(row) + f" | {label} | {ratio} |")


if __name__ == "__main__":
    sys.exit(main())
