#!/usr/bin/env python3
"""Peer timing: black-case-a (physics.md §2.1) in scipy solve_ivp, RK45, LSODA and BDF, on the
same model, contact law and tolerances as benches/benches/dynamics.rs.

Model (nondimensional): m_r = 1, k_r = 1, c_r = 0.02; m_s = 1, k_s = 4, c_s = 0.08;
mu = 0.3, C = 1, R = 50. Contact (physics.md §3, rub-dynamics src/contact.rs): with
d = z_r - z_s, u = d/|d|, delta = |d| - C, delta_dot = u . d_dot,
N = max(0, k_c delta (1 + chi delta_dot)), k_c = 400, chi = 3 alpha / 2 with alpha = 1 s/m;
friction F_t = -mu N tanh(v / v_eps) along i u, slip v = Im(d_dot conj(u)) + Omega R,
v_eps = 1e-3 Omega R. Tolerances rtol 1e-8, atol 1e-10 (the bench's DP5 settings).

Like for like: given the bench's `PEER black_case_a ...` lines (--reference), each run
starts from the same settled state the Rust bench integrates from (after 400 time units
from the rigid-contact rolling orbit), and the final states after 1 and 20 time units and
the mean instantaneous precession Im(d_dot/d) over the 20 units are compared with rubsim's.
Without --reference it starts on the rigid-contact rolling orbit at W = RCl * Omega and
checks nothing.

Timing: the 1-unit span (the bench's span) is repeated --repeat times and the median
taken; the 20-unit span is timed once. Both are reported per simulated time unit. The
right-hand side is plain Python on floats (math module), the fastest form for an 8-state
system in CPython; scipy's own per-step overhead dominates anyway.

Usage: python3 scripts/peers/scipy_black_case_a.py [--reference PEER_LINES] [--json OUT]
           [--span 20] [--repeat 5]
"""
import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

M_R, K_R, C_R = 1.0, 1.0, 0.02
M_S, K_S, C_S = 1.0, 4.0, 0.08
MU, CLEARANCE, RADIUS = 0.3, 1.0, 50.0
K_C, ALPHA = 400.0, 1.0
RTOL, ATOL = 1e-8, 1e-10
CASES = (("whirl", 0.025), ("whip", 0.035))
# (label, solve_ivp method, rtol, atol): the bench's tolerances, and LSODA once more at
# 100x tighter tolerances, to show its cost at an accuracy closer to rubsim's; scipy's BDF
# is the same algorithm as rubsim's `Method::Bdf` (finite-difference Jacobian in scipy).
METHODS = (("RK45", "RK45", RTOL, ATOL), ("LSODA", "LSODA", RTOL, ATOL),
           ("LSODA-tight", "LSODA", 1e-2 * RTOL, 1e-2 * ATOL), ("BDF", "BDF", RTOL, ATOL))
# Reference for the error columns: DOP853 at rtol 1e-13, atol 1e-15 (untimed).
REFERENCE = ("DOP853", 1e-13, 1e-15)


def rhs_factory(spin):
    slip_scale = 1e-3 * spin * RADIUS
    chi = 1.5 * ALPHA
    surface_speed = spin * RADIUS
    tanh, sqrt = math.tanh, math.sqrt

    def rhs(_t, y):
        xr, yr, xs, ys, vxr, vyr, vxs, vys = y
        dx, dy = xr - xs, yr - ys
        r = sqrt(dx * dx + dy * dy)
        fx = fy = 0.0
        if r > CLEARANCE:
            vx, vy = vxr - vxs, vyr - vys
            ux, uy = dx / r, dy / r
            pen = r - CLEARANCE
            pen_rate = ux * vx + uy * vy
            normal = K_C * pen * (1.0 + chi * pen_rate)
            if normal > 0.0:
                # tangent t = i u = (-uy, ux); slip v = t . d_dot + Omega R
                slip = -uy * vx + ux * vy + surface_speed
                ft = -MU * normal * tanh(slip / slip_scale)
                fx = -normal * ux - ft * uy
                fy = -normal * uy + ft * ux
        return [vxr, vyr, vxs, vys,
                (fx - K_R * xr - C_R * vxr) / M_R, (fy - K_R * yr - C_R * vyr) / M_R,
                (-fx - K_S * xs - C_S * vxs) / M_S, (-fy - K_S * ys - C_S * vys) / M_S]
    return rhs


