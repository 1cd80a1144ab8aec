"""Stability map: the peak real part over the speed range on a grid of two rotor-file parameters.

The designer's question, how much damping for how much asymmetry: every
point of an ``x`` by ``y`` grid rebuilds the rotor with its values written at
the parameter paths of each axis (several paths on one axis move together,
e.g. both bearings' damping) and runs
:func:`~asymrotor_cli.analyses.stability.threshold` over the speed range.
The map holds, per point, the peak real part (positive: unstable somewhere in
the range), its speed, the least log decrement over the speed grid, and
whether the point is stable.  The stability boundary is the zero contour of
the peak real part.

Points are analysed in row-major order (x fastest) in the fixed chunks of
:mod:`asymrotor_cli.analyses.scan_points`, each model starting from its
neighbour's roots, in this process or in worker processes; the results do
not depend on the number of workers.

Pure numerics: no printing, no plotting, no files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.scan_points import ScanOptions, analyse_values
from asymrotor_cli.analyses.scans import check_interval, scan_options
from asymrotor_cli.analyses.speed_grids import ProgressCallback
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "PlaneBuilder",
    "StabilityMapResult",
    "stability_map",
    "least_log_decrement",
]


@dataclass(frozen=True)
class PlaneBuilder:
    """Rotor models with an ``(x, y)`` pair written at the paths of each axis."""

    raw_data: Mapping[str, Any]
    source: str
    x_paths: tuple[str, ...]
    y_paths: tuple[str, ...]

    def __call__(self, value: tuple[float, float]) -> RotorModel:
        from asymrotor_cli.rotorfile.assembly import model_from_data
        from asymrotor_cli.rotorfile.parameters import set_parameter

        data: Any = self.raw_data
        for paths, number in ((self.x_paths, value[0]), (self.y_paths, value[1])):
            for path in paths:
                data = set_parameter(data, path, float(number))
        return model_from_data(data, self.source)


@dataclass(frozen=True)
class StabilityMapResult:
    """A stability map.

    Parameters
    ----------
    x_paths, y_paths : tuple of str
        The parameter paths of each axis.
    x_values, y_values : numpy.ndarray
        The axes' values [SI], shapes (nx,) and (ny,).
    peak_reals : numpy.ndarray
        Peak real part over the speed range [1/s], shape (ny, nx).
    peak_speeds : numpy.ndarray
        Its speed [rad/s], shape (ny, nx).
    least_log_decrements : numpy.ndarray
        Least log decrement over the speed grid [-] (NaN without a whirling
        root), shape (ny, nx).
    stable : numpy.ndarray
        Object array of True, False or None (undecided), shape (ny, nx).
    complete : bool
        Whether every root search of every point was certified complete.
    warnings : tuple of str
        The points' warnings, each prefixed with its values.
    """

    x_paths: tuple[str, ...]
    y_paths: tuple[str, ...]
    x_values: np.ndarray
    y_values: np.ndarray
    peak_reals: np.ndarray
    peak_speeds: np.ndarray
    least_log_decrements: np.ndarray
    stable: np.ndarray
    complete: bool
    warnings: tuple[str, ...] = ()

    @property
    def unstable_count(self) -> int:
        """Grid points found unstable."""
        return int(sum(1 for s in self.stable.ravel() if s is False))

    def row_crossings(self) -> tuple[tuple[float, float], ...]:
        """Where the peak real part crosses zero along each row: ``(x, y)`` pairs [SI], x interpolated linearly.

        The stability boundary as the map resolves it (the plotted contour
        passes through these points).
        """
        found = []
        for row, y in zip(self.peak_reals, self.y_values):
            for j in range(row.size - 1):
                a, b = row[j], row[j + 1]
                if np.isfinite(a) and np.isfinite(b) and (a > 0) != (b > 0):
                    t = a / (a - b)
                    found.append((float(self.x_values[j] + t * (self.x_values[j + 1] - self.x_values[j])), float(y)))
        return tuple(found)


def least_log_decrement(result: Any) -> float:
    """Least log decrement of the roots over a threshold's grid speeds [-]; NaN if no root whirls."""
    decrements = [r.log_decrement for rs in result.sweep.root_sets for r in rs.roots]
    finite = [d for d in decrements if math.isfinite(d)]
    return min(finite) if finite else math.nan


