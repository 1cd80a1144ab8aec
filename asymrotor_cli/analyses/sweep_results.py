"""Frozen result objects of sweeps and threshold searches (numbers only)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S

__all__ = [
    "SpeedRange",
    "UndecidedInterval",
    "SweepPoint",
    "SweepResult",
    "ThresholdResult",
    "root_set_margin",
]


# --------------------------------------------------------------------------
# result objects
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class UndecidedInterval:
    """A speed interval where the search between speeds could not decide.

    Parameters
    ----------
    start, end : float
        Ends of the interval [rad/s].
    reason : str
        Why it was left undecided.
    """

    start: float
    end: float
    reason: str

    def __str__(self) -> str:
        return (
            f"{self.start * RPM_PER_RAD_S:.6g} to {self.end * RPM_PER_RAD_S:.6g} rpm: not decided "
            f"({self.reason}); an instability there is not ruled out"
        )


def verdict_certified(stable: bool | None, ranges: tuple["SpeedRange", ...], sweep: "SweepResult") -> bool:
    """Whether a verdict and its threshold are certified answers.

    Stable is certified only when every search was (``stable`` is True only
    then).  Unstable is certified as soon as an unstable root was found (a
    converged zero of the determinant with its real part above the
    tolerance), and its threshold, the start of the first unstable range,
    when every search below it was certified and no interval below it was
    left undecided: an uncertified search above it can only hide another
    range, not a lower threshold.
    """
    if stable is not False:
        return stable is True
    first = ranges[0].start
    uncertified = (*sweep.uncertified_speeds, *sweep.incomplete_speeds)
    return all(s >= first for s in uncertified) and all(u.start >= first for u in sweep.undecided)


@dataclass(frozen=True)
class SpeedRange:
    """A range of running speeds where the rotor is unstable.

    Parameters
    ----------
    start, end : float
        First and last unstable speed [rad/s].
    start_located, end_located : bool
        Whether the end was located between two analysed speeds.  False means
        the instability reaches the edge of the speed range and may continue
        beyond it.
    """

    start: float
    end: float
    start_located: bool = True
    end_located: bool = True

    @property
    def start_rpm(self) -> float:
        """First unstable speed [rpm]."""
        return self.start * RPM_PER_RAD_S

    @property
    def end_rpm(self) -> float:
        """Last unstable speed [rpm]."""
        return self.end * RPM_PER_RAD_S


@dataclass(frozen=True)
class SweepPoint:
    """The least stable root at one speed.

    Parameters
    ----------
    speed : float
        Running speed [rad/s].
    root : Root
        The root with the largest real part there.
    mode : int
        Its mode number in the sweep (0 when not part of a sweep).
    """

    speed: float
    root: Any
    mode: int = 0

    @property
    def speed_rpm(self) -> float:
        """Running speed [rpm]."""
        return self.speed * RPM_PER_RAD_S

    @property
    def real_per_s(self) -> float:
        """Real part of the root [1/s]."""
        return float(self.root.value.real)


@dataclass(frozen=True)
class SweepResult:
    """Roots over a grid of running speeds, tracked into modes.

    Parameters
    ----------
    speeds : tuple of float
        Running speeds, increasing [rad/s].
    root_sets : tuple of RootSet
        The roots at each speed.
    modes : tuple of tuple of int
        Mode number (1, 2, ...) of every root, parallel to
        ``root_sets[k].roots``.  A root keeps its number from speed to speed;
        roots entering the search region get new numbers.
    method : str
        Root-search method, ``"tmm"`` or ``"dense"``.
    frequency_factor : float
        Search region factor: roots with fixed-frame whirl frequency below
        ``frequency_factor`` times the top speed.
    real_tolerance : float or None
        A fixed real part above which a root counts as unstable [1/s], or
        None: each root's own tolerance
        (:func:`asymrotor_cli.solvers.root_sets.stability_tolerance`).
    unstable_ranges : tuple of SpeedRange
        Unstable ranges, ends interpolated linearly between the speeds
        searched (the grid, the probes near critical speeds and the speeds
        of the maxima located between them).
    sample_speeds : tuple of float
        Every speed searched, sorted [rad/s] (empty when only the grid was).
    sample_max_real : tuple of float
        Largest real part at each of ``sample_speeds`` [1/s].
    sample_margins : tuple of float
        Stability margin at each of ``sample_speeds`` [1/s]: positive
        exactly where a root is unstable (see
        :attr:`asymrotor_cli.solvers.root_sets.RootSet.margin`).
    undecided : tuple of UndecidedInterval
        Speed intervals where the search between speeds could not decide
        (an instability there is not ruled out).
    uncertified_speeds : tuple of float
        Every speed searched (grid, probes near critical speeds, screening)
        whose root search was not certified complete [rad/s].
    """

    speeds: tuple[float, ...]
    root_sets: tuple[Any, ...]
    modes: tuple[tuple[int, ...], ...]
    method: str
    frequency_factor: float
    real_tolerance: float | None
    unstable_ranges: tuple[SpeedRange, ...]
    sample_speeds: tuple[float, ...] = ()
    sample_max_real: tuple[float, ...] = ()
    sample_margins: tuple[float, ...] = ()
    undecided: tuple[UndecidedInterval, ...] = ()
    uncertified_speeds: tuple[float, ...] = ()

    @property
    def speeds_rpm(self) -> np.ndarray:
        """Running speeds [rpm]."""
        return np.asarray(self.speeds) * RPM_PER_RAD_S

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part at each speed [1/s] (-inf where no root was found)."""
        return np.array([rs.max_real for rs in self.root_sets], dtype=float)

    @property
    def mode_count(self) -> int:
        """Number of distinct modes met in the sweep."""
        return max((max(m) for m in self.modes if m), default=0)

    @property
    def complete(self) -> bool:
        """Whether the root search was certified complete at every speed searched and every interval decided."""
        return all(rs.complete for rs in self.root_sets) and not self.undecided and not self.uncertified_speeds

    @property
    def verdict_certified(self) -> bool:
        """Whether :attr:`stable` and the start of the first unstable range are certified (:func:`verdict_certified`)."""
        return verdict_certified(self.stable, self.unstable_ranges, self)

    @property
    def incomplete_speeds(self) -> tuple[float, ...]:
        """Speeds where the root search was not certified complete [rad/s]."""
        return tuple(s for s, rs in zip(self.speeds, self.root_sets) if not rs.complete)

    @property
    def warnings(self) -> tuple[str, ...]:
        """Warnings of the root searches, each prefixed with its speed, and the undecided intervals."""
        return tuple(
            f"{speed * RPM_PER_RAD_S:.6g} rpm: {w}"
            for speed, rs in zip(self.speeds, self.root_sets)
            for w in rs.warnings
        ) + tuple(str(u) for u in self.undecided)

    @property
    def unstable_reported(self) -> bool:
        """Whether any root reported (grid or sample) is unstable."""
        grid = any(root_set_margin(rs, self.real_tolerance) > 0 for rs in self.root_sets)
        return grid or any(m > 0 for m in self.sample_margins)

    @property
    def least_stable(self) -> SweepPoint | None:
        """The root with the largest real part over the grid, or None."""
        best: SweepPoint | None = None
        for speed, rs, modes in zip(self.speeds, self.root_sets, self.modes):
            for root, mode in zip(rs.roots, modes):
                if best is None or root.value.real > best.root.value.real:
                    best = SweepPoint(speed, root, mode)
        return best

    @property
    def stable(self) -> bool | None:
        """True if no unstable root was found, None if that is uncertain.

        An instability that was found is certain even when the search was
        incomplete; the absence of one is only certain when it was complete.
        Never True while a reported root is unstable (then None: the ranges
        do not account for it, which is a contradiction the caller must see).
        """
        if self.unstable_ranges:
            return False
        if self.unstable_reported:
            return None
        return True if self.complete else None

    def mode_rows(self) -> list[tuple[float, int, Any]]:
        """``(speed [rad/s], mode, root)`` for every root, speed by speed."""
        return [
            (speed, mode, root)
            for speed, rs, modes in zip(self.speeds, self.root_sets, self.modes)
            for root, mode in sorted(zip(rs.roots, modes), key=lambda item: item[1])
        ]


