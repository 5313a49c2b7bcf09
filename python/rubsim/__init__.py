"""rubsim from Python: rotor-stator rub (dry-friction whirl and whip).

The same engines and files as the ``rubsim`` command line, in-process::

    import rubsim
    case = rubsim.load("configs/black-case-a.toml")     # a path or a dict; loads(text) for TOML text
    regions = rubsim.regions(case)
    print(regions.summary["whirl_bands"])
    run = rubsim.simulate(case, output="run.h5", progress=print)
    t, n = run.history.time_s, run.history["contact-1"].normal_force_n

Each engine function writes the HDF5 file the CLI writes (to ``output``, or to a
temporary file it deletes) and returns it read back whole as a typed result
(:class:`SimulateResult`, …): ``.data`` holds every dataset of docs/output.md as a numpy
array under its name with its unit appended (``time`` in s is ``time_s``, ``spin`` in
rad/s is ``spin_rad_per_s``), a single number as a ``float``, regime codes as ``int64``
(:class:`Regime`); ``.summary`` is what ``rubsim <command> --json`` prints (angles in
radians); ``.attrs`` the provenance; ``.path`` the file. The numbers are the CLI's, bit
for bit.

Errors are :class:`Error`: :class:`ConfigError` (a ``ValueError``, with ``key_path``),
:class:`IntegrationError`, :class:`OutputExistsError` (a ``FileExistsError``). Ctrl-C
raises ``KeyboardInterrupt``. The GIL is released while the engines run. See
docs/python.md.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union, overload

from . import _rubsim
from ._errors import ConfigError, Error, IntegrationError, OutputExistsError
from ._results import (
    BranchesResult,
    ContactRegime,
    Group,
    MergeResult,
    ModesResult,
    ParameterBranchesResult,
    RegionsResult,
    Regime,
    Result,
    SimulateResult,
    SweepResult,
    TransientResult,
)

__all__ = [
    "Case",
    "Error",
    "ConfigError",
    "IntegrationError",
    "OutputExistsError",
    "Regime",
    "ContactRegime",
    "Group",
    "Result",
    "ModesResult",
    "RegionsResult",
    "SimulateResult",
    "SweepResult",
    "TransientResult",
    "MergeResult",
    "BranchesResult",
    "ParameterBranchesResult",
    "load",
    "loads",
    "modes",
    "regions",
    "simulate",
    "sweep",
    "merge",
    "branches",
    "read",
    "import_ross",
    "import_ross_full",
    "from_ross",
    "to_toml",
    "__version__",
]

__version__: str = _rubsim.__version__
#: ROSS versions the importer is tested on.
TESTED_ROSS_VERSIONS = tuple(_rubsim.TESTED_ROSS_VERSIONS)

#: What the engine functions accept as a config: a :class:`Case`, a path to a config
#: file, or a dict in the schema of docs/config.md.
ConfigLike = Union["Case", str, "os.PathLike[str]", Mapping[str, Any]]
#: What ``output=`` accepts: a path, or None for a temporary file.
PathLike = Union[str, "os.PathLike[str]"]
#: A progress callback: called with one event dict at a time.
Progress = Callable[[Dict[str, Any]], None]


class Case:
    """A validated config: its TOML text, its case name and where it came from.

    Build one with :func:`load` (a file or a dict) or :func:`loads` (TOML text). The
    text is validated exactly as the CLI validates a file (same schema, same rules,
    same messages).

    Attributes
    ----------
    name : str
        The case name (``name`` of the config).
    text : str
        The TOML text.
    origin : str
        Where it came from (a path, ``config dict`` or ``config text``); messages cite it.
    """

    def __init__(self, text: str, origin: str) -> None:
        self.name: str = _rubsim.check_config(text, origin)
        self.text: str = text
        self.origin: str = origin

    def __repr__(self) -> str:
        return f"rubsim.Case({self.name!r} from {self.origin})"


def to_toml(config: Mapping[str, Any]) -> str:
    """The TOML text of a config dict.

    Parameters
    ----------
    config : dict
        Keys and values as in a config file (docs/config.md); ``None`` values are left
        out, so the default applies.

    Returns
    -------
    str
        TOML text; line numbers in :class:`ConfigError` messages about a dict count its lines.

    Raises
    ------
    ConfigError
        A value TOML cannot hold, with its ``key_path``.
    TypeError
        ``config`` is not a dict.

    Examples
    --------
    >>> print(rubsim.to_toml({"schema_version": 1, "name": "x"}))
    """
    if not isinstance(config, Mapping):
        raise TypeError(f"config must be a dict, not {type(config).__name__}")
    return _rubsim.toml_from_dict(dict(config))


def load(config: ConfigLike) -> Case:
    """A :class:`Case` from a config file or a dict.

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        A path to a TOML config file, or a dict in the schema of docs/config.md (a
        :class:`Case` is returned as is). For TOML text use :func:`loads`.

    Returns
    -------
    Case

    Raises
    ------
    ConfigError
        The file cannot be read (``key_path`` None) or the config is refused
        (``key_path`` names the key).

    Examples
    --------
    >>> case = rubsim.load("configs/black-case-a.toml")
    >>> case.name
    'black-case-a'
    """
    if isinstance(config, Case):
        return config
    if isinstance(config, Mapping):
        return Case(to_toml(config), "config dict")
    if isinstance(config, (str, os.PathLike)):
        path = Path(os.fspath(config))
        try:
            source = path.read_text(encoding="utf-8")
        except (OSError, ValueError) as error:
            hint = " (TOML text? use rubsim.loads)" if isinstance(config, str) and "\n" in config else ""
            reason = error.strerror if isinstance(error, OSError) and error.strerror else error
            raise ConfigError(f"{str(path)[:200]}: cannot read: {reason}{hint}") from None
        return Case(source, str(path))
    raise TypeError(f"config must be a path, a dict or a rubsim.Case, not {type(config).__name__}")


def loads(text: str) -> Case:
    """A :class:`Case` from TOML text (the contents of a config file).

    Parameters
    ----------
    text : str
        TOML in the schema of docs/config.md.

    Returns
    -------
    Case

    Raises
    ------
    ConfigError
        The config is refused (``key_path`` names the key; line numbers count lines of ``text``).

    Examples
    --------
    >>> case = rubsim.loads(Path("configs/black-case-a.toml").read_text())
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be str, not {type(text).__name__}")
    return Case(text, "config text")


