"""One study from its definition to its cases and summary."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asymrotor_cli.analyses.study_cases import (
    CaseAnalysis,
    CaseBatch,
    base_fingerprint,
    case_key,
)
from asymrotor_cli.analyses.study_design import StudyDesign, study_design
from asymrotor_cli.analyses.study_summary import StudySummary, summarise_study
from asymrotor_cli.errors import OptionError

__all__ = [
    "StudyProgress",
    "StudyResult",
    "store_path",
    "case_analysis",
    "run_study",
]

#: ``progress(StudyProgress)`` after each batch.
ProgressCallback = Callable[["StudyProgress"], None]


@dataclass(frozen=True)
class StudyProgress:
    """Where a running study is.

    Parameters
    ----------
    done, failed, total : int
        Cases finished (failed ones included), failed, and in the study.
    reused : int
        Cases taken from the store of an earlier run.
    elapsed : float
        Seconds since the cases started.
    """

    done: int
    failed: int
    total: int
    reused: int
    elapsed: float

    @property
    def rate(self) -> float | None:
        """Cases computed per second in this run (None before the first)."""
        computed = self.done - self.reused
        return computed / self.elapsed if computed > 0 and self.elapsed > 0 else None


@dataclass(frozen=True)
class StudyResult:
    """A finished study.

    Parameters
    ----------
    study : StudyDefinition
    design : StudyDesign
    analysis : CaseAnalysis
    records : tuple of dict
        One record per case, in case order (see
        :func:`~asymrotor_cli.analyses.study_cases.evaluate_case`).
    summary : StudySummary
    reused : int
        Cases taken from the store of an earlier run.
    workers : int
        Workers of the cluster.
    wall_seconds, worker_seconds : float
        Wall time of the cases computed in this run and the time the
        workers spent in them [s].
    overhead : float or None
        Share of the workers' time not spent in cases (scheduling, transfer, idle).
    batch_size : int
    tasks : int
        Tasks sent (resubmissions included).
    """

    study: Any
    design: StudyDesign
    analysis: CaseAnalysis
    records: tuple[dict[str, Any], ...]
    summary: StudySummary
    reused: int
    workers: int
    wall_seconds: float
    worker_seconds: float
    overhead: float | None
    batch_size: int
    tasks: int

    @property
    def scan_unit(self) -> str:
        """SI unit of a parameter-threshold analysis' scanned parameter ("" otherwise)."""
        return _scan_unit(self.study)


def store_path(out: Path, name: str) -> Path:
    """The store of a study's finished cases in its output folder."""
    return Path(out) / f"{name}-store.jsonl"


def case_analysis(study: Any) -> CaseAnalysis:
    """The per-case analysis of a study, with its speed grid taken from the base rotor."""
    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.rotorfile.assembly import model_from_data

    given = study.analysis
    grid: tuple[float, ...] = ()
    if given.type != "peak-real":
        model = model_from_data(dict(study.rotor.data), study.rotor.path)
        speeds = default_speed_grid(model, given.speed_from, given.speed_to, given.speed_count)
        grid = tuple(float(s) for s in speeds)
    return CaseAnalysis(given.type, grid, tuple(given.running_speeds), tuple(given.scan_paths),
                        given.scan_from, given.scan_to, given.scan_count)


def run_study(study: Any, out: Path | None = None, *, scheduler: str | None = None, workers: int | None = None,
              progress: ProgressCallback | None = None) -> StudyResult:
    """Run every case of a study that is not already in its store.

    Parameters
    ----------
    study : StudyDefinition
        From :func:`~asymrotor_cli.rotorfile.study_file.read_study`.
    out : Path or None
        Output folder holding the store of finished cases
        (``<name>-store.jsonl``, see :mod:`~asymrotor_cli.studies.case_store`):
        finished cases found there are not run again.  None keeps the
        records in memory only.
    scheduler : str or None
        Address or scheduler file of an existing Dask cluster; None starts
        a local one.
    workers : int or None
        Worker processes of the local cluster (default: one per CPU).
    progress : callable or None
        ``progress(StudyProgress)`` at the start and after each batch.

    Returns
    -------
    StudyResult
    """
    from contextlib import nullcontext

    from asymrotor_cli import __version__
    from asymrotor_cli.analyses.scan_points import available_cpus
    from asymrotor_cli.studies import engine
    from asymrotor_cli.studies.case_store import CaseStore

    if workers is not None and workers < 1:
        raise OptionError(f"--workers must be at least 1, got {workers}")
    design = study_design(study.parameters, study.method, study.cases, study.seed)
    analysis = case_analysis(study)
    paths = tuple(p.paths for p in study.parameters)
    fingerprint = base_fingerprint(study.rotor.data, analysis, __version__)
    keys = [case_key(fingerprint, paths, row) for row in design.values]
    wanted = {key: i for i, key in enumerate(keys)}
    if len(wanted) != len(keys):
        raise OptionError("the design has repeated cases (the same values twice); a grid needs distinct values")
    records: dict[int, dict[str, Any]] = {}
    store = CaseStore(store_path(out, study.name)) if out is not None else None
    with store if store is not None else nullcontext():
        if store is not None:
            for record in store.load(wanted).values():
                records[int(record["case"])] = record
        reused = len(records)
        todo = [i for i in range(design.count) if i not in records]
        local_workers = workers or available_cpus()
        size = engine.batch_size(len(todo), local_workers, study.batch_size)
        batches = [
            CaseBatch(study.rotor.data, study.rotor.path, paths, analysis,
                      tuple((i, keys[i], tuple(float(v) for v in design.values[i])) for i in todo[j:j + size]))
            for j in range(0, len(todo), size)
        ]
        start = time.perf_counter()

        def report() -> None:
            if progress is not None:
                failed = sum(1 for r in records.values() if r.get("status") != "ok")
                progress(StudyProgress(len(records), failed, design.count, reused, time.perf_counter() - start))

        def keep(outcome: Any) -> None:
            new = [r for r in outcome.records if int(r["case"]) not in records]
            if store is not None:
                store.append(new)
            records.update((int(r["case"]), r) for r in new)
            report()

        def lost(batch: CaseBatch, reason: str) -> None:
            keep(_Lost(tuple({"case": i, "key": k, "values": list(v), "status": "failed", "reason": reason,
                              "result": None} for i, k, v in batch.cases)))

        report()
        run = engine.EngineRun(0.0, 0.0, 0, 0, 0)
        if batches:
            with engine.dask_client(scheduler, local_workers) as client:
                run = engine.run_batches(client, batches, keep, lost)
    ordered = tuple(records[i] for i in range(design.count))
    summary = summarise_study(design, ordered, analysis, study.seed, _scan_unit(study))
    return StudyResult(study, design, analysis, ordered, summary, reused, run.workers, run.wall_seconds,
                       run.worker_seconds, run.overhead, size, run.tasks)


@dataclass(frozen=True)
class _Lost:
    records: tuple[dict[str, Any], ...]
    seconds: float = 0.0


def _scan_unit(study: Any) -> str:
    from asymrotor_cli.rotorfile import units

    kind = study.analysis.scan_kind
    return units.SI_UNITS[kind] if kind else ""
