"""rubsim from Python: rotor-stator rub (dry-friction whirl and whip).

The same engines and files as the ``rubsim`` command line, in-process::

    import rubsim
    case = rubsim.load("configs/black-case-a.toml")     # or a dict in the same schema
    regions = rubsim.regions(case)
    print(regions["summary"]["whirl_bands"])
    run = rubsim.simulate(case, output="run.h5")
    t, n = run["simulate"]["history"]["time_s"], run["simulate"]["history"]["contact-1"]["normal_force_n"]

Each engine function writes the HDF5 file the CLI writes (to ``output``, or to a
temporary file it deletes) and returns it read back as nested dicts: every dataset of
docs/output.md is a numpy array under its name with its unit appended (``time`` in s is
``time_s``, ``spin`` in rad/s is ``spin_rad_per_s``, dimensionless names unchanged),
labels are lists of str, attributes are in ``attrs``; ``summary`` is what
``rubsim <command> --json`` prints. The numbers are the CLI's, bit for bit.

Bad input raises :class:`ConfigError` (a ``ValueError``) whose ``key_path`` names the
key. The GIL is released while the engines run. See docs/python.md.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Union

from . import _rubsim
from ._rubsim import ConfigError

__all__ = [
    "Case",
    "ConfigError",
    "load",
    "modes",
    "regions",
    "simulate",
    "sweep",
    "read",
    "import_ross",
    "import_ross_full",
    "from_ross",
    "to_toml",
    "__version__",
]

__version__ = _rubsim.__version__
#: ROSS versions the importer is tested on.
TESTED_ROSS_VERSIONS = tuple(_rubsim.TESTED_ROSS_VERSIONS)

ConfigLike = Union["Case", str, os.PathLike, Mapping[str, Any]]


class Case:
    """A validated config: its TOML text, its case name and where it came from.

    Build one with :func:`load`. The text is validated exactly as the CLI validates a
    file (same schema, same rules, same messages).
    """

    def __init__(self, text: str, origin: str):
        self.name: str = _rubsim.check_config(text, origin)
        self.text: str = text
        self.origin: str = origin

    def __repr__(self) -> str:
        return f"rubsim.Case({self.name!r} from {self.origin})"


def to_toml(config: Mapping[str, Any]) -> str:
    """The TOML text of a config dict (keys and values as in a config file; ``None``
    values are left out, so the default applies)."""
    if not isinstance(config, Mapping):
        raise TypeError(f"config must be a dict, not {type(config).__name__}")
    return _rubsim.toml_from_dict(dict(config))


def load(config: ConfigLike) -> Case:
    """A :class:`Case` from a config file path, a TOML string holding a config, or a
    dict in the schema of docs/config.md.

    Raises :class:`ConfigError` (with ``key_path``) when the config is refused.
    """
    if isinstance(config, Case):
        return config
    if isinstance(config, Mapping):
        return Case(to_toml(config), "config dict")
    if isinstance(config, (str, os.PathLike)):
        text = os.fspath(config)
        if isinstance(config, str) and "\n" in text:
            return Case(text, "config text")
        path = Path(text)
        try:
            source = path.read_text(encoding="utf-8")
        except OSError as error:
            raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
        return Case(source, str(path))
    raise TypeError(f"config must be a path, TOML text, dict or rubsim.Case, not {type(config).__name__}")


def _command_line(command: str) -> str:
    """What the file's `command_line` attribute records for a Python call."""
    return f"python: rubsim.{command}() in {shlex.quote(sys.argv[0] if sys.argv and sys.argv[0] else 'python')}"


class _Output:
    """The output path: the user's, or one in a temporary folder removed afterwards."""

    def __init__(self, output, command: str, case: Case):
        self.tmp = None
        if output is None:
            self.tmp = tempfile.TemporaryDirectory(prefix="rubsim-")
            self.path = Path(self.tmp.name) / f"{case.name}-{command}.h5"
        else:
            self.path = Path(output)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.tmp is not None:
            self.tmp.cleanup()

    @property
    def kept(self) -> Optional[str]:
        return None if self.tmp is not None else str(self.path)


def _result(summary_json: Optional[str], tree: dict, output: Optional[str], **extra) -> dict:
    result = dict(tree)
    result["summary"] = None if summary_json is None else json.loads(summary_json)
    result["output"] = output
    result.update(extra)
    return result


def modes(config: ConfigLike, output=None, *, force: bool = False, figures: bool = False) -> dict:
    """Campbell diagrams of the rotor alone, the stator alone and the pinned system
    (``rubsim modes``). Returns ``{"modes": {...}, "attrs": {...}, "summary": {...},
    "output": path or None}``; e.g. ``result["modes"]["pinned"]["forward_frequency_rad_per_s"]``
    has shape ``(n_spin, k)``."""
    case = load(config)
    with _Output(output, "modes", case) as out:
        summary, tree = _rubsim.modes(case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("modes"))
        return _result(summary, tree, out.kept)


def regions(config: ConfigLike, output=None, *, force: bool = False, figures: bool = False) -> dict:
    """Analytic whirl bands, whip and mixed solutions, the μ × W and spin maps
    (``rubsim regions``, physics.md §2)."""
    case = load(config)
    with _Output(output, "regions", case) as out:
        summary, tree = _rubsim.regions(case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("regions"))
        return _result(summary, tree, out.kept)


