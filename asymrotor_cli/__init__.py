"""asymrotor: stability of flexible rotors with asymmetric shafts.

The equations of motion are written in a frame rotating with the shaft, where
they are time-invariant, and solved for their complex eigenvalues with a
transfer-matrix method (Smalley, Tessarzik and Badgley) and, as an independent
cross-check, with dense global matrices.

The public Python API is imported lazily so that ``asymrotor --help`` does not
pay for numpy, scipy, pint or matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it (docs/api.md lists and explains them)
_LAZY: dict[str, str] = {
    # reading a rotor file
    "load_rotor": "asymrotor_cli.rotorfile.loading",
    "model_from_data": "asymrotor_cli.rotorfile.assembly",
    "read_rotor_document": "asymrotor_cli.rotorfile.document",
    "get_parameter": "asymrotor_cli.rotorfile.parameters",
    "set_parameter": "asymrotor_cli.rotorfile.parameters",
    # the model
    "RotorModel": "asymrotor_cli.model.rotor",
    "Unbalance": "asymrotor_cli.model.rotor",
    "SupportCoefficients": "asymrotor_cli.model.rotor",
    "JournalBearing": "asymrotor_cli.model.journal_bearing",
    "journal_bearing_state": "asymrotor_cli.model.journal_bearing",
    # roots at one speed
    "find_roots": "asymrotor_cli.solvers.roots",
    "SearchRegion": "asymrotor_cli.solvers.root_sets",
    "Root": "asymrotor_cli.solvers.root_sets",
    "RootSet": "asymrotor_cli.solvers.root_sets",
    "dense_roots": "asymrotor_cli.solvers.dense_eigenproblem",
    "find_periodic_roots": "asymrotor_cli.solvers.periodic_roots",
    "floquet_exponents": "asymrotor_cli.solvers.floquet",
    "FloquetResult": "asymrotor_cli.solvers.floquet",
    # analyses
    "speed_grid": "asymrotor_cli.analyses.speed_grids",
    "default_speed_grid": "asymrotor_cli.analyses.speed_grids",
    "eig_roots": "asymrotor_cli.analyses.root_evaluation",
    "sweep": "asymrotor_cli.analyses.stability",
    "threshold": "asymrotor_cli.analyses.stability",
    "parameter_threshold": "asymrotor_cli.analyses.scans",
    "diameter_scan": "asymrotor_cli.analyses.scans",
    "forced_response": "asymrotor_cli.analyses.response",
    "half_power": "asymrotor_cli.analyses.halfpower",
    "mode_shapes": "asymrotor_cli.analyses.mode_shapes",
    "campbell_data": "asymrotor_cli.analyses.campbell",
    "undamped_critical_speeds": "asymrotor_cli.analyses.undamped_criticals",
    "critical_speed_map": "asymrotor_cli.analyses.undamped_criticals",
    "critical_speed_table": "asymrotor_cli.analyses.critical_speeds",
    "stability_map": "asymrotor_cli.analyses.stability_map",
    "rotor_report": "asymrotor_cli.analyses.rotor_report",
    # studies
    "read_study": "asymrotor_cli.rotorfile.study_file",
    "run_study": "asymrotor_cli.studies.runner",
    "StudyDefinition": "asymrotor_cli.rotorfile.study_file",
    "StudyResult": "asymrotor_cli.studies.runner",
    "StudySummary": "asymrotor_cli.analyses.study_summary",
    # result objects
    "SpeedRange": "asymrotor_cli.analyses.sweep_results",
    "SweepPoint": "asymrotor_cli.analyses.sweep_results",
    "SweepResult": "asymrotor_cli.analyses.sweep_results",
    "ThresholdResult": "asymrotor_cli.analyses.sweep_results",
    "ParameterThresholdResult": "asymrotor_cli.analyses.scan_results",
    "DiameterPoint": "asymrotor_cli.analyses.scan_results",
    "DiameterScanResult": "asymrotor_cli.analyses.scan_results",
    "ResponseResult": "asymrotor_cli.analyses.response_results",
    "HalfPowerResult": "asymrotor_cli.analyses.halfpower",
    "ModeShape": "asymrotor_cli.analyses.mode_shapes",
    "ModeShapeResult": "asymrotor_cli.analyses.mode_shapes",
    "CampbellData": "asymrotor_cli.analyses.campbell",
    "UndampedCritical": "asymrotor_cli.analyses.undamped_criticals",
    "CriticalSpeedMap": "asymrotor_cli.analyses.undamped_criticals",
    "CriticalSpeed": "asymrotor_cli.analyses.critical_speeds",
    "CriticalSpeedTable": "asymrotor_cli.analyses.critical_speeds",
    "StabilityMapResult": "asymrotor_cli.analyses.stability_map",
    "RotorReport": "asymrotor_cli.analyses.rotor_report",
    # errors and warnings
    "AsymrotorError": "asymrotor_cli.errors",
    "RotorFileError": "asymrotor_cli.errors",
    "OptionError": "asymrotor_cli.errors",
    "AsymrotorWarning": "asymrotor_cli.errors",
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'asymrotor_cli' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(__all__)
