"""Benchmark suite: transfer-matrix solver against the dense formulation.

Run ``python -m asymrotor_cli.bench`` (add ``--quick`` for a short smoke run,
``--write docs/performance.md`` to regenerate the performance page).  Every
figure is measured side by side in one run, so that ratios stay fair on a
noisy machine; absolute times are for orientation only.

1. A 200-speed sweep of ``rotors/config3.yaml``, transfer-matrix against
   dense on the same model and root set, with the worst root disagreement.
2. Scaling: one eigen-solve (the lowest ten or so roots) of generated rotors of
   10 ... 1000 stations by each method (dense while it is affordable), the
   fitted exponent of cost against stations and the agreement with dense.
3. Start-up: ``asymrotor --help`` and ``asymrotor model`` as whole processes
   beside ``python -c pass``.
4. Peak memory of the largest eigen-solve by each method.
5. A 40-diameter ``diameter-scan`` of ``rotors/config3.yaml`` as a whole
   process, with the default number of workers and with one.
6. The compiled chain (:mod:`asymrotor_cli.solvers.transfer_kernel`): the sweep of
   figure 1 by the numpy chain in a process with ``ASYMROTOR_KERNEL=numpy``,
   and the cost of the first call of a process, compiling (empty numba cache)
   and loading the cached code.

The page names the transfer chain that was timed and the OpenBLAS core type
(kernel family) numpy's BLAS ran with.  The benchmark fails (exit status 1)
when the compiled chain was expected -- numba imports and
``ASYMROTOR_KERNEL=numpy`` is not set -- but the numpy chain ran, in this
process or in the first-call processes of figure 6, or when figure 6's
numpy-chain process did not run the numpy chain.  ``--check-chain`` only
prints the chain and the OpenBLAS core and makes that check (``.ci/run``
uses it to show which kernels each of its runs exercised).
"""

from __future__ import annotations

import os

# Single-threaded BLAS for both methods, so that CPU time measures the work.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse
import json
import math
import platform
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from asymrotor_cli.model.rotor import (
    Field,
    RotorModel,
    Station,
    Support,
    SupportCoefficients,
)
from asymrotor_cli.outputs.performance_page import chain_line, performance_page
from asymrotor_cli.solvers.root_sets import SearchRegion
from asymrotor_cli.solvers.roots import find_roots, find_roots_series

RPM = math.pi / 30.0
ROOT = Path(__file__).resolve().parent.parent


def generated_rotor(stations: int) -> RotorModel:
    """A uniform steel shaft with flats in its middle third, three disks, two bearings.

    The same physical rotor at every station count (only the discretisation
    changes), so the roots in a fixed region converge and their number stays
    the same.

    Parameters
    ----------
    stations : int
        Number of stations (at least 10).
    """
    length, diameter = 1.2, 0.05  # m
    e, g, rho = 2.07e11, 8.0e10, 7850.0  # Pa, Pa, kg/m^3
    area = math.pi * diameter**2 / 4
    inertia = math.pi * diameter**4 / 64
    z = np.linspace(0.0, length, stations)
    l = z[1] - z[0]
    mass = np.full(stations, rho * area * l)
    mass[[0, -1]] /= 2
    jt = np.full(stations, rho * inertia * l / 2)
    jp = 2 * jt
    for fraction, disk in ((0.0, 6.0), (0.5, 15.0), (1.0, 6.0)):
        i = int(round(fraction * (stations - 1)))
        mass[i] += disk
        jt[i] += disk * 0.12**2 / 4
        jp[i] += disk * 0.12**2 / 2
    station_list = tuple(
        Station(f"s{i}", float(z[i]), float(mass[i]), float(jt[i]), float(jp[i])) for i in range(stations)
    )
    fields = []
    for i in range(stations - 1):
        middle = length / 3 <= z[i] + l / 2 <= 2 * length / 3
        fields.append(Field(l, e, g, area, inertia * (0.8 if middle else 1.0), inertia, 0.9, 0.0))
    bearing = SupportCoefficients(stiffness=4e7, damping=3e3)
    left, right = int(round(0.2 * (stations - 1))), int(round(0.8 * (stations - 1)))
    supports = (Support("left", left, (), (bearing,)), Support("right", right, (), (bearing,)))
    return RotorModel(station_list, tuple(fields), supports, name=f"generated-{stations}")


