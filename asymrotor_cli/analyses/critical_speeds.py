"""The critical-speed table: undamped critical speeds, damped peaks, amplification factors, separation margins.

For each undamped critical speed in the range
(:func:`~asymrotor_cli.analyses.undamped_criticals.undamped_critical_speeds`)
the damped rotor's steady response is computed around it
(:func:`~asymrotor_cli.analyses.response.forced_response`): for 1x an
unbalance at the station where the undamped mode moves most, in the direction
it moves there (the placement API 684 asks for; on an asymmetric shaft each
principal plane's critical speed is excited in its own plane; the
amplification factor does not depend on the unbalance's size),
for 2x the rotor's own weight (gravity on an asymmetric shaft excites twice
per revolution).  The peak of that response is the damped critical speed, and
its half-power points ``N1 < N2`` (amplitude ``peak / sqrt 2``,
:func:`~asymrotor_cli.analyses.halfpower.half_power`) give the amplification
factor ``AF = Nc / (N2 - N1)`` (API 684).

With an operating speed range ``[N_min, N_max]`` the separation margin of
each damped critical speed is compared with the one API 617 asks for: none
when ``AF < 2.5`` (a critically damped response); otherwise, below the range,
``min(16, 17 (1 - 1/(AF - 1.5)))`` per cent, above it
``min(26, 10 + 17 (1 - 1/(AF - 1.5)))`` per cent.  The actual margin is
``100 (N_min - Nc) / Nc`` below the range and ``100 (Nc - N_max) / N_max``
above it (as ROSS computes it); a critical speed inside the range has none.

Near an instability band the damped rotor has no steady response, and an
asymmetric shaft's 1x critical speeds bound such a band: those rows say so
instead of giving a peak.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.halfpower import CurveError, half_power
from asymrotor_cli.analyses.undamped_criticals import (
    UndampedCritical,
    undamped_critical_speeds,
)
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel, Unbalance
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "CriticalSpeed",
    "CriticalSpeedTable",
    "critical_speed_table",
    "required_separation_margin",
    "RESPONSE_POINTS",
    "TEST_UNBALANCE",
]

#: Speeds of the response over the range (and of a finer window around a sharp peak).
RESPONSE_POINTS = 241
#: A damped peak belongs to an undamped critical speed within this fraction of it;
#: the response runs this fraction beyond the range.
MAX_WINDOW = 0.2
#: The exciting unbalance [kg m] (the response is linear in it; AF does not depend on it).
TEST_UNBALANCE = 1e-4
#: A half-power band narrower than this many window steps is resolved again on a finer window.
MIN_BAND_STEPS = 12


def required_separation_margin(amplification: float, below: bool) -> float | None:
    """Separation margin API 617 asks for [per cent], None when none is required (AF < 2.5).

    Parameters
    ----------
    amplification : float
        Amplification factor AF [-].
    below : bool
        Whether the critical speed lies below the operating range (else above it).
    """
    if not math.isfinite(amplification) or amplification < 2.5:
        return None
    base = 17.0 * (1.0 - 1.0 / (amplification - 1.5))
    return min(16.0, base) if below else min(26.0, 10.0 + base)


@dataclass(frozen=True)
class CriticalSpeed:
    """One row of the table.

    Parameters
    ----------
    undamped : UndampedCritical
        The undamped critical speed and its mode.
    excitation_station : str
        Where the 1x unbalance was put (the undamped mode's largest motion),
        or where the 2x gravity response was read.
    peak_speed : float or None
        Damped critical speed: peak of the response [rad/s] (the vertex of
        the parabola through the largest sample and its neighbours); None
        with ``note``.
    peak_amplitude : float or None
        Semi-major axis of the response at the peak [m] (1x: per
        :data:`TEST_UNBALANCE` kg m of unbalance; 2x: under the rotor's weight).
    half_power_speeds : tuple of float or None
        ``(N1, N2)`` [rad/s].
    amplification_factor : float or None
        ``Nc / (N2 - N1)`` [-].
    required_margin : float or None
        Separation margin API 617 asks for [per cent] (None: none required,
        or no operating range given).
    actual_margin : float or None
        Separation margin from the operating range [per cent]; None inside
        it or without one.
    operating_range : tuple of float or None
        ``(N_min, N_max)`` [rad/s] the margins refer to.
    note : str
        Why a value is missing, or "".
    """

    undamped: UndampedCritical
    excitation_station: str
    peak_speed: float | None
    peak_amplitude: float | None
    half_power_speeds: tuple[float, float] | None
    amplification_factor: float | None
    required_margin: float | None
    actual_margin: float | None
    operating_range: tuple[float, float] | None = None
    note: str = ""

    @property
    def meets_margin(self) -> bool | None:
        """Whether the separation margin is what API 617 asks for; None without a peak or an operating range.

        True when none is required (AF < 2.5); False for a sharp peak inside
        the operating range.
        """
        if self.amplification_factor is None or self.operating_range is None:
            return None
        if self.required_margin is None:
            return True
        if self.actual_margin is None:
            return False
        return self.actual_margin >= self.required_margin


@dataclass(frozen=True)
class CriticalSpeedTable:
    """Critical speeds of a rotor in a speed range.

    Parameters
    ----------
    rows : tuple of CriticalSpeed
        By undamped speed.
    speed_range : tuple of float
        The range searched [rad/s].
    operating_range : tuple of float or None
        ``(N_min, N_max)`` [rad/s] the margins refer to.
    orders : tuple of int
        The excitation orders tabulated (2x only for an asymmetric shaft).
    """

    rows: tuple[CriticalSpeed, ...]
    speed_range: tuple[float, float]
    operating_range: tuple[float, float] | None
    orders: tuple[int, ...]


def _local_peaks(amplitude: np.ndarray) -> list[int]:
    """Interior local maxima of a curve (NaN: no value), indices."""
    peaks = []
    for k in range(1, amplitude.size - 1):
        here, before, after = amplitude[k], amplitude[k - 1], amplitude[k + 1]
        if np.isfinite(here) and np.isfinite(before) and np.isfinite(after) and here >= before and here > after:
            peaks.append(k)
    return peaks


def _bounds(amplitude: np.ndarray, peak: int) -> tuple[int, int]:
    """The stretch around a peak up to the nearest local minimum or gap on either side (inclusive)."""
    low = peak
    while low > 0 and np.isfinite(amplitude[low - 1]) and amplitude[low - 1] <= amplitude[low]:
        low -= 1
    high = peak
    while high < amplitude.size - 1 and np.isfinite(amplitude[high + 1]) and amplitude[high + 1] <= amplitude[high]:
        high += 1
    return low, high


def _excitation(critical: UndampedCritical) -> "Excitation":
    """(order, (station, unbalance direction)) of the response that excites ``critical``."""
    return critical.order, (critical.peak_station, critical.peak_direction if critical.order == 1 else 0.0)


Excitation = tuple[int, tuple[int, float]]


class _Responses:
    """The response curves that excite each critical speed, over the whole range.

    At every speed the system matrices are built once; every 1x excitation (a
    unit unbalance at a station, in a direction) is one right-hand side of
    one solve, and the 2x gravity response (the rotor's own weight) one more
    solve when a 2x critical speed needs it.  The stability check (where no
    steady state exists: NaN) is shared.
    """

    def __init__(self, model: RotorModel, speeds: np.ndarray, criticals: list[UndampedCritical]) -> None:
        from asymrotor_cli.analyses.stability import threshold

        self.model = model
        self.speeds = speeds
        excitations = sorted({_excitation(c) for c in criticals})
        self._curves = self._compute(speeds, threshold(model, speeds), excitations)

    def _compute(self, speeds: np.ndarray, stability: Any, excitations: list[Excitation]) -> dict[Excitation, np.ndarray]:
        from asymrotor_cli.analyses.response import (
            STANDARD_GRAVITY,
            gravity_response,
            solve_steady,
            steady_flags,
            unbalance_load,
        )
        from asymrotor_cli.solvers.dense_assembly import DOFS, system_matrices

        steady = steady_flags(speeds, stability)
        curves = {excitation: np.full(speeds.size, np.nan) for excitation in excitations}
        unbalances = [where for order, where in excitations if order == 1]
        twice_at = [station for order, (station, _) in excitations if order == 2]
        for k, speed in enumerate(speeds):
            if steady[k] is False:
                continue
            matrices = system_matrices(self.model, float(speed))
            if unbalances:
                loads = np.column_stack([unbalance_load(self.model, float(speed),
                                                        (Unbalance(station, TEST_UNBALANCE, angle),))
                                         for station, angle in unbalances])
                q = solve_steady(matrices[2], loads)
                for column, (station, angle) in enumerate(unbalances):
                    # the rotor-frame deflection is a circular forward whirl of this radius
                    curves[(1, (station, angle))][k] = abs(q[DOFS * station, column]
                                                           + 1j * q[DOFS * station + 1, column])
            if twice_at:
                _, twice = gravity_response(self.model, float(speed), STANDARD_GRAVITY, matrices)
                for station in twice_at:
                    curves[(2, (station, 0.0))][k] = abs(twice[station])
        return curves

    def curve(self, critical: UndampedCritical, speeds: np.ndarray | None = None) -> np.ndarray:
        """The critical's response at its station [m], on the range or on other ``speeds``."""
        if speeds is None:
            return self._curves[_excitation(critical)]
        from asymrotor_cli.analyses.stability import threshold

        return self._compute(speeds, threshold(self.model, speeds), [_excitation(critical)])[_excitation(critical)]


def _no_peak_reason(speeds: np.ndarray, amplitude: np.ndarray, speed: float) -> str:
    """Why there is no response peak near ``speed``: the curve climbs into an unstable range, or it is flat."""
    k = int(np.argmin(np.abs(speeds - speed)))
    step = 0
    if np.isfinite(amplitude[k]):
        before = amplitude[k - 1] if k > 0 else -np.inf
        after = amplitude[k + 1] if k + 1 < amplitude.size else -np.inf
        step = 1 if np.nan_to_num(after, nan=np.inf) >= np.nan_to_num(before, nan=np.inf) else -1
        while 0 <= k + step < amplitude.size and np.isfinite(amplitude[k + step]) and amplitude[k + step] >= amplitude[k]:
            k += step
    if np.isnan(amplitude[k]) or (0 <= k + step < amplitude.size and np.isnan(amplitude[k + step])):
        return ("no steady response peak: the response grows into an unstable range (no steady state there; "
                "see 'asymrotor threshold')")
    return f"no response peak within {100 * MAX_WINDOW:.3g} % of the undamped critical speed: critically damped"


def _vertex(speeds: np.ndarray, amplitude: np.ndarray) -> tuple[float, float]:
    """Speed and height of a curve's peak: the parabola through its largest sample and their neighbours."""
    k = int(np.nanargmax(amplitude))
    if not 0 < k < amplitude.size - 1 or not np.all(np.isfinite(amplitude[k - 1 : k + 2])):
        return float(speeds[k]), float(amplitude[k])
    x, y = speeds[k - 1 : k + 2], amplitude[k - 1 : k + 2]
    a, b, c = np.polyfit(x - x[1], y, 2)
    if not a < 0:
        return float(speeds[k]), float(amplitude[k])
    shift = -b / (2.0 * a)
    return float(x[1] + shift), float(c - b * b / (4.0 * a))


def _damped_row(responses: _Responses, critical: UndampedCritical,
                operating: tuple[float, float] | None) -> CriticalSpeed:
    name = responses.model.stations[critical.peak_station].name
    speeds = responses.speeds
    amplitude = responses.curve(critical)
    near = np.abs(speeds - critical.speed) <= MAX_WINDOW * critical.speed
    peaks = [k for k in _local_peaks(amplitude) if near[k]]
    if not peaks:
        return CriticalSpeed(critical, name, None, None, None, None, None, None, operating,
                             _no_peak_reason(speeds, amplitude, critical.speed))
    peak = min(peaks, key=lambda k: abs(speeds[k] - critical.speed))
    low, high = _bounds(amplitude, peak)
    curve_speeds, curve = speeds[low : high + 1], amplitude[low : high + 1]
    try:
        reading = half_power(curve_speeds, curve)
        band = reading.half_power_hz[1] - reading.half_power_hz[0]
        if band < MIN_BAND_STEPS * (speeds[1] - speeds[0]):  # a sharp peak: resolve it again
            curve_speeds = np.linspace(max(reading.half_power_hz[0] - band, 0.5 * reading.half_power_hz[0]),
                                       reading.half_power_hz[1] + band, RESPONSE_POINTS)
            curve = responses.curve(critical, curve_speeds)
            reading = half_power(curve_speeds, curve)
    except CurveError:
        note = ("the peak does not fall to 1/sqrt(2) of its height before the neighbouring minimum or an "
                "unstable range: too broad to read (critically damped)")
        return CriticalSpeed(critical, name, float(speeds[peak]), float(amplitude[peak]), None, None, None,
                             None, operating, note)
    resonance, height = _vertex(curve_speeds, curve)
    n1, n2 = reading.half_power_hz
    amplification = resonance / (n2 - n1)
    required = actual = None
    if operating is not None:
        lowest, highest = operating
        if resonance < lowest:
            required = required_separation_margin(amplification, below=True)
            actual = 100.0 * (lowest - resonance) / resonance
        elif resonance > highest:
            required = required_separation_margin(amplification, below=False)
            actual = 100.0 * (resonance - highest) / highest
        else:
            required = required_separation_margin(amplification, below=True)
    return CriticalSpeed(critical, name, float(resonance), float(height), (float(n1), float(n2)),
                         float(amplification), required, actual, operating)


@one_blas_thread
def critical_speed_table(model: RotorModel, speed_range: tuple[float, float], *,
                         operating_range: tuple[float, float] | None = None,
                         damped: bool = True) -> CriticalSpeedTable:
    """Undamped and damped critical speeds in a speed range, with amplification factors and margins.

    Parameters
    ----------
    model : RotorModel
        The rotor (isotropic supports).
    speed_range : tuple of float
        ``(from, to)`` [rad/s], ``0 <= from < to``.
    operating_range : tuple of float or None
        ``(N_min, N_max)`` [rad/s] for the separation margins.
    damped : bool
        Compute the damped peaks (the response windows: most of the cost).

    Returns
    -------
    CriticalSpeedTable
    """
    start, stop = (float(v) for v in speed_range)
    if not (math.isfinite(start) and math.isfinite(stop) and 0.0 <= start < stop):
        raise OptionError(f"speed range must satisfy 0 <= from < to, got {speed_range!r} rad/s")
    if operating_range is not None:
        lowest, highest = (float(v) for v in operating_range)
        if not (math.isfinite(lowest) and math.isfinite(highest) and 0.0 <= lowest <= highest):
            raise OptionError(f"operating range must satisfy 0 <= min <= max, got {operating_range!r} rad/s")
        operating_range = (lowest, highest)
    from asymrotor_cli.solvers.periodic_roots import round_shaft

    orders = (1,) if round_shaft(model) else (1, 2)
    every = list(undamped_critical_speeds(model, stop * (1.0 + MAX_WINDOW), orders))
    inside = [c for c in every if start <= c.speed <= stop]
    low, high = max(start * (1.0 - MAX_WINDOW), 1e-3 * stop), stop * (1.0 + MAX_WINDOW)
    responses = _Responses(model, np.linspace(low, high, RESPONSE_POINTS), inside) if damped and inside else None
    rows = []
    for critical in inside:
        if damped:
            rows.append(_damped_row(responses, critical, operating_range))
        else:
            rows.append(CriticalSpeed(critical, model.stations[critical.peak_station].name, None, None, None,
                                      None, None, None, operating_range, "damped peak not computed"))
    return CriticalSpeedTable(_shared_peaks(rows), (start, stop), operating_range, orders)


def _shared_peaks(rows: list[CriticalSpeed]) -> tuple[CriticalSpeed, ...]:
    """Say so where two undamped critical speeds have one damped peak (an asymmetric shaft's two planes)."""
    shared = []
    for row in rows:
        partners = [other.undamped.speed_rpm for other in rows if other is not row and other.peak_speed is not None
                    and (other.undamped.order, other.excitation_station, other.peak_speed)
                    == (row.undamped.order, row.excitation_station, row.peak_speed)]
        if partners and not row.note:
            row = dataclasses.replace(row, note="one damped peak with the undamped critical speed(s) at "
                                      + ", ".join(f"{speed:.6g} rpm" for speed in partners))
        shared.append(row)
    return tuple(shared)
