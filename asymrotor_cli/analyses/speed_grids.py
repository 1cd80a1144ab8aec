"""Speed grids of the analyses: defaults from the rotor file, validation of given speeds."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel

__all__ = [
    "RPM_PER_RAD_S",
    "SPEED_XTOL",
    "DEFAULT_SPEED_COUNT",
    "SCAN_SPEED_COUNT",
    "DEFAULT_TOP_SPEED_FACTOR",
    "REAL_TOLERANCE_FACTOR",
    "ProgressCallback",
    "speed_grid",
    "default_speed_grid",
    "scan_speed_grid",
    "default_speed_range",
    "default_range_basis",
    "analysis_speed_span",
    "validated_speeds",
]


RPM_PER_RAD_S: float = 30.0 / math.pi
#: Absolute tolerance on located speeds [rad/s] (0.01 rpm).
SPEED_XTOL: float = 0.01 / RPM_PER_RAD_S
#: Default number of speeds when neither the caller nor the rotor file sets one.
DEFAULT_SPEED_COUNT: int = 101
#: Most speeds a parameter or diameter scan takes by default for each model:
#: probes around the critical speeds resolve narrow unstable bands between
#: grid speeds, so a thinner grid than a sweep's gives the same peaks.
SCAN_SPEED_COUNT: int = 41
#: Default top speed: this factor times the higher of the second-lowest
#: natural frequency of the rotor at standstill (so that both first critical
#: speeds of an asymmetric shaft lie inside the range) and the upper end of
#: the highest band that the shaft's asymmetry may open among the lowest mode
#: families (:mod:`asymrotor_cli.analyses.band_screen`).
DEFAULT_TOP_SPEED_FACTOR: float = 1.5
#: Default first speed of a rotor on anisotropic supports, as a fraction of its
#: default top speed: near standstill the harmonics of Hill's method crowd
#: together (2 Omega apart) and N grows without bound, while the only
#: mechanisms there, parametric resonances of high order, are vanishingly
#: narrow and weak.  Name a lower ``--from-rpm`` (0 included: standstill is
#: solved exactly) to go lower.
ANISOTROPIC_START_FRACTION: float = 0.05
#: Standstill frequencies below this fraction of the highest are rigid-body
#: modes (a free-free rotor's: neutral, S = 0 up to rounding).
RIGID_BODY_FRACTION: float = 1e-6
#: Default relative real-part tolerance, times the top speed [1/s per rad/s].
REAL_TOLERANCE_FACTOR: float = 1e-7

#: ``progress(done, total)``, called after each unit of work.
ProgressCallback = Callable[[int, int], None]



def speed_grid(start: float, stop: float, count: int) -> np.ndarray:
    """Evenly spaced running speeds, validated.

    Parameters
    ----------
    start, stop : float
        First and last speed [rad/s], ``0 <= start < stop``.
    count : int
        Number of speeds, at least 2.

    Raises
    ------
    OptionError
        If the range is empty, negative, not finite, or ``count < 2``.
    """
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise OptionError(f"speed range must be finite, got {start!r} to {stop!r} rad/s")
    if start < 0:
        raise OptionError(f"speed range must not start below zero, got {start * RPM_PER_RAD_S:.6g} rpm")
    if stop <= start:
        raise OptionError(
            f"speed range must increase, got {start * RPM_PER_RAD_S:.6g} to "
            f"{stop * RPM_PER_RAD_S:.6g} rpm"
        )
    if int(count) != count or count < 2:
        raise OptionError(f"number of speeds must be an integer of at least 2, got {count!r}")
    return np.linspace(start, stop, int(count))


def default_speed_grid(
    model: RotorModel,
    start: float | None = None,
    stop: float | None = None,
    count: int | None = None,
) -> np.ndarray:
    """The analysis speed grid: explicit values, else the rotor file, else a default.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    start, stop : float or None
        Explicit first / last speed [rad/s]; None takes the default.
    count : int or None
        Explicit number of speeds; None takes the default.

    Returns
    -------
    numpy.ndarray
        Speeds [rad/s].

    Notes
    -----
    Defaults, in order: the rotor file's ``speed_range`` and ``speed_count``;
    for rotors with speed-dependent supports, the span common to all their
    coefficient tables; otherwise 0 to :data:`DEFAULT_TOP_SPEED_FACTOR` times
    the second-lowest natural frequency of the rotor at standstill (dense
    solver), which covers both first critical speeds of an asymmetric shaft;
    on anisotropic supports from :data:`ANISOTROPIC_START_FRACTION` of that.
    The default count is :data:`DEFAULT_SPEED_COUNT`.
    """
    if start is None or stop is None:
        lo, hi = default_speed_range(model)
        start = lo if start is None else start
        stop = hi if stop is None else stop
    if count is None:
        count = model.speed_count or DEFAULT_SPEED_COUNT
    return speed_grid(float(start), float(stop), count)



def scan_speed_grid(
    model: RotorModel,
    start: float | None = None,
    stop: float | None = None,
    count: int | None = None,
) -> np.ndarray:
    """The speed grid of parameter and diameter scans [rad/s].

    As :func:`default_speed_grid`, but the default count is at most
    :data:`SCAN_SPEED_COUNT`.
    """
    if count is None:
        count = min(model.speed_count or DEFAULT_SPEED_COUNT, SCAN_SPEED_COUNT)
    return default_speed_grid(model, start, stop, count)


def default_speed_range(model: RotorModel) -> tuple[float, float]:
    """The speed range analysed when none is given [rad/s].

    The rotor file's ``speed_range``; else the span common to the supports'
    coefficient tables; else from standstill (on anisotropic supports from
    :data:`ANISOTROPIC_START_FRACTION` of the top) to
    :data:`DEFAULT_TOP_SPEED_FACTOR` times the higher of the second-lowest
    natural frequency at standstill and the upper end of the highest band
    that the shaft's asymmetry may open among the lowest
    :data:`~asymrotor_cli.analyses.band_screen.SCREENED_FAMILIES` mode
    families (:func:`~asymrotor_cli.analyses.band_screen.candidate_bands`).
    """
    if model.speed_range is not None:
        return float(model.speed_range[0]), float(model.speed_range[1])
    tables = _table_span(model)
    if tables is not None:
        return tables
    second, end, _ = _standstill_scales(model)
    top = DEFAULT_TOP_SPEED_FACTOR * max(second, end)
    return (ANISOTROPIC_START_FRACTION * top if model.has_anisotropic_supports() else 0.0), top


def default_range_basis(model: RotorModel) -> str | None:
    """What the default speed range was chosen from, one line; None when the rotor file or its tables set it."""
    if model.speed_range is not None or _table_span(model) is not None:
        return None
    from asymrotor_cli.analyses.band_screen import SCREENED_FAMILIES

    second, end, band = _standstill_scales(model)
    if band is None or second >= end:
        why = f"the second natural frequency at standstill, {second * RPM_PER_RAD_S:.6g} rpm"
    else:
        first, other = band.families
        kind = (f"the critical-speed band of mode family {first}" if first == other
                else f"the combination band of mode families {first} and {other}")
        why = f"the upper end of {kind}, {end * RPM_PER_RAD_S:.6g} rpm, the highest band the shaft's asymmetry may open"
    return (f"default speed range (the rotor file sets none): up to {DEFAULT_TOP_SPEED_FACTOR:g} x {why} "
            f"(lowest {SCREENED_FAMILIES} mode families screened); give --to-rpm to judge more")


@lru_cache(maxsize=16)
def _standstill_scales(model: RotorModel) -> tuple[float, float, Any]:
    """(second natural frequency [rad/s], upper end of the highest possible band [rad/s] or 0, that band or None)."""
    from asymrotor_cli.analyses.band_screen import candidate_bands

    second = _second_natural_frequency(model)
    bands = [b for b in candidate_bands(model) if b.possible]
    if not bands:
        return second, 0.0, None
    best = max(bands, key=lambda b: b.end)
    return second, best.end, best


def analysis_speed_span(model: RotorModel) -> tuple[float, float]:
    """Speeds the model can be evaluated at [rad/s]: 0 (or its tables' common span) and up."""
    tables = _table_span(model)
    return (0.0, math.inf) if tables is None else tables


def _table_span(model: RotorModel) -> tuple[float, float] | None:
    """The span common to the supports' speed-coefficient tables [rad/s], None without tables."""
    tables = [s.speeds for s in model.supports if len(s.speeds) > 1]
    if not tables:
        return None
    return max(t[0] for t in tables), min(t[-1] for t in tables)


def _second_natural_frequency(model: RotorModel) -> float:
    from asymrotor_cli.solvers.dense_eigenproblem import dense_roots

    found = dense_roots(model, 0.0)
    roots = getattr(found, "roots", found)
    frequencies = sorted(
        abs(complex(getattr(r, "value", r)).imag) for r in roots
    )
    # rigid-body modes (neutral: S = 0) come out as rounding noise, not as zero
    floor = RIGID_BODY_FRACTION * max(frequencies, default=0.0)
    frequencies = [w for w in frequencies if w > max(floor, 1e-6)]
    if not frequencies:
        raise OptionError(
            "cannot choose a default speed range: the rotor has no vibration mode at "
            "standstill; give --from-rpm and --to-rpm or speed_range in the rotor file"
        )
    return frequencies[min(1, len(frequencies) - 1)]


def validated_speeds(speeds: Sequence[float] | np.ndarray, minimum: int = 1) -> np.ndarray:
    grid = np.asarray(speeds, dtype=float).ravel()
    if grid.size < minimum:
        raise OptionError(f"need at least {minimum} running speed(s), got {grid.size}")
    if not np.all(np.isfinite(grid)):
        raise OptionError("running speeds must be finite numbers")
    if np.any(grid < 0):
        raise OptionError(f"running speeds must not be negative, got {grid.min() * RPM_PER_RAD_S:.6g} rpm")
    if np.any(np.diff(grid) <= 0):
        raise OptionError("running speeds must be strictly increasing")
    return grid


# --------------------------------------------------------------------------
# root evaluation with caching and continuation
# --------------------------------------------------------------------------
