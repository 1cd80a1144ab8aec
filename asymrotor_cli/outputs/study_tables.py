"""A study's tables and summary: plain CSV (one header row), Parquet, and a JSON summary.

The CSV tables have no comment lines, so that any reader opens them as
they are (``pandas.read_csv(path)``); what they are, their units and where
they came from is in ``<name>-summary.json`` beside them.  Numbers are the
shortest text that reads back to the same double, so a table read back
gives the study's values exactly; the same cases give byte-identical files.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from typing import Any

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S
from asymrotor_cli.analyses.study_summary import (
    case_outputs,
    output_columns,
    unit_suffix,
)
from asymrotor_cli.outputs.formatting import round_trip_float, table_cell

__all__ = [
    "parameter_columns",
    "case_rows",
    "cases_csv",
    "ranges_csv",
    "cases_parquet",
    "summary_record",
]


def parameter_columns(study: Any) -> tuple[str, ...]:
    """The parameter columns, each named with its SI unit, e.g. ``damping_N_s_per_m``."""
    names = []
    for parameter in study.parameters:
        suffix = unit_suffix(parameter.si_unit)
        names.append(f"{parameter.name}_{suffix}" if suffix else parameter.name)
    return tuple(names)


def case_rows(result: Any) -> tuple[tuple[str, ...], list[list[Any]]]:
    """The table of cases as (columns, rows of Python values).

    Columns: ``case``, ``key``, ``status``, ``reason``, the parameters, the
    analysis' outputs (:func:`~asymrotor_cli.analyses.study_summary.output_columns`).
    """
    outputs = output_columns(result.analysis, result.scan_unit)
    columns = ("case", "key", "status", "reason", *parameter_columns(result.study), *outputs)
    rows = []
    for record in result.records:
        found = case_outputs(record, result.analysis, result.scan_unit)
        rows.append([record["case"], record["key"], record["status"], record["reason"],
                     *record["values"], *(found[c] for c in outputs)])
    return columns, rows


def _csv(columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([table_cell(v, round_trip_float) for v in row])
    return buffer.getvalue()


def cases_csv(result: Any) -> str:
    """One row per case: inputs (SI, named with their unit) and results (speeds in rpm)."""
    return _csv(*case_rows(result))


def ranges_csv(result: Any) -> str:
    """One row per unstable range of each case (threshold analyses)."""
    columns = ("case", "start_rpm", "end_rpm", "start_located", "end_located")
    rows = []
    for record in result.records:
        found = record.get("result") if record.get("status") == "ok" else None
        for start, end, start_located, end_located in (found or {}).get("unstable_ranges_rad_s", []):
            rows.append([record["case"], start * RPM_PER_RAD_S, end * RPM_PER_RAD_S, start_located, end_located])
    return _csv(columns, rows)


def cases_parquet(result: Any) -> bytes:
    """The table of cases as a Parquet file (pyarrow), typed columns, nulls where there is no value."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns, rows = case_rows(result)
    arrays = []
    for k, name in enumerate(columns):
        values = [row[k] for row in rows]
        if name in ("case", "unstable_range_count", "crossing_count"):
            kind = pa.int64()
        elif name == "stable_in_range" or name.startswith("unstable_at_"):
            kind = pa.bool_()
        elif name in ("key", "status", "reason"):
            kind = pa.string()
        else:
            kind = pa.float64()
        arrays.append(pa.array(values, type=kind))
    table = pa.Table.from_arrays(arrays, names=list(columns))
    buffer = io.BytesIO()
    pq.write_table(table, buffer, compression="zstd")
    return buffer.getvalue()


def _probability(speed: float, found: Any) -> dict[str, Any]:
    return {"speed_rpm": speed * RPM_PER_RAD_S, "probability": found.estimate, "ci_low": found.low,
            "ci_high": found.high, "unstable_cases": found.hits, "decided_cases": found.decided,
            "failed_cases": found.failed, "probability_failed_counted_unstable": found.worst}