def _timed(function, repeats: int = 1) -> tuple[float, object]:
    """Best of ``repeats`` runs, in CPU time of this process [s].

    With single-threaded BLAS (set at the top of this module) the CPU time is
    what the computation costs, whatever else a shared machine is doing.
    """
    best, result = math.inf, None
    for _ in range(repeats):
        cpu = time.process_time()
        result = function()
        best = min(best, time.process_time() - cpu)
    return best, result


def _worst_gap(tmm: np.ndarray, dense: np.ndarray) -> float:
    if len(tmm) != len(dense):
        return math.inf
    return max((float(np.min(np.abs(tmm - v)) / max(abs(v), 1.0)) for v in dense), default=0.0)


def config3_model(max_field_length: str | None = None) -> RotorModel:
    """``rotors/config3.yaml``, optionally meshed with another largest field length."""
    from asymrotor_cli.rotorfile.assembly import model_from_data
    from asymrotor_cli.rotorfile.document import read_rotor_document
    from asymrotor_cli.rotorfile.loading import load_rotor
    from asymrotor_cli.rotorfile.parameters import set_parameter

    path = ROOT / "rotors" / "config3.yaml"
    if max_field_length is None:
        return load_rotor(path)
    data = set_parameter(read_rotor_document(path).data, "analysis.max_field_length", max_field_length)
    return model_from_data(data, str(path))


class ChainMismatch(RuntimeError):
    """The transfer chain that ran is not the one the benchmark was to time."""


def expected_chain() -> tuple[str, str]:
    """The chain this process should run: ``("compiled", "")``, or ``("numpy", why)``.

    Compiled unless ``ASYMROTOR_KERNEL=numpy`` is set or numba cannot be
    imported (then the numpy chain is the documented fallback).
    """
    if os.environ.get("ASYMROTOR_KERNEL", "").strip().lower() == "numpy":
        return "numpy", "ASYMROTOR_KERNEL=numpy is set"
    try:
        import numba  # noqa: F401
    except ImportError as error:
        return "numpy", f"numba cannot be imported ({error})"
    return "compiled", ""


def check_chain(expected: str, used: tuple[str, str], where: str) -> None:
    """Raise :class:`ChainMismatch` when ``used`` (as from :func:`~asymrotor_cli.solvers.transfer.chain_in_use`) is not ``expected``."""
    name, reason = used
    if name == expected:
        return
    if expected == "compiled":
        raise ChainMismatch(
            f"{where}: the compiled transfer chain was expected (numba imports and ASYMROTOR_KERNEL is not numpy) "
            f"but the numpy chain ran ({reason or 'no reason given'}); its times would be the numpy chain's"
        )
    raise ChainMismatch(f"{where}: the {expected} transfer chain was expected but the {name} chain ran")


def _loaded_openblas_libraries() -> list[Path]:
    """The OpenBLAS shared libraries loaded in this process (numpy's first), found in /proc/self/maps or beside numpy and scipy."""
    found: list[Path] = []
    try:
        with open("/proc/self/maps", encoding="utf-8") as maps:
            for line in maps:
                fields = line.split()
                if len(fields) >= 6 and "openblas" in fields[-1].lower() and fields[-1].startswith("/"):
                    path = Path(fields[-1])
                    if path not in found:
                        found.append(path)
    except OSError:  # not Linux: the wheels' bundled libraries
        site = Path(np.__file__).resolve().parent.parent
        for folder in ("numpy.libs", "numpy/.dylibs", "scipy.libs", "scipy/.dylibs"):
            found += sorted((site / folder).glob("*openblas*"))
    return sorted(found, key=lambda p: "numpy" not in str(p))


