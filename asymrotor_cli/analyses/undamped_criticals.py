"""Undamped critical speeds: where a natural frequency of the undamped rotor meets the 1x or 2x line.

In the frame turning with the shaft an eigen-solution ``q exp(S t)`` of the
undamped rotor (supports reduced to their direct stiffness: no damping, no
cross-coupling) solves ``(M S^2 + Omega C1 S + K0 - Omega^2 D) q = 0`` with
``K0`` the shaft and support stiffness, ``C1`` the Coriolis and gyroscopic
terms per unit speed (skew) and ``D`` the centrifugal and gyroscopic
stiffness per unit speed squared (:func:`~asymrotor_cli.solvers.dense_assembly.station_matrices`).

* **1x** (unbalance): a forward whirl at the running speed is a rotating-frame
  root at ``S = 0``: ``(K0 - Omega^2 D) q = 0``.
* **2x** (gravity on an asymmetric shaft, a load turning at ``-Omega`` in the
  rotor frame): a root at ``S = i Omega``, whose fixed-frame whirl turns at
  ``2 Omega`` (and 0): ``(K0 - Omega^2 (D + M - i C1)) q = 0``, a Hermitian
  matrix since ``C1`` is real and skew.

Both are linear in ``Omega^2``: with constant supports every critical speed
of an order is an eigenvalue of one Hermitian-definite pencil,
``B q = mu K0 q`` with ``Omega = 1 / sqrt(mu)`` for ``mu > 0`` (scipy.linalg.eigh;
``K0`` is positive definite for a supported rotor).  Nothing is scanned, so no
critical speed is missed between speeds.  A round shaft has each 1x critical
speed twice (both planes), an asymmetric one once per principal plane: the
two bound the instability band of that mode (tests/test_critical_speeds.py:
the asymmetric Jeffcott rotor's ``sqrt(k1/m)``, ``sqrt(k2/m)`` and
``sqrt(k1 k2 / (2 m (k1 + k2)))``).

Supports whose stiffness depends on speed are handled by fixed-point
iteration on each critical speed (the pencil at the supports of the last
estimate).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from asymrotor_cli.analyses.mode_shapes import first_largest, normalised
from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import RotorModel, SupportCoefficients
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.dense_assembly import DOFS, shaft_stiffness

__all__ = [
    "UndampedCritical",
    "undamped_model",
    "undamped_critical_speeds",
    "CriticalSpeedMap",
    "critical_speed_map",
    "SAME_SPEED",
]

#: Critical speeds closer than this (relative) are one of multiplicity > 1.
SAME_SPEED = 1e-9
#: Fixed-point iteration on speed-dependent supports: relative tolerance and limit.
ITERATION_TOLERANCE = 1e-11
MAX_ITERATIONS = 60
_JROT = np.array([[0.0, -1.0], [1.0, 0.0]])


@dataclass(frozen=True)
class UndampedCritical:
    """One undamped critical speed.

    Parameters
    ----------
    order : int
        1 (forward whirl at the running speed) or 2 (at twice it).
    speed : float
        Running speed [rad/s].
    multiplicity : int
        2 where both planes of a round shaft share it, else 1.
    translations : numpy.ndarray
        Mode shape (xi*, eta*) at each station in rotor-fixed axes, shape
        (N, 2), largest modulus 1 (with phase 0 at the first of tied ones).
    """

    order: int
    speed: float
    multiplicity: int
    translations: np.ndarray

    @property
    def speed_rpm(self) -> float:
        return self.speed * 30.0 / math.pi

    @property
    def peak_station(self) -> int:
        """Index of the station that moves most (where an exciting unbalance goes; the first of tied ones)."""
        return first_largest(np.max(np.abs(self.translations), axis=1))

    @property
    def peak_direction(self) -> float:
        """Direction of the mode's motion at :attr:`peak_station`, from xi towards eta [rad].

        The 1x shapes are real (a symmetric real problem), so the station moves
        along one line: an unbalance in that direction excites the mode; a 2x
        shape turns (circular), and 0 is as good as any.
        """
        xi, eta = self.translations[self.peak_station]
        return math.atan2(eta.real, xi.real) if self.order == 1 else 0.0


def undamped_model(model: RotorModel) -> RotorModel:
    """The rotor with every support reduced to its direct stiffness (translational and angular).

    Raises
    ------
    ModelError
        For anisotropic supports or a bearing model: their undamped critical
        speeds are those of a periodic system (not handled here).
    """
    if model.has_anisotropic_supports():
        raise ModelError(
            "undamped critical speeds need isotropic supports: with anisotropic ones (a bearing model or "
            "fixed-frame matrices) the undamped rotor is a periodic system"
        )
    supports = tuple(
        dataclasses.replace(support, table=tuple(
            SupportCoefficients(stiffness=entry.stiffness, angular_stiffness=entry.angular_stiffness)
            for entry in support.table))
        for support in model.supports
    )
    return dataclasses.replace(model, supports=supports)


def _reference_length(model: RotorModel) -> float:
    lengths = [f.length for f in model.fields]
    return float(np.mean(lengths)) if lengths else 1.0


def _pencil(model: RotorModel, support_speed: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K0, B, unit): the stiffness at standstill, the speed-squared terms of ``order``, the DOF scaling."""
    size = DOFS * model.station_count
    stiffness = shaft_stiffness(model).copy()
    coefficients = model.support_coefficients(support_speed)
    speed_terms = np.zeros((size, size), dtype=float if order == 1 else complex)
    circular = np.eye(2) - 1j * _JROT
    for index, station in enumerate(model.stations):
        translation = slice(DOFS * index, DOFS * index + 2)
        rotation = slice(DOFS * index + 2, DOFS * index + 4)
        stiffness[translation, translation] += coefficients[index, 0] * np.eye(2)
        stiffness[rotation, rotation] += coefficients[index, 4] * np.eye(2)
        m, jt, jp = station.mass, station.transverse_inertia, station.polar_inertia
        if order == 1:
            speed_terms[translation, translation] = m * np.eye(2)
            speed_terms[rotation, rotation] = (jt - jp) * np.eye(2)
        else:
            speed_terms[translation, translation] = 2.0 * m * circular
            speed_terms[rotation, rotation] = (2.0 * jt - jp) * circular
    length = _reference_length(model)
    unit = np.tile([1.0, 1.0, 1.0 / length, 1.0 / length], model.station_count)
    scale = np.outer(unit, unit)
    return stiffness * scale, speed_terms * scale, unit


