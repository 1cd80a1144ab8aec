"""One study case: a rotor with the case's parameter values, analysed; and batches of them.

A case's record is plain data (JSON-ready), so that it can travel back from
a worker process or another machine and be appended to the study's store as
it is.  A case whose analysis cannot give a certified answer (an incomplete
root search, an undecided interval, a rotor file the values make invalid)
is recorded as failed with its reason; it never counts as stable.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S
from asymrotor_cli.errors import AsymrotorError

__all__ = [
    "RECORD_FORMAT",
    "CaseAnalysis",
    "CaseBatch",
    "BatchOutcome",
    "base_fingerprint",
    "case_key",
    "case_data",
    "evaluate_case",
    "run_batch",
]

#: Version of the case record; part of every case key.
RECORD_FORMAT: int = 1
#: Longest failure reason kept in a record, in characters.
MAX_REASON: int = 500


@dataclass(frozen=True)
class CaseAnalysis:
    """The analysis every case of a study runs, SI.

    Parameters
    ----------
    type : {"threshold", "parameter-threshold", "peak-real"}
    grid : tuple of float
        Speed grid [rad/s] (threshold, parameter-threshold), the same for
        every case.
    running_speeds : tuple of float
        Speeds [rad/s] at which instability is flagged (threshold) or the
        largest real part is computed (peak-real).
    scan_paths : tuple of str
        Parameter-threshold: the scanned rotor-file paths.
    scan_from, scan_to : float or None
        Parameter-threshold: the scanned interval, SI.
    scan_count : int
        Parameter-threshold: values on the curve.
    """

    type: str
    grid: tuple[float, ...] = ()
    running_speeds: tuple[float, ...] = ()
    scan_paths: tuple[str, ...] = ()
    scan_from: float | None = None
    scan_to: float | None = None
    scan_count: int = 11


@dataclass(frozen=True)
class CaseBatch:
    """Consecutive cases of one study, run together by one worker.

    Parameters
    ----------
    base_data : dict
        The base rotor's plain data (the study's fixed settings written in).
    source : str
        The base rotor file's name, for messages.
    paths : tuple of tuple of str
        Per parameter, the rotor-file paths its value is written to.
    analysis : CaseAnalysis
    cases : tuple of (int, str, tuple of float)
        (case number, key, SI parameter values) of each case.
    """

    base_data: Mapping[str, Any]
    source: str
    paths: tuple[tuple[str, ...], ...]
    analysis: CaseAnalysis
    cases: tuple[tuple[int, str, tuple[float, ...]], ...]


@dataclass(frozen=True)
class BatchOutcome:
    """What a batch returns: the case records and the time spent on them.

    Parameters
    ----------
    records : tuple of dict
        One record per case, in the batch's order (see :func:`evaluate_case`).
    seconds : float
        Wall time of the batch inside the worker [s].
    worker : str
        Host and process id of the worker.
    """

    records: tuple[dict[str, Any], ...]
    seconds: float
    worker: str


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


def base_fingerprint(base_data: Mapping[str, Any], analysis: CaseAnalysis, version: str) -> str:
    """SHA-256 of what every case shares: the base rotor's data, the analysis, the code's version.

    Parameters
    ----------
    base_data : mapping
        Plain rotor-file data.
    analysis : CaseAnalysis
    version : str
        The package version (results of another version are not reused).

    Returns
    -------
    str
        Hex digest.
    """
    text = _canonical({"format": RECORD_FORMAT, "version": version, "rotor": base_data,
                       "analysis": asdict(analysis)})
    return hashlib.sha256(text.encode()).hexdigest()


def case_key(fingerprint: str, paths: Sequence[Sequence[str]], values: Sequence[float]) -> str:
    """The key of one case: the shared fingerprint and the values written at each path.

    The rotor a case analyses is a deterministic function of these, so two
    cases with the same key have the same result.

    Parameters
    ----------
    fingerprint : str
        :func:`base_fingerprint`.
    paths : sequence of sequence of str
        Per parameter, its rotor-file paths.
    values : sequence of float
        Per parameter, its SI value.

    Returns
    -------
    str
        Hex SHA-256.
    """
    text = _canonical([fingerprint, [[list(p), float(v)] for p, v in zip(paths, values)]])
    return hashlib.sha256(text.encode()).hexdigest()


def case_data(base_data: Mapping[str, Any], paths: Sequence[Sequence[str]], values: Sequence[float]) -> dict[str, Any]:
    """The rotor-file data of one case: each parameter's value written at its paths."""
    from asymrotor_cli.rotorfile.parameters import set_parameter

    data: Any = base_data
    for group, value in zip(paths, values):
        for path in group:
            data = set_parameter(data, path, float(value))
    return dict(data)


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def _threshold_result(model: Any, analysis: CaseAnalysis) -> tuple[dict[str, Any], str | None]:
    from asymrotor_cli.analyses.stability import threshold

    found = threshold(model, analysis.grid)
    ranges = [[r.start, r.end, r.start_located, r.end_located] for r in found.unstable_ranges]
    flags = []
    for speed in analysis.running_speeds:
        inside = any(r.start <= speed <= r.end for r in found.unstable_ranges)
        flags.append(True if inside else (False if found.stable is not None and found.complete else None))
    result = {
        "stable": found.stable,
        "threshold_speed_rad_s": _finite(found.threshold_speed),
        "peak_real_per_s": _finite(found.peak_real),
        "peak_speed_rad_s": _finite(found.peak_speed),
        "unstable_ranges_rad_s": ranges,
        "unstable_at_running_speeds": flags,
    }
    if found.verdict_certified:
        return result, None
    notes = "; ".join(found.warnings) or "the root search was not certified complete"
    return result, f"no certified verdict: {notes}"


