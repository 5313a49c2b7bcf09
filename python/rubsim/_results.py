"""The typed results of the engine functions: one small class per command over the
file it wrote, read back whole (docs/python.md, "Results")."""

from __future__ import annotations

import enum
import math
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Set

import numpy as np

__all__ = [
    "Group",
    "Regime",
    "ContactRegime",
    "Result",
    "ModesResult",
    "RegionsResult",
    "SimulateResult",
    "SweepResult",
    "TransientResult",
    "MergeResult",
    "BranchesResult",
    "ParameterBranchesResult",
]


class Regime(enum.IntEnum):
    """System state codes of the ``regime`` datasets (docs/output.md, physics.md §4).

    Examples
    --------
    >>> rubsim.Regime(3).name
    'WHIP'
    """

    NO_CONTACT = 0
    INTERMITTENT_RUB = 1
    WHIRL = 2
    WHIP = 3
    SINGLE_CONTACT_WHIRL = 4
    MIXED = 5
    MODULATED_WHIP = 6


class ContactRegime(enum.IntEnum):
    """Contact state codes of the per-contact ``regime`` datasets (``contact_<j>/regime``,
    docs/output.md, physics.md §4)."""

    OPEN = 0
    INTERMITTENT = 1
    ROLLING = 2
    SLIPPING_FORWARD = 3
    SLIPPING_BACKWARD = 4


