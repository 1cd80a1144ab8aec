"""Study benchmark: threshold cases of config3 through the Dask engine, 1 and 2 local workers.

Run ``python -m asymrotor_cli.bench_studies`` (``--cases 1000`` by default,
``--write docs/figures/study-benchmark.json`` to keep the figures and
rewrite docs/performance.md's section 8 from them; ``python -m
asymrotor_cli.bench --write`` renders that section from the same file).  Measured side by side in one run on
the same cases: 60 of the cases (every n-th) one by one in this process
without Dask (the work itself), the study on an embedded cluster of one worker, and of two.
The scheduling overhead is the share of the workers' wall time not spent
in cases (:attr:`~asymrotor_cli.studies.engine.EngineRun.overhead`), and,
independently, one worker's wall time against the serial loop's.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["study_benchmark", "main"]

STUDY = """\
rotor: {rotor}
name: bench
fixed:
  analysis.max_field_length: 3 cm
parameters:
  - name: central_mass
    path: stations.center.mass
    distribution: {{type: uniform, low: 14 kg, high: 17 kg}}
  - name: bearing_damping
    paths: [supports.bearing_left.damping, supports.bearing_right.damping]
    distribution: {{type: log-uniform, low: 1e4 N*s/m, high: 6e4 N*s/m}}
sampling: {{method: monte-carlo, cases: {cases}, seed: 1}}
analysis:
  running_speeds: [8750 rpm]
"""

#: Cases of the serial loop (the same first cases of the study), for the per-case cost without Dask.
SERIAL_CASES: int = 60
#: Cases per hour the cluster-size estimate is made for.
TARGET_CASES_PER_HOUR: float = 1e6


def _study(folder: Path, cases: int):
    from asymrotor_cli.rotorfile.study_file import read_study

    rotor = Path(__file__).resolve().parents[1] / "rotors" / "config3.yaml"
    path = folder / "bench-study.yaml"
    path.write_text(STUDY.format(rotor=json.dumps(str(rotor)), cases=cases))
    return read_study(path)


def study_benchmark(cases: int) -> dict:
    """Throughput of ``cases`` config3 threshold cases: serial, one worker, two workers."""
    from asymrotor_cli.analyses.study_cases import evaluate_case
    from asymrotor_cli.analyses.study_design import study_design
    from asymrotor_cli.studies.runner import case_analysis, run_study

    with tempfile.TemporaryDirectory() as folder:
        study = _study(Path(folder), cases)
    design = study_design(study.parameters, study.method, study.cases, study.seed)
    analysis = case_analysis(study)
    paths = tuple(p.paths for p in study.parameters)
    serial = min(SERIAL_CASES, cases)
    evaluate_case(study.rotor.data, study.rotor.path, paths, analysis, design.values[0])  # kernel loaded
    sample = design.values[:: max(1, cases // serial)][:serial]  # spread over the design: the same mix of cases
    start = time.perf_counter()
    for row in sample:
        evaluate_case(study.rotor.data, study.rotor.path, paths, analysis, row)
    serial_rate = len(sample) / (time.perf_counter() - start)
    rows = {"cases": cases, "serial_cases": serial, "serial_cases_per_s": serial_rate}
    for workers in (1, 2):
        print(f"bench_studies: {cases} cases on {workers} worker(s)", file=sys.stderr, flush=True)
        start = time.perf_counter()
        result = run_study(study, None, workers=workers)
        total = time.perf_counter() - start
        rows[f"workers_{workers}"] = {
            "cases_per_s": cases / result.wall_seconds,
            "wall_s": result.wall_seconds,
            "with_cluster_start_s": total,
            "worker_s": result.worker_seconds,
            "overhead": result.overhead,
            "batch_size": result.batch_size,
            "tasks": result.tasks,
            "failed": result.summary.failed,
        }
    one, two = rows["workers_1"], rows["workers_2"]
    rows["two_over_one"] = two["cases_per_s"] / one["cases_per_s"]
    rows["one_worker_over_serial"] = one["cases_per_s"] / serial_rate
    rows["workers_for_target"] = TARGET_CASES_PER_HOUR / 3600.0 / (two["cases_per_s"] / 2)
    rows["machine"] = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m asymrotor_cli.bench_studies", description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000, help="cases of the study (default 1000)")
    parser.add_argument("--write", type=Path, help="write the figures as JSON (docs/figures/study-benchmark.json)")
    args = parser.parse_args(argv)
    rows = study_benchmark(args.cases)
    text = json.dumps(rows, indent=1)
    print(text)
    print(f"two workers / one: {rows['two_over_one']:.2f}x; one worker / serial loop: "
          f"{rows['one_worker_over_serial']:.3f}; overhead {100 * (rows['workers_2']['overhead'] or 0):.1f} % (2 workers); "
          f"about {rows['workers_for_target']:.0f} workers for 1e6 cases an hour")
    if args.write is not None:
        from asymrotor_cli.outputs.atomic_files import write_files
        from asymrotor_cli.outputs.performance_page import with_study_section

        page = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
        args.write.parent.mkdir(parents=True, exist_ok=True)
        write_files({args.write: text + "\n", page: with_study_section(page.read_text(), rows)})
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
