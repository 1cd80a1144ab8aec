"""The Campbell diagram's data: tracked modes in the fixed frame, their log decrements, and critical speeds.

A sweep searches, at each speed Omega, every root whose fixed-frame whirl
frequency is below ``frequency_factor x top speed`` (the region
``|Im S| <= frequency_factor x top + Omega``, see
:meth:`~asymrotor_cli.solvers.root_sets.SearchRegion.for_speed`).  That limit
is the same at every speed, so the roots below it form a fixed set over the
whole range: :func:`campbell_data` keeps exactly those, and a mode leaves the
diagram only by rising through the stated limit, never because the search
window moved.  Roots above it are found at some speeds and not at others and
are left out.

Critical speeds are where a mode's whirl frequency meets an excitation
line, ``k x`` running speed (1x: unbalance; 2x: gravity on an asymmetric
shaft), between two speeds of the grid (linear interpolation).  A mode of an
asymmetric shaft can lock onto the 1x line over a speed range (a real
rotating-frame root: the whirl turns with the shaft); it then meets the line
where it locks and leaves where it unlocks, both reported, to the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from asymrotor_cli.analyses.sweep_results import SpeedRange, SweepResult

__all__ = [
    "ModeCurve",
    "CriticalSpeed",
    "CampbellData",
    "campbell_data",
    "ON_LINE_TOLERANCE",
    "EXCITATION_ORDERS",
]

#: A whirl frequency within this fraction of ``k x`` running speed lies on the
#: ``k x`` line (a locked mode's real root gives exactly Omega, to rounding).
ON_LINE_TOLERANCE = 1e-9
#: Excitation lines drawn and crossed: 1x (unbalance) and 2x (gravity on an
#: asymmetric shaft, see docs/response.md) ...
EXCITATION_ORDERS = (1, 2)
#: ... and with anisotropic supports (a periodic system, Hill's method) also
#: 3x and 4x, the harmonics its forced response has (docs/response.md).
PERIODIC_ORDERS = (1, 2, 3, 4)


@dataclass(frozen=True)
class ModeCurve:
    """One tracked mode over the speeds where it lies below the frequency limit.

    Parameters
    ----------
    mode : int
        The sweep's mode number.
    speeds : numpy.ndarray
        Running speeds [rad/s], shape (P,), increasing.
    whirl_frequencies : numpy.ndarray
        Fixed-frame whirl frequency of the dominant component, positive
        forward, negative backward [rad/s], shape (P,).
    log_decrements : numpy.ndarray
        Log decrement [-] (NaN where infinite: a root that does not whirl),
        shape (P,).
    real_parts : numpy.ndarray
        Real part lambda [1/s], shape (P,).
    unstable : numpy.ndarray
        Whether the root is unstable (real part above its stability
        tolerance), shape (P,).
    """

    mode: int
    speeds: np.ndarray
    whirl_frequencies: np.ndarray
    log_decrements: np.ndarray
    real_parts: np.ndarray
    unstable: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Absolute fixed-frame whirl frequency [Hz], shape (P,)."""
        return np.abs(self.whirl_frequencies) / (2.0 * math.pi)

    @property
    def forward(self) -> np.ndarray:
        """Whether each point whirls forward, shape (P,)."""
        return self.whirl_frequencies >= 0


@dataclass(frozen=True)
class CriticalSpeed:
    """Where a mode's whirl frequency meets the ``order x`` running-speed line.

    Parameters
    ----------
    mode : int
        The sweep's mode number.
    order : int
        The excitation line: 1 (1x, unbalance) or 2 (2x, gravity on an asymmetric shaft).
    speed : float
        Running speed [rad/s], interpolated linearly between grid speeds.
    whirl : str
        ``"forward"`` or ``"backward"``.
    log_decrement : float
        Log decrement of the mode there, interpolated [-] (NaN if unknown).
    event : str
        ``"crosses"`` (the frequency passes through the line), ``"locks"``
        (it meets the line and stays on it) or ``"unlocks"`` (it leaves it).
    """

    mode: int
    order: int
    speed: float
    whirl: str
    log_decrement: float
    event: str

    @property
    def speed_rpm(self) -> float:
        return self.speed * 30.0 / math.pi

    @property
    def frequency_hz(self) -> float:
        """Whirl frequency there, ``order x`` running speed [Hz]."""
        return self.order * self.speed / (2.0 * math.pi)


