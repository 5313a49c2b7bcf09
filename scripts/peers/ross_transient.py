#!/usr/bin/env python3
"""Peer timing: ROSS (ross-rotordynamics 2.3.0) time integration of the beam-element rotor
of configs/flexible-rotor-casing.toml, against rubsim on the same linear model.

The model (the same numbers as `rotor_on_bearings()` in benches/benches/dynamics.rs): steel
(E = 2.1e11 Pa, nu = 0.3, rho = 7850 kg/m^3) Timoshenko shaft 0.6 m x 20 mm in 12 elements
with stiffness-proportional damping beta = 1e-5 s on each shaft element (ROSS
`ShaftElement(beta=...)`, rubsim `add_rayleigh_damping(0, 1e-5)` on the shaft's own K); a
2 kg disk (I_d = 2.5e-3, I_p = 5e-3 kg m^2) at 0.3 m (node 6); bearings 1e7 N/m, 200 N s/m
to ground at both ends. Constant spin 1000 rad/s, disk unbalance m e = 2e-5 kg m at phase 0
(F_x = m e W^2 cos Wt, F_y = m e W^2 sin Wt), zero initial state. No contact: ROSS's own
rub element applies its friction force along the normal-slip direction it assumes, not on
the true contact tangent, so it is not used.

ROSS's time integrators, all through `Rotor.run_time_response(speed, F, t, ...)`:
  * method="default": scipy.signal.lsim on ROSS's state-space model (first-order hold of the
    force samples; exact for a linear system with piecewise-linear force);
  * method="newmark": ROSS's Newmark (gamma = 1/2, beta = 1/4) with Newton iterations, fixed
    step, full model;
  * method="newmark" with model_reduction={"method": "pseudomodal", "num_modes": n}, n the
    number of undamped modes of ROSS's model below 3000 Hz (the cut-off of rubsim's
    reduced bench).
Every run is fixed-step: the step is an input. Each is timed over --span seconds
(default 0.1 s) at each --dt, and its disk displacement at 10 ms and 100 ms is compared
with rubsim's rtol-1e-10 reference from the bench's `PEER rotor_on_bearings` line
(--reference), so that cost can be read against accuracy.

Usage: /tmp/rossenv/bin/python scripts/peers/ross_transient.py --reference PEER_LINES
           [--json OUT] [--span 0.1] [--dt 1e-5 2e-6 1e-6]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import time
import warnings

import numpy as np

SPIN = 1000.0
UNBALANCE = 2e-5
DISK_NODE = 6
CUTOFF = 2 * np.pi * 3000.0


def import_ross():
    """Import ROSS with its import-time chatter (ccp/CoolProp REFPROP notices) on stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        with warnings.catch_warnings(), contextlib.redirect_stdout(sys.stderr):
            warnings.simplefilter("ignore")
            import ross  # noqa: PLC0415
        sys.stdout.flush()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return ross


def build_rotor(rs):
    steel = rs.Material(name="peer_steel", rho=7850.0, E=2.1e11, Poisson=0.3)
    shaft = [
        rs.ShaftElement(L=0.05, idl=0.0, odl=0.02, material=steel, shear_effects=True,
                        rotary_inertia=True, gyroscopic=True, beta=1e-5)
        for _ in range(12)
    ]
    disks = [rs.DiskElement(n=DISK_NODE, m=2.0, Id=2.5e-3, Ip=5.0e-3)]
    bearings = [rs.BearingElement(n=n, kxx=1e7, kyy=1e7, cxx=200.0, cyy=200.0) for n in (0, 12)]
    return rs.Rotor(shaft, disks, bearings)


def read_reference(path):
    """{label: {"10": (x, y), "100": (x, y), "work_10": str, ...}} from PEER lines."""
    out = {}
    with open(path) as handle:
        for line in handle:
            fields = line.split()
            if len(fields) < 3 or fields[:2] != ["PEER", "rotor_on_bearings"]:
                continue
            entry = {}
            rest = " ".join(fields[3:])
            for key in ("10", "100"):
                tag = f"disk_xy_{key}.0ms=" if f"disk_xy_{key}.0ms=" in rest else f"disk_xy_{key}ms="
                value = rest.split(tag)[1].split()[0]
                entry[key] = tuple(float(v) for v in value.split(","))
            entry["line"] = line.strip()
            out[fields[2]] = entry
    return out


