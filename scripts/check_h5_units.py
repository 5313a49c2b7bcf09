#!/usr/bin/env python3
"""Checks, with h5py, that a rubsim output file carries its provenance on the root and a
`units` attribute on every dataset, and that the group named by the command exists.
Usage: check_h5_units.py FILE COMMAND. Used by crates/rubsim/tests/rubsim/cli.rs."""
import sys

import h5py

path, command = sys.argv[1], sys.argv[2]
with h5py.File(path, "r") as f:
    for key in ("rubsim_version", "command_line", "command", "case_name", "resolved_config_toml", "source_config_toml"):
        assert key in f.attrs, f"root attribute {key} missing"
    assert f.attrs["command"] == command, f.attrs["command"]
    assert command in f, f"group /{command} missing"
    missing = []
    count = 0

    def visit(name, obj):
        global count
        if isinstance(obj, h5py.Dataset):
            count += 1
            if "units" not in obj.attrs:
                missing.append(name)

    f.visititems(visit)
    assert not missing, f"datasets without units: {missing[:10]}"
    assert count > 0, "no datasets"
print(f"h5py: {path}: {count} datasets, all with units")
