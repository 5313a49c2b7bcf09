#!/usr/bin/env python3
"""Peer check of rubsim's rotor-alone modes against ROSS (ross-rotordynamics 2.3.0).

Builds the rotor of a rubsim config (by default configs/peer-ross-rotor.toml) in
ROSS, runs ROSS's modal analysis at exactly the spins rubsim used (read from the
rubsim HDF5 file), splits the ROSS lateral modes into forward and backward whirl,
and prints a side-by-side table of natural frequencies with relative differences.

Exit status: 0 if the first --check-modes forward and backward frequencies agree
within --rtol at every spin, 1 if any does not, 2 on a usage or input error.

NOT run in CI. Needs Python 3.11 with ``pip install "ross-rotordynamics==2.3.0"
"plotly<6" h5py``. See scripts/peers/README.md and docs/validation.md.

Usage (from the repository root):
    python3 scripts/peers/ross_modes.py /tmp/peer.h5
    python3 scripts/peers/ross_modes.py --run        # runs `rubsim modes` via cargo first
    python3 scripts/peers/ross_modes.py --sensitivity /tmp/peer.h5

Whirl direction of a ROSS mode: with node translations x(t) = Re(X e^{iωt}),
y(t) = Re(Y e^{iωt}) (ω > 0), the complex displacement x + iy has forward
amplitude (X + iY)/2 and backward amplitude (X − iY)/2; the mode is forward if
Σ|X + iY|² > Σ|X − iY|² over the nodes. This is the same split rubsim uses for
real shapes (rub-model/src/modal.rs). Modes that ROSS reports as an exactly
degenerate pair (at zero spin every lateral frequency is double) are one forward
and one backward mode of the same frequency, whatever the shapes the eigensolver
returned; they are assigned one to each direction.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import subprocess
import sys
import tempfile
import tomllib
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
DEFAULT_CONFIG = REPO / "configs" / "peer-ross-rotor.toml"
ROSS_VERSION = "2.3.0"

# Default pass/fail tolerance on |f_rubsim/f_ROSS − 1|. Both codes discretise the
# shaft with the same element (Timoshenko stiffness and translational mass of
# Friedman & Kosmatka, Nelson rotary and gyroscopic matrices, Cowper κ), so the two
# models are the same matrices and any difference is eigensolver round-off. Both
# solve a first-order state-space problem, whose error on a small eigenvalue is up
# to ~ eps·‖A‖/|λ| ~ 1e-7 relative for the first mode here (measured: 2.2e-9, on
# rubsim's side; see docs/validation.md). The smallest modelling difference we
# would want to catch, as measured with --sensitivity, is ~9e-5 (rotary inertia of
# the shaft dropped, mode 1); the shear-coefficient choice (Hutchinson instead of
# Cowper) is 2.7e-4. 1e-5 sits between the two with a margin of ~10 on either side.
DEFAULT_RTOL = 1e-5
DEFAULT_CHECK_MODES = 4
DEGENERATE_RTOL = 1e-6


def fail_input(message: str) -> "NoReturn":  # noqa: F821
    print(f"ross_modes.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def import_ross():
    """Import ROSS with its import-time chatter (ccp/CoolProp REFPROP notices) sent
    to stderr, so that stdout carries only the table."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        with warnings.catch_warnings(), contextlib.redirect_stdout(sys.stderr):
            warnings.simplefilter("ignore")
            import ross  # noqa: PLC0415
        sys.stdout.flush()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return ross


# --------------------------------------------------------------------------- config


def pair(table: dict, path: str, iso: str, x: str, y: str, required: bool) -> tuple[float, float]:
    if iso in table:
        return float(table[iso]), float(table[iso])
    if x in table and y in table:
        return float(table[x]), float(table[y])
    if required:
        fail_input(f"{path}: give {iso}, or both {x} and {y}")
    return 0.0, 0.0


