#!/usr/bin/env python3
"""Which integrator is fastest on every shipped config, and what `automatic` picks.

For every config under configs/ and configs/study/ (the refused corpus configs/bad/ aside),
a representative short run at the config's own spin, start and tolerance is integrated
with dopri5 ("explicit"), rodas4, bdf and automatic, and once more with dopri5 at a
tolerance 1e-3 of the config's (the reference). Per run: instructions counted by
callgrind inside `rub_ode::driver::integrate` (`--toggle-collect`, so model
construction, the reduction check, analysis and file output are left out, and machine
load cannot move the count), the integrator's own work (steps, RHS, Jacobians, LU), and
the error: the largest `|d − d_ref|` over every output sample and contact, relative to the
reference's largest `|d|` (about the clearance). A method "meets the tolerance" when that
error is at most `ERROR_FACTOR × rtol` (a global error over the whole run: the local
tolerance accumulates over the steps, DP5's own error lands at 1–40 rtol on these runs).

The beam models (flexible-rotor-casing, full, 80 coordinates; study/flex, reduced) are
too slow under callgrind on a loaded 2-core machine: their cost is the child's CPU
seconds, the best of REPEATS runs (CPU_COST), and says so in the table.
Configs without a [simulate] spin get the spin of their study counterpart (OVERRIDES).
Usage: python3 scripts/method_choice.py [--rubsim target/release/rubsim] [--only NAME,...]
[--no-callgrind] (then CPU seconds of the child instead of instructions; noisy)
"""

import argparse
import glob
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
METHODS = ["explicit", "rodas4", "bdf", "automatic"]
LABEL = {"explicit": "dopri5", "rodas4": "rodas4", "bdf": "bdf", "automatic": "automatic"}
ERROR_FACTOR = 100.0
CPU_COST = {"flexible-rotor-casing", "flex"}
REPEATS = 2
REFERENCE_FACTOR = 1e-3

# Per config: the short run (s) and, for configs without [simulate] keys, what to add.
# Durations: several orbit periods past the start transient (orbit periods: black-case-a
# 5 units, two-bushing 13 ms, flexible 6-12 ms).
# A list gives several runs of one config (black-case-a: its whirl, whip above the window,
# and a release at rest below it that never touches: the non-stiff case).
OVERRIDES = {
    "black-case-a": [{"duration_s": 20.0},
                     {"duration_s": 20.0, "spin_rad_per_s": 0.035},
                     {"duration_s": 100.0, "spin_rad_per_s": 0.015, "initial_state": "rest"}],
    "flexible-rotor-casing": {"duration_s": 0.005, "spin_rad_per_s": 5.0},
    "peer-ross-rotor": {"duration_s": 0.01, "spin_rad_per_s": 100.0, "initial_state": "rest"},
    "two-bushing-rigid-centred": {"duration_s": 0.1, "spin_rad_per_s": 6.0},
    "two-bushing-rigid-overhung": {"duration_s": 0.1, "spin_rad_per_s": 6.0},
    "two-bushing-rigid-three-quarter": {"duration_s": 0.1, "spin_rad_per_s": 6.0},
    "flex": {"duration_s": 0.02},
    "tb-anemometer": {"duration_s": 0.1},
    "tb-centred-mu-map": {"duration_s": 0.1},
    "tb-centred-unequal": {"duration_s": 0.1},
    "tb-centred": {"duration_s": 0.1},
    "tb-coastdown": {"duration_s": 0.1},
    "tb-overhung": {"duration_s": 0.1},
    "tb-runup": {"duration_s": 0.1},
    "tb-three-quarter-unequal": {"duration_s": 0.1},
    "tb-three-quarter": {"duration_s": 0.1},
}


def toml_value(value):
    return f"\"{value}\"" if isinstance(value, str) else repr(value)


def config_text(path, settings, method, rtol):
    """The config with its [simulate] keys set (added where absent)."""
    text = open(path).read()
    head, sep, tail = text.partition("\n[simulate]\n")
    if not sep:
        head, sep, tail = text.rstrip("\n") + "\n", "\n[simulate]\n", ""
    # [simulate] ends at the next table header.
    match = re.search(r"^\[", tail, flags=re.M)
    body, rest = (tail[:match.start()], tail[match.start():]) if match else (tail, "")
    keys = dict(settings)
    keys.update({"method": method, "relative_tolerance": rtol})
    keys.pop("duration_s", None)
    duration = settings["duration_s"]
    keys["duration_s"] = duration
    keys["analysis_window_s"] = duration / 2
    lines = [line for line in body.splitlines()
             if not any(re.match(rf"\s*{k}\s*=", line) for k in keys)
             and not re.match(r"\s*absolute_tolerance\s*=", line)]
    lines += [f"{k} = {toml_value(v)}" for k, v in keys.items()]
    return head + sep + "\n".join(lines) + "\n\n" + rest


def config_rtol(path):
    text = open(path).read()
    _, _, tail = text.partition("\n[simulate]\n")
    match = re.search(r"^\[", tail, flags=re.M)
    body = tail[:match.start()] if match else tail
    found = re.search(r"^relative_tolerance\s*=\s*([0-9.eE+-]+)", body, flags=re.M)
    return float(found.group(1)) if found else 1e-8