def simulate(
    config: ConfigLike,
    output=None,
    *,
    spin_rad_per_s: Optional[float] = None,
    force: bool = False,
    figures: bool = False,
) -> dict:
    """One nonlinear time integration with contact (``rubsim simulate``); the history
    is under ``result["simulate"]["history"]`` (``time_s``, per contact
    ``displacement_x_m``, ``normal_force_n``, …). ``spin_rad_per_s`` overrides the
    ``[simulate]`` spin. ``result["warnings"]`` lists settings the run changed."""
    case = load(config)
    with _Output(output, "simulate", case) as out:
        summary, tree, warnings = _rubsim.simulate(
            case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("simulate"), spin_rad_per_s
        )
        return _result(summary, tree, out.kept, warnings=list(warnings))


def sweep(
    config: ConfigLike,
    output=None,
    *,
    threads: Optional[int] = None,
    resume: bool = False,
    retry_failed: bool = False,
    shard: Optional[str] = None,
    progress: Optional[Callable[[dict], None]] = None,
    force: bool = False,
    figures: bool = False,
) -> dict:
    """Speed-up/speed-down sweeps over the config's grid (``rubsim sweep``).

    The map is persisted to ``output`` after every finished sweep. ``resume=True``
    continues an interrupted map in ``output``; ``shard="i/N"`` runs one shard;
    ``threads`` (default all cores) never changes the numbers. ``progress`` is called
    with an event dict (``event`` is ``"start"``, ``"speed"``, ``"sweep"`` or
    ``"note"``; a ``"speed"`` event has ``job_id``, ``spin_rad_per_s``,
    ``speeds_done``, ``speeds_total``).

    Ctrl-C (or any exception raised by ``progress``) stops the map: no new sweep starts,
    the running ones finish and are written, then the exception is raised; ``output``
    is then a valid map that ``resume=True`` completes. Without ``output`` the map is
    in a temporary file and nothing is kept.
    """
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ConfigError(f"threads = {threads!r}: must be an integer >= 1")
    if resume and force:
        raise ConfigError("resume and force: give one (resume continues the file, force starts it again)")
    if retry_failed and not resume:
        raise ConfigError("retry_failed needs resume=True")
    if resume and output is None:
        raise ConfigError("resume=True needs output= (the file to continue)")
    case = load(config)
    with _Output(output, "sweep", case) as out:
        summary, tree, notes = _rubsim.sweep(
            case.text,
            case.origin,
            out.path,
            force,
            figures and out.kept is not None,
            _command_line("sweep"),
            resume,
            retry_failed,
            threads,
            shard,
            progress,
        )
        return _result(summary, tree, out.kept, notes=list(notes))


def read(path) -> dict:
    """Any rubsim HDF5 file (from the CLI or from this package) as the nested dicts the
    engine functions return (without ``summary``)."""
    return _rubsim.read_file(Path(path))


def import_ross(path, *, name: Optional[str] = None, speed_rad_per_s: Optional[float] = None) -> dict:
    """A rotor saved by ROSS (``Rotor.save``, TOML) as a rubsim config dict, like
    ``rubsim import-ross``: the rotor is complete; add ``stator`` and ``contacts``
    (see docs/ross.md) before :func:`load`. ``speed_rad_per_s`` interpolates
    speed-dependent bearing coefficients (without it such bearings are refused).
    The importer's notes (ignored axial coefficients, interpolated bearings) are in
    :func:`import_ross_full`'s result."""
    return import_ross_full(path, name=name, speed_rad_per_s=speed_rad_per_s)["config"]


def import_ross_full(path, *, name: Optional[str] = None, speed_rad_per_s: Optional[float] = None) -> dict:
    """:func:`import_ross` with everything: ``config`` (dict), ``text`` (the TOML that
    ``rubsim import-ross`` writes, stator/contacts template as comments), ``notes``
    and ``ross_version``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from None
    if name is None:
        name = "".join(c if c.isascii() and (c.isalnum() or c in "-_") else "-" for c in path.stem)[:64].strip("-") or "ross-rotor"
    config, toml_text, notes, version = _rubsim.import_ross(text, name, path.name, speed_rad_per_s)
    return {"config": config, "text": toml_text, "notes": list(notes), "ross_version": version}


def from_ross(rotor, *, name: str = "ross-rotor", speed_rad_per_s: Optional[float] = None) -> dict:
    """A live ROSS ``Rotor`` as a rubsim config dict (rotor only; add ``stator`` and
    ``contacts``). The rotor is saved with ``rotor.save`` to a temporary TOML file and
    converted by the same importer as ``rubsim import-ross``, so elements rubsim cannot
    represent are refused by name (:class:`ConfigError`)."""
    if not hasattr(rotor, "save"):
        raise TypeError(f"from_ross needs a ross.Rotor (with .save), not {type(rotor).__name__}")
    with tempfile.TemporaryDirectory(prefix="rubsim-ross-") as folder:
        saved = Path(folder) / f"{name}.toml"
        rotor.save(saved)
        return import_ross(saved, name=name, speed_rad_per_s=speed_rad_per_s)