class Group(Dict[str, Any]):
    """A group of the file: a dict whose keys also read as attributes
    (``run.data.simulate.history.time_s`` is ``run.data["simulate"]["history"]["time_s"]``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"no {name!r} in this group (keys: {', '.join(sorted(self))})") from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | {k for k in self if k.isidentifier()})


# Datasets of shape (1,) that docs/output.md lists as single numbers, as
# (parent group, name before the unit suffix). A parent of "*" is any group; "job_*" a
# sweep job, "run" a transient run, "contact" a contact group of `analysis`.
_SCALAR_GROUPS = {"resolved", "free_spin", "stats", "analysis", "contact", "stepped"}
_SCALAR_NAMES: Dict[str, Set[str]] = {
    "reduction": {"cutoff", "max_relative_error", "max_relative_error_half_band", "loaded_frequency",
                  "reduced_loaded_frequency", "max_relative_error_to_loaded"},
    "sweep": {"n_jobs", "n_grid_points"},
    "job": {"job_id", "grid_idx", "slip_scale", "failure_spin", "analytic_whip_precession",
            "analytic_radius_to_clearance", "analytic_contact_stiffness", "relative_tolerance",
            "absolute_tolerance"},
    "steady": {"branches"},
    "convergence": {"spin_tolerance"},
    "branch": {"parent"},
    "station": {"station"},
    "transient": {"window", "slip_scale", "jump_up", "jump_down", "jump_up_uncertainty",
                  "jump_down_uncertainty", "hysteresis", "lower_exit", "up_entry"},
    "run": {"duration", "steps", "rhs_calls", "start_imperfection", "polar_inertia", "bearing_drag",
            "start_spin", "final_spin", "drive_equilibrium_spin", "drive_work", "bearing_work",
            "friction_spin_work", "friction_lateral_work", "normal_work", "damper_dissipation",
            "normal_dissipation", "lateral_kinetic_change", "potential_change", "spin_kinetic_change",
            "contact_elastic_change", "energy_residual", "energy_relative_residual"},
}


def _base_name(key: str, names: Set[str]) -> bool:
    """Whether `key` (a name with its unit appended: `duration_s`) is one of `names`."""
    return any(key == n or key.startswith(n + "_") for n in names)


def _kind(path: List[str]) -> str:
    """What the group at `path` is, for the scalar table."""
    if not path:
        return "root"
    last = path[-1]
    parent = path[-2] if len(path) > 1 else ""
    if last.startswith("job_") and parent == "jobs":
        return "job"
    if parent == "transient" and last not in {"stepped"}:
        return "run"
    if parent == "analysis":
        return "contact"
    if last.startswith("station_"):
        return "station"
    if parent == "branches" and last.isdigit():
        return "branch"
    return last


def _is_scalar(path: List[str], key: str, value: np.ndarray) -> bool:
    if value.shape != (1,):
        return False
    kind = _kind(path)
    if kind in _SCALAR_GROUPS:
        return True
    names = _SCALAR_NAMES.get(kind)
    return names is not None and _base_name(key, names)


def _contact_group(name: str) -> bool:
    return name.startswith("contact_") or name.startswith("contact-")


def _as_codes(value: np.ndarray) -> np.ndarray:
    """Float regime codes as an int64 array (left float if any is not an integer, as a
    NaN of a missing row)."""
    if value.size and not (np.all(np.isfinite(value)) and np.all(value == np.round(value))):
        return value
    return value.astype(np.int64)


def _shape(tree: Mapping[str, Any], path: List[str]) -> Group:
    """The file tree (from the extension) as :class:`Group` objects, with scalars as
    float and regime codes as int64 arrays."""
    group = Group()
    for key, value in tree.items():
        if isinstance(value, dict) and key != "attrs":
            group[key] = _shape(value, path + [key])
        elif isinstance(value, np.ndarray):
            if key in {"regime", "from_regime", "to_regime"}:
                group[key] = _as_codes(value)
            elif _is_scalar(path, key, value):
                group[key] = float(value[0])
            else:
                group[key] = value
        else:
            group[key] = value
    return group


def _group(value: Any) -> Group:
    """`value`, checked to be a group of the file."""
    if not isinstance(value, Group):
        raise TypeError(f"expected a group of the file, found {type(value).__name__}")
    return value


def _radians(summary: Any) -> Any:
    """The summary with every angle in radians: a key ending ``_deg`` becomes ``_rad``
    (the files' unit)."""
    if isinstance(summary, dict):
        out = Group()
        for key, value in summary.items():
            if key.endswith("_deg"):
                out[key[: -len("_deg")] + "_rad"] = _map_numbers(value, math.radians)
            else:
                out[key] = _radians(value)
        return out
    if isinstance(summary, list):
        return [_radians(v) for v in summary]
    return summary


def _map_numbers(value: Any, f: Any) -> Any:
    if isinstance(value, list):
        return [_map_numbers(v, f) for v in value]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f(value)
    return value


class Result(Mapping[str, Any]):
    """What an engine function returns: the file it wrote, read back whole.

    Attributes
    ----------
    command : str
        The CLI command that wrote the file (``"simulate"``, ``"sweep"``, …).
    data : Group
        The file's groups and datasets (numpy arrays, units in the key names; a single
        number is a ``float``; regime codes are ``int64`` arrays, see :class:`Regime`).
        Groups hold their own attributes under ``"attrs"``.
    attrs : dict
        The file's root attributes: provenance (``rubsim_version``,
        ``resolved_config_toml``, ``source_config_toml``, ``command_line``, …).
    summary : Group or None
        What ``rubsim <command> --json`` prints, angles in radians (keys ``…_rad``);
        None for a sweep stopped before its end.
    path : pathlib.Path or None
        The file written, or None when it went to a temporary folder (removed).

    Dict access (``result["simulate"]``, ``result["summary"]``, ``result["output"]``,
    ``result["attrs"]``) is kept for compatibility: data keys first, then these.
    """

    command: str
    data: Group
    attrs: Dict[str, str]
    summary: Optional[Group]
    path: Optional[Path]

    def __init__(self, tree: Mapping[str, Any], summary: Optional[Mapping[str, Any]], path: Optional[str]) -> None:
        shaped = _shape(tree, [])
        self.attrs = dict(shaped.pop("attrs", {}))
        self.data = shaped
        self.command = str(self.attrs.get("command", ""))
        self.summary = None if summary is None else _radians(dict(summary))
        self.path = None if path is None else Path(path)

    def _extra(self) -> Dict[str, Any]:
        return {}

    def _items(self) -> Dict[str, Any]:
        items: Dict[str, Any] = {"attrs": self.attrs, "summary": self.summary,
                                 "output": None if self.path is None else str(self.path)}
        items.update(self._extra())
        items.update(self.data)
        return items

    def __getitem__(self, key: str) -> Any:
        return self._items()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items())

    def __len__(self) -> int:
        return len(self._items())

    def __repr__(self) -> str:
        where = "temporary file" if self.path is None else str(self.path)
        return f"<rubsim.{type(self).__name__} of {self.attrs.get('case_name', '?')} ({where})>"

    def to_xarray(self) -> Any:
        """The data as an ``xarray.DataTree`` (one node per group, one variable per
        dataset; the file's root attributes on the root).

        Returns
        -------
        xarray.DataTree

        Raises
        ------
        ImportError
            When xarray (2024.10 or later, with ``DataTree``) is not installed.

        Examples
        --------
        >>> tree = rubsim.simulate(case).to_xarray()
        >>> tree["simulate/history"]["time_s"]
        """
        try:
            import xarray
        except ImportError as error:
            raise ImportError("to_xarray needs xarray: pip install xarray") from error
        if not hasattr(xarray, "DataTree"):
            raise ImportError("to_xarray needs xarray >= 2024.10 (xarray.DataTree)")
        nodes: Dict[str, Any] = {}

        def visit(group: Mapping[str, Any], path: str) -> None:
            variables: Dict[str, Any] = {}
            for key, value in group.items():
                if isinstance(value, Group):
                    visit(value, f"{path}/{key}")
                elif isinstance(value, np.ndarray):
                    dims = [f"{key}_dim_{i}" for i in range(value.ndim)]
                    variables[key] = xarray.Variable(dims, value)
                elif isinstance(value, float):
                    variables[key] = xarray.Variable((), value)
                elif isinstance(value, list):
                    variables[key] = xarray.Variable((f"{key}_dim_0",), np.array(value, dtype=object))
            attrs = dict(group.get("attrs", {}))
            nodes[path or "/"] = xarray.Dataset(variables, attrs=attrs)

        visit(self.data, "")
        nodes["/"].attrs.update(self.attrs)
        return xarray.DataTree.from_dict(nodes)


