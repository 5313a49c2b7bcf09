"""The Python package against the CLI: every engine called once on a tiny case, its
return compared bit for bit with the HDF5 file `rubsim <command>` writes for the same
config (read with h5py), a bad config raising with its key path, and a sweep stopped by
Ctrl-C (SIGINT) leaving a file that `resume=True` completes into the CLI's map.

The CLI is `$RUBSIM_CLI` or `target/debug/rubsim` (built by `cargo test --workspace`
before this suite runs in scripts/test.sh).
"""

import json
import os
import sys
import signal
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

import rubsim

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(os.environ.get("RUBSIM_CLI", ROOT / "target" / "debug" / "rubsim"))
BLACK = (ROOT / "configs" / "black-case-a.toml").read_text()
HEAD = BLACK[: BLACK.index("[sweep]")]

# The CLI tests' small map (crates/rubsim/tests/common): 5 speeds across the upper whirl
# edge, short windows; here two friction coefficients, so 4 sweeps (2 grid points x up/down).
SMALL_SWEEP = (
    "[sweep]\nspin_min_rad_per_s = 0.026\nspin_max_rad_per_s = 0.034\nspin_steps = 5\n"
    "settle_min_s = 20.0\nsettle_max_s = 40.0\ncheck_window_s = 10.0\nrecord_window_s = 20.0\n"
    "spectrum_bins = 32\nspectrum_max_rad_per_s = 3.0\n\n[sweep.grid]\n"
    '"contacts[*].friction_coefficient" = [0.2, 0.3]\n'
)


def small_case(tmp_path: Path) -> Path:
    """black-case-a with a 60 s simulation (analysed over the last 30 s) and the small map."""
    head = HEAD.replace("duration_s = 600.0", "duration_s = 60.0").replace(
        "analysis_window_s = 240.0", "analysis_window_s = 30.0"
    )
    assert head != HEAD, "black-case-a.toml changed its [simulate] durations"
    path = tmp_path / "small.toml"
    path.write_text(head + SMALL_SWEEP)
    return path


def cli(*args: str) -> str:
    """Runs the CLI, which must succeed; returns its stdout."""
    if not CLI.is_file():
        pytest.fail(f"{CLI} not built: run `cargo build -p rubsim` (or set RUBSIM_CLI)")
    done = subprocess.run([str(CLI), *args], capture_output=True, text=True)
    assert done.returncode == 0, f"rubsim {' '.join(args)}: {done.stderr}"
    return done.stdout


def unit_key(name: str, units: str) -> str:
    """docs/python.md's naming: the dataset name with its unit appended."""
    suffix = {
        "": "", "1": "", "SI": "", "as named": "",
        "rad/s": "_rad_per_s", "1/s": "_per_s", "s": "_s", "m": "_m", "m/s": "_m_per_s",
        "N": "_n", "N m": "_n_m", "rad": "_rad", "N/m": "_n_per_m", "N/m^n": "_n_per_m_n",
        "s/m": "_s_per_m", "N m s/rad": "_n_m_s_per_rad", "kg m^2": "_kg_m_2", "J": "_j",
    }
    assert units in suffix, f"dataset {name}: unit {units!r} not in this test's table"
    return name + suffix[units]


def assert_same_as_file(result: dict, path: Path) -> int:
    """Every dataset and attribute of the CLI's file equals the Python return, floats
    bit for bit (NaN included). Returns the number of datasets compared."""
    compared = 0
    with h5py.File(path, "r") as f:
        for key, value in f.attrs.items():
            if key == "command_line":  # records the caller: the CLI's argv, or Python's
                continue
            assert result["attrs"][key] == value, key

        def visit(name, obj):
            nonlocal compared
            parts = name.split("/")
            node = result
            for part in parts[:-1]:
                node = node[part]
            if isinstance(obj, h5py.Group):
                for key, value in obj.attrs.items():
                    assert node[parts[-1]]["attrs"][key] == value, f"{name} attr {key}"
                return
            units = obj.attrs.get("units", "")
            mine = node[unit_key(parts[-1], units)]
            if obj.dtype.kind == "O":
                assert mine == [s.decode() if isinstance(s, bytes) else s for s in obj[()]], name
            else:
                theirs = obj[()]
                if isinstance(mine, float):
                    # A single number of docs/output.md (shape (1,) in the file).
                    assert theirs.shape == (1,), name
                    mine = np.array([mine])
                elif parts[-1] in ("regime", "from_regime", "to_regime"):
                    # Regime codes: integers in the file's float64, int64 in Python.
                    assert mine.dtype == np.int64, name
                    mine = mine.astype(np.float64)
                assert isinstance(mine, np.ndarray) and mine.dtype == np.float64, name
                assert mine.shape == theirs.shape, name
                assert np.array_equal(mine.view(np.uint64), theirs.view(np.uint64)), f"{name} differs"
            for key, value in obj.attrs.items():
                if key != "units":
                    assert node["attrs"][f"{parts[-1]}.{key}"] == value, f"{name} attr {key}"
            compared += 1

        f.visititems(visit)
    return compared


