#!/usr/bin/env python3
"""Writes the ROSS reference rotors that `rubsim import-ross` is tested on.

Builds, in ROSS (ross-rotordynamics 2.3.0), a stepped hollow/solid Timoshenko shaft
with two disks, two bearings (one with a two-point speed-dependent
table) and an anisotropic seal, saves it with ``Rotor.save`` and records ROSS's own
damped lateral natural frequencies (|Im λ| of ``run_modal``, axial and
torsional modes filtered out as in ross_modes.py) at two speeds. Also saves a rotor
holding an element rubsim cannot represent (a magnetic bearing), for the refusal test.

Output (committed): tests/data/ross/stepped-rotor.toml, stepped-rotor-modes.json,
magnetic-bearing-rotor.toml. NOT run in CI; re-mint with
    pip install "ross-rotordynamics==2.3.0" "plotly<6"
    python3 scripts/peers/ross_export_rotor.py tests/data/ross
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ross_modes import ross_modes  # noqa: E402  (the lateral-mode filter of the modal peer)

SPEEDS_RAD_PER_S = [0.0, 300.0]
N_MODES = 8


def build(rs):
    steel = rs.Material(name="steel", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = []
    # 0.1 m hollow ends, a solid 0.3 m middle: 2 + 6 + 2 elements (0.05 m each).
    for i in range(10):
        hollow = i < 2 or i >= 8
        shaft.append(
            rs.ShaftElement(
                L=0.05,
                idl=0.012 if hollow else 0.0,
                odl=0.03 if hollow else 0.04,
                material=steel,
                shear_effects=True,
                rotary_inertia=True,
                gyroscopic=True,
                shear_method_calc="cowper",
            )
        )
    disks = [
        rs.DiskElement(n=4, m=4.0, Id=0.012, Ip=0.022, tag="disk A"),
        rs.DiskElement(n=7, m=2.5, Id=0.006, Ip=0.011, tag="disk B"),
    ]
    bearings = [
        rs.BearingElement(n=0, kxx=[2.0e7, 3.0e7], cxx=[300.0, 200.0], frequency=[0.0, 600.0], tag="bearing L"),
        rs.BearingElement(n=10, kxx=2.5e7, cxx=250.0, tag="bearing R"),
        rs.SealElement(n=2, kxx=2.0e6, kyy=3.0e6, cxx=50.0, cyy=80.0, tag="seal"),
    ]
    return rs.Rotor(shaft, disks, bearings)


def main() -> int:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/data/ross")
    out.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):  # ROSS's REFPROP banner
        import ross as rs
    rotor = build(rs)
    rotor.save(out / "stepped-rotor.toml")
    modes = []
    for speed in SPEEDS_RAD_PER_S:
        forward, backward, _, _ = ross_modes(rotor, speed, N_MODES)
        wd = sorted(float(w) for w in np.concatenate([forward, backward]) if np.isfinite(w))[:N_MODES]
        modes.append({"speed_rad_per_s": speed, "damped_natural_frequencies_rad_per_s": wd})
    (out / "stepped-rotor-modes.json").write_text(
        json.dumps({"ross_version": rs.__version__, "rotor": "stepped-rotor.toml", "modes": modes}, indent=2) + "\n"
    )
    steel = rs.Material(name="steel", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rs.ShaftElement(L=0.1, idl=0.0, odl=0.03, material=steel) for _ in range(4)]
    magnetic = rs.MagneticBearingElement(
        n=0, g0=1e-3, i0=1.0, ag=1e-4, nw=200, alpha=0.392, kp_pid=1.0, kd_pid=1.0, k_amp=1.0, k_sense=1.0, tag="amb"
    )
    rs.Rotor(shaft, [], [magnetic, rs.BearingElement(n=4, kxx=1e7, cxx=0)]).save(out / "magnetic-bearing-rotor.toml")
    print(f"wrote {out}/stepped-rotor.toml, stepped-rotor-modes.json, magnetic-bearing-rotor.toml (ROSS {rs.__version__})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