class ModesResult(Result):
    """Result of :func:`rubsim.modes`: ``modes`` is the Campbell data per model
    (``rotor``, ``stator``, ``pinned``)."""

    @property
    def modes(self) -> Group:
        """The ``/modes`` group."""
        return _group(self.data["modes"])


class RegionsResult(Result):
    """Result of :func:`rubsim.regions`: ``regions`` holds the bands, whip and maps."""

    @property
    def regions(self) -> Group:
        """The ``/regions`` group."""
        return _group(self.data["regions"])


class SimulateResult(Result):
    """Result of :func:`rubsim.simulate`.

    Attributes
    ----------
    warnings : list of str
        Settings the run changed (also stored in the file).
    """

    warnings: List[str]

    def __init__(self, tree: Mapping[str, Any], summary: Optional[Mapping[str, Any]], path: Optional[str],
                 warnings: List[str]) -> None:
        super().__init__(tree, summary, path)
        self.warnings = list(warnings)

    def _extra(self) -> Dict[str, Any]:
        return {"warnings": self.warnings}

    @property
    def history(self) -> Group:
        """``/simulate/history``: ``time_s``, ``spin_rad_per_s`` and one group per contact."""
        return _group(self.data["simulate"]["history"])

    @property
    def analysis(self) -> Group:
        """``/simulate/analysis``: the steady window's means (scalars as float)."""
        return _group(self.data["simulate"]["analysis"])

    @property
    def regime(self) -> str:
        """The system state over the analysis window (``whirl``, ``whip``, …)."""
        return str(self.analysis["attrs"]["regime"])


class SweepResult(Result):
    """Result of :func:`rubsim.sweep` on a stepped or ramped map.

    Attributes
    ----------
    notes : list of str
        What the CLI prints as notes.
    """

    notes: List[str]

    def __init__(self, tree: Mapping[str, Any], summary: Optional[Mapping[str, Any]], path: Optional[str],
                 notes: List[str]) -> None:
        super().__init__(tree, summary, path)
        self.notes = list(notes)

    def _extra(self) -> Dict[str, Any]:
        return {"notes": self.notes}

    @property
    def jobs(self) -> Group:
        """``/sweep/jobs``: one group ``job_<id>`` per sweep (per-speed columns)."""
        return _group(self.data["sweep"]["jobs"])


class TransientResult(Result):
    """Result of :func:`rubsim.sweep` on a transient sweep (``[sweep] mode =
    "transient"``): ``transient`` holds the run-up and the coast-down."""

    @property
    def transient(self) -> Group:
        """The ``/transient`` group."""
        return _group(self.data["transient"])


