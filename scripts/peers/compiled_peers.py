#!/usr/bin/env python3
"""Compiled peers on black-case-a: numbalsoda's C++ LSODA with a numba RHS, and the table of
scripts/peers/run_compiled_peers.sh (rubsim, diffsol BDF, compiled LSODA under callgrind).

The equations are those of scipy_black_case_a.py (docs/physics.md §2.1; k_c = 400,
alpha = 1 s/m, tanh friction v_eps = 1e-3 Omega R, mu = 0.3), written as a numba cfunc with
the signature numbalsoda's lsoda expects: rhs(t, u, du, p), p = (Omega R, v_eps, counter).

Subcommands:
  lsoda [--count-rhs]     jobs on stdin `label spin rtol atol span y1,...,y8`; prints
                          `RESULT label final=... rhs=...` (rhs counted only with --count-rhs,
                          by a second cfunc that increments p[2]: the counted runs use the
                          plain one). The integration is one call of liblsoda's lsoda_wrapper
                          (callgrind --dump-after=lsoda_wrapper, counters zeroed just before the call).
  table RESULTS COUNTS JOBS RHS
                          the Markdown tables: RESULTS holds every code's RESULT lines,
                          COUNTS `label instructions` lines; errors against scipy DOP853 at
                          rtol 1e-13, atol 1e-15 from the same state.
"""
import math
import sys

import numpy as np

M_R, K_R, C_R = 1.0, 1.0, 0.02
M_S, K_S, C_S = 1.0, 4.0, 0.08
MU, CLEARANCE, RADIUS = 0.3, 1.0, 50.0
K_C, CHI = 400.0, 1.5


def make_lsoda_rhs(count):
    import numba as nb
    from numbalsoda import lsoda_sig

    @nb.cfunc(lsoda_sig)
    def rhs(_t, u, du, p):
        xr, yr, xs, ys, vxr, vyr, vxs, vys = u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7]
        if count:
            p[2] += 1.0
        dx, dy = xr - xs, yr - ys
        r = math.sqrt(dx * dx + dy * dy)
        fx = 0.0
        fy = 0.0
        if r > CLEARANCE:
            vx, vy = vxr - vxs, vyr - vys
            ux, uy = dx / r, dy / r
            normal = K_C * (r - CLEARANCE) * (1.0 + CHI * (ux * vx + uy * vy))
            if normal > 0.0:
                slip = -uy * vx + ux * vy + p[0]
                ft = -MU * normal * math.tanh(slip / p[1])
                fx = -normal * ux - ft * uy
                fy = -normal * uy + ft * ux
        du[0] = vxr
        du[1] = vyr
        du[2] = vxs
        du[3] = vys
        du[4] = (fx - K_R * xr - C_R * vxr) / M_R
        du[5] = (fy - K_R * yr - C_R * vyr) / M_R
        du[6] = (-fx - K_S * xs - C_S * vxs) / M_S
        du[7] = (-fy - K_S * ys - C_S * vys) / M_S
    return rhs


def parse_state(text):
    return np.array([float(v) for v in text.split(",")], dtype=np.float64)


def fmt(values):
    return ",".join(f"{v:.17e}" for v in values)


def run_lsoda(count):
    import ctypes
    import os
    from numbalsoda import lsoda
    rhs = make_lsoda_rhs(count)
    address = rhs.address
    jobs = [line.split() for line in sys.stdin if line.split()]
    # Compile numba's `lsoda` dispatcher before the counted part (a throw-away short run).
    lsoda(address, np.ones(8), np.array([0.0, 1e-3]), data=np.array([1.0, 1.0, 0.0]))
    # Under `valgrind --instr-atstart=no`, start instrumenting only now (the numba import and
    # JIT compilation under full instrumentation take tens of minutes): a one-line C library
    # built by run_compiled_peers.sh issues CALLGRIND_START_INSTRUMENTATION.
    # Before each job the counters are zeroed, so each dump (--dump-after=lsoda_wrapper)
    # holds one numba-to-C call of lsoda_wrapper and its LSODA integration.
    zero = lambda: None  # noqa: E731
    if os.environ.get("CALLGRIND_START_LIB"):
        helper = ctypes.CDLL(os.environ["CALLGRIND_START_LIB"])
        helper.cg_start_instrumentation()
        zero = helper.cg_zero_stats
    for fields in jobs:
        label, spin, rtol, atol, span, state = fields
        spin = float(spin)
        data = np.array([spin * RADIUS, 1e-3 * spin * RADIUS, 0.0])
        t_eval = np.array([0.0, float(span)])
        zero()
        usol, ok = lsoda(address, parse_state(state), t_eval, data=data,
                         rtol=float(rtol), atol=float(atol), mxstep=10_000_000)
        if not ok:
            raise SystemExit(f"lsoda failed on {label}")
        extra = f" rhs={int(data[2])}" if count else ""
        print(f"RESULT {label} final={fmt(usol[-1])}{extra}", flush=True)