def openblas_cores() -> list[tuple[str, str]]:
    """``(owner, core name)`` of every loaded OpenBLAS, e.g. ``("numpy", "Haswell")``.

    The core name is what OpenBLAS's ``openblas_get_corename`` returns: the
    kernel family it picked for this CPU, or the one ``OPENBLAS_CORETYPE``
    forced.  The wheels' builds prefix and suffix the symbol
    (``scipy_openblas_get_corename64_`` in numpy's 64-bit-integer build).
    """
    import ctypes

    cores = []
    for path in _loaded_openblas_libraries():
        owner = next((name for name in ("numpy", "scipy") if f"{name}.libs" in str(path) or f"/{name}/" in str(path)),
                     path.name)
        try:
            library = ctypes.CDLL(str(path))
        except OSError as error:
            cores.append((owner, f"unknown ({error})"))
            continue
        for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename64_",
                       "openblas_get_corename"):
            function = getattr(library, symbol, None)
            if function is not None:
                function.restype = ctypes.c_char_p
                function.argtypes = []
                cores.append((owner, function().decode(errors="replace").strip()))
                break
        else:
            cores.append((owner, "unknown (no openblas_get_corename)"))
    return cores


def openblas_core() -> str:
    """The OpenBLAS core name(s) of this process, for the page: ``"Haswell"``, or one per library if they differ."""
    cores = openblas_cores()
    if not cores:
        return "no OpenBLAS loaded (numpy uses another BLAS)"
    if len({core for _, core in cores}) == 1:
        return cores[0][1] + f" ({', '.join(owner for owner, _ in cores)})"
    return ", ".join(f"{core} ({owner})" for owner, core in cores)


def check_chain_only() -> int:
    """``--check-chain``: print the chain and the OpenBLAS core, check the chain, exit."""
    import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS too, which the dense solver uses)

    from asymrotor_cli.solvers.transfer import chain_in_use

    used = chain_in_use()
    print(f"{chain_line(used)}; OpenBLAS core: {openblas_core()}", flush=True)
    check_chain(expected_chain()[0], used, "this process")
    return 0


def _numba_version() -> str:
    from asymrotor_cli.solvers import transfer_kernel

    if not transfer_kernel.available():
        return "compiled chain off (numba missing or ASYMROTOR_KERNEL=numpy)"
    import numba

    return f"numba {numba.__version__}"


def _sweep_case(speed_count: int, max_field_length: str | None) -> tuple[RotorModel, np.ndarray, list]:
    """config3, the speeds of figure 1's sweep and a search region for each (roots below twice the top speed)."""
    model = config3_model(max_field_length)
    lo, hi = model.speed_range or (4000 * RPM, 14000 * RPM)
    speeds = np.linspace(lo, hi, speed_count)
    return model, speeds, [SearchRegion.for_speed(s, hi, model.frequency_factor) for s in speeds]


def sweep_benchmark(speed_count: int, max_field_length: str | None = None) -> dict:
    """Figure 1: a sweep of config3 by both methods."""
    model, speeds, regions = _sweep_case(speed_count, max_field_length)
    tmm_time, tmm = _timed(lambda: find_roots_series(model, speeds, regions=regions), repeats=3)
    dense_time, dense = _timed(
        lambda: [find_roots(model, s, region=r, method="dense") for s, r in zip(speeds, regions)]
    )
    worst = max(_worst_gap(a.values, b.values) for a, b in zip(tmm, dense))
    return {
        "mesh": max_field_length or "as in the file (1 cm)",
        "stations": model.station_count,
        "speeds": speed_count,
        "roots": sum(len(r.roots) for r in tmm),
        "incomplete": sum(not r.complete for r in tmm),
        "tmm_s": tmm_time,
        "dense_s": dense_time,
        "ratio": dense_time / tmm_time,
        "worst_relative_gap": worst,
    }


def anisotropic_config3(max_field_length: str | None = None) -> RotorModel:
    """config3 on anisotropic bearings: k_xx = 1.3 k, k_yy = 0.7 k (k the file's isotropic stiffness), same damping."""
    from dataclasses import replace as replaced

    from asymrotor_cli.model.rotor import Support, SupportCoefficients

    model = config3_model(max_field_length)
    supports = []
    for support in model.supports:
        c = support.coefficients_at(0.0)
        matrices = SupportCoefficients.from_matrices(np.diag([1.3 * c.stiffness, 0.7 * c.stiffness]),
                                                     np.diag([c.damping, c.damping]))
        supports.append(Support(support.name, support.station_index, (), (matrices,), anisotropic=True))
    return replaced(model, supports=tuple(supports), name="config3_anisotropic")