def test_modes_regions_and_simulate_equal_the_cli_bit_for_bit(tmp_path):
    config = small_case(tmp_path)
    case = rubsim.load(config)
    assert case.name == "black-case-a"
    for command, call in [
        ("modes", rubsim.modes),
        ("regions", rubsim.regions),
        ("simulate", rubsim.simulate),
    ]:
        theirs = tmp_path / f"cli-{command}.h5"
        cli(command, str(config), "-o", str(theirs), "--no-figure")
        mine = call(case)
        assert mine["output"] is None  # a temporary file, removed
        assert mine["attrs"]["command"] == command
        assert assert_same_as_file(mine, theirs) > 5, command
        assert mine["summary"]["case"] == "black-case-a"
    # The names carry units (docs/python.md): a spot check of the examples.
    history = mine["simulate"]["history"]
    assert history["time_s"].shape == history["spin_rad_per_s"].shape
    assert history["time_s"][-1] > 59.0
    assert mine["warnings"] == []


def test_sweep_equals_the_cli_and_survives_ctrl_c(tmp_path):
    config = small_case(tmp_path)
    theirs = tmp_path / "cli-sweep.h5"
    cli("sweep", str(config), "-o", str(theirs), "--no-figure", "--quiet", "--threads", "2")

    # Ctrl-C: SIGINT to ourselves at the first finished speed. With one thread the map
    # stops after the running sweep: it is written, the other three are not started.
    output = tmp_path / "py-sweep.h5"
    events = []

    def interrupt(event):
        events.append(event)
        if event["event"] == "speed" and not any(e.get("sigint") for e in events):
            events.append({"sigint": True})
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        rubsim.sweep(config, output, threads=1, progress=interrupt)
    assert events[0]["event"] == "start" and events[0]["pending_sweeps"] == 4
    partial = rubsim.read(output)
    jobs = partial["sweep"]["jobs"]
    assert len(jobs) == 1, sorted(jobs)
    done = partial["sweep"]["job_done"].tolist()
    assert [job for job, flag in enumerate(done) if flag == 0] == [1, 2, 3], done

    # resume=True runs only the missing sweeps; the finished map is the CLI's.
    seen = []
    done = rubsim.sweep(config, output, threads=2, resume=True, progress=seen.append)
    assert [e["pending_sweeps"] for e in seen if e["event"] == "start"] == [3]
    assert done["output"] == str(output)
    assert len(done["sweep"]["jobs"]) == 4
    assert assert_same_as_file(done, theirs) > 50
    grid = done["summary"]["grid"]
    assert [g["axis_values"] for g in grid] == [[0.2], [0.3]]
    assert all(len(g["speeds"]) == 10 for g in grid)
    # A second resume has nothing left to run and changes nothing.
    again = rubsim.sweep(config, output, resume=True)
    assert assert_same_as_file(again, theirs) > 50