def _command_line(command: str) -> str:
    """What the file's `command_line` attribute records for a Python call."""
    return f"python: rubsim.{command}() in {shlex.quote(sys.argv[0] if sys.argv and sys.argv[0] else 'python')}"


class _Output:
    """The output path: the user's, or one in a temporary folder removed afterwards."""

    def __init__(self, output: Optional[PathLike], stem: str) -> None:
        self.tmp: Optional[tempfile.TemporaryDirectory[str]] = None
        if output is None:
            self.tmp = tempfile.TemporaryDirectory(prefix="rubsim-")
            self.path = Path(self.tmp.name) / f"{stem}.h5"
        else:
            self.path = Path(output)

    def __enter__(self) -> "_Output":
        return self

    def __exit__(self, *exc: object) -> None:
        if self.tmp is not None:
            self.tmp.cleanup()

    @property
    def kept(self) -> Optional[str]:
        return None if self.tmp is not None else str(self.path)


def _refuse_existing(out: _Output, force: bool) -> None:
    """The CLI's check before any work: an existing output needs ``force=True``."""
    if out.kept is not None and out.path.exists() and not force:
        raise OutputExistsError(f"{out.path} exists; pass force=True to overwrite it")


def _summary(summary_json: Optional[str]) -> Optional[Dict[str, Any]]:
    return None if summary_json is None else json.loads(summary_json)


