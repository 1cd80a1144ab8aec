"""A study's table of cases and its summary, from the case records.

The columns of the table and the numbers of the summary come from the same
per-case outputs (:func:`case_outputs`), so that what the summary says can
be recomputed from the table.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S
from asymrotor_cli.analyses.study_cases import CaseAnalysis
from asymrotor_cli.analyses.study_statistics import (
    PERCENTILES,
    Probability,
    Sensitivity,
    probability,
    rank_correlations,
    sobol_indices,
    threshold_percentiles,
)

__all__ = [
    "StudySummary",
    "unit_suffix",
    "speed_label",
    "output_columns",
    "case_outputs",
    "summarise_study",
]

#: Fewest cases with a finite output for a rank correlation.
MIN_CORRELATION_CASES: int = 3


def unit_suffix(unit: str) -> str:
    """A unit as a column-name suffix: ``"N s/m"`` -> ``"N_s_per_m"``, ``"kg/m^3"`` -> ``"kg_per_m3"``, ``"1"`` -> ``""``."""
    if unit == "1":
        return ""
    numerator, _, denominator = unit.partition("/")
    parts = [numerator.replace("^", "").replace(" ", "_")]
    if denominator:
        parts.append("per_" + denominator.replace("^", "").replace(" ", "_"))
    return "_".join(parts)


def speed_label(speed: float) -> str:
    """A speed [rad/s] as it appears in column names: rpm to 6 significant digits, e.g. ``"9000"``."""
    return f"{speed * RPM_PER_RAD_S:.6g}"


def output_columns(analysis: CaseAnalysis, scan_unit: str = "") -> tuple[str, ...]:
    """The table's output columns for an analysis, each named with its unit.

    Parameters
    ----------
    analysis : CaseAnalysis
    scan_unit : str
        SI unit of the scanned parameter (parameter-threshold).
    """
    at = [speed_label(s) for s in analysis.running_speeds]
    if analysis.type == "threshold":
        return ("threshold_speed_rpm", "stable_in_range", "peak_real_per_s", "peak_speed_rpm", "unstable_range_count",
                *(f"unstable_at_{s}_rpm" for s in at))
    if analysis.type == "parameter-threshold":
        suffix = unit_suffix(scan_unit)
        name = f"crossing_{suffix}" if suffix else "crossing"
        return (name, "crossing_count", "peak_real_at_from_per_s", "peak_real_at_to_per_s")
    return (*(f"max_real_per_s_at_{s}_rpm" for s in at), *(f"unstable_at_{s}_rpm" for s in at))


def case_outputs(record: dict[str, Any], analysis: CaseAnalysis, scan_unit: str = "") -> dict[str, Any]:
    """The output columns of one case record (None where there is no value).

    Parameters
    ----------
    record : dict
        A case record (:func:`~asymrotor_cli.analyses.study_cases.evaluate_case`).
    analysis : CaseAnalysis
    scan_unit : str
        As for :func:`output_columns`.

    Returns
    -------
    dict
        Column -> value (float, int, bool or None).  A failed case has
        every output None: it has no certified answer.
    """
    columns = output_columns(analysis, scan_unit)
    result = record.get("result") if record.get("status") == "ok" else None
    if result is None:
        return dict.fromkeys(columns)
    if analysis.type == "threshold":
        speed = result["threshold_speed_rad_s"]
        peak_speed = result["peak_speed_rad_s"]
        values = [None if speed is None else speed * RPM_PER_RAD_S, result["stable"] is True,
                  result["peak_real_per_s"], None if peak_speed is None else peak_speed * RPM_PER_RAD_S,
                  len(result["unstable_ranges_rad_s"]), *result["unstable_at_running_speeds"]]
    elif analysis.type == "parameter-threshold":
        crossings = result["crossings"]
        values = [crossings[0] if crossings else None, len(crossings), result["peak_real_at_from_per_s"],
                  result["peak_real_at_to_per_s"]]
    else:
        values = [*result["max_real_per_s"], *result["unstable_at_running_speeds"]]
    return dict(zip(columns, values))


@dataclass(frozen=True)
class StudySummary:
    """What a study found, over its cases.

    Parameters
    ----------
    cases, ok, failed : int
        Cases in the design; with a certified answer; without one.
    reasons : tuple of (str, int)
        Why cases failed (each distinct reason, its count), most frequent first.
    threshold_percentiles_rpm : tuple of (float, float or None)
        Threshold: (percentile, threshold speed [rpm]), None meaning above
        the speed range (stable there).
    stable_in_range : int
        Threshold: decided cases stable over the whole range.
    running : tuple of (float, Probability)
        (speed [rad/s], probability of instability there).
    crossing_percentiles : tuple of (float, float or None)
        Parameter threshold: (percentile, first crossing, SI), None: no crossing.
    sensitivities : tuple of Sensitivity
    notes : tuple of str
        What could not be computed, and why.
    """

    cases: int
    ok: int
    failed: int
    reasons: tuple[tuple[str, int], ...]
    threshold_percentiles_rpm: tuple[tuple[float, float | None], ...] = ()
    stable_in_range: int = 0
    running: tuple[tuple[float, Probability], ...] = ()
    crossing_percentiles: tuple[tuple[float, float | None], ...] = ()
    sensitivities: tuple[Sensitivity, ...] = ()
    notes: tuple[str, ...] = ()


def _sensitivity_outputs(analysis: CaseAnalysis, scan_unit: str) -> tuple[str, ...]:
    columns = output_columns(analysis, scan_unit)
    if analysis.type == "threshold":
        return ("threshold_speed_rpm", "peak_real_per_s")
    if analysis.type == "parameter-threshold":
        return (columns[0],)
    return tuple(c for c in columns if c.startswith("max_real"))


def _sensitivities(rows: Sequence[dict[str, Any]], values: np.ndarray, names: Sequence[str], method: str,
                   base_count: int | None, seed: int, outputs: Sequence[str]) -> tuple[tuple[Sensitivity, ...], list[str]]:
    found, notes = [], []
    for output in outputs:
        column = np.array([math.nan if r[output] is None else float(r[output]) for r in rows])
        finite = np.isfinite(column)
        if method == "sobol":
            if not finite.all():
                notes.append(f"no Sobol indices of {output}: {int((~finite).sum())} of {len(column)} cases have "
                             "no value (failed, or no instability in range); Saltelli's scheme needs every case")
                continue
            found.append(sobol_indices(output, names, column, int(base_count or 0), seed))
        elif method in ("monte-carlo", "latin-hypercube"):
            if finite.sum() < MIN_CORRELATION_CASES:
                notes.append(f"no rank correlations of {output}: fewer than {MIN_CORRELATION_CASES} cases have a value")
                continue
            found.append(rank_correlations(output, names, values[finite], column[finite]))
    return tuple(found), notes


def summarise_study(design: Any, records: Sequence[dict[str, Any]], analysis: CaseAnalysis, seed: int,
                    scan_unit: str = "") -> StudySummary:
    """The summary of a finished study.

    Parameters
    ----------
    design : StudyDesign
    records : sequence of dict
        One record per case, in case order.
    analysis : CaseAnalysis
    seed : int
        The study seed (for the bootstrap of Sobol's confidence intervals).
    scan_unit : str
        SI unit of the scanned parameter (parameter-threshold).

    Returns
    -------
    StudySummary
    """
    rows = [case_outputs(r, analysis, scan_unit) for r in records]
    ok = [r for r in records if r.get("status") == "ok"]
    reasons = Counter(str(r.get("reason")) for r in records if r.get("status") != "ok")
    common: dict[str, Any] = dict(cases=len(records), ok=len(ok), failed=len(records) - len(ok),
                                  reasons=tuple(reasons.most_common()))
    decided = [row for row, r in zip(rows, records) if r.get("status") == "ok"]
    running = tuple(
        (speed, probability([row[f"unstable_at_{speed_label(speed)}_rpm"] for row in rows]))
        for speed in analysis.running_speeds
    )
    sensitivities, notes = _sensitivities(rows, design.values, design.names, design.method, design.base_count,
                                          seed, _sensitivity_outputs(analysis, scan_unit))
    if analysis.type == "threshold":
        thresholds = [row["threshold_speed_rpm"] for row in decided]
        return StudySummary(
            **common,
            threshold_percentiles_rpm=tuple(zip(PERCENTILES, threshold_percentiles(thresholds))),
            stable_in_range=sum(1 for row in decided if row["stable_in_range"]),
            running=running, sensitivities=sensitivities, notes=tuple(notes),
        )
    if analysis.type == "parameter-threshold":
        crossings = [row[output_columns(analysis, scan_unit)[0]] for row in decided]
        return StudySummary(**common, crossing_percentiles=tuple(zip(PERCENTILES, threshold_percentiles(crossings))),
                            sensitivities=sensitivities, notes=tuple(notes))
    return StudySummary(**common, running=running, sensitivities=sensitivities, notes=tuple(notes))