def test_bad_config_raises_with_its_key_path(tmp_path):
    # The dict goes through the file's schema: a wrong value names its key path…
    config = {
        "schema_version": 1,
        "name": "two-bushing",
        "rotor": {"rigid_body": {"mass_kg": -0.1, "transverse_inertia_kg_m2": 1e-4,
                                 "polar_inertia_kg_m2": 2e-4, "cg_station_m": 0.02}},
        "stator": {"rigid_body": {"mass_kg": 0.3, "transverse_inertia_kg_m2": 1e-4,
                                  "cg_station_m": 0.02},
                   "supports": [{"station_m": 0.0, "stiffness_n_per_m": 1e5}]},
        "contacts": [{"name": "b1", "rotor_station_m": 0.0, "stator_station_m": 0.0,
                      "radius_m": 2e-3, "clearance_m": 25e-6, "friction_coefficient": 0.2}],
    }
    with pytest.raises(rubsim.ConfigError) as caught:
        rubsim.load(config)
    assert isinstance(caught.value, ValueError)
    assert caught.value.key_path == "rotor.rigid_body.mass_kg"
    assert "-0.1" in str(caught.value) and "config dict" in str(caught.value)
    # …an unknown key too, and the same text from a file gives the CLI's message.
    config["rotor"]["rigid_body"]["mass_kg"] = 0.1
    config["contacts"][0]["radius"] = 1.0
    with pytest.raises(rubsim.ConfigError) as caught:
        rubsim.modes(config)
    assert caught.value.key_path == "contacts[0].radius"
    bad = tmp_path / "bad.toml"
    bad.write_text(rubsim.to_toml(config))
    done = subprocess.run([str(CLI), "modes", str(bad)], capture_output=True, text=True)
    assert done.returncode == 2
    with pytest.raises(rubsim.ConfigError) as from_file:
        rubsim.load(bad)
    assert f"rubsim: error: {from_file.value}" == done.stderr.strip()
    # Values TOML cannot hold are refused with their key path before parsing.
    config["contacts"][0] = {"name": object()}
    with pytest.raises(rubsim.ConfigError) as caught:
        rubsim.load(config)
    assert caught.value.key_path == "contacts[0].name"


def test_ross_rotor_converts_like_the_cli(tmp_path):
    ross_file = ROOT / "tests" / "data" / "ross" / "stepped-rotor.toml"
    cli_config = tmp_path / "cli.toml"
    # Its bearings are speed-dependent: interpolated at 100 rad/s by both.
    cli("import-ross", str(ross_file), "-o", str(cli_config), "--name", "stepped-rotor",
        "--speed-rad-per-s", "100")
    imported = rubsim.import_ross_full(ross_file, name="stepped-rotor", speed_rad_per_s=100.0)
    assert imported["ross_version"] == "2.3.0" and imported["notes"]
    assert imported["text"] == cli_config.read_text()
    assert "stator" not in imported["config"] and "contacts" not in imported["config"]
    # The default case name (from the file name) and the speed check are the CLI's.
    default_name = tmp_path / "default.toml"
    cli("import-ross", str(ross_file), "-o", str(default_name), "--speed-rad-per-s", "100")
    assert rubsim.import_ross_full(ross_file, speed_rad_per_s=100.0)["text"] == default_name.read_text()
    with pytest.raises(rubsim.ConfigError, match="speed_rad_per_s = -1: must be finite and >= 0"):
        rubsim.import_ross(ross_file, speed_rad_per_s=-1.0)

    class FakeRotor:  # what from_ross needs of a ross.Rotor: .save(path)
        def save(self, path):
            Path(path).write_text(ross_file.read_text())

    live = rubsim.from_ross(FakeRotor(), name="stepped-rotor", speed_rad_per_s=100.0)
    assert live == imported["config"]
    with pytest.raises(rubsim.ConfigError, match="is speed-dependent"):
        rubsim.from_ross(FakeRotor())
    refused = ROOT / "tests" / "data" / "ross" / "magnetic-bearing-rotor.toml"
    with pytest.raises(rubsim.ConfigError, match="BearingElement_amb: a magnetic bearing"):
        rubsim.import_ross(refused)


def test_from_ross_with_a_live_rotor():
    ross = pytest.importorskip("ross")
    steel = ross.Material(name="steel", rho=7810, E=211e9, G_s=81.2e9)
    shaft = [ross.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel) for _ in range(4)]
    disk = ross.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28)
    bearings = [ross.BearingElement(n=0, kxx=1e6, cxx=0), ross.BearingElement(n=4, kxx=1e6, cxx=0)]
    config = rubsim.from_ross(ross.Rotor(shaft, [disk], bearings), name="live")
    assert config["name"] == "live"
    assert len(config["rotor"]["disks"]) == 1 and len(config["rotor"]["supports"]) == 2


# A transient sweep of black-case-a (crates/rubsim/tests/rubsim/transient_sweep.rs's valid case):
# a 40 s free-spin run-up and a 40 s coast-down through the whirl window.
TRANSIENT = (
    "[spin]\nmode = \"free\"\npolar_inertia_kg_m2 = 1.0\ndrive = \"constant\"\n"
    "drive_torque_n_m = 1.0\ntrack_window_s = 10.0\n\n[sweep]\nmode = \"transient\"\n"
    "spin_min_rad_per_s = 0.028\nspin_max_rad_per_s = 0.034\nrun_up_duration_s = 40.0\n"
    "coast_down_duration_s = 40.0\n"
)


