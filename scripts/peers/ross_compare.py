#!/usr/bin/env python3
"""Compares rubsim's rotor-alone modes with ROSS's ``run_modal`` for a ROSS rotor file.

For each speed: ROSS loads the file (``Rotor.load``) and solves every eigenvalue
(``run_modal(speed, sparse=False)``); rubsim imports the file at that speed
(``rubsim import-ross --speed-rad-per-s``, so speed-dependent bearings and seals are
evaluated as ROSS evaluates them), fills the template with its representative stator
and contact (they do not enter the rotor-alone model) and runs ``rubsim modes`` at that
spin. Both lists are then filtered the same way (docs/ross.md, "Comparing with ROSS"):

* ROSS: one of each conjugate pair (``Im λ > 0``); torsional and axial modes dropped
  (most of the eigenvector in the z and torsion coordinates: ROSS lists, e.g., a
  torsional mode of ``rotor_example_with_damping`` among the lateral ones); overdamped
  modes (``ζ ≥ 0.99``) dropped.
* rubsim: the non-oscillatory modes (``direction = 0``: rigid-body and overdamped
  roots, which rubsim lists first) dropped.

and compared lowest first: damped frequency ``Im λ`` (relative) and damping ratio ``ζ``
(absolute). Exit status 0 if the first ``--modes`` agree within ``--rtol`` and
``--ztol`` at every speed, 1 if not, 2 on a usage error.

NOT run in CI. Needs ROSS, h5py and a built rubsim:
    # ROSS 2.3 (Python 3.11):  pip install "ross-rotordynamics==2.3.0" "plotly<6" h5py
    # ROSS 3.x (Python >= 3.12): pip install "ross-rotordynamics>=3,<4" h5py
    cargo build --release -p rubsim
    python3 scripts/peers/ross_compare.py tests/data/ross/compressor-example.toml \\
        --speeds 0 1000
"""

from __future__ import annotations

import argparse
import contextlib
import io
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
TEMPLATE_BEGIN = "# >>> TO FILL IN: stator and contacts"
TEMPLATE_END = "# <<< END OF TO FILL IN"
OVERDAMPED = 0.99  # rubsim's OVERDAMPED_RATIO (crates/rub-model/src/modal.rs)


def ross_modes(path: Path, speed: float, count: int) -> list[tuple[float, float]]:
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import ross as rs

        rotor = rs.Rotor.load(str(path))
        modal = rotor.run_modal(speed=speed, num_modes=2 * count + 8, sparse=False)
    ndof, nd = rotor.ndof, rotor.number_dof
    lateral = np.array([i for i in range(ndof) if i % nd in (0, 1, 3, 4)])
    other = np.array([i for i in range(ndof) if i % nd not in (0, 1, 3, 4)])
    rows = []
    for lam, vector in zip(modal.evalues, modal.evectors.T):
        if lam.imag <= 1e-9 * abs(lam):
            continue
        q = vector[:ndof]
        if np.sum(np.abs(q[lateral]) ** 2) <= np.sum(np.abs(q[other]) ** 2):
            continue
        zeta = -lam.real / abs(lam)
        if zeta >= OVERDAMPED:
            continue
        rows.append((float(lam.imag), float(zeta)))
    return sorted(rows)


def uncomment_template(text: str) -> str:
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith(TEMPLATE_BEGIN):
            inside = True
        elif line.startswith(TEMPLATE_END):
            inside = False
        elif inside:
            rest = line[2:] if line.startswith("# ") else line.lstrip("#")
            if rest.startswith("[") or " = " in rest:
                out.append(rest)
                continue
        out.append(line)
    return "\n".join(out) + "\n"


def rubsim_modes(rubsim: str, path: Path, speed: float, work: Path) -> list[tuple[float, float]]:
    import h5py

    case = work / f"case-{speed:g}.toml"
    subprocess.run(
        [rubsim, "import-ross", str(path), "-o", str(case), "--force",
         "--speed-rad-per-s", repr(speed)],
        check=True, capture_output=True,
    )
    text = uncomment_template(case.read_text())
    text += f"\n[modes]\nspin_min_rad_per_s = {speed!r}\nspin_max_rad_per_s = {speed + 1.0!r}\n"
    text += "spin_points = 2\n"
    case.write_text(text)
    output = work / f"modes-{speed:g}.h5"
    subprocess.run(
        [rubsim, "modes", str(case), "-o", str(output), "--force", "--no-figure"],
        check=True, capture_output=True,
    )
    with h5py.File(output) as f:
        real = f["modes/rotor/eigenvalue_real"][0]
        imag = f["modes/rotor/eigenvalue_imag"][0]
        direction = f["modes/rotor/direction"][0]
    rows = []
    for re, im, d in zip(real, imag, direction):
        if not np.isfinite(re) or d == 0 or im <= 0:
            continue
        lam = complex(re, im)
        rows.append((abs(im), -re / abs(lam)))
    return sorted(rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("rotor", type=Path, help="a file saved by ROSS's Rotor.save")
    parser.add_argument("--speeds", type=float, nargs="+", default=[0.0, 1000.0])
    parser.add_argument("--modes", type=int, default=6)
    parser.add_argument("--rtol", type=float, default=1e-6)
    parser.add_argument("--ztol", type=float, default=1e-6)
    parser.add_argument("--rubsim", default=str(REPO / "target/release/rubsim"))
    args = parser.parse_args()
    if not args.rotor.is_file():
        print(f"{args.rotor}: no such file", file=sys.stderr)
        return 2
    worst = (0.0, 0.0)
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for speed in args.speeds:
            ours = rubsim_modes(args.rubsim, args.rotor, speed, Path(tmp))
            theirs = ross_modes(args.rotor, speed, args.modes)
            print(f"speed {speed:g} rad/s")
            print("  mode   ROSS ω_d (rad/s)   rubsim ω_d        rel. diff    ROSS ζ       rubsim ζ     abs. diff")
            for k in range(min(args.modes, len(ours), len(theirs))):
                (w_r, z_r), (w_o, z_o) = theirs[k], ours[k]
                dw, dz = w_o / w_r - 1.0, z_o - z_r
                worst = (max(worst[0], abs(dw)), max(worst[1], abs(dz)))
                ok &= abs(dw) <= args.rtol and abs(dz) <= args.ztol
                print(f"  {k:4d}   {w_r:16.9g}   {w_o:16.9g}   {dw:10.2e}   {z_r:10.6g}   {z_o:10.6g}   {dz:10.2e}")
    print(f"largest |Δω_d/ω_d| = {worst[0]:.2e}, |Δζ| = {worst[1]:.2e}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
