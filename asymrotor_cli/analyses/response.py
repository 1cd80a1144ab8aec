"""Steady forced response to unbalance and gravity (pure numerics).

Everything is solved in the rotor-fixed frame, where the equations of motion
``M q'' + C q' + K q = F`` of :func:`asymrotor_cli.solvers.dense_assembly.system_matrices` are
time-invariant, and then read back in the fixed frame.  Conventions are those
of ``docs/dev/conventions.md``: the shaft spins at Omega about +z, the rotor
axes (xi, eta) coincide with the fixed axes (x, y) at ``t = 0``, and
``r = x + i y = rho e^{i Omega t}`` with ``rho = xi + i eta``.

Unbalance (1x)
--------------
An unbalance ``a = m_u e`` [kg m] at angle ``theta`` in the rotor is the
constant rotor-fixed force ``a Omega^2 (cos theta, sin theta)`` (the
centrifugal force of the offset centre of mass).  The steady response is the
static solution ``K(Omega) q = F``; a constant ``rho`` is a circular
synchronous forward whirl in the fixed frame, ``r_1(t) = rho e^{i Omega t}``.

Gravity (0x and 2x)
-------------------
The weight ``(0, -m g)`` of every station is fixed in space, so in the rotor
frame it turns backwards: ``F(t) = Re(F* e^{-i Omega t})`` with
``F* = -m g (i, 1)`` on (xi, eta).  The steady response is
``q(t) = Re(q* e^{-i Omega t})`` with ``(S^2 M + S C + K) q* = F*`` at
``S = -i Omega``.  With ``X, Y`` the xi and eta entries of ``q*``::

    r(t) = (xi + i eta) e^{i Omega t}
         = (X + i Y)/2  +  conj(X - i Y)/2 e^{2 i Omega t}
         =      r_0     +           r_2   e^{2 i Omega t}

a constant sag ``r_0`` plus a forward circular whirl at twice the running
speed, ``r_2``, which vanishes for a symmetric shaft and resonates where a
rotating-frame root has ``omega' = Omega``, i.e. near half a critical speed
(the paper's "gravitational excitation").  Nothing else appears: the
response is exact, not a truncated harmonic series.

Anisotropic supports
--------------------
Then the rotating-frame equations are periodic and the response is a whirl
spectrum of every order (unbalance: 1x and 3x, ... forward and backward;
gravity: 0x, 2x, 4x, ...), found by harmonic balance on the same harmonics as
the stability analysis (:mod:`asymrotor_cli.analyses.harmonic_balance`).

Steady state
------------
A steady state exists only if the free motion decays.  Where any root of the
rotating-frame system has a positive real part (for an asymmetric shaft
typically the real root between its two critical speeds) the response grows
without bound whatever the forcing, and no amplitude is given.  Stability is
decided by :func:`asymrotor_cli.analyses.stability.threshold`, the same root search
and tolerance as ``asymrotor threshold``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.linalg

from asymrotor_cli.analyses.response_results import (
    RPM_PER_RAD_S,
    ResponseResult,
    StationResponse,
)
from asymrotor_cli.errors import ModelError, OptionError
from asymrotor_cli.model.rotor import RotorModel, Unbalance
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "STANDARD_GRAVITY",
    "RPM_PER_RAD_S",
    "ResponseResult",
    "StationResponse",
    "default_stations",
    "station_indices",
    "unbalance_load",
    "gravity_load",
    "unbalance_response",
    "gravity_response",
    "response_at",
    "forced_response",
    "orbit",
    "solve_steady",
    "steady_flags",
]

#: Standard acceleration of gravity [m/s^2] (CGPM 1901).
STANDARD_GRAVITY: float = 9.80665

_DOFS = 4  # per station: xi, eta, alpha, beta


# --------------------------------------------------------------------------
# stations
# --------------------------------------------------------------------------


def default_stations(model: RotorModel) -> tuple[int, ...]:
    """Stations reported by default: the probes, else every station of the file.

    Stations inserted by mesh refinement (named ``SECTION.k``, the only names
    with a dot) are left out of the default.

    Parameters
    ----------
    model : RotorModel
        The rotor.

    Returns
    -------
    tuple of int
        Station indices, in rotor order unless the probes give another.
    """
    if model.probes:
        return tuple(model.probes)
    return tuple(i for i, s in enumerate(model.stations) if "." not in s.name)


def station_indices(model: RotorModel, names: Sequence[str]) -> tuple[int, ...]:
    """Indices of stations given by name, in the order given.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    names : sequence of str
        Station names (refinement stations such as ``shaft.3`` included).

    Raises
    ------
    OptionError
        For an unknown or repeated name.
    """
    index = {s.name: i for i, s in enumerate(model.stations)}
    chosen: list[int] = []
    for name in names:
        if name not in index:
            known = ", ".join(s.name for s in model.stations if "." not in s.name)
            raise OptionError(f"unknown station {name!r}; the rotor's stations are: {known}")
        if index[name] in chosen:
            raise OptionError(f"station {name!r} is given twice")
        chosen.append(index[name])
    return tuple(chosen)


# --------------------------------------------------------------------------
# loads
# --------------------------------------------------------------------------


def unbalance_load(model: RotorModel, speed: float, unbalances: Sequence[Unbalance]) -> np.ndarray:
    """Rotor-fixed force of the unbalances at a running speed.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speed : float
        Running speed Omega [rad/s].
    unbalances : sequence of Unbalance
        Amounts [kg m] and angles in the rotor [rad, from xi towards eta].

    Returns
    -------
    numpy.ndarray
        Real load vector, shape (4N,), ``a Omega^2 (cos theta, sin theta)``
        on (xi, eta) of each unbalanced station [N].
    """
    load = np.zeros(_DOFS * model.station_count)
    for unbalance in unbalances:
        if not 0 <= unbalance.station_index < model.station_count:
            raise ModelError(f"unbalance at station index {unbalance.station_index}: no such station")
        force = unbalance.amount * speed**2
        base = _DOFS * unbalance.station_index
        load[base] += force * math.cos(unbalance.angle)
        load[base + 1] += force * math.sin(unbalance.angle)
    return load


def gravity_load(model: RotorModel, gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """Complex amplitude ``F*`` of the weights seen from the rotor.

    The weight ``(0, -m g)`` in the fixed frame is
    ``F(t) = Re(F* e^{-i Omega t})`` on (xi, eta) in the rotor frame, with
    ``F* = -m g (i, 1)``: at ``t = 0`` it is ``(0, -m g)``, and it turns
    backwards at Omega.

    Parameters
    ----------
    model : RotorModel
        The rotor (station masses include the lumped shaft mass).
    gravity : float
        Acceleration of gravity g [m/s^2], acting along -y.

    Returns
    -------
    numpy.ndarray
        Complex load amplitude, shape (4N,) [N].
    """
    load = np.zeros(_DOFS * model.station_count, dtype=complex)
    weight = model.masses * gravity
    load[0::_DOFS] = -1j * weight
    load[1::_DOFS] = -weight
    return load


# --------------------------------------------------------------------------
# steady solutions
# --------------------------------------------------------------------------


def solve_steady(matrix: np.ndarray, load: np.ndarray) -> np.ndarray:
    """Solve ``matrix q = load``; infinite where the matrix is singular.

    DOFs on which nothing at all acts (zero row and column, e.g. the slopes
    of a lone station without angular support) are indeterminate and, without
    load, irrelevant: they are set to zero (infinite if loaded).  Ill-conditioning
    near a resonance is physical (a huge amplitude), so LAPACK's warning is
    silenced; an exactly singular matrix (an undamped resonance hit exactly)
    gives ``inf``.
    """
    nonzero = matrix != 0.0
    active = np.flatnonzero(nonzero.any(axis=0) | nonzero.any(axis=1))
    result = np.zeros(load.shape, dtype=np.result_type(matrix, load))
    free = np.ones(load.shape, dtype=bool)
    free[active] = False
    result[free & (load != 0)] = np.inf
    if active.size == 0:
        return result
    reduced = matrix[np.ix_(active, active)]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
            result[active] = scipy.linalg.solve(reduced, load[active], check_finite=False)
    except (np.linalg.LinAlgError, ValueError):
        result[active] = np.inf
    return result


def _translations(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(xi, eta) entries of a DOF vector, each shape (N,)."""
    return q[0::_DOFS], q[1::_DOFS]