def test_results_are_typed(tmp_path):
    config = small_case(tmp_path)
    seen = []
    run = rubsim.simulate(config, progress=seen.append)
    assert isinstance(run, rubsim.SimulateResult) and run.path is None and run["output"] is None
    # Progress on simulated time: about a thousand events, in order, up to the end.
    times = [e["time_s"] for e in seen]
    assert all(e["event"] == "time" and e["run"] == "simulate" for e in seen)
    assert 500 <= len(seen) <= 1001, len(seen)
    assert times == sorted(times) and times[-1] <= seen[-1]["end_time_s"] == 60.0
    assert times[-1] > 59.0
    # Attribute access and dict access reach the same arrays.
    assert run.history is run["simulate"]["history"] and run.data.simulate.history is run.history
    assert run.attrs["command"] == "simulate" and run.command == "simulate"
    # Single numbers are floats; regime codes int64 and decoded by the enum.
    assert isinstance(run.analysis["mean_spin_rad_per_s"], float)
    assert isinstance(run.data["simulate"]["resolved"]["duration_s"], float)
    assert run.data["simulate"]["resolved"]["duration_s"] == 60.0
    assert isinstance(run.summary["steps"], int) and isinstance(run.summary["mean_spin_rad_per_s"], float)
    # Angles in radians, as in the file: the summary's phase is the file's.
    phase = run.summary.get("phase_second_to_first_rad")
    assert "phase_second_to_first_deg" not in run.summary
    if phase is not None:
        assert phase == pytest.approx(run.analysis["phase_second_to_first_rad"], rel=1e-12)
    assert run.regime == run.analysis["attrs"]["regime"]
    assert rubsim.Regime(3) is rubsim.Regime.WHIP and rubsim.ContactRegime(2).name == "ROLLING"
    # One unit convention in the summary's keys: every number is under a key naming its
    # unit, or under one of the dimensionless names below.
    assert run.summary["resolved"]["duration_s"] == 60.0
    assert run.summary["resolved"]["window_start_s"] == run.data["simulate"]["resolved"]["window_start_s"]
    unnamed = [path for path in numeric_keys(run.summary) if not path.split(".")[-1].endswith(UNIT_SUFFIXES)
               and path.split(".")[-1] not in DIMENSIONLESS]
    assert unnamed == [], unnamed


# The unit suffixes of docs/python.md's naming, and the summary keys that are counts or ratios.
UNIT_SUFFIXES = ("_s", "_m", "_n", "_n_m", "_rad", "_rad_per_s", "_m_per_s", "_s_per_m", "_n_per_m_n", "_j",
                 "_per_s", "_kg_m2", "_n_m_s_per_rad", "_rad_per_s2")
DIMENSIONLESS = {"steps", "rejections", "rhs_calls", "relative_tolerance", "accuracy", "reduction_coordinates",
                 "reduction_error", "reduction_error_to_loaded", "reduction_error_half_band", "slip_ratio", "rho",
                 "contact_fraction", "friction_utilisation", "penetration_to_clearance", "rolling_fraction",
                 "relative_residual"}