def _axis(name: str, paths: Sequence[str], start: float, stop: float, count: int) -> tuple[str, ...]:
    if not paths:
        raise OptionError(f"the {name} axis needs at least one parameter path")
    check_interval(f"{name}-axis", start, stop, count)
    return tuple(dict.fromkeys(paths))


@one_blas_thread
def stability_map(
    raw_data: Mapping[str, Any],
    source: str,
    x_paths: Sequence[str],
    x_range: tuple[float, float],
    y_paths: Sequence[str],
    y_range: tuple[float, float],
    speeds: Sequence[float] | np.ndarray | None = None,
    *,
    x_count: int = 9,
    y_count: int = 9,
    method: str = "tmm",
    frequency_factor: float | None = None,
    workers: int = 1,
    progress: ProgressCallback | None = None,
) -> StabilityMapResult:
    """Peak real part over the speed range on a grid of two rotor-file parameters.

    Parameters
    ----------
    raw_data : mapping
        The rotor file's data as read.
    source : str
        Name of the rotor file, for error messages.
    x_paths, y_paths : sequence of str
        Parameter paths of each axis; the paths of one axis take the same value.
    x_range, y_range : tuple of float
        ``(from, to)`` of each axis, in the SI unit of its parameters.
    speeds : sequence of float or None
        Speed grid [rad/s]; None takes the scan grid of the unmodified rotor.
    x_count, y_count : int
        Values per axis (at least 2).
    method, frequency_factor
        As for :func:`~asymrotor_cli.analyses.stability.sweep`.
    workers : int
        Worker processes (1: this process only).
    progress : callable or None
        ``progress(done, total)`` over the grid points.

    Returns
    -------
    StabilityMapResult
    """
    from asymrotor_cli.rotorfile.assembly import model_from_data
    from asymrotor_cli.rotorfile.parameters import get_parameter

    xs = _axis("x", x_paths, *x_range, x_count)
    ys = _axis("y", y_paths, *y_range, y_count)
    shared = set(xs) & set(ys)
    if shared:
        raise OptionError(f"a parameter path cannot be on both axes: {', '.join(sorted(shared))}")
    for path in (*xs, *ys):
        get_parameter(raw_data, path)  # a bad path fails here, before any work
    builder = PlaneBuilder(raw_data, source, xs, ys)
    for corner in ((x_range[0], y_range[0]), (x_range[1], y_range[1])):
        builder(corner)  # so does a value the rotor file cannot take
    options: ScanOptions = scan_options(model_from_data(dict(raw_data), source), speeds, method,
                                        frequency_factor, None)
    x_values = np.linspace(float(x_range[0]), float(x_range[1]), int(x_count))
    y_values = np.linspace(float(y_range[0]), float(y_range[1]), int(y_count))
    points = [(float(x), float(y)) for y in y_values for x in x_values]
    results = analyse_values(builder, options, points, False, workers, progress)
    shape = (y_values.size, x_values.size)
    peak_reals = np.array([r.peak_real for r in results], dtype=float).reshape(shape)
    peak_speeds = np.array([r.peak_speed for r in results], dtype=float).reshape(shape)
    decrements = np.array([least_log_decrement(r) for r in results], dtype=float).reshape(shape)
    stable = np.empty(len(results), dtype=object)
    stable[:] = [r.stable for r in results]
    warnings = tuple(dict.fromkeys(
        f"{xs[0]} = {x:.6g}, {ys[0]} = {y:.6g}: {w}" for (x, y), r in zip(points, results) for w in r.warnings))
    for array in (x_values, y_values, peak_reals, peak_speeds, decrements):
        array.setflags(write=False)
    return StabilityMapResult(xs, ys, x_values, y_values, peak_reals, peak_speeds, decrements,
                              stable.reshape(shape), all(r.complete for r in results), warnings)
