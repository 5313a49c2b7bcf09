#!/usr/bin/env python3
"""Cost and contact error of the flexible rotor/casing (issue 11, part of "Must show").

For configs/study/flex.toml at spin 5 (whirl), 7 (whip onset) and 10 rad/s (second
band), the full model and the static-corrected reduction (2e4 rad/s, 22 modes + 4
static vectors), with dopri5 ("explicit") and BDF: CPU seconds per simulated second as
the marginal cost between two run lengths (the issue's protocol: 10 and 40 ms, rolling
start), steps and RHS calls of the long run, and the reduced model's contact error
against the full model's DP5 run at the same tolerance (rtol 1e-7): mean N, peak
penetration and mean precession over the last half of the long run.

CPU time is the children's user+system time (resource.getrusage), so the shared
machine's load moves it less than wall time, but it is still a timing: treat ±20 % as
noise. Usage: python3 scripts/flex_cost.py [--rubsim target/release/rubsim]
[--short 0.01] [--long 0.04] [--spins 5,7,10]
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


def config_text(spin, duration, reduced, method):
    text = open(os.path.join(REPO, "configs/study/flex.toml")).read()
    if not reduced:
        text = text.replace("\nreduction_cutoff_rad_per_s = 2.0e4\n", "\n")
    text = re.sub(r"\nspin_rad_per_s = [0-9.e+-]+\n",
                  f"\nspin_rad_per_s = {spin}\nmethod = \"{method}\"\n", text)
    text = re.sub(r"\nduration_s = [0-9.e+-]+\n", f"\nduration_s = {duration}\n", text)
    text = re.sub(r"\nanalysis_window_s = [0-9.e+-]+\n",
                  f"\nanalysis_window_s = {duration / 2}\n", text)
    return text


def run(rubsim, workdir, spin, duration, reduced, method):
    name = f"s{spin}-{'red' if reduced else 'full'}-{method}-{duration}"
    path = os.path.join(workdir, name + ".toml")
    with open(path, "w") as handle:
        handle.write(config_text(spin, duration, reduced, method))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([rubsim, "simulate", path, "-o", name + ".h5", "--json",
                          "--no-figure", "--force"], cwd=workdir, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode != 0:
        return {"cpu": cpu, "error": out.stderr.strip().splitlines()[-1]}
    summary = json.loads(out.stdout)
    result = {"cpu": cpu, "steps": summary["steps"], "rhs": summary["rhs_calls"],
              "summary": summary}
    with h5py.File(os.path.join(workdir, name + ".h5"), "r") as handle:
        history = handle["simulate/history"]
        names = [n.decode() if isinstance(n, bytes) else n
                 for n in handle["simulate/contact_names"][()]]
        time = history["time"][()] if "time" in history else None
        peaks = []
        for contact in names:
            penetration = history[contact]["penetration"][()]
            if time is not None:
                penetration = penetration[time >= duration / 2]
            peaks.append(float(np.max(penetration)))
    result["peak_penetration"] = peaks
    result["mean_normal"] = [c["mean_normal_force_n"] for c in summary["contacts"]]
    result["precession"] = [c["mean_precession_rad_per_s"] for c in summary["contacts"]]
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rubsim", default=os.path.join(REPO, "target/release/rubsim"))
    parser.add_argument("--short", type=float, default=0.01)
    parser.add_argument("--long", type=float, default=0.04)
    parser.add_argument("--spins", default="5,7,10")
    args = parser.parse_args()
    args.rubsim = os.path.abspath(args.rubsim)
    workdir = tempfile.mkdtemp(prefix="rubsim-flex-cost-")
    spins = [float(s) for s in args.spins.split(",")]
    print(f"flex cost, marginal between {args.short} and {args.long} s; work dir {workdir}")
    print(f"{'spin':>5} {'model':<8} {'method':<9} {'CPU-s/s':>9} {'steps':>9} {'RHS':>10}"
          f" {'ΔN/N':>10} {'Δpeak δ/δ':>10} {'Δω':>10}")
    for spin in spins:
        reference = None
        for reduced in (False, True):
            for method in ("explicit", "bdf"):
                short = run(args.rubsim, workdir, spin, args.short, reduced, method)
                long = run(args.rubsim, workdir, spin, args.long, reduced, method)
                model = "reduced" if reduced else "full"
                if "error" in long or "error" in short:
                    message = long.get("error") or short.get("error")
                    print(f"{spin:>5} {model:<8} {method:<9} failed: {message}")
                    continue
                rate = (long["cpu"] - short["cpu"]) / (args.long - args.short)
                errors = ["", "", ""]
                if not reduced and method == "explicit":
                    reference = long
                elif reference is not None:
                    n_ref = np.array(reference["mean_normal"])
                    p_ref = np.array(reference["peak_penetration"])
                    w_ref = np.array(reference["precession"])
                    errors = [
                        f"{np.max(np.abs(np.array(long['mean_normal']) - n_ref) / np.maximum(n_ref, 1e-300)):.2e}",
                        f"{np.max(np.abs(np.array(long['peak_penetration']) - p_ref) / np.maximum(np.abs(p_ref), 1e-300)):.2e}",
                        f"{np.max(np.abs(np.array(long['precession']) - w_ref) / np.maximum(np.abs(w_ref), 1e-300)):.2e}",
                    ]
                print(f"{spin:>5} {model:<8} {method:<9} {rate:>9.3g} {long['steps']:>9} "
                      f"{long['rhs']:>10} {errors[0]:>10} {errors[1]:>10} {errors[2]:>10}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