def _sensitivity(found: Any) -> dict[str, Any]:
    record: dict[str, Any] = {"output": found.output, "method": found.method}
    if found.method == "sobol":
        record["indices"] = [
            {"parameter": n, "first_order": s1, "first_order_ci_half_width": c1, "total": st, "total_ci_half_width": ct}
            for n, s1, c1, st, ct in zip(found.names, found.first, found.first_conf, found.total, found.total_conf)]
    else:
        record["spearman"] = [{"parameter": n, "rho": None if math.isnan(r) else r} for n, r in zip(found.names, found.first)]
    return record


def summary_record(result: Any, command: str, version: str) -> dict[str, Any]:
    """The study's summary and the tables' metadata (units, provenance), as JSON-ready data.

    Parameters
    ----------
    result : StudyResult
    command : str
        The command line that made it.
    version : str
        asymrotor's version.
    """
    study, summary = result.study, result.summary
    parameters = []
    for parameter, column in zip(study.parameters, parameter_columns(study)):
        entry: dict[str, Any] = {"name": parameter.name, "column": column, "paths": list(parameter.paths),
                                 "si_unit": parameter.si_unit, "nominal": parameter.nominal}
        if parameter.distribution is not None:
            entry["distribution"] = {"type": parameter.distribution.type, **dict(parameter.distribution.values)}
        else:
            entry["values"] = list(parameter.grid_values or ())
        parameters.append(entry)
    analysis = result.analysis
    record: dict[str, Any] = {
        "study": study.name,
        "study_file": study.path,
        "study_sha256": study.sha256,
        "rotor_file": study.rotor.path,
        "rotor_sha256": study.rotor.sha256,
        "asymrotor_version": version,
        "command": command,
        "sampling": {"method": study.method, "cases": study.cases, "seed": study.seed},
        "analysis": {"type": analysis.type, "speed_grid_rpm": [s * RPM_PER_RAD_S for s in analysis.grid],
                     "running_speeds_rpm": [s * RPM_PER_RAD_S for s in analysis.running_speeds],
                     "scan_paths": list(analysis.scan_paths), "scan_from": analysis.scan_from,
                     "scan_to": analysis.scan_to, "scan_count": analysis.scan_count if analysis.scan_paths else None},
        "parameters": parameters,
        "tables": {"cases": f"{study.name}-cases.csv (and .parquet): one row per case; parameter columns in SI "
                            "named with their unit, speeds in rpm, real parts in 1/s; empty: no value "
                            "(a failed case has no outputs, a stable case no threshold)",
                   "ranges": f"{study.name}-ranges.csv: one row per unstable range of each case"},
        "cases": summary.cases, "ok": summary.ok, "failed": summary.failed,
        "reused_from_store": result.reused,
        "failure_reasons": [{"reason": r, "cases": n} for r, n in summary.reasons],
        "notes": list(summary.notes),
        "engine": {"workers": result.workers, "batch_size": result.batch_size, "tasks": result.tasks,
                   "wall_seconds": result.wall_seconds, "worker_seconds": result.worker_seconds,
                   "overhead": result.overhead},
    }
    if analysis.type == "threshold":
        record["threshold_percentiles_rpm"] = [{"percentile": p, "rpm": v, "above_range": v is None}
                                               for p, v in summary.threshold_percentiles_rpm]
        record["stable_in_range_cases"] = summary.stable_in_range
    if analysis.type == "parameter-threshold":
        record["crossing_percentiles"] = [{"percentile": p, "value": v, "no_crossing": v is None}
                                          for p, v in summary.crossing_percentiles]
        record["crossing_si_unit"] = result.scan_unit
    record["running_speeds"] = [_probability(s, p) for s, p in summary.running]
    record["sensitivities"] = [_sensitivity(s) for s in summary.sensitivities]
    return record
