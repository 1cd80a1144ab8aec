"""Studies on real Dask clusters: results that depend on neither the workers nor the engine, faults survived.

Every cluster here is real and local: an embedded cluster started by the
study, or a ``dask scheduler`` and two ``dask worker`` processes started by
the test on 127.0.0.1 and stopped by it (each in its own process group,
with a time limit on every wait).

The Monte Carlo check uses the undamped asymmetric Jeffcott rotor (a point
mass m at mid-span of a massless shaft on rigid pins), with k = 1 / (L^3/(48 E I)
+ L/(4 kappa G A) + 1/(2 kb)) per principal plane.  In the rotating frame its
roots at speed w solve (s^2 - w^2 + a1)(s^2 - w^2 + a2) + 4 w^2 s^2 = 0,
a_i = k_i/m, a quadratic in u = s^2 (e.g. Genta, "Dynamics of Rotating
Systems", 2005, sec. 11.3): unstable exactly when a1 < w^2 < a2, with the
real root sqrt(u).  With m normal, the probability of instability at w is
Phi((k2/w^2 - mu)/sigma) - Phi((k1/w^2 - mu)/sigma).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from scipy import stats
from test_study_files import ROTOR

pytestmark = pytest.mark.long

DASK = Path(sys.executable).parent / "dask"
CLI = [sys.executable, "-m", "asymrotor_cli.cli"]
#: Longest wait for any one thing (a scheduler file, a store line, a run) [s].
WAIT = 120.0

STUDY = """\
rotor: rotor.yaml
name: faults
parameters:
  - {name: damping, path: supports.damper.damping, distribution: {type: uniform, low: 300 N*s/m, high: 900 N*s/m}}
  - {name: mass, path: stations.disk.mass, distribution: {type: normal, mean: 20 kg, std: 1 kg}}
sampling: {method: monte-carlo, cases: 40, seed: 9}
batch_size: 2
analysis:
  running_speeds: [6000 rpm]
"""

JEFFCOTT = """\
name: asymmetric Jeffcott rotor
include_shaft_mass: false
materials:
  steel: {elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}
stations:
  - {name: left, z: 0}
  - {name: disk, z: 30 cm, mass: 5 kg}
  - {name: right, z: 60 cm}
sections:
  - {from: left, to: right, material: steel, shape: {type: flats, major_diameter: 2 cm, across_flats: 1.7 cm}}
supports:
  - {station: left, stiffness: 1e12 N/m}
  - {station: right, stiffness: 1e12 N/m}
analysis: {speed_from: 1500 rpm, speed_to: 3000 rpm, speed_count: 8}
"""

JEFFCOTT_STUDY = """\
rotor: jeffcott.yaml
parameters:
  - {name: mass, path: stations.disk.mass, distribution: {type: normal, mean: 5 kg, std: 0.5 kg}}
sampling: {method: monte-carlo, cases: 48, seed: 4}
analysis:
  type: peak-real
  running_speeds: [2340 rpm]