@dataclass(frozen=True)
class ThresholdResult:
    """Instability threshold, unstable ranges and peak real part of a rotor.

    Parameters
    ----------
    sweep : SweepResult
        The grid sweep the threshold was located from.
    unstable_ranges : tuple of SpeedRange
        Every unstable range, both ends located to :data:`~asymrotor_cli.analyses.speed_grids.SPEED_XTOL`.
    peak_speed : float
        Speed of the largest real part over the range [rad/s], refined by a
        bounded scalar maximisation around the grid peak.
    peak_root : Root or None
        The least stable root at ``peak_speed``.
    complete : bool
        Whether every root search (grid and refinement) was certified complete.
    warnings : tuple of str
        Warnings of the root searches and of the location.
    evaluations : int
        Number of root searches spent, grid included.
    sample_speeds : tuple of float
        Every speed searched, sorted: the grid plus the probes around
        critical speeds and the points of the location [rad/s].
    sample_max_real : tuple of float
        Largest real part at each of ``sample_speeds`` [1/s]; a finer curve
        than the grid's for plots.
    peak_root_set : RootSet or None
        The certified root set at ``peak_speed`` (scans follow its least
        stable root to neighbouring parameter values).
    sample_margins : tuple of float
        Stability margin at each of ``sample_speeds`` [1/s]: positive
        exactly where a root is unstable.
    """

    sweep: SweepResult
    unstable_ranges: tuple[SpeedRange, ...]
    peak_speed: float
    peak_root: Any
    complete: bool
    warnings: tuple[str, ...]
    evaluations: int
    sample_speeds: tuple[float, ...] = ()
    sample_max_real: tuple[float, ...] = ()
    peak_root_set: Any = None
    sample_margins: tuple[float, ...] = ()

    @property
    def margin(self) -> float:
        """Largest stability margin over the speeds searched [1/s]: positive exactly when unstable somewhere."""
        return max(self.sample_margins, default=-math.inf)

    @property
    def peak_real(self) -> float:
        """Largest real part over the speed range [1/s] (-inf if no roots)."""
        return -math.inf if self.peak_root is None else float(self.peak_root.value.real)

    @property
    def peak_speed_rpm(self) -> float:
        """Speed of the peak real part [rpm]."""
        return self.peak_speed * RPM_PER_RAD_S

    @property
    def threshold_speed(self) -> float | None:
        """Lowest unstable speed [rad/s], None when no instability was found.

        When the rotor is already unstable at the lowest speed analysed
        (``threshold_located`` False) this is that speed.
        """
        return self.unstable_ranges[0].start if self.unstable_ranges else None

    @property
    def threshold_speed_rpm(self) -> float | None:
        """Lowest unstable speed [rpm], None when no instability was found."""
        speed = self.threshold_speed
        return None if speed is None else speed * RPM_PER_RAD_S

    @property
    def threshold_located(self) -> bool:
        """Whether the threshold lies inside the speed range (not at its start)."""
        return bool(self.unstable_ranges) and self.unstable_ranges[0].start_located

    @property
    def stable(self) -> bool | None:
        """True if stable over the range, False if unstable, None if unknown.

        None means no instability was found but the root search was not
        certified complete (or an interval between speeds was left
        undecided), so an unstable root may have been missed.  Never True
        while a reported root is unstable.
        """
        if self.unstable_ranges:
            return False
        if self.margin > 0 or self.sweep.unstable_reported:
            return None
        return True if self.complete else None

    @property
    def verdict_certified(self) -> bool:
        """Whether :attr:`stable` and the threshold are certified answers (:func:`verdict_certified`).

        An unstable rotor's verdict is certified even when a search at some
        other speed was not; its threshold is certified when every search
        below it was.
        """
        return verdict_certified(self.stable, self.unstable_ranges, self.sweep)


# --------------------------------------------------------------------------
# speed grids
# --------------------------------------------------------------------------


def root_set_margin(found: Any, real_tolerance: float | None) -> float:
    """A root set's stability margin [1/s], by each root's own or by a fixed tolerance."""
    return found.margin if real_tolerance is None else found.max_real - real_tolerance