class MergeResult(SweepResult):
    """Result of :func:`rubsim.merge`: the merged map; ``warnings`` are the CLI's
    merge warnings (jobs held twice, a partial merge)."""

    warnings: List[str]

    def __init__(self, tree: Mapping[str, Any], summary: Optional[Mapping[str, Any]], path: Optional[str],
                 warnings: List[str]) -> None:
        super().__init__(tree, summary, path, [])
        self.warnings = list(warnings)

    def _extra(self) -> Dict[str, Any]:
        return {"warnings": self.warnings}


class BranchesResult(Result):
    """Result of :func:`rubsim.branches` in spin: the steady branches (``branches``,
    one group per branch ``"0"``, ``"1"``, …), the predicted jumps (``predictions``),
    the rigid-contact points (``rigid``) and the convergence in the friction
    regularisation (``convergence``), as docs/output.md lists them.

    Attributes
    ----------
    warnings : list of str
        What the CLI prints as warnings (a foreign ``sweep`` map read anyway).
    """

    warnings: List[str]

    def __init__(self, tree: Mapping[str, Any], summary: Optional[Mapping[str, Any]], path: Optional[str],
                 warnings: List[str]) -> None:
        super().__init__(tree, summary, path)
        self.warnings = list(warnings)

    def _extra(self) -> Dict[str, Any]:
        return {"warnings": self.warnings}

    @property
    def branches(self) -> Group:
        """``/branches``: one group per traced branch (``spin_rad_per_s``,
        ``precession_rad_per_s``, ``stable``, …)."""
        return _group(self.data["branches"])

    @property
    def predictions(self) -> Group:
        """``/predictions``: stable segments, jump-up, jump-down, coexistence. Empty for
        periodic orbits (``summary["method"]`` is ``"periodic orbits by shooting"``), whose
        crossings and stable segments are in each branch, ``branches["periodic"][k]``."""
        return _group(self.data.get("predictions", Group()))


class ParameterBranchesResult(Result):
    """Result of :func:`rubsim.branches` with ``param=``: the steady branches continued
    in a config key at a fixed spin (``rubsim branches --param``, which writes no file).

    ``data["branches"][str(k)]`` holds branch ``k``'s points as arrays built from the
    summary's ``table``: ``parameter`` (in the key's own unit), ``precession_rad_per_s``,
    ``displacement_ratio`` (``|d_1|/C_1``), ``regime`` (strings) and ``stable`` (1
    stable, 0 unstable, as in the files). On a model of periodic orbits (anisotropy,
    unbalance or gravity; ``summary["method"]`` is ``"periodic orbits by shooting"``) the
    arrays are ``parameter``, ``period_s``, ``least_stable_modulus`` and ``stable``.
    ``summary`` is what ``--json`` prints; ``path`` is None and ``attrs`` empty.
    """

    def __init__(self, summary: Mapping[str, Any]) -> None:
        tree: Dict[str, Any] = {"branches": {}}
        for idx, branch in enumerate(summary["branches"]):
            table = branch["table"]
            if table and isinstance(table[0], Mapping):
                # Periodic orbits (method "periodic orbits by shooting"): one object a point.
                tree["branches"][str(idx)] = {
                    "parameter": np.array([p["value"] for p in table], dtype=np.float64),
                    "period_s": np.array([p["period_s"] for p in table], dtype=np.float64),
                    "least_stable_modulus": np.array([p["least_stable_modulus"] for p in table],
                                                     dtype=np.float64),
                    "stable": np.array([1.0 if p["stable"] else 0.0 for p in table], dtype=np.float64),
                }
                continue
            tree["branches"][str(idx)] = {
                "parameter": np.array([row[0] for row in table], dtype=np.float64),
                "precession_rad_per_s": np.array([row[1] for row in table], dtype=np.float64),
                "displacement_ratio": np.array([row[2] for row in table], dtype=np.float64),
                "regime": [str(row[3]) for row in table],
                "stable": np.array([1.0 if row[4] else 0.0 for row in table], dtype=np.float64),
            }
        super().__init__(tree, summary, None)
        self.command = "branches"

    @property
    def branches(self) -> Group:
        """One group per branch continued in the key."""
        return _group(self.data["branches"])
