#!/usr/bin/env python3
"""Reads a `rubsim modes` file of the default case (black-case-a) with h5py, the
client our users use, and checks values, units and provenance. Exit 0 when all
checks pass; an assertion message otherwise. Used by crates/rubsim/tests/rubsim/cli.rs."""
import math
import sys

import h5py
import numpy as np

path = sys.argv[1]
with h5py.File(path, "r") as f:
    for key in ("rubsim_version", "command_line", "resolved_config_toml", "source_config_toml", "case_name"):
        assert key in f.attrs, f"root attribute {key} missing"
    assert f.attrs["case_name"] == "black-case-a", f.attrs["case_name"]
    assert "schema_version = 1" in f.attrs["resolved_config_toml"]
    spin = f["modes/spin"]
    assert spin.attrs["units"] == "rad/s", spin.attrs["units"]
    assert spin.shape == (26,) and abs(spin[-1] - 0.05) < 1e-15, spin[:]
    # Every dataset carries a unit.
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            assert "units" in obj.attrs, f"{name} has no units attribute"
    f.visititems(visit)
    pinned = f["modes/pinned/forward_frequency"]
    assert pinned.attrs["units"] == "rad/s"
    # Pinned system: m = 2, k = 5, c = 0.1: damped frequency sqrt(2.5) sqrt(1 - zeta^2).
    zeta = 0.1 / (2 * math.sqrt(10.0))
    expected = math.sqrt(2.5) * math.sqrt(1 - zeta**2)
    assert np.allclose(pinned[:, 0], expected, rtol=1e-12), (pinned[:, 0], expected)
    natural = f["modes/pinned/forward_natural_frequency"][:, 0]
    assert np.allclose(natural, math.sqrt(2.5), rtol=1e-12), natural
    assert np.allclose(f["modes/pinned/forward_damping_ratio"][:, 0], zeta, rtol=1e-10)
    rotor = f["modes/rotor/backward_frequency"][:, 0]
    assert np.allclose(rotor, math.sqrt(1 - 0.01**2), rtol=1e-12), rotor
    names = [n.decode() if isinstance(n, bytes) else n for n in f["modes/contact_names"][:]]
    assert names == ["contact"], names
print("h5py checks passed:", path)