def anisotropic_benchmark(speed_count: int, floquet_speeds: int, max_field_length: str | None = None) -> dict:
    """Issue 14's figures: a sweep of config3 on anisotropic bearings by Hill's method, against the
    isotropic sweep of the same rotor and the Floquet reference, side by side in one process.

    The Floquet reference is timed at ``floquet_speeds`` speeds of the sweep and scaled to the sweep's
    speed count (it costs the same at every speed: its sub-steps follow the model's highest frequency);
    0 leaves it out (its figures are then None).
    """
    from asymrotor_cli.solvers.floquet import floquet_exponents

    isotropic, speeds, regions = _sweep_case(speed_count, max_field_length)
    anisotropic = anisotropic_config3(max_field_length)
    iso_time, _ = _timed(lambda: find_roots_series(isotropic, speeds, regions=regions))
    hill_time, hill = _timed(lambda: find_roots_series(anisotropic, speeds, regions=regions))
    floquet_sweep = None
    picked = speeds[np.linspace(0, speeds.size - 1, floquet_speeds).astype(int)] if floquet_speeds else speeds[:0]
    if picked.size:
        floquet_time, _ = _timed(lambda: [floquet_exponents(anisotropic, float(s)) for s in picked])
        floquet_sweep = floquet_time / picked.size * speed_count
    return {
        "mesh": max_field_length or "as in the file (1 cm)",
        "stations": anisotropic.station_count,
        "speeds": speed_count,
        "harmonics": sorted({r.harmonics for r in hill}),
        "incomplete": sum(not r.complete for r in hill),
        "isotropic_s": iso_time,
        "hill_s": hill_time,
        "floquet_s_scaled": floquet_sweep,
        "floquet_speeds_timed": int(picked.size),
        "hill_over_isotropic": hill_time / iso_time,
        "floquet_over_hill": None if floquet_sweep is None else floquet_sweep / hill_time,
    }


def scaling_benchmark(sizes: list[int], dense_limit_s: float) -> list[dict]:
    """Figure 2: one eigen-solve by each method against the number of stations."""
    speed = 3000 * RPM
    region = SearchRegion(max_imag=2600.0, min_real=-2600.0, max_real=2600.0)
    rows = []
    dense_allowed = True
    for n in sizes:
        model = generated_rotor(n)
        tmm_time, tmm = _timed(lambda: find_roots(model, speed, region=region), repeats=3)
        row = {"stations": n, "roots": len(tmm.roots), "complete": tmm.complete, "tmm_s": tmm_time}
        if dense_allowed:
            dense_time, dense = _timed(lambda: find_roots(model, speed, region=region, method="dense"))
            row.update(dense_s=dense_time, ratio=dense_time / tmm_time,
                       worst_relative_gap=_worst_gap(tmm.values, dense.values))
            # dense cost grows like n^3: skip the next size if it would exceed the limit
            dense_allowed = dense_time * (sizes[min(sizes.index(n) + 1, len(sizes) - 1)] / n) ** 3 < dense_limit_s
        rows.append(row)
    return rows


def fitted_exponent(rows: list[dict], key: str, low: int = 100) -> float | None:
    """Least-squares slope of log(time) against log(stations) for stations >= low."""
    points = [(r["stations"], r[key]) for r in rows if r["stations"] >= low and key in r]
    if len(points) < 2:
        return None
    x, y = np.log([p[0] for p in points]), np.log([p[1] for p in points])
    return float(np.polyfit(x, y, 1)[0])


def startup_benchmark(repeats: int) -> dict:
    """Figure 3: whole-process start-up times (median of several runs)."""
    exe = [sys.executable, "-m", "asymrotor_cli.cli"]
    rotor = str(ROOT / "rotors" / "config3.yaml")
    commands = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "asymrotor --help": exe + ["--help"],
        "asymrotor model rotors/config3.yaml": exe + ["model", rotor],
    }
    out = {}
    for label, command in commands.items():
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
            times.append(time.perf_counter() - start)
        out[label] = statistics.median(times)
    return out


