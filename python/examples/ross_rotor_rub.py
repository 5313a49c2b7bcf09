"""A rotor modelled in ROSS, converted in one step, given a casing and two seal
contacts in Python, and run through a rub simulation.

    python python/examples/ross_rotor_rub.py [output-folder]

With ROSS installed (pip install ross-rotordynamics; tested with ROSS 2.3.0) the rotor is
built live: a 0.6 m, 20 mm steel shaft in 12 Timoshenko elements, a 2 kg disk at
mid-span, 1e7 N/m bearings at both ends (the rotor of configs/flexible-rotor-casing.toml).
Without ROSS the same conversion runs on the ROSS file committed in
tests/data/ross/stepped-rotor.toml.
"""

import sys
from pathlib import Path

import rubsim

out = Path(sys.argv[1] if len(sys.argv) > 1 else "rubsim-out")
out.mkdir(parents=True, exist_ok=True)

try:
    import ross
except ImportError:
    ross = None

if ross is not None:
    steel = ross.Material(name="steel", rho=7850.0, E=2.1e11, Poisson=0.3)
    shaft = [ross.ShaftElement(L=0.05, idl=0.0, odl=0.02, material=steel) for _ in range(12)]
    disk = ross.DiskElement(n=6, m=2.0, Id=2.5e-3, Ip=5.0e-3)
    bearings = [ross.BearingElement(n=0, kxx=1e7, cxx=0.0), ross.BearingElement(n=12, kxx=1e7, cxx=0.0)]
    rotor = ross.Rotor(shaft, [disk], bearings)
    config = rubsim.from_ross(rotor, name="ross-rotor-rub")
    seal_stations, length = [0.1, 0.5], 0.6
else:
    ross_file = Path(__file__).resolve().parents[2] / "tests" / "data" / "ross" / "stepped-rotor.toml"
    print(f"ROSS not installed: converting the saved rotor {ross_file}")
    # Its bearings are speed-dependent: interpolated at the simulation's spin.
    config = rubsim.import_ross(ross_file, name="ross-rotor-rub", speed_rad_per_s=100.0)
    # Its shaft nodes are 0.05 m apart; seals at two of them.
    seal_stations, length = [0.1, 0.3], 0.4
    # Its third bearing is anisotropic; the rolling start below needs an isotropic model,
    # so this example uses the mean of its x and y coefficients (a choice of the example,
    # said here, not something the import does).
    for support in config["rotor"]["supports"]:
        for quantity in ("stiffness", "damping"):
            unit = "n_per_m" if quantity == "stiffness" else "n_s_per_m"
            x, y = support.pop(f"{quantity}_x_{unit}", None), support.pop(f"{quantity}_y_{unit}", None)
            if x is not None and y is not None:
                support[f"{quantity}_{unit}"] = 0.5 * (x + y)

print(f"imported rotor: {len(config['rotor']['shaft']['segments'])} shaft segment(s), "
      f"{len(config['rotor'].get('disks', []))} disk(s), {len(config['rotor'].get('supports', []))} bearing(s)")

# The casing ROSS does not model: a steel tube on soft mounts, and two seals (rubsim
# contacts) between the rotor and the casing at the same stations. A contact needs a
# node on both bodies, so the casing is meshed in 0.05 m elements, like both rotors.
config["stator"] = {
    "shaft": {
        "material": {"youngs_modulus_pa": 2.1e11, "poisson_ratio": 0.3, "density_kg_m3": 7850.0},
        "segments": [{"length_m": length, "outer_diameter_m": 0.12, "inner_diameter_m": 0.10, "elements": round(length / 0.05)}],
    },
    "supports": [
        {"station_m": 0.0, "stiffness_n_per_m": 5.0e6, "damping_n_s_per_m": 500.0},
        {"station_m": length, "stiffness_n_per_m": 5.0e6, "damping_n_s_per_m": 500.0},
    ],
}
config["contacts"] = [
    {
        "name": f"seal-{k + 1}",
        "rotor_station_m": station,
        "stator_station_m": station,
        "radius_m": 0.01,
        "clearance_m": 1.0e-4,
        "friction_coefficient": 0.2,
    }
    for k, station in enumerate(seal_stations)
]
# A short run from the analytic rolling orbit at 100 rad/s, reduced to the modes below
# 3 kHz (the reduction's contact-receptance error is reported).
config["simulate"] = {
    "spin_rad_per_s": 100.0,
    "duration_s": 0.2,
    "initial_state": "rolling",
    "reduction_cutoff_rad_per_s": 2.0e4,
}

case = rubsim.load(config)
modes = rubsim.modes(case)
pinned = modes["modes"]["pinned"]["forward_frequency_rad_per_s"][0]
print("pinned forward frequencies at rest (rad/s):", ", ".join(f"{w:.1f}" for w in pinned))

run = rubsim.simulate(case, out / "ross-rotor-rub-simulate.h5", force=True, figures=True)
summary = run["summary"]
print(f"{summary['solver']}: {summary['steps']} steps; system state: {summary['regime']}")
for contact in summary["contacts"]:
    print(f"  {contact['name']}: {contact['regime']}, mean precession "
          f"{contact['mean_precession_rad_per_s']:.2f} rad/s, mean normal force "
          f"{contact['mean_normal_force_n']:.3g} N")
history = run["simulate"]["history"]
print(f"{history['time_s'].size} samples; peak normal force at seal-1 "
      f"{history['seal-1']['normal_force_n'].max():.3g} N")
print(f"wrote {run['output']} and figures {', '.join(summary['figures'])}")