def run(rubsim, workdir, name, text, callgrind):
    path = os.path.join(workdir, name + ".toml")
    with open(path, "w") as handle:
        handle.write(text)
    output = os.path.join(workdir, name + ".h5")
    command = [rubsim, "simulate", path, "-o", output, "--json", "--no-figure", "--force"]
    profile = os.path.join(workdir, name + ".callgrind")
    if callgrind:
        command = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={profile}",
                   "--toggle-collect=*rub_ode::driver::integrate*"] + command
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(command, cwd=workdir, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        lines = out.stderr.strip().splitlines() or ["(no message)"]
        return {"failed": lines[-1]}
    result = {"summary": json.loads(out.stdout),
              "cpu": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)}
    if callgrind:
        totals = [line for line in open(profile) if line.startswith(("totals:", "summary:"))]
        result["cost"] = int(totals[-1].split()[1])
    else:
        result["cost"] = result["cpu"]
    with h5py.File(output, "r") as handle:
        stats = handle["simulate/stats"]
        for key in ("steps", "rejections", "rhs_calls", "jacobian_calls", "factorisations"):
            result[key] = int(stats[key][0])
        history = handle["simulate/history"]
        names = [n.decode() if isinstance(n, bytes) else n
                 for n in handle["simulate/contact_names"][()]]
        result["d"] = np.array([history[c]["displacement_x"][()]
                                + 1j * history[c]["displacement_y"][()] for c in names])
        reason = handle["simulate"].attrs.get("method_reason", "")
        result["reason"] = reason.decode() if isinstance(reason, bytes) else str(reason)
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rubsim", default=os.path.join(REPO, "target/release/rubsim"))
    parser.add_argument("--only", default="")
    parser.add_argument("--no-callgrind", action="store_true")
    args = parser.parse_args()
    rubsim = os.path.abspath(args.rubsim)
    if not os.path.exists(rubsim):
        raise SystemExit(f"method_choice.py: no {rubsim}: cargo build --release -p rubsim")
    callgrind = not args.no_callgrind
    workdir = tempfile.mkdtemp(prefix="rubsim-method-choice-")
    configs = sorted(glob.glob(os.path.join(REPO, "configs/*.toml"))) + sorted(
        glob.glob(os.path.join(REPO, "configs/study/*.toml")))
    only = set(filter(None, args.only.split(",")))
    unit = "instructions (callgrind, inside integrate)" if callgrind else "CPU s"
    print(f"method choice: cost in {unit}; error = max |d - d_ref| / max |d_ref| over the run, "
          f"reference dopri5 at {REFERENCE_FACTOR:g} x rtol; meets = error <= "
          f"{ERROR_FACTOR:g} rtol; work dir {workdir}")
    print("| config | run | method | steps | RHS | Jac | LU | cost | × fastest | error / rtol "
          "| meets | automatic chose |")
    print("|---|---|---|--:|--:|--:|--:|--:|--:|--:|---|---|")
    for path in configs:
        name = os.path.splitext(os.path.basename(path))[0]
        if only and name not in only:
            continue
        runs = OVERRIDES[name]
        for settings in runs if isinstance(runs, list) else [runs]:
            compare(rubsim, workdir, path, name, settings, callgrind)
    return 0


def compare(rubsim, workdir, path, name, settings, callgrind):
    """One config's run with every method, printed as table rows."""
    tag = name + "-" + "-".join(f"{v}" for k, v in sorted(settings.items()))
    rtol = config_rtol(path)
    reference = run(rubsim, workdir, tag + "-ref",
                    config_text(path, settings, "explicit", rtol * REFERENCE_FACTOR), False)
    if "failed" in reference:
        print(f"| {name} | reference failed: {reference['failed']} |")
        return
    scale = np.max(np.abs(reference["d"]))
    results = {}
    counted = callgrind and name not in CPU_COST
    for method in METHODS:
        text = config_text(path, settings, method, rtol)
        result = run(rubsim, workdir, f"{tag}-{method}", text, counted)
        if not counted and "failed" not in result:
            for _ in range(REPEATS - 1):
                result["cost"] = min(result["cost"],
                                     run(rubsim, workdir, f"{tag}-{method}", text, False)["cost"])
        if "failed" not in result:
            result["error"] = float(np.max(np.abs(result["d"] - reference["d"]))) / scale
        results[method] = result
    ok = [m for m in ("explicit", "rodas4", "bdf") if "failed" not in results[m]
          and results[m]["error"] <= ERROR_FACTOR * rtol]
    best = min((results[m]["cost"] for m in ok), default=float("nan"))
    fastest = [LABEL[m] for m in ok if results[m]["cost"] == best]
    run_text = (f"Ω = {settings.get('spin_rad_per_s', 'config')}, "
                f"{settings['duration_s']:g} s, rtol {rtol:g}"
                + (f", {settings['initial_state']} start" if "initial_state" in settings
                   else ""))
    for method in METHODS:
        result = results[method]
        if "failed" in result:
            print(f"| {name} | {run_text} | {LABEL[method]} | failed: {result['failed']} |")
            continue
        solver = result["summary"]["solver"]
        label = LABEL[method] + (f" (ran {solver})" if method == "automatic" else "")
        meets = "yes" if result["error"] <= ERROR_FACTOR * rtol else "**no**"
        chose = result["reason"] if method == "automatic" else ""
        print(f"| {name} | {run_text} | {label} | {result['steps']} | {result['rhs_calls']}"
              f" | {result['jacobian_calls']} | {result['factorisations']}"
              f" | {result['cost']:.4g}{'' if counted else ' CPU s'} | {result['cost'] / best:.2f} "
              f"| {result['error'] / rtol:.3g} | {meets} | {chose} |", flush=True)
    auto = results["automatic"]
    if "failed" not in auto:
        ran = auto["summary"]["solver"]
        print(f"<!-- {name}: fastest meeting the tolerance {', '.join(fastest) or 'none'}; "
              f"automatic ran {ran}, {auto['cost'] / best:.2f}x the fastest -->", flush=True)


if __name__ == "__main__":
    sys.exit(main())
