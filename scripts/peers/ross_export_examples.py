#!/usr/bin/env python3
"""Saves two of ROSS's own example rotors, as a ROSS user gets them, and ROSS's
``run_modal`` output for each, for `rubsim import-ross`'s tests.

``rotor_example_with_damping()`` and ``compressor_example()`` (ross-rotordynamics
2.3.0, or 3.x: the files then get the suffix ``-ross3``) are saved with ``Rotor.save``; for each, ``run_modal(speed, sparse=False)`` at
0 and 1000 rad/s gives every eigenvalue, of which the lateral, underdamped modes are
kept (one of each conjugate pair, ``Im λ > 0``; torsional and axial modes dropped
when most of their eigenvector lies in the z and torsion coordinates; the same filter
as ross_modes.py). Written per speed, lowest first: ``wd = Im λ``, ``wn = |λ|`` and
the damping ratio ``ζ = −Re λ/|λ|``, with 17 significant digits.

Output (committed): tests/data/ross/rotor-example-with-damping.toml,
rotor-example-with-damping-modes.json, compressor-example.toml,
compressor-example-modes.json, and the same four with ``-ross3`` from ROSS 3.0.0.
NOT run in CI; re-mint with (Python 3.11, then Python >= 3.12)
    pip install "ross-rotordynamics==2.3.0" "plotly<6"
    python3 scripts/peers/ross_export_examples.py tests/data/ross
    pip install "ross-rotordynamics>=3,<4"
    python3 scripts/peers/ross_export_examples.py tests/data/ross
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
import warnings
from pathlib import Path

import numpy as np

SPEEDS_RAD_PER_S = [0.0, 1000.0]
N_MODES = 12


def lateral_modes(rotor, speed: float):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        modal = rotor.run_modal(speed=speed, num_modes=2 * N_MODES + 8, sparse=False)
    ndof, nd = rotor.ndof, rotor.number_dof
    lat = np.array([i for i in range(ndof) if i % nd in (0, 1, 3, 4)])
    non = np.array([i for i in range(ndof) if i % nd not in (0, 1, 3, 4)])
    rows = []
    for lam, vec in zip(modal.evalues, modal.evectors.T):
        if lam.imag <= 1e-9 * abs(lam):
            continue
        q = vec[:ndof]
        if np.sum(np.abs(q[lat]) ** 2) <= np.sum(np.abs(q[non]) ** 2):
            continue
        zeta = -lam.real / abs(lam)
        if zeta >= 0.99:
            continue  # overdamped in rubsim's sense (modal.rs OVERDAMPED_RATIO)
        rows.append((float(lam.imag), float(abs(lam)), float(zeta)))
    rows.sort()
    rows = rows[:N_MODES]
    return {
        "speed_rad_per_s": speed,
        "damped_frequency_rad_per_s": [r[0] for r in rows],
        "natural_frequency_rad_per_s": [r[1] for r in rows],
        "damping_ratio": [r[2] for r in rows],
    }


def main() -> int:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/data/ross")
    out.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import ross as rs
    for function, stem in [
        ("rotor_example_with_damping", "rotor-example-with-damping"),
        ("compressor_example", "compressor-example"),
    ]:
        rotor = getattr(rs, function)()
        if rs.__version__.startswith("3."):
            stem = f"{stem}-ross3"
        rotor.save(out / f"{stem}.toml")
        modes = [lateral_modes(rotor, speed) for speed in SPEEDS_RAD_PER_S]
        (out / f"{stem}-modes.json").write_text(
            json.dumps(
                {"ross_version": rs.__version__, "rotor": f"ross.{function}()", "modes": modes},
                indent=2,
            )
            + "\n"
        )
        print(f"wrote {out}/{stem}.toml, {stem}-modes.json (ROSS {rs.__version__})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
