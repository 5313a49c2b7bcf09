#!/usr/bin/env python3
"""Cost and contact error of the flexible rotor/casing (part of "Must show").

For configs/study/flex.toml at spin 5 (whirl), 7 (whip onset) and 10 rad/s (second
band), the full model and the static-corrected reduction (2e4 rad/s), with every method
(dopri5 = "explicit", rodas4, bdf, automatic; "generalized-alpha" on request): CPU seconds per simulated second as the
marginal cost between two run lengths (rolling start; defaults 5 and 20 ms) and as the
average over the long run (the marginal cost is noisy when the start transient of the
short run dominates), and the
work of the long run read from the output's simulate/stats: accepted steps, RHS calls,
Jacobians and LU factorisations. The error columns compare the long run with the full
model's dopri5 run at the same spin and tolerance (rtol 1e-7): mean N (relative), peak
penetration over the second half (relative) and mean precession (relative), the largest
over the two seals.

CPU time is the children's user+system time (resource.getrusage), so the shared
machine's load moves it less than wall time, but it is still a timing: treat +-20 % as
noise, and use callgrind instruction counts to compare two builds (docs/validation.md).
Usage: python3 scripts/flex_cost.py [--rubsim target/release/rubsim]
[--short 0.005] [--long 0.02] [--spins 5,7,10] [--models full,reduced]
[--methods explicit,rodas4,bdf,automatic,generalized-alpha[@rtol]]
"""

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SHORT_NAMES = {"explicit": "dopri5", "rodas4": "rodas4", "bdf": "bdf", "automatic": "auto",
               "generalized-alpha": "g-alfa"}


def config_text(spin, duration, reduced, method, rtol=None):
    text = open(os.path.join(REPO, "configs/study/flex.toml")).read()
    if rtol is not None:
        text, count = re.subn(r"\nrelative_tolerance = [0-9.e+-]+\n",
                              f"\nrelative_tolerance = {rtol}\n", text, count=1)
        if count != 1:
            raise SystemExit("flex_cost.py: configs/study/flex.toml has no relative_tolerance")
    rewrites = [
        (r"\nspin_rad_per_s = [0-9.e+-]+\n",
         f"\nspin_rad_per_s = {spin}\nmethod = \"{method}\"\n"),
        (r"\nduration_s = [0-9.e+-]+\n", f"\nduration_s = {duration}\n"),
        (r"\nanalysis_window_s = [0-9.e+-]+\n", f"\nanalysis_window_s = {duration / 2}\n"),
    ]
    for pattern, replacement in rewrites:
        text, count = re.subn(pattern, replacement, text, count=1)
        if count != 1:
            raise SystemExit(f"flex_cost.py: configs/study/flex.toml has no {pattern!r}")
    # The [simulate] reduction key (the [modes] one stays: it only sets `rubsim modes`).
    head, sep, tail = text.partition("\n[simulate]\n")
    if not sep or "\nreduction_cutoff_rad_per_s = 2.0e4\n" not in tail:
        raise SystemExit("flex_cost.py: [simulate] reduction_cutoff_rad_per_s = 2.0e4 not found")
    if not reduced:
        tail = tail.replace("\nreduction_cutoff_rad_per_s = 2.0e4\n", "\n", 1)
    # Samples every 10 µs: the orbits are at 500-1000 rad/s (6-12 ms periods), a contact
    # oscillation at k_c = 1e9 N/m about 200 µs, so the peak penetration is resolved.
    tail = tail.replace("\n", "\nsample_interval_s = 1.0e-5\n", 1)
    return head + sep + tail