def numeric_keys(value, path=""):
    """The dotted key paths of every number (or list of numbers) in a summary."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from numeric_keys(item, f"{path}.{key}" if path else key)
    elif isinstance(value, list):
        if value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            yield path
        else:
            for item in value:
                yield from numeric_keys(item, path)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path


def test_to_xarray_holds_the_data(tmp_path):
    # scripts/python-test.sh installs xarray (and sets RUBSIM_CLI): the check is never skipped there.
    if os.environ.get("RUBSIM_CLI"):
        import xarray
    else:
        xarray = pytest.importorskip("xarray")
    assert hasattr(xarray, "DataTree")
    run = rubsim.simulate(small_case(tmp_path))
    tree = run.to_xarray()
    history = tree["simulate/history"]
    assert np.array_equal(history["time_s"].values, run.history["time_s"])
    assert float(tree["simulate/resolved"]["duration_s"]) == 60.0
    assert tree.attrs["command"] == "simulate"


def test_errors_are_rubsim_errors(tmp_path):
    config = small_case(tmp_path)
    # A missing file and threads=0: ConfigError raised by the Python layer, key_path None.
    with pytest.raises(rubsim.ConfigError) as caught:
        rubsim.load(tmp_path / "missing.toml")
    assert caught.value.key_path is None and "cannot read" in str(caught.value)
    assert isinstance(caught.value, rubsim.Error) and isinstance(caught.value, ValueError)
    with pytest.raises(rubsim.ConfigError) as caught:
        rubsim.sweep(config, threads=0)
    assert caught.value.key_path is None
    # TOML text goes through loads, never through load's path argument.
    text = config.read_text()
    assert rubsim.loads(text).name == rubsim.load(config).name
    with pytest.raises(rubsim.ConfigError, match="use rubsim.loads"):
        rubsim.load(text)
    # An existing output: OutputExistsError, a FileExistsError, naming force=True.
    output = tmp_path / "out.h5"
    rubsim.modes(config, output)
    with pytest.raises(rubsim.OutputExistsError) as caught:
        rubsim.modes(config, output)
    assert isinstance(caught.value, FileExistsError) and isinstance(caught.value, rubsim.Error)
    assert "force=True" in str(caught.value) and "--force" not in str(caught.value)
    assert rubsim.modes(config, output, force=True).path == output
    # An integration that cannot finish (max_steps = 20, just above the budget the
    # config check asks for, 2 pi x 20 / (R/C x 60 s) >= the spin): IntegrationError,
    # with the CLI's message.
    stuck = tmp_path / "stuck.toml"
    stuck.write_text(config.read_text().replace("[simulate]\n", "[simulate]\nmax_steps = 20\n", 1))
    with pytest.raises(rubsim.IntegrationError) as caught:
        rubsim.simulate(stuck)
    assert isinstance(caught.value, RuntimeError)
    done = subprocess.run([str(CLI), "simulate", str(stuck), "-o", str(tmp_path / "s.h5"), "--no-figure"],
                          capture_output=True, text=True)
    assert done.returncode == 1 and str(caught.value) in done.stderr


CHILD = """
import sys, rubsim
seen = []
def tell(event):
    if event["time_s"] > 0 and not seen:
        seen.append(event)
        print("running", flush=True)
