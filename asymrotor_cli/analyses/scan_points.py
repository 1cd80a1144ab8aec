"""The points of a scan: a model rebuilt from its file data with one parameter changed, analysed in this process or in worker processes (fixed chunks, so the results do not depend on the number of workers)."""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

from asymrotor_cli.analyses.speed_grids import ProgressCallback
from asymrotor_cli.analyses.stability import threshold
from asymrotor_cli.analyses.sweep_results import ThresholdResult
from asymrotor_cli.errors import AsymrotorError
from asymrotor_cli.model.rotor import RotorModel

__all__ = [
    "SCAN_CHUNK",
    "ModelBuilder",
    "ScanOptions",
    "available_cpus",
    "default_workers",
    "analyse_values",
    "fail_on_error",
]


#: Consecutive scan values analysed in order by one worker.
SCAN_CHUNK: int = 4


# --------------------------------------------------------------------------
# building models and analysing them, in this process or in workers
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class ModelBuilder:
    """Rotor models with the same value written at one or more parameter paths."""

    raw_data: Mapping[str, Any]
    source: str
    paths: tuple[str, ...]

    def __call__(self, value: float) -> RotorModel:
        from asymrotor_cli.rotorfile.assembly import model_from_data
        from asymrotor_cli.rotorfile.parameters import set_parameter

        data: Any = self.raw_data
        for path in self.paths:
            data = set_parameter(data, path, float(value))
        return model_from_data(data, self.source)


@dataclass(frozen=True)
class ScanOptions:
    """What every analysis of a scan shares."""

    grid: tuple[float, ...]
    method: str
    frequency_factor: float | None
    real_tolerance: float | None

    @property
    def level(self) -> float:
        """The real part crossings are located at: zero, or the fixed tolerance [1/s]."""
        return 0.0 if self.real_tolerance is None else self.real_tolerance

    def analyse(self, model: RotorModel, locate: bool, start_roots: Any = None) -> ThresholdResult:
        return threshold(
            model,
            self.grid,
            method=self.method,
            frequency_factor=self.frequency_factor,
            real_tolerance=self.real_tolerance,
            locate=locate,
            start_roots=start_roots,
        )


def _analyse_chunk(
    builder: ModelBuilder, options: ScanOptions, values: Sequence[float], locate: bool
) -> list[ThresholdResult] | str:
    """Analyses of consecutive values, each starting from the last one's roots.

    Returns the error message instead of raising, because the tool's
    exceptions do not all survive the trip back from a worker process.
    """
    try:
        results: list[ThresholdResult] = []
        start = None
        for value in values:
            results.append(options.analyse(builder(value), locate, start))
            start = results[-1].sweep.root_sets  # starting points at every grid speed
        return results
    except AsymrotorError as error:
        return str(error)


def _ignore_interrupts() -> None:
    """Worker initialiser: Ctrl-C is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity where the system tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def default_workers() -> int:
    """Worker processes used by default: the CPUs available, at most 4."""
    return min(4, available_cpus())


def analyse_values(
    builder: ModelBuilder,
    options: ScanOptions,
    values: Sequence[float],
    locate: bool,
    workers: int,
    progress: ProgressCallback | None,
) -> list[ThresholdResult]:
    chunks = [list(values[i : i + SCAN_CHUNK]) for i in range(0, len(values), SCAN_CHUNK)]
    outcomes: list[list[ThresholdResult] | str] = []
    done = 0
    parallel = workers > 1 and len(chunks) > 1 and "fork" in multiprocessing.get_all_start_methods()
    if not parallel:
        for chunk in chunks:
            outcomes.append(_analyse_chunk(builder, options, chunk, locate))
            fail_on_error(outcomes[-1])
            done += len(chunk)
            if progress is not None:
                progress(done, len(values))
        return [r for outcome in outcomes for r in outcome]  # type: ignore[union-attr]
    # the chain is chosen (and a fallback reported) once, here, before the workers fork
    from asymrotor_cli.solvers.transfer import chain_in_use

    chain_in_use()
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(min(workers, len(chunks)), mp_context=context, initializer=_ignore_interrupts) as pool:
        futures = [pool.submit(_analyse_chunk, builder, options, chunk, locate) for chunk in chunks]
        try:
            for chunk, future in zip(chunks, futures):
                outcomes.append(future.result())
                fail_on_error(outcomes[-1])
                done += len(chunk)
                if progress is not None:
                    progress(done, len(values))
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return [r for outcome in outcomes for r in outcome]  # type: ignore[union-attr]


def fail_on_error(outcome: list[ThresholdResult] | str) -> None:
    if isinstance(outcome, str):
        raise AsymrotorError(outcome)