def quiet(call):
    """Run `call()` with ROSS's progress prints ("Running direct method") swallowed."""
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return call()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--reference", help="file with the bench's PEER lines")
    parser.add_argument("--json", help="write the results here")
    parser.add_argument("--span", type=float, default=0.1, help="simulated span (s)")
    parser.add_argument("--dt", type=float, nargs="+", default=[1e-5, 2e-6, 1e-6],
                        help="fixed steps (s)")
    args = parser.parse_args()
    rs = import_ross()
    import numba  # noqa: PLC0415
    import scipy  # noqa: PLC0415

    rotor = build_rotor(rs)
    reference = read_reference(args.reference) if args.reference else {}
    exact = reference.get("full_rtol1e-10")
    nd = rotor.number_dof
    ix, iy = nd * DISK_NODE, nd * DISK_NODE + 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from scipy.linalg import eigh  # noqa: PLC0415
        omega2 = eigh(rotor.K(SPIN), rotor.M(SPIN), eigvals_only=True)
    num_modes = int(np.sum(np.sqrt(np.abs(omega2)) <= CUTOFF))
    results = {"ross": rs.__version__, "scipy": scipy.__version__, "numpy": np.__version__,
               "numba": numba.__version__, "python": sys.version.split()[0],
               "ndof": int(rotor.ndof), "pseudomodal_modes": num_modes, "span": args.span,
               "runs": []}
    print(f"ROSS {rs.__version__} (scipy {scipy.__version__}, numpy {np.__version__}, "
          f"numba {numba.__version__}, Python {sys.version.split()[0]}); rotor ndof "
          f"{rotor.ndof} ({rotor.ndof // nd} nodes x {nd}); pseudomodal: {num_modes} modes "
          f"<= 3000 Hz; span {args.span} s")
    variants = (
        ("lsim", {}),
        ("newmark", {"method": "newmark"}),
        ("newmark-pseudomodal", {"method": "newmark",
                                 "model_reduction": {"method": "pseudomodal",
                                                     "num_modes": num_modes}}),
    )
    # Warm-up (untimed): numba compiles ROSS's Newmark kernel on its first call.
    t_warm = np.linspace(0.0, 1e-4, 11)
    for _, kwargs in variants:
        kwargs = {k: (dict(v) if isinstance(v, dict) else v) for k, v in kwargs.items()}
        quiet(lambda: rotor.run_time_response(SPIN, np.zeros((11, rotor.ndof)), t_warm, **kwargs))
    for dt in args.dt:
        size = int(round(args.span / dt)) + 1
        t = np.linspace(0.0, args.span, size)
        force = np.zeros((size, rotor.ndof))
        amplitude = UNBALANCE * SPIN ** 2
        force[:, ix] = amplitude * np.cos(SPIN * t)
        force[:, iy] = amplitude * np.sin(SPIN * t)
        for label, kwargs in variants:
            kwargs = {k: (dict(v) if isinstance(v, dict) else v) for k, v in kwargs.items()}
            if label == "newmark" and args.span / dt > 200000:
                continue  # > 15 s of Python loop per run; the smaller rows show the trend
            start = time.perf_counter()
            response = quiet(lambda: rotor.run_time_response(SPIN, force, t, **kwargs))
            elapsed = time.perf_counter() - start
            yout = response.yout
            entry = {"variant": label, "dt": dt, "steps": size - 1, "seconds": elapsed,
                     "s_per_simulated_s": elapsed / args.span}
            line = (f"{label:20s} dt {dt:.0e} s: {elapsed:8.3f} s for {args.span:g} s "
                    f"({size - 1} steps) = {elapsed / args.span:9.3f} s per simulated second")
            if exact:
                for key, when in (("10", 0.01), ("100", 0.1)):
                    if when > args.span + 1e-12:
                        continue
                    idx = int(round(when / dt))
                    got = complex(yout[idx, ix], yout[idx, iy])
                    ref = complex(*exact[key])
                    err = abs(got - ref) / abs(ref)
                    entry[f"error_disk_{key}ms"] = err
                    line += f"; |Δz_disk|/|z| at {key} ms {err:.1e}"
            print(line, flush=True)
            results["runs"].append(entry)
    if exact:
        for label in ("full", "modal3000Hz", "full_rodas4", "full_bdf"):
            if label in reference:
                for key in ("10", "100"):
                    got = complex(*reference[label][key])
                    ref = complex(*exact[key])
                    results[f"rubsim_{label}_error_disk_{key}ms"] = abs(got - ref) / abs(ref)
        print("rubsim (bench tolerances) |Δz_disk|/|z| vs its rtol-1e-10 run: " + ", ".join(
            f"{k.removeprefix('rubsim_')} {v:.1e}" for k, v in results.items()
            if k.startswith("rubsim_")))
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(results, handle, indent=1)


if __name__ == "__main__":
    main()