try:
    rubsim.{call}
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
"""


@pytest.mark.parametrize("call", [
    "simulate(sys.argv[1], progress=tell)",
    "sweep(sys.argv[2], progress=tell)",
])
def test_ctrl_c_raises_keyboard_interrupt(tmp_path, call):
    # SIGINT to a child process while the engine runs (simulate, a transient sweep):
    # KeyboardInterrupt, never a Rust panic.
    config = small_case(tmp_path)
    transient = tmp_path / "transient.toml"
    assert "run_up_duration_s = 40.0" in TRANSIENT
    transient.write_text(HEAD + "\n" + TRANSIENT.replace("run_up_duration_s = 40.0", "run_up_duration_s = 4000.0"))
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD.format(call=call), str(config), str(transient)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "running"
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=300)
    assert "KeyboardInterrupt" in out.splitlines(), (out, err)
    assert "panic" not in err.lower() and child.returncode == 0, err


def test_transient_sweep_equals_the_cli(tmp_path):
    config = tmp_path / "transient.toml"
    config.write_text(HEAD + "\n" + TRANSIENT)
    theirs = tmp_path / "cli-transient.h5"
    cli("sweep", str(config), "-o", str(theirs), "--no-figure", "--quiet", "--threads", "1")
    seen = []
    mine = rubsim.sweep(config, threads=2, progress=seen.append)
    assert isinstance(mine, rubsim.TransientResult)
    assert {e["run"] for e in seen} == {"run-up", "coast-down"}
    assert assert_same_as_file(mine, theirs) > 20
    assert mine.summary["case"] == "black-case-a"


def test_ramped_sweep_equals_the_cli(tmp_path):
    # The small map with the speed ramped between its listed speeds (1e-4 rad/s^2: 20 s
    # per step) instead of stepped.
    text = small_case(tmp_path).read_text()
    config = tmp_path / "ramp.toml"
    config.write_text(text.replace("[sweep]\n", "[sweep]\nmode = \"ramp\"\nramp_rate_rad_per_s2 = 1e-4\n", 1))
    theirs = tmp_path / "cli-ramp.h5"
    cli("sweep", str(config), "-o", str(theirs), "--no-figure", "--quiet", "--threads", "1")
    mine = rubsim.sweep(config, threads=2)
    assert isinstance(mine, rubsim.SweepResult) and len(mine.jobs) == 4
    assert "mode = \"ramp\"" in mine.attrs["resolved_config_toml"]
    assert assert_same_as_file(mine, theirs) > 50


def test_merge_equals_the_cli(tmp_path):
    config = small_case(tmp_path)
    shards = []
    for i in range(2):
        shard = tmp_path / f"shard{i}.h5"
        cli("sweep", str(config), "-o", str(shard), "--no-figure", "--quiet", "--shard", f"{i}/2")
        shards.append(shard)
    theirs = tmp_path / "cli-merged.h5"
    cli("merge", *map(str, shards), "-o", str(theirs), "--no-figure")
    mine = rubsim.merge(shards, tmp_path / "py-merged.h5")
    assert isinstance(mine, rubsim.MergeResult) and mine.warnings == []
    assert assert_same_as_file(mine, theirs) > 50
    with pytest.raises(rubsim.OutputExistsError):
        rubsim.merge(shards, tmp_path / "py-merged.h5")
    # One shard alone is a partial map: refused without allow_partial, as by the CLI.
    with pytest.raises(rubsim.ConfigError, match="allow-partial"):
        rubsim.merge(shards[:1], tmp_path / "partial.h5")
    partial = rubsim.merge(shards[:1], tmp_path / "partial.h5", allow_partial=True)
    assert len(partial.warnings) == 1 and "missing" in partial.warnings[0]


def test_mypy_sees_the_types():
    # scripts/python-test.sh installs mypy (and sets RUBSIM_CLI): the check is never skipped there.
    if os.environ.get("RUBSIM_CLI"):
        import mypy.api as mypy
    else:
        mypy = pytest.importorskip("mypy.api")
    usage = Path(__file__).with_name("typed_usage.py")
    out, err, status = mypy.run(["--strict", "--no-incremental", str(usage)])
    assert status == 0, out + err
    # …and the types are not Any: a misspelt argument and a wrong attribute are errors.
    wrong = usage.with_name("typed_wrong.py")
    wrong.write_text("import rubsim\nrun = rubsim.simulate('c.toml', spin=1.0)\nrun.histroy\n")
    try:
        out, err, status = mypy.run(["--strict", "--no-incremental", str(wrong)])
    finally:
        wrong.unlink()
    assert status == 1 and 'Unexpected keyword argument "spin"' in out, out + err
    assert '"SimulateResult" has no attribute "histroy"' in out, out


def test_branches_in_spin_equal_the_cli(tmp_path):
    config = small_case(tmp_path)
    theirs = tmp_path / "cli-branches.h5"
    printed = json.loads(cli("branches", str(config), "-o", str(theirs), "--no-figure", "--json"))
    mine = rubsim.branches(config)
    assert isinstance(mine, rubsim.BranchesResult) and mine.warnings == [] and mine.path is None
    assert mine.command == "branches"
    assert assert_same_as_file(mine, theirs) > 20
    # The summary is the CLI's --json (its output path apart), angles in radians.
    assert mine.summary is not None
    for key in ["spin_range_rad_per_s", "jump_up", "jump_down", "coexistence_rad_per_s", "stable_segments"]:
        assert mine.summary[key] == printed[key], key
    assert [b["seed"] for b in mine.summary["branches"]] == [b["seed"] for b in printed["branches"]]
    assert len(mine.branches) == len(printed["branches"]) > 0
    assert isinstance(mine.branches["0"]["parent"], float)
    # A spin range of the call's own, and one refused with the argument's name.
    narrow = rubsim.branches(config, spin_min_rad_per_s=0.027, spin_max_rad_per_s=0.033)
    assert narrow.summary is not None and narrow.summary["spin_range_rad_per_s"] == [0.027, 0.033]
    with pytest.raises(rubsim.ConfigError, match="0 < min < max"):
        rubsim.branches(config, spin_min_rad_per_s=0.03, spin_max_rad_per_s=0.02)


def test_branches_in_a_config_key_equal_the_cli(tmp_path):
    config = small_case(tmp_path)
    key = "contacts[*].friction_coefficient"
    printed = json.loads(cli("branches", str(config), "--param", key, "--param-min", "0.2", "--param-max", "0.3",
                             "--spin-rad-per-s", "0.03", "--json"))
    mine = rubsim.branches(config, param=key, param_min=0.2, param_max=0.3, spin_rad_per_s=0.03)
    assert isinstance(mine, rubsim.ParameterBranchesResult) and mine.path is None
    # The whole summary, floats bit for bit (both sides print shortest round-trip decimals).
    assert mine.summary == printed
    assert len(printed["branches"]) > 0
    for idx, branch in enumerate(printed["branches"]):
        columns = mine.branches[str(idx)]
        assert columns["parameter"].tolist() == [row[0] for row in branch["table"]]
        assert columns["precession_rad_per_s"].tolist() == [row[1] for row in branch["table"]]
        assert columns["regime"] == [row[3] for row in branch["table"]]
    # Arguments of the other mode, or a missing bound, are refused before any solve.
    with pytest.raises(rubsim.ConfigError, match="give param_max"):
        rubsim.branches(config, param=key, param_min=0.2, spin_rad_per_s=0.03)  # type: ignore[call-overload]
    with pytest.raises(rubsim.ConfigError, match="leave out output"):
        rubsim.branches(config, tmp_path / "x.h5", param=key, param_min=0.2, param_max=0.3,  # type: ignore
                        spin_rad_per_s=0.03)
    with pytest.raises(rubsim.ConfigError, match="param_min = 0.3 param_max = 0.2: must be finite"):
        rubsim.branches(config, param=key, param_min=0.3, param_max=0.2, spin_rad_per_s=0.03)


def test_branches_of_periodic_orbits_in_a_config_key_equal_the_cli(tmp_path):
    # An unbalanced rotor on anisotropic supports: `branches` continues its periodic
    # orbits (the library's choice, the CLI's too), here in a support stiffness below
    # contact (crates/rubsim/tests/rubsim/branches_autonomous.rs checks the closed form).
    base = (ROOT / "configs" / "black-case-a.toml").read_text()
    text = base[:base.index("[sweep]")].replace(
        "stiffness_n_per_m = 1.0\n", "stiffness_x_n_per_m = 1.0\nstiffness_y_n_per_m = 1.5\n", 1)
    text += "\n[[simulate.unbalance]]\nstation_m = 0.0\nmass_eccentricity_kg_m = 1.0\nphase_deg = 0.0\n"
    config = tmp_path / "unbalanced.toml"
    config.write_text(text)
    key = "rotor.supports[0].stiffness_x_n_per_m"
    printed = json.loads(cli("branches", str(config), "--param", key, "--param-min", "0.6", "--param-max",
                             "0.9", "--spin-rad-per-s", "0.3", "--json"))
    mine = rubsim.branches(config, param=key, param_min=0.6, param_max=0.9, spin_rad_per_s=0.3)
    assert printed["method"] == "periodic orbits by shooting"
    assert mine.summary == printed
    assert mine.branches["0"]["parameter"].tolist() == [p["value"] for p in printed["branches"][0]["table"]]
    # In spin: the file's periodic group, the summary the CLI prints.
    printed = json.loads(cli("branches", str(config), "-o", str(tmp_path / "cli.h5"), "--no-figure", "--json",
                             "--spin-min-rad-per-s", "0.3", "--spin-max-rad-per-s", "0.35"))
    mine = rubsim.branches(config, tmp_path / "py.h5", spin_min_rad_per_s=0.3, spin_max_rad_per_s=0.35)
    assert printed["method"] == "periodic orbits by shooting"
    assert {k: v for k, v in mine.summary.items() if k != "output"} == \
        {k: v for k, v in printed.items() if k != "output"}
    assert len(printed["branches"]) == 1
    assert mine.branches["periodic"]["0"]["spin_rad_per_s"].tolist() == \
        [p["spin_rad_per_s"] for p in printed["branches"][0]["table"]]
    assert len(mine.predictions) == 0


# Ctrl-C while the engine of any call runs. A watcher thread of the child prints
# "running" once the main thread has sat, for 30 ms, at one instruction of the rubsim
# function's own code, which only the extension call (GIL released) explains (Python
# code would move on within the 5 ms switch interval); the parent
# then sends SIGINT. The KeyboardInterrupt must come out of that extension call (the
# innermost frame of its traceback is the `_rubsim.` line), and no Rust panic is printed.
WATCHED = """
import sys, threading, time, traceback, rubsim
main = threading.main_thread()
def watch():
    seen, stable = None, 0
    while True:
        top = sys._current_frames().get(main.ident)
        here = None
        if top is not None and top.f_code.co_filename == rubsim.__file__:
            here = (top.f_code.co_name, top.f_lasti)
        stable = stable + 1 if here is not None and here == seen else 0
        if stable == 3:
            print("running", flush=True)
            return
        seen = here
        time.sleep(0.01)
