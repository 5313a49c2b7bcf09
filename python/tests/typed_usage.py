"""Checked by mypy --strict in test_rubsim.py (not run): the package's types reach a
user's code, so a wrong attribute or a wrong argument is a type error."""

from typing import Optional

import numpy as np

import rubsim


def typed(path: str) -> float:
    case: rubsim.Case = rubsim.load(path)
    run: rubsim.SimulateResult = rubsim.simulate(case, spin_rad_per_s=0.03, progress=print)
    time: np.ndarray = run.history["time_s"]
    warnings: list[str] = run.warnings
    where: Optional[str] = None if run.path is None else str(run.path)
    regime: rubsim.Regime = rubsim.Regime(int(run.data["simulate"]["analysis"]["attrs"].get("code", 0)))
    try:
        rubsim.modes(case, "out.h5")
    except rubsim.OutputExistsError as error:
        print(error.filename, where, regime, warnings)
    except rubsim.ConfigError as error:
        key: Optional[str] = error.key_path
        print(key)
    result = rubsim.sweep(case, threads=1)
    if isinstance(result, rubsim.SweepResult):
        print(result.jobs, result.notes)
    steady: rubsim.BranchesResult = rubsim.branches(case, spin_min_rad_per_s=0.02, spin_max_rad_per_s=0.03)
    in_mu: rubsim.ParameterBranchesResult = rubsim.branches(
        case, param="contacts[*].friction_coefficient", param_min=0.1, param_max=0.3, spin_rad_per_s=0.03)
    print(steady.predictions, steady.warnings, in_mu.branches)
    return float(time[-1])