def modes(config: ConfigLike, output: Optional[PathLike] = None, *, force: bool = False,
          figures: bool = False) -> ModesResult:
    """Campbell diagrams of the rotor alone, the stator alone and the pinned system
    (``rubsim modes``).

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        The case (see :func:`load`).
    output : str or os.PathLike, optional
        The HDF5 file to write; without it a temporary file, removed.
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's PNG beside ``output`` (only with ``output``).

    Returns
    -------
    ModesResult
        ``result.modes["pinned"]["forward_frequency_rad_per_s"]`` has shape ``(n_spin, k)``.

    Raises
    ------
    ConfigError, OutputExistsError, IntegrationError

    Examples
    --------
    >>> campbell = rubsim.modes("configs/black-case-a.toml").modes["pinned"]
    """
    case = load(config)
    with _Output(output, f"{case.name}-modes") as out:
        _refuse_existing(out, force)
        summary, tree = _rubsim.modes(case.text, case.origin, out.path, force, figures and out.kept is not None,
                                      _command_line("modes"))
        return ModesResult(tree, _summary(summary), out.kept)


def regions(config: ConfigLike, output: Optional[PathLike] = None, *, force: bool = False,
            figures: bool = False) -> RegionsResult:
    """Analytic whirl bands, whip and mixed solutions, the μ × W and spin maps
    (``rubsim regions``, physics.md §2).

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        The case (see :func:`load`).
    output : str or os.PathLike, optional
        The HDF5 file to write; without it a temporary file, removed.
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's PNGs beside ``output`` (only with ``output``).

    Returns
    -------
    RegionsResult
        ``result.summary["whirl_bands"]`` lists the bands (rad/s).

    Raises
    ------
    ConfigError, OutputExistsError, IntegrationError

    Examples
    --------
    >>> rubsim.regions(case).summary["whirl_bands"]
    """
    case = load(config)
    with _Output(output, f"{case.name}-regions") as out:
        _refuse_existing(out, force)
        summary, tree = _rubsim.regions(case.text, case.origin, out.path, force, figures and out.kept is not None,
                                        _command_line("regions"))
        return RegionsResult(tree, _summary(summary), out.kept)


def simulate(
    config: ConfigLike,
    output: Optional[PathLike] = None,
    *,
    spin_rad_per_s: Optional[float] = None,
    progress: Optional[Progress] = None,
    force: bool = False,
    figures: bool = False,
) -> SimulateResult:
    """One nonlinear time integration with contact (``rubsim simulate``).

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        The case (see :func:`load`); it needs a ``[simulate]`` section.
    output : str or os.PathLike, optional
        The HDF5 file to write; without it a temporary file, removed.
    spin_rad_per_s : float, optional
        Overrides the ``[simulate]`` spin (``--spin-rad-per-s``).
    progress : callable, optional
        Called about a thousand times per run with ``{"event": "time", "run":
        "simulate", "time_s", "end_time_s", "spin_rad_per_s"}`` (simulated time), on
        the calling thread. An exception it raises is re-raised when the run ends.
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's PNGs beside ``output`` (only with ``output``).

    Returns
    -------
    SimulateResult
        ``.history`` (``time_s``, per contact ``displacement_x_m``, ``normal_force_n``,
        …), ``.analysis``, ``.regime``, ``.warnings`` (settings the run changed).

    Raises
    ------
    ConfigError
        The config is refused, or has no ``[simulate]``.
    OutputExistsError
        ``output`` exists and ``force`` is False.
    IntegrationError
        The integration failed.
    KeyboardInterrupt
        Ctrl-C during the run: raised when the integration returns (it is not cut
        short; nothing is returned, the file is complete if ``output`` was given).

    Examples
    --------
    >>> run = rubsim.simulate(case, progress=lambda e: print(e["time_s"], end="\\r"))
    >>> run.regime, run.analysis["mean_spin_rad_per_s"]
    """
    case = load(config)
    with _Output(output, f"{case.name}-simulate") as out:
        _refuse_existing(out, force)
        summary, tree, warnings = _rubsim.simulate(
            case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("simulate"),
            spin_rad_per_s, progress,
        )
        return SimulateResult(tree, _summary(summary), out.kept, list(warnings))