def rotor_from_config(config: Path):
    """The rotor of a rubsim config as plain numbers (SI): element list, disks and
    supports at node indices. Only what this peer check models is accepted."""
    try:
        doc = tomllib.loads(config.read_text())
    except (OSError, tomllib.TOMLDecodeError) as err:
        fail_input(f"{config}: {err}")
    rotor = doc.get("rotor", {})
    shaft = rotor.get("shaft")
    if shaft is None:
        fail_input(f"{config}: rotor.shaft is required (the ROSS peer models beam-element rotors only)")
    theory = shaft.get("theory", "timoshenko")
    if theory not in ("timoshenko", "rayleigh"):
        fail_input(f"{config}: rotor.shaft.theory = {theory!r}: the ROSS peer supports timoshenko and rayleigh")
    for key in ("rayleigh_alpha_per_s", "rayleigh_beta_s"):
        if float(shaft.get(key, 0.0)) != 0.0:
            fail_input(f"{config}: rotor.shaft.{key} must be absent or 0 for the ROSS peer")
    material = shaft["material"]
    e_mod = float(material["youngs_modulus_pa"])
    if "poisson_ratio" in material:
        nu = float(material["poisson_ratio"])
    else:
        nu = e_mod / (2.0 * float(material["shear_modulus_pa"])) - 1.0
    start = float(shaft.get("start_station_m", 0.0))
    elements = []  # (length, outer diameter, inner diameter)
    for seg in shaft["segments"]:
        n = int(seg.get("elements", 1))
        for _ in range(n):
            elements.append((float(seg["length_m"]) / n, float(seg["outer_diameter_m"]), float(seg.get("inner_diameter_m", 0.0))))
    stations = start + np.concatenate([[0.0], np.cumsum([el[0] for el in elements])])

    def node_at(path: str, station: float) -> int:
        idx = int(np.argmin(np.abs(stations - station)))
        if abs(stations[idx] - station) > 1e-9 * max(1.0, abs(stations[-1])):
            fail_input(f"{config}: {path} = {station}: not at a shaft node")
        return idx

    disks = []
    for i, disk in enumerate(rotor.get("disks", [])):
        disks.append(
            (
                node_at(f"rotor.disks[{i}].station_m", float(disk["station_m"])),
                float(disk["mass_kg"]),
                float(disk.get("diametral_inertia_kg_m2", 0.0)),
                float(disk.get("polar_inertia_kg_m2", 0.0)),
            )
        )
    supports = []
    for i, sup in enumerate(rotor.get("supports", [])):
        path = f"rotor.supports[{i}]"
        kx, ky = pair(sup, path, "stiffness_n_per_m", "stiffness_x_n_per_m", "stiffness_y_n_per_m", True)
        cx, cy = pair(sup, path, "damping_n_s_per_m", "damping_x_n_s_per_m", "damping_y_n_s_per_m", False)
        supports.append((node_at(f"{path}.station_m", float(sup["station_m"])), kx, ky, cx, cy))
    if not supports:
        fail_input(f"{config}: the rotor has no [[rotor.supports]]: its rotor-alone model is free")
    return {
        "theory": theory,
        "E": e_mod,
        "nu": nu,
        "rho": float(material["density_kg_m3"]),
        "elements": elements,
        "disks": disks,
        "supports": supports,
        "stations": stations,
    }


def build_ross_rotor(rs, model: dict, shear_method: str = "cowper", shear: bool | None = None, rotary: bool = True, e_scale: float = 1.0):
    steel = rs.Material(name="peer_material", rho=model["rho"], E=model["E"] * e_scale, Poisson=model["nu"])
    if shear is None:
        shear = model["theory"] == "timoshenko"
    shaft = [
        rs.ShaftElement(
            L=length,
            idl=inner,
            odl=outer,
            material=steel,
            shear_effects=shear,
            rotary_inertia=rotary,
            gyroscopic=True,
            shear_method_calc=shear_method,
        )
        for (length, outer, inner) in model["elements"]
    ]
    disks = [rs.DiskElement(n=n, m=m, Id=i_d, Ip=i_p) for (n, m, i_d, i_p) in model["disks"]]
    bearings = [rs.BearingElement(n=n, kxx=kx, kyy=ky, cxx=cx, cyy=cy) for (n, kx, ky, cx, cy) in model["supports"]]
    return rs.Rotor(shaft, disks, bearings)


# ---------------------------------------------------------------------------- ROSS


