#!/usr/bin/env python3
"""Prints SciPy's ``UnivariateSpline(frequency, values)`` at 0, 500, 1000 and 1500 rad/s
for every bearing and seal coefficient table of four or more points in a ROSS rotor
file: the references of ``crates/rub-config/src/ross_spline.rs``'s tests (ROSS
evaluates such tables with this spline, bearing_seal_element.py ``_process_coefficient``).

One line per table: ``<table>.<coefficient> m <frequency…> <values…> <s(0)> <s(500)>
<s(1000)> <s(1500)> <number of knots>``. NOT run in CI; needs only numpy and scipy:
    pip install numpy scipy
    python3 scripts/peers/ross_spline_reference.py tests/data/ross/compressor-example.toml
"""

from __future__ import annotations

import sys
import tomllib

from scipy.interpolate import UnivariateSpline

SPEEDS = (0.0, 500.0, 1000.0, 1500.0)


def main() -> int:
    with open(sys.argv[1], "rb") as handle:
        rotor = tomllib.load(handle)
    for key, table in rotor.items():
        if not isinstance(table, dict) or not isinstance(table.get("frequency"), list):
            continue
        frequency = table["frequency"]
        if len(frequency) < 4:
            continue
        for name in ["kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"]:
            values = table.get(name)
            if not isinstance(values, list) or len(set(values)) == 1:
                continue
            spline = UnivariateSpline(frequency, values)
            reference = [float(spline(speed)) for speed in SPEEDS]
            fields = [f"{key.replace(' ', '_')}.{name}", str(len(frequency))]
            fields += [repr(float(v)) for v in frequency + values + reference]
            fields.append(str(len(spline.get_knots()) + 6))
            print(" ".join(fields))
    return 0


if __name__ == "__main__":
    sys.exit(main())