threading.Thread(target=watch, daemon=True).start()
args = sys.argv[1:]
try:
    started = time.monotonic()
    rubsim.{call}
    print("returned after", time.monotonic() - started, "s", flush=True)
except KeyboardInterrupt as error:
    last = traceback.extract_tb(error.__traceback__)[-1]
    print("KeyboardInterrupt in", last.name, "at", (last.line or "").strip(), flush=True)
"""


def interrupted_child(call: str, args) -> tuple:
    child = subprocess.Popen([sys.executable, "-c", WATCHED.replace("{call}", call), *map(str, args)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout is not None
    first = child.stdout.readline().strip()
    if first == "running":
        child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=600)
    return first, out, err, child.returncode


def test_ctrl_c_in_every_call_raises_keyboard_interrupt(tmp_path):
    config = small_case(tmp_path)
    text = config.read_text()
    # Larger grids where a call is too quick to be caught running (the same schema).
    slow_modes = tmp_path / "slow-modes.toml"
    slow_modes.write_text(text.replace("spin_points = 26", "spin_points = 10000"))
    slow_regions = tmp_path / "slow-regions.toml"
    slow_regions.write_text(text.replace("[contact_law]", "[regions]\nwhirl_points = 300000\n"
                                         "whip_precession_points = 30000\n\n[contact_law]"))
    slow_simulate = tmp_path / "slow-simulate.toml"
    assert "duration_s = 60.0" in text
    slow_simulate.write_text(text.replace("duration_s = 60.0", "duration_s = 20000.0", 1))
    transient = tmp_path / "transient.toml"
    assert "run_up_duration_s = 40.0" in TRANSIENT
    transient.write_text(HEAD + "\n" + TRANSIENT.replace("run_up_duration_s = 40.0", "run_up_duration_s = 4000.0"))
    shards = []
    for i in range(2):
        shards.append(tmp_path / f"shard{i}.h5")
        cli("sweep", str(config), "-o", str(shards[-1]), "--no-figure", "--quiet", "--shard", f"{i}/2")
    calls = {
        "modes": ("modes(args[0])", [slow_modes]),
        "regions": ("regions(args[0])", [slow_regions]),
        "simulate": ("simulate(args[0])", [slow_simulate]),
        "sweep": ("sweep(args[0], threads=1)", [config]),
        "sweep (transient)": ("sweep(args[0], threads=1)", [transient]),
        "merge": ("merge(args[:2], args[2])", [*shards, tmp_path / "merged.h5"]),
        # black-case-a's branches take 0.05 s: the two-bushing rotor's take about 1 s (its
        # range) and 0.5 s (the wide coefficient range at 10 rad/s).
        "branches": ("branches(args[0])", [ROOT / "configs" / "study" / "tb-centred.toml"]),
        "branches (param)": ("branches(args[0], param='contacts[*].friction_coefficient', param_min=0.05, "
                             "param_max=0.6, spin_rad_per_s=10.0)",
                             [ROOT / "configs" / "study" / "tb-centred.toml"]),
    }
    for label, (call, args) in calls.items():
        first, out, err, status = interrupted_child(call, args)
        function = call.split("(")[0]
        assert first == "running", f"{label}: not caught running: {first} {out} {err}"
        assert f"KeyboardInterrupt in {function} at " in out and "_rubsim." in out, (label, out, err)
        assert "panic" not in err.lower() and status == 0, (label, err)


def test_every_public_function_has_a_numpydoc_docstring():
    # numpydoc's sections, each with its underline: a function of the package's API
    # documents its parameters, what it returns, what it raises and an example.
    import inspect

    sections = ["Parameters\n----------", "Returns\n-------", "Raises\n------", "Examples\n--------"]
    missing = []
    for name in rubsim.__all__:
        item = getattr(rubsim, name)
        if not inspect.isfunction(item):
            continue
        doc = inspect.cleandoc(item.__doc__ or "")
        missing += [f"{name}: {s.splitlines()[0]}" for s in sections if s not in doc]
    # The result classes' own methods (to_xarray) document their returns, raises and an example.
    for name, method in vars(rubsim.Result).items():
        if inspect.isfunction(method) and not name.startswith("_"):
            doc = inspect.cleandoc(method.__doc__ or "")
            missing += [f"Result.{name}: {s.splitlines()[0]}" for s in sections[1:] if s not in doc]
    assert missing == [], missing