def memory_benchmark(stations: int, dense_stations: int) -> dict:
    """Figure 4: peak traced memory of one eigen-solve by each method."""
    speed = 3000 * RPM
    region = SearchRegion(max_imag=2600.0, min_real=-2600.0, max_real=2600.0)
    out = {}
    for label, n, method in (("tmm", stations, "tmm"), ("dense", dense_stations, "dense")):
        model = generated_rotor(n)
        tracemalloc.start()
        find_roots(model, speed, region=region, method=method)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        out[label] = {"stations": n, "peak_mib": peak / 2**20}
    return out


def scan_benchmark(count: int) -> dict:
    """Figure 5: a diameter scan of config3 as a whole process (Fig. 6 range)."""
    exe = [sys.executable, "-m", "asymrotor_cli.cli", "diameter-scan", str(ROOT / "rotors" / "config3.yaml"),
           "--from", "4.5 cm", "--to", "6.51 cm", "--count", str(count), "--no-plot", "-q"]
    out: dict = {"count": count}
    import tempfile

    # fill numba's cache first, so that no worker compiles (figure 6 shows that cost)
    warm_up = "import numpy as np; from asymrotor_cli.bench import config3_model; " \
        "from asymrotor_cli.solvers.transfer import transfer_system; " \
        "s = transfer_system(config3_model(), 900.0); s.evaluate(np.array([1000j])); s.mode_shapes(np.array([1000j]))"
    subprocess.run([sys.executable, "-c", warm_up], check=True, cwd=ROOT)

    for label, extra in (("default jobs", []), ("one job", ["-j", "1"])):
        with tempfile.TemporaryDirectory() as folder:
            start, cpu = time.perf_counter(), os.times()
            subprocess.run(exe + ["--out", folder] + extra, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
            end = os.times()
        out[label] = {
            "wall_s": time.perf_counter() - start,
            "cpu_s": (end.children_user - cpu.children_user) + (end.children_system - cpu.children_system),
        }
    return out


def _subprocess_json(code: str, environment: dict[str, str]) -> dict:
    import json

    result = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=ROOT,
        env={**os.environ, **environment},
    )
    return json.loads(result.stdout.strip().splitlines()[-1])


def numpy_chain_benchmark(speed_count: int, max_field_length: str | None) -> dict:
    """Figure 6a: the sweep of figure 1 by the numpy chain (own process, ``ASYMROTOR_KERNEL=numpy``)."""
    code = (
        "import json; from asymrotor_cli.bench import sweep_time;"
        f"print(json.dumps(sweep_time({speed_count}, {max_field_length!r})))"
    )
    return _subprocess_json(code, {"ASYMROTOR_KERNEL": "numpy"})


def sweep_time(speed_count: int, max_field_length: str | None = None) -> dict:
    """Best of three CPU times of the transfer-matrix sweep of figure 1 in this process."""
    from asymrotor_cli.solvers.transfer import transfer_system

    model, speeds, regions = _sweep_case(speed_count, max_field_length)
    elapsed, _ = _timed(lambda: find_roots_series(model, speeds, regions=regions), repeats=3)
    return {"tmm_s": elapsed, "compiled": transfer_system(model, speeds[0]).compiled}


def first_call_benchmark() -> dict:
    """Figure 6b: import and first evaluation in a fresh process, compiling and from the cache."""
    import tempfile

    code = (
        "import json, time; t0 = time.perf_counter(); import numpy as np;"
        "from asymrotor_cli.bench import config3_model; from asymrotor_cli.solvers.transfer import transfer_system;"
        "system = transfer_system(config3_model(), 900.0); t1 = time.perf_counter();"
        "system.evaluate(np.array([1000j])); system.mode_shapes(np.array([1000j])); t2 = time.perf_counter();"
        "print(json.dumps({'compiled': system.compiled, 'first_call_s': t2 - t1}))"
    )
    out = {}
    with tempfile.TemporaryDirectory() as folder:
        out["compiling"] = _subprocess_json(code, {"NUMBA_CACHE_DIR": folder})
        out["from the cache"] = _subprocess_json(code, {"NUMBA_CACHE_DIR": folder})
    return out


