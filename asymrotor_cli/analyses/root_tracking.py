"""Following roots from speed to speed, and tracking them into modes."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S
from asymrotor_cli.model.rotor import RotorModel

__all__ = [
    "FOLLOW_ROOTS",
    "FOLLOW_MATCH",
    "FollowFailed",
    "RootFollower",
    "matching_root",
    "has_matching_root",
    "track_modes",
]


FOLLOW_ROOTS: bool = True
#: A followed root and a root of a certified set are the same root when they
#: are this close, relative to the size of the search region.
FOLLOW_MATCH: float = 1e-8


class FollowFailed(Exception):
    """A root could not be followed by uncertified Newton steps (the caller falls back)."""


class RootFollower:
    """One root followed over speed by deflated Newton steps, without certification.

    Every root of a certified set is iterated together with the followed one
    (:func:`asymrotor_cli.solvers.roots.polish_roots` deflates each iterate by the
    others, so the followed iterate cannot settle on a neighbour), starting
    from the roots at the nearest speed followed so far, each complex root
    moved as if its fixed-frame whirl frequency stayed the same.  The
    followed iterate must converge and stay nearer to its own starting point
    than to any other; otherwise :class:`FollowFailed` is raised.

    Nothing here is certified: values only guide brentq and the peak
    maximisation, and every speed reported is searched afterwards by the
    certified search, which must agree (see :func:`~asymrotor_cli.analyses.stability._locate_and_refine`).

    With ``method="floquet"`` each start takes the nearest Floquet exponent
    (modulo ``2 i Omega``) instead of Newton steps; for a rotor on anisotropic
    supports ``harmonics`` is the N of Hill's method the anchor set was found
    with, and the Newton steps run on that harmonic determinant.
    """

    def __init__(
        self,
        model: RotorModel,
        region: Callable[[float], Any],
        speed: float,
        values: np.ndarray,
        whirl: np.ndarray,
        index: int,
        converged: bool = True,
        slopes: np.ndarray | None = None,
        method: str = "tmm",
        harmonics: int | None = None,
    ) -> None:
        self.model = model
        self.harmonics = harmonics
        self.region = region
        self.index = int(index)
        self.method = method
        values = np.asarray(values, dtype=complex)
        # a complex root keeps its fixed-frame whirl omega_f, so Im S = |omega_f - speed|
        # moves by -1 (omega_f above the speed) or +1 per unit of speed; a real root stays
        guess = 1j * np.where(values.imag == 0.0, 0.0, np.where(whirl > speed, -1.0, 1.0))
        if slopes is not None:  # dS/dOmega at the anchor, where known
            slopes = np.asarray(slopes, dtype=complex)
            guess = np.where(np.isfinite(slopes), slopes, guess)
        self.slopes = guess
        self.points: dict[float, np.ndarray] = {}
        self.points[float(speed)] = values if converged else self._polish(float(speed), values)

    def values_at(self, speed: float) -> np.ndarray:
        """Every followed root at a speed [1/s] (the followed one at :attr:`index`)."""
        speed = float(speed)
        known = self.points.get(speed)
        if known is not None:
            return known
        near = min(self.points, key=lambda s: (abs(s - speed), s))
        starts = self.points[near] + self.slopes * (speed - near)
        if len(self.points) > 1:
            # the followed root: linear in speed through the two nearest speeds, when of one kind
            other = min((s for s in self.points if s != near), key=lambda s: (abs(s - speed), s))
            here, there = self.points[near][self.index], self.points[other][self.index]
            if (here.imag == 0) == (there.imag == 0):
                starts[self.index] = here + (here - there) * (speed - near) / (near - other)
        starts = np.where(starts.imag < 0, starts.conj(), starts)
        found = self._polish(speed, starts)
        self.points[speed] = found
        return found

    def value(self, speed: float) -> complex:
        """The followed root at a speed [1/s]."""
        return complex(self.values_at(speed)[self.index])

    def real(self, speed: float) -> float:
        """Real part of the followed root at a speed [1/s]."""
        return self.value(speed).real

    def _polish(self, speed: float, starts: np.ndarray) -> np.ndarray:
        from asymrotor_cli.solvers import roots

        j = self.index
        if self.method == "floquet":
            # the Floquet exponents at the speed (and their copies modulo 2 i Omega), each start the nearest
            from asymrotor_cli.solvers.floquet_roots import floquet_values

            pool = np.asarray(floquet_values(self.model, speed), dtype=complex)
            if not pool.size:
                raise FollowFailed(f"no exponent at {speed * RPM_PER_RAD_S:.6g} rpm")
            pool = np.concatenate([pool, pool.conj() + 2j * speed])
            found = pool[np.argmin(np.abs(starts[:, None] - pool[None, :]), axis=1)]
            converged = np.ones(found.size, dtype=bool)
        elif self.method == "dense":
            # the dense roots at the speed, each start taking the nearest (no Newton on Delta)
            from asymrotor_cli.solvers.dense_eigenproblem import dense_roots

            pool = np.asarray(dense_roots(self.model, speed), dtype=complex)
            if not pool.size:
                raise FollowFailed(f"no root at {speed * RPM_PER_RAD_S:.6g} rpm")
            found = pool[np.argmin(np.abs(starts[:, None] - pool[None, :]), axis=1)]
            converged = np.ones(found.size, dtype=bool)
        else:
            found, converged = roots.polish_roots(
                self.model, speed, starts, region=self.region(speed), harmonics=self.harmonics
            )
        if not (converged[j] and np.isfinite(found[j])):
            raise FollowFailed(f"no convergence at {speed * RPM_PER_RAD_S:.6g} rpm")
        others = np.delete(starts, j)
        gap = float(np.min(np.abs(others - starts[j]))) if others.size else math.inf
        if abs(found[j] - starts[j]) > 0.5 * gap:
            raise FollowFailed(f"the followed root jumped at {speed * RPM_PER_RAD_S:.6g} rpm")
        return found


def matching_root(found: Any, value: complex) -> complex | None:
    """The root of a certified, complete root set that is ``value`` (to :data:`FOLLOW_MATCH`), or None."""
    if found is None or not found.complete or not found.roots:
        return None
    values = found.values
    nearest = int(np.argmin(np.abs(values - value)))
    return complex(values[nearest]) if abs(values[nearest] - value) <= FOLLOW_MATCH * found.region.size else None


def has_matching_root(found: Any, value: complex) -> bool:
    """Whether a certified, complete root set has ``value`` as its least stable root."""
    if found is None or not found.complete or not found.roots:
        return False
    close = FOLLOW_MATCH * found.region.size
    values = found.values
    nearest = int(np.argmin(np.abs(values - value)))
    return bool(abs(values[nearest] - value) <= close and found.max_real - values[nearest].real <= close)


# --------------------------------------------------------------------------
# mode tracking
# --------------------------------------------------------------------------


def track_modes(
    values: Sequence[Sequence[complex]], speeds: Sequence[float]
) -> tuple[tuple[int, ...], ...]:
    """Mode numbers that follow each root from one speed to the next.

    Parameters
    ----------
    values : sequence of sequence of complex
        Root values S at each speed [1/s].
    speeds : sequence of float
        The speeds [rad/s], increasing.

    Returns
    -------
    tuple of tuple of int
        Mode numbers (from 1), parallel to ``values``.

    Notes
    -----
    Each mode's position at the next speed is predicted by linear
    extrapolation from its last two positions (so that crossing modes keep
    their identity); predictions and new roots are matched by the optimal
    assignment of least total distance in the S plane
    (:func:`scipy.optimize.linear_sum_assignment`).  A match farther than
    half the larger of the two magnitudes plus four speed steps is refused:
    the old mode has left the search region and the new root starts a new
    mode, as does every root left unmatched.
    """
    modes: list[tuple[int, ...]] = []
    history: dict[int, list[tuple[float, complex]]] = {}
    next_mode = 1
    previous_modes: tuple[int, ...] = ()
    for k, current in enumerate(values):
        current = [complex(v) for v in current]
        assigned = [0] * len(current)
        if previous_modes and current:
            predicted = [_predict(history[m], speeds[k]) for m in previous_modes]
            step = abs(speeds[k] - history[previous_modes[0]][-1][0])
            cost = np.abs(np.subtract.outer(np.array(predicted), np.array(current)))
            rows, cols = linear_sum_assignment(cost)
            for i, j in zip(rows, cols):
                gate = 0.5 * max(abs(predicted[i]), abs(current[j])) + 4.0 * step
                if cost[i, j] <= gate:
                    assigned[j] = previous_modes[i]
        for j, mode in enumerate(assigned):
            if mode == 0:
                assigned[j] = next_mode
                next_mode += 1
        for mode, value in zip(assigned, current):
            history.setdefault(mode, []).append((float(speeds[k]), value))
            history[mode] = history[mode][-2:]
        previous_modes = tuple(assigned)
        modes.append(previous_modes)
    return tuple(modes)


def _predict(track: list[tuple[float, complex]], speed: float) -> complex:
    if len(track) < 2:
        return track[-1][1]
    (s0, v0), (s1, v1) = track
    if s1 == s0:
        return v1
    return v1 + (v1 - v0) * (speed - s1) / (s1 - s0)


# --------------------------------------------------------------------------
# unstable ranges
# --------------------------------------------------------------------------
