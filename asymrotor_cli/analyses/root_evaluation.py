"""Root searches on one model over one speed range, cached by speed and continued from nearby speeds."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from asymrotor_cli.analyses.root_tracking import RootFollower
from asymrotor_cli.analyses.speed_grids import (
    RPM_PER_RAD_S,
    ProgressCallback,
    analysis_speed_span,
    default_speed_range,
)
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "eig_roots",
    "RootEvaluator",
    "least_stable_index",
]


@one_blas_thread
def eig_roots(
    model: RotorModel,
    speed: float,
    *,
    method: str = "tmm",
    frequency_factor: float | None = None,
) -> Any:
    """The roots at one speed, in the search region of the rotor's default speed range.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speed : float
        Running speed [rad/s], non-negative.
    method : {"tmm", "dense"}
        Root-search method.
    frequency_factor : float or None
        Search roots whose fixed-frame whirl frequency is below this factor
        times the top speed (the larger of ``speed`` and the top of the
        default speed range, see :func:`~asymrotor_cli.analyses.speed_grids.default_speed_grid`); None takes
        ``model.frequency_factor``.

    Returns
    -------
    RootSet
    """
    if not (math.isfinite(speed) and speed >= 0):
        raise OptionError(f"running speed must be a non-negative number, got {speed!r} rad/s")
    top = max(float(speed), default_speed_range(model)[1])
    return RootEvaluator(model, top, method, frequency_factor, None).root_set(speed)




# --------------------------------------------------------------------------
# root evaluation with caching and continuation
# --------------------------------------------------------------------------


class RootEvaluator:
    """Root searches on one model over one speed range, cached by speed."""

    def __init__(
        self,
        model: RotorModel,
        top_speed: float,
        method: str,
        frequency_factor: float | None,
        real_tolerance: float | None,
        seed: Any = None,
    ) -> None:
        from asymrotor_cli.solvers.root_sets import SearchRegion
        from asymrotor_cli.solvers.roots import find_roots

        if method not in ("tmm", "dense", "floquet"):
            raise OptionError(f"method must be 'tmm', 'dense' or 'floquet', got {method!r}")
        factor = model.frequency_factor if frequency_factor is None else float(frequency_factor)
        if not (math.isfinite(factor) and factor > 0):
            raise OptionError(f"frequency factor must be a positive number, got {factor!r}")
        self.model = model
        self.method = method
        self.frequency_factor = factor
        self.top_speed = top_speed
        #: a fixed tolerance [1/s] asked for by the caller, or None: each root's own
        #: (:func:`asymrotor_cli.solvers.root_sets.stability_tolerance`)
        self.real_tolerance = None if real_tolerance is None else float(real_tolerance)
        #: the real part at which range ends are located: zero, or the fixed tolerance
        self.level = 0.0 if real_tolerance is None else float(real_tolerance)
        self._slopes: dict[float, np.ndarray] = {}
        self._find_roots = find_roots
        self._region = SearchRegion.for_speed
        self._cache: dict[float, Any] = {}
        self._seed = seed  # starting points for the first search (e.g. a neighbouring model's roots)
        #: a neighbouring model's root sets by grid speed: starting points for the grid search
        self.grid_guesses: dict[float, Any] | None = None
        self.incomplete: dict[float, tuple[str, ...]] = {}
        #: speed intervals where the screening could not decide (UndecidedInterval)
        self.undecided: list[Any] = []

    @property
    def evaluations(self) -> int:
        return len(self._cache)

    def root_set(self, speed: float, previous: Any = None) -> Any:
        speed = float(speed)
        cached = self._cache.get(speed)
        if cached is not None:
            return cached
        if previous is None:
            previous = self._nearest(speed)
        region = self._region(speed, self.top_speed, self.frequency_factor)
        result = self._find_roots(
            self.model, speed, region=region, method=self.method, previous=previous
        )
        self.store(result)
        return result

    def grid_root_sets(self, speeds: np.ndarray, progress: ProgressCallback | None) -> tuple[Any, ...]:
        """Root sets on a speed grid, continued from speed to speed.

        The grid is handed to :func:`asymrotor_cli.solvers.roots.find_roots_series` in
        blocks (it batches the speeds of a block into one transfer chain);
        every result lands in the cache.  With :attr:`grid_guesses` (a
        neighbouring model's roots at the same speeds, in a scan) each speed
        starts from those instead of continuation from the speed before.
        """
        from asymrotor_cli.solvers.roots import find_roots_series

        root_sets: list[Any] = []
        previous = self._nearest(float(speeds[0])) if len(speeds) else None
        block = 32
        for start in range(0, len(speeds), block):
            chunk = [float(s) for s in speeds[start : start + block]]
            missing = [s for s in chunk if s not in self._cache]
            if missing:
                regions = [self._region(s, self.top_speed, self.frequency_factor) for s in missing]
                guesses = None
                if self.grid_guesses is not None and all(s in self.grid_guesses for s in missing):
                    # the neighbouring model's roots at the same speeds: closer than continuation
                    guesses = [self.grid_guesses[s] for s in missing]
                sets = find_roots_series(
                    self.model, missing, regions=regions, method=self.method, previous=previous, guesses=guesses
                )
                for result in sets:
                    self.store(result)
            chunk_sets = [self._cache[s] for s in chunk]
            root_sets.extend(chunk_sets)
            previous = chunk_sets[-1]
            if progress is not None:
                progress(len(root_sets), len(speeds))
        return tuple(root_sets)

    def root_sets(self, speeds: Sequence[float], guesses: Mapping[float, np.ndarray] | None = None) -> None:
        """Certified root sets at several speeds in one batched search (results land in the cache).

        Every speed starts from the roots of the nearest speed searched so far,
        moved to it by :func:`asymrotor_cli.solvers.roots.predicted_values`, or from
        ``guesses[speed]`` (e.g. roots followed there by :class:`RootFollower`).
        The speeds are searched together by
        :func:`asymrotor_cli.solvers.roots.find_roots_series` (one batched transfer
        chain per block of speeds) and certified each on its own.
        """
        from asymrotor_cli.solvers.root_sets import Root, RootSet
        from asymrotor_cli.solvers.roots import find_roots_series

        missing = sorted({float(s) for s in speeds} - set(self._cache))
        if not missing:
            return
        starts = []
        for speed in missing:
            values = None if guesses is None else guesses.get(speed)
            if values is None and self._cache:
                values = self._interpolated(speed)
            if values is None and self._seed is not None:
                values = self._seed.values
            starts.append(values)
        regions = [self._region(s, self.top_speed, self.frequency_factor) for s in missing]
        sets: tuple[Any, ...]
        if all(v is not None and len(v) for v in starts):
            seeds = [
                RootSet(s, tuple(Root(complex(v), 0.0, 0.0, s) for v in values), region, self.method)
                for s, values, region in zip(missing, starts, regions)
            ]
            sets = find_roots_series(self.model, missing, regions=regions, method=self.method, guesses=seeds)
        else:
            sets = tuple(self.root_set(s) for s in missing)
        for result in sets:
            self.store(result)

    def follower(self, anchor: Any, index: int | None = None) -> "RootFollower":
        """A :class:`RootFollower` of a root (default: the least stable) of a certified root set of this model."""
        values = anchor.values
        index = least_stable_index(anchor) if index is None else int(index)
        whirl = np.array([r.whirl_frequency for r in anchor.roots], dtype=float)
        slopes = self._slopes.get(float(anchor.speed))
        if slopes is not None and slopes.shape != values.shape:
            slopes = None
        return RootFollower(
            self.model, self.region, float(anchor.speed), values, whirl, index, slopes=slopes, method=self.method,
            harmonics=anchor.harmonics,
        )

    def region(self, speed: float) -> Any:
        """The search region at a speed."""
        return self._region(float(speed), self.top_speed, self.frequency_factor)

    def store(self, result: Any) -> None:
        """Cache a root set found elsewhere (e.g. by a batched grid search)."""
        speed = float(result.speed)
        self._cache[speed] = result
        self._slopes.pop(speed, None)
        if not result.complete:
            self.incomplete[speed] = tuple(result.warnings) or (
                "root search not certified complete",
            )

    def margin(self, speed: float) -> float:
        """Stability margin at a speed [1/s], finite: positive exactly when a root is unstable.

        :attr:`asymrotor_cli.solvers.root_sets.RootSet.margin`, or the largest real part
        minus a fixed ``real_tolerance``.
        """
        found = self.root_set(speed)
        value = found.margin if self.real_tolerance is None else found.max_real - self.real_tolerance
        return max(value, -1e300)

    def unstable(self, found: Any, value: complex) -> bool:
        """Whether a root of a root set counts as unstable."""
        if self.real_tolerance is not None:
            return value.real > self.real_tolerance
        from asymrotor_cli.solvers.root_sets import stability_tolerance

        return bool(value.real > stability_tolerance(np.array([value]), found.region.size)[0])

    def slopes(self, speeds: Sequence[float]) -> dict[float, np.ndarray]:
        """``dS/dOmega`` of every root of the cached root sets at these speeds (computed once, batched)."""
        from asymrotor_cli.solvers.speed_derivatives import speed_derivatives

        missing = [float(s) for s in speeds if float(s) not in self._slopes]
        if missing:
            sets = [self.root_set(s) for s in missing]
            for speed, values in zip(missing, speed_derivatives(self.model, sets, analysis_speed_span(self.model))):
                self._slopes[speed] = values
        return {float(s): self._slopes[float(s)] for s in speeds}

    def peak_value(self, speed: float) -> float:
        """Largest real part at a speed [1/s], finite (neutral roots included)."""
        return max(self.root_set(speed).max_real, -1e300)

    def peak_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Every speed searched so far, sorted [rad/s], and its largest real part [1/s]."""
        speeds = np.array(sorted(self._cache))
        return speeds, np.array([self.peak_value(s) for s in speeds])

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Every speed searched so far, sorted [rad/s], and its margin [1/s]."""
        speeds = np.array(sorted(self._cache))
        return speeds, np.array([self.margin(s) for s in speeds])

    def _interpolated(self, speed: float) -> np.ndarray:
        """Starting points at a speed from the cached root sets on either side of it.

        Each root of the nearer set is interpolated linearly in speed to its
        match in the set on the other side (the root nearest to where
        :func:`asymrotor_cli.solvers.roots.predicted_values` puts it, of the same kind,
        real or complex, and close); roots without a match are moved by
        :func:`~asymrotor_cli.solvers.roots.predicted_values` alone.
        """
        nearest = self._nearest(speed)
        moved = _moved_values(nearest, speed)
        lower = [s for s in self._cache if s < speed]
        upper = [s for s in self._cache if s > speed]
        if not (lower and upper) or not len(nearest.roots):
            return moved
        other = self._cache[min(upper)] if nearest.speed < speed else self._cache[max(lower)]
        if not len(other.roots):
            return moved
        there = other.values
        close = 0.02 * nearest.region.size
        fraction = (speed - nearest.speed) / (other.speed - nearest.speed)
        for j, target in enumerate(_moved_values(nearest, other.speed)):
            gaps = np.abs(there - target)
            k = int(np.argmin(gaps))
            if gaps[k] < close and (there[k].imag == 0) == (nearest.values[j].imag == 0):
                value = nearest.values[j] + fraction * (there[k] - nearest.values[j])
                moved[j] = complex(value.real, abs(value.imag))
        return moved

    def _nearest(self, speed: float) -> Any:
        if not self._cache:
            return self._seed
        key = min(self._cache, key=lambda s: abs(s - speed))
        return self._cache[key]

    def warnings(self) -> tuple[str, ...]:
        return tuple(
            f"{speed * RPM_PER_RAD_S:.6g} rpm: {w}"
            for speed, ws in sorted(self.incomplete.items())
            for w in ws
        )


def _moved_values(found: Any, speed: float) -> np.ndarray:
    """Roots of a nearby speed moved to ``speed`` (starting points)."""
    from asymrotor_cli.solvers.roots import predicted_values

    return predicted_values(found, speed)


def least_stable_index(found: Any) -> int:
    """Index in ``found.roots`` of the root with the largest real part."""
    reals = [r.value.real for r in found.roots]
    return int(np.argmax(reals))


#: Whether threshold location, peak refinement and scan crossings follow the
#: deciding root by uncertified Newton steps between certified speeds and
#: certify the speeds finally reported (True), or run a certified root search
#: at every step of brentq and of the maximisation (False: slower, the
#: reference the tests compare with).  Either way every reported speed is
#: certified; a following that fails or disagrees with the certified search
#: falls back on the certified steps.
