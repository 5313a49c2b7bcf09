#!/usr/bin/env python3
"""Reference solutions of the standard stiff problems of
crates/rub-ode/tests/rub_ode/stiff_problems.rs, computed with scipy's Radau IIA (order 5)
and cross-checked with Radau at 1e-12, LSODA at 1e-12 and BDF at 1e-10.

    python3 scripts/peers/stiff_references.py

Prints, per problem, the end state of each method and the largest relative spread
between them (the reference's own uncertainty). The Radau values are the ones pinned in
the test. Then the same problems at the test's tolerances (rtol 1e-6), with scipy's
error measured as the test measures ours (max_i |y_i - ref_i| / (atol + rtol |ref_i|)),
to show what a good implementation of the same methods achieves there.
Measured with scipy 1.17.1.
"""
import numpy as np
from scipy.integrate import solve_ivp


def robertson(t, y):
    return [-0.04 * y[0] + 1e4 * y[1] * y[2],
            0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2,
            3e7 * y[1] ** 2]


def robertson_jac(t, y):
    return [[-0.04, 1e4 * y[2], 1e4 * y[1]],
            [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
            [0.0, 6e7 * y[1], 0.0]]


MU = 1000.0


def van_der_pol(t, y):
    return [y[1], MU * (1 - y[0] ** 2) * y[1] - y[0]]


def van_der_pol_jac(t, y):
    return [[0.0, 1.0], [-2 * MU * y[0] * y[1] - 1, MU * (1 - y[0] ** 2)]]


PROBLEMS = {
    # name: (f, jac, y0, t_end, atol)
    "robertson": (robertson, robertson_jac, [1.0, 0.0, 0.0], 40.0, [1e-17, 1e-21, 1e-17]),
    "van_der_pol_mu_1000": (van_der_pol, van_der_pol_jac, [2.0, 0.0], 3000.0, [1e-14, 1e-14]),
}
# The tolerances of the test: (rtol, atol).
TEST_TOLERANCES = {"robertson": (1e-6, 1e-10), "van_der_pol_mu_1000": (1e-6, 1e-6)}
references = {}

for name, (f, jac, y0, t_end, atol) in PROBLEMS.items():
    ends = {}
    # Radau at 1e-13 is the reference; the others check it (scipy's BDF stops with
    # "step size below spacing" on Van der Pol below rtol 1e-10).
    for method, rtol in [("Radau", 1e-13), ("Radau", 1e-12), ("LSODA", 1e-12), ("BDF", 1e-10)]:
        scale = rtol / 1e-13
        sol = solve_ivp(f, (0.0, t_end), y0, method=method, jac=jac,
                        rtol=rtol, atol=[a * scale for a in atol])
        assert sol.success, (name, method, sol.message)
        ends[f"{method} {rtol:.0e}"] = sol.y[:, -1]
    ref = ends["Radau 1e-13"]
    spread = max(np.max(np.abs(v - ref) / np.abs(ref)) for v in ends.values())
    print(f"{name} at t = {t_end}:")
    for method, value in ends.items():
        print(f"  {method:12s} " + ", ".join(f"{v:.16e}" for v in value))
    print(f"  largest relative spread from Radau: {spread:.2e}")
    references[name] = ref

for name, (f, jac, y0, t_end, _) in PROBLEMS.items():
    rtol, atol = TEST_TOLERANCES[name]
    ref = references[name]
    print(f"{name} at rtol {rtol}, atol {atol}:")
    for method in ["Radau", "BDF", "LSODA"]:
        sol = solve_ivp(f, (0.0, t_end), y0, method=method, jac=jac, rtol=rtol, atol=atol)
        error = np.max(np.abs(sol.y[:, -1] - ref) / (atol + rtol * np.abs(ref)))
        print(f"  {method:6s} steps {sol.t.size - 1:6d}  rhs {sol.nfev:6d}  "
              f"jacobians {sol.njev:4d}  LUs {sol.nlu:5d}  error {error:.3f} x tolerance")
