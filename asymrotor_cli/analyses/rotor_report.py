"""Everything the one-page report of a rotor shows, computed once (pure numerics).

The report answers what an engineer asks first: is it stable, where does it
go unstable and how strongly (the threshold search over the speed range),
what the modes do with speed (the Campbell data), where the critical speeds
lie and with what margin (the critical-speed table), and what the least
stable modes look like at the speed where the rotor is least stable (mode
shapes).  Each part is the result object of its own analysis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.campbell import CampbellData, campbell_data
from asymrotor_cli.analyses.critical_speeds import (
    CriticalSpeedTable,
    critical_speed_table,
)
from asymrotor_cli.analyses.mode_shapes import ModeShapeResult, mode_shapes
from asymrotor_cli.analyses.speed_grids import ProgressCallback
from asymrotor_cli.analyses.stability import threshold
from asymrotor_cli.analyses.sweep_results import ThresholdResult
from asymrotor_cli.analyses.undamped_criticals import (
    CriticalSpeedMap,
    critical_speed_map,
)
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "RotorReport",
    "rotor_report",
    "REPORT_MODES",
]

#: Mode shapes shown: the least stable at the speed of the peak real part.
REPORT_MODES = 3


@dataclass(frozen=True)
class RotorReport:
    """The analyses of one rotor that its report shows.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    stability : ThresholdResult
        Threshold search over the speed grid (its ``sweep`` has every root).
    campbell : CampbellData
        The Campbell and log-decrement data of that sweep.
    critical_speeds : CriticalSpeedTable or None
        The critical-speed table (None with anisotropic supports, where the
        undamped rotor is periodic).
    modes : ModeShapeResult or None
        The least stable modes at the peak speed (None with anisotropic supports).
    critical_map : CriticalSpeedMap or None
        The undamped critical-speed map up to the top speed (None with
        anisotropic supports).
    notes : tuple of str
        Parts left out, and why.
    """

    model: RotorModel
    stability: ThresholdResult
    campbell: CampbellData
    critical_speeds: CriticalSpeedTable | None
    modes: ModeShapeResult | None
    critical_map: CriticalSpeedMap | None = None
    notes: tuple[str, ...] = ()


@one_blas_thread
def rotor_report(model: RotorModel, speeds: np.ndarray, *, operating_range: tuple[float, float] | None = None,
                 progress: ProgressCallback | None = None) -> RotorReport:
    """Run the analyses the report shows.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speeds : numpy.ndarray
        Speed grid [rad/s].
    operating_range : tuple of float or None
        ``(N_min, N_max)`` [rad/s] for the separation margins.
    progress : callable or None
        ``progress(done, total)`` during the threshold search.

    Returns
    -------
    RotorReport
    """
    stability = threshold(model, speeds, progress=progress)
    notes: list[str] = []
    table: Any = None
    modes: Any = None
    critical_map: Any = None
    if model.has_anisotropic_supports():
        notes.append("critical speeds and mode shapes are not computed for anisotropic supports (the undamped "
                     "rotor is a periodic system, and a mode is a sum of harmonics)")
    else:
        table = critical_speed_table(model, (float(speeds[0]), float(speeds[-1])), operating_range=operating_range)
        modes = mode_shapes(model, float(stability.peak_speed), REPORT_MODES)
        critical_map = critical_speed_map(model, float(speeds[-1]))
    return RotorReport(model, stability, campbell_data(stability.sweep), table, modes, critical_map, tuple(notes))