def rolling_state(w):
    om = -w
    d_r = K_R - M_R * om * om + 1j * C_R * om
    d_s = K_S - M_S * om * om + 1j * C_S * om
    z_r = CLEARANCE * d_s / (d_r + d_s)
    z_s = -CLEARANCE * d_r / (d_r + d_s)
    v_r, v_s = 1j * om * z_r, 1j * om * z_s
    return [z_r.real, z_r.imag, z_s.real, z_s.imag, v_r.real, v_r.imag, v_s.real, v_s.imag]


def read_reference(path):
    """{case: {initial, after_1, after_20, mean_precession_20, work}} from PEER lines."""
    out = {}
    with open(path) as handle:
        for line in handle:
            fields = line.split()
            if len(fields) < 3 or fields[0] != "PEER" or fields[1] != "black_case_a":
                continue
            entry = {"work": {}}
            for field in fields[3:]:
                key, _, value = field.partition("=")
                if key in ("initial", "after_1", "after_20"):
                    entry[key] = [float(v) for v in value.split(",")]
                elif key == "mean_precession_20":
                    entry[key] = float(value)
                else:
                    entry["work"][key] = value
            out[fields[2]] = entry
    return out


def contact_offset(state):
    return complex(state[0] - state[2], state[1] - state[3])


def compare(state, reference):
    """|d - d_ref| / |d_ref| (contact displacement) and max |y - y_ref| over the state."""
    d, d_ref = contact_offset(state), contact_offset(reference)
    return abs(d - d_ref) / abs(d_ref), max(abs(a - b) for a, b in zip(state, reference))


def mean_precession(rhs, y0, end_time, method, rtol, atol):
    """Mean Im(d_dot/d) over [0, end_time] at samples every 0.01 (as the bench's Recorder)."""
    t_eval = np.linspace(0.0, end_time, int(round(end_time / 0.01)) + 1)
    sol = solve_ivp(rhs, (0.0, end_time), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval)
    x, y = sol.y[0] - sol.y[2], sol.y[1] - sol.y[3]
    vx, vy = sol.y[4] - sol.y[6], sol.y[5] - sol.y[7]
    return float(np.mean((x * vy - y * vx) / (x * x + y * y)))


