"""Dask distributed as the study engine: an embedded local cluster, or an existing scheduler.

The embedded cluster is worker processes (one thread each) bound to
127.0.0.1, started and closed here.  An existing cluster is reached by its
address (``tcp://host:8786``) or a scheduler file; the tasks are the same.
A task is a batch of cases (:class:`~asymrotor_cli.analyses.study_cases.CaseBatch`);
a batch whose worker is lost is rerun by Dask on another worker, and once
more here if Dask gives up on it, before its cases are recorded as failed.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asymrotor_cli.analyses.study_cases import BatchOutcome, CaseBatch, run_batch
from asymrotor_cli.errors import OptionError

__all__ = [
    "MAX_BATCH",
    "BATCH_RESUBMITS",
    "EngineRun",
    "batch_size",
    "dask_client",
    "worker_count",
    "run_batches",
]

#: Most cases per task by default (a config3 case takes 0.3-0.5 s, so a task 5-8 s).
MAX_BATCH: int = 16
#: Tasks per worker aimed at, so that the work stays balanced to the end.
TASKS_PER_WORKER: int = 4
#: How often a batch is sent again after Dask reports its workers lost.
BATCH_RESUBMITS: int = 2
#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT: float = 20.0


@dataclass(frozen=True)
class EngineRun:
    """How a set of batches ran.

    Parameters
    ----------
    wall_seconds : float
        From the first task sent to the last result received [s].
    worker_seconds : float
        Sum of the batches' run times inside the workers [s].
    workers : int
        Workers of the cluster when the run started.
    tasks : int
        Batches sent, resubmissions included.
    resubmitted : int
        Batches sent again after their workers were lost.
    """

    wall_seconds: float
    worker_seconds: float
    workers: int
    tasks: int
    resubmitted: int

    @property
    def overhead(self) -> float | None:
        """Share of the workers' wall time not spent in cases: scheduling, transfer, idle tail."""
        capacity = self.wall_seconds * self.workers
        return None if capacity <= 0 else max(0.0, 1.0 - self.worker_seconds / capacity)


def batch_size(cases: int, workers: int, requested: int | None = None) -> int:
    """Cases per task: the study's choice, else about :data:`TASKS_PER_WORKER` tasks per worker, at most :data:`MAX_BATCH`."""
    if requested is not None:
        return int(requested)
    return max(1, min(MAX_BATCH, math.ceil(cases / (TASKS_PER_WORKER * max(1, workers)))))


def _warm_worker() -> str:
    """Load the compiled chain in a worker before its first case (runs once per worker)."""
    from asymrotor_cli.solvers.transfer import chain_in_use

    return str(chain_in_use())


@contextmanager
def dask_client(scheduler: str | None, workers: int) -> Iterator[Any]:
    """A Dask client: of an embedded local cluster, or of an existing scheduler.

    Parameters
    ----------
    scheduler : str or None
        None: start a local cluster of ``workers`` processes on 127.0.0.1
        and close it on exit.  Else the address of a running scheduler
        (``tcp://127.0.0.1:8786``) or the path of its scheduler file.
    workers : int
        Worker processes of the local cluster.

    Yields
    ------
    distributed.Client

    Raises
    ------
    OptionError
        If the scheduler cannot be reached.
    """
    from distributed import Client, LocalCluster

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler is None:
        # the scheduler's HTTP routes on a free loopback port (None would take 127.0.0.1:8787, shared by every run)
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as client:
            client.run(_warm_worker)
            yield client
        return
    try:
        if Path(scheduler).is_file():
            client = Client(scheduler_file=scheduler, timeout=CONNECT_TIMEOUT)
        else:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as error:
        raise OptionError(f"cannot reach the Dask scheduler {scheduler!r}: {error}") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except TimeoutError:
            raise OptionError(f"no worker joined the Dask scheduler {scheduler!r} within {CONNECT_TIMEOUT:g} s; "
                              "start workers with: dask worker ADDRESS --nthreads 1") from None
        try:
            client.run(_warm_worker)
        except Exception as error:  # noqa: BLE001 - whatever the remote workers raised
            raise OptionError(f"the workers of {scheduler!r} cannot run asymrotor ({type(error).__name__}: {error}); "
                              "install the same asymrotor version where they run") from None
        yield client


def worker_count(client: Any) -> int:
    """Workers the client's cluster has now."""
    return len(client.scheduler_info().get("workers", {}))


def run_batches(client: Any, batches: Sequence[CaseBatch], on_outcome: Callable[[BatchOutcome], None],
                on_lost: Callable[[CaseBatch, str], None]) -> EngineRun:
    """Run batches on the cluster, handing each outcome over as it arrives.

    Parameters
    ----------
    client : distributed.Client
    batches : sequence of CaseBatch
    on_outcome : callable
        Called with each :class:`BatchOutcome`, in the order they finish.
    on_lost : callable
        Called with a batch and the reason when it could not be run
        (its workers were lost :data:`BATCH_RESUBMITS` + 1 times).

    Returns
    -------
    EngineRun
    """
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    workers = worker_count(client)
    start = time.perf_counter()
    tries: dict[Any, tuple[CaseBatch, int]] = {}
    futures = []
    for batch in batches:
        future = client.submit(run_batch, batch, pure=False)
        tries[future.key] = (batch, 0)
        futures.append(future)
    pending = as_completed(futures)
    worker_seconds = 0.0
    tasks, resubmitted = len(futures), 0
    for future in pending:
        batch, attempt = tries.pop(future.key)
        try:
            outcome = future.result()
        except KilledWorker as error:
            if attempt < BATCH_RESUBMITS:
                again = client.submit(run_batch, batch, pure=False)
                tries[again.key] = (batch, attempt + 1)
                pending.add(again)
                tasks += 1
                resubmitted += 1
            else:
                on_lost(batch, f"its workers were lost {attempt + 1} times: {error}")
            continue
        finally:
            future.release()
        worker_seconds += outcome.seconds
        on_outcome(outcome)
    return EngineRun(time.perf_counter() - start, worker_seconds, workers, tasks, resubmitted)