def read_results(path):
    out = {}
    with open(path) as handle:
        for line in handle:
            fields = line.split()
            if len(fields) < 3 or fields[0] != "RESULT":
                continue
            entry = {}
            for field in fields[2:]:
                key, _, value = field.partition("=")
                entry[key] = [float(v) for v in value.split(",")] if key == "final" else value
            out.setdefault(fields[1], {}).update(entry)
    return out


def table(results_path, counts_path, jobs_path, rhs_path):
    from scipy.integrate import solve_ivp
    sys.path.insert(0, __file__.rsplit("/", 1)[0])
    from scipy_black_case_a import rhs_factory

    results = read_results(results_path)
    counts = {}
    with open(counts_path) as handle:
        for line in handle:
            label, value = line.split()
            counts[label] = float(value)
    jobs = {}
    with open(jobs_path) as handle:
        for line in handle:
            label, spin, rtol, atol, span, state = line.split()
            jobs[label] = (float(spin), float(rtol), float(atol), float(span), parse_state(state))
    references = {}

    def reference(spin, span, state):
        key = (spin, span, tuple(state))
        if key not in references:
            sol = solve_ivp(rhs_factory(spin), (0.0, span), state, method="DOP853",
                            rtol=1e-13, atol=1e-15)
            references[key] = sol.y[:, -1]
        return references[key]

    def error(label):
        spin, _, _, span, state = jobs[label]
        final, exact = np.array(results[label]["final"]), reference(spin, span, state)
        d, d_ref = complex(final[0] - final[2], final[1] - final[3]), complex(exact[0] - exact[2], exact[1] - exact[3])
        return abs(d - d_ref) / abs(d_ref)

    # label = regime/code/rtol/span
    rows = {}
    for label in jobs:
        regime, code, rtol, span = label.split("/")
        rows.setdefault((regime, code, rtol), {})[span] = label
    print("| regime | code | rtol (atol = rtol/100) | instructions, first unit | instructions per settled unit (units 1–20) "
          "| error after 20 units | work, first unit | work, 20 units |")
    print("|:--|:--|--:|--:|--:|--:|:--|:--|")
    summary = {}
    for (regime, code, rtol), spans in sorted(rows.items(), key=lambda kv: (kv[0][0] != "whirl", kv[0][1], -float(kv[0][2]))):
        one, twenty = spans["1"], spans["20"]
        first = counts[one]
        settled = (counts[twenty] - counts[one]) / 19.0
        err = error(twenty)
        summary.setdefault(regime, {}).setdefault(code, []).append((float(rtol), settled, err))

        def work(label):
            r = results[label]
            return " ".join(f"{k} {v}" for k, v in r.items() if k != "final")
        print(f"| {regime} | {code} | {float(rtol):.0e} | {first / 1e3:.0f} k | {settled / 1e3:.1f} k | {err:.1e} "
              f"| {work(one)} | {work(twenty)} |")
    print("\nAt equal accuracy (log-log interpolation of instructions per settled unit against the error "
          "after 20 units, at rubsim BDF's error for each of its tolerances; ratio = peer / rubsim BDF):\n")
    peers = [c for c in ("diffsol-bdf", "lsoda") if any(c in summary[r] for r in summary)]
    print("| regime | rubsim bdf rtol | its error | rubsim bdf instr./unit | "
          + " | ".join(f"{p} instr./unit at that error | {p} / rubsim" for p in peers) + " |")
    print("|:--|--:|--:|--:|" + "--:|--:|" * len(peers))
    for regime in summary:
        for rtol, own, err in sorted(summary[regime].get("rubsim-bdf", []), reverse=True):
            cells = []
            for peer in peers:
                points = sorted((math.log(e), math.log(i)) for _, i, e in summary[regime].get(peer, []) if e > 0)
                value = interpolate(points, math.log(err))
                cells.append("—" if value is None else f"{math.exp(value) / 1e3:.1f} k | {math.exp(value) / own:.2f}×")
            print(f"| {regime} | {rtol:.0e} | {err:.1e} | {own / 1e3:.1f} k | " + " | ".join(cells) + " |")
    print("\nOne RHS at the settled whirl state (instructions of 10 000 calls / 10 000):\n")
    with open(rhs_path) as handle:
        for line in handle:
            print(f"- {line.strip()}")


def interpolate(points, x):
    """Piecewise-linear y(x) through sorted (x, y); None outside the measured range."""
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x0 <= x <= x1 and x1 > x0:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return None


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == "lsoda":
        run_lsoda("--count-rhs" in sys.argv[2:])
    elif len(sys.argv) == 6 and sys.argv[1] == "table":
        table(*sys.argv[2:6])
    else:
        print(__doc__, file=sys.stderr)
        raise SystemExit(2)


if __name__ == "__main__":
    main()