"""


def _wait(condition, what: str, limit: float = WAIT) -> None:
    end = time.monotonic() + limit
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {limit:.0f} s waiting for {what}")
        time.sleep(0.05)


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGTERM)
            process.wait(timeout=20)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            process.wait(timeout=20)


@contextmanager
def external_cluster(folder: Path, workers: int = 2) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A ``dask scheduler`` and ``workers`` ``dask worker`` processes on 127.0.0.1, stopped on exit."""
    scheduler_file = folder / "scheduler.json"
    processes: list[subprocess.Popen] = []
    try:
        processes.append(subprocess.Popen(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(scheduler_file)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        _wait(scheduler_file.exists, "the scheduler file")
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:"), address
        worker_processes = []
        for _ in range(workers):
            worker_processes.append(subprocess.Popen(
                [str(DASK), "worker", address, "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                 "--death-timeout", "60"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                env={**os.environ, "OPENBLAS_NUM_THREADS": "1"}))
        processes.extend(worker_processes)
        yield address, worker_processes
    finally:
        for process in reversed(processes):
            _stop(process)


def _folder(tmp_path: Path, name: str, study: str = STUDY) -> Path:
    folder = tmp_path / name
    folder.mkdir()
    (folder / "rotor.yaml").write_text(ROTOR)
    (folder / "jeffcott.yaml").write_text(JEFFCOTT)
    (folder / "study.yaml").write_text(study)
    return folder


def _run(folder: Path, *options: str, wait: bool = True) -> subprocess.Popen | subprocess.CompletedProcess:
    command = [*CLI, "study", "study.yaml", "--out", "out", "--no-plot", "--accept-incomplete", *options]
    if not wait:
        return subprocess.Popen(command, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                start_new_session=True, text=True)
    done = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=WAIT * 2)
    assert done.returncode == 0, done.stderr
    return done


def _tables(folder: Path) -> dict[str, bytes]:
    out = folder / "out"
    return {name: (out / f"faults-{name}").read_bytes() for name in ("cases.csv", "ranges.csv", "cases.parquet")}


def _store_lines(folder: Path) -> int:
    path = folder / "out" / "faults-store.jsonl"
    return path.read_text().count("\n") if path.exists() else 0


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict[str, bytes]:
    """The tables of an uninterrupted run on one embedded worker."""
    folder = _folder(tmp_path_factory.mktemp("reference"), "one")
    _run(folder, "--workers", "1")
    return _tables(folder)


def test_the_tables_do_not_depend_on_the_number_of_workers(tmp_path, reference):
    """4 workers here against the reference's 1; 2 workers: the resumed run below, and the external cluster."""
    folder = _folder(tmp_path, "w4")
    _run(folder, "--workers", "4")
    assert _tables(folder) == reference
    summary = json.loads((folder / "out" / "faults-summary.json").read_text())
    assert summary["engine"]["workers"] == 4 and summary["cases"] == 40
    # a few cases end in an undecided interval next to their threshold: failed, in the same way every time
    assert summary["failed"] == reference["cases.csv"].count(b",failed,") > 0


def test_an_external_cluster_that_loses_a_worker_mid_study_gives_the_same_tables(tmp_path, reference):
    """A ``dask scheduler`` and two ``dask worker`` processes: the same tables as the embedded single worker,
    even with one worker killed (SIGKILL, its whole process group) once the first results are in."""
    folder = _folder(tmp_path, "killed-worker")
    with external_cluster(tmp_path) as (address, workers):
        running = _run(folder, "--scheduler", address, wait=False)
        try:
            _wait(lambda: _store_lines(folder) >= 4 or running.poll() is not None, "the first results")
            assert running.poll() is None, "the study finished before a worker could be killed"
            os.killpg(workers[0].pid, signal.SIGKILL)
            out, err = running.communicate(timeout=WAIT * 2)
        finally:
            _stop(running)
        assert running.returncode == 0, err
    assert _tables(folder) == reference
    keys = [json.loads(line)["key"] for line in (folder / "out" / "faults-store.jsonl").read_text().splitlines()]
    assert len(keys) == 40 and len(set(keys)) == 40  # every case done once
    summary = json.loads((folder / "out" / "faults-summary.json").read_text())
    assert summary["engine"]["workers"] == 2


def test_a_study_killed_and_rerun_resumes_and_gives_the_same_tables(tmp_path, reference):
    folder = _folder(tmp_path, "resumed")
    running = _run(folder, "--workers", "2", wait=False)
    try:
        _wait(lambda: _store_lines(folder) >= 6 or running.poll() is not None, "the first results")
        assert running.poll() is None, "the study finished before it could be killed"
        os.killpg(running.pid, signal.SIGKILL)  # the command and its cluster, with no chance to clean up
        running.wait(timeout=WAIT)
    finally:
        _stop(running)
    kept = _store_lines(folder)
    assert 6 <= kept < 40
    assert not (folder / "out" / "faults-cases.csv").exists()
    done = _run(folder, "--workers", "2")
    assert f"{kept} taken from the store" in done.stdout
    assert _tables(folder) == reference  # and so 2 embedded workers give the 1-worker tables
    assert json.loads((folder / "out" / "faults-summary.json").read_text())["engine"]["workers"] == 2


def test_monte_carlo_probability_of_instability_matches_the_closed_form(tmp_path):
    from asymrotor_cli.rotorfile.study_file import read_study
    from asymrotor_cli.studies.runner import run_study

    folder = _folder(tmp_path, "jeffcott", JEFFCOTT_STUDY)
    study = read_study(folder / "study.yaml")
    result = run_study(study, None, workers=2)
    from asymrotor_cli.rotorfile.assembly import model_from_data

    shaft = model_from_data(dict(study.rotor.data), "jeffcott.yaml").fields[0]  # the flats' section properties
    span, e, g = 0.6, 200e9, 200e9 / 2.6
    assert 2 * shaft.length == span and shaft.elastic_modulus == e
    bending = [span**3 / (48 * e * i) for i in (shaft.second_moment_xi, shaft.second_moment_eta)]
    shear = span / (4 * shaft.shear_coefficient * g * shaft.area)
    k1, k2 = (1.0 / (b + shear + 1 / 2e12) for b in bending)
    speed = study.analysis.running_speeds[0]
    for record in result.records:
        assert record["status"] == "ok", record["reason"]
        (mass,) = record["values"]
        a1, a2 = k1 / mass, k2 / mass
        b, c = a1 + a2 + 2 * speed**2, (a1 - speed**2) * (a2 - speed**2)
        u = (-b + math.sqrt(b * b - 4 * c)) / 2  # the larger root in s^2
        (real,) = record["result"]["max_real_per_s"]
        (unstable,) = record["result"]["unstable_at_running_speeds"]
        assert unstable == (a1 < speed**2 < a2)
        if unstable:
            assert real == pytest.approx(math.sqrt(u), rel=1e-7)
        else:  # undamped and stable: every root on the imaginary axis
            assert abs(real) < 1e-6 * speed
    _, found = result.summary.running[0]
    mu, sigma = 5.0, 0.5
    exact = stats.norm.cdf((k2 / speed**2 - mu) / sigma) - stats.norm.cdf((k1 / speed**2 - mu) / sigma)
    assert 0.2 < exact < 0.8  # a running speed where the question is open
    assert found.decided == 48 and found.low <= exact <= found.high, (found, exact)