def run(rubsim, workdir, spin, duration, reduced, method, rtol=None):
    name = f"s{spin}-{'red' if reduced else 'full'}-{method}-{rtol}-{duration}"
    path = os.path.join(workdir, name + ".toml")
    with open(path, "w") as handle:
        handle.write(config_text(spin, duration, reduced, method, rtol))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([rubsim, "simulate", path, "-o", name + ".h5", "--json",
                          "--no-figure", "--force"], cwd=workdir, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode != 0:
        lines = out.stderr.strip().splitlines() or ["(no message)"]
        return {"cpu": cpu, "error": lines[-1]}
    summary = json.loads(out.stdout)
    result = {"cpu": cpu, "summary": summary}
    with h5py.File(os.path.join(workdir, name + ".h5"), "r") as handle:
        stats = handle["simulate/stats"]
        for key in ("steps", "rejections", "rhs_calls", "jacobian_calls", "factorisations",
                    "newton_iterations"):
            result[key] = int(stats[key][0]) if key in stats else 0
        history = handle["simulate/history"]
        names = [n.decode() if isinstance(n, bytes) else n
                 for n in handle["simulate/contact_names"][()]]
        time = history["time"][()]
        peaks = []
        for contact in names:
            penetration = history[contact]["penetration"][()][time >= duration / 2]
            peaks.append(float(np.max(penetration)) if penetration.size else float("nan"))
    result["peak_penetration"] = peaks
    result["mean_normal"] = [c["mean_normal_force_n"] for c in summary["contacts"]]
    result["precession"] = [c["mean_precession_rad_per_s"] for c in summary["contacts"]]
    return result


def relative(values, reference):
    values, reference = np.array(values, dtype=float), np.array(reference, dtype=float)
    scale = np.maximum(np.abs(reference), 1e-300)
    return f"{np.max(np.abs(values - reference) / scale):.1e}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rubsim", default=os.path.join(REPO, "target/release/rubsim"))
    parser.add_argument("--short", type=float, default=0.005)
    parser.add_argument("--long", type=float, default=0.02)
    parser.add_argument("--spins", default="5,7,10")
    parser.add_argument("--models", default="full,reduced")
    parser.add_argument("--methods", default="explicit,rodas4,bdf,automatic",
                        help="methods, each optionally with its own rtol: bdf@1e-8")
    args = parser.parse_args()
    args.rubsim = os.path.abspath(args.rubsim)
    if not os.path.exists(args.rubsim):
        raise SystemExit(f"flex_cost.py: no {args.rubsim}: cargo build --release -p rubsim")
    workdir = tempfile.mkdtemp(prefix="rubsim-flex-cost-")
    spins = [float(s) for s in args.spins.split(",")]
    models = args.models.split(",")
    methods = args.methods.split(",")
    span = args.long - args.short
    print(f"flex cost: marginal between {args.short} and {args.long} s; work per simulated "
          f"second from the {args.long} s run; errors vs full dopri5; work dir {workdir}")
    print(f"{'spin':>4} {'model':<7} {'method':<13} {'solver':<6} {'CPU-s/s':>8} {'avg':>7}"
          f" {'steps/s':>9}"
          f" {'RHS/s':>9} {'Jac/s':>8} {'LU/s':>8} {'Newt/s':>8} {'rej':>5} {'ΔN/N':>8} {'Δpeak':>8}"
          f" {'Δω/ω':>8}")
    for spin in spins:
        reference = None
        for model in models:
            reduced = model == "reduced"
            for entry in methods:
                method, _, rtol = entry.partition("@")
                rtol = float(rtol) if rtol else None
                short = run(args.rubsim, workdir, spin, args.short, reduced, method, rtol)
                long = run(args.rubsim, workdir, spin, args.long, reduced, method, rtol)
                label = SHORT_NAMES.get(method, method) + (f"@{rtol:g}" if rtol else "")
                if "error" in long or "error" in short:
                    message = long.get("error") or short.get("error")
                    print(f"{spin:>4g} {model:<7} {label:<13} failed: {message}", flush=True)
                    continue
                rate = (long["cpu"] - short["cpu"]) / span
                average = long["cpu"] / args.long
                per_second = {key: long[key] / args.long
                              for key in ("steps", "rhs_calls", "jacobian_calls",
                                          "factorisations", "newton_iterations")}
                errors = ["", "", ""]
                if not reduced and method == "explicit" and rtol is None:
                    reference = long
                elif reference is not None:
                    errors = [relative(long["mean_normal"], reference["mean_normal"]),
                              relative(long["peak_penetration"], reference["peak_penetration"]),
                              relative(long["precession"], reference["precession"])]
                solver = long["summary"]["solver"].lower()[:6]
                print(f"{spin:>4g} {model:<7} {label:<13} {solver:<6} {rate:>8.3g} {average:>7.3g}"
                      f" {per_second['steps']:>9.3g} {per_second['rhs_calls']:>9.3g}"
                      f" {per_second['jacobian_calls']:>8.3g} {per_second['factorisations']:>8.3g}"
                      f" {per_second['newton_iterations']:>8.3g}"
                      f" {long['rejections']:>5} {errors[0]:>8} {errors[1]:>8} {errors[2]:>8}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
