#!/usr/bin/env python3
"""Peer timing: black-case-a (PHYSICS.md §2.1) in scipy solve_ivp, RK45 and LSODA, with the
same model and tolerances as benches/benches/dynamics.rs (k_c = 400, alpha = 1 s/m, tanh
friction v_eps = 1e-3 * Omega R, rtol 1e-8, atol 1e-10), starting on the rigid-contact
rolling orbit at W = RCl * Omega. Prints seconds per simulated time unit per method.

Usage: python3 scripts/peers/scipy_black_case_a.py [end_time]
"""
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

M_R, K_R, C_R = 1.0, 1.0, 0.02
M_S, K_S, C_S = 1.0, 4.0, 0.08
MU, CLEARANCE, RADIUS = 0.3, 1.0, 50.0
K_C, ALPHA = 400.0, 1.0


def rhs_factory(spin):
    slip_scale = 1e-3 * spin * RADIUS
    chi = 1.5 * ALPHA

    def rhs(_t, y):
        xr, yr, xs, ys, vxr, vyr, vxs, vys = y
        dx, dy = xr - xs, yr - ys
        vx, vy = vxr - vxs, vyr - vys
        r = np.hypot(dx, dy)
        fx = fy = 0.0
        if r > CLEARANCE:
            ux, uy = dx / r, dy / r
            tx, ty = -uy, ux
            pen = r - CLEARANCE
            pen_rate = ux * vx + uy * vy
            normal = max(0.0, K_C * pen * (1.0 + chi * pen_rate))
            slip = tx * vx + ty * vy + spin * RADIUS
            ft = -MU * normal * np.tanh(slip / slip_scale)
            fx = -normal * ux + ft * tx
            fy = -normal * uy + ft * ty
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


def main():
    end_time = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    for name, spin in (("whirl", 0.025), ("whip", 0.035)):
        y0 = rolling_state(RADIUS / CLEARANCE * spin)
        for method in ("RK45", "LSODA"):
            start = time.perf_counter()
            sol = solve_ivp(rhs_factory(spin), (0.0, end_time), y0, method=method, rtol=1e-8, atol=1e-10)
            elapsed = time.perf_counter() - start
            print(f"{name:5s} {method:5s} {elapsed / end_time * 1e3:10.3f} ms per time unit "
                  f"(nfev {sol.nfev}, status {sol.status})")


if __name__ == "__main__":
    main()