def run(rhs, y0, end_time, method, rtol, atol):
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, end_time), y0, method=method, rtol=rtol, atol=atol)
    elapsed = time.perf_counter() - start
    return elapsed, sol


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--reference", help="file with the bench's PEER lines")
    parser.add_argument("--json", help="write the results here")
    parser.add_argument("--span", type=float, default=20.0, help="long span (time units)")
    parser.add_argument("--repeat", type=int, default=5, help="repeats of the 1-unit span")
    args = parser.parse_args()
    reference = read_reference(args.reference) if args.reference else {}
    results = {"scipy": scipy.__version__, "numpy": np.__version__,
               "python": sys.version.split()[0], "rtol": RTOL, "atol": ATOL, "cases": {}}
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}; "
          f"rtol {RTOL}, atol {ATOL}")
    for name, spin in CASES:
        rhs = rhs_factory(spin)
        ref = reference.get(name)
        y0 = ref["initial"] if ref else rolling_state(RADIUS / CLEARANCE * spin)
        case = {}
        exact_1 = run(rhs, y0, 1.0, *REFERENCE)[1].y[:, -1]
        exact_long = run(rhs, y0, args.span, *REFERENCE)[1].y[:, -1]
        if ref:
            case["rubsim_error_d_after_1"] = compare(ref["after_1"], exact_1)[0]
            if abs(args.span - 20.0) < 1e-12:
                case["rubsim_error_d_after_20"] = compare(ref["after_20"], exact_long)[0]
                print(f"{name:5s} rubsim (bench run) error |Δd|/|d| vs DOP853 rtol 1e-13: "
                      f"{case['rubsim_error_d_after_1']:.1e} after 1, "
                      f"{case['rubsim_error_d_after_20']:.1e} after 20")
        # The same unit and span integrated by rubsim's RODAS4 and BDF (PEER ... {name}_rodas4,
        # PEER ... {name}_bdf).
        for solver in ("rodas4", "bdf"):
            ref_other = reference.get(f"{name}_{solver}")
            if ref_other and abs(args.span - 20.0) < 1e-12:
                case[f"rubsim_{solver}_error_d_after_1"] = compare(ref_other["after_1"], exact_1)[0]
                case[f"rubsim_{solver}_error_d_after_20"] = compare(ref_other["after_20"], exact_long)[0]
                print(f"{name:5s} rubsim {solver} error |Δd|/|d| vs DOP853 rtol 1e-13: "
                      f"{case[f'rubsim_{solver}_error_d_after_1']:.1e} after 1, "
                      f"{case[f'rubsim_{solver}_error_d_after_20']:.1e} after 20")
        for label, method, rtol, atol in METHODS:
            one_unit = []
            for _ in range(args.repeat):
                elapsed, sol_one = run(rhs, y0, 1.0, method, rtol, atol)
                one_unit.append(elapsed)
            elapsed_long, sol_long = run(rhs, y0, args.span, method, rtol, atol)
            entry = {
                "method": method, "rtol": rtol, "atol": atol,
                "error_d_after_1": compare(sol_one.y[:, -1], exact_1)[0],
                "error_d_long": compare(sol_long.y[:, -1], exact_long)[0],
                "ms_per_unit_1": statistics.median(one_unit) * 1e3,
                "ms_per_unit_1_min": min(one_unit) * 1e3,
                "ms_per_unit_long": elapsed_long / args.span * 1e3,
                "span_long": args.span,
                "nfev_1": int(sol_one.nfev), "njev_1": int(sol_one.njev),
                "steps_1": int(sol_one.t.size - 1),
                "nfev_long": int(sol_long.nfev), "steps_long": int(sol_long.t.size - 1),
                "status": int(sol_long.status),
            }
            line = (f"{name:5s} {label:11s} rtol {rtol:.0e} {entry['ms_per_unit_1']:9.3f} ms/unit (1-unit span, "
                    f"median of {args.repeat}; {entry['steps_1']} steps, nfev {entry['nfev_1']}), "
                    f"{entry['ms_per_unit_long']:9.3f} ms/unit ({args.span:g}-unit span, "
                    f"nfev {entry['nfev_long']}, status {entry['status']})"
                    f"\n      error |Δd|/|d| vs DOP853 rtol 1e-13: {entry['error_d_after_1']:.1e} "
                    f"after 1, {entry['error_d_long']:.1e} after {args.span:g}")
            if ref:
                rel1, abs1 = compare(sol_one.y[:, -1], ref["after_1"])
                entry["rel_diff_d_after_1"], entry["max_abs_diff_after_1"] = rel1, abs1
                if abs(args.span - 20.0) < 1e-12:
                    rel20, abs20 = compare(sol_long.y[:, -1], ref["after_20"])
                    entry["rel_diff_d_after_20"], entry["max_abs_diff_after_20"] = rel20, abs20
                    line += f"\n      vs rubsim: |Δd|/|d| {rel1:.1e} after 1, {rel20:.1e} after 20"
                    omega = mean_precession(rhs, y0, 20.0, method, rtol, atol)
                    entry["mean_precession_20"] = omega
                    entry["rel_diff_mean_precession_20"] = (
                        omega / ref["mean_precession_20"] - 1.0)
                    line += (f"; mean precession {omega:.9f} vs rubsim "
                             f"{ref['mean_precession_20']:.9f} "
                             f"(rel. diff. {entry['rel_diff_mean_precession_20']:+.1e})")
                else:
                    line += f"\n      vs rubsim: |Δd|/|d| {rel1:.1e} after 1"
            print(line, flush=True)
            case[label] = entry
        results["cases"][name] = case
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(results, handle, indent=1)


if __name__ == "__main__":
    main()