@dataclass(frozen=True)
class CampbellData:
    """What the Campbell and log-decrement plots of a sweep show.

    Parameters
    ----------
    speeds : numpy.ndarray
        The sweep's speeds [rad/s].
    frequency_limit : float
        Every root with fixed-frame whirl frequency up to this was searched
        at every speed [rad/s]; the curves hold exactly those.
    curves : tuple of ModeCurve
        One per mode that lies below the limit somewhere, by mode number.
    critical_speeds : tuple of CriticalSpeed
        By speed.
    unstable_ranges : tuple of SpeedRange
        The sweep's unstable ranges.
    orders : tuple of int
        The excitation lines ``k x`` running speed drawn and crossed.
    """

    speeds: np.ndarray
    frequency_limit: float
    curves: tuple[ModeCurve, ...]
    critical_speeds: tuple[CriticalSpeed, ...]
    unstable_ranges: tuple[SpeedRange, ...]
    orders: tuple[int, ...] = EXCITATION_ORDERS

    @property
    def frequency_limit_hz(self) -> float:
        return self.frequency_limit / (2.0 * math.pi)


def _unstable_flags(root_set, real_tolerance: float | None) -> np.ndarray:
    values = root_set.values
    if real_tolerance is None:
        return values.real > root_set.tolerances
    return values.real > real_tolerance


def _curves(sweep: SweepResult, limit: float) -> list[ModeCurve]:
    points: dict[int, list[tuple[float, float, float, float, bool]]] = {}
    for speed, root_set, modes in zip(sweep.speeds, sweep.root_sets, sweep.modes):
        unstable = _unstable_flags(root_set, sweep.real_tolerance)
        for root, mode, flag in zip(root_set.roots, modes, unstable):
            if abs(root.whirl_frequency) > limit:
                continue
            decrement = root.log_decrement
            points.setdefault(mode, []).append(
                (speed, root.whirl_frequency, decrement if math.isfinite(decrement) else math.nan,
                 root.real_per_s, bool(flag)))
    curves = []
    for mode in sorted(points):
        rows = sorted(points[mode])
        columns = [np.array(c) for c in zip(*rows)]
        for column in columns:
            column.setflags(write=False)
        curves.append(ModeCurve(mode, columns[0], columns[1], columns[2], columns[3], columns[4].astype(bool)))
    return curves


def _line_side(frequency: float, line: float) -> int:
    """-1 below the line, +1 above, 0 on it (within :data:`ON_LINE_TOLERANCE`)."""
    gap = frequency - line
    if abs(gap) <= ON_LINE_TOLERANCE * max(abs(frequency), abs(line)):
        return 0
    return 1 if gap > 0 else -1


def _crossings(curve: ModeCurve, order: int, grid: np.ndarray) -> list[CriticalSpeed]:
    """Where ``curve`` meets the ``order x`` line between neighbouring grid speeds."""
    found = []
    position = {float(s): i for i, s in enumerate(grid)}
    speeds, frequencies = curve.speeds, np.abs(curve.whirl_frequencies)
    for j in range(speeds.size - 1):
        a, b = float(speeds[j]), float(speeds[j + 1])
        if position.get(b, -1) - position.get(a, -2) != 1:
            continue  # not neighbours on the grid: the mode left the diagram in between
        fa, fb = float(frequencies[j]), float(frequencies[j + 1])
        side_a, side_b = _line_side(fa, order * a), _line_side(fb, order * b)
        if side_a == side_b:
            continue
        if side_a != 0 and side_b != 0:
            gap_a, gap_b = fa - order * a, fb - order * b
            t = gap_a / (gap_a - gap_b)
            event = "crosses"
        elif side_b == 0:
            t, event = 1.0, "locks"
        else:
            t, event = 0.0, "unlocks"
        k = j if t < 0.5 else j + 1
        whirl = "forward" if curve.whirl_frequencies[k] >= 0 else "backward"
        da, db = curve.log_decrements[j], curve.log_decrements[j + 1]
        found.append(CriticalSpeed(curve.mode, order, a + t * (b - a), whirl, float(da + t * (db - da)), event))
    return found


def campbell_data(sweep: SweepResult, orders: tuple[int, ...] | None = None) -> CampbellData:
    """The fixed set of modes below the sweep's frequency limit, and where they meet the excitation lines.

    Parameters
    ----------
    sweep : SweepResult
        A sweep over at least one speed.
    orders : tuple of int or None
        Excitation lines ``k x`` running speed to cross; None takes
        :data:`EXCITATION_ORDERS`, or :data:`PERIODIC_ORDERS` for a sweep by
        Hill's method (anisotropic supports).

    Returns
    -------
    CampbellData
    """
    if orders is None:
        periodic = any(rs.method == "hill" for rs in sweep.root_sets)
        orders = PERIODIC_ORDERS if periodic else EXCITATION_ORDERS
    speeds = np.asarray(sweep.speeds, dtype=float)
    limit = min((rs.region.max_imag - abs(s) for s, rs in zip(sweep.speeds, sweep.root_sets)), default=0.0)
    curves = _curves(sweep, limit)
    critical = [c for curve in curves for order in orders for c in _crossings(curve, order, speeds)]
    critical.sort(key=lambda c: (c.speed, c.order, c.mode))
    speeds.setflags(write=False)
    return CampbellData(speeds, float(limit), tuple(curves), tuple(critical), tuple(sweep.unstable_ranges),
                        tuple(orders))
