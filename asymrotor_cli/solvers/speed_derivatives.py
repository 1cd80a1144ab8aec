"""Speed derivatives dS/dOmega of the roots, by finite differences of certified root sets."""

from __future__ import annotations

import math

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.boundary_systems import boundary_system
from asymrotor_cli.solvers.root_sets import RootSet

__all__ = [
    "SPEED_STEP",
    "speed_derivatives",
]



#: Speed step of the finite differences in :func:`speed_derivatives`,
#: relative to the search region's size.
SPEED_STEP = 1e-7
#: Roots of a set closer together than this fraction of the region size are
#: copies of one multiple root (the search lists each copy).
MULTIPLE_ROOT_SEPARATION = 1e-9


def speed_derivatives(
    model: RotorModel, root_sets: "list[RootSet] | tuple[RootSet, ...]", speed_span: tuple[float, float] | None = None
) -> list[np.ndarray]:
    """``dS/dOmega`` of every root of certified root sets (implicit differentiation).

    For the transfer-matrix method (time-invariant or Hill's, on the chain
    the set was found on), one Newton step from each root S at
    speed Omega to the speeds ``Omega +- h`` gives the roots there to second
    order, ``S -+ h dS/dOmega``: ``dS/dOmega = (S+ - S-) / 2h`` with ``S+- =
    S - Delta/Delta' (S, Omega +- h)``, one batched evaluation for all the
    roots.  For the dense method the roots at ``Omega +- h`` are computed and
    matched to the nearest.  ``h`` is :data:`SPEED_STEP` times the region
    size; the difference is one-sided at the ends of ``speed_span``.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    root_sets : sequence of RootSet
        Roots at their speeds.
    speed_span : tuple of float, optional
        Lowest and highest speed the model may be evaluated at [rad/s]
        (e.g. the span of its support tables); default 0 to infinity.

    Returns
    -------
    list of numpy.ndarray
        ``dS/dOmega`` [1/s per rad/s] of each set's roots, in their order:
        real for real roots, ``nan`` where the step failed (at a multiple
        root the derivative is infinite).
    """
    low, high = (0.0, math.inf) if speed_span is None else speed_span
    steps = []
    for found in root_sets:
        h = SPEED_STEP * found.region.size
        below = max(found.speed - h, low)
        above = min(found.speed + h, high)
        steps.append((below, above))
    out: list[np.ndarray] = []
    dense = [found.method in ("dense", "floquet") for found in root_sets]
    chained = [i for i, d in enumerate(dense) if not d and len(root_sets[i].roots)]
    derivatives: dict[int, np.ndarray] = {}
    for harmonics in sorted({root_sets[i].harmonics for i in chained}, key=lambda n: -1 if n is None else n):
        # one batched system per kind of chain: the time-invariant one, or Hill's with N harmonics
        indices = [i for i in chained if root_sets[i].harmonics == harmonics]
        speeds = np.array([s for i in indices for s in steps[i]])
        system = boundary_system(model, speeds, harmonics)
        values = np.concatenate([np.tile(root_sets[i].values, 2) for i in indices])
        groups = np.concatenate(
            [np.repeat([2 * j, 2 * j + 1], len(root_sets[i].roots)) for j, i in enumerate(indices)]
        )
        evaluated = system.evaluate(values, groups)
        with np.errstate(all="ignore"):
            moved = values - 1.0 / evaluated.log_derivative
        offset = 0
        for i in indices:
            n = len(root_sets[i].roots)
            lower, upper = moved[offset : offset + n], moved[offset + n : offset + 2 * n]
            offset += 2 * n
            derivatives[i] = _difference(root_sets[i], steps[i], lower, upper)
    for i, found in enumerate(root_sets):
        if i in derivatives:
            out.append(derivatives[i])
        elif not len(found.roots):
            out.append(np.zeros(0, dtype=complex))
        elif model.has_anisotropic_supports() and found.speed == 0.0:
            # standstill of a periodic system (solved exactly by the dense formulation): the
            # periodic terms start there, and no time-invariant neighbour speed exists
            out.append(np.full(len(found.roots), np.nan, dtype=complex))
        elif found.method == "floquet":
            from asymrotor_cli.solvers.floquet_roots import floquet_values

            lower, upper = (_nearest_values(found.values, floquet_values(model, s), s) for s in steps[i])
            out.append(_difference(found, steps[i], lower, upper))
        else:
            from asymrotor_cli.solvers.dense_eigenproblem import dense_roots

            lower, upper = (_nearest_values(found.values, dense_roots(model, s)) for s in steps[i])
            out.append(_difference(found, steps[i], lower, upper))
    return out


def _difference(found: RootSet, step: tuple[float, float], lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``(upper - lower) / (step[1] - step[0])``, real for real roots, nan where not finite."""
    values = found.values
    if step[0] == found.speed:
        lower = values
    if step[1] == found.speed:
        upper = values
    # a root just above the real axis may step below it: compare like with like
    lower = np.where(values.imag == 0.0, lower.real, np.where(lower.imag < 0, lower.conj(), lower))
    upper = np.where(values.imag == 0.0, upper.real, np.where(upper.imag < 0, upper.conj(), upper))
    with np.errstate(all="ignore"):
        slope = (upper - lower) / (step[1] - step[0])
    # a multiple root (its copies listed apart, as a round rotor's forward and
    # backward roots at a critical speed) has no derivative of its own: the
    # one-root Newton step above is meaningless there
    multiple = np.zeros(values.size, dtype=bool)
    if values.size > 1:
        gaps = np.abs(values[:, None] - values[None, :])
        np.fill_diagonal(gaps, np.inf)
        multiple = gaps.min(axis=1) <= MULTIPLE_ROOT_SEPARATION * found.region.size
    return np.where(np.isfinite(slope) & ~multiple, slope, np.nan + 0j)


def _nearest_values(values: np.ndarray, candidates: np.ndarray, period_speed: float | None = None) -> np.ndarray:
    """The candidate nearest to each value (conjugates considered; with ``period_speed``
    also their copies shifted by ``+-2 i Omega``, Floquet exponents being defined modulo that)."""
    candidates = np.asarray(candidates, dtype=complex)
    if not candidates.size:
        return np.full(values.shape, np.nan + 0j)
    pool = np.concatenate([candidates, candidates.conj()])
    if period_speed is not None:
        pool = np.concatenate([pool, pool + 2j * period_speed, pool - 2j * period_speed])
    return pool[np.argmin(np.abs(values[:, None] - pool[None, :]), axis=1)]