def unbalance_response(
    model: RotorModel,
    speed: float,
    unbalances: Sequence[Unbalance],
    matrices: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Fixed-frame synchronous (1x) whirl of every station.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speed : float
        Running speed Omega [rad/s].
    unbalances : sequence of Unbalance
        The unbalance distribution.
    matrices : tuple of numpy.ndarray, optional
        ``system_matrices(model, speed)``, if already at hand.

    Returns
    -------
    numpy.ndarray
        Complex ``r_1 = xi + i eta`` of the constant rotor-frame deflection
        at each station, shape (N,) [m]: the fixed-frame displacement is
        ``x + i y = r_1 e^{i Omega t}``, a circular forward whirl of radius
        ``|r_1|`` whose phase ``arg r_1`` is the angle in the rotor (from xi,
        in the sense of rotation) of the high spot.
    """
    _, _, stiffness = matrices if matrices is not None else _matrices(model, speed)
    q = solve_steady(stiffness, unbalance_load(model, speed, unbalances))
    xi, eta = _translations(q)
    return xi + 1j * eta


def gravity_response(
    model: RotorModel,
    speed: float,
    gravity: float = STANDARD_GRAVITY,
    matrices: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Fixed-frame static sag (0x) and twice-per-revolution whirl (2x) under gravity.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speed : float
        Running speed Omega [rad/s].
    gravity : float
        Acceleration of gravity [m/s^2] along -y.
    matrices : tuple of numpy.ndarray, optional
        ``system_matrices(model, speed)``, if already at hand.

    Returns
    -------
    sag, twice : numpy.ndarray
        Complex, shape (N,) [m]: the fixed-frame displacement is
        ``x + i y = sag + twice e^{2 i Omega t}``, ``sag = (X + i Y)/2`` and
        ``twice = conj(X - i Y)/2`` with ``(X, Y)`` the (xi, eta) entries of
        ``q*`` solving ``(-Omega^2 M - i Omega C + K) q* = F*``.
    """
    mass, damping, stiffness = matrices if matrices is not None else _matrices(model, speed)
    s = -1j * speed
    q = solve_steady(s * s * mass + s * damping + stiffness, gravity_load(model, gravity))
    x, y = _translations(q)
    sag, twice = 0.5 * (x + 1j * y), 0.5 * np.conj(x - 1j * y)
    return _round_off_to_zero(sag, twice)


#: Parts of the gravity response below this fraction of the largest one are
#: round-off of the solve (e.g. the 2x response of a symmetric shaft, or the
#: horizontal sag without cross-coupling) and are set to zero.
ROUND_OFF = 1e-10


def _round_off_to_zero(sag: np.ndarray, twice: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sag components and 2x amplitudes that are round-off, set to exactly zero."""
    finite = np.concatenate([np.abs(sag), np.abs(twice)])
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return sag, twice
    floor = ROUND_OFF * finite.max()
    horizontal = np.where(np.abs(sag.real) < floor, 0.0, sag.real)
    vertical = np.where(np.abs(sag.imag) < floor, 0.0, sag.imag)
    sag = horizontal + 1j * vertical
    twice = np.where(np.abs(twice) < floor, 0.0, twice)
    return sag, twice


def _matrices(model: RotorModel, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from asymrotor_cli.solvers.dense_assembly import system_matrices

    return system_matrices(model, speed)


def response_at(
    model: RotorModel,
    speed: float,
    unbalances: Sequence[Unbalance] | None = None,
    gravity: float = STANDARD_GRAVITY,
) -> StationResponse:
    """Steady unbalance and gravity response at one speed, without a stability check.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speed : float
        Running speed Omega [rad/s], >= 0.
    unbalances : sequence of Unbalance or None
        None takes the model's own.
    gravity : float
        Acceleration of gravity [m/s^2] along -y; 0 switches it off.

    Returns
    -------
    StationResponse
        Meaningful only where the rotor is stable (see :func:`forced_response`).
    """
    _check_speed(speed)
    chosen = model.unbalances if unbalances is None else tuple(unbalances)
    if model.has_anisotropic_supports() and speed > 0.0:  # at standstill the equations are time-invariant
        return _periodic_response_at(model, speed, chosen, gravity)
    matrices = _matrices(model, speed)
    synchronous = unbalance_response(model, speed, chosen, matrices)
    if gravity == 0.0:
        zeros = np.zeros(model.station_count, dtype=complex)
        return StationResponse(float(speed), synchronous, zeros, zeros.copy())
    sag, twice = gravity_response(model, speed, gravity, matrices)
    if speed == 0.0:  # at standstill the "2x" part does not turn: it is part of the static deflection
        sag, twice = sag + twice, np.zeros_like(twice)
    if model.has_anisotropic_supports():  # standstill: time-invariant, the spectrum has three orders, N = 0
        from asymrotor_cli.analyses.harmonic_balance import WhirlSpectrum

        spectrum = WhirlSpectrum(float(speed), np.array([0, 1, 2]), np.vstack([sag, synchronous, twice]), 0, 0.0,
                                 True)
        return StationResponse(float(speed), synchronous, sag, twice, spectrum)
    return StationResponse(float(speed), synchronous, sag, twice)


def _periodic_response_at(model: RotorModel, speed: float, unbalances: Sequence[Unbalance],
                          gravity: float) -> StationResponse:
    """:func:`response_at` with anisotropic supports: the harmonic balance of both loads."""
    from asymrotor_cli.analyses.harmonic_balance import combined_spectrum, load_spectrum

    spectrum = load_spectrum(model, speed, unbalance_load(model, speed, unbalances).astype(complex), 0)
    if gravity != 0.0:
        spectrum = combined_spectrum(spectrum, load_spectrum(model, speed, gravity_load(model, gravity), -1))
    return StationResponse(float(speed), spectrum.component(1), spectrum.component(0), spectrum.component(2),
                           spectrum)


def _check_speed(speed: float) -> None:
    if not (math.isfinite(speed) and speed >= 0.0):
        raise OptionError(f"running speed must be a non-negative finite number, got {speed!r} rad/s")


# --------------------------------------------------------------------------
# over a speed range
# --------------------------------------------------------------------------


@one_blas_thread
def forced_response(
    model: RotorModel,
    speeds: Sequence[float] | np.ndarray,
    *,
    unbalances: Sequence[Unbalance] | None = None,
    gravity: float = STANDARD_GRAVITY,
    stations: Sequence[int] | None = None,
    method: str = "tmm",
    frequency_factor: float | None = None,
    progress: Any = None,
    stability: Any = None,
) -> ResponseResult:
    """Steady unbalance (1x) and gravity (0x, 2x) response over a speed grid.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speeds : sequence of float
        Running speeds [rad/s], strictly increasing, >= 0.
    unbalances : sequence of Unbalance or None
        None takes the model's own unbalances.
    gravity : float
        Acceleration of gravity [m/s^2] along -y, >= 0; 0 switches it off.
    stations : sequence of int or None
        Stations to report; None takes :func:`default_stations`.
    method : {"tmm", "dense", "floquet"}
        Root search of the stability check (anisotropic supports: "tmm" is
        Hill's method, "floquet" the reference; "dense" refuses them).
    frequency_factor : float or None
        Search region of the stability check (see
        :func:`asymrotor_cli.analyses.stability.threshold`).
    progress : callable or None
        ``progress(done, total)`` during the stability check.
    stability : ThresholdResult or None
        The stability check of this model on exactly these speeds, when the
        caller has it already (several responses of one rotor); None runs it.

    Returns
    -------
    ResponseResult
    """
    from asymrotor_cli.analyses.stability import threshold

    if not (math.isfinite(gravity) and gravity >= 0.0):
        raise OptionError(f"gravity must be a non-negative acceleration, got {gravity!r} m/s^2")
    grid = np.asarray(speeds, dtype=float).ravel()
    chosen = model.unbalances if unbalances is None else tuple(unbalances)
    reported = default_stations(model) if stations is None else tuple(stations)
    if stability is None:
        stability = threshold(model, grid, method=method, frequency_factor=frequency_factor,
                              progress=progress)
    elif not np.array_equal(np.asarray(stability.sweep.speeds, dtype=float), grid):
        raise OptionError("the stability check given was computed on other speeds than the response")
    steady = steady_flags(grid, stability)
    shape = (grid.size, len(reported))
    synchronous, sag, twice = (np.full(shape, np.nan, dtype=complex) for _ in range(3))
    spectra: list[Any] = [None] * grid.size
    for k, speed in enumerate(grid):
        if steady[k] is False:
            continue
        point = response_at(model, float(speed), chosen, gravity)
        synchronous[k] = point.synchronous[list(reported)]
        sag[k] = point.sag[list(reported)]
        twice[k] = point.twice[list(reported)]
        spectra[k] = point.spectrum
    periodic = _spectrum_fields(spectra, reported) if model.has_anisotropic_supports() else {}
    return ResponseResult(
        speeds=grid,
        stations=reported,
        station_names=tuple(model.stations[i].name for i in reported),
        synchronous=synchronous,
        sag=sag,
        twice=twice,
        steady=steady,
        max_real=stability.sweep.max_real,
        unstable_ranges=tuple(stability.unstable_ranges),
        unbalances=tuple(chosen),
        gravity=float(gravity),
        method=stability.sweep.method,
        complete=stability.complete,
        warnings=tuple(stability.warnings) + periodic.pop("warnings", ()),
        **periodic,
    )


def _spectrum_fields(spectra: Sequence[Any], reported: Sequence[int]) -> dict[str, Any]:
    """``orders``, ``components``, ``harmonics`` and warnings of a :class:`ResponseResult` from spectra."""
    present = [s for s in spectra if s is not None]
    orders = np.unique(np.concatenate([s.orders for s in present])) if present else np.zeros(0, int)
    components = np.full((len(spectra), orders.size, len(reported)), np.nan, dtype=complex)
    for k, spectrum in enumerate(spectra):
        if spectrum is not None:
            components[k] = 0.0
            rows = np.searchsorted(orders, spectrum.orders)
            components[k, rows] = spectrum.coefficients[:, list(reported)]
    unconverged = [s for s in present if not s.converged]
    notes = tuple(
        f"harmonic balance at {s.speed * RPM_PER_RAD_S:.6g} rpm not converged with N = {s.harmonics} "
        f"harmonics (last change {s.change:.2g} of the largest amplitude)" for s in unconverged[:10]
    )
    return dict(orders=tuple(int(k) for k in orders), components=components,
                harmonics=tuple(None if s is None else s.harmonics for s in spectra), warnings=notes)


def steady_flags(grid: np.ndarray, stability: Any) -> tuple[bool | None, ...]:
    """Steady state at each grid speed: False if unstable, None if unknown."""
    tolerance = stability.sweep.real_tolerance
    flags: list[bool | None] = []
    for speed, roots in zip(grid, stability.sweep.root_sets):
        inside = any(r.start <= speed <= r.end for r in stability.unstable_ranges)
        margin = roots.margin if tolerance is None else roots.max_real - tolerance
        if inside or margin > 0:
            flags.append(False)
        else:
            flags.append(True if roots.complete else None)
    return tuple(flags)


def orbit(point: StationResponse, station: int, points: int = 360) -> np.ndarray:
    """Fixed-frame orbit of one station over one revolution.

    Parameters
    ----------
    point : StationResponse
        The response at one speed.
    station : int
        Station index.
    points : int
        Number of intervals over the revolution; ``points + 1`` samples,
        from ``Omega t = 0`` (rotor axis xi along x) to ``2 pi``.

    Returns
    -------
    numpy.ndarray
        Complex ``x + i y`` [m], shape (points + 1,).
    """
    angle = np.linspace(0.0, 2.0 * np.pi, points + 1)
    if point.spectrum is not None:
        weights = point.spectrum.coefficients[:, station]
        return np.exp(1j * np.outer(angle, point.spectrum.orders)) @ weights
    return (
        point.sag[station]
        + point.synchronous[station] * np.exp(1j * angle)
        + point.twice[station] * np.exp(2j * angle)
    )