#: The study benchmark's figures (``python -m asymrotor_cli.bench_studies --write``), shown in section 8.
STUDY_FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures" / "study-benchmark.json"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m asymrotor_cli.bench", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, to keep the script working in CI")
    parser.add_argument("--write", type=Path, help="write the figures as a Markdown page")
    parser.add_argument("--anisotropic", type=int, metavar="SPEEDS", default=None,
                        help="only issue 14's figures: a SPEEDS-speed sweep of config3 on anisotropic bearings "
                        "by Hill's method against the isotropic sweep and the Floquet reference")
    parser.add_argument("--mesh", default=None, help="with --anisotropic: largest field length (default the file's)")
    parser.add_argument("--check-chain", action="store_true",
                        help="only print the transfer chain and the OpenBLAS core of this process and check that "
                        "the chain is the expected one (exit status 1 if not)")
    args = parser.parse_args(argv)
    try:
        if args.check_chain:
            return check_chain_only()
        if args.anisotropic is not None:
            row = anisotropic_benchmark(args.anisotropic, 1, args.mesh)
            print(json.dumps(row, indent=1))
            print(f"Hill sweep / isotropic sweep: {row['hill_over_isotropic']:.1f}x; "
                  f"Floquet (scaled from {row['floquet_speeds_timed']} speeds) / Hill sweep: "
                  f"{row['floquet_over_hill']:.1f}x")
            return 0
        return _run(args)
    except ChainMismatch as error:
        print(f"bench: FAILED: {error}", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace) -> int:
    from asymrotor_cli.solvers.transfer import chain_in_use, transfer_system

    quick = args.quick
    expected = expected_chain()[0]
    used = chain_in_use()
    check_chain(expected, used, "the benchmark process")
    figures = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}, {_numba_version()}",
        "chain": used,
    }
    print(f"bench: timing the {used[0]} transfer chain", file=sys.stderr, flush=True)
    figures["sweeps"] = [sweep_benchmark(5 if quick else 200), sweep_benchmark(5 if quick else 200, "3 cm")]
    sizes = [10, 30] if quick else [10, 30, 100, 300, 1000]
    figures["scaling"] = scaling_benchmark(sizes, dense_limit_s=5.0 if quick else 60.0)
    figures["tmm_exponent"] = fitted_exponent(figures["scaling"], "tmm_s")
    figures["dense_exponent"] = fitted_exponent(figures["scaling"], "dense_s")
    figures["startup"] = startup_benchmark(1 if quick else 5)
    dense_sizes = [r["stations"] for r in figures["scaling"] if "dense_s" in r]
    figures["memory"] = memory_benchmark(sizes[-1], max(dense_sizes))
    figures["scan"] = scan_benchmark(3 if quick else 40)
    figures["numpy_chain"] = [
        numpy_chain_benchmark(5 if quick else 200, mesh) for mesh in (None, "3 cm")
    ]
    figures["first_call"] = first_call_benchmark()
    print("bench: issue 14's figures (Hill's method)", file=sys.stderr, flush=True)
    figures["anisotropic"] = anisotropic_benchmark(3, 0, "10 cm") if quick else anisotropic_benchmark(200, 1, "3 cm")
    # what ran, checked after the timings too: config3 and the largest generated rotor in
    # this process, figure 6's processes (the numpy-chain sweeps must have run the numpy chain)
    for model in (config3_model(), generated_rotor(sizes[-1])):
        check_chain(expected, ("compiled", "") if transfer_system(model, 0.0).compiled else chain_in_use(),
                    f"the benchmark process ({model.name})")
    for row in figures["numpy_chain"]:
        check_chain("numpy", ("compiled", "") if row["compiled"] else ("numpy", ""), "figure 6's numpy-chain process")
    for label, row in figures["first_call"].items():
        check_chain(expected, ("compiled", "") if row["compiled"] else ("numpy", "see its warning"),
                    f"figure 6's first-call process ({label})")
    import scipy.linalg  # noqa: F401  (the dense solver's OpenBLAS is loaded by now; named if it differs)

    figures["openblas_core"] = openblas_core()
    if STUDY_FIGURES.exists():  # section 8, measured by asymrotor_cli.bench_studies
        figures["studies"] = json.loads(STUDY_FIGURES.read_text())
    text = performance_page(figures)
    print(text)
    if args.write:
        from asymrotor_cli.outputs.atomic_files import write_files

        write_files({args.write: text + "\n"})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