def sweep(
    config: ConfigLike,
    output: Optional[PathLike] = None,
    *,
    threads: Optional[int] = None,
    resume: bool = False,
    retry_failed: bool = False,
    shard: Optional[str] = None,
    stepped: Optional[PathLike] = None,
    stepped_grid: Optional[int] = None,
    allow_foreign_map: bool = False,
    progress: Optional[Progress] = None,
    force: bool = False,
    figures: bool = False,
) -> Union[SweepResult, TransientResult]:
    """Speed sweeps over the config's grid (``rubsim sweep``): stepped and ramped maps,
    or a transient sweep (``[sweep] mode = "transient"``: a free-spin run-up and
    coast-down).

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        The case (see :func:`load`); it needs a ``[sweep]`` section.
    output : str or os.PathLike, optional
        The HDF5 file; without it a temporary file, removed. A stepped or ramped map is
        persisted to it after every finished sweep.
    threads : int, optional
        Worker threads (default all cores); never changes the numbers.
    resume, retry_failed : bool
        Continue an interrupted map in ``output`` (run only its missing sweeps; with
        ``retry_failed`` also the failed ones). Stepped and ramped maps only.
    shard : str, optional
        ``"i/N"``: run one deterministic shard (merge them with :func:`merge`).
    stepped, stepped_grid : optional
        Transient sweeps only: a stepped map (its file) whose jumps are shown beside
        the transient's, and its grid point (``--stepped``, ``--stepped-grid``).
    allow_foreign_map : bool
        Transient sweeps only: read a ``stepped`` map of another model (or one without
        a model digest) instead of refusing it (``--allow-foreign-map``).
    progress : callable, optional
        Called with event dicts on the calling thread: for a map ``"start"``,
        ``"speed"`` (``job_id``, ``spin_rad_per_s``, ``speeds_done``,
        ``speeds_total``), ``"sweep"`` and ``"note"``; for a transient sweep
        ``"time"`` events (``run`` is ``"run-up"`` or ``"coast-down"``, ``time_s``,
        ``end_time_s``, ``spin_rad_per_s``).
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's PNGs beside ``output`` (only with ``output``).

    Returns
    -------
    SweepResult or TransientResult
        A map: ``.jobs["job_<id>"]`` (per-speed columns), ``.summary["grid"]``,
        ``.notes``. A transient sweep: ``.transient``.

    Raises
    ------
    ConfigError
        A refused config or argument (``threads=0``, ``resume`` with ``force``, …).
    OutputExistsError
        ``output`` exists and neither ``force`` nor ``resume`` is given.
    IntegrationError
        A run failed (a map records failed sweeps in the file instead).
    KeyboardInterrupt
        Ctrl-C. A map stops at the next finished speed: no new sweep starts, the running
        ones finish and are written, so ``output`` is a valid map that ``resume=True``
        completes. A transient sweep raises it when its runs end, writing nothing.

    Examples
    --------
    >>> result = rubsim.sweep(case, "map.h5", progress=print)
    >>> result.jobs["job_0"]["spin_rad_per_s"]
    """
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise ConfigError(f"threads = {threads!r}: must be an integer >= 1")
    if resume and force:
        raise ConfigError("resume and force: give one (resume continues the file, force starts it again)")
    if retry_failed and not resume:
        raise ConfigError("retry_failed needs resume=True")
    if resume and output is None:
        raise ConfigError("resume=True needs output= (the file to continue)")
    case = load(config)
    with _Output(output, f"{case.name}-sweep") as out:
        if _rubsim.is_transient(case.text, case.origin):
            for name, given in [("resume", resume), ("retry_failed", retry_failed), ("shard", shard is not None)]:
                if given:
                    raise ConfigError(
                        f"{name}: a transient sweep ([sweep] mode = \"transient\") is one run-up and one "
                        "coast-down written whole at the end; it has no resumable map or shards")
            _refuse_existing(out, force)
            summary, tree = _rubsim.transient(
                case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("sweep"),
                threads, None if stepped is None else Path(stepped), stepped_grid, progress, allow_foreign_map,
            )
            return TransientResult(tree, _summary(summary), out.kept)
        if stepped is not None or stepped_grid is not None or allow_foreign_map:
            raise ConfigError("stepped: only a transient sweep ([sweep] mode = \"transient\") shows a stepped "
                              "sweep's jumps beside its own")
        if not resume:
            _refuse_existing(out, force)
        stopped_or_summary, tree, notes = _rubsim.sweep(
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
        return SweepResult(tree, _summary(stopped_or_summary), out.kept, list(notes))


def merge(inputs: Sequence[PathLike], output: PathLike, *, allow_partial: bool = False, force: bool = False,
          figures: bool = False) -> MergeResult:
    """Merges the shard files of one map (``sweep(..., shard="i/N")``) into one map,
    as ``rubsim merge`` does.

    Parameters
    ----------
    inputs : sequence of str or os.PathLike
        The shard files, all of one config.
    output : str or os.PathLike
        The merged map.
    allow_partial : bool
        Write the merge even when jobs are missing from the inputs (marked 0 in
        ``sweep/job_done``); ``--allow-partial``.
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's PNGs beside ``output``.

    Returns
    -------
    MergeResult
        The merged map, as :func:`sweep` returns it; ``.warnings`` the CLI's warnings.

    Raises
    ------
    ConfigError
        Inputs of different configs or plans, a job whose numbers differ, missing jobs
        without ``allow_partial``, no inputs.
    OutputExistsError
        ``output`` exists and ``force`` is False.

    Examples
    --------
    >>> parts = [rubsim.sweep(case, f"part{i}.h5", shard=f"{i}/2").path for i in range(2)]
    >>> rubsim.merge(parts, "map.h5").jobs
    """
    paths = [Path(os.fspath(p)) for p in inputs]
    if not paths:
        raise ConfigError("merge: give one or more shard files")
    target = Path(os.fspath(output))
    if target.exists() and not force:
        raise OutputExistsError(f"{target} exists; pass force=True to overwrite it")
    summary, tree, warnings = _rubsim.merge(paths, target, force, figures, _command_line("merge"), allow_partial)
    return MergeResult(tree, _summary(summary), str(target), list(warnings))


@overload
def branches(config: ConfigLike, output: Optional[PathLike] = None, *, spin_min_rad_per_s: Optional[float] = None,
             spin_max_rad_per_s: Optional[float] = None, sweep: Optional[PathLike] = None,
             allow_foreign_map: bool = False, param: None = None, param_min: None = None,
             param_max: None = None, spin_rad_per_s: None = None, force: bool = False,
             figures: bool = False) -> BranchesResult: ...


@overload
def branches(config: ConfigLike, output: None = None, *, spin_min_rad_per_s: None = None,
             spin_max_rad_per_s: None = None, sweep: None = None, allow_foreign_map: bool = False,
             param: str, param_min: float, param_max: float, spin_rad_per_s: float, force: bool = False,
             figures: bool = False) -> ParameterBranchesResult: ...


def branches(
    config: ConfigLike,
    output: Optional[PathLike] = None,
    *,
    spin_min_rad_per_s: Optional[float] = None,
    spin_max_rad_per_s: Optional[float] = None,
    sweep: Optional[PathLike] = None,
    allow_foreign_map: bool = False,
    param: Optional[str] = None,
    param_min: Optional[float] = None,
    param_max: Optional[float] = None,
    spin_rad_per_s: Optional[float] = None,
    force: bool = False,
    figures: bool = False,
) -> Union[BranchesResult, ParameterBranchesResult]:
    """Steady whirl and whip of the compliant contact model traced with their stability
    (``rubsim branches``, docs/analytic.md): in spin, or with ``param`` in a config key
    at a fixed spin (``rubsim branches --param``).

    Parameters
    ----------
    config : str, os.PathLike, dict or Case
        The case (see :func:`load`); it needs ``[contact_law]``.
    output : str or os.PathLike, optional
        The HDF5 file to write (in spin); without it a temporary file, removed. A
        continuation in ``param`` writes no file: give no ``output`` then.
    spin_min_rad_per_s, spin_max_rad_per_s : float, optional
        The spin range; default the ``[sweep]`` range (``--spin-min-rad-per-s``,
        ``--spin-max-rad-per-s``).
    sweep : str or os.PathLike, optional
        A sweep map whose simulated points (grid point 0) are drawn on the figure
        (``--sweep``; read only with ``figures=True``).
    allow_foreign_map : bool
        Draw a ``sweep`` map of another model with a warning instead of refusing it.
    param : str, optional
        Continue in this numeric config key instead of spin, a key path as in
        ``[sweep.grid]`` (``"contacts[*].friction_coefficient"``); needs ``param_min``,
        ``param_max`` and ``spin_rad_per_s``.
    param_min, param_max : float, optional
        The key's range, in its unit.
    spin_rad_per_s : float, optional
        The fixed spin of a ``param`` continuation.
    force : bool
        Overwrite an existing ``output``.
    figures : bool
        Write the CLI's bifurcation figure beside ``output`` (only with ``output``).

    Returns
    -------
    BranchesResult or ParameterBranchesResult
        In spin: ``.branches["0"]["spin_rad_per_s"]``, ``.predictions``,
        ``.summary["jump_up"]``, ``.warnings``. In a key: ``.branches["0"]["parameter"]``
        and the ``--json`` summary.

    Raises
    ------
    ConfigError
        A refused config or argument (no spin range, ``param`` without its range, a key
        that is not numeric). A model with anisotropy, unbalance or gravity is traced by
        periodic orbits, as ``rubsim branches`` does (``summary["method"]``).
    OutputExistsError
        ``output`` exists and ``force`` is False.
    IntegrationError
        The steady solver failed.
    KeyboardInterrupt
        Ctrl-C: raised when the solver returns.

    Examples
    --------
    >>> steady = rubsim.branches(case)
    >>> steady.summary["jump_up"], steady.branches["0"]["stable"]
    >>> in_mu = rubsim.branches(case, param="contacts[*].friction_coefficient",
    ...                         param_min=0.1, param_max=0.3, spin_rad_per_s=0.03)
    """
    case = load(config)
    if param is not None:
        given = [name for name, value in [("output", output), ("sweep", sweep),
                                          ("spin_min_rad_per_s", spin_min_rad_per_s),
                                          ("spin_max_rad_per_s", spin_max_rad_per_s)] if value is not None]
        if given:
            raise ConfigError(f"param: a continuation in a config key writes no file and has no spin range; "
                              f"leave out {', '.join(given)}")
        missing = [name for name, value in [("param_min", param_min), ("param_max", param_max),
                                            ("spin_rad_per_s", spin_rad_per_s)] if value is None]
        if missing:
            raise ConfigError(f"param = {param!r}: give {', '.join(missing)} too")
        assert param_min is not None and param_max is not None and spin_rad_per_s is not None
        summary = _rubsim.branches_parameter(case.text, case.origin, param, float(param_min), float(param_max),
                                             float(spin_rad_per_s))
        return ParameterBranchesResult(json.loads(summary))
    for name, value in [("param_min", param_min), ("param_max", param_max), ("spin_rad_per_s", spin_rad_per_s)]:
        if value is not None:
            raise ConfigError(f"{name}: only with param= (a continuation in a config key)")
    with _Output(output, f"{case.name}-branches") as out:
        _refuse_existing(out, force)
        summary_json, tree, warnings = _rubsim.branches(
            case.text, case.origin, out.path, force, figures and out.kept is not None, _command_line("branches"),
            spin_min_rad_per_s, spin_max_rad_per_s, None if sweep is None else Path(os.fspath(sweep)),
            allow_foreign_map,
        )
        return BranchesResult(tree, _summary(summary_json), out.kept, list(warnings))


def read(path: PathLike) -> Result:
    """Any rubsim HDF5 file (from the CLI or from this package) as a result.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Result
        Its ``summary`` is None (the file holds the data, not the printed summary).

    Raises
    ------
    FileNotFoundError
        No such file.
    Error
        The file is not one rubsim can read.

    Examples
    --------
    >>> rubsim.read("map.h5").data["sweep"]["job_done"]
    """
    target = Path(os.fspath(path))
    if not target.is_file():
        raise FileNotFoundError(f"{target}: no such file")
    return Result(_rubsim.read_file(target), None, str(target))


def import_ross(path: PathLike, *, name: Optional[str] = None,
                speed_rad_per_s: Optional[float] = None) -> Dict[str, Any]:
    """A rotor saved by ROSS (``Rotor.save``, TOML) as a rubsim config dict, like
    ``rubsim import-ross``.

    Parameters
    ----------
    path : str or os.PathLike
        The ROSS TOML file.
    name : str, optional
        The case name (default: from the file name).
    speed_rad_per_s : float, optional
        Interpolates speed-dependent bearing coefficients at this speed (without it
        such bearings are refused).

    Returns
    -------
    dict
        The rotor is complete; add ``stator`` and ``contacts`` (docs/ross.md) before
        :func:`load`. The importer's notes are in :func:`import_ross_full`'s result.

    Raises
    ------
    ConfigError
        The file cannot be read, holds an element rubsim cannot represent (named), or
        ``speed_rad_per_s`` is negative or not finite.
    IntegrationError
        The imported rotor does not validate (a defect of the importer, to report).

    Examples
    --------
    >>> config = rubsim.import_ross("rotor.toml", speed_rad_per_s=100.0)
    """
    config: Dict[str, Any] = import_ross_full(path, name=name, speed_rad_per_s=speed_rad_per_s)["config"]
    return config


def import_ross_full(path: PathLike, *, name: Optional[str] = None,
                     speed_rad_per_s: Optional[float] = None) -> Dict[str, Any]:
    """:func:`import_ross` with everything.

    Parameters
    ----------
    path, name, speed_rad_per_s
        As for :func:`import_ross`.

    Returns
    -------
    dict
        ``config`` (dict), ``text`` (the TOML that ``rubsim import-ross`` writes,
        stator/contacts template as comments), ``notes`` (list of str) and
        ``ross_version``.

    Raises
    ------
    ConfigError
        As for :func:`import_ross`.

    Examples
    --------
    >>> rubsim.import_ross_full("rotor.toml")["notes"]
    """
    config, toml_text, notes, version = _rubsim.import_ross(Path(os.fspath(path)), name, speed_rad_per_s)
    return {"config": config, "text": toml_text, "notes": list(notes), "ross_version": version}


def from_ross(rotor: Any, *, name: str = "ross-rotor", speed_rad_per_s: Optional[float] = None) -> Dict[str, Any]:
    """A live ROSS ``Rotor`` as a rubsim config dict (rotor only).

    Parameters
    ----------
    rotor : ross.Rotor
        Anything with ``.save(path)`` writing ROSS's TOML.
    name : str
        The case name.
    speed_rad_per_s : float, optional
        As for :func:`import_ross`.

    Returns
    -------
    dict
        As :func:`import_ross`: add ``stator`` and ``contacts``.

    Raises
    ------
    ConfigError
        An element rubsim cannot represent (named).
    TypeError
        ``rotor`` has no ``save``.

    Examples
    --------
    >>> config = rubsim.from_ross(ross.rotor_example(), speed_rad_per_s=100.0)
    """
    if not hasattr(rotor, "save"):
        raise TypeError(f"from_ross needs a ross.Rotor (with .save), not {type(rotor).__name__}")
    with tempfile.TemporaryDirectory(prefix="rubsim-ross-") as folder:
        saved = Path(folder) / f"{name}.toml"
        rotor.save(saved)
        return import_ross(saved, name=name, speed_rad_per_s=speed_rad_per_s)
