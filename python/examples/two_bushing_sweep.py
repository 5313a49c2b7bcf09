"""A two-bushing rotor built in Python: analytic regions, then a speed sweep, and the
precession at each bushing plotted against speed (saved as a PNG).

The case is configs/study/tb-centred.toml (docs/study.md) written as a dict: a free rigid
rotor in two bushings of an elastic rigid housing. Run from anywhere:

    python python/examples/two_bushing_sweep.py [output-folder]

It takes a few minutes on one core (41 speeds up and down); pass threads= to use more.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt

import rubsim

out = Path(sys.argv[1] if len(sys.argv) > 1 else "rubsim-out")
out.mkdir(parents=True, exist_ok=True)


def bushing(name, station_m):
    return {
        "name": name,
        "rotor_station_m": station_m,
        "stator_station_m": station_m,
        "radius_m": 2.0e-3,
        "clearance_m": 25.0e-6,
        "friction_coefficient": 0.2,
    }


config = {
    "schema_version": 1,
    "name": "two-bushing-python",
    "rotor": {
        "rigid_body": {
            "mass_kg": 0.1,
            "transverse_inertia_kg_m2": 1.0e-4,
            "polar_inertia_kg_m2": 2.0e-4,
            "cg_station_m": 0.02,
        }
    },
    "stator": {
        "rigid_body": {"mass_kg": 0.3, "transverse_inertia_kg_m2": 1.0e-4, "cg_station_m": 0.02},
        "supports": [
            {"station_m": 0.0, "stiffness_n_per_m": 1.0e5, "damping_n_s_per_m": 5.0},
            {"station_m": 0.04, "stiffness_n_per_m": 1.0e5, "damping_n_s_per_m": 5.0},
        ],
    },
    "contacts": [bushing("bushing-1", 0.0), bushing("bushing-2", 0.04)],
    "contact_law": {
        "normal_stiffness_n_per_m": 2.0e7,
        "normal_damping": "fixed-alpha",
        "alpha_s_per_m": 50.0,
        "friction_law": "tanh",
        "slip_scale_relative": 1.0e-3,
    },
    "sweep": {
        "spin_min_rad_per_s": 4.0,
        "spin_max_rad_per_s": 14.0,
        "spin_steps": 41,
        "up_start_rad_per_s": 4.0,
        "settle_min_s": 0.2,
        "settle_max_s": 1.0,
        "check_window_s": 0.05,
        "stationarity_tolerance": 1.0e-3,
        "record_window_s": 0.1,
        "start": "rolling",
    },
}

case = rubsim.load(config)  # a bad value raises rubsim.ConfigError with its key path

# 1. Rigid-contact theory (physics.md §2): where can the rotor roll (whirl)?
regions = rubsim.regions(case)
for band in regions["summary"]["whirl_bands"]:
    print(f"whirl ({band['case']}): spin {band['spin_min_rad_per_s']:.3f} to "
          f"{band['spin_max_rad_per_s']:.3f} rad/s")


# 2. The sweep, persisted to an HDF5 file after every finished sweep (Ctrl-C keeps it;
#    run again with resume=True to finish it).
def progress(event):
    if event["event"] == "speed":
        print(f"\r{event['speeds_done']}/{event['speeds_total']} speeds", end="", flush=True)


result = rubsim.sweep(case, out / "two-bushing-python-sweep.h5", force=True, progress=progress)
print()

# 3. Precession of each bushing against speed, up and down.
fig, ax = plt.subplots(figsize=(7, 4.5))
for job in result["sweep"]["jobs"].values():
    direction = job["attrs"]["direction"]
    for j, name in enumerate(result["sweep"]["contact_names"]):
        contact = job[f"contact_{j}"]
        ax.plot(job["spin_rad_per_s"], contact["precession_rad_per_s"],
                "o-" if direction == "up" else "x--", ms=3,
                label=f"{name}, {direction}")
for band in regions["summary"]["whirl_bands"]:
    ax.axvspan(band["spin_min_rad_per_s"], band["spin_max_rad_per_s"], color="0.9", zorder=0)
ax.axhline(0.0, color="0.5", lw=0.5)
sweep = config["sweep"]
ax.set_xlim(sweep["spin_min_rad_per_s"] - 0.5, sweep["spin_max_rad_per_s"] + 0.5)
ax.set_xlabel("spin Ω (rad/s)")
ax.set_ylabel("mean precession ω (rad/s), forward > 0")
ax.set_title("Two-bushing rotor: precession against speed (grey: analytic whirl bands)")
ax.legend(fontsize=8)
fig.tight_layout()
png = out / "two-bushing-python-precession.png"
fig.savefig(png, dpi=120)
for row in result["summary"]["grid"]:
    print(f"jump-up {row['jump_up_rad_per_s']} rad/s, jump-down {row['jump_down_rad_per_s']} rad/s")
print(f"wrote {result['output']} and {png}")