def ross_modes(rotor, spin: float, count: int):
    """The `count` lowest forward and backward lateral modes of a ROSS rotor at one
    spin (rad/s): two arrays of |Im λ| (rad/s), NaN-padded, and two of damping ratios."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # sparse=False: every eigenvalue (scipy.linalg.eig), zero ones (free axial and
        # torsional rigid-body motion) filtered out by ROSS.
        modal = rotor.run_modal(speed=spin, num_modes=2 * count + 2, sparse=False)
    evalues, evectors = modal.evalues, modal.evectors
    ndof = rotor.ndof
    nd = rotor.number_dof  # 6: x, y, z, rot_x, rot_y, torsion
    lat_idx = np.array([i for i in range(ndof) if i % nd in (0, 1, 3, 4)])
    non_lat = np.array([i for i in range(ndof) if i % nd not in (0, 1, 3, 4)])
    modes = []
    for lam, vec in zip(evalues, evectors.T):
        if lam.imag <= 1e-9 * abs(lam):
            continue  # keep one of each conjugate pair (ω > 0) and drop non-oscillatory roots
        q = vec[:ndof]
        lateral = np.sum(np.abs(q[lat_idx]) ** 2)
        other = np.sum(np.abs(q[non_lat]) ** 2)
        if lateral <= other:
            continue  # axial or torsional mode (uncoupled from bending in ROSS's linear model)
        x = q[0::nd]
        y = q[1::nd]
        fwd = np.sum(np.abs(x + 1j * y) ** 2)
        bwd = np.sum(np.abs(x - 1j * y) ** 2)
        modes.append((lam.imag, -lam.real / abs(lam), fwd / (fwd + bwd)))
    modes.sort()
    forward, backward = [], []
    i = 0
    while i < len(modes):
        w, zeta, frac = modes[i]
        if i + 1 < len(modes) and abs(modes[i + 1][0] - w) <= DEGENERATE_RTOL * w:
            forward.append((w, zeta))
            backward.append((modes[i + 1][0], modes[i + 1][1]))
            i += 2
            continue
        (forward if frac > 0.5 else backward).append((w, zeta))
        i += 1

    def padded(rows, col):
        out = np.full(count, np.nan)
        vals = [r[col] for r in rows[:count]]
        out[: len(vals)] = vals
        return out

    return padded(forward, 0), padded(backward, 0), padded(forward, 1), padded(backward, 1)


# -------------------------------------------------------------------------- rubsim


def run_rubsim(config: Path, out: Path) -> None:
    cmd = ["cargo", "run", "--release", "-q", "-p", "rubsim", "--", "modes", str(config), "-o", str(out), "--force"]
    print(f"running: {' '.join(cmd)} (in {REPO}; CARGO_TARGET_DIR={os.environ.get('CARGO_TARGET_DIR', '<default>')})", file=sys.stderr)
    proc = subprocess.run(cmd, cwd=REPO)
    if proc.returncode != 0:
        fail_input(f"rubsim modes failed with exit code {proc.returncode}")


def read_rubsim(path: Path):
    import h5py  # noqa: PLC0415

    try:
        with h5py.File(path, "r") as f:
            spin = np.asarray(f["modes/spin"][...], dtype=float)
            group = f["modes/rotor"]
            data = {key: np.atleast_2d(np.asarray(group[key][...], dtype=float)) for key in ("forward_frequency", "backward_frequency")}
            for name in ("modes/spin", "modes/rotor/forward_frequency", "modes/rotor/backward_frequency"):
                units = f[name].attrs.get("units", "rad/s")
                units = units.decode() if isinstance(units, bytes) else str(units)
                if units.strip() != "rad/s":
                    fail_input(f"{path}: /{name} has units {units!r}, expected rad/s")
            version = f.attrs.get("rubsim_version", f.attrs.get("version", "?"))
            if isinstance(version, bytes):
                version = version.decode()
    except (OSError, KeyError) as err:
        fail_input(f"{path}: cannot read the rubsim modes: {err}")
    return spin, data["forward_frequency"], data["backward_frequency"], str(version)


# ---------------------------------------------------------------------------- main


def rel(a: float, b: float) -> float:
    return a / b - 1.0 if np.isfinite(a) and np.isfinite(b) and b != 0.0 else math.nan


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("h5", nargs="?", type=Path, help="rubsim modes output (HDF5); omit with --run")
    parser.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="rubsim config (default: configs/peer-ross-rotor.toml)")
    parser.add_argument("--run", action="store_true", help="run `cargo run --release -p rubsim -- modes CONFIG` first")
    parser.add_argument("--rtol", type=float, default=DEFAULT_RTOL, help=f"pass tolerance on |f_rubsim/f_ROSS - 1| (default {DEFAULT_RTOL:g})")
    parser.add_argument("--check-modes", type=int, default=DEFAULT_CHECK_MODES, help="modes per direction that must agree (default 4)")
    parser.add_argument("--modes", type=int, default=6, help="modes per direction to tabulate (default 6)")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--sensitivity", action="store_true", help="also print how far ROSS's own frequencies move under small modelling changes")
    args = parser.parse_args()
    if not args.run and args.h5 is None:
        parser.error("give the rubsim HDF5 file, or --run (then the file is optional: where to write it)")
    config = args.config.resolve()

    model = rotor_from_config(config)
    if args.run:
        out = args.h5 if args.h5 is not None else Path(tempfile.mkdtemp(prefix="ross-peer-")) / "peer.h5"
        run_rubsim(config, out.resolve())
        h5 = out
    else:
        h5 = args.h5
    spin, rub_fwd, rub_bwd, rub_version = read_rubsim(h5)

    rs = import_ross()
    if rs.__version__ != ROSS_VERSION:
        print(f"warning: ROSS {rs.__version__} found, this check was set up with {ROSS_VERSION}", file=sys.stderr)
    rotor = build_ross_rotor(rs, model)

    n_show = args.modes
    n_check = args.check_modes
    print(f"# rubsim {rub_version} ({h5}) vs ROSS {rs.__version__}, config {config.relative_to(REPO) if config.is_relative_to(REPO) else config}")
    print(f"# rotor alone: {len(model['elements'])} {model['theory']} elements, {len(model['disks'])} disk(s), {len(model['supports'])} support(s)")
    print(f"# frequencies |Im λ| in rad/s; rel = f_rubsim/f_ROSS - 1; pass: |rel| <= {args.rtol:g} for modes 1..{n_check} of each direction")
    if args.markdown:
        print("| spin (rpm) | whirl | mode | rubsim (rad/s) | ROSS (rad/s) | ROSS (Hz) | rel. diff. |")
        print("|---:|:---|---:|---:|---:|---:|---:|")
    else:
        print(f"{'spin rpm':>9} {'whirl':>8} {'mode':>4} {'rubsim rad/s':>16} {'ROSS rad/s':>16} {'ROSS Hz':>11} {'rel diff':>10}")

    failures = []
    worst = 0.0
    for s_idx, omega in enumerate(spin):
        r_fwd, r_bwd, _, _ = ross_modes(rotor, float(omega), n_show)
        rpm = omega * 30.0 / math.pi
        for label, rub, ross in (("forward", rub_fwd[s_idx], r_fwd), ("backward", rub_bwd[s_idx], r_bwd)):
            for k in range(n_show):
                a = rub[k] if k < len(rub) else math.nan
                b = ross[k]
                d = rel(a, b)
                checked = k < n_check
                if checked:
                    if not np.isfinite(d) or abs(d) > args.rtol:
                        failures.append((rpm, label, k + 1, a, b, d))
                    else:
                        worst = max(worst, abs(d))
                flag = "" if (not checked or (np.isfinite(d) and abs(d) <= args.rtol)) else "  FAIL"
                if args.markdown:
                    print(f"| {rpm:.0f} | {label} | {k + 1} | {a:.6f} | {b:.6f} | {b / (2 * math.pi):.4f} | {d:+.1e} |{flag}")
                else:
                    print(f"{rpm:9.0f} {label:>8} {k + 1:4d} {a:16.6f} {b:16.6f} {b / (2 * math.pi):11.4f} {d:+10.1e}{flag}")

    if args.sensitivity:
        print()
        print("# sensitivity of ROSS's own frequencies at the first spin (rel. change, forward modes 1..4):")
        base, _, _, _ = ross_modes(rotor, float(spin[0]), n_check)
        for name, kwargs in (
            ("shear coefficient Hutchinson (2001) instead of Cowper (1966)", dict(shear_method="hutchinson")),
            ("rotary inertia of the shaft dropped", dict(rotary=False)),
            ("shear deformation dropped (Rayleigh beam)", dict(shear=False)),
            ("Young's modulus +0.1 %", dict(e_scale=1.001)),
        ):
            varied, _, _, _ = ross_modes(build_ross_rotor(rs, model, **kwargs), float(spin[0]), n_check)
            print(f"#   {name:62s} " + " ".join(f"{v:+.1e}" for v in varied / base - 1.0))

    print()
    if failures:
        print(f"FAIL: {len(failures)} of the checked frequencies differ by more than {args.rtol:g} (or are missing)")
        return 1
    print(f"PASS: modes 1..{n_check} forward and backward agree at all {len(spin)} spins; largest |rel diff| = {worst:.1e} (tolerance {args.rtol:g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