def _pencil_speeds(model: RotorModel, support_speed: float, order: int, top: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Critical speeds of ``order`` up to ``top`` with the supports of ``support_speed``, and their shapes."""
    stiffness, speed_terms, unit = _pencil(model, support_speed, order)
    try:
        mu, vectors = scipy.linalg.eigh(speed_terms, stiffness, subset_by_value=(1.0 / top**2, np.inf))
    except np.linalg.LinAlgError:
        raise ModelError(
            "no undamped critical speeds: the undamped rotor is not held by its supports (its stiffness "
            "matrix is singular: a rigid-body mode)"
        ) from None
    keep = mu > 1.0 / top**2
    speeds = 1.0 / np.sqrt(mu[keep])
    order_of = np.argsort(speeds)
    shapes = (vectors[:, keep] * unit[:, None])[:, order_of]
    return speeds[order_of], shapes


def _normalised_translations(vector: np.ndarray, stations: int) -> np.ndarray:
    """Translations (N, 2) normalised as the mode shapes are (:func:`~asymrotor_cli.analyses.mode_shapes.normalised`)."""
    translations = vector.reshape(stations, DOFS)[:, 0:2]
    shape, _ = normalised(translations, translations)
    shape.setflags(write=False)
    return shape


def _iterated(model: RotorModel, order: int, top: float, start: float) -> tuple[float, np.ndarray] | None:
    """Fixed point ``Omega = critical speed with the supports at Omega`` from ``start``; None if lost."""
    speed = start
    for _ in range(MAX_ITERATIONS):
        try:
            speeds, shapes = _pencil_speeds(model, speed, order, 2.0 * top)
        except ModelError:
            return None
        if speeds.size == 0:
            return None
        k = int(np.argmin(np.abs(speeds - speed)))
        moved = abs(speeds[k] - speed)
        speed = float(speeds[k])
        if moved <= ITERATION_TOLERANCE * speed:
            return (speed, shapes[:, k]) if speed <= top else None
    return None


@one_blas_thread
def undamped_critical_speeds(model: RotorModel, top_speed: float, orders: tuple[int, ...] = (1, 2),
                             support_speed: float | None = None) -> tuple[UndampedCritical, ...]:
    """Every undamped critical speed of the given orders from 0 to ``top_speed``, by speed.

    Parameters
    ----------
    model : RotorModel
        The rotor (its supports are reduced to direct stiffness, see
        :func:`undamped_model`).
    top_speed : float
        Highest running speed of interest [rad/s], > 0.
    orders : tuple of int
        1 (1x, unbalance) and/or 2 (2x, gravity on an asymmetric shaft).
    support_speed : float or None
        Speed-dependent supports: the speed whose coefficients start the
        fixed-point iteration (default: half of ``top_speed``).

    Returns
    -------
    tuple of UndampedCritical

    Raises
    ------
    ModelError
        For anisotropic supports, or a rotor its supports do not hold.
    """
    if not (math.isfinite(top_speed) and top_speed > 0):
        raise ModelError(f"the top speed must be a positive number, got {top_speed!r} rad/s")
    undamped = undamped_model(model)
    found: list[UndampedCritical] = []
    for order in orders:
        if order not in (1, 2):
            raise ModelError(f"critical speeds of order 1 (1x) or 2 (2x), got {order!r}")
        start = 0.5 * top_speed if support_speed is None else support_speed
        speeds, shapes = _pencil_speeds(undamped, start, order, top_speed * (2.0 if undamped.has_speed_dependent_supports() else 1.0))
        pairs = list(zip(speeds, shapes.T))
        merged: list[list] = []
        if undamped.has_speed_dependent_supports():
            iterated = sorted((p for p in (_iterated(undamped, order, top_speed, float(s)) for s, _ in pairs)
                               if p is not None), key=lambda p: p[0])
            for speed, vector in iterated:  # several starts may reach one fixed point
                if merged and abs(speed - merged[-1][0]) <= SAME_SPEED * speed:
                    continue
                at_fixed_point, _ = _pencil_speeds(undamped, speed, order, 2.0 * top_speed)
                count = int(np.count_nonzero(np.abs(at_fixed_point - speed) <= SAME_SPEED * speed))
                merged.append([float(speed), vector, max(count, 1)])
        else:
            for speed, vector in pairs:
                if merged and abs(speed - merged[-1][0]) <= SAME_SPEED * speed:
                    merged[-1][2] += 1
                    continue
                merged.append([float(speed), vector, 1])
        found.extend(UndampedCritical(order, speed, count, _normalised_translations(vector, model.station_count))
                     for speed, vector, count in merged if speed <= top_speed)
    return tuple(sorted(found, key=lambda c: (c.speed, c.order)))


@dataclass(frozen=True)
class CriticalSpeedMap:
    """Undamped 1x critical speeds against the stiffness of the supports (API 684's critical-speed map).

    Parameters
    ----------
    stiffnesses : numpy.ndarray
        Direct stiffness given to every support [N/m], shape (K,), increasing.
    speeds : numpy.ndarray
        Critical speeds [rad/s], shape (K, M): row k the critical speeds up to
        the top speed with stiffness k, by speed (each plane of a round shaft
        counted once), NaN where a row has fewer.
    bundled : tuple of (str, float)
        Each support's own direct stiffness [N/m] (at the speed the supports
        were evaluated at); those of zero are not varied.
    top_speed : float
        Highest critical speed sought [rad/s].
    """

    stiffnesses: np.ndarray
    speeds: np.ndarray
    bundled: tuple[tuple[str, float], ...]
    top_speed: float


@one_blas_thread
def critical_speed_map(model: RotorModel, top_speed: float, *, decades: float = 2.0, count: int = 41,
                       support_speed: float | None = None) -> CriticalSpeedMap:
    """Undamped 1x critical speeds with every support's direct stiffness set to one value, over a log range.

    Supports without direct stiffness of their own (a dashpot) are left
    without; the others all take the map's stiffness.

    Parameters
    ----------
    model : RotorModel
        The rotor (isotropic supports).
    top_speed : float
        Highest critical speed sought [rad/s].
    decades : float
        The stiffness runs ``decades`` decades either side of the supports'
        own (their geometric mean).
    count : int
        Stiffness values, >= 2.
    support_speed : float or None
        Speed whose support coefficients give the bundled stiffnesses and the
        angular stiffness kept (default: half of ``top_speed``).

    Returns
    -------
    CriticalSpeedMap
    """
    if count < 2:
        raise ModelError(f"a critical-speed map needs at least 2 stiffness values, got {count}")
    speed = 0.5 * top_speed if support_speed is None else support_speed
    undamped = undamped_model(model)
    own = [(s.name, float(s.coefficients_at(speed).stiffness)) for s in undamped.supports]
    positive = [k for _, k in own if k > 0]
    if not positive:
        raise ModelError("a critical-speed map needs supports with a positive direct stiffness")
    centre = math.exp(float(np.mean(np.log(positive))))
    stiffnesses = centre * np.logspace(-decades, decades, count)
    rows = []
    for stiffness in stiffnesses:  # supports without direct stiffness (a dashpot) keep none
        supports = tuple(
            dataclasses.replace(s, speeds=(), table=(SupportCoefficients(
                stiffness=float(stiffness) if k > 0 else 0.0,
                angular_stiffness=s.coefficients_at(speed).angular_stiffness),))
            for s, (_, k) in zip(undamped.supports, own)
        )
        criticals = undamped_critical_speeds(dataclasses.replace(undamped, supports=supports), top_speed, (1,))
        rows.append([c.speed for c in criticals])
    width = max((len(r) for r in rows), default=0)
    speeds = np.full((count, width), np.nan)
    for k, row in enumerate(rows):
        speeds[k, : len(row)] = row
    stiffnesses.setflags(write=False)
    speeds.setflags(write=False)
    return CriticalSpeedMap(stiffnesses, speeds, tuple(own), float(top_speed))