def _parameter_result(data: Mapping[str, Any], source: str, analysis: CaseAnalysis) -> tuple[dict[str, Any], str | None]:
    from asymrotor_cli.analyses.scans import parameter_threshold

    found = parameter_threshold(data, source, analysis.scan_paths, float(analysis.scan_from or 0.0),
                                float(analysis.scan_to or 0.0), analysis.grid, count=analysis.scan_count)
    result = {
        "crossings": [float(c) for c in found.crossings],
        "peak_real_at_from_per_s": _finite(found.peak_reals[0]),
        "peak_real_at_to_per_s": _finite(found.peak_reals[-1]),
    }
    if found.complete:
        return result, None
    return result, "no certified answer: " + ("; ".join(found.warnings) or "incomplete root search")


def _peak_real_result(model: Any, analysis: CaseAnalysis) -> tuple[dict[str, Any], str | None]:
    from asymrotor_cli.analyses.root_evaluation import eig_roots

    reals, flags, problems = [], [], []
    for speed in analysis.running_speeds:
        found = eig_roots(model, speed)
        reals.append(_finite(found.max_real))
        flags.append(bool(found.margin > 0) if found.complete or found.margin > 0 else None)
        if not found.complete:
            problems.append(f"{speed * RPM_PER_RAD_S:.6g} rpm: " + ("; ".join(found.warnings) or "incomplete"))
    result = {"max_real_per_s": reals, "unstable_at_running_speeds": flags}
    return result, ("no certified answer: " + "; ".join(problems)) if problems else None


def evaluate_case(base_data: Mapping[str, Any], source: str, paths: Sequence[Sequence[str]],
                  analysis: CaseAnalysis, values: Sequence[float]) -> dict[str, Any]:
    """Analyse one case.

    Parameters
    ----------
    base_data : mapping
        The base rotor's plain data.
    source : str
        Its file name, for messages.
    paths : sequence of sequence of str
        Per parameter, its rotor-file paths.
    analysis : CaseAnalysis
    values : sequence of float
        Per parameter, its SI value.

    Returns
    -------
    dict
        ``status`` ("ok" or "failed"), ``reason`` (None or why it failed)
        and ``result``: for a threshold ``stable`` (True, False or None),
        ``threshold_speed_rad_s``, ``peak_real_per_s``, ``peak_speed_rad_s``,
        ``unstable_ranges_rad_s`` ([start, end, start located, end located]
        each) and ``unstable_at_running_speeds`` (True, False or None per
        running speed); for a parameter threshold ``crossings`` (SI) and the
        peak real parts at the interval's ends; for peak-real
        ``max_real_per_s`` and ``unstable_at_running_speeds``.
    """
    from asymrotor_cli.rotorfile.assembly import model_from_data

    try:
        data = case_data(base_data, paths, values)
        if analysis.type == "parameter-threshold":
            result, reason = _parameter_result(data, source, analysis)
        else:
            model = model_from_data(data, source)
            runner = _threshold_result if analysis.type == "threshold" else _peak_real_result
            result, reason = runner(model, analysis)
    except AsymrotorError as error:
        result, reason = None, str(error)
    if reason is not None:
        reason = " ".join(reason.split())[:MAX_REASON]
    return {"status": "ok" if reason is None else "failed", "reason": reason, "result": result}


def run_batch(batch: CaseBatch) -> BatchOutcome:
    """Run the cases of a batch, in order, with BLAS on one thread.

    The worker's compiled kernel stays loaded between batches.

    Parameters
    ----------
    batch : CaseBatch

    Returns
    -------
    BatchOutcome
    """
    from threadpoolctl import threadpool_limits

    start = time.perf_counter()
    records = []
    with threadpool_limits(limits=1, user_api="blas"):
        for index, key, values in batch.cases:
            record = {"case": int(index), "key": key, "values": [float(v) for v in values]}
            record.update(evaluate_case(batch.base_data, batch.source, batch.paths, batch.analysis, values))
            records.append(record)
    where = f"{os.uname().nodename}:{os.getpid()}" if hasattr(os, "uname") else str(os.getpid())
    return BatchOutcome(tuple(records), time.perf_counter() - start, where)
